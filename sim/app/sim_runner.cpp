#include "sim_runner.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cooptraj/app/app.hpp"
#include "cooptraj/can/cannelloni.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/capture/pcap_writer.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar_io/udp_packet_sink.hpp"
#include "cooptraj/sim/can_encoder.hpp"
#include "cooptraj/sim/gnss_encoders.hpp"
#include "cooptraj/sim/lidar_sim.hpp"
#include "cooptraj/sim/live_pacer.hpp"
#include "cooptraj/sim/scenario.hpp"
#include "cooptraj/sim/traffic.hpp"
#include "cooptraj/sim/urban_traffic.hpp"
#include "cooptraj/sim/world.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/osm.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::sim {

namespace {

constexpr DurationNs kTickNs = 100'000'000;  // truth rows and LiDAR rotations: 10 Hz
/// --live: the simulation runs at most this far ahead of the clock, so that each stretch is simulated
/// before it is due [ns] (the drive starts --live-delay after launch, at least this).
constexpr DurationNs kLiveLeadNs = 300'000'000;
constexpr DurationNs kLiveLateNs = 5'000'000;  // a datagram sent later than this behind its stamp is late [ns]
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// First-order Gauss-Markov noise: correlated like an RTK/INS solution's error.
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, std::uint64_t seed) : sigma_(sigma), tau_s_(tau_s), rng_(seed) {}
  double next(double dt_s, double sigma) {
    sigma_ = sigma;
    const double a = std::exp(-dt_s / tau_s_);
    value_ = a * value_ + std::sqrt(1 - a * a) * sigma_ * normal();
    return value_;
  }

 private:
  double normal() {
    // Box-Muller on the engine's bits: independent of the library's distributions.
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
  double sigma_;
  double tau_s_;
  std::mt19937_64 rng_;
  double value_ = 0;
};

/// One step's input to an agent's LiDAR.
struct LidarJob {
  SceneSnapshot scene;
  RigidMotion motion;
  TimestampNs begin_ns = 0, end_ns = 0;
};

/// A datagram to send when the clock reads its stamp (live mode).
struct LiveItem {
  TimestampNs true_ns = 0;
  lidar_io::UdpPacketSink* sink = nullptr;
  std::vector<std::uint8_t> bytes;
};

/// Sends the live datagrams on the pacer's schedule from its own thread, so
/// that simulating the next stretch overlaps sending this one.
class LiveSender {
 public:
  explicit LiveSender(const LivePacer& pacer) : pacer_(pacer), thread_([this] { run(); }) {}
  LiveSender(const LiveSender&) = delete;
  LiveSender& operator=(const LiveSender&) = delete;
  ~LiveSender() { finish(); }

  /// Queues one stretch of datagrams (sorted by stamp, after every stretch queued before).
  void push(std::vector<LiveItem> items) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(items));
    }
    cv_.notify_one();
  }
  /// Sends what is queued, then stops; returns how many datagrams were sent more than kLiveLateNs late.
  std::uint64_t finish() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
    return late_;
  }

 private:
  void run() {
    for (;;) {
      std::vector<LiveItem> items;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [this] { return done_ || !queue_.empty(); });
        if (queue_.empty()) return;
        items = std::move(queue_.front());
        queue_.pop_front();
      }
      for (const LiveItem& item : items) {
        if (pacer_.wait_until(item.true_ns) > kLiveLateNs) ++late_;
        (void)item.sink->send(item.bytes);
      }
    }
  }

  const LivePacer& pacer_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::vector<LiveItem>> queue_;
  bool done_ = false;
  std::uint64_t late_ = 0;  // written by the sender thread only; read after it joined
  std::thread thread_;      // last: starts after the members it uses
};

/// Everything an agent owns during a run.
struct AgentRuntime {
  const AgentSpec* spec = nullptr;
  ObjectId vehicle_id = 0;  // 0 for an RSU
  std::filesystem::path dir;
  std::unique_ptr<LidarSimulator> lidar;
  std::vector<LidarJob> jobs;
  RotationOutput rotation;  // packets and hits of the current tick
  std::unique_ptr<capture::PcapWriter> lidar_pcap;
  std::unique_ptr<lidar_io::UdpPacketSink> lidar_udp, gnss_udp;
  std::ofstream gnss_file;
  std::filesystem::path gnss_path;
  std::unique_ptr<can::DbcDatabase> dbc;
  std::unique_ptr<CanEncoder> can;
  std::ofstream can_file;
  std::unique_ptr<lidar_io::UdpPacketSink> can_udp;  // --live with can.udp_port: cannelloni datagrams
  std::uint8_t can_sequence = 0;                     // of the next cannelloni datagram
  double steering_ratio = 15;
  GaussMarkov noise_e, noise_n, noise_u, noise_heading;
  DurationNs gnss_period_ns = 0;
  TimestampNs next_gnss_ns = 0;
  std::uint64_t lidar_packets = 0, ins_samples = 0, can_frames = 0;

  AgentRuntime(const AgentSpec& s, std::uint64_t seed)
      : spec(&s),
        noise_e(0, 10, seed ^ 0x11),
        noise_n(0, 10, seed ^ 0x22),
        noise_u(0, 10, seed ^ 0x33),
        noise_heading(0, 5, seed ^ 0x44) {}
};

std::uint64_t agent_seed(std::uint64_t seed, std::size_t index) {
  return seed * 0x9E37'79B9'7F4A'7C15ULL + 0x5851'F42D'4C95'7F2DULL * (index + 1);
}

std::ofstream open_output(const std::filesystem::path& path, std::ios::openmode mode = std::ios::out) {
  std::ofstream out(path, mode | std::ios::trunc);
  if (!out) throw IoError("cannot create " + path.string());
  return out;
}

