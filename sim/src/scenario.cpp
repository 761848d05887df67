#include "cooptraj/sim/scenario.hpp"

#include <algorithm>
#include <set>

#include "cooptraj/config/config.hpp"
#include "cooptraj/config/message_binds.hpp"

namespace cooptraj::sim {

void bind(config::Node& n, FreewaySpec& s) {
  n.optional("lanes", s.lanes, config::Range{1, 8});
  n.optional("lane_width_m", s.lane_width_m, config::Range{2.5, 5.0});
  n.optional("straight_in_m", s.straight_in_m, config::greater_than(0.0));
  n.optional("curve_radius_m", s.curve_radius_m, config::greater_than(0.0));
  n.optional("curve_angle_rad", s.curve_angle_rad, config::Range{-3.0, 3.0});
  n.optional("straight_out_m", s.straight_out_m, config::at_least(0.0));
  n.optional("start_heading_rad", s.start_heading_rad);
  n.optional("lanelet_length_m", s.lanelet_length_m, config::greater_than(0.0));
  n.optional("on_ramp", s.on_ramp);
  n.optional("ramp_entry_length_m", s.ramp_entry_length_m, config::greater_than(0.0));
  n.optional("ramp_angle_rad", s.ramp_angle_rad, config::Range{0.0, 0.5});
  n.optional("ramp_merge_start_m", s.ramp_merge_start_m, config::at_least(0.0));
  n.optional("acceleration_length_m", s.acceleration_length_m, config::greater_than(0.0));
  n.optional("taper_length_m", s.taper_length_m, config::greater_than(0.0));
  n.optional("elevation_m", s.elevation_m);
}

namespace {

const config::EnumNames<ObjectClass> kClassNames{{"unknown", ObjectClass::kUnknown},
                                                 {"car", ObjectClass::kCar},
                                                 {"truck", ObjectClass::kTruck},
                                                 {"pedestrian", ObjectClass::kPedestrian},
                                                 {"cyclist", ObjectClass::kCyclist}};

}  // namespace

void bind(config::Node& n, OriginSpec& s) {
  n.optional("latitude_deg", s.latitude_deg, config::Range{-80.0, 84.0});
  n.optional("longitude_deg", s.longitude_deg, config::Range{-180.0, 180.0});
  n.optional("altitude_m", s.altitude_m);
}

void bind(config::Node& n, RoadSpec& s) {
  n.optional("network", s.network);
  n.optional("freeway", s.freeway);
  n.optional("grade", s.grade, config::Range{-0.1, 0.1});
  n.optional("shoulder_width_m", s.shoulder_width_m, config::Range{0.0, 10.0});
}

void bind(config::Node& n, VehicleTypeSpec& s) {
  n.required("name", s.name);
  n.optional("class", s.object_class, kClassNames);
  n.optional("weight", s.weight, config::greater_than(0.0));
  n.optional("length_min_m", s.length_min_m, config::greater_than(0.0));
  n.optional("length_max_m", s.length_max_m, config::greater_than(0.0));
  n.optional("width_min_m", s.width_min_m, config::greater_than(0.0));
  n.optional("width_max_m", s.width_max_m, config::greater_than(0.0));
  n.optional("height_min_m", s.height_min_m, config::greater_than(0.0));
  n.optional("height_max_m", s.height_max_m, config::greater_than(0.0));
  n.optional("max_accel_mps2", s.max_accel_mps2, config::greater_than(0.0));
  n.optional("comfortable_decel_mps2", s.comfortable_decel_mps2, config::greater_than(0.0));
  n.optional("desired_speed_factor", s.desired_speed_factor, config::Range{0.3, 1.5});
  if (s.length_min_m > s.length_max_m) n.fail("length_min_m", "must not exceed length_max_m");
  if (s.width_min_m > s.width_max_m) n.fail("width_min_m", "must not exceed width_max_m");
  if (s.height_min_m > s.height_max_m) n.fail("height_min_m", "must not exceed height_max_m");
}

void bind(config::Node& n, DriverSpec& s) {
  n.optional("time_headway_s", s.time_headway_s, config::greater_than(0.0));
  n.optional("min_gap_m", s.min_gap_m, config::at_least(0.0));
  n.optional("accel_exponent", s.accel_exponent, config::greater_than(0.0));
  n.optional("politeness", s.politeness, config::Range{0.0, 1.0});
  n.optional("lane_change_threshold_mps2", s.lane_change_threshold_mps2, config::at_least(0.0));
  n.optional("safe_decel_mps2", s.safe_decel_mps2, config::greater_than(0.0));
  n.optional("keep_right_bias_mps2", s.keep_right_bias_mps2);
  n.optional("lane_change_duration_s", s.lane_change_duration_s, config::Range{1.0, 10.0});
  n.optional("decision_interval_s", s.decision_interval_s, config::Range{0.1, 10.0});
}

void bind(config::Node& n, SlowdownSpec& s) {
  n.required("at_s", s.at_s, config::at_least(0.0));
  n.optional("duration_s", s.duration_s, config::greater_than(0.0));
  n.optional("target_speed_mps", s.target_speed_mps, config::Range{0.0, 40.0});
  n.optional("lane", s.lane, config::Range{1, 9});
  n.optional("ahead_m", s.ahead_m, config::at_least(0.0));
}

void bind(config::Node& n, TrafficSpec& s) {
  n.optional("vehicles", s.vehicles, config::Range{0, 500});
  n.optional("window_behind_m", s.window_behind_m, config::at_least(0.0));
  n.optional("window_ahead_m", s.window_ahead_m, config::at_least(0.0));
  n.optional("desired_speed_min_mps", s.desired_speed_min_mps, config::Range{1.0, 45.0});
  n.optional("desired_speed_max_mps", s.desired_speed_max_mps, config::Range{1.0, 45.0});
  n.optional("ramp_interval_s", s.ramp_interval_s, config::at_least(0.0));
  n.optional("ramp_speed_mps", s.ramp_speed_mps, config::Range{1.0, 40.0});
  n.optional("types", s.types);
  n.optional("driver", s.driver);
  n.optional("slowdowns", s.slowdowns);
  if (s.desired_speed_min_mps > s.desired_speed_max_mps) {
    n.fail("desired_speed_min_mps", "must not exceed desired_speed_max_mps");
  }
}

void bind(config::Node& n, UrbanTrafficSpec& s) {
  n.optional("vehicles", s.vehicles, config::Range{0, 1000});
  n.optional("desired_speed_mps", s.desired_speed_mps, config::Range{1.0, 40.0});
  n.optional("desired_speed_spread", s.desired_speed_spread, config::Range{0.0, 0.5});
  n.optional("max_lateral_accel_mps2", s.max_lateral_accel_mps2, config::Range{0.5, 8.0});
  n.optional("max_accel_mps2", s.max_accel_mps2, config::Range{0.1, 5.0});
  n.optional("comfortable_decel_mps2", s.comfortable_decel_mps2, config::Range{0.1, 6.0});
  n.optional("time_headway_s", s.time_headway_s, config::Range{0.1, 5.0});
  n.optional("min_gap_m", s.min_gap_m, config::Range{0.5, 10.0});
  n.optional("spawn_gap_m", s.spawn_gap_m, config::Range{1.0, 200.0});
  n.optional("signals", s.signals);
  n.optional("signal_green_s", s.signal_green_s, config::Range{3.0, 300.0});
  n.optional("signal_amber_s", s.signal_amber_s, config::Range{1.0, 10.0});
  n.optional("signal_all_red_s", s.signal_all_red_s, config::Range{0.0, 30.0});
  n.optional("cyclists", s.cyclists, config::Range{0, 200});
  n.optional("cyclist_speed_mps", s.cyclist_speed_mps, config::Range{1.0, 12.0});
  n.optional("pedestrians", s.pedestrians, config::Range{0, 1000});
  n.optional("pedestrian_speed_mps", s.pedestrian_speed_mps, config::Range{0.3, 3.0});
  n.optional("sidewalk_offset_m", s.sidewalk_offset_m, config::Range{0.5, 10.0});
}

void bind(config::Node& n, LidarSpec& s) {
  n.optional("mount", s.mount);
  n.optional("rpm", s.rpm, config::Range{300.0, 1200.0});
  n.optional("phase_ms", s.phase_ms, config::Range{0.0, 99.0});
  n.optional("max_range_m", s.max_range_m, config::Range{1.0, 300.0});
  n.optional("range_noise_sigma_m", s.range_noise_sigma_m, config::Range{0.0, 1.0});
  n.optional("drop_probability", s.drop_probability, config::Range{0.0, 1.0});
  n.optional("latency_ms", s.latency_ms, config::Range{0.0, 1000.0});
  n.optional("udp_port", s.udp_port, config::Range<std::uint16_t>{1, 65535});
}

bool GnssDegradationSpec::in_outage(double run_s) const noexcept {
  return std::any_of(outages.begin(), outages.end(), [&](const IntervalSpec& i) { return i.contains(run_s); });
}

void bind(config::Node& n, IntervalSpec& s) {
  n.required("start_s", s.start_s, config::at_least(0.0));
  n.required("end_s", s.end_s, config::at_least(0.0));
  if (s.end_s <= s.start_s) n.fail("end_s", "must be after start_s");
}

void bind(config::Node& n, MultipathJumpSpec& s) {
  n.required("at_s", s.at_s, config::at_least(0.0));
  n.optional("duration_s", s.duration_s, config::greater_than(0.0));
  n.optional("east_m", s.east_m, config::Range{-100.0, 100.0});
  n.optional("north_m", s.north_m, config::Range{-100.0, 100.0});
  n.optional("up_m", s.up_m, config::Range{-100.0, 100.0});
}

void bind(config::Node& n, GnssDegradationSpec& s) {
  n.optional("outages", s.outages);
  n.optional("rtk_float", s.rtk_float);
  n.optional("rtk_float_sigma_m", s.rtk_float_sigma_m, config::Range{0.0, 50.0});
  n.optional("multipath", s.multipath);
}

void bind(config::Node& n, GnssSpec& s) {
  n.optional("format", s.format,
             {{"ins_csv", GnssSpec::Format::kInsCsv},
              {"novatel", GnssSpec::Format::kNovatel},
              {"nmea", GnssSpec::Format::kNmea}});
  n.optional("rate_hz", s.rate_hz, config::Range{1.0, 200.0});
  n.optional("position_sigma_m", s.position_sigma_m, config::Range{0.0, 50.0});
  n.optional("heading_sigma_deg", s.heading_sigma_deg, config::Range{0.0, 30.0});
  n.optional("float_from_s", s.float_from_s);
  n.optional("float_until_s", s.float_until_s);
  n.optional("float_position_sigma_m", s.float_position_sigma_m, config::Range{0.0, 50.0});
  n.optional("degradation", s.degradation);
  n.optional("udp_port", s.udp_port, config::Range<std::uint16_t>{1, 65535});
}

void bind(config::Node& n, CanSpec& s) {
  n.optional("enabled", s.enabled);
  n.optional("dbc", s.dbc);
  n.optional("mapping", s.mapping);
  n.optional("interface", s.interface);
  n.optional("rate_hz", s.rate_hz, config::Range{1.0, 1000.0});
  n.optional("udp_port", s.udp_port, config::Range<std::uint16_t>{1, 65535});
}

void bind(config::Node& n, AgentSpec& s) {
  n.required("id", s.id);
  const bool safe = !s.id.empty() && std::all_of(s.id.begin(), s.id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
  });
  if (!safe) n.fail("id", "must be non-empty and use only letters, digits, '_' and '-'");
  n.optional("kind", s.kind, {{"cav", AgentKind::kCav}, {"rsu", AgentKind::kRsu}});
  n.optional("lane", s.lane, config::Range{1, 9});
  n.optional("start_u_m", s.start_u_m, config::at_least(0.0));
  n.optional("desired_speed_mps", s.desired_speed_mps, config::Range{1.0, 45.0});
  n.optional("length_m", s.length_m, config::greater_than(0.0));
  n.optional("width_m", s.width_m, config::greater_than(0.0));
  n.optional("height_m", s.height_m, config::greater_than(0.0));
  n.optional("follow", s.follow);
  n.optional("follow_gap_m", s.follow_gap_m, config::greater_than(0.0));
  n.optional("follow_until_s", s.follow_until_s, config::at_least(0.0));
  n.optional("rsu_u_m", s.rsu_u_m, config::at_least(0.0));
  n.optional("rsu_offset_m", s.rsu_offset_m);
  n.optional("rsu_yaw_deg", s.rsu_yaw_deg, config::Range{-180.0, 180.0});
  n.optional("rsu_x_m", s.rsu_x_m);
  n.optional("rsu_y_m", s.rsu_y_m);
  n.optional("start_lanelet", s.start_lanelet, config::at_least<worldmodel::Id>(0));
  n.optional("clock_offset_ms", s.clock_offset_ms, config::Range{-10000.0, 10000.0});
  n.optional("lidar", s.lidar);
  n.optional("gnss", s.gnss);
  n.optional("can", s.can);
}

