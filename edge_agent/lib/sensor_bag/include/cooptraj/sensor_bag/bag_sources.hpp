#pragma once
/// @file bag_sources.hpp
/// Replays bags of raw sensor streams (as SensorRecorder writes them, or any
/// rosbag2 sqlite3 bag with these message types) into the driver seams:
///   BagByteSource  gnss_io::ByteSource over cooptraj_msgs/msg/RawBytes
///   BagCanBus      can_io::CanBus over can_msgs/msg/Frame
/// LiDAR bags replay through lidar_io::Rosbag2PacketSource (VelodyneScan).
/// Messages come in bag order (receive time, file after file, across splits).
/// Messages that do not parse are counted and skipped; nothing throws after
/// construction.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"

namespace cooptraj::sensor_bag {

/// The topic of type `type` to replay from `reader`: `topic` when it is
/// given (it must exist with that type), else the only topic of that type.
/// Throws cooptraj::IoError naming the bag when there is none or, with no
/// topic given, several.
[[nodiscard]] std::string select_topic(const bag::BagReader& reader, const std::filesystem::path& bag_path,
                                       const std::string& topic, std::string_view type);

/// GNSS/INS byte chunks of one cooptraj_msgs/msg/RawBytes topic of a bag.
class BagByteSource final : public gnss_io::ByteSource {
 public:
  /// Opens `bag_path` (a bag directory or one .db3). `topic` empty = the only
  /// RawBytes topic. Throws cooptraj::IoError naming the bag when it is not
  /// readable or the topic rule fails (see select_topic).
  explicit BagByteSource(const std::filesystem::path& bag_path, const std::string& topic = {});
  ~BagByteSource() override;

  /// The next chunk (has_receive_time / receive_stamp_ns / stream_id from the
  /// message header); kUnavailable at the end. Never waits.
  [[nodiscard]] Status read(gnss_io::ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return !pending_.has_value(); }
  /// "rosbag2 <bag> <topic>".
  [[nodiscard]] std::string describe() const override;

  /// Chunks handed out so far.
  [[nodiscard]] std::uint64_t chunks() const noexcept { return chunks_; }
  /// Messages skipped: CDR that does not parse, a bad frame_id, an empty
  /// payload, an unreadable part of a file.
  [[nodiscard]] std::uint64_t problems() const noexcept { return problems_; }
  /// Why the last message was skipped (empty when none was).
  [[nodiscard]] const std::string& last_problem() const noexcept { return last_problem_; }
  /// The topic replayed.
  [[nodiscard]] const std::string& topic() const noexcept { return topic_; }

 private:
  void fetch();

  std::filesystem::path path_;
  std::unique_ptr<bag::BagReader> reader_;
  std::string topic_;
  std::optional<bag::BagReader::Cursor> cursor_;
  std::optional<gnss_io::ByteChunk> pending_;
  std::uint64_t chunks_ = 0;
  std::uint64_t problems_ = 0;
  std::string last_problem_;
};

/// CAN frames of one can_msgs/msg/Frame topic of a bag: receive stamp = bag
/// timestamp, sensor stamp = the bag's source timestamp when nonzero,
/// interface = header.frame_id. Replays as fast as it is asked.
class BagCanBus final : public can_io::CanBus {
 public:
  /// Opens `bag_path`; `topic` empty = the only can_msgs/msg/Frame topic.
  /// Throws cooptraj::IoError naming the bag (see select_topic).
  explicit BagCanBus(const std::filesystem::path& bag_path, const std::string& topic = {});
  ~BagCanBus() override;

  /// The next frame; kUnavailable at the end. Bad messages are counted in
  /// `counters().rejected` and skipped. Never waits.
  [[nodiscard]] Result<can::CanFrame> receive(DurationNs timeout_ns) override;
  /// kUnavailable: a bag replay cannot send.
  [[nodiscard]] Status send(const can::CanFrame& frame) override;
  [[nodiscard]] bool at_end() const override { return !pending_.has_value(); }
  [[nodiscard]] can_io::CanBusCounters counters() const override { return counters_; }
  /// "rosbag2:<bag>:<topic>".
  [[nodiscard]] std::string name() const override;
  /// The topic replayed.
  [[nodiscard]] const std::string& topic() const noexcept { return topic_; }
  /// Why the last message was rejected (empty when none was).
  [[nodiscard]] const std::string& last_problem() const noexcept { return last_problem_; }

 private:
  void fetch();
  void reject(const Status& status);

  std::filesystem::path path_;
  std::unique_ptr<bag::BagReader> reader_;
  std::string topic_;
  std::optional<bag::BagReader::Cursor> cursor_;
  std::optional<can::CanFrame> pending_;
  bool have_previous_ = false;
  TimestampNs previous_receive_ns_ = 0;
  can_io::CanBusCounters counters_;
  std::string last_problem_;
};

}  // namespace cooptraj::sensor_bag
