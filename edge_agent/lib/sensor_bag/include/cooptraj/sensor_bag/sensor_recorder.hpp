#pragma once
/// @file sensor_recorder.hpp
/// `SensorRecorder`: records the edge agent's raw sensor streams (Velodyne
/// packets, GNSS/INS byte chunks, CAN frames) straight from its drivers into a
/// rosbag2-compatible bag (cooptraj::bag::BagWriter: sqlite3 schema 3,
/// metadata.yaml v5). Thread-safe: the lidar, GNSS and CAN threads call it at
/// once (one mutex).
///
/// Topics (registered at their first message):
///   <prefix>/velodyne_packets  velodyne_msgs/msg/VelodyneScan
///   <prefix>/gnss/raw          cooptraj_msgs/msg/RawBytes
///   <prefix>/can/frames        can_msgs/msg/Frame
///   <prefix>/<camera frame_id>/image_raw/compressed  sensor_msgs/msg/CompressedImage
///
/// Bag timestamps of the lidar and GNSS streams never step back (a step back
/// of the host clock is held at the previous stamp and counted): the bag is
/// read in timestamp order and these streams must replay in arrival order.
/// Packet stamps and message header stamps keep the original times.
///
/// The first write error (disk full, I/O) stops the recording: it is kept in
/// `stats().first_error` and returned by the call that met it; later calls
/// return kUnavailable and write nothing. What was committed stays readable.
/// Nothing throws after construction.

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/bag/format.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/lidar/velodyne_scan_cdr.hpp"
#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::sensor_bag {

/// Topic name suffix of the Velodyne packets (after the prefix).
inline constexpr std::string_view kLidarTopicSuffix = "/velodyne_packets";
/// Topic name suffix of the GNSS/INS byte stream.
inline constexpr std::string_view kGnssTopicSuffix = "/gnss/raw";
/// Topic name suffix of the CAN frames.
inline constexpr std::string_view kCanTopicSuffix = "/can/frames";

/// Size of a recordable Velodyne data packet [bytes] (VelodynePacket.data is uint8[1206]).
inline constexpr std::size_t kVelodynePacketBytes = 1206;

/// How a SensorRecorder records. Every field but `directory` has a usable default.
struct SensorRecorderConfig {
  /// Bag directory; must not exist or be empty (created).
  std::filesystem::path directory;
  /// ROS namespace of the topics, e.g. "/cav1"; "" = none. A missing leading
  /// '/' is added, a trailing one dropped; only [A-Za-z0-9_/] (ConfigError otherwise).
  std::string topic_prefix;
  bag::SplitPolicy split;                   ///< when to start the next .db3 (size [bytes] / duration [ns])
  std::size_t commit_max_messages = 10000;  ///< commit after this many messages [messages]
  /// A VelodyneScan is written automatically once this many packets are pending [packets]
  /// (a lost end_scan() must not grow memory without bound).
  std::size_t max_packets_per_scan = 400;
  std::string lidar_frame_id = "velodyne";  ///< VelodyneScan header.frame_id
  bag::OfferedQos offered_qos;              ///< QoS written to the topics' offered_qos_profiles
};

/// What a recorder did. Every count only grows.
struct SensorRecorderStats {
  std::uint64_t lidar_scans = 0;              ///< VelodyneScan messages written
  std::uint64_t lidar_packets = 0;            ///< packets in them
  std::uint64_t lidar_not_recordable = 0;     ///< packets of another size than 1206 bytes (not recorded)
  std::uint64_t gnss_chunks = 0;              ///< RawBytes messages written
  std::uint64_t gnss_bytes = 0;               ///< stream bytes in them [bytes]
  std::uint64_t gnss_not_recordable = 0;      ///< empty chunks, stamps outside builtin_interfaces/Time
  std::uint64_t can_frames = 0;               ///< can_msgs/Frame messages written
  std::uint64_t can_not_recordable = 0;       ///< CAN FD frames, stamps outside builtin_interfaces/Time
  std::uint64_t camera_images = 0;            ///< sensor_msgs/CompressedImage messages written
  std::uint64_t camera_not_recordable = 0;    ///< empty images, stamps outside builtin_interfaces/Time
  std::uint64_t bag_bytes = 0;                ///< CDR bytes handed to the bag [bytes]
  std::uint64_t stamps_held_back = 0;         ///< lidar/GNSS bag stamps raised to keep the stream order
  std::uint64_t refused_after_failure = 0;    ///< calls refused because recording had stopped
  std::uint64_t lidar_packets_lost = 0;       ///< pending packets that could not be written (after an error)
  Status first_error;                         ///< the error that stopped recording; ok while recording
};

