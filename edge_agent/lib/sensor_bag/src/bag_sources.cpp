// BagByteSource / BagCanBus: raw sensor streams replayed from a rosbag2 bag.

#include "cooptraj/sensor_bag/bag_sources.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sensor_bag/raw_messages.hpp"

namespace cooptraj::sensor_bag {

std::string select_topic(const bag::BagReader& reader, const std::filesystem::path& bag_path,
                         const std::string& topic, std::string_view type) {
  std::vector<std::string> candidates;
  for (const bag::TopicCount& t : reader.metadata().topics_with_message_count) {
    if (t.topic.type != type) continue;
    if (!topic.empty() && t.topic.name != topic) continue;
    if (std::find(candidates.begin(), candidates.end(), t.topic.name) == candidates.end()) {
      candidates.push_back(t.topic.name);
    }
  }
  if (candidates.empty()) {
    throw IoError(bag_path.string() + ": no topic " + (topic.empty() ? "" : "'" + topic + "' ") + "of type " +
                  std::string(type));
  }
  if (candidates.size() > 1) {
    std::string names;
    for (const auto& c : candidates) names += (names.empty() ? "" : ", ") + c;
    throw IoError(bag_path.string() + ": several topics of type " + std::string(type) + " (" + names +
                  "): name the one to replay");
  }
  return candidates.front();
}

namespace {

std::unique_ptr<bag::BagReader> open_reader(const std::filesystem::path& path) {
  return std::make_unique<bag::BagReader>(path);  // throws IoError naming the path
}

/// Consecutive cursor errors after which a replay gives up (the cursor moves
/// to the next file after each, so this is only a guard against a loop).
constexpr int kMaxConsecutiveErrors = 1000;

bag::ReadOptions only(const std::string& topic) {
  bag::ReadOptions options;
  options.topics = {topic};
  return options;
}

}  // namespace

// ---------------------------------------------------------------- BagByteSource

BagByteSource::BagByteSource(const std::filesystem::path& bag_path, const std::string& topic)
    : path_(bag_path),
      reader_(open_reader(bag_path)),
      topic_(select_topic(*reader_, bag_path, topic, kRawBytesType)) {
  cursor_.emplace(reader_->messages(only(topic_)));
  fetch();
}

BagByteSource::~BagByteSource() = default;

void BagByteSource::fetch() {
  pending_.reset();
  bag::StoredMessage message;
  for (int errors = 0; errors < kMaxConsecutiveErrors;) {
    Result<bool> more = cursor_->next(message);
    if (!more) {  // a damaged file part: the cursor goes on with the next file
      ++problems_;
      ++errors;
      last_problem_ = more.status().to_string();
      continue;
    }
    if (!*more) return;
    Result<RawBytesMessage> parsed = parse_raw_bytes_cdr(message.cdr);
    Result<gnss_io::ByteChunk> chunk =
        parsed ? from_raw_bytes_message(std::move(parsed).value()) : Result<gnss_io::ByteChunk>(parsed.status());
    if (chunk && chunk->bytes.empty()) chunk = Status{StatusCode::kInvalidArgument, "RawBytes with no data"};
    if (!chunk) {
      ++problems_;
      last_problem_ = "message at " + std::to_string(message.receive_stamp_ns) + " ns: " + chunk.status().to_string();
      continue;
    }
    pending_ = std::move(chunk).value();
    return;
  }
}

Status BagByteSource::read(gnss_io::ByteChunk& out, DurationNs /*timeout_ns*/) {
  if (!pending_) return {StatusCode::kUnavailable, "end of bag " + path_.string()};
  out = std::move(*pending_);
  ++chunks_;
  fetch();
  return Status::ok();
}

std::string BagByteSource::describe() const { return "rosbag2 " + path_.string() + " " + topic_; }

// ---------------------------------------------------------------- BagCanBus

BagCanBus::BagCanBus(const std::filesystem::path& bag_path, const std::string& topic)
    : path_(bag_path),
      reader_(open_reader(bag_path)),
      topic_(select_topic(*reader_, bag_path, topic, kCanFrameType)) {
  cursor_.emplace(reader_->messages(only(topic_)));
  fetch();
}

BagCanBus::~BagCanBus() = default;

void BagCanBus::reject(const Status& status) {
  ++counters_.rejected;
  ++counters_.rejected_by_reason[status.code()];
  last_problem_ = status.to_string();
}

void BagCanBus::fetch() {
  pending_.reset();
  bag::StoredMessage message;
  for (int errors = 0; errors < kMaxConsecutiveErrors;) {
    Result<bool> more = cursor_->next(message);
    if (!more) {  // a damaged file part: the cursor goes on with the next file
      reject(more.status());
      ++errors;
      continue;
    }
    if (!*more) return;
    Result<CanFrameMessage> parsed = parse_can_frame_cdr(message.cdr);
    Result<can::CanFrame> frame = parsed ? from_can_frame_message(*parsed, message.receive_stamp_ns, message.source_stamp_ns)
                                         : Result<can::CanFrame>(parsed.status());
    if (!frame) {
      reject(frame.status());
      continue;
    }
    pending_ = std::move(frame).value();
    return;
  }
}

Result<can::CanFrame> BagCanBus::receive(DurationNs /*timeout_ns*/) {
  if (!pending_) return Status{StatusCode::kUnavailable, "end of bag " + path_.string()};
  can::CanFrame frame = std::move(*pending_);
  fetch();
  // Within a file the bag is in time order; a step back comes from the recording's clock.
  if (have_previous_ && frame.receive_stamp_ns < previous_receive_ns_) ++counters_.clock_jumps;
  have_previous_ = true;
  previous_receive_ns_ = frame.receive_stamp_ns;
  ++counters_.frames;
  if (frame.error) ++counters_.error_frames;
  return frame;
}

Status BagCanBus::send(const can::CanFrame& /*frame*/) {
  return {StatusCode::kUnavailable, "a bag replay cannot send"};
}

std::string BagCanBus::name() const { return "rosbag2:" + path_.string() + ":" + topic_; }

}  // namespace cooptraj::sensor_bag
