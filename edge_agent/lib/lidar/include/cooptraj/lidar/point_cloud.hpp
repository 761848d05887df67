#pragma once
/// @file point_cloud.hpp
/// The lidar point and cloud types shared by the decoders, the rotation
/// assembler, deskew and the PCD / KITTI codecs. Frame: the sensor frame
/// (x forward at azimuth 0, y left, z up; right-handed, ROS convention).

#include <cstdint>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj::lidar {

/// Which echo a point is (Velodyne return modes).
enum class ReturnType : std::uint8_t {
  kUnknown = 0,
  kStrongest = 1,         ///< single-return strongest, or the strongest echo of a dual packet
  kLast = 2,              ///< single-return last, or the last echo of a dual packet
  kStrongestAndLast = 3,  ///< dual packet where the last echo is also the strongest
  kSecondStrongest = 4,   ///< dual packet: strongest block when its echo differs from the last one
};

/// One lidar return in the sensor frame.
struct LidarPoint {
  float x_m = 0.0F;
  float y_m = 0.0F;
  float z_m = 0.0F;
  float intensity = 0.0F;       ///< calibrated reflectivity, 0..255
  float distance_m = 0.0F;      ///< corrected range along the beam
  float azimuth_deg = 0.0F;     ///< corrected horizontal angle, clockwise from +x seen from above, [0, 360)
  std::uint16_t ring = 0;       ///< 0 = lowest beam
  std::uint16_t laser_id = 0;   ///< channel index in the packet
  std::uint16_t firing_azimuth_cdeg = 0;  ///< encoder azimuth of the firing block [0.01 deg] (rotation cuts use it)
  ReturnType return_type = ReturnType::kUnknown;
  TimestampNs stamp_ns = 0;     ///< firing time of this point (ns since the Unix epoch)
};

/// A set of points, e.g. one rotation. `stamp_ns` is the reference time the
/// PCD `time` field is relative to (the first point's firing time for a rotation).
struct PointCloud {
  TimestampNs stamp_ns = 0;
  std::vector<LidarPoint> points;
};

}  // namespace cooptraj::lidar
