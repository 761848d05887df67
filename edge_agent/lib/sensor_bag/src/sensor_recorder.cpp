// SensorRecorder: raw sensor streams into a rosbag2 bag.

#include "cooptraj/sensor_bag/sensor_recorder.hpp"

#include <algorithm>
#include <utility>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sensor_bag/raw_messages.hpp"

namespace cooptraj::sensor_bag {
namespace {

bag::BagWriterOptions writer_options(const SensorRecorderConfig& config) {
  bag::BagWriterOptions options;
  options.split = config.split;
  options.commit_max_messages = config.commit_max_messages;
  return options;
}

/// The bag directory, once the rest of the config is known to be valid (so a
/// ConfigError leaves no directory behind).
const std::filesystem::path& checked_directory(const SensorRecorderConfig& config) {
  if (config.max_packets_per_scan == 0) throw ConfigError("sensor recorder: max_packets_per_scan must be > 0");
  if (config.directory.empty()) throw ConfigError("sensor recorder: no bag directory given");
  return config.directory;
}

bool valid_prefix_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
}

}  // namespace

std::string normalize_topic_prefix(const std::string& prefix) {
  if (!std::all_of(prefix.begin(), prefix.end(), valid_prefix_char)) {
    throw ConfigError("topic prefix '" + prefix + "': only letters, digits, '_' and '/' are allowed");
  }
  std::string p = prefix;
  if (!p.empty() && p.front() != '/') p.insert(p.begin(), '/');
  while (!p.empty() && p.back() == '/') p.pop_back();
  if (p.find("//") != std::string::npos) throw ConfigError("topic prefix '" + prefix + "' has an empty name part");
  return p;
}

SensorRecorder::SensorRecorder(SensorRecorderConfig config)
    : config_(std::move(config)),
      lidar_topic_(normalize_topic_prefix(config_.topic_prefix) + std::string(kLidarTopicSuffix)),
      gnss_topic_(normalize_topic_prefix(config_.topic_prefix) + std::string(kGnssTopicSuffix)),
      can_topic_(normalize_topic_prefix(config_.topic_prefix) + std::string(kCanTopicSuffix)),
      writer_(checked_directory(config_), writer_options(config_)),
      lidar_{lidar_topic_, kVelodyneScanType, std::nullopt},
      gnss_{gnss_topic_, kRawBytesType, std::nullopt},
      can_{can_topic_, kCanFrameType, std::nullopt} {}

SensorRecorder::~SensorRecorder() { (void)close(); }

Status SensorRecorder::fail_locked(Status status) {
  if (stats_.first_error.is_ok()) stats_.first_error = status;
  return status;
}

Status SensorRecorder::refuse_locked() {
  ++stats_.refused_after_failure;
  if (closed_) return {StatusCode::kUnavailable, "sensor recorder " + config_.directory.string() + " is closed"};
  return {StatusCode::kUnavailable, "recording stopped after an earlier error: " + stats_.first_error.message()};
}

Status SensorRecorder::write_locked(Topic& topic, TimestampNs receive_stamp_ns, TimestampNs source_stamp_ns,
                                    const std::vector<std::uint8_t>& cdr) {
  if (!topic.index) {
    bag::TopicInfo info;
    info.name = topic.name;
    info.type = std::string(topic.type);
    info.offered_qos_profiles = bag::offered_qos_profiles_yaml(config_.offered_qos);
    Result<std::size_t> index = writer_.add_topic(info);
    if (!index) return fail_locked(index.status());
    topic.index = *index;
  }
  if (Status s = writer_.write(*topic.index, receive_stamp_ns, source_stamp_ns, {}, cdr); !s) return fail_locked(s);
  stats_.bag_bytes += cdr.size();
  return Status::ok();
}

Status SensorRecorder::flush_scan_locked(TimestampNs header_stamp_ns) {
  if (pending_.empty()) return Status::ok();
  lidar::VelodyneScanMessage scan;
  scan.header_stamp_ns = header_stamp_ns;
  scan.frame_id = config_.lidar_frame_id;
  scan.packets = std::move(pending_);
  pending_.clear();
  TimestampNs bag_ns = scan.packets.back().stamp_ns;
  // The bag is read in timestamp order: a stamp that steps back would reorder the stream.
  if (have_lidar_bag_ns_ && bag_ns < last_lidar_bag_ns_) {
    bag_ns = last_lidar_bag_ns_;
    ++stats_.stamps_held_back;
  }
  const std::vector<std::uint8_t> cdr = lidar::encode_velodyne_scan_cdr(scan);
  if (Status s = write_locked(lidar_, bag_ns, 0, cdr); !s) {
    stats_.lidar_packets_lost += scan.packets.size();
    return s;
  }
  last_lidar_bag_ns_ = bag_ns;
  have_lidar_bag_ns_ = true;
  ++stats_.lidar_scans;
  stats_.lidar_packets += scan.packets.size();
  return Status::ok();
}

