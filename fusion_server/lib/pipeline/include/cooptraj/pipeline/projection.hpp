#pragma once
/// @file projection.hpp
/// From one agent's LiDAR frame into the common map frame, and on to the
/// fusion instant.
///
/// Each agent publishes T_map_lidar at capture time with every frame
/// (`DetectionArray::sensor_pose`, composed on the agent from its GNSS/INS
/// pose in the map frame of common/geodesy and its LiDAR extrinsics). A box
/// goes to the map with `transform_box(T_map_lidar, box)`. The paper's
/// eqn:projection method, T_CAV1^CAV2 = (T_CAV2^m)^-1 T_CAV1^m, is
/// `relative_pose` in geometry.hpp; `project_between_agents` and
/// `express_in_frame` use it to express boxes in one chosen agent's LiDAR
/// frame, as the paper does with CAV2.
///
/// Validation is part of projection: a frame whose pose is not finite or
/// lies outside the configured map area (e.g. an agent publishing raw UTM
/// while the map subtracts an origin) is rejected as a whole; a box with a
/// non-finite field, an absurd size, a score outside [0, 1] or a range from
/// its sensor beyond `max_range_m` is rejected alone. Everything is counted
/// by reason; nothing throws.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::pipeline {

/// Plausibility limits of frames and boxes.
struct ProjectionConfig {
  double min_box_size_m = 0.05;     ///< each of length, width, height must be >= this [m]
  double max_box_length_m = 30.0;   ///< [m]
  double max_box_width_m = 6.0;     ///< [m]
  double max_box_height_m = 6.0;    ///< [m]
  double max_range_m = 300.0;       ///< box centre distance from its LiDAR [m]
  std::array<double, 2> map_center_m{0.0, 0.0};  ///< centre of the area sensor poses must lie in, map x/y [m]
  double max_map_radius_m = 50'000.0;  ///< horizontal radius of that area [m]
  double max_agent_speed_mps = 90.0;   ///< a sensor pose moving faster between frames is a jump [m/s]
};

/// Reads a `ProjectionConfig` (keys: min_box_size, max_box_length,
/// max_box_width, max_box_height, max_range, map_center, max_map_radius,
/// max_agent_speed; lengths in m, speed in m/s).
void bind(config::Node& node, ProjectionConfig& config);

/// The unusable values of `config` by YAML key (see config::Problem).
[[nodiscard]] config::Problems problems(const ProjectionConfig& config);
/// Throws cooptraj::ConfigError "projection: <key>: <problem>" for the first of `problems(config)`.
void validate(const ProjectionConfig& config);

/// Why a single box was rejected (stable values, counter indices).
enum class BoxRejection : std::uint8_t {
  kNonFinite = 0,  ///< NaN or infinity in a field
  kAbsurdSize,     ///< a dimension outside [min_box_size_m, max_box_*_m]
  kBadScore,       ///< score outside [0, 1]
  kOutOfRange,     ///< centre farther than max_range_m from the LiDAR
};
inline constexpr std::size_t kBoxRejectionCount = 4;
/// "non_finite", "absurd_size", "bad_score", "out_of_range".
const char* to_string(BoxRejection reason) noexcept;

/// Why a whole frame was rejected (stable values, counter indices).
enum class FrameRejection : std::uint8_t {
  kNonFinitePose = 0,   ///< NaN or infinity in sensor_pose
  kPoseOutsideMap,      ///< sensor_pose farther than max_map_radius_m from map_center_m (wrong frame convention)
  kPoseJump,            ///< sensor_pose moved faster than max_agent_speed_mps since the agent's previous frame
  kPoseDisagreesWithEgo,  ///< sensor_pose far from the agent's EgoState position (see pipeline.hpp)
};
inline constexpr std::size_t kFrameRejectionCount = 4;
/// "non_finite_pose", "pose_outside_map", "pose_jump", "pose_disagrees_with_ego".
const char* to_string(FrameRejection reason) noexcept;

/// Rejection counters by reason.
struct RejectionCounts {
  std::array<std::uint64_t, kBoxRejectionCount> boxes{};   ///< indexed by BoxRejection
  std::array<std::uint64_t, kFrameRejectionCount> frames{};  ///< indexed by FrameRejection
  std::uint64_t boxes_in_rejected_frames = 0;  ///< boxes lost with their frame

  [[nodiscard]] std::uint64_t& operator[](BoxRejection r) { return boxes[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t& operator[](FrameRejection r) { return frames[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t operator[](BoxRejection r) const { return boxes[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t operator[](FrameRejection r) const { return frames[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t total_boxes() const;
  void add(const RejectionCounts& other);
  bool operator==(const RejectionCounts&) const = default;
};

/// One box in the map frame, tagged with where it came from.
struct MapBox {
  DetectedBox box;              ///< map frame, at capture time
  TimestampNs capture_ns = 0;   ///< LiDAR capture time of its frame [ns]
  std::uint32_t agent_index = 0;  ///< caller's index of the agent (e.g. into a name table)
  std::uint32_t box_index = 0;    ///< index in the frame's box list
  double sensor_x_m = 0, sensor_y_m = 0;  ///< the LiDAR's map-frame position at capture [m]
  double measured_x_m = 0, measured_y_m = 0;  ///< box centre as measured (before motion compensation) [m]
};

/// Why a box is implausible, or nothing when it is fine (LiDAR-frame box).
[[nodiscard]] std::optional<BoxRejection> check_box(const DetectedBox& box_in_lidar, const ProjectionConfig& config);

/// Checks a frame's sensor pose for finiteness and the map area.
[[nodiscard]] std::optional<FrameRejection> check_sensor_pose(const Pose3D& T_map_lidar, const ProjectionConfig& config);

/// Appends the boxes of `frame` in the map frame to `out` (frame through
/// T_map_lidar = sensor_pose at capture time). Returns kInvalidArgument /
/// kOutOfRange when the frame's pose is rejected (no box appended; counted in
/// `rejected.frames` and `rejected.boxes_in_rejected_frames`); otherwise ok,
/// with every rejected box counted in `rejected.boxes`.
Status project_frame(const DetectionArray& frame, std::uint32_t agent_index, const ProjectionConfig& config,
                     std::vector<MapBox>& out, RejectionCounts& rejected);

/// The paper's eqn:projection method applied to a frame's boxes: the boxes of
/// `frame` (in its LiDAR frame at its capture time) expressed in the frame
/// whose map pose is `T_map_destination`, through
/// T_destination_source = (T_map_destination)^-1 * T_map_source.
/// No validation: callers pass checked frames.
[[nodiscard]] std::vector<DetectedBox> project_between_agents(const DetectionArray& frame,
                                                              const Pose3D& T_map_destination);

/// A map-frame batch expressed in another frame (e.g. the reference agent's
/// LiDAR at the fusion instant): centre, heading and covariance transformed by
/// (T_map_destination)^-1; the stamp and everything else kept.
[[nodiscard]] tracking::DetectionBatch express_in_frame(const tracking::DetectionBatch& batch_in_map,
                                                        const Pose& T_map_destination);

}  // namespace cooptraj::pipeline
