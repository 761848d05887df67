// rosbag2 (sqlite3 storage) reader for velodyne_msgs/msg/VelodyneScan, over cooptraj::bag's BagReader.

#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"

#include <algorithm>
#include <optional>
#include <utility>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar_io {
namespace {
constexpr const char* kScanType = "velodyne_msgs/msg/VelodyneScan";
}

struct Rosbag2VelodyneReader::Bag {
  explicit Bag(const std::filesystem::path& path) : reader(path) {}
  bag::BagReader reader;
  std::optional<bag::BagReader::Cursor> cursor;  ///< refers to `reader`
};

bool is_rosbag2(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (std::filesystem::exists(path / "metadata.yaml", ec)) return true;
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) {
      if (e.path().extension() == ".db3") return true;
    }
    return false;
  }
  return path.extension() == ".db3";
}

Rosbag2VelodyneReader::Rosbag2VelodyneReader(const std::filesystem::path& path, const std::string& topic)
    : bag_(std::make_unique<Bag>(path)) {  // throws IoError naming the path when nothing is readable
  // The topics read and the messages not read, as each file's topics table has them.
  const bag::BagReader& reader = bag_->reader;
  for (std::size_t file = 0; file < reader.files().size(); ++file) {
    for (const bag::TopicCount& t : reader.file_topics(file)) {
      if (t.topic.type != kScanType || (!topic.empty() && t.topic.name != topic)) {
        stats_.other_messages += t.message_count;
      } else if (std::find(topics_.begin(), topics_.end(), t.topic.name) == topics_.end()) {
        topics_.push_back(t.topic.name);
      }
    }
  }
  if (topics_.empty()) {
    throw IoError(path.string() + ": no topic of type " + kScanType + (topic.empty() ? "" : " named " + topic));
  }
  bag::ReadOptions options;
  options.types = {kScanType};
  if (!topic.empty()) options.topics = {topic};
  bag_->cursor.emplace(reader.messages(std::move(options)));
}

Rosbag2VelodyneReader::~Rosbag2VelodyneReader() = default;

std::optional<lidar::VelodyneScanMessage> Rosbag2VelodyneReader::next() {
  bag::StoredMessage message;
  for (;;) {
    const Result<bool> more = bag_->cursor->next(message);
    if (!more) {  // a damaged file part; the cursor goes on with the next file
      ++stats_.bad_messages;
      last_error_ = more.status().to_string();
      continue;
    }
    if (!*more) return std::nullopt;
    auto parsed = lidar::parse_velodyne_scan_cdr(message.cdr);
    if (!parsed) {
      ++stats_.bad_messages;
      last_error_ = parsed.status().to_string();
      continue;
    }
    ++stats_.messages;
    return std::move(parsed).value();
  }
}

Rosbag2PacketSource::Rosbag2PacketSource(const std::filesystem::path& path, const std::string& topic)
    : path_(path), reader_(path, topic) {}

std::optional<RawPacket> Rosbag2PacketSource::next() {
  while (pending_.empty()) {
    auto scan = reader_.next();
    if (!scan) {
      finished_ = true;
      stats_.errors = reader_.stats().bad_messages;
      return std::nullopt;
    }
    for (auto& p : scan->packets) pending_.push_back(std::move(p));
  }
  lidar::VelodyneScanPacket p = std::move(pending_.front());
  pending_.pop_front();
  if (clock_.check(p.stamp_ns)) ++stats_.clock_jumps;
  RawPacket raw;
  raw.stamp_ns = p.stamp_ns;
  raw.bytes = std::move(p.data);
  ++stats_.packets;
  stats_.bytes += raw.bytes.size();
  stats_.errors = reader_.stats().bad_messages;
  return raw;
}

}  // namespace cooptraj::lidar_io
