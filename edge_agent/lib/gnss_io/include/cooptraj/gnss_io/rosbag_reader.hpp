#pragma once
/// @file rosbag_reader.hpp
/// Reads sensor_msgs/NavSatFix and sensor_msgs/Imu from a ROS 1 bag (through
/// cooptraj::ros1) into `GnssSample`s: sensor time = header.stamp,
/// receive time = the bag's record time.
///
/// NavSatFix: latitude/longitude/altitude (ellipsoidal per REP-145), position
/// covariance (ENU, used when covariance_type != UNKNOWN), status -> fix:
/// NO_FIX none, FIX single, SBAS_FIX DGPS, GBAS_FIX DGPS (the message cannot
/// tell RTK float from fixed). Imu: orientation (when orientation_covariance[0]
/// != -1) -> roll/pitch/yaw in ENU-FLU (REP-103), angular velocity, linear
/// acceleration.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss_io {

/// What to read from a bag.
struct RosbagReaderConfig {
  std::vector<std::string> topics;  ///< empty = every NavSatFix and Imu topic
  bool read_imu = true;             ///< false: NavSatFix only
};

/// Counters of a bag read.
struct RosbagStats {
  std::uint64_t navsatfix = 0;
  std::uint64_t imu = 0;
  std::uint64_t malformed = 0;  ///< messages that failed to deserialize or had non-finite values
};

/// Sequential reader (bag time order). Not thread-safe.
class RosbagGnssReader {
 public:
  /// @throws cooptraj::IoError naming the file when it is not a readable ROS 1 bag.
  explicit RosbagGnssReader(const std::filesystem::path& path, RosbagReaderConfig config = {});
  ~RosbagGnssReader();
  RosbagGnssReader(const RosbagGnssReader&) = delete;
  RosbagGnssReader& operator=(const RosbagGnssReader&) = delete;

  /// The next sample, nullopt at the end. Damaged messages are counted and skipped.
  std::optional<gnss::GnssSample> next();
  [[nodiscard]] const RosbagStats& stats() const noexcept { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RosbagStats stats_;
};

/// True when the file starts with the ROS 1 bag magic "#ROSBAG V2.0".
[[nodiscard]] bool is_rosbag1(const std::filesystem::path& path);

}  // namespace cooptraj::gnss_io
