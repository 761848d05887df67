#include "cooptraj/pipeline/projection.hpp"

#include <algorithm>
#include <cmath>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::pipeline {
namespace {

bool finite(const DetectedBox& b) {
  if (!(std::isfinite(b.center_x) && std::isfinite(b.center_y) && std::isfinite(b.center_z) &&
        std::isfinite(b.length) && std::isfinite(b.width) && std::isfinite(b.height) && std::isfinite(b.yaw) &&
        std::isfinite(b.score))) {
    return false;
  }
  for (const double c : b.position_covariance) {
    if (!std::isfinite(c)) return false;
  }
  return true;
}

bool finite(const Pose3D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch) && std::isfinite(p.yaw);
}

bool in_range(double v, double lo, double hi) { return v >= lo && v <= hi; }

}  // namespace

const char* to_string(BoxRejection reason) noexcept {
  switch (reason) {
    case BoxRejection::kNonFinite: return "non_finite";
    case BoxRejection::kAbsurdSize: return "absurd_size";
    case BoxRejection::kBadScore: return "bad_score";
    case BoxRejection::kOutOfRange: return "out_of_range";
  }
  return "unknown";
}

const char* to_string(FrameRejection reason) noexcept {
  switch (reason) {
    case FrameRejection::kNonFinitePose: return "non_finite_pose";
    case FrameRejection::kPoseOutsideMap: return "pose_outside_map";
    case FrameRejection::kPoseJump: return "pose_jump";
    case FrameRejection::kPoseDisagreesWithEgo: return "pose_disagrees_with_ego";
  }
  return "unknown";
}

std::uint64_t RejectionCounts::total_boxes() const {
  std::uint64_t n = boxes_in_rejected_frames;
  for (const auto v : boxes) n += v;
  return n;
}

void RejectionCounts::add(const RejectionCounts& other) {
  for (std::size_t i = 0; i < boxes.size(); ++i) boxes[i] += other.boxes[i];
  for (std::size_t i = 0; i < frames.size(); ++i) frames[i] += other.frames[i];
  boxes_in_rejected_frames += other.boxes_in_rejected_frames;
}

config::Problems problems(const ProjectionConfig& c) {
  config::Problems out;
  const auto positive = config::greater_than(0.0);
  config::require_in(out, "min_box_size", c.min_box_size_m, positive);
  config::require_in(out, "max_box_length", c.max_box_length_m, positive);
  config::require_in(out, "max_box_width", c.max_box_width_m, positive);
  config::require_in(out, "max_box_height", c.max_box_height_m, positive);
  config::require(out,
                  c.max_box_length_m >= c.min_box_size_m && c.max_box_width_m >= c.min_box_size_m &&
                      c.max_box_height_m >= c.min_box_size_m,
                  "min_box_size", "must not exceed max_box_length, max_box_width or max_box_height");
  config::require_in(out, "max_range", c.max_range_m, positive);
  config::require_in(out, "max_map_radius", c.max_map_radius_m, positive);
  config::require_in(out, "max_agent_speed", c.max_agent_speed_mps, positive);
  config::require(out, std::isfinite(c.map_center_m[0]) && std::isfinite(c.map_center_m[1]), "map_center",
                  "must be finite");
  return out;
}

void validate(const ProjectionConfig& c) { config::throw_if_problems("projection", problems(c)); }

std::optional<BoxRejection> check_box(const DetectedBox& b, const ProjectionConfig& c) {
  if (!finite(b)) return BoxRejection::kNonFinite;
  if (!in_range(b.length, c.min_box_size_m, c.max_box_length_m) ||
      !in_range(b.width, c.min_box_size_m, c.max_box_width_m) ||
      !in_range(b.height, c.min_box_size_m, c.max_box_height_m)) {
    return BoxRejection::kAbsurdSize;
  }
  if (!in_range(b.score, 0.0F, 1.0F)) return BoxRejection::kBadScore;
  if (std::hypot(b.center_x, b.center_y, b.center_z) > c.max_range_m) return BoxRejection::kOutOfRange;
  return std::nullopt;
}

