#pragma once
// Internal seam between the ROS 1 bag code (compiled as C++17: Debian's
// message headers use std::allocator<void>::rebind, gone in C++20) and the
// C++20 rest. Plain types only.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cooptraj::gnss_io::detail {

struct RawNavMessage {
  enum class Kind { kNavSatFix, kImu } kind = Kind::kNavSatFix;
  std::int64_t record_ns = 0;
  std::int64_t stamp_ns = 0;
  // NavSatFix
  int status = -1;
  double latitude = 0, longitude = 0, altitude = 0;
  std::array<double, 9> position_covariance{};
  int covariance_type = 0;
  // Imu
  double qx = 0, qy = 0, qz = 0, qw = 1;
  std::array<double, 9> orientation_covariance{};
  double wx = 0, wy = 0, wz = 0;
  double angular_velocity_cov0 = 0;
  double ax = 0, ay = 0, az = 0;
  double linear_acceleration_cov0 = 0;
};

class RawBagReader {
 public:
  /// Throws std::runtime_error with the library's message when the bag cannot be read.
  RawBagReader(const std::string& path, const std::vector<std::string>& topics, bool read_imu);
  ~RawBagReader();
  RawBagReader(const RawBagReader&) = delete;
  RawBagReader& operator=(const RawBagReader&) = delete;
  /// 1: `out` filled; 0: end; -1: a message failed to deserialize (skipped).
  int next(RawNavMessage& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cooptraj::gnss_io::detail
