#include "edge_agent_app.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/message_binds.hpp"
#include "cooptraj/edge/frame_builder.hpp"
#include "cooptraj/edge/scripted_drive.hpp"
#include "cooptraj/service/service_notify.hpp"

namespace cooptraj::edge {

void bind(config::Node& node, AgentSection& s) {
  node.required("id", s.id);
  // The id names the agent in every table and topic: keep it CSV- and file-name-safe.
  const bool safe = !s.id.empty() && std::all_of(s.id.begin(), s.id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
  });
  if (!safe) node.fail("id", "must be non-empty and use only letters, digits, '_', '-' and '.'");
  node.optional("kind", s.kind, kAgentKindNames);
  node.optional("lidar_frame_id", s.lidar_frame_id);
  node.optional("lidar_mount", s.lidar_mount);
}

void bind(config::Node& node, SourceSection& s) {
  node.optional("kind", s.kind, kSourceKindNames);
  if (s.kind == SourceSection::Kind::kScriptedCsv) {
    node.required("path", s.path);
  } else {
    s.data_dir = node.base_dir();  // default: the config file's folder
    node.optional("data_dir", s.data_dir);
  }
  node.optional("speed", s.speed, config::Range{0.0, 1000.0});
  node.optional("loop", s.loop);
  node.optional("start_at_ns", s.start_at_ns, config::at_least<TimestampNs>(0));
  node.optional_duration("skip", s.skip_ns);
  if (s.skip_ns < 0) node.fail("skip", "must not be negative");
}

namespace {

std::vector<ScriptedFrame> load_drive(const std::filesystem::path& path, spdlog::logger& logger) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open scripted drive '" + path.string() + "'");
  ParseReport report;
  auto frames = parse_scripted_drive(in, path.string(), report);
  for (const auto& problem : report.problems) logger.warn("skipped {}", problem);
  if (report.skipped > report.problems.size()) {
    logger.warn("... and {} more bad records", report.skipped - report.problems.size());
  }
  if (frames.empty()) throw Error("scripted drive '" + path.string() + "' has no valid frame");
  std::size_t boxes = 0;
  for (const auto& f : frames) boxes += f.boxes.size();
  logger.info("loaded {}: {} frames, {} boxes, {} bad records skipped", path.string(), frames.size(), boxes,
              report.skipped);
  return frames;
}

/// Counts per status period, for the heartbeat's rates.
struct Rates {
  std::uint64_t frames = 0;
  TimestampNs window_start_ns = 0;
};

}  // namespace

void bind(config::Node& node, EdgeAgentConfig& c) {
  node.required("agent", c.agent);
  node.optional("map_frame", c.map_frame);
  node.required("dds", c.dds);
  node.required("source", c.source);
  if (c.source.kind == SourceSection::Kind::kSensors) {
    bind_sensor_sections(node, c.sensors);
    node.optional("metrics", c.metrics);
  }
  node.optional_duration("status_period", c.status_period_ns);
  node.optional_duration("wait_for_subscribers", c.wait_for_subscribers_ns);
  node.optional_duration("linger", c.linger_ns);
  node.optional("log", c.log);
  if (c.status_period_ns <= 0) node.fail("status_period", "must be positive");
  if (c.wait_for_subscribers_ns < 0) node.fail("wait_for_subscribers", "must not be negative");
  if (c.linger_ns < 0) node.fail("linger", "must not be negative");
}

