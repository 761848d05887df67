#pragma once
/// @file kitti.hpp
/// KITTI velodyne scans (.bin): little-endian float32 records {x, y, z, reflectance}
/// with reflectance in [0, 1]. Intensity is mapped to 0..255 on read and back on write.

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

/// Parses the bytes of a KITTI .bin. kTruncated when the size is not a
/// multiple of 16 bytes (the complete records are not returned then).
Result<PointCloud> parse_kitti_bin(std::span<const std::uint8_t> bytes);

/// Encodes a cloud as KITTI .bin bytes (intensity / 255 as reflectance).
std::vector<std::uint8_t> encode_kitti_bin(const PointCloud& cloud);

}  // namespace cooptraj::lidar
