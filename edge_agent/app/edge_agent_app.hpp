#pragma once
/// @file edge_agent_app.hpp
/// The edge agent program: reads its source, builds the frame messages and
/// publishes them over DDS with a periodic AgentStatus heartbeat.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/edge/sensor_config.hpp"

namespace cooptraj::edge {

/// The agent's identity and sensor mounting.
struct AgentSection {
  std::string id = "cav1";
  AgentKind kind = AgentKind::kCav;      ///< cav | rsu (kAgentKindNames)
  std::string lidar_frame_id = "lidar";
  Pose3D lidar_mount;                    ///< T_base_lidar [m, rad]
};

void bind(config::Node& node, AgentSection& section);

/// The spellings of `agent.kind`.
inline constexpr std::array<config::EnumName<AgentKind>, 2> kAgentKindNames{{
    {"cav", AgentKind::kCav},
    {"rsu", AgentKind::kRsu},
}};

/// Where frames come from: a scripted CSV drive, or the sensor drivers
/// (LiDAR, GNSS/INS, CAN; sections `lidar`, `gnss`, `can`, see SensorConfig).
struct SourceSection {
  enum class Kind : std::uint8_t {
    kScriptedCsv,  ///< a scripted CSV drive (boxes and poses per frame)
    kSensors,      ///< the sensor drivers (SensorConfig)
  };
  Kind kind = Kind::kScriptedCsv;        ///< scripted_csv | sensors (kSourceKindNames)
  std::filesystem::path path;            ///< scripted_csv: the drive, relative to the config file
  /// sensors: folder the recordings (lidar.path, gnss.path, can.path) are
  /// relative to; itself relative to the config file. Default: the config file's folder.
  std::filesystem::path data_dir;
  double speed = 1.0;                    ///< playback speed factor; 0 = as fast as possible (sensors: lossless)
  bool loop = false;                     ///< scripted_csv: start over at the end
  /// Wall-clock instant to start at [ns since the Unix epoch]; 0 = at once.
  /// Agents replaying one scenario get the same value, so that their drives
  /// share one timeline (capture stamps = start_at + drive time).
  TimestampNs start_at_ns = 0;
  /// sensors: replay from this far into the recording [ns]: earlier data is
  /// skipped, later data keeps its place on the shared timeline (an agent
  /// restarted mid-drive with the drive's start_at rejoins it in step).
  DurationNs skip_ns = 0;
};

void bind(config::Node& node, SourceSection& section);

/// The spellings of `source.kind`.
inline constexpr std::array<config::EnumName<SourceSection::Kind>, 2> kSourceKindNames{{
    {"scripted_csv", SourceSection::Kind::kScriptedCsv},
    {"sensors", SourceSection::Kind::kSensors},
}};

/// Whole configuration of edge_agent (see deploy/config/edge_agent.yaml).
struct EdgeAgentConfig {
  AgentSection agent;
  app::MapFrameSection map_frame;
  app::DdsSection dds;
  SourceSection source;
  SensorConfig sensors;                  ///< source.kind sensors: lidar, gnss, fixed_pose, can, detection, topics, qos
  DurationNs status_period_ns = kNsPerSecond;           ///< AgentStatus heartbeat period
  DurationNs wait_for_subscribers_ns = 5 * kNsPerSecond; ///< wait this long for a detections reader
  DurationNs linger_ns = kNsPerSecond;                   ///< keep the writers after the last frame
  app::MetricsSection metrics;           ///< source.kind sensors: /healthz and /metrics (agent_metrics.hpp)
  log::LogConfig log;
};
void bind(config::Node& node, EdgeAgentConfig& config);

/// Runs the scripted-drive agent (source.kind scripted_csv) until the drive
/// ends (and linger passed) or a stop signal; the sensor agent is
/// run_sensor_agent (sensor_agent.hpp). Under systemd (Type=notify): READY=1
/// once its DDS writers exist, WATCHDOG=1 while it waits and replays,
/// STOPPING=1 after the last frame. Throws cooptraj::Error subclasses for
/// start-up failures.
int run_edge_agent(const EdgeAgentConfig& config);

}  // namespace cooptraj::edge
