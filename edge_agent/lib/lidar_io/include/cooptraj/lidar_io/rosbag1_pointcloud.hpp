#pragma once
/// @file rosbag1_pointcloud.hpp
/// Reads sensor_msgs/PointCloud2 messages from a ROS 1 bag (any chunk
/// compression) through cooptraj::ros1, converted to lidar::PointCloud:
/// fields x y z (required), intensity, ring, time / t (float seconds or uint32
/// ns, relative to the header stamp) in any numeric PointField type.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar_io {

/// Counters of the reader.
struct Rosbag1Stats {
  std::uint64_t messages = 0;      ///< PointCloud2 messages converted
  std::uint64_t bad_messages = 0;  ///< could not be deserialised or lack x y z
  std::uint64_t points = 0;
};

/// One converted message.
struct StampedCloud {
  std::string topic;
  TimestampNs record_ns = 0;   ///< bag record time
  lidar::PointCloud cloud;     ///< stamp_ns = header stamp
};

/// Sequential reader of the PointCloud2 messages of a ROS 1 bag.
class Rosbag1PointCloudReader {
 public:
  /// Opens the bag; `topic` empty = every sensor_msgs/PointCloud2 topic.
  /// Throws cooptraj::IoError naming the file when it is not a readable bag.
  explicit Rosbag1PointCloudReader(const std::filesystem::path& path, const std::string& topic = {});
  ~Rosbag1PointCloudReader();
  Rosbag1PointCloudReader(const Rosbag1PointCloudReader&) = delete;
  Rosbag1PointCloudReader& operator=(const Rosbag1PointCloudReader&) = delete;

  /// The next cloud; nullopt at the end. Bad messages are counted and skipped.
  std::optional<StampedCloud> next();

  [[nodiscard]] const Rosbag1Stats& stats() const noexcept { return stats_; }
  /// Number of PointCloud2 messages in the selection.
  [[nodiscard]] std::size_t size() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Rosbag1Stats stats_;
};

/// True when the file starts with the ROS 1 bag magic "#ROSBAG V2.0".
bool is_rosbag1(const std::filesystem::path& path);

}  // namespace cooptraj::lidar_io