void bind(config::Node& n, ClutterSpec& s) {
  n.optional("trees", s.trees, config::Range{0, 2000});
  n.optional("buildings", s.buildings, config::Range{0, 500});
  n.optional("sign_posts", s.sign_posts, config::Range{0, 2000});
  n.optional("barriers", s.barriers, config::Range{0, 2000});
  n.optional("bins", s.bins, config::Range{0, 2000});
  n.optional("min_offset_m", s.min_offset_m, config::at_least(0.0));
  n.optional("max_offset_m", s.max_offset_m, config::greater_than(0.0));
  if (s.min_offset_m >= s.max_offset_m) n.fail("min_offset_m", "must be below max_offset_m");
}

void bind(config::Node& n, ScenarioSpec& s) {
  n.optional("name", s.name);
  n.optional("seed", s.seed);
  n.optional("duration_s", s.duration_s, config::Range{0.1, 3600.0});
  n.optional("start_time_ns", s.start_time_ns, config::at_least<TimestampNs>(0));
  n.optional("step_s", s.step_s, config::Range{0.001, 0.1});
  n.optional("origin", s.origin);
  n.optional("road", s.road);
  n.optional("traffic", s.traffic);
  n.optional("urban", s.urban);
  if (n.has("agents")) {
    n.required("agents", s.agents);
    // An empty list would silently become the default agents (finish()): refuse it.
    if (s.agents.empty()) {
      n.fail("agents", "is an empty list: a scenario needs at least one agent (leave the key out for the default "
                       "cav1, cav2 and rsu)");
    }
    // Each agent must name a unique id, and a followed agent must exist.
    std::set<std::string> ids;
    for (const AgentSpec& a : s.agents) {
      if (!ids.insert(a.id).second) n.fail("agents", "duplicate agent id '" + a.id + "'");
    }
    for (const AgentSpec& a : s.agents) {
      if (!a.follow.empty() && (ids.count(a.follow) == 0 || a.follow == a.id)) {
        n.fail("agents", "agent '" + a.id + "' follows unknown agent '" + a.follow + "'");
      }
      if (a.kind == AgentKind::kCav && s.road.network.empty() && a.lane > s.road.freeway.lanes) {
        n.fail("agents", "agent '" + a.id + "' starts in lane " + std::to_string(a.lane) + " of a " +
                             std::to_string(s.road.freeway.lanes) + "-lane road");
      }
    }
  }
  n.optional("clutter", s.clutter);
}

