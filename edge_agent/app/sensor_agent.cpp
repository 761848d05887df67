// The sensor agent: its threads (LiDAR, GNSS, CAN, detection, camera) and heartbeat.
// Inputs are opened in agent_sources.cpp, outputs in agent_outputs.cpp, the pacing
// of replays is replay_timeline.hpp, what the threads share is agent_state.hpp.

#include "sensor_agent.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include <spdlog/fmt/fmt.h>

#include "agent_outputs.hpp"
#include "agent_sources.hpp"
#include "agent_state.hpp"
#include "cooptraj/camera/camera.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can/vehicle_state.hpp"
#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/dds/dds.hpp"
#include "cooptraj/edge/detection_stage.hpp"
#include "cooptraj/edge/gnss_clock_offset.hpp"
#include "cooptraj/gnss/ego_state.hpp"
#include "cooptraj/lidar/deskew.hpp"
#include "cooptraj/sensor_bag/bag_sources.hpp"
#include "cooptraj/service/http_endpoint.hpp"
#include "cooptraj/service/service_notify.hpp"
#include "agent_metrics.hpp"
#include "replay_timeline.hpp"

namespace cooptraj::edge {
namespace {

namespace fs = std::filesystem;

/// Counter values at the previous heartbeat, for its rates.
struct Snapshot {
  std::uint64_t rotations = 0, ego = 0, can = 0, detections = 0, dropped = 0;
  TimestampNs at_ns = 0;
};

/// The running agent: sources, detector, DDS writers and what its threads share.
/// Everything is opened in the constructor, so a missing file or a bad setting
/// fails before anything is published.
class SensorAgent {
 public:
  /// `offline`: lossless and as fast as possible, refusing live inputs (process_agent_offline).
  /// Wall time (pacing, stamps of live inputs, the heartbeat) comes from `clock`, which must outlive the agent.
  SensorAgent(const EdgeAgentConfig& config, bool offline, const Clock& clock);
  /// Offline only: every fix, vehicle state and rotation also goes to `tap` (which must outlive run()); a rotation
  /// without a pose is not dropped but tapped. Set before run().
  void set_tap(AgentTap* tap) { tap_ = tap; }
  /// Runs the threads until the replay ended (live: until a stop signal), then
  /// lingers; everything goes to `output`, which must outlive the call.
  int run(AgentOutput& output);
  /// LiDAR rotations assembled and dropped so far.
  [[nodiscard]] std::uint64_t rotations() const { return counters_.rotations.load(); }
  [[nodiscard]] std::uint64_t rotations_dropped() const {
    return counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load();
  }

 private:
  void lidar_loop();      ///< packets -> rotations -> queue (drops whole rotations when detection is behind)
  void gnss_loop();       ///< samples -> ego states (published) + pose buffer
  /// Status: the clock offset measured on a live GNSS stream, when there is one.
  void report_clock_offset();
  void can_loop();        ///< frames -> vehicle states (at most one per publish_period)
  void detection_loop();  ///< rotation -> pose -> (deskew) -> boxes -> DetectionArray
  void camera_loop();     ///< frames -> JPEG -> published and recorded (until the other sources end)
  void send_status();     ///< one AgentStatus
  /// A surveyed agent's EgoState at `sensor_ns` / `receive_ns` (data time: once per status period).
  void publish_fixed_ego(TimestampNs sensor_ns, TimestampNs receive_ns);
  void log_summary();
  /// The timeline a source paces on: null for a live source.
  [[nodiscard]] ReplayTimeline* timeline_for(bool live) { return live ? nullptr : &timeline_; }
  [[nodiscard]] int replay_sources() const {
    return (lidar_live_ ? 0 : 1) + (gnss_source_ && !gnss_live_ ? 1 : 0) + (can_bus_ && !can_live_ ? 1 : 0);
  }

