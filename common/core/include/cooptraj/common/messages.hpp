#pragma once
/// @file messages.hpp
/// CoopTraj's own message types: what edge agents publish and the fusion
/// server consumes. They mirror idl/cooptraj_msgs.idl one to one; the DDS
/// adapter converts between these and the generated types in one place, so no
/// algorithm ever sees a DDS type.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj {

/// Object class of a detection or track (wire value = enum value).
enum class ObjectClass : std::uint8_t { kUnknown = 0, kCar = 1, kTruck = 2, kPedestrian = 3, kCyclist = 4 };
/// GNSS fix quality (wire value = enum value).
enum class FixQuality : std::uint8_t { kNone = 0, kSingle = 1, kDgps = 2, kRtkFloat = 3, kRtkFixed = 4, kDeadReckoning = 5 };
/// Transmission gear from CAN.
enum class Gear : std::uint8_t { kUnknown = 0, kPark = 1, kReverse = 2, kNeutral = 3, kDrive = 4 };
/// Life-cycle state of a track.
enum class TrackStatus : std::uint8_t { kTentative = 0, kConfirmed = 1, kCoasting = 2 };
/// What kind of agent publishes.
enum class AgentKind : std::uint8_t { kUnknown = 0, kCav = 1, kRsu = 2, kServer = 3 };
/// Coarse health of an agent.
enum class Health : std::uint8_t { kOk = 0, kDegraded = 1, kError = 2, kStale = 3 };
/// Where an agent's reported clock offset comes from.
enum class ClockOffsetSource : std::uint8_t {
  kConfigured = 0,  ///< its config's clock_offset (no live GNSS stream to measure on)
  kGnss = 1,        ///< measured: receive stamps of its live GNSS/INS stream against their GNSS time
};

/// "car" for ObjectClass::kCar; the names are unknown, car, truck, pedestrian, cyclist.
const char* to_string(ObjectClass c) noexcept;
/// Parses an object class name; false (and `out` untouched) for an unknown name.
bool parse_object_class(std::string_view name, ObjectClass& out) noexcept;
/// "ok", "degraded", "error", "stale".
const char* to_string(Health h) noexcept;
/// "unknown", "cav", "rsu", "server".
const char* to_string(AgentKind k) noexcept;

/// 3x3 row-major covariance [unit^2].
using Covariance3 = std::array<double, 9>;

/// Common header of every message.
struct MessageHeader {
  std::string agent_id;            ///< e.g. "cav1", "rsu1"
  TimestampNs sensor_stamp_ns = 0;  ///< capture time (sensor clock)
  TimestampNs receive_stamp_ns = 0; ///< time the agent received / finished the data
  std::string frame_id;            ///< frame the payload is expressed in
  std::uint32_t sequence_number = 0;  ///< per-agent, per-topic counter
  bool operator==(const MessageHeader&) const = default;
};

/// Rigid pose: translation [m], roll/pitch/yaw [rad].
struct Pose3D {
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  bool operator==(const Pose3D&) const = default;
};

/// One detected 3D box in the header's frame.
struct DetectedBox {
  double center_x = 0, center_y = 0, center_z = 0;  ///< [m]
  double length = 0, width = 0, height = 0;         ///< [m]
  double yaw = 0;                                   ///< heading of the length axis [rad]
  float score = 0;                                  ///< confidence in [0, 1]
  ObjectClass class_label = ObjectClass::kUnknown;
  std::uint32_t point_count = 0;
  /// When the box's points were measured: their mean firing time minus the
  /// frame's header.sensor_stamp_ns [ns] (a rotating LiDAR sweeps an object up
  /// to one rotation after the frame stamp; 0 = at the stamp).
  std::int32_t capture_offset_ns = 0;
  Covariance3 position_covariance{};                ///< [m^2]
  /// The extents its returns span along the length and width axes [m]; 0 =
  /// not given (the whole box was measured). A partial view (a rear, one
  /// side) is grown to its class's typical size away from the sensor: its
  /// faces towards the sensor are measured, the far ones are a guess.
  float visible_length = 0;
  float visible_width = 0;
  bool operator==(const DetectedBox&) const = default;
};

/// All boxes of one LiDAR rotation with the sensor pose at capture time.
struct DetectionArray {
  MessageHeader header;
  Pose3D sensor_pose;  ///< T_map_lidar at header.sensor_stamp_ns
  std::vector<DetectedBox> boxes;
  bool operator==(const DetectionArray&) const = default;
};