void write_text(std::ofstream& out, const std::string& text, const std::filesystem::path& path) {
  out << text;
  if (!out) throw IoError("cannot write " + path.string() + " (disk full?)");
}

/// The ground height of map points from their position along the road (the
/// generated map is flat; the simulated road has a grade).
void apply_grade(worldmodel::LaneletMap& map, const sim::FreewayGeometry& road, double elevation_m,
                 double grade) {
  const auto& f = road.spec();
  std::vector<Eigen::Vector3d> samples;  // (x, y, u) every metre, on the reference line and the ramp
  for (double u = 0; u <= road.length_m(); u += 1.0) {
    const sim::FreewayPose p = road.at(u, 0.5 * f.lanes * f.lane_width_m);
    samples.emplace_back(p.x_m, p.y_m, u);
  }
  if (f.on_ramp) {
    for (double s = 0; s <= road.ramp_entry_length_m(); s += 1.0) {
      const sim::FreewayPose p = road.ramp_centre(s);
      samples.emplace_back(p.x_m, p.y_m, f.ramp_merge_start_m - (road.ramp_entry_length_m() - s));
    }
  }
  for (worldmodel::MapPoint& p : map.points) {
    double best = 1e18, u = 0;
    for (const Eigen::Vector3d& s : samples) {
      const double d = (s.x() - p.x_m) * (s.x() - p.x_m) + (s.y() - p.y_m) * (s.y() - p.y_m);
      if (d < best) {
        best = d;
        u = s.z();
      }
    }
    p.z_m = elevation_m + grade * u;
  }
}

InsSample make_ins_sample(const AgentPose& body, const AgentSpec& spec, AgentRuntime& rt,
                          const geodesy::MapFrame& frame, TimestampNs t_ns, double run_s, double sample_s) {
  const GnssSpec& g = spec.gnss;
  const GnssDegradationSpec& d = g.degradation;
  const bool old_float = g.float_from_s >= 0 && run_s >= g.float_from_s && (g.float_until_s < 0 || run_s < g.float_until_s);
  const bool new_float = std::any_of(d.rtk_float.begin(), d.rtk_float.end(),
                                     [&](const IntervalSpec& i) { return i.contains(sample_s); });
  const bool degraded = old_float || new_float;
  const double sigma = new_float ? d.rtk_float_sigma_m : old_float ? g.float_position_sigma_m : g.position_sigma_m;
  const double dt = 1.0 / g.rate_hz;
  Eigen::Vector3d p = body.T_map_base.T_map_body.translation();
  p += Eigen::Vector3d(rt.noise_e.next(dt, sigma), rt.noise_n.next(dt, sigma), rt.noise_u.next(dt, 2 * sigma));
  for (const MultipathJumpSpec& j : d.multipath) {
    if (sample_s >= j.at_s && sample_s < j.at_s + j.duration_s) p += Eigen::Vector3d(j.east_m, j.north_m, j.up_m);
  }
  const geodesy::GeoPoint geo = frame.to_geo(p);
  InsSample s;
  s.time_ns = t_ns;
  s.latitude_deg = geo.latitude_deg;
  s.longitude_deg = geo.longitude_deg;
  s.height_m = geo.altitude_m;
  double heading = 90.0 - body.yaw_rad * kRadToDeg + rt.noise_heading.next(dt, g.heading_sigma_deg);
  heading = std::fmod(heading, 360.0);
  if (heading < 0) heading += 360.0;
  s.heading_deg = heading;
  s.roll_deg = body.roll_rad * kRadToDeg;
  s.pitch_deg = -body.pitch_rad * kRadToDeg;  // INS: nose up positive; eqn:rotation matrix: nose down
  const Eigen::Vector3d& v = body.T_map_base.velocity_mps;
  s.velocity_east_mps = v.x();
  s.velocity_north_mps = v.y();
  s.velocity_up_mps = v.z();
  const double yaw_rate = body.T_map_base.angular_velocity_radps.z();
  s.acceleration_mps2[0] = body.accel_mps2;
  s.acceleration_mps2[1] = body.speed_mps * yaw_rate;
  s.acceleration_mps2[2] = 0;
  s.angular_rate_dps[2] = yaw_rate * kRadToDeg;
  s.std_east_m = s.std_north_m = std::max(sigma, 0.005);
  s.std_up_m = 2 * s.std_east_m;
  s.std_heading_deg = std::max(g.heading_sigma_deg, 0.01);
  s.fix_quality = degraded ? FixQuality::kRtkFloat : FixQuality::kRtkFixed;
  return s;
}

VehicleSignals make_vehicle_signals(const Vehicle& v, double steering_ratio) {
  VehicleSignals s;
  s.speed_mps = v.speed_mps;
  constexpr double kTrack = 1.6;  // [m]
  const double half = 0.5 * kTrack * v.yaw_rate_radps;
  s.wheel_speed_mps[0] = s.wheel_speed_mps[2] = std::max(0.0, v.speed_mps - half);
  s.wheel_speed_mps[1] = s.wheel_speed_mps[3] = std::max(0.0, v.speed_mps + half);
  s.yaw_rate_radps = v.yaw_rate_radps;
  const double wheelbase = 0.6 * v.length_m;
  const double road_wheel = std::atan(wheelbase * v.yaw_rate_radps / std::max(v.speed_mps, 1.0));
  s.steering_wheel_angle_rad = steering_ratio * road_wheel;
  s.longitudinal_accel_mps2 = v.accel_mps2;
  s.lateral_accel_mps2 = v.speed_mps * v.yaw_rate_radps;
  s.gear = Gear::kDrive;
  s.brake_pressed = v.accel_mps2 < -0.5;
  s.brake_pressure_bar = s.brake_pressed ? -10.0 * v.accel_mps2 : 0.0;
  return s;
}