/// Thread-safe recorder of raw sensor streams into one bag.
class SensorRecorder {
 public:
  /// Creates the bag. Throws cooptraj::IoError naming the directory when it
  /// exists and is not empty or cannot be created, cooptraj::ConfigError for a
  /// bad topic prefix or max_packets_per_scan == 0.
  explicit SensorRecorder(SensorRecorderConfig config);
  /// Closes the bag (what is pending is written).
  ~SensorRecorder();
  SensorRecorder(const SensorRecorder&) = delete;
  SensorRecorder& operator=(const SensorRecorder&) = delete;

  /// Adds a packet to the pending scan. kInvalidArgument (counted, not
  /// recorded) when it is not 1206 bytes. Writes the pending scan when
  /// `max_packets_per_scan` packets are pending (header stamp = its first packet's stamp).
  Status add_lidar_packet(const lidar_io::RawPacket& packet);
  /// Writes the pending packets as one VelodyneScan with `header_stamp_ns`;
  /// bag timestamp = the last packet's stamp. Nothing pending: ok, no message.
  Status end_scan(TimestampNs header_stamp_ns);
  /// Records a GNSS/INS chunk; bag timestamp = its receive stamp, or
  /// `fallback_receive_ns` when it has none (the message header then says "none").
  Status add_gnss_chunk(const gnss_io::ByteChunk& chunk, TimestampNs fallback_receive_ns);
  /// Records a classic CAN frame; bag timestamp = receive stamp, bag source
  /// timestamp = sensor stamp (0 when none). kInvalidArgument for CAN FD (counted).
  Status add_can_frame(const can::CanFrame& frame);

  /// Records a compressed camera frame on `<prefix>/<frame_id>/image_raw/compressed` (frame_id
  /// from its header, characters outside [A-Za-z0-9_] replaced by '_'); bag timestamp = its
  /// receive stamp, bag source timestamp = its sensor stamp. kInvalidArgument for an empty image (counted).
  Status add_image(const CompressedImage& image);
  /// Commits the open transaction (call on a timer: bounds what a crash loses).
  Status commit();
  /// Rewrites metadata.yaml from what was written so far.
  Status write_metadata();
  /// Writes the pending scan (header stamp = its first packet's stamp), commits,
  /// writes metadata and closes the bag. Idempotent; later adds return kUnavailable.
  Status close();

  /// Counters so far (a copy).
  [[nodiscard]] SensorRecorderStats stats() const;
  /// Whether messages are still being recorded (not closed, no error).
  [[nodiscard]] bool recording() const;
  /// Full name of the VelodyneScan topic, e.g. "/cav1/velodyne_packets".
  [[nodiscard]] const std::string& lidar_topic() const noexcept { return lidar_topic_; }
  /// Full name of the RawBytes topic, e.g. "/cav1/gnss/raw".
  [[nodiscard]] const std::string& gnss_topic() const noexcept { return gnss_topic_; }
  /// Full name of the can_msgs/Frame topic, e.g. "/cav1/can/frames".
  [[nodiscard]] const std::string& can_topic() const noexcept { return can_topic_; }
  /// The bag directory.
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return config_.directory; }

 private:
  /// A registered topic: its index in the writer, once added.
  struct Topic {
    std::string name;
    std::string_view type;
    std::optional<std::size_t> index;
  };

  [[nodiscard]] bool recording_locked() const { return !closed_ && stats_.first_error.is_ok(); }
  Status refuse_locked();
  Status write_locked(Topic& topic, TimestampNs receive_stamp_ns, TimestampNs source_stamp_ns,
                      const std::vector<std::uint8_t>& cdr);
  Status flush_scan_locked(TimestampNs header_stamp_ns);
  Status fail_locked(Status status);

  SensorRecorderConfig config_;
  std::string lidar_topic_;
  std::string gnss_topic_;
  std::string can_topic_;
  mutable std::mutex mutex_;
  bag::BagWriter writer_;
  Topic lidar_;
  Topic gnss_;
  Topic can_;
  std::map<std::string, Topic> images_;  ///< per camera frame_id
  std::vector<lidar::VelodyneScanPacket> pending_;
  TimestampNs last_lidar_bag_ns_ = 0;
  TimestampNs last_gnss_bag_ns_ = 0;
  bool have_lidar_bag_ns_ = false;
  bool have_gnss_bag_ns_ = false;
  bool closed_ = false;
  SensorRecorderStats stats_;
};

/// The normalised topic prefix ("" or "/a/b"); throws cooptraj::ConfigError naming it when invalid.
[[nodiscard]] std::string normalize_topic_prefix(const std::string& prefix);

}  // namespace cooptraj::sensor_bag