sim::FreewaySpec default_freeway_spec() {
  sim::FreewaySpec f;
  f.lanes = 3;
  f.lane_width_m = 3.7;
  f.straight_in_m = 1200;
  f.curve_radius_m = 800;
  f.curve_angle_rad = 0.5;
  f.straight_out_m = 1400;
  f.start_heading_rad = 0.3;
  f.on_ramp = true;
  f.ramp_entry_length_m = 150;
  f.ramp_angle_rad = 0.05;
  f.ramp_merge_start_m = 450;
  f.acceleration_length_m = 250;
  f.taper_length_m = 80;
  return f;
}

std::vector<VehicleTypeSpec> default_vehicle_types() {
  std::vector<VehicleTypeSpec> t(4);
  t[0] = {"car", ObjectClass::kCar, 6.0, 4.0, 5.0, 1.7, 1.9, 1.4, 1.6, 1.6, 2.0, 1.0};
  t[1] = {"suv", ObjectClass::kCar, 3.0, 4.6, 5.2, 1.9, 2.05, 1.7, 1.9, 1.4, 2.0, 1.0};
  t[2] = {"van", ObjectClass::kCar, 1.0, 5.0, 6.0, 2.0, 2.1, 2.0, 2.6, 1.2, 2.0, 0.95};
  t[3] = {"truck", ObjectClass::kTruck, 1.5, 8.0, 12.0, 2.4, 2.6, 3.0, 4.0, 0.8, 1.5, 0.85};
  return t;
}

