// rosbag2 (sqlite3 storage) reader for velodyne_msgs/msg/VelodyneScan.

#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"

#include <sqlite3.h>

#include <algorithm>

#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar_io {
namespace {
constexpr const char* kScanType = "velodyne_msgs/msg/VelodyneScan";
}

struct Rosbag2VelodyneReader::Db {
  sqlite3* db = nullptr;
  sqlite3_stmt* stmt = nullptr;
  ~Db() {
    if (stmt != nullptr) sqlite3_finalize(stmt);
    if (db != nullptr) sqlite3_close(db);
  }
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
    : topic_filter_(topic) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) {
      if (e.path().extension() == ".db3") files_.push_back(e.path());
    }
    // rosbag2 splits are named <bag>_<index>.db3; order by the index.
    std::sort(files_.begin(), files_.end(), [](const auto& a, const auto& b) {
      auto index = [](const std::filesystem::path& p) {
        const std::string stem = p.stem().string();
        const auto us = stem.rfind('_');
        try {
          return us == std::string::npos ? 0L : std::stol(stem.substr(us + 1));
        } catch (const std::exception&) {
          return 0L;
        }
      };
      return index(a) != index(b) ? index(a) < index(b) : a < b;
    });
    if (files_.empty()) throw IoError(path.string() + ": no .db3 file in the rosbag2 directory");
  } else if (std::filesystem::is_regular_file(path, ec)) {
    files_.push_back(path);
  } else {
    throw IoError(path.string() + ": no such rosbag2 bag");
  }
  if (!open_next_file()) {
    throw IoError(path.string() + ": no topic of type " + kScanType + (topic.empty() ? "" : " named " + topic));
  }
}

Rosbag2VelodyneReader::~Rosbag2VelodyneReader() = default;

bool Rosbag2VelodyneReader::open_next_file() {
  while (file_index_ < files_.size()) {
    const std::filesystem::path file = files_[file_index_++];
    db_ = std::make_unique<Db>();
    if (sqlite3_open_v2(file.c_str(), &db_->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      throw IoError(file.string() + ": cannot open as sqlite3: " + sqlite3_errmsg(db_->db));
    }
    sqlite3_stmt* topics = nullptr;
    if (sqlite3_prepare_v2(db_->db, "SELECT id, name, type FROM topics", -1, &topics, nullptr) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_->db);
      throw IoError(file.string() + ": not a rosbag2 sqlite3 bag (" + why + ")");
    }
    std::vector<long long> ids;
    while (sqlite3_step(topics) == SQLITE_ROW) {
      const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(topics, 1));
      const auto* type = reinterpret_cast<const char*>(sqlite3_column_text(topics, 2));
      if (name == nullptr || type == nullptr) continue;
      if (std::string(type) != kScanType) continue;
      if (!topic_filter_.empty() && topic_filter_ != name) continue;
      ids.push_back(sqlite3_column_int64(topics, 0));
      if (std::find(topics_.begin(), topics_.end(), name) == topics_.end()) topics_.emplace_back(name);
    }
    sqlite3_finalize(topics);
    // Count the other messages once per file (they are not read).
    std::string in_list;
    for (std::size_t i = 0; i < ids.size(); ++i) in_list += (i ? "," : "") + std::to_string(ids[i]);
    if (ids.empty()) in_list = "-1";
    sqlite3_stmt* other = nullptr;
    const std::string count_sql = "SELECT COUNT(*) FROM messages WHERE topic_id NOT IN (" + in_list + ")";
    if (sqlite3_prepare_v2(db_->db, count_sql.c_str(), -1, &other, nullptr) == SQLITE_OK &&
        sqlite3_step(other) == SQLITE_ROW) {
      stats_.other_messages += static_cast<std::uint64_t>(sqlite3_column_int64(other, 0));
    }
    if (other != nullptr) sqlite3_finalize(other);
    if (ids.empty()) continue;
    const std::string sql = "SELECT timestamp, data FROM messages WHERE topic_id IN (" + in_list + ") ORDER BY timestamp, id";
    if (sqlite3_prepare_v2(db_->db, sql.c_str(), -1, &db_->stmt, nullptr) != SQLITE_OK) {
      throw IoError(file.string() + ": cannot query messages: " + sqlite3_errmsg(db_->db));
    }
    return true;
  }
  db_.reset();
  return false;
}

std::optional<lidar::VelodyneScanMessage> Rosbag2VelodyneReader::next() {
  while (db_ != nullptr) {
    const int rc = sqlite3_step(db_->stmt);
    if (rc == SQLITE_ROW) {
      const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(db_->stmt, 1));
      const int size = sqlite3_column_bytes(db_->stmt, 1);
      auto parsed = lidar::parse_velodyne_scan_cdr({blob, static_cast<std::size_t>(std::max(size, 0))});
      if (!parsed) {
        ++stats_.bad_messages;
        last_error_ = parsed.status().to_string();
        continue;
      }
      ++stats_.messages;
      return std::move(parsed).value();
    }
    if (rc != SQLITE_DONE) {
      ++stats_.bad_messages;
      last_error_ = std::string("sqlite3: ") + sqlite3_errmsg(db_->db);
    }
    if (!open_next_file()) return std::nullopt;
  }
  return std::nullopt;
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
