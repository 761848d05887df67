#pragma once
/// @file sensor_agent.hpp
/// The edge agent on real sensors (`source.kind: sensors`): LiDAR (pcap replay
/// or UDP), GNSS/INS (INS CSV, NovAtel, NMEA from file / pcap / UDP / TCP /
/// serial) or a fixed surveyed pose, and CAN (candump log, rosbag2, SocketCAN or
/// cannelloni over UDP), run through the detector and published over DDS.
///
/// Threads: one receive thread per source, one detection thread, and the
/// calling thread for the AgentStatus heartbeat. Rotations wait in a bounded
/// queue; when detection falls behind, whole rotations are dropped and
/// counted. Replays (pcap, files) share one timeline: the first stamp of the
/// recording maps to the start instant, and `source.speed` scales it
/// (0 = as fast as possible, lossless).

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/lidar/point_cloud.hpp"
#include "edge_agent_app.hpp"

namespace cooptraj::edge {

/// Where the sensor agent's messages go: DDS writers (the edge agent) or
/// memory (offline processing of a recording, e.g. the fusion server's batch
/// mode). Called from the agent's threads concurrently.
class AgentOutput {
 public:
  virtual ~AgentOutput() = default;
  /// Each publishes one message with its DDS source timestamp [ns since epoch].
  virtual Status detections(const DetectionArray& message, TimestampNs source_stamp_ns) = 0;
  virtual Status ego_state(const EgoState& message, TimestampNs source_stamp_ns) = 0;
  virtual Status vehicle_state(const VehicleState& message, TimestampNs source_stamp_ns) = 0;
  virtual Status status(const AgentStatus& message, TimestampNs source_stamp_ns) = 0;
  virtual Status image(const CompressedImage& message, TimestampNs source_stamp_ns) = 0;
  /// Readers of the detections (DDS); offline outputs have none to wait for.
  [[nodiscard]] virtual std::size_t matched_readers() const = 0;
  /// e.g. "fastdds domain 0", for the start-up log line.
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// What an offline run of the sensor agent produced, each stream in publish order.
struct AgentRecording {
  std::string agent_id;
  std::vector<DetectionArray> detections;
  std::vector<EgoState> ego_states;
  std::vector<VehicleState> vehicle_states;
  std::uint64_t rotations = 0;          ///< LiDAR rotations assembled
  std::uint64_t rotations_dropped = 0;  ///< rotations without a pose (never for the queue: offline is lossless)
};

/// What an offline run sees, before anything is published: the map builder's
/// view of a drive (`cooptraj-tools map build`). Called from the agent's
/// threads: fix() and gnss_done() from the GNSS thread, vehicle_state() and
/// can_done() from the CAN thread, rotation() from the detection thread, each
/// in its stream's order.
class AgentTap {
 public:
  virtual ~AgentTap() = default;
  /// A GNSS/INS fix with a map pose and heading (T_map_body), on the GNSS clock.
  virtual void fix(TimestampNs stamp_ns, const Pose3D& T_map_body, const EgoState& ego) = 0;
  /// The GNSS stream ended (or the agent has none): no fix() follows.
  virtual void gnss_done() = 0;
  /// One rotation with the detector's boxes (both in the LiDAR frame), as it
  /// was detected: not deskewed (a tapped agent leaves deskew to the tap).
  /// `gnss_ns` is its stamp on the GNSS clock (stamp - clock_offset). Rotations
  /// without a pose come too.
  virtual void rotation(const lidar::PointCloud& cloud, std::span<const DetectedBox> boxes, TimestampNs gnss_ns) = 0;
  /// A vehicle state decoded from CAN, as published (CAN thread), in stamp order (agent clock).
  virtual void vehicle_state(const VehicleState& state) = 0;
  /// The CAN stream ended (or the agent has none): no vehicle_state() follows.
  virtual void can_done() = 0;
  /// The LiDAR recording stopped before its end (LiDAR thread): why, with the source's name.
  virtual void lidar_stopped(const std::string& message) = 0;
};

/// Runs the sensor agent until the replay ends (and linger passed) or a stop
/// signal. Throws cooptraj::Error subclasses naming the file or key for
/// start-up failures (missing recording, bad DBC, unknown signal, ...).
int run_sensor_agent(const EdgeAgentConfig& config);

/// Runs the sensor agent over its recorded inputs as fast as the CPU allows,
/// losslessly and without DDS (source.speed and the DDS section are ignored),
/// and returns everything it would have published. Deterministic: the same
/// recording gives the same messages. Several may run at once on different
/// threads. Throws cooptraj::ConfigError when an input is live (UDP, TCP,
/// serial, SocketCAN, CAN over UDP), and the start-up errors of run_sensor_agent.
AgentRecording process_agent_offline(const EdgeAgentConfig& config);

/// Runs the sensor agent over its recorded inputs like process_agent_offline,
/// but hands every fix and rotation to `tap` (lidar.deskew is off: the tap
/// deskews) and keeps nothing; returns the rotations assembled.
std::uint64_t tap_agent_offline(const EdgeAgentConfig& config, AgentTap& tap);

}  // namespace cooptraj::edge
