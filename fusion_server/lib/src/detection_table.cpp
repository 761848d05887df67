#include "cooptraj/fusion/detection_table.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "cooptraj/common/geometry.hpp"

namespace cooptraj::fusion {
namespace {

bool finite(const DetectedBox& b) {
  return std::isfinite(b.center_x) && std::isfinite(b.center_y) && std::isfinite(b.center_z) &&
         std::isfinite(b.length) && std::isfinite(b.width) && std::isfinite(b.height) && std::isfinite(b.yaw) &&
         std::isfinite(b.score);
}

bool finite(const Pose3D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch) && std::isfinite(p.yaw);
}

}  // namespace

std::vector<MapDetection> project_to_map(const DetectionArray& detections, std::size_t& dropped) {
  std::vector<MapDetection> out;
  if (!finite(detections.sensor_pose)) {
    dropped += detections.boxes.size();
    return out;
  }
  const Pose T_map_lidar = make_pose(detections.sensor_pose);
  out.reserve(detections.boxes.size());
  for (std::size_t i = 0; i < detections.boxes.size(); ++i) {
    const DetectedBox& box = detections.boxes[i];
    if (!finite(box)) {
      ++dropped;
      continue;
    }
    MapDetection d;
    d.sensor_stamp_ns = detections.header.sensor_stamp_ns;
    d.agent_id = detections.header.agent_id;
    d.sequence_number = detections.header.sequence_number;
    d.box_index = static_cast<std::uint32_t>(i);
    d.box = transform_box(T_map_lidar, box);
    out.push_back(std::move(d));
  }
  return out;
}

std::string detection_csv_header() {
  return "time_s,agent_id,sequence,box,x_m,y_m,z_m,length_m,width_m,height_m,heading_deg,score,class,points";
}

std::string detection_csv_row(const MapDetection& d) {
  const DetectedBox& b = d.box;
  // Round first, then wrap, so that the printed value is in (-180, 180].
  double heading_deg = std::round(wrap_angle(b.yaw) * 180.0 / std::numbers::pi * 1000.0) / 1000.0;
  if (heading_deg <= -180.0) heading_deg += 360.0;
  const bool negative = d.sensor_stamp_ns < 0;
  const auto magnitude = negative ? -static_cast<unsigned long long>(d.sensor_stamp_ns)
                                  : static_cast<unsigned long long>(d.sensor_stamp_ns);
  const auto ns_per_s = static_cast<unsigned long long>(kNsPerSecond);
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, "%s%llu.%09llu,%s,%u,%u,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%u",
                negative ? "-" : "", magnitude / ns_per_s, magnitude % ns_per_s, d.agent_id.c_str(), d.sequence_number,
                d.box_index, b.center_x, b.center_y, b.center_z, b.length, b.width, b.height, heading_deg,
                static_cast<double>(b.score), to_string(b.class_label), b.point_count);
  return buffer;
}

}  // namespace cooptraj::fusion
