#pragma once
/// @file rosbag2_velodyne.hpp
/// Reads velodyne_msgs/msg/VelodyneScan messages from a ROS 2 rosbag2 sqlite3
/// bag (a bag directory with *.db3 files, or one .db3), through
/// cooptraj::bag's BagReader; messages are parsed with the hand-written CDR
/// reader of cooptraj::lidar. Also a PacketSource that hands out the packets
/// of those scans in order.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/lidar/velodyne_scan_cdr.hpp"
#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::lidar_io {

/// Counters of the bag reader.
struct Rosbag2Stats {
  std::uint64_t messages = 0;         ///< VelodyneScan messages parsed
  std::uint64_t bad_messages = 0;     ///< messages whose CDR did not parse
  std::uint64_t other_messages = 0;   ///< messages of other topics (not read)
};

/// Sequential reader of the VelodyneScan messages of a bag.
class Rosbag2VelodyneReader {
 public:
  /// Opens `path` (a bag directory or a .db3). `topic` empty = every topic of
  /// type velodyne_msgs/msg/VelodyneScan. Throws cooptraj::IoError naming the
  /// file when it is not a readable rosbag2 sqlite3 bag or holds no such topic;
  /// unreadable files of a bag whose other files can be read are skipped.
  explicit Rosbag2VelodyneReader(const std::filesystem::path& path, const std::string& topic = {});
  ~Rosbag2VelodyneReader();
  Rosbag2VelodyneReader(const Rosbag2VelodyneReader&) = delete;
  Rosbag2VelodyneReader& operator=(const Rosbag2VelodyneReader&) = delete;

  /// The next scan; nullopt at the end. File by file (split index order), in
  /// each file by record time, then insertion order. Messages that do not
  /// parse, and damaged file parts, are counted (bad_messages) and skipped.
  std::optional<lidar::VelodyneScanMessage> next();

  /// Counts so far; other_messages is complete from the start.
  [[nodiscard]] const Rosbag2Stats& stats() const noexcept { return stats_; }
  /// The topics read.
  [[nodiscard]] const std::vector<std::string>& topics() const noexcept { return topics_; }
  /// Why the last message was rejected (empty when none was).
  [[nodiscard]] const std::string& last_error() const noexcept { return last_error_; }

 private:
  struct Bag;  ///< the cooptraj::bag reader and its cursor
  std::unique_ptr<Bag> bag_;
  std::vector<std::string> topics_;
  Rosbag2Stats stats_;
  std::string last_error_;
};

/// PacketSource over the packets of the scans of a bag (packet stamps as receipt time).
class Rosbag2PacketSource final : public PacketSource {
 public:
  explicit Rosbag2PacketSource(const std::filesystem::path& path, const std::string& topic = {});
  std::optional<RawPacket> next() override;
  [[nodiscard]] bool finished() const override { return finished_; }
  [[nodiscard]] PacketSourceStats stats() const override { return stats_; }
  [[nodiscard]] std::string describe() const override { return "rosbag2 " + path_.string(); }
  [[nodiscard]] const Rosbag2Stats& bag_stats() const noexcept { return reader_.stats(); }

 private:
  std::filesystem::path path_;
  Rosbag2VelodyneReader reader_;
  std::deque<lidar::VelodyneScanPacket> pending_;
  bool finished_ = false;
  PacketSourceStats stats_;
  ClockJumpDetector clock_;
};

/// True when `path` looks like a rosbag2 sqlite3 bag (a .db3, or a directory with metadata.yaml / *.db3).
bool is_rosbag2(const std::filesystem::path& path);

}  // namespace cooptraj::lidar_io