std::vector<AgentSpec> default_agents(const std::filesystem::path& base_dir) {
  AgentSpec cav1;
  cav1.id = "cav1";
  cav1.lane = 2;
  cav1.start_u_m = 240;
  cav1.desired_speed_mps = 27;
  cav1.length_m = 4.7;
  cav1.width_m = 1.85;
  cav1.height_m = 1.45;
  cav1.lidar.mount = {1.3, 0, 1.85, 0, 0, 0};
  cav1.lidar.phase_ms = 0;
  cav1.clock_offset_ms = 3.0;
  cav1.gnss.format = GnssSpec::Format::kInsCsv;
  cav1.gnss.rate_hz = 100;
  cav1.can.dbc = config::resolve_path(base_dir, "../dbc/cooptraj_sim_tesla.dbc");
  cav1.can.mapping = config::resolve_path(base_dir, "../can/cav1_tesla.yaml");
  cav1.can.udp_port = 3101;

  AgentSpec cav2 = cav1;
  cav2.id = "cav2";
  cav2.start_u_m = cav1.start_u_m - 45;
  cav2.length_m = 4.9;
  cav2.width_m = 1.85;
  cav2.height_m = 1.48;
  cav2.follow = "cav1";
  cav2.follow_gap_m = 40;
  cav2.follow_until_s = 40;
  cav2.lidar.mount = {1.1, 0, 1.9, 0, 0, 0};
  cav2.lidar.phase_ms = 0;
  cav2.clock_offset_ms = -4.0;
  cav2.gnss.format = GnssSpec::Format::kNovatel;
  cav2.gnss.rate_hz = 20;
  cav2.gnss.udp_port = 3002;
  cav2.lidar.udp_port = 2369;
  cav2.can.dbc = config::resolve_path(base_dir, "../dbc/cooptraj_sim_ford.dbc");
  cav2.can.mapping = config::resolve_path(base_dir, "../can/cav2_ford.yaml");
  cav2.can.udp_port = 3102;

  AgentSpec rsu;
  rsu.id = "rsu";
  rsu.kind = AgentKind::kRsu;
  rsu.rsu_u_m = 560;
  rsu.rsu_offset_m = 22;
  rsu.lidar.mount = {0, 0, 5, 0, 0, 0};
  rsu.clock_offset_ms = 1.5;
  rsu.gnss.format = GnssSpec::Format::kNmea;
  rsu.gnss.rate_hz = 1;
  rsu.gnss.udp_port = 3003;
  rsu.lidar.udp_port = 2370;
  rsu.can.enabled = false;
  return {cav1, cav2, rsu};
}

namespace {

ScenarioSpec finish(ScenarioSpec s, const std::filesystem::path& base_dir) {
  if (s.traffic.types.empty()) s.traffic.types = default_vehicle_types();
  if (s.agents.empty()) s.agents = default_agents(base_dir);
  for (AgentSpec& a : s.agents) {
    if (a.kind != AgentKind::kCav) a.can.enabled = false;
    if (a.can.dbc.empty() || a.can.mapping.empty()) a.can.enabled = false;
  }
  return s;
}

}  // namespace

ScenarioSpec load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  return finish(config::load_file<ScenarioSpec>(path, {}, overrides), config::folder_of(path));
}

ScenarioSpec parse_scenario(std::string_view yaml, std::string_view source_name,
                            const std::filesystem::path& base_dir) {
  return finish(config::load_string<ScenarioSpec>(yaml, source_name, {}, {}, base_dir), base_dir);
}

}  // namespace cooptraj::sim