int run_edge_agent(const EdgeAgentConfig& config) {
  auto logger = log::get("edge_agent");
  const std::vector<ScriptedFrame> frames = load_drive(config.source.path, *logger);

  FrameBuilderConfig builder_config;
  builder_config.agent_id = config.agent.id;
  builder_config.lidar_frame_id = config.agent.lidar_frame_id;
  builder_config.lidar_mount = config.agent.lidar_mount;
  FrameBuilder builder(builder_config, geodesy::MapFrame(app::map_frame_config(config.map_frame)));

  auto participant =
      dds::Participant::create(app::participant_config(config.dds, "edge_agent/" + config.agent.id));
  dds::Publisher<DetectionArray> detections(*participant, topics::kDetections, dds::QosProfile::kReliable);
  dds::Publisher<EgoState> ego(*participant, topics::kEgoState, dds::QosProfile::kReliable);
  dds::Publisher<AgentStatus> status(*participant, topics::kAgentStatus, dds::QosProfile::kReliable);
  logger->info("agent {} on {} domain {}", config.agent.id, dds::to_string(participant->vendor()),
               participant->domain_id());
  // systemd Type=notify: up once the DDS writers exist; every wait below feeds the watchdog.
  service::ServiceNotifier notifier;
  notifier.ready("agent " + config.agent.id + ": replaying " + config.source.path.string() + " on " +
                 dds::to_string(participant->vendor()) + " domain " + std::to_string(participant->domain_id()));
  // Sleeps up to `duration`, in steps short enough for the watchdog; true if a stop was requested.
  const auto sleep_alive = [&notifier](std::chrono::nanoseconds duration) {
    constexpr std::chrono::nanoseconds kStep = std::chrono::milliseconds(100);
    for (; duration > kStep; duration -= kStep) {
      if (app::StopSignal::sleep_for(kStep)) return true;
      notifier.alive();
    }
    const bool stop = app::StopSignal::sleep_for(duration);
    notifier.alive();
    return stop;
  };

  // Start when someone listens (or after the wait), so a replay is not lost.
  const auto wait_step = std::chrono::milliseconds(20);
  for (DurationNs waited = 0; detections.matched_readers() == 0 && waited < config.wait_for_subscribers_ns;
       waited += std::chrono::nanoseconds(wait_step).count()) {
    if (sleep_alive(wait_step)) return exit_code::kOk;
  }
  if (detections.matched_readers() == 0) logger->warn("no subscriber to {} yet; publishing anyway", topics::kDetections);

  SystemClock clock;
  AgentStatus heartbeat;
  heartbeat.header.agent_id = config.agent.id;
  heartbeat.header.frame_id = "status";
  heartbeat.agent_kind = config.agent.kind;

  std::uint64_t published = 0;
  std::uint64_t failed = 0;
  Rates rates;
  log::RateLimitedLogger limited(logger);
  const DurationNs drive_span_ns = frames.back().t_ns - frames.front().t_ns;
  const DurationNs frame_gap_ns = frames.size() > 1 ? drive_span_ns / static_cast<DurationNs>(frames.size() - 1) : 0;

  auto send_status = [&](TimestampNs now_ns) {
    const double window_s = std::max(1e-9, to_seconds(now_ns - rates.window_start_ns));
    heartbeat.header.sensor_stamp_ns = now_ns;
    heartbeat.header.receive_stamp_ns = now_ns;
    ++heartbeat.header.sequence_number;
    heartbeat.lidar_rate_hz = static_cast<float>(static_cast<double>(rates.frames) / window_s);
    heartbeat.gnss_rate_hz = heartbeat.lidar_rate_hz;
    heartbeat.detection_rate_hz = heartbeat.lidar_rate_hz;
    heartbeat.frames_dropped = failed;
    heartbeat.health = failed > 0 ? Health::kDegraded : Health::kOk;
    if (!status.publish(heartbeat, now_ns)) limited.warn("status publish failed");
    rates = {0, now_ns};
  };

  if (config.source.start_at_ns > 0) {
    const TimestampNs wait_ns = config.source.start_at_ns - clock.now_ns();
    if (wait_ns > 0 && sleep_alive(std::chrono::nanoseconds(wait_ns))) return exit_code::kOk;
  }
  const TimestampNs start_ns = config.source.start_at_ns > 0 ? config.source.start_at_ns : clock.now_ns();
  rates.window_start_ns = start_ns;
  TimestampNs next_status_ns = start_ns;
  DurationNs loop_offset_ns = 0;
  do {
    for (const ScriptedFrame& frame : frames) {
      const DurationNs drive_t_ns = loop_offset_ns + frame.t_ns - frames.front().t_ns;
      TimestampNs due_ns = clock.now_ns();
      if (config.source.speed > 0) {
        due_ns = start_ns + static_cast<DurationNs>(static_cast<double>(drive_t_ns) / config.source.speed);
        if (const TimestampNs now = clock.now_ns();
            due_ns > now && sleep_alive(std::chrono::nanoseconds(due_ns - now))) {
          break;
        }
      }
      if (app::StopSignal::requested()) break;
      notifier.alive();  // speed 0: no sleep between frames
      const TimestampNs now_ns = clock.now_ns();
      // Stamps live on the drive's timeline: capture = start + drive time, and
      // receive = capture + the (speed-scaled) delay of this frame, so a replay
      // at any speed keeps the spacing a live drive has.
      const TimestampNs capture_ns = start_ns + drive_t_ns;
      const double speed = config.source.speed > 0 ? config.source.speed : 1.0;
      const TimestampNs receive_ns =
          capture_ns + static_cast<DurationNs>(static_cast<double>(std::max<DurationNs>(0, now_ns - due_ns)) * speed);
      Result<FrameMessages> messages = builder.build(frame, capture_ns, receive_ns);
      if (!messages) {
        ++failed;
        limited.warn("frame at {:.3f} s skipped: {}", to_seconds(frame.t_ns), messages.status().to_string());
        continue;
      }
      const Status s1 = ego.publish(messages->ego, messages->ego.header.sensor_stamp_ns);
      const Status s2 = detections.publish(messages->detections, messages->detections.header.sensor_stamp_ns);
      if (!s1 || !s2) {
        ++failed;
        limited.warn("publish failed: {}", (!s1 ? s1 : s2).to_string());
      } else {
        ++published;
        ++rates.frames;
      }
      if (now_ns >= next_status_ns) {
        send_status(now_ns);
        next_status_ns = now_ns + config.status_period_ns;
      }
    }
    loop_offset_ns += drive_span_ns + frame_gap_ns;
  } while (config.source.loop && !app::StopSignal::requested());
  notifier.stopping();

  send_status(clock.now_ns());
  logger->info("published {} frames ({} failed)", published, failed);
  app::StopSignal::sleep_for(std::chrono::nanoseconds(config.linger_ns));
  return exit_code::kOk;
}

}  // namespace cooptraj::edge