Status SensorRecorder::add_lidar_packet(const lidar_io::RawPacket& packet) {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  if (packet.bytes.size() != kVelodynePacketBytes) {
    ++stats_.lidar_not_recordable;
    return {StatusCode::kInvalidArgument, "lidar packet of " + std::to_string(packet.bytes.size()) +
                                              " bytes: a VelodyneScan holds 1206-byte packets only"};
  }
  pending_.push_back(lidar::VelodyneScanPacket{packet.stamp_ns, packet.bytes});
  if (pending_.size() >= config_.max_packets_per_scan) return flush_scan_locked(pending_.front().stamp_ns);
  return Status::ok();
}

Status SensorRecorder::end_scan(TimestampNs header_stamp_ns) {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  return flush_scan_locked(header_stamp_ns);
}

Status SensorRecorder::add_gnss_chunk(const gnss_io::ByteChunk& chunk, TimestampNs fallback_receive_ns) {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  if (chunk.bytes.empty()) {
    ++stats_.gnss_not_recordable;
    return {StatusCode::kInvalidArgument, "empty GNSS chunk"};
  }
  Result<RawBytesMessage> message = to_raw_bytes_message(chunk);
  Result<std::vector<std::uint8_t>> cdr = message ? encode_raw_bytes_cdr(*message) : Result<std::vector<std::uint8_t>>(message.status());
  if (!cdr) {
    ++stats_.gnss_not_recordable;
    return cdr.status();
  }
  TimestampNs bag_ns = chunk.has_receive_time ? chunk.receive_stamp_ns : fallback_receive_ns;
  if (have_gnss_bag_ns_ && bag_ns < last_gnss_bag_ns_) {
    bag_ns = last_gnss_bag_ns_;
    ++stats_.stamps_held_back;
  }
  if (Status s = write_locked(gnss_, bag_ns, 0, *cdr); !s) return s;
  last_gnss_bag_ns_ = bag_ns;
  have_gnss_bag_ns_ = true;
  ++stats_.gnss_chunks;
  stats_.gnss_bytes += chunk.bytes.size();
  return Status::ok();
}

Status SensorRecorder::add_can_frame(const can::CanFrame& frame) {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  Result<CanFrameMessage> message = to_can_frame_message(frame);
  Result<std::vector<std::uint8_t>> cdr = message ? encode_can_frame_cdr(*message) : Result<std::vector<std::uint8_t>>(message.status());
  if (!cdr) {
    ++stats_.can_not_recordable;
    return cdr.status();
  }
  if (Status s = write_locked(can_, frame.receive_stamp_ns, frame.sensor_stamp_ns.value_or(0), *cdr); !s) return s;
  ++stats_.can_frames;
  return Status::ok();
}

Status SensorRecorder::add_image(const CompressedImage& image) {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  if (image.data.empty()) {
    ++stats_.camera_not_recordable;
    return {StatusCode::kInvalidArgument, "empty camera image"};
  }
  CompressedImageMessage m;
  m.header.stamp_ns = image.header.sensor_stamp_ns;
  m.header.frame_id = image.header.frame_id;
  m.format = image.format;
  m.data = image.data;
  Result<std::vector<std::uint8_t>> cdr = encode_compressed_image_cdr(m);
  if (!cdr) {
    ++stats_.camera_not_recordable;
    return cdr.status();
  }
  std::string name = image.header.frame_id.empty() ? "camera" : image.header.frame_id;
  for (char& c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) c = '_';
  }
  const std::string topic = normalize_topic_prefix(config_.topic_prefix) + "/" + name + "/image_raw/compressed";
  Topic& t = images_.try_emplace(topic, Topic{topic, kCompressedImageType, std::nullopt}).first->second;
  if (Status s = write_locked(t, image.header.receive_stamp_ns, image.header.sensor_stamp_ns, *cdr); !s) return s;
  ++stats_.camera_images;
  return Status::ok();
}

Status SensorRecorder::commit() {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  if (Status s = writer_.commit(); !s) return fail_locked(s);
  return Status::ok();
}

Status SensorRecorder::write_metadata() {
  const std::lock_guard lock(mutex_);
  if (!recording_locked()) return refuse_locked();
  if (Status s = writer_.write_metadata(); !s) return fail_locked(s);
  return Status::ok();
}

Status SensorRecorder::close() {
  const std::lock_guard lock(mutex_);
  if (closed_) return stats_.first_error;
  closed_ = true;
  if (stats_.first_error.is_ok() && !pending_.empty()) (void)flush_scan_locked(pending_.front().stamp_ns);
  if (!pending_.empty()) {  // recording had stopped: these can no longer be written
    stats_.lidar_packets_lost += pending_.size();
    pending_.clear();
  }
  // Close even after an error: it ends the file cleanly and keeps what was committed.
  Status closed = writer_.close();
  if (!closed) (void)fail_locked(closed);
  return stats_.first_error;
}

SensorRecorderStats SensorRecorder::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

bool SensorRecorder::recording() const {
  const std::lock_guard lock(mutex_);
  return recording_locked();
}

}  // namespace cooptraj::sensor_bag
