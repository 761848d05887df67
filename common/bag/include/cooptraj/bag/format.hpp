#pragma once
/// @file format.hpp
/// The rosbag2 bag format as CoopTraj writes it, without any file access: the
/// sqlite3 schema (version 3, as rosbag2 Humble writes it), the
/// `offered_qos_profiles` YAML of a topic, the `metadata.yaml` document
/// (version 5) and the split policy. Pure: text in, text out.
///
/// Layout of a bag directory `NAME/`:
///   NAME/metadata.yaml   rosbag2_bagfile_information, version 5
///   NAME/NAME_0.db3      sqlite3, tables schema, metadata, topics, messages
///   NAME/NAME_1.db3      ... one more per split
/// `messages.timestamp` is the receive time [ns since epoch]; rosbag2 has no
/// column for the writer's source time, so each .db3 also holds the side table
/// `cooptraj_message_info(message_id, source_timestamp, writer_id)` and
/// `cooptraj_writers(id, guid)` (rosbag2 ignores tables it does not know).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::bag {

inline constexpr int kSchemaVersion = 3;                 ///< rosbag2 sqlite3 schema version (Humble)
inline constexpr const char* kRosDistro = "humble";      ///< schema.ros_distro
inline constexpr int kMetadataVersion = 5;               ///< metadata.yaml version (Humble)
inline constexpr const char* kStorageIdentifier = "sqlite3";
inline constexpr const char* kSerializationFormat = "cdr";
inline constexpr const char* kMetadataFileName = "metadata.yaml";

/// The ROS 2 name a DDS topic is stored under: "cooptraj/tracks" ->
/// "/cooptraj/tracks" (CoopTraj's DDS topics are plain names, without ROS 2's
/// "rt/" prefix; a name that already starts with '/' is kept).
[[nodiscard]] std::string ros_topic_name(std::string_view dds_topic);

/// The DDS topic a stored topic is played on: the leading '/' of a ROS name
/// removed (bags written before ROS names were used hold DDS names: kept).
[[nodiscard]] std::string dds_topic_name(std::string_view bag_topic);

/// The SQL statements that create an empty .db3 file (tables and index).
[[nodiscard]] const std::vector<std::string>& schema_statements();

/// One topic of a bag (a row of the `topics` table).
struct TopicInfo {
  std::string name;                                     ///< ROS name, e.g. "/cooptraj/detections"
  std::string type;                                     ///< ROS style, e.g. "cooptraj_msgs/msg/DetectionArray"
  std::string serialization_format = kSerializationFormat;
  std::string offered_qos_profiles;                     ///< rosbag2 YAML list, see offered_qos_profiles_yaml
};

/// The QoS a recorded writer offered, as rosbag2 describes it.
struct OfferedQos {
  bool reliable = true;
  int history_depth = 100;              ///< keep-last depth [samples]
  bool transient_local = false;
  DurationNs liveliness_lease_ns = 0;   ///< [ns]; 0 = infinite
  bool keep_all = false;                ///< history keep-all (depth then unused)
};

/// rosbag2's YAML text of a one-element QoS profile list (history, depth,
/// reliability, durability, deadline, lifespan, liveliness,
/// liveliness_lease_duration, avoid_ros_namespace_conventions).
[[nodiscard]] std::string offered_qos_profiles_yaml(const OfferedQos& qos);

/// A topic and how many messages it has.
struct TopicCount {
  TopicInfo topic;
  std::uint64_t message_count = 0;
};

/// One storage file of a bag.
struct FileInfo {
  std::string path;                   ///< relative to the bag directory, e.g. "run_0.db3"
  TimestampNs starting_time_ns = 0;   ///< first message [ns since epoch]
  DurationNs duration_ns = 0;         ///< last - first message [ns]
  std::uint64_t message_count = 0;
};

/// The content of metadata.yaml (rosbag2_bagfile_information).
struct BagMetadata {
  int version = kMetadataVersion;
  std::string storage_identifier = kStorageIdentifier;
  DurationNs duration_ns = 0;          ///< [ns]
  TimestampNs starting_time_ns = 0;    ///< [ns since epoch]
  std::uint64_t message_count = 0;
  std::vector<TopicCount> topics_with_message_count;
  std::string compression_format;      ///< always empty: CoopTraj does not compress
  std::string compression_mode;        ///< always empty
  std::vector<std::string> relative_file_paths;
  std::vector<FileInfo> files;
};

/// The metadata.yaml text of `metadata`.
[[nodiscard]] std::string to_metadata_yaml(const BagMetadata& metadata);

/// Parses metadata.yaml text; a missing key or a wrong value type is an
/// kInvalidArgument status naming the key.
[[nodiscard]] Result<BagMetadata> parse_metadata_yaml(std::string_view text);

/// Where `claimed` (metadata.yaml) disagrees with `actual` (the databases):
/// one human-readable line per difference; empty when they agree.
[[nodiscard]] std::vector<std::string> compare_metadata(const BagMetadata& claimed, const BagMetadata& actual);

/// When to start a new .db3 file. 0 = no limit.
struct SplitPolicy {
  std::uint64_t max_bag_size_bytes = 0;  ///< [bytes] of one file
  DurationNs max_bag_duration_ns = 0;    ///< [ns] of receive time in one file
};

/// Whether a message received at `stamp_ns` goes into a new file, given the
/// current file's size and first stamp. A file always takes its first message.
[[nodiscard]] bool should_split(const SplitPolicy& policy, std::uint64_t file_size_bytes,
                                std::uint64_t file_message_count, TimestampNs file_start_ns,
                                TimestampNs stamp_ns) noexcept;

/// Name of storage file `index` of the bag directory called `bag_name`: "NAME_<index>.db3".
[[nodiscard]] std::string storage_file_name(std::string_view bag_name, std::size_t index);

/// Per-topic numbers of a bag, as `info` prints them.
struct TopicSummary {
  std::string name;
  std::string type;
  std::uint64_t message_count = 0;
  TimestampNs first_ns = 0;   ///< first receive stamp [ns since epoch]
  TimestampNs last_ns = 0;    ///< last receive stamp [ns since epoch]
  /// Mean rate [Hz]: (count - 1) / (last - first); 0 with fewer than 2 messages.
  [[nodiscard]] double rate_hz() const noexcept;
};

/// What `cooptraj-bag info` prints.
struct BagSummary {
  std::string path;
  std::vector<std::string> files;
  std::uint64_t size_bytes = 0;
  std::uint64_t message_count = 0;
  TimestampNs start_ns = 0;  ///< [ns since epoch]
  TimestampNs end_ns = 0;    ///< [ns since epoch]
  std::vector<TopicSummary> topics;
  std::vector<std::string> problems;  ///< unreadable files, stale metadata.yaml, ...
};

/// The human-readable report of `summary` (topics, types, counts, duration,
/// time range, per-topic rate, problems).
[[nodiscard]] std::string format_summary(const BagSummary& summary);

/// "2026-12-12 11:25:45.123456789 UTC" for a stamp [ns since epoch].
[[nodiscard]] std::string format_utc(TimestampNs stamp_ns);

}  // namespace cooptraj::bag