std::optional<FrameRejection> check_sensor_pose(const Pose3D& p, const ProjectionConfig& c) {
  if (!finite(p)) return FrameRejection::kNonFinitePose;
  if (std::hypot(p.x - c.map_center_m[0], p.y - c.map_center_m[1]) > c.max_map_radius_m) {
    return FrameRejection::kPoseOutsideMap;
  }
  return std::nullopt;
}

Status project_frame(const DetectionArray& frame, std::uint32_t agent_index, const ProjectionConfig& config,
                     std::vector<MapBox>& out, RejectionCounts& rejected) {
  if (const auto reason = check_sensor_pose(frame.sensor_pose, config)) {
    ++rejected[*reason];
    rejected.boxes_in_rejected_frames += frame.boxes.size();
    return {*reason == FrameRejection::kNonFinitePose ? StatusCode::kInvalidArgument : StatusCode::kOutOfRange,
            std::string("frame of '") + frame.header.agent_id + "' rejected: " + to_string(*reason)};
  }
  const Pose T_map_lidar = make_pose(frame.sensor_pose);
  out.reserve(out.size() + frame.boxes.size());
  for (std::size_t i = 0; i < frame.boxes.size(); ++i) {
    const DetectedBox& box = frame.boxes[i];
    if (const auto reason = check_box(box, config)) {
      ++rejected[*reason];
      continue;
    }
    MapBox m;
    m.box = transform_box(T_map_lidar, box);
    // Each box at the instant the LiDAR swept it (frame stamp + the box's offset), within one second.
    m.capture_ns = frame.header.sensor_stamp_ns +
                   std::clamp<DurationNs>(box.capture_offset_ns, -kNsPerSecond, kNsPerSecond);
    m.agent_index = agent_index;
    m.box_index = static_cast<std::uint32_t>(i);
    m.measured_x_m = m.box.center_x;
    m.measured_y_m = m.box.center_y;
    m.sensor_x_m = T_map_lidar.translation().x();
    m.sensor_y_m = T_map_lidar.translation().y();
    out.push_back(m);
  }
  return Status::ok();
}

std::vector<DetectedBox> project_between_agents(const DetectionArray& frame, const Pose3D& T_map_destination) {
  // eqn:projection method: T_CAV1^CAV2 = (T_CAV2^m)^-1 T_CAV1^m.
  const Pose T_dst_src = relative_pose(make_pose(frame.sensor_pose), make_pose(T_map_destination));
  std::vector<DetectedBox> out;
  out.reserve(frame.boxes.size());
  for (const DetectedBox& b : frame.boxes) out.push_back(transform_box(T_dst_src, b));
  return out;
}

tracking::DetectionBatch express_in_frame(const tracking::DetectionBatch& batch_in_map, const Pose& T_map_destination) {
  const Pose T_dst_map = T_map_destination.inverse();
  tracking::DetectionBatch out;
  out.stamp_ns = batch_in_map.stamp_ns;
  out.detections.reserve(batch_in_map.detections.size());
  for (const tracking::Detection& d : batch_in_map.detections) {
    DetectedBox b;
    b.center_x = d.x;
    b.center_y = d.y;
    b.center_z = d.z;
    b.length = d.length;
    b.width = d.width;
    b.height = d.height;
    b.yaw = d.yaw;
    b.position_covariance = d.position_covariance;
    const DetectedBox t = transform_box(T_dst_map, b);
    tracking::Detection e = d;
    e.x = t.center_x;
    e.y = t.center_y;
    e.z = t.center_z;
    e.yaw = t.yaw;
    e.position_covariance = t.position_covariance;
    out.detections.push_back(std::move(e));
  }
  return out;
}

}  // namespace cooptraj::pipeline