template <typename T>
void append_bytes(std::vector<std::uint8_t>& out, const Result<T>& encoded, std::uint64_t& failures) {
  if (!encoded) {
    ++failures;
    return;
  }
  const T& v = encoded.value();
  out.insert(out.end(), v.begin(), v.end());
}

std::string agent_kind_name(AgentKind k) { return k == AgentKind::kRsu ? "rsu" : "cav"; }

/// A double as its shortest round-trip text (yaml-cpp would print 17 digits).
YAML::Node num(double v) { return YAML::Node(fmt::format("{}", v)); }

YAML::Node pose_node(const Pose3D& p) {
  YAML::Node n;
  n["x"] = num(p.x);
  n["y"] = num(p.y);
  n["z"] = num(p.z);
  n["roll"] = num(p.roll);
  n["pitch"] = num(p.pitch);
  n["yaw"] = num(p.yaw);
  return n;
}

const char* gnss_format_name(GnssSpec::Format f) {
  switch (f) {
    case GnssSpec::Format::kInsCsv: return "ins_csv";
    case GnssSpec::Format::kNovatel: return "novatel";
    case GnssSpec::Format::kNmea: return "nmea";
  }
  return "ins_csv";
}

}  // namespace

SimSummary run_simulation(const SimOptions& options) {
  ScenarioSpec spec = load_scenario(options.scenario, options.overrides);
  if (options.seed) spec.seed = *options.seed;
  const double duration_s = options.duration_s > 0 ? options.duration_s : spec.duration_s;
  const std::filesystem::path out = options.out_dir;
  app::make_output_folder(out, "--out");

  geodesy::MapFrameConfig frame_config;
  frame_config.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  frame_config.origin = {spec.origin.latitude_deg, spec.origin.longitude_deg, spec.origin.altitude_m};
  const geodesy::MapFrame frame(frame_config);

  // The road and its traffic: the generated freeway (TrafficModel), or a road network from a map file
  // (UrbanTraffic), which is read in the scenario's local ENU frame. The world model labels the truth
  // with lanelets and lanes.
  const bool network = !spec.road.network.empty();
  std::unique_ptr<sim::FreewayGeometry> road;
  std::unique_ptr<TrafficModel> freeway_traffic;
  std::unique_ptr<UrbanTraffic> urban;
  std::vector<ClutterObject> clutter;
  worldmodel::LaneletMap map;
  if (network) {
    worldmodel::MapFileOptions map_options;
    map_options.frame = frame_config;
    worldmodel::MapFile file = worldmodel::load_map_file(spec.road.network, map_options);
    for (const std::string& w : file.warnings) spdlog::warn("{}", w);
    map = std::move(file.map);
  } else {
    road = std::make_unique<sim::FreewayGeometry>(spec.road.freeway);
    freeway_traffic = std::make_unique<TrafficModel>(spec, *road);
    clutter = place_clutter(spec, *road, spec.seed);
    map = sim::make_freeway_map(spec.road.freeway).map;
    apply_grade(map, *road, spec.road.freeway.elevation_m, spec.road.grade);
  }
  {
    std::ofstream osm = open_output(out / "map.osm");
    worldmodel::write_osm(map, osm, frame);
    if (!osm) throw IoError("cannot write " + (out / "map.osm").string());
  }
  const worldmodel::WorldModel world(map);
  if (network) {
    UrbanTrafficSpec urban_spec = spec.urban;
    urban_spec.seed = spec.seed;
    std::vector<UrbanAgentSpec> cavs;
    for (const AgentSpec& a : spec.agents) {
      if (a.kind == AgentKind::kCav) {
        cavs.push_back({a.id, a.length_m, a.width_m, a.height_m, a.desired_speed_mps, a.start_lanelet});
      }
    }
    try {
      urban = std::make_unique<UrbanTraffic>(world, urban_spec, cavs);
    } catch (const ConfigError& e) {
      throw ConfigError(options.scenario.string() + ": " + e.what());
    }
    if (urban->stats().unplaced > 0) {
      spdlog::warn("{}: {} of urban.vehicles = {} found no free place on the network ({} m apart, away from "
                   "junctions) and are left out",
                   spec.road.network.string(), urban->stats().unplaced, urban_spec.vehicles, urban_spec.spawn_gap_m);
    }
    if (urban->stats().unplaced_cyclists > 0) {
      spdlog::warn("{}: {} of urban.cyclists = {} found no free place on the network after the vehicles and are "
                   "left out",
                   spec.road.network.string(), urban->stats().unplaced_cyclists, urban_spec.cyclists);
    }
    if (urban_spec.pedestrians > 0 && urban->pedestrians().people().empty()) {
      spdlog::warn("{}: no sidewalk found beside the roads ({} m beyond the kerb): no pedestrians",
                   spec.road.network.string(), urban_spec.sidewalk_offset_m);
    }
  }
  const auto vehicles_now = [&]() -> const std::vector<Vehicle>& {
    return urban ? urban->bodies() : freeway_traffic->vehicles();
  };
  const auto agent_vehicle = [&](const std::string& id) -> const Vehicle* {
    return urban ? urban->agent(id) : freeway_traffic->agent(id);
  };

  // Agents.
  std::vector<std::unique_ptr<AgentRuntime>> agents;
  for (std::size_t i = 0; i < spec.agents.size(); ++i) {
    const AgentSpec& a = spec.agents[i];
    auto rt = std::make_unique<AgentRuntime>(a, agent_seed(spec.seed, i));
    rt->dir = out / a.id;
    std::filesystem::create_directories(rt->dir);
    if (a.kind == AgentKind::kCav) {
      const Vehicle* v = agent_vehicle(a.id);
      if (v == nullptr) throw ConfigError(options.scenario.string() + ": agent '" + a.id + "' is not on the road");
      rt->vehicle_id = v->id;
    }
    LidarSimConfig lc;
    lc.rpm = a.lidar.rpm;
    lc.max_range_m = a.lidar.max_range_m;
    lc.range_noise_sigma_m = a.lidar.range_noise_sigma_m;
    lc.drop_probability = a.lidar.drop_probability;
    rt->lidar = std::make_unique<LidarSimulator>(lc, lidar::default_calibration(lidar::VelodyneModel::kVlp32c),
                                                 agent_seed(spec.seed, i) ^ 0x4c49'4441'52ULL);
    if (options.live) {
      lidar_io::UdpSinkConfig uc;
      uc.destination_address = options.live_host;
      uc.destination_port = a.lidar.udp_port;
      rt->lidar_udp = std::make_unique<lidar_io::UdpPacketSink>(uc);
      uc.destination_port = a.gnss.udp_port;
      rt->gnss_udp = std::make_unique<lidar_io::UdpPacketSink>(uc);
    }
    // The recordings are written live too: the same bytes, for a replay of the live run and its evaluation.
    capture::PcapWriterConfig pc;
    pc.flush_every_record = false;
    pc.flow.destination.port = a.lidar.udp_port;
    rt->lidar_pcap = std::make_unique<capture::PcapWriter>(rt->dir / "lidar.pcap", pc);
    switch (a.gnss.format) {
      case GnssSpec::Format::kInsCsv: rt->gnss_path = rt->dir / "ins.csv"; break;
      case GnssSpec::Format::kNovatel: rt->gnss_path = rt->dir / "novatel.log"; break;
      case GnssSpec::Format::kNmea: rt->gnss_path = rt->dir / "nmea.log"; break;
    }
    rt->gnss_file = open_output(rt->gnss_path, std::ios::out | std::ios::binary);
    if (a.gnss.format == GnssSpec::Format::kInsCsv) write_text(rt->gnss_file, ins_csv_header(), rt->gnss_path);
    rt->gnss_period_ns = static_cast<DurationNs>(std::llround(1e9 / a.gnss.rate_hz));
    if (a.kind == AgentKind::kCav && a.can.enabled) {
      std::ifstream dbc_in(a.can.dbc);
      if (!dbc_in) throw IoError("cannot read DBC file " + a.can.dbc.string());
      rt->dbc = std::make_unique<can::DbcDatabase>(can::parse_dbc(dbc_in, a.can.dbc.string()));
      YAML::Node root = config::parse_file(a.can.mapping);
      CanEncoderConfig cc = config::from_yaml<CanEncoderConfig>(root, a.can.mapping.string(), "sim_can");
      cc.mapping = config::from_yaml<can::VehicleStateConfig>(root, a.can.mapping.string(), "vehicle_state");
      cc.interface = a.can.interface;
      rt->steering_ratio = cc.mapping.steering_ratio;
      rt->can = std::make_unique<CanEncoder>(cc, *rt->dbc);
      rt->can_file = open_output(rt->dir / "can.log");
      if (options.live && a.can.udp_port != 0) {
        lidar_io::UdpSinkConfig uc;
        uc.destination_address = options.live_host;
        uc.destination_port = a.can.udp_port;
        rt->can_udp = std::make_unique<lidar_io::UdpPacketSink>(uc);
      }
    }
    agents.push_back(std::move(rt));
  }

  std::ofstream truth_vehicles = open_output(out / "truth_vehicles.csv");
  std::ofstream truth_agents = open_output(out / "truth_agents.csv");
  write_text(truth_vehicles, truth_vehicles_header() + "\n", out / "truth_vehicles.csv");
  write_text(truth_agents, truth_agents_header() + "\n", out / "truth_agents.csv");
  {
    std::ofstream clutter_csv = open_output(out / "clutter.csv");
    clutter_csv << "id,kind,x_m,y_m,z_m,heading_deg,length,width,height\n";
    for (const ClutterObject& c : clutter) {
      clutter_csv << fmt::format("{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}\n", c.box.id, c.kind,
                                 c.box.centre_m.x(), c.box.centre_m.y(), c.box.centre_m.z(), c.box.yaw_rad * kRadToDeg,
                                 c.box.length_m, c.box.width_m, c.box.height_m);
    }
  }

  if (road) {
    // The static world's ground, for map evaluation: the LiDAR's ground is level across the road and rises
    // with the grade along it, z = ground_z(u) at arc length u of the nearest reference-line point (exact on
    // the straights; on the curve each scan's ground is the plane tangent at the sensor, within
    // grade * lateral offset * turned angle, about 1 cm 50 m ahead and 20 m aside); the static objects are
    // clutter.csv's boxes.
    std::ofstream ground_csv = open_output(out / "ground_profile.csv");
    ground_csv << "u_m,x_m,y_m,z_m\n";
    for (double u = 0; u <= road->length_m(); u += 1.0) {
      const sim::FreewayPose p = road->at(u, 0);
      ground_csv << fmt::format("{:.1f},{:.4f},{:.4f},{:.4f}\n", u, p.x_m, p.y_m, freeway_traffic->ground_z_m(u));
    }
    if (!ground_csv) throw IoError("cannot write " + (out / "ground_profile.csv").string());
  }

  SimSummary summary;
  if (urban) {
    summary.signal_heads = urban->signals().size();
    summary.pedestrians = urban->pedestrians().people().size();
    for (const SidewalkPath& p : urban->pedestrians().paths()) summary.sidewalk_m += p.length_m();
  }
  std::set<ObjectId> seen;
  std::uint64_t encode_failures = 0;
  std::uint64_t can_encode_failures = 0;  // --live: polls with a frame a cannelloni datagram cannot carry
  const DurationNs step_ns = static_cast<DurationNs>(std::llround(spec.step_s * 1e9));
  const auto ticks = static_cast<std::int64_t>(std::llround(duration_s * 1e9 / static_cast<double>(kTickNs)));
  const auto wall_start = std::chrono::steady_clock::now();
  const int threads = std::max(1, options.threads);

  const auto pose_of = [&](const AgentRuntime& rt) -> AgentPose {
    if (rt.spec->kind == AgentKind::kRsu) {
      return road ? rsu_pose(*rt.spec, *road, freeway_traffic->ground_z_m(rt.spec->rsu_u_m)) : rsu_pose(*rt.spec, 0.0);
    }
    return cav_pose(*agent_vehicle(rt.spec->id));
  };
  // What an agent's LiDAR sees at t (its body pose `body` then): on the freeway with the ground through the
  // road where it is, on a network with the flat ground (z = 0) of the map frame.
  const auto snapshot_for = [&](const AgentRuntime& rt, const AgentPose& body, TimestampNs t) {
    if (!road) {
      GroundPlane flat;
      flat.origin_m = body.T_map_base.T_map_body.translation().head<2>();
      return make_snapshot(vehicles_now(), clutter, t, flat);
    }
    const double u = rt.spec->kind == AgentKind::kRsu ? rt.spec->rsu_u_m : agent_vehicle(rt.spec->id)->u_m;
    return make_snapshot(*freeway_traffic, clutter, t, u);
  };

  // The manifest: what was simulated and where each agent's files are (live: the ports, before streaming;
  // the counts once the drive is done).
  const auto write_manifest = [&] {
    YAML::Node m;
    m["scenario"] = spec.name;
    m["scenario_file"] = std::filesystem::absolute(options.scenario).lexically_normal().string();
    m["seed"] = spec.seed;
    m["duration_s"] = num(static_cast<double>(ticks) * 0.1);
    m["start_time_ns"] = spec.start_time_ns;
    m["start_time_s"] = seconds_text(spec.start_time_ns);
    m["live"] = options.live;
    m["map_frame"]["kind"] = "local_enu";
    m["map_frame"]["origin"]["latitude_deg"] = num(spec.origin.latitude_deg);
    m["map_frame"]["origin"]["longitude_deg"] = num(spec.origin.longitude_deg);
    m["map_frame"]["origin"]["altitude_m"] = num(spec.origin.altitude_m);
    m["map"] = "map.osm";
    if (network) {
      m["road"]["network"] = std::filesystem::absolute(spec.road.network).lexically_normal().string();
      m["lane_numbering"] = "lane_id 1 = leftmost lane in the driving direction (the world model's lane chains); "
                            "lanelet_id 0 = off the map";
      m["truth"]["turn_movements"] = "turn_movements.csv";
      m["truth"]["signals"] = "signals.csv";
    } else {
      m["road"]["freeway"] = true;
      m["lane_numbering"] = fmt::format("lane_id 1 = leftmost lane in the driving direction; lane {} is the on-ramp's "
                                        "acceleration lane; lanelet_id 0 = off the map",
                                        spec.road.freeway.lanes + 1);
    }
    m["truth"]["vehicles"] = "truth_vehicles.csv";
    m["truth"]["agents"] = "truth_agents.csv";
    m["truth"]["clutter"] = "clutter.csv";
    if (road) m["truth"]["ground"] = "ground_profile.csv";
    m["truth"]["tick_s"] = num(0.1);
    m["truth"]["vehicle_position"] = "box centre, map frame";
    m["truth"]["agent_position"] = "rear axle centre on the ground (RSU: pole foot), map frame";
    for (const auto& rt : agents) {
      const AgentSpec& a = *rt->spec;
      YAML::Node n;
      n["id"] = a.id;
      n["kind"] = agent_kind_name(a.kind);
      if (rt->vehicle_id != 0) n["vehicle_id"] = rt->vehicle_id;
      n["clock_offset_s"] = num(a.clock_offset_ms * 1e-3);
      n["body"]["length_m"] = num(a.length_m);
      n["body"]["width_m"] = num(a.width_m);
      n["body"]["height_m"] = num(a.height_m);
      n["lidar"]["model"] = "vlp32c";
      n["lidar"]["pcap"] = a.id + "/lidar.pcap";
      n["lidar"]["udp_port"] = a.lidar.udp_port;
      n["lidar"]["rpm"] = num(a.lidar.rpm);
      n["lidar"]["latency_ms"] = num(a.lidar.latency_ms);
      n["lidar"]["mount"] = pose_node(a.lidar.mount);
      n["lidar"]["packets"] = rt->lidar_packets;
      n["gnss"]["format"] = gnss_format_name(a.gnss.format);
      n["gnss"]["file"] = std::filesystem::relative(rt->gnss_path, out).string();
      if (a.gnss.format == GnssSpec::Format::kInsCsv) {
        // The live stream's columns, for an agent that joins after the header line went by (gnss.ins_header).
        std::string header = ins_csv_header();
        while (!header.empty() && (header.back() == '\n' || header.back() == '\r')) header.pop_back();
        n["gnss"]["header"] = header;
      }
      n["gnss"]["udp_port"] = a.gnss.udp_port;
      n["gnss"]["rate_hz"] = num(a.gnss.rate_hz);
      n["gnss"]["reference_point"] = "rear axle centre on the ground (the body origin)";
      n["gnss"]["samples"] = rt->ins_samples;
      const GnssDegradationSpec& d = a.gnss.degradation;
      for (const IntervalSpec& i : d.outages) n["gnss"]["outages"].push_back(std::vector<YAML::Node>{num(i.start_s), num(i.end_s)});
      for (const IntervalSpec& i : d.rtk_float) n["gnss"]["rtk_float"].push_back(std::vector<YAML::Node>{num(i.start_s), num(i.end_s)});
      for (const MultipathJumpSpec& j : d.multipath) {
        YAML::Node jump;
        jump["at_s"] = num(j.at_s);
        jump["duration_s"] = num(j.duration_s);
        jump["offset_m"] = std::vector<YAML::Node>{num(j.east_m), num(j.north_m), num(j.up_m)};
        n["gnss"]["multipath"].push_back(jump);
      }
      if (rt->can) {
        n["can"]["log"] = a.id + "/can.log";
        n["can"]["dbc"] = a.can.dbc.string();
        n["can"]["mapping"] = a.can.mapping.string();
        n["can"]["frames"] = rt->can_frames;
        if (a.can.udp_port != 0) n["can"]["udp_port"] = a.can.udp_port;
      }
      if (a.kind == AgentKind::kRsu) {
        const AgentPose p = pose_of(*rt);
        const geodesy::GeoPoint g = frame.to_geo(p.T_map_base.T_map_body.translation());
        n["surveyed_pose"]["latitude_deg"] = num(g.latitude_deg);
        n["surveyed_pose"]["longitude_deg"] = num(g.longitude_deg);
        n["surveyed_pose"]["altitude_m"] = num(g.altitude_m);
        n["surveyed_pose"]["heading_deg"] = num(p.yaw_rad * kRadToDeg);
      }
      m["agents"].push_back(n);
    }
    m["stats"]["truth_rows"] = summary.truth_rows;
    m["stats"]["vehicles"] = summary.vehicles_seen;
    m["stats"]["lane_changes"] = summary.lane_changes;
    m["stats"]["merges"] = summary.merges;
    if (network) {
      m["stats"]["junction_passages"] = summary.junction_passages;
      m["stats"]["signal_heads"] = summary.signal_heads;
      m["stats"]["pedestrians"] = summary.pedestrians;
      m["stats"]["sidewalk_m"] = std::round(summary.sidewalk_m);
    }
    m["stats"]["lidar_packets"] = summary.lidar_packets;
    YAML::Emitter emitter;
    emitter << m;
    // Written aside and renamed: a reader polling for the manifest never sees half of it.
    const std::filesystem::path path = out / "manifest.yaml", partial = out / "manifest.yaml.partial";
    {
      std::ofstream manifest = open_output(partial);
      write_text(manifest, std::string("# cooptraj-sim scenario manifest\n") + emitter.c_str() + "\n", partial);
    }
    std::filesystem::rename(partial, path);
  };

  // Live: the drive's time is this machine's clock (CLOCK_REALTIME, as the agents and the server stamp);
  // an item stamped t is sent when the clock reads t.
  const SystemClock wall_clock;
  std::optional<LivePacer> pacer;
  std::optional<LiveSender> sender;
  if (options.live) {
    const auto delay_ns = std::max(kLiveLeadNs, static_cast<DurationNs>(std::llround(options.live_delay_s * 1e9)));
    pacer.emplace(wall_clock, delay_ns, [](DurationNs ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); },
                  kTickNs);
    spec.start_time_ns = pacer->start_ns();
  }
  const TimestampNs t0 = spec.start_time_ns;
  for (const auto& rt : agents) rt->next_gnss_ns = t0;
  if (options.live) {
    write_manifest();  // the agents and the server read the ports and the map frame before the data comes
    sender.emplace(*pacer);
    std::vector<LiveItem> headers;  // an INS CSV stream opens with its header line
    for (const auto& rt : agents) {
      if (rt->spec->gnss.format != GnssSpec::Format::kInsCsv) continue;
      const std::string header = ins_csv_header();
      headers.push_back({t0 - 100 * kNsPerMs, rt->gnss_udp.get(), std::vector<std::uint8_t>(header.begin(), header.end())});
    }
    sender->push(std::move(headers));
  }

  for (std::int64_t k = 0; k < ticks; ++k) {
    const TimestampNs tick_ns = t0 + k * kTickNs;
    if (pacer) (void)pacer->wait_until(tick_ns - kLiveLeadNs);  // at most the lead ahead of the clock
    // Truth at the tick (the state before stepping through it); ranges are measured from the reference CAV.
    std::vector<TruthVehicleRow> rows;
    const AgentRuntime* reference = nullptr;
    for (const auto& rt : agents) {
      if (reference == nullptr && rt->spec->kind == AgentKind::kCav) reference = rt.get();
    }
    const std::optional<AgentPose> reference_pose =
        reference != nullptr ? std::optional<AgentPose>(pose_of(*reference)) : std::nullopt;
    for (const Vehicle& v : vehicles_now()) {
      TruthVehicleRow r;
      r.id = v.id;
      r.time_ns = tick_ns;
      r.x_m = v.x_m;
      r.y_m = v.y_m;
      r.z_m = v.z_m;
      r.heading_deg = v.yaw_rad * kRadToDeg;
      r.speed_mps = v.speed_mps;
      r.accel_mps2 = v.accel_mps2;
      r.length_m = v.length_m;
      r.width_m = v.width_m;
      r.height_m = v.height_m;
      r.object_class = v.object_class;
      r.agent = v.agent_id;
      if (reference_pose) {
        r.ref_id = reference->spec->id;
        r.ref_x_m = reference_pose->T_map_base.T_map_body.translation().x();
        r.ref_y_m = reference_pose->T_map_base.T_map_body.translation().y();
      }
      fill_lane_columns(world, r, v.yaw_rad);
      rows.push_back(std::move(r));
    }
    for (const auto& rt : agents) {
      const AgentPose p = pose_of(*rt);
      const Rpy rpy = rpy_from_rotation(p.T_map_base.T_map_body.linear());
      TruthAgentRow a;
      a.agent = rt->spec->id;
      a.time_ns = tick_ns;
      const Eigen::Vector3d t = p.T_map_base.T_map_body.translation();
      a.x_m = t.x();
      a.y_m = t.y();
      a.z_m = t.z();
      a.roll_deg = rpy.roll * kRadToDeg;
      a.pitch_deg = rpy.pitch * kRadToDeg;
      a.heading_deg = rpy.yaw * kRadToDeg;
      a.speed_mps = p.speed_mps;
      a.clock_offset_s = rt->spec->clock_offset_ms * 1e-3;
      write_text(truth_agents, truth_agents_csv(a) + "\n", out / "truth_agents.csv");
    }

    // Step through the tick, collecting each agent's LiDAR input, GNSS and CAN output.
    std::vector<LiveItem> live;
    for (TimestampNs t = tick_ns; t < tick_ns + kTickNs; t += step_ns) {
      const double run_s = static_cast<double>(t - t0) * 1e-9;
      for (const auto& rt : agents) {
        const AgentPose body = pose_of(*rt);
        LidarJob job;
        job.scene = snapshot_for(*rt, body, t);
        job.motion = lidar_motion(body, rt->spec->lidar.mount);
        job.motion.time_ns = t;
        job.begin_ns = t;
        job.end_ns = std::min(t + step_ns, tick_ns + kTickNs);
        rt->jobs.push_back(std::move(job));

        for (; rt->next_gnss_ns < t + step_ns; rt->next_gnss_ns += rt->gnss_period_ns) {
          // A sample between two steps: the body moved on from t with its velocity.
          const TimestampNs ts = rt->next_gnss_ns;
          AgentPose at = body;
          at.T_map_base.T_map_body = RigidMotion{t, body.T_map_base.T_map_body, body.T_map_base.velocity_mps,
                                                 body.T_map_base.angular_velocity_radps}
                                         .pose_at(ts);
          const double sample_s = static_cast<double>(ts - t0) * 1e-9;
          const InsSample s = make_ins_sample(at, *rt->spec, *rt, frame, ts, run_s, sample_s);
          if (rt->spec->gnss.degradation.in_outage(sample_s)) continue;  // drawn all the same: the noise runs on
          std::vector<std::uint8_t> bytes;
          switch (rt->spec->gnss.format) {
            case GnssSpec::Format::kInsCsv: append_bytes(bytes, encode_ins_csv_row(s), encode_failures); break;
            case GnssSpec::Format::kNovatel:
              append_bytes(bytes, encode_inspvax_binary(s), encode_failures);
              if ((ts - t0) % 1'000'000'000 == 0) append_bytes(bytes, encode_bestpos_ascii(s), encode_failures);
              break;
            case GnssSpec::Format::kNmea:
              append_bytes(bytes, encode_gga(s), encode_failures);
              append_bytes(bytes, encode_rmc(s), encode_failures);
              append_bytes(bytes, encode_hdt(s), encode_failures);
              break;
          }
          ++rt->ins_samples;
          rt->gnss_file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
          if (options.live) live.push_back({ts, rt->gnss_udp.get(), std::move(bytes)});
        }
        if (rt->can) {
          // The CAN logger stamps frames on the agent's clock.
          const TimestampNs host_ns = t + static_cast<DurationNs>(std::llround(rt->spec->clock_offset_ms * 1e6));
          const Vehicle* v = agent_vehicle(rt->spec->id);
          const std::vector<can::CanFrame> frames =
              rt->can->poll(make_vehicle_signals(*v, rt->steering_ratio), host_ns);
          for (const can::CanFrame& f : frames) {
            rt->can_file << candump_line(f);
            ++rt->can_frames;
          }
          if (rt->can_udp) {
            // The frames of one instant in one datagram (more only past 1472 bytes), sent when the clock reads
            // their stamp: an agent stamping them at arrival sees its clock offset, as in can.log.
            auto datagrams = can::cannelloni::encode_datagrams(frames, rt->can_sequence);
            if (!datagrams) {
              ++can_encode_failures;
            } else {
              for (std::vector<std::uint8_t>& d : *datagrams) {
                live.push_back({host_ns, rt->can_udp.get(), std::move(d)});
              }
            }
          }
        }
      }
      if (urban) {
        urban->step(spec.step_s);
      } else {
        freeway_traffic->step(spec.step_s);
      }
    }

    // LiDAR: the agents in parallel (each has its own simulator and random stream).
    const auto simulate_agent = [&](AgentRuntime& rt) {
      rt.rotation = {};
      const auto offset_ns = static_cast<std::int64_t>(std::llround(rt.spec->clock_offset_ms * 1e6));
      std::map<ObjectId, std::uint32_t> hits;
      for (const LidarJob& job : rt.jobs) {
        RotationOutput o = rt.lidar->simulate(job.scene, job.motion, job.begin_ns, job.end_ns, offset_ns, rt.vehicle_id);
        for (const auto& [id, n] : o.hits_per_object) hits[id] += n;
        for (SimulatedPacket& p : o.packets) rt.rotation.packets.push_back(p);
      }
      rt.rotation.hits_per_object.assign(hits.begin(), hits.end());
      rt.jobs.clear();
    };
    if (threads > 1 && agents.size() > 1) {
      std::vector<std::future<void>> running;
      for (std::size_t i = 1; i < agents.size(); ++i) {
        running.push_back(std::async(std::launch::async, simulate_agent, std::ref(*agents[i])));
      }
      simulate_agent(*agents[0]);
      for (auto& f : running) f.get();
    } else {
      for (const auto& rt : agents) simulate_agent(*rt);
    }

    for (const auto& rt : agents) {
      const DurationNs host_offset =
          static_cast<DurationNs>(std::llround((rt->spec->clock_offset_ms + rt->spec->lidar.latency_ms) * 1e6));
      for (const SimulatedPacket& p : rt->rotation.packets) {
        const Status st = rt->lidar_pcap->write_udp(p.true_send_ns + host_offset, p.bytes);
        if (!st) throw IoError(rt->dir.string() + "/lidar.pcap: " + st.message());
        if (options.live) {
          live.push_back({p.true_send_ns, rt->lidar_udp.get(), std::vector<std::uint8_t>(p.bytes.begin(), p.bytes.end())});
        }
      }
      rt->lidar_packets += rt->rotation.packets.size();
    }
    for (TruthVehicleRow& r : rows) {
      std::string visible;
      for (const auto& rt : agents) {
        if (rt->vehicle_id == r.id) continue;
        const std::uint32_t n = rt->rotation.returns_of(r.id);
        if (n == 0) continue;
        if (!visible.empty()) visible += ';';
        visible += fmt::format("{}:{}", rt->spec->id, n);
      }
      r.visible_by = visible;
      if (r.object_class != ObjectClass::kPedestrian) seen.insert(r.id);  // vehicles (cyclists among them)
      write_text(truth_vehicles, truth_vehicles_csv(r) + "\n", out / "truth_vehicles.csv");
      ++summary.truth_rows;
    }
    // Every finished tick is on disk.
    truth_vehicles.flush();
    truth_agents.flush();
    for (const auto& rt : agents) {
      if (rt->lidar_pcap) (void)rt->lidar_pcap->flush();
      if (rt->gnss_file.is_open()) rt->gnss_file.flush();
      if (rt->can_file.is_open()) rt->can_file.flush();
    }

    if (sender) {
      std::stable_sort(live.begin(), live.end(), [](const LiveItem& a, const LiveItem& b) { return a.true_ns < b.true_ns; });
      sender->push(std::move(live));
    }
    if (!options.quiet && (k + 1) % 100 == 0) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      spdlog::info("simulated {:.0f} s of {:.0f} s ({:.1f} s wall)", static_cast<double>(k + 1) * 0.1, duration_s, wall);
    }
  }

  if (sender) summary.late_live_packets = sender->finish();
  summary.simulated_s = static_cast<double>(ticks) * 0.1;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.vehicles_seen = seen.size();
  if (freeway_traffic) {
    summary.lane_changes = freeway_traffic->stats().lane_changes;
    summary.merges = freeway_traffic->stats().merges;
  }
  if (urban) {
    summary.junction_passages = urban->stats().junction_passages;
    // Turn movements: one row per junction passage (the traffic engineer's count per approach).
    std::ofstream turns = open_output(out / "turn_movements.csv");
    turns << "vehicle_id,entered_s,left_s,approach_lanelet,exit_lanelet,turn\n";
    for (const TurnMovement& m : urban->movements()) {
      turns << fmt::format("{},{},{},{},{},{}\n", m.vehicle,
                           seconds_text(t0 + static_cast<DurationNs>(std::llround(m.entered_s * 1e9))),
                           seconds_text(t0 + static_cast<DurationNs>(std::llround(m.left_s * 1e9))), m.approach,
                           m.exit, turn_name(m.turn));
    }
    if (!turns) throw IoError("cannot write " + (out / "turn_movements.csv").string());
    // Signals: what each head showed, one row per change (the first at the start).
    std::ofstream lights = open_output(out / "signals.csv");
    lights << "time,signal_id,plan,phase,approach_lanelets,state\n";
    const auto& heads = urban->signals();
    std::vector<std::string> approaches(heads.size());  // each head's lanelet ids, ';'-separated
    for (std::size_t h = 0; h < heads.size(); ++h) {
      for (const std::uint32_t a : heads[h].approaches) {
        approaches[h] += (approaches[h].empty() ? "" : ";") + std::to_string(world.map().lanelets[a].id);
      }
    }
    std::vector<int> shown(heads.size(), -1);
    for (std::int64_t k = 0; k <= ticks; ++k) {  // at the truth's ticks
      const double t = static_cast<double>(k * kTickNs) * 1e-9;
      for (std::size_t h = 0; h < heads.size(); ++h) {
        const SignalState state = urban->signal_state(h, t);
        if (static_cast<int>(state) == shown[h]) continue;
        shown[h] = static_cast<int>(state);
        lights << fmt::format("{},{},{},{},{},{}\n", seconds_text(t0 + k * kTickNs),
                              heads[h].regulatory_element, heads[h].plan, heads[h].phase, approaches[h],
                              signal_state_name(state));
      }
    }
    if (!lights) throw IoError("cannot write " + (out / "signals.csv").string());
    if (urban->stats().red_entries > 0) {
      spdlog::warn("{} vehicles entered a junction past a red light", urban->stats().red_entries);
    }
  }
  for (const auto& rt : agents) {
    summary.lidar_packets += rt->lidar_packets;
    summary.ins_samples += rt->ins_samples;
    summary.can_frames += rt->can_frames;
  }
  if (encode_failures > 0) spdlog::warn("{} GNSS messages could not be encoded", encode_failures);
  if (can_encode_failures > 0) {
    spdlog::warn("{} CAN polls could not be sent as cannelloni datagrams", can_encode_failures);
  }

  write_manifest();
  return summary;
}

}  // namespace cooptraj::sim