/// GNSS/INS state of an agent.
struct EgoState {
  MessageHeader header;
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
  double utm_x = 0, utm_y = 0, utm_z = 0;  ///< [m]
  std::int32_t utm_zone = 0;               ///< 1..60, 0 = unknown
  bool utm_north = true;
  double roll = 0, pitch = 0, yaw = 0;     ///< [rad], yaw ENU (0 = east, CCW)
  double velocity_east = 0, velocity_north = 0, velocity_up = 0;  ///< [m/s]
  double yaw_rate = 0;                     ///< [rad/s]
  FixQuality fix_quality = FixQuality::kNone;
  Covariance3 position_covariance{};       ///< ENU [m^2]
  bool operator==(const EgoState&) const = default;
};

/// One decoded CAN signal.
struct CanSignal {
  std::string name;
  double value = 0;
  bool operator==(const CanSignal&) const = default;
};

/// Vehicle state decoded from CAN.
struct VehicleState {
  MessageHeader header;
  double speed_mps = 0;
  double yaw_rate = 0;        ///< [rad/s]
  double steering_angle = 0;  ///< road-wheel angle [rad]
  Gear gear = Gear::kUnknown;
  std::vector<CanSignal> signals;
  bool operator==(const VehicleState&) const = default;
};

/// One tracked object in the map frame.
struct TrackedObject {
  std::uint64_t track_id = 0;
  TrackStatus track_status = TrackStatus::kTentative;
  ObjectClass class_label = ObjectClass::kUnknown;
  float score = 0;
  double x = 0, y = 0, z = 0;                 ///< map frame [m]
  double velocity_x = 0, velocity_y = 0;      ///< [m/s]
  double acceleration_x = 0, acceleration_y = 0;  ///< [m/s^2]
  double speed = 0;                           ///< [m/s]
  double acceleration = 0;                    ///< along track [m/s^2]
  double heading = 0;                         ///< [rad]
  double yaw_rate = 0;                        ///< [rad/s]
  double length = 0, width = 0, height = 0;   ///< [m]
  std::int64_t lanelet_id = 0;                ///< 0 = none
  std::int32_t lane_id = 0;                   ///< 1 = leftmost in driving direction, 0 = none
  std::int32_t lane_count = 0;                ///< 0 = unknown
  double frenet_s = 0;                        ///< downtrack [m]
  double frenet_d = 0;                        ///< crosstrack [m], left positive
  std::uint32_t age_frames = 0;
  std::uint32_t hits = 0;
  bool operator==(const TrackedObject&) const = default;
};

/// All tracks at one fusion instant.
struct TrackArray {
  MessageHeader header;
  std::vector<TrackedObject> tracks;
  bool operator==(const TrackArray&) const = default;
};

/// Agent health and counters.
struct AgentStatus {
  MessageHeader header;
  AgentKind agent_kind = AgentKind::kUnknown;
  Health health = Health::kOk;
  std::string message;
  float lidar_rate_hz = 0, gnss_rate_hz = 0, can_rate_hz = 0, detection_rate_hz = 0;
  std::uint64_t packets_received = 0, packets_dropped = 0, decode_errors = 0, frames_dropped = 0;
  std::int64_t clock_offset_ns = 0;  ///< agent clock - GNSS time [ns]
  ClockOffsetSource clock_offset_source = ClockOffsetSource::kConfigured;
  std::int64_t gnss_latency_ns = -1;  ///< measured GNSS stream delay above the offset [ns]; -1 unknown
  bool operator==(const AgentStatus&) const = default;
};

/// One compressed camera frame.
struct CompressedImage {
  MessageHeader header;
  std::string format = "jpeg";
  std::uint32_t width = 0, height = 0;  ///< [px]
  std::vector<std::uint8_t> data;       ///< the encoded image
  bool operator==(const CompressedImage&) const = default;
};

/// Topic names used by every CoopTraj program.
namespace topics {
inline constexpr const char* kDetections = "cooptraj/detections";
inline constexpr const char* kEgoState = "cooptraj/ego_state";
inline constexpr const char* kVehicleState = "cooptraj/vehicle_state";
inline constexpr const char* kTracks = "cooptraj/tracks";
inline constexpr const char* kAgentStatus = "cooptraj/agent_status";
inline constexpr const char* kCameraImage = "cooptraj/camera/image";
}  // namespace topics

}  // namespace cooptraj