  const EdgeAgentConfig& config_;
  const SensorConfig& sc_;
  const Clock& clock_;
  app::StopToken stop_;  ///< this agent's threads stop on it (and on the process's stop signal)
  std::shared_ptr<spdlog::logger> logger_ = log::get("edge_agent");
  fs::path data_dir_;
  bool offline_;                      ///< process_agent_offline: no DDS, no waiting, no heartbeat
  bool lossless_;                     ///< speed 0 or offline: nothing is dropped, the sources wait instead
  geodesy::MapFrame map_frame_;
  Pose T_base_lidar_;
  lidar::VelodyneDecoder decoder_;
  lidar::RotationAssembler assembler_;
  std::unique_ptr<lidar_io::PacketSource> lidar_source_;
  bool lidar_live_;
  DetectionStage detector_;
  std::unique_ptr<GnssSampleSource> gnss_source_;
  bool gnss_live_;
  std::optional<Pose3D> fixed_T_map_body_;
  std::unique_ptr<can::DbcDatabase> dbc_;
  std::unique_ptr<can::VehicleStateMapper> mapper_;
  std::unique_ptr<can_io::CanBus> can_bus_;
  can::StampSource can_stamp_ = can::StampSource::kSensorElseReceive;  ///< sc_.can.stamp
  bool can_live_;
  AgentOutput* output_ = nullptr;      ///< set by run()
  AgentTap* tap_ = nullptr;            ///< set_tap(): the map builder's view (offline)
  std::unique_ptr<Recording> recording_;  ///< record: the raw sensor streams (not offline)
  std::unique_ptr<camera::Camera> camera_;  ///< camera section (not offline)
  std::atomic<bool> camera_stop_{false};
  std::atomic<std::uint64_t> camera_frames_{0};
  std::atomic<std::uint64_t> camera_failures_{0};
  AgentCounters counters_;
  SharedPoses poses_;
  dds::BoundedQueue<RotationJob> rotations_;
  std::atomic<bool> lidar_done_{false};
  std::atomic<bool> gnss_done_{false};
  std::atomic<bool> can_done_{false};
  std::atomic<bool> detection_done_{false};
  ReplayTimeline timeline_;
  TimestampNs next_fixed_ego_ns_ = 0;  ///< data time of the next fixed-pose EgoState
  std::mt19937_64 fault_rng_;          ///< fault.pose_noise (detection thread only)
  std::normal_distribution<double> pose_noise_{0.0, 1.0};
  AgentStatus heartbeat_;
  Snapshot previous_;
  std::mutex gnss_clock_mutex_;
  GnssClockOffset gnss_clock_;  ///< this machine's clock against the live GNSS stream's time
  bool clock_disagreement_logged_ = false;
};

/// A measured clock offset this far from the configured one is logged (once) [ns].
constexpr DurationNs kClockDisagreementNs = 50 * kNsPerMs;

SensorAgent::SensorAgent(const EdgeAgentConfig& config, bool offline, const Clock& clock)
    : config_(config),
      sc_(config.sensors),
      clock_(clock),
      data_dir_(config.source.data_dir),
      offline_(offline),
      lossless_(offline || config.source.speed <= 0),
      map_frame_(app::map_frame_config(config.map_frame)),
      T_base_lidar_(make_pose(config.agent.lidar_mount)),
      decoder_(make_decoder(sc_.lidar)),
      assembler_(assembler_config(sc_.lidar)),
      lidar_source_(open_lidar(sc_.lidar, data_dir_)),
      lidar_live_(sc_.lidar.input == LidarSection::Input::kUdp),
      detector_(sc_.detection),
      gnss_source_(sc_.gnss.input == GnssSection::Input::kNone ? nullptr : open_gnss(sc_.gnss, data_dir_)),
      gnss_live_(gnss_source_ && gnss_source_->live()),
      fixed_T_map_body_(fixed_pose_in_map(sc_.fixed_pose, map_frame_)),
      can_live_(sc_.can.input == CanSection::Input::kSocketCan || sc_.can.input == CanSection::Input::kUdp),
      poses_(pose_buffer_config(sc_.gnss), stop_),
      rotations_(sc_.lidar.queue_rotations),
      timeline_(offline ? 0.0 : config.source.speed, replay_sources(), offline ? 0 : config.source.start_at_ns, clock_,
                stop_) {
  if (sc_.can.input != CanSection::Input::kNone) {
    dbc_ = std::make_unique<can::DbcDatabase>(load_dbc(sc_.can.dbc));
    const auto mapping = config::load_file<can::VehicleStateConfig>(
        existing(sc_.can.mapping, "can.mapping"), sc_.can.mapping_section);
    mapper_ = std::make_unique<can::VehicleStateMapper>(mapping, *dbc_);
    can_stamp_ = sc_.can.stamp;
    if (sc_.can.input == CanSection::Input::kRosbag2) {
      can_bus_ = std::make_unique<sensor_bag::BagCanBus>(existing_bag(config::resolve_path(data_dir_, sc_.can.path), "can.path"),
                                                         sc_.can.topic);
    } else if (sc_.can.input == CanSection::Input::kLog) {
      can_io::LogBusConfig lc;
      lc.speed = 0.0;  // paced on the shared timeline instead
      can_bus_ = std::make_unique<can_io::LogBus>(existing(config::resolve_path(data_dir_, sc_.can.path), "can.path"), lc,
                                                  clock_);
    } else if (sc_.can.input == CanSection::Input::kUdp) {
      can_io::UdpCanConfig uc;
      uc.bind_address = sc_.can.bind_address;
      uc.port = static_cast<std::uint16_t>(sc_.can.port);
      uc.multicast_group = sc_.can.multicast_group;
      uc.interface = sc_.can.interface;
      can_bus_ = std::make_unique<can_io::UdpCanBus>(uc, clock_);
    } else {
      can_io::SocketCanConfig cc;
      cc.interface = sc_.can.interface;
      can_bus_ = std::make_unique<can_io::SocketCanBus>(cc, clock_);
    }
  }
  // The timeline counted the CAN log before it was opened: count it again.
  timeline_.set_participants(replay_sources());
  gnss_done_ = gnss_source_ == nullptr;
  can_done_ = can_bus_ == nullptr;

  if (offline_ && (lidar_live_ || gnss_live_ || can_live_)) {
    throw ConfigError("agent " + config.agent.id + ": offline processing needs recorded inputs, but " +
                      (lidar_live_  ? "lidar.input is udp"
                       : gnss_live_ ? "gnss.input is live"
                                    : "can.input is " + std::string(config::enum_name(kCanInputNames, sc_.can.input))) +
                      " (record the drive first, e.g. with the agent's record section)");
  }
  heartbeat_.header.agent_id = config.agent.id;
  heartbeat_.header.frame_id = "status";
  heartbeat_.agent_kind = config.agent.kind;
  heartbeat_.clock_offset_ns = sc_.clock_offset_ns;
  timeline_.set_skip(offline_ ? 0 : config.source.skip_ns);
  if (sc_.camera_enabled && !offline_) {
    camera::CameraConfig cc = sc_.camera;
    const bool device = cc.source.rfind("/dev/", 0) == 0 ||
                        (!cc.source.empty() && std::all_of(cc.source.begin(), cc.source.end(), ::isdigit));
    if (!device) cc.source = existing(config::resolve_path(data_dir_, cc.source), "camera.source").string();
    camera_ = std::make_unique<camera::Camera>(cc, clock_);
  }
  fault_rng_.seed(sc_.fault.seed);
  if (sc_.fault.pose_noise_m > 0 || sc_.fault.pose_noise_deg > 0 || sc_.fault.extra_latency_ns > 0) {
    logger_->warn("fault injection: pose noise {:.2f} m / {:.2f} deg, extra latency {:.0f} ms", sc_.fault.pose_noise_m,
                  sc_.fault.pose_noise_deg, static_cast<double>(sc_.fault.extra_latency_ns) * 1e-6);
  }
  // Last: the bag directory is created only once every source opened.
  if (!offline_ && !sc_.record.directory.empty()) {
    sensor_bag::SensorRecorderConfig rc;
    rc.directory = sc_.record.directory;
    rc.topic_prefix = sc_.record.topic_prefix.empty() ? "/" + config.agent.id : sc_.record.topic_prefix;
    rc.split.max_bag_size_bytes = sc_.record.max_bag_size_bytes;
    rc.split.max_bag_duration_ns = sc_.record.max_bag_duration_ns;
    rc.lidar_frame_id = config.agent.lidar_frame_id;
    recording_ = std::make_unique<Recording>(std::make_unique<sensor_bag::SensorRecorder>(rc));
    if (gnss_source_) gnss_source_->record_to(recording_.get(), clock_);
    logger_->info("recording the raw sensor streams to {} ({}, {}, {})", rc.directory.string(),
                  (*recording_)->lidar_topic(), (*recording_)->gnss_topic(), (*recording_)->can_topic());
  }
}

int SensorAgent::run(AgentOutput& output) {
  output_ = &output;
  logger_->info("agent {} ({}) on {}: lidar {}, gnss {}, can {}", config_.agent.id,
                config::enum_name(kAgentKindNames, config_.agent.kind),
                output.describe(), lidar_source_->describe(),
                gnss_source_ ? gnss_source_->describe() : std::string("fixed pose"),
                can_bus_ ? can_bus_->name() : std::string("none"));
  const auto wait_step = std::chrono::milliseconds(20);
  for (DurationNs waited = 0; !offline_ && output.matched_readers() == 0 && waited < config_.wait_for_subscribers_ns;
       waited += std::chrono::nanoseconds(wait_step).count()) {
    if (stop_.sleep_for(wait_step)) return exit_code::kOk;
  }
  if (!offline_ && output.matched_readers() == 0) {
    logger_->warn("no subscriber to {} yet; publishing anyway", sc_.topics.detections);
  }
  previous_.at_ns = clock_.now_ns();
  std::thread lidar_thread([this] { lidar_loop(); });
  std::thread gnss_thread;
  if (gnss_source_) gnss_thread = std::thread([this] { gnss_loop(); });
  if (!gnss_source_ && tap_) tap_->gnss_done();
  if (!can_bus_ && tap_) tap_->can_done();
  std::thread can_thread;
  if (can_bus_) can_thread = std::thread([this] { can_loop(); });
  std::thread detection_thread([this] { detection_loop(); });
  std::thread camera_thread;
  if (camera_) camera_thread = std::thread([this] { camera_loop(); });

  // Heartbeat on this thread until the replay has ended (live: until stopped).
  const bool live = lidar_live_ || gnss_live_ || can_live_;
  TimestampNs next_status_ns = clock_.now_ns();
  if (offline_) {  // every source ends on its own; several agents may run in one process
    lidar_thread.join();
    if (gnss_thread.joinable()) gnss_thread.join();
    if (can_thread.joinable()) can_thread.join();
    detection_thread.join();
    log_summary();
    if (decoder_.stats().data_packets == 0) {
      throw IoError("lidar.path: no Velodyne data packet decoded from " + lidar_source_->describe());
    }
    return exit_code::kOk;
  }
  TimestampNs next_commit_ns = clock_.now_ns() + sc_.record.commit_interval_ns;
  // /healthz and /metrics (metrics.port): a snapshot of the counters each second, health over 5 s.
  service::StatusBoard status_board;
  std::deque<AgentCountersSnapshot> recent{snapshot(counters_, 0)};  // one a second, the oldest 5 s ago
  const std::unique_ptr<service::HttpEndpoint> metrics_endpoint =
      service::serve_status(config_.metrics.address, config_.metrics.port, status_board);
  if (metrics_endpoint) {
    logger_->info("health and metrics on {}/healthz, {}/metrics", metrics_endpoint->url(), metrics_endpoint->url());
  }
  TimestampNs next_metrics_ns = clock_.now_ns() + kNsPerSecond;
  service::ServiceNotifier notifier;  // systemd Type=notify: up once every source runs
  notifier.ready("agent " + config_.agent.id + ": publishing on " + output.describe());
  while (!stop_.requested()) {
    notifier.alive();
    if (metrics_endpoint && clock_.now_ns() >= next_metrics_ns) {
      const AgentCountersSnapshot now = snapshot(counters_, rotations_.size());
      recent.push_back(now);
      if (recent.size() > 6) recent.pop_front();
      const double window_s = static_cast<double>(recent.size() - 1);
      status_board.set(recent.size() < 6 ? service::Health{} : agent_health(recent.front(), now, window_s, lidar_live_),
                       agent_metrics_text(config_.agent.id, now));
      next_metrics_ns += kNsPerSecond;
    }
    if (!live && detection_done_ && gnss_done_ && can_done_) break;
    if (clock_.now_ns() >= next_status_ns) {
      send_status();
      next_status_ns += config_.status_period_ns;
    }
    if (recording_ && clock_.now_ns() >= next_commit_ns) {  // bounds what a crash loses
      recording_->check((*recording_)->commit());
      next_commit_ns += sc_.record.commit_interval_ns;
    }
    stop_.sleep_for(std::chrono::milliseconds(20));
  }
  // The replay is over: stop the threads still reading.
  notifier.stopping();
  camera_stop_ = true;
  if (camera_thread.joinable()) camera_thread.join();
  const bool stop_requested = stop_.requested();
  if (!stop_requested) stop_.request();
  lidar_thread.join();
  if (gnss_thread.joinable()) gnss_thread.join();
  if (can_thread.joinable()) can_thread.join();
  detection_thread.join();
  if (recording_) {
    recording_->check((*recording_)->close());
    const auto rs = (*recording_)->stats();
    logger_->info("recorded {}: {} scans ({} packets, {} not recordable), {} GNSS chunks ({} bytes), {} CAN frames "
                  "({} not recordable), {} camera images{}",
                  (*recording_)->directory().string(), rs.lidar_scans, rs.lidar_packets, rs.lidar_not_recordable,
                  rs.gnss_chunks, rs.gnss_bytes, rs.can_frames, rs.can_not_recordable, rs.camera_images,
                  rs.first_error ? "" : "; stopped: " + rs.first_error.message());
  }
  send_status();
  log_summary();
  if (!stop_requested && config_.linger_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(config_.linger_ns));
  if (decoder_.stats().data_packets == 0 && !lidar_live_) {
    throw IoError("lidar.path: no Velodyne data packet decoded from " + lidar_source_->describe());
  }
  return exit_code::kOk;
}

void SensorAgent::lidar_loop() {
  log::RateLimitedLogger warn(logger_);
  std::vector<lidar::LidarPoint> points;
  std::vector<lidar::Rotation> done;
  std::uint64_t last_kernel_drops = 0;
  TimestampNs last_packet_ns = 0;
  auto enqueue = [&](lidar::Rotation&& r, TimestampNs receive_ns) {
    counters_.rotations.fetch_add(1);
    if (sc_.lidar.complete_only && !r.complete) {
      counters_.rotations_partial_skipped.fetch_add(1);
      return;
    }
    if (lossless_) {
      while (rotations_.size() >= sc_.lidar.queue_rotations && !stop_.requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    if (!rotations_.push(RotationJob{std::move(r), receive_ns})) {
      counters_.rotations_dropped_queue.fetch_add(1);
      warn.warn("detection is behind: dropped a whole rotation ({} so far)", counters_.rotations_dropped_queue.load());
    }
  };
  const PacedSource<lidar_io::RawPacket> source{
      .next = [this] { return lidar_source_->next(); },
      .ended = [this] { return lidar_source_->finished(); },
      .stamp = [](const lidar_io::RawPacket& p) { return std::optional(p.stamp_ns); }};
  run_paced(source, timeline_for(lidar_live_), stop_, [&](lidar_io::RawPacket& packet) {
    counters_.lidar_packets.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_lidar_packet(packet));
    points.clear();
    const Status s = decoder_.decode(packet.bytes, packet.stamp_ns, points);
    if (!s) {
      counters_.lidar_bad_packets.fetch_add(1);
      warn.warn("{}: packet at {} ns rejected: {}", lidar_source_->describe(), packet.stamp_ns, s.to_string());
    }
    assembler_.add(points, done);
    if (recording_ && !done.empty()) recording_->check((*recording_)->end_scan(done.front().cloud.stamp_ns));
    for (auto& r : done) enqueue(std::move(r), packet.stamp_ns);
    done.clear();
    last_packet_ns = packet.stamp_ns;
    const lidar_io::PacketSourceStats ss = lidar_source_->stats();
    counters_.lidar_source_errors.store(ss.truncated + ss.errors + ss.damaged_records);
    const auto drops = ss.dropped;
    if (drops > last_kernel_drops) {
      counters_.lidar_kernel_drops.store(drops);
      last_kernel_drops = drops;
    }
  });
  // The last partial rotation: on the recording's timeline when replaying (a wall-clock stamp would
  // pull a data-clock server to the present), at its arrival when live.
  if (auto last = assembler_.flush(); last && !stop_.requested()) {
    enqueue(std::move(*last), lidar_live_ || last_packet_ns == 0 ? clock_.now_ns() : last_packet_ns);
  }
  const lidar_io::PacketSourceStats ss = lidar_source_->stats();
  counters_.lidar_source_errors.store(ss.truncated + ss.errors + ss.damaged_records);
  if (const std::string reason = lidar_source_->end_reason(); !reason.empty()) {
    // A file cut inside a record (or a read error) ends the recording there: say so, or half a drive vanishes
    // behind a normal summary. (Damaged records are passed over by the reader and counted in the summary.)
    const std::string message = fmt::format("{}: reading stopped after {} packets, the rest is not read: {}",
                                            lidar_source_->describe(), ss.packets, reason);
    logger_->error("{}", message);
    if (tap_) tap_->lidar_stopped(message);
  }
  lidar_done_ = true;
}

void SensorAgent::gnss_loop() {
  log::RateLimitedLogger warn(logger_);
  gnss::EgoStateConfig ec;
  ec.stamp = sc_.gnss.stamp;
  ec.agent_id = config_.agent.id;
  gnss::EgoStateBuilder builder(ec, map_frame_);
  std::optional<TimestampNs> last_ego_ns;
  const PacedSource<gnss::GnssSample> source{
      .next = [this] { return gnss_source_->next(); },
      .ended = [this] { return gnss_source_->ended(); },
      .stamp = [](const gnss::GnssSample& s) { return sample_stamp(s); },
      // Skipping into the recording, GNSS starts a second early: the first rotations need poses from before.
      .lead_ns = kNsPerSecond};
  run_paced(source, timeline_for(gnss_live_), stop_, [&](const gnss::GnssSample& sample) {
    counters_.gnss_samples.fetch_add(1);
    if (sample.has_receive_time && sample.has_sensor_time) {
      std::lock_guard lock(gnss_clock_mutex_);
      gnss_clock_.add(sample.receive_stamp_ns, sample.sensor_stamp_ns);
    }
    counters_.gnss_problems.store(gnss_source_->problems());
    auto out = builder.add(sample);
    if (!out) return;  // auxiliary message, merged into the next position
    if (!out->is_ok()) {
      counters_.gnss_bad.fetch_add(1);
      warn.warn("{}: {} sample rejected: {}", gnss_source_->describe(), sample.message, out->status().to_string());
      return;
    }
    const gnss::EgoOutput& e = out->value();
    // Receivers send several position logs per epoch (INSPVAX + BESTPOS):
    // the first of an epoch is used, the rest are expected and skipped
    // quietly; a stamp going back is bad input.
    if (last_ego_ns && e.stamp_ns <= *last_ego_ns) {
      if (e.stamp_ns == *last_ego_ns) {
        counters_.pose_duplicates.fetch_add(1);
      } else {
        counters_.poses_rejected.fetch_add(1);
        warn.warn("{}: {} at {} ns is older than the last fix ({} ns): skipped", gnss_source_->describe(),
                  e.source_message, e.stamp_ns, *last_ego_ns);
      }
      return;
    }
    last_ego_ns = e.stamp_ns;
    if (const Status s = output_->ego_state(e.state, e.stamp_ns); s) {
      counters_.ego_published.fetch_add(1);
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("ego state publish failed: {}", s.to_string());
    }
    if (!e.has_map_pose || !e.has_heading) return;
    if (tap_) tap_->fix(e.stamp_ns, to_pose3d(e.T_map_body), e.state);
    if (const Status s = poses_.add(e.stamp_ns, to_pose3d(e.T_map_body), lossless_); !s) {
      counters_.poses_rejected.fetch_add(1);
      warn.warn("{}: pose not buffered: {}", gnss_source_->describe(), s.to_string());
    }
  });
  counters_.gnss_problems.store(gnss_source_->problems());
  poses_.producer_done();
  if (tap_) tap_->gnss_done();
  gnss_done_ = true;
}

void SensorAgent::can_loop() {
  log::RateLimitedLogger warn(logger_);
  const can::DbcDecoder can_decoder(*dbc_);
  std::optional<TimestampNs> last_published_ns;
  std::uint32_t sequence = 0;
  const PacedSource<can::CanFrame> source{
      .next = [&]() -> std::optional<can::CanFrame> {
        auto r = can_bus_->receive(100 * kNsPerMs);
        counters_.can_rejected.store(can_bus_->counters().rejected);
        if (r) return std::move(r.value());
        if (r.status().code() != StatusCode::kUnavailable) {
          counters_.can_bad.fetch_add(1);
          warn.warn("{}: {}", can_bus_->name(), r.status().to_string());
        }
        return std::nullopt;
      },
      .ended = [this] { return can_bus_->at_end(); },
      .stamp = [](const can::CanFrame& f) { return std::optional(f.receive_stamp_ns); }};
  run_paced(source, timeline_for(can_live_), stop_, [&](const can::CanFrame& frame) {
    counters_.can_frames.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_can_frame(frame));
    const auto stamp = can::select_stamp(can_stamp_, frame.sensor_stamp_ns, frame.receive_stamp_ns);
    if (!stamp || frame.error) return;
    const auto decoded = can_decoder.decode(frame);
    if (!decoded) {
      if (decoded.status().code() != StatusCode::kNotFound) counters_.can_bad.fetch_add(1);
      return;
    }
    if (!mapper_->update(*decoded, stamp, frame.receive_stamp_ns) || !mapper_->has_speed()) return;
    if (last_published_ns && *stamp - *last_published_ns < sc_.can.publish_period_ns) return;
    VehicleState state = mapper_->state();
    state.header.agent_id = config_.agent.id;
    state.header.sequence_number = sequence++;
    if (tap_) tap_->vehicle_state(state);
    if (const Status s = output_->vehicle_state(state, state.header.sensor_stamp_ns); s) {
      counters_.vehicle_published.fetch_add(1);
      last_published_ns = *stamp;
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("vehicle state publish failed: {}", s.to_string());
    }
  });
  counters_.can_rejected.store(can_bus_->counters().rejected);
  if (tap_) tap_->can_done();
  can_done_ = true;
}

void SensorAgent::detection_loop() {
  log::RateLimitedLogger warn(logger_);
  std::uint32_t sequence = 0;
  while (!stop_.requested()) {
    if (!rotations_.wait(std::chrono::milliseconds(50))) {
      if (lidar_done_ && rotations_.size() == 0) break;
      continue;
    }
    std::optional<RotationJob> job = rotations_.pop();
    if (!job) continue;
    lidar::PointCloud& cloud = job->rotation.cloud;
    const TimestampNs stamp_ns = cloud.stamp_ns;
    const TimestampNs gnss_ns = stamp_ns - sc_.clock_offset_ns;
    Pose3D T_map_body;
    if (fixed_T_map_body_) {
      T_map_body = *fixed_T_map_body_;
    } else {
      Result<Pose3D> p = poses_.wait_and_lookup(gnss_ns, sc_.gnss.wait_for_pose_ns);
      poses_.trim_before(gnss_ns - 2 * kNsPerSecond);  // also after an outage: the GNSS thread must not wait on a full buffer
      if (!p && tap_) {  // the map builder bridges outages on odometry: it needs every rotation
        const detection::DetectionResult result = detector_.detect(cloud);
        tap_->rotation(cloud, result.boxes, gnss_ns);
        continue;
      }
      if (!p) {
        counters_.rotations_dropped_no_pose.fetch_add(1);
        warn.warn("rotation at {} ns dropped: {}", stamp_ns, p.status().message());
        continue;
      }
      T_map_body = *p;
    }
    if (sc_.fault.pose_noise_m > 0 || sc_.fault.pose_noise_deg > 0) {  // robustness runs: a poor localisation
      T_map_body.x += pose_noise_(fault_rng_) * sc_.fault.pose_noise_m;
      T_map_body.y += pose_noise_(fault_rng_) * sc_.fault.pose_noise_m;
      T_map_body.yaw += pose_noise_(fault_rng_) * gnss::deg_to_rad(sc_.fault.pose_noise_deg);
    }
    const Pose T_map_lidar = make_pose(T_map_body) * T_base_lidar_;
    if (sc_.lidar.deskew && !fixed_T_map_body_) {
      // Ego motion over the next 50 ms, in the LiDAR frame at the stamp.
      constexpr DurationNs kDt = 50 * kNsPerMs;
      // Waits (at most wait_for_pose) for GNSS to cover that instant rather than
      // extrapolating: the result depends on the data only, so a replay of the
      // recording reproduces the live detections (and a lossless replay is deterministic).
      if (Result<Pose3D> later = poses_.wait_and_lookup(gnss_ns + kDt, sc_.gnss.wait_for_pose_ns); later) {
        const Pose T_lidar0_lidar1 = T_map_lidar.inverse() * (make_pose(*later) * T_base_lidar_);
        lidar::deskew(cloud, lidar::ego_motion_between(T_lidar0_lidar1, to_seconds(kDt)), stamp_ns);
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    detection::DetectionResult result = detector_.detect(cloud);
    const auto took_ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count());
    counters_.detect_ns_total.fetch_add(took_ns);
    for (std::uint64_t m = counters_.detect_ns_max.load(); took_ns > m && !counters_.detect_ns_max.compare_exchange_weak(m, took_ns);) {
    }
    if (tap_) tap_->rotation(cloud, result.boxes, gnss_ns);  // after the timing: the tap's work is not detection
    DetectionArray msg;
    msg.header.agent_id = config_.agent.id;
    msg.header.sensor_stamp_ns = stamp_ns;
    msg.header.receive_stamp_ns = job->receive_ns + sc_.fault.extra_latency_ns;
    msg.header.frame_id = config_.agent.lidar_frame_id;
    msg.header.sequence_number = sequence++;
    msg.sensor_pose = to_pose3d(T_map_lidar);
    msg.boxes = std::move(result.boxes);
    if (const Status s = output_->detections(msg, stamp_ns); s) {
      counters_.detections_published.fetch_add(1);
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("detections publish failed: {}", s.to_string());
    }
    // A fixed-pose agent has no GNSS stream: its EgoState follows the data time.
    if (fixed_T_map_body_ && stamp_ns >= next_fixed_ego_ns_) {
      publish_fixed_ego(stamp_ns, job->receive_ns);
      next_fixed_ego_ns_ = stamp_ns + config_.status_period_ns;
    }
  }
  poses_.consumer_done();
  detection_done_ = true;
}

void SensorAgent::camera_loop() {
  log::RateLimitedLogger warn(logger_);
  std::uint32_t sequence = 0;
  while (!camera_stop_ && !stop_.requested() && !camera_->at_end()) {
    Result<camera::CameraFrame> frame = camera_->read();
    if (!frame) continue;  // counted by the camera (end of file, a failed grab, no sensor stamp)
    Result<CompressedImage> image = camera_->compress(*frame);
    if (!image) {
      camera_failures_.fetch_add(1);
      warn.warn("camera frame {} not encoded: {}", frame->index, image.status().to_string());
      continue;
    }
    image->header.agent_id = config_.agent.id;
    image->header.sequence_number = sequence++;
    camera_frames_.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_image(*image));
    if (const Status s = output_->image(*image, image->header.sensor_stamp_ns); !s) {
      counters_.publish_failures.fetch_add(1);
      warn.warn("camera image publish failed: {}", s.to_string());
    }
  }
}

void SensorAgent::send_status() {
  const TimestampNs now_ns = clock_.now_ns();
  const double window_s = std::max(1e-9, to_seconds(now_ns - previous_.at_ns));
  Snapshot now;
  now.at_ns = now_ns;
  now.rotations = counters_.rotations.load();
  now.ego = counters_.ego_published.load();
  now.can = counters_.can_frames.load();
  now.detections = counters_.detections_published.load();
  now.dropped = counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load();
  const auto rate = [&](std::uint64_t a, std::uint64_t b) { return static_cast<float>(static_cast<double>(a - b) / window_s); };
  heartbeat_.header.sensor_stamp_ns = now_ns;
  heartbeat_.header.receive_stamp_ns = now_ns;
  ++heartbeat_.header.sequence_number;
  heartbeat_.lidar_rate_hz = rate(now.rotations, previous_.rotations);
  heartbeat_.gnss_rate_hz = rate(now.ego, previous_.ego);
  heartbeat_.can_rate_hz = rate(now.can, previous_.can);
  heartbeat_.detection_rate_hz = rate(now.detections, previous_.detections);
  heartbeat_.packets_received = counters_.lidar_packets.load();
  heartbeat_.packets_dropped = counters_.lidar_kernel_drops.load();
  heartbeat_.decode_errors = counters_.lidar_bad_packets.load() + counters_.lidar_source_errors.load() +
                            counters_.gnss_bad.load() + counters_.gnss_problems.load() + counters_.poses_rejected.load() + counters_.can_bad.load() +
                            counters_.can_rejected.load();
  heartbeat_.frames_dropped = now.dropped;
  const bool gnss_silent = gnss_source_ && !gnss_done_ && now.ego == previous_.ego;
  const bool recording_failed = recording_ && recording_->failed();
  heartbeat_.health =
      (now.dropped > previous_.dropped || gnss_silent || recording_failed) ? Health::kDegraded : Health::kOk;
  const std::uint64_t detected = std::max<std::uint64_t>(1, now.detections);
  heartbeat_.message = fmt::format("detect {:.1f} ms mean, {:.1f} ms max; dropped {} (queue {}, no pose {})",
                                  static_cast<double>(counters_.detect_ns_total.load()) / 1e6 / static_cast<double>(detected),
                                  static_cast<double>(counters_.detect_ns_max.load()) / 1e6, now.dropped,
                                  counters_.rotations_dropped_queue.load(), counters_.rotations_dropped_no_pose.load());
  if (gnss_silent) heartbeat_.message += "; no GNSS in this period";
  report_clock_offset();
  if (recording_failed) heartbeat_.message += "; raw sensor recording stopped";
  if (const Status s = output_->status(heartbeat_, now_ns); !s) logger_->warn("status publish failed: {}", s.to_string());
  previous_ = now;
}

void SensorAgent::report_clock_offset() {
  std::optional<DurationNs> offset_ns, latency_ns;
  {
    std::lock_guard lock(gnss_clock_mutex_);
    offset_ns = gnss_clock_.offset_ns();
    latency_ns = gnss_clock_.latency_ns();
  }
  if (!offset_ns) return;  // no live GNSS stream: the configured offset stands
  heartbeat_.clock_offset_ns = *offset_ns;
  heartbeat_.clock_offset_source = ClockOffsetSource::kGnss;
  heartbeat_.gnss_latency_ns = latency_ns.value_or(-1);
  heartbeat_.message += fmt::format("; clock {:+.1f} ms against GNSS time (measured; clock_offset {:+.1f} ms), GNSS "
                                    "latency {:.1f} ms",
                                    static_cast<double>(*offset_ns) * 1e-6,
                                    static_cast<double>(sc_.clock_offset_ns) * 1e-6,
                                    static_cast<double>(heartbeat_.gnss_latency_ns) * 1e-6);
  if (!clock_disagreement_logged_ && std::abs(*offset_ns - sc_.clock_offset_ns) > kClockDisagreementNs) {
    clock_disagreement_logged_ = true;
    logger_->warn("this machine's clock is {:+.1f} ms off GNSS time ({}), but clock_offset is {:+.1f} ms: check the "
                  "time synchronisation (PTP/NTP from the GNSS receiver) or the config",
                  static_cast<double>(*offset_ns) * 1e-6, gnss_source_->describe(),
                  static_cast<double>(sc_.clock_offset_ns) * 1e-6);
  }
}

void SensorAgent::publish_fixed_ego(TimestampNs sensor_ns, TimestampNs receive_ns) {
  {
    EgoState ego;
    ego.header.agent_id = config_.agent.id;
    ego.header.sequence_number = static_cast<std::uint32_t>(counters_.ego_published.load());
    ego.header.sensor_stamp_ns = sensor_ns;
    ego.header.receive_stamp_ns = receive_ns;
    ego.header.frame_id = "map";
    ego.latitude_deg = sc_.fixed_pose.position.latitude_deg;
    ego.longitude_deg = sc_.fixed_pose.position.longitude_deg;
    ego.altitude_m = sc_.fixed_pose.position.altitude_m;
    if (auto utm = geodesy::try_to_utm(sc_.fixed_pose.position); utm) {
      ego.utm_x = utm->easting_m;
      ego.utm_y = utm->northing_m;
      ego.utm_z = utm->altitude_m;
      ego.utm_zone = utm->zone;
      ego.utm_north = utm->north;
    }
    ego.roll = gnss::deg_to_rad(sc_.fixed_pose.roll_deg);
    ego.pitch = gnss::deg_to_rad(sc_.fixed_pose.pitch_deg);
    ego.yaw = gnss::deg_to_rad(sc_.fixed_pose.yaw_deg);
    ego.fix_quality = FixQuality::kRtkFixed;
    if (output_->ego_state(ego, sensor_ns)) counters_.ego_published.fetch_add(1);
  }
}

void SensorAgent::log_summary() {
  const auto& ds = decoder_.stats();
  const auto ps = poses_.stats();
  const std::uint64_t published = counters_.detections_published.load();
  logger_->info(
      "lidar: {} packets ({} rejected, {} kernel drops), {} rotations, {} detection arrays; dropped {} rotations "
      "(queue full {}, no pose {}), {} partial skipped; detection {:.1f} ms mean, {:.1f} ms max",
      counters_.lidar_packets.load(), ds.rejected_packets, counters_.lidar_kernel_drops.load(),
      counters_.rotations.load(), published,
      counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load(),
      counters_.rotations_dropped_queue.load(), counters_.rotations_dropped_no_pose.load(),
      counters_.rotations_partial_skipped.load(),
      static_cast<double>(counters_.detect_ns_total.load()) / 1e6 / static_cast<double>(std::max<std::uint64_t>(1, published)),
      static_cast<double>(counters_.detect_ns_max.load()) / 1e6);
  logger_->info("gnss: {} samples, {} ego states, {} rejected fixes, {} decode problems, {} repeated epochs skipped, {} "
                "out-of-order fixes; poses {} buffered, {} non-finite, {} evicted; lookups {} interpolated, {} "
                "extrapolated, {} too new, {} too old, {} in gaps",
                counters_.gnss_samples.load(), counters_.ego_published.load(), counters_.gnss_bad.load(),
                counters_.gnss_problems.load(), counters_.pose_duplicates.load(),
                counters_.poses_rejected.load() + ps.out_of_order + ps.duplicates, ps.added, ps.non_finite,
                ps.evicted, ps.interpolated, ps.extrapolated, ps.too_new, ps.too_old, ps.gaps);
  // Recordings read on past damaged records (the capture reader scans to the next valid one): say how much.
  const lidar_io::PacketSourceStats ls = lidar_source_->stats();
  if (ls.damaged_records > 0) {
    logger_->warn("lidar: {} damaged records in {} passed over ({} bytes skipped)", ls.damaged_records,
                  lidar_source_->describe(), ls.skipped_bytes);
  }
  if (gnss_source_) {
    if (const gnss_io::SourceDamage gd = gnss_source_->damage(); gd.damaged_records > 0) {
      logger_->warn("gnss: {} damaged records in {} passed over ({} bytes skipped)", gd.damaged_records,
                    gnss_source_->describe(), gd.skipped_bytes);
    }
  }
  if (can_bus_) {
    const auto cc = can_bus_->counters();
    logger_->info("can: {} frames, {} rejected, {} bad, {} lost datagrams; {} vehicle states",
                  counters_.can_frames.load(), cc.rejected, counters_.can_bad.load(), cc.lost_datagrams,
                  counters_.vehicle_published.load());
  }
  if (camera_) {
    const auto& k = camera_->counters();
    logger_->info("camera: {} frames, {} images published, {} read failures, {} encode failures",
                  k.frames, camera_frames_.load(), k.read_failures, camera_failures_.load());
  }
}

}  // namespace

int run_sensor_agent(const EdgeAgentConfig& config) {
  const SystemClock clock;
  SensorAgent agent(config, /*offline=*/false, clock);  // opens every source first: errors before DDS
  const std::unique_ptr<AgentOutput> output = make_dds_output(config);
  return agent.run(*output);
}

AgentRecording process_agent_offline(const EdgeAgentConfig& config) {
  const SystemClock clock;
  SensorAgent agent(config, /*offline=*/true, clock);
  MemoryAgentOutput output(config.agent.id);
  agent.run(output);
  AgentRecording recording = output.take();
  recording.rotations = agent.rotations();
  recording.rotations_dropped = agent.rotations_dropped();
  return recording;
}

std::uint64_t tap_agent_offline(const EdgeAgentConfig& config, AgentTap& tap) {
  /// Drops what the agent publishes: the tap has seen it.
  class DiscardingOutput final : public AgentOutput {
   public:
    Status detections(const DetectionArray&, TimestampNs) override { return Status::ok(); }
    Status ego_state(const EgoState&, TimestampNs) override { return Status::ok(); }
    Status vehicle_state(const VehicleState&, TimestampNs) override { return Status::ok(); }
    Status status(const AgentStatus&, TimestampNs) override { return Status::ok(); }
    Status image(const CompressedImage&, TimestampNs) override { return Status::ok(); }
    [[nodiscard]] std::size_t matched_readers() const override { return 1; }
    [[nodiscard]] std::string describe() const override { return "map builder (offline)"; }
  };
  EdgeAgentConfig tapped = config;
  tapped.sensors.lidar.deskew = false;  // the tap deskews, with the motion it estimates
  const SystemClock clock;
  SensorAgent agent(tapped, /*offline=*/true, clock);
  agent.set_tap(&tap);
  DiscardingOutput output;
  agent.run(output);
  return agent.rotations();
}

}  // namespace cooptraj::edge
