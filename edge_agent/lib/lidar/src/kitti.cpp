// KITTI velodyne .bin codec.

#include "cooptraj/lidar/kitti.hpp"

#include <bit>
#include <cstring>
#include <cmath>
#include <string>

namespace cooptraj::lidar {
namespace {
static_assert(std::endian::native == std::endian::little, "KITTI .bin is little-endian");
}

Result<PointCloud> parse_kitti_bin(std::span<const std::uint8_t> bytes) {
  if (bytes.size() % 16 != 0) {
    return Status(StatusCode::kTruncated,
                  "KITTI .bin has " + std::to_string(bytes.size()) + " bytes, not a multiple of 16");
  }
  PointCloud cloud;
  const std::size_t n = bytes.size() / 16;
  cloud.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + 16 * i, 16);
    LidarPoint& p = cloud.points[i];
    p.x_m = v[0];
    p.y_m = v[1];
    p.z_m = v[2];
    p.intensity = v[3] * 255.0F;
    p.distance_m = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  return cloud;
}

std::vector<std::uint8_t> encode_kitti_bin(const PointCloud& cloud) {
  std::vector<std::uint8_t> out(cloud.points.size() * 16);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const LidarPoint& p = cloud.points[i];
    const float v[4] = {p.x_m, p.y_m, p.z_m, p.intensity / 255.0F};
    std::memcpy(out.data() + 16 * i, v, 16);
  }
  return out;
}

}  // namespace cooptraj::lidar
