#include "cooptraj/bag/storage.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/saturating.hpp"

namespace cooptraj::bag {
namespace fs = std::filesystem;

namespace {

/// Bytes a stored message costs beyond its payload (row, index and side-table
/// entries), for the size split [bytes]. Measured roughly on small messages.
constexpr std::uint64_t kRowOverheadBytes = 48;

Status sqlite_status(sqlite3* db, int rc, const fs::path& file, const char* what) {
  const int saved_errno = errno;  // sqlite does not always keep the OS error of a failed write
  const int primary = rc & 0xff;
  const int extended = db != nullptr ? sqlite3_extended_errcode(db) : rc;
  int os_error = db != nullptr ? sqlite3_system_errno(db) : 0;
  if (os_error == 0) os_error = saved_errno;
  std::string message = file.string() + ": " + what + ": " + (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
  const bool write_failed = primary == SQLITE_IOERR && (extended == SQLITE_IOERR_WRITE || extended == SQLITE_IOERR_FSYNC ||
                                                        extended == SQLITE_IOERR_TRUNCATE || extended == SQLITE_IOERR);
  if (primary == SQLITE_FULL ||
      (write_failed && (os_error == ENOSPC || os_error == EFBIG || os_error == EDQUOT))) {
    return {StatusCode::kIoError, "disk full writing " + file.string() + " (" + what + ": " +
                                      (os_error != 0 ? std::strerror(os_error) : sqlite3_errstr(rc)) +
                                      "): recording stopped; everything committed before is kept"};
  }
  if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB) {
    return {StatusCode::kInvalidArgument, message + " (corrupt or not a database)"};
  }
  return {StatusCode::kIoError, message};
}

std::string bag_name_of(const fs::path& directory) {
  fs::path p = directory.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name = p.filename().string();
  return name.empty() ? std::string("bag") : name;
}

/// Index N of "NAME_N.db3", for ordering split files; max when there is none.
std::size_t split_index(const fs::path& file) {
  const std::string stem = file.stem().string();
  const std::size_t underscore = stem.rfind('_');
  if (underscore == std::string::npos || underscore + 1 >= stem.size()) return std::numeric_limits<std::size_t>::max();
  std::size_t value = 0;
  for (std::size_t i = underscore + 1; i < stem.size(); ++i) {
    if (stem[i] < '0' || stem[i] > '9') return std::numeric_limits<std::size_t>::max();
    value = value * 10 + static_cast<std::size_t>(stem[i] - '0');
  }
  return value;
}

std::string column_text(sqlite3_stmt* statement, int column) {
  const unsigned char* text = sqlite3_column_text(statement, column);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
}

void add_to_file_info(FileInfo& file, TimestampNs stamp_ns) {
  if (file.message_count == 0) {
    file.starting_time_ns = stamp_ns;
    file.duration_ns = 0;
  } else if (stamp_ns < file.starting_time_ns) {
    file.duration_ns = saturating_add(file.duration_ns, saturating_sub(file.starting_time_ns, stamp_ns));
    file.starting_time_ns = stamp_ns;
  } else {
    file.duration_ns = std::max(file.duration_ns, saturating_sub(stamp_ns, file.starting_time_ns));
  }
  ++file.message_count;
}

/// Bag start and duration from its files.
void update_totals(BagMetadata& m) {
  m.message_count = 0;
  TimestampNs first = std::numeric_limits<TimestampNs>::max();
  TimestampNs last = std::numeric_limits<TimestampNs>::min();
  for (const FileInfo& f : m.files) {
    if (f.message_count == 0) continue;
    m.message_count += f.message_count;
    first = std::min(first, f.starting_time_ns);
    last = std::max(last, f.starting_time_ns + f.duration_ns);
  }
  m.starting_time_ns = m.message_count > 0 ? first : 0;
  m.duration_ns = m.message_count > 0 ? last - first : 0;
}

}  // namespace

// ---- BagWriter ---------------------------------------------------------------

BagWriter::BagWriter(const fs::path& directory, BagWriterOptions options)
    : directory_(directory), bag_name_(bag_name_of(directory)), options_(options) {
  std::error_code ec;
  if (fs::exists(directory_, ec) && !(fs::is_directory(directory_, ec) && fs::is_empty(directory_, ec))) {
    throw IoError("bag directory " + directory_.string() + " already exists and is not empty");
  }
  fs::create_directories(directory_, ec);
  if (ec) throw IoError("cannot create bag directory " + directory_.string() + ": " + ec.message());
  if (options_.commit_max_messages == 0) options_.commit_max_messages = 1;
  if (Status s = open_file(); !s) throw IoError(s.message());
  if (Status s = write_metadata(); !s) throw IoError(s.message());
}

BagWriter::~BagWriter() { (void)close(); }

Status BagWriter::exec(const char* sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
  sqlite3_free(error);
  if (rc != SQLITE_OK) return sqlite_status(db_, rc, directory_ / metadata_.relative_file_paths.back(), sql);
  return Status::ok();
}

Status BagWriter::fail(Status status) {
  if (failure_.is_ok()) failure_ = status;
  if (db_ != nullptr && in_transaction_) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);  // may already be rolled back (SQLITE_FULL)
  }
  in_transaction_ = false;
  uncommitted_ = 0;
  return failure_;
}

Status BagWriter::open_file() {
  const std::string name = storage_file_name(bag_name_, metadata_.files.size());
  const fs::path path = directory_ / name;
  int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) {
    Status s = sqlite_status(db_, rc, path, "open");
    sqlite3_close(db_);
    db_ = nullptr;
    return s;
  }
  metadata_.relative_file_paths.push_back(name);
  metadata_.files.push_back(FileInfo{name, 0, 0, 0});
  if (Status s = exec(options_.wal ? "PRAGMA journal_mode=WAL" : "PRAGMA journal_mode=MEMORY"); !s) return fail(s);
  if (Status s = exec(options_.wal ? "PRAGMA synchronous=NORMAL" : "PRAGMA synchronous=OFF"); !s) return fail(s);
  if (Status s = exec("BEGIN"); !s) return fail(s);
  in_transaction_ = true;
  for (const std::string& sql : schema_statements()) {
    if (Status s = exec(sql.c_str()); !s) return fail(s);
  }
  const char* insert_message = "INSERT INTO messages(id,topic_id,timestamp,data) VALUES(?,?,?,?)";
  const char* insert_info = "INSERT INTO cooptraj_message_info(message_id,source_timestamp,writer_id) VALUES(?,?,?)";
  rc = sqlite3_prepare_v2(db_, insert_message, -1, &insert_message_, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(db_, insert_info, -1, &insert_info_, nullptr);
  if (rc != SQLITE_OK) return fail(sqlite_status(db_, rc, path, "prepare"));
  next_message_id_ = 1;
  file_bytes_written_ = 0;
  writers_.clear();
  topic_in_file_.assign(metadata_.topics_with_message_count.size(), false);
  // Every topic known so far is declared in each file, as rosbag2 does after a split.
  for (std::size_t i = 0; i < metadata_.topics_with_message_count.size(); ++i) {
    rc = insert_topic_row(i + 1, metadata_.topics_with_message_count[i].topic);
    if (rc != SQLITE_DONE) return fail(sqlite_status(db_, rc, path, "insert topic"));
    topic_in_file_[i] = true;
  }
  return commit();
}

int BagWriter::insert_topic_row(std::size_t id, const TopicInfo& topic) {
  sqlite3_stmt* st = nullptr;
  int rc = sqlite3_prepare_v2(db_, "INSERT INTO topics(id,name,type,serialization_format,offered_qos_profiles) "
                                   "VALUES(?,?,?,?,?)", -1, &st, nullptr);
  if (rc == SQLITE_OK) {
    sqlite3_bind_int64(st, 1, static_cast<sqlite3_int64>(id));
    sqlite3_bind_text(st, 2, topic.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, topic.type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, topic.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 5, topic.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
    rc = sqlite3_step(st);
  }
  sqlite3_finalize(st);
  return rc;
}

Status BagWriter::close_file() {
  Status result = commit();
  sqlite3_finalize(insert_message_);
  sqlite3_finalize(insert_info_);
  insert_message_ = nullptr;
  insert_info_ = nullptr;
  if (db_ != nullptr) {
    if (result) {
      // Leave a plain rollback-journal file behind (no -wal/-shm needed to read it).
      sqlite3_exec(db_, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
    }
    sqlite3_close(db_);
    db_ = nullptr;
  }
  return result;
}

Status BagWriter::begin_if_needed() {
  if (in_transaction_) return Status::ok();
  if (Status s = exec("BEGIN"); !s) return fail(s);
  in_transaction_ = true;
  return Status::ok();
}

Result<std::size_t> BagWriter::add_topic(const TopicInfo& topic) {
  auto& topics = metadata_.topics_with_message_count;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (topics[i].topic.name == topic.name) return i;
  }
  if (!failure_.is_ok()) return failure_;
  if (closed_) return Status{StatusCode::kUnavailable, "bag " + directory_.string() + " is closed"};
  if (Status s = begin_if_needed(); !s) return s;
  const int rc = insert_topic_row(topics.size() + 1, topic);
  if (rc != SQLITE_DONE) {
    return fail(sqlite_status(db_, rc, directory_ / metadata_.relative_file_paths.back(), "insert topic"));
  }
  topics.push_back(TopicCount{topic, 0});
  topic_in_file_.push_back(true);
  return topics.size() - 1;
}

Status BagWriter::write(std::size_t topic_index, TimestampNs receive_stamp_ns, TimestampNs source_stamp_ns,
                        std::string_view writer_id, std::span<const std::uint8_t> cdr) {
  if (!failure_.is_ok()) return failure_;
  if (closed_) return {StatusCode::kUnavailable, "bag " + directory_.string() + " is closed"};
  auto& topics = metadata_.topics_with_message_count;
  if (topic_index >= topics.size()) {
    return {StatusCode::kNotFound, "topic index " + std::to_string(topic_index) + " was not added"};
  }
  const FileInfo& current = metadata_.files.back();
  if (should_split(options_.split, current_file_size_bytes(), current.message_count, current.starting_time_ns,
                   receive_stamp_ns)) {
    if (Status s = close_file(); !s) return fail(s);
    if (Status s = open_file(); !s) return fail(s);
  }
  if (Status s = begin_if_needed(); !s) return s;
  const fs::path& file = metadata_.relative_file_paths.back();

  std::int64_t writer_row = 0;
  if (!writer_id.empty()) {
    for (const auto& [guid, row] : writers_) {
      if (guid == writer_id) writer_row = row;
    }
    if (writer_row == 0) {
      writer_row = static_cast<std::int64_t>(writers_.size() + 1);
      sqlite3_stmt* st = nullptr;
      int rc = sqlite3_prepare_v2(db_, "INSERT INTO cooptraj_writers(id,guid) VALUES(?,?)", -1, &st, nullptr);
      if (rc == SQLITE_OK) {
        sqlite3_bind_int64(st, 1, writer_row);
        sqlite3_bind_text(st, 2, writer_id.data(), static_cast<int>(writer_id.size()), SQLITE_TRANSIENT);
        rc = sqlite3_step(st);
      }
      sqlite3_finalize(st);
      if (rc != SQLITE_DONE) return fail(sqlite_status(db_, rc, directory_ / file, "insert writer"));
      writers_.emplace_back(std::string(writer_id), writer_row);
    }
  }

  const std::int64_t id = next_message_id_;
  sqlite3_reset(insert_message_);
  sqlite3_bind_int64(insert_message_, 1, id);
  sqlite3_bind_int64(insert_message_, 2, static_cast<sqlite3_int64>(topic_index + 1));
  sqlite3_bind_int64(insert_message_, 3, receive_stamp_ns);
  sqlite3_bind_blob64(insert_message_, 4, cdr.data(), cdr.size(), SQLITE_STATIC);
  int rc = sqlite3_step(insert_message_);
  if (rc != SQLITE_DONE) return fail(sqlite_status(db_, rc, directory_ / file, "insert message"));
  sqlite3_reset(insert_info_);
  sqlite3_bind_int64(insert_info_, 1, id);
  sqlite3_bind_int64(insert_info_, 2, source_stamp_ns);
  sqlite3_bind_int64(insert_info_, 3, writer_row);
  rc = sqlite3_step(insert_info_);
  if (rc != SQLITE_DONE) return fail(sqlite_status(db_, rc, directory_ / file, "insert message info"));
  sqlite3_reset(insert_message_);  // release the blob before the caller's buffer goes

  ++next_message_id_;
  ++topics[topic_index].message_count;
  add_to_file_info(metadata_.files.back(), receive_stamp_ns);
  file_bytes_written_ += cdr.size() + kRowOverheadBytes;
  ++uncommitted_;
  if (options_.transaction_per_message || uncommitted_ >= options_.commit_max_messages) return commit();
  return Status::ok();
}

Status BagWriter::commit() {
  if (!failure_.is_ok()) return failure_;
  if (db_ == nullptr || !in_transaction_) return Status::ok();
  if (Status s = exec("COMMIT"); !s) return fail(s);
  in_transaction_ = false;
  uncommitted_ = 0;
  return Status::ok();
}

BagMetadata BagWriter::metadata() const {
  BagMetadata m = metadata_;
  update_totals(m);
  return m;
}

std::uint64_t BagWriter::current_file_size_bytes() const { return file_bytes_written_; }

Status BagWriter::write_metadata() {
  const BagMetadata m = metadata();
  const std::string yaml = to_metadata_yaml(m);
  if (failure_.is_ok() && db_ != nullptr) {
    if (Status s = begin_if_needed(); !s) return s;
    sqlite3_stmt* st = nullptr;
    int rc = sqlite3_prepare_v2(db_, "INSERT OR REPLACE INTO metadata(id,metadata_version,metadata) VALUES(1,?,?)", -1,
                                &st, nullptr);
    if (rc == SQLITE_OK) {
      sqlite3_bind_int(st, 1, kMetadataVersion);
      sqlite3_bind_text(st, 2, yaml.c_str(), static_cast<int>(yaml.size()), SQLITE_TRANSIENT);
      rc = sqlite3_step(st);
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
      return fail(sqlite_status(db_, rc, directory_ / m.relative_file_paths.back(), "write metadata row"));
    }
    if (Status s = commit(); !s) return s;
  }
  // Atomic replace: a crash leaves either the old or the new metadata.yaml.
  const fs::path target = directory_ / kMetadataFileName;
  const fs::path temporary = directory_ / (std::string(kMetadataFileName) + ".tmp");
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << yaml;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temporary, ec);
      return {StatusCode::kIoError, "cannot write " + temporary.string() + ": " + std::strerror(errno)};
    }
  }
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) return {StatusCode::kIoError, "cannot replace " + target.string() + ": " + ec.message()};
  return Status::ok();
}

Status BagWriter::close() {
  if (closed_) return failure_;
  Status result = commit();
  if (Status s = write_metadata(); result && !s) result = s;
  if (Status s = close_file(); result && !s) result = s;
  closed_ = true;
  return result.is_ok() ? failure_ : result;
}

// ---- BagReader ---------------------------------------------------------------

struct BagReader::File {
  fs::path path;
  sqlite3* db = nullptr;
  std::map<std::int64_t, TopicInfo> topics;  ///< by topics.id
  std::vector<TopicCount> topic_counts;      ///< `topics` in id order, with their message counts
  bool has_info_tables = false;
  bool damaged = false;  ///< a full scan failed: read in rowid order up to the damage
  /// A damaged file's second connection, for the side-table lookups: on `db`, sqlite re-reads a
  /// damaged schema for every lookup, and that schema change re-prepares the cursor's statement,
  /// which then starts again from its first row (the cursor handed out the same messages forever).
  sqlite3* info_db = nullptr;
  ~File() {
    sqlite3_close(info_db);
    sqlite3_close(db);
  }
};

BagReader::BagReader(const fs::path& path) : path_(path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError("bag " + path.string() + " does not exist");
  if (fs::is_directory(path, ec)) {
    const fs::path meta = path / kMetadataFileName;
    if (fs::exists(meta, ec)) {
      std::ifstream in(meta, std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      Result<BagMetadata> parsed = parse_metadata_yaml(text.str());
      if (parsed) {
        claimed_ = std::move(parsed.value());
      } else {
        problems_.push_back(meta.string() + ": " + parsed.status().message() + " (ignored; reading the databases)");
      }
    } else {
      problems_.push_back(meta.string() + ": missing (reading the databases)");
    }
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.path().extension() == ".db3") files_.push_back(entry.path());
    }
    std::sort(files_.begin(), files_.end(), [](const fs::path& a, const fs::path& b) {
      const std::size_t ia = split_index(a);
      const std::size_t ib = split_index(b);
      return ia != ib ? ia < ib : a < b;
    });
    if (claimed_) {
      for (const std::string& rel : claimed_->relative_file_paths) {
        if (!fs::exists(path / rel, ec)) problems_.push_back((path / rel).string() + ": listed in metadata.yaml but missing");
      }
    }
  } else {
    files_.push_back(path);
  }
  if (files_.empty()) throw IoError("bag " + path.string() + ": no .db3 storage file");
  for (const fs::path& file : files_) open_file(file);
  const bool any_open = std::any_of(open_.begin(), open_.end(), [](const auto& f) { return f->db != nullptr; });
  if (!any_open) {
    std::string why;
    for (const std::string& p : problems_) why += "; " + p;
    throw IoError("bag " + path.string() + ": no readable storage file" + why);
  }
  // Totals from the per-topic stats (merged over files by topic name).
  for (TopicStats& s : stats_) {
    actual_.topics_with_message_count.push_back(TopicCount{s.topic, s.message_count});
  }
  update_totals(actual_);
  if (claimed_) {
    for (const std::string& d : compare_metadata(*claimed_, actual_)) {
      problems_.push_back((path / kMetadataFileName).string() + " is stale: " + d + " (trusting the database)");
    }
  }
}

BagReader::~BagReader() = default;

void BagReader::open_file(const fs::path& path) {
  auto file = std::make_unique<File>();
  file->path = path;
  FileInfo info{path.filename().string(), 0, 0, 0};
  auto give_up = [&](const std::string& why) {
    problems_.push_back(path.string() + ": " + why);
    sqlite3_close(file->db);
    file->db = nullptr;
    open_.push_back(std::move(file));
  };
  // Read-write so that sqlite can replay a WAL left by a killed recorder; nothing is written.
  int rc = sqlite3_open_v2(path.c_str(), &file->db, SQLITE_OPEN_READWRITE, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_close(file->db);
    file->db = nullptr;
    rc = sqlite3_open_v2(path.c_str(), &file->db, SQLITE_OPEN_READONLY, nullptr);
  }
  if (rc != SQLITE_OK) return give_up(std::string("cannot open: ") + sqlite3_errstr(rc));
  sqlite3_busy_timeout(file->db, 2000);

  // Tables present?
  sqlite3_stmt* st = nullptr;
  std::vector<std::string> tables;
  auto list_tables = [&] {
    tables.clear();
    rc = sqlite3_prepare_v2(file->db, "SELECT name FROM sqlite_master WHERE type='table'", -1, &st, nullptr);
    while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(st)) == SQLITE_ROW) {
      tables.push_back(column_text(st, 0));
    }
    sqlite3_finalize(st);
    st = nullptr;
  };
  list_tables();
  std::string tables_error = sqlite3_errmsg(file->db);
  if ((rc & 0xff) == SQLITE_CORRUPT) {
    // A truncated file: its header claims more pages than there are. sqlite
    // accepts that with writable_schema (nothing is written here) and reads
    // the pages that are left.
    sqlite3_exec(file->db, "PRAGMA writable_schema=ON", nullptr, nullptr, nullptr);
    list_tables();
    if (rc == SQLITE_DONE) {
      file->damaged = true;
      problems_.push_back(path.string() + ": " + tables_error + " (truncated?); reading what is left");
    }
  }
  if (rc != SQLITE_DONE) return give_up("not a readable sqlite3 database: " + tables_error);
  auto has = [&](const char* name) { return std::find(tables.begin(), tables.end(), name) != tables.end(); };
  if (!has("messages") || !has("topics")) return give_up("not a rosbag2 database (no messages/topics table)");
  file->has_info_tables = has("cooptraj_message_info") && has("cooptraj_writers");
  if (has("schema")) {
    rc = sqlite3_prepare_v2(file->db, "SELECT schema_version FROM schema", -1, &st, nullptr);
    if (rc == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) != kSchemaVersion) {
      problems_.push_back(path.string() + ": schema version " + std::to_string(sqlite3_column_int(st, 0)) +
                          " (expected " + std::to_string(kSchemaVersion) + "); reading anyway");
    }
    sqlite3_finalize(st);
  }

  rc = sqlite3_prepare_v2(file->db, "SELECT id,name,type,serialization_format,offered_qos_profiles FROM topics", -1,
                          &st, nullptr);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(st)) == SQLITE_ROW) {
    file->topics[sqlite3_column_int64(st, 0)] =
        TopicInfo{column_text(st, 1), column_text(st, 2), column_text(st, 3), column_text(st, 4)};
  }
  const std::string topics_error = sqlite3_errmsg(file->db);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) return give_up("cannot read the topics table: " + topics_error);

  // Per-topic counts; a damaged file is scanned in rowid order up to the damage.
  std::map<std::int64_t, TopicStats> per_topic;
  auto account = [&](std::int64_t topic_id, std::uint64_t count, TimestampNs first, TimestampNs last) {
    TopicStats& s = per_topic[topic_id];
    if (s.message_count == 0) {
      s.first_ns = first;
      s.last_ns = last;
    }
    s.first_ns = std::min(s.first_ns, first);
    s.last_ns = std::max(s.last_ns, last);
    s.message_count += count;
  };
  rc = sqlite3_prepare_v2(file->db,
                          "SELECT topic_id,COUNT(*),MIN(timestamp),MAX(timestamp) FROM messages GROUP BY topic_id", -1,
                          &st, nullptr);
  while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(st)) == SQLITE_ROW) {
    account(sqlite3_column_int64(st, 0), static_cast<std::uint64_t>(sqlite3_column_int64(st, 1)),
            sqlite3_column_int64(st, 2), sqlite3_column_int64(st, 3));
  }
  std::string scan_error = sqlite3_errmsg(file->db);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) {
    file->damaged = true;
    per_topic.clear();
    rc = sqlite3_prepare_v2(file->db, "SELECT topic_id,timestamp FROM messages ORDER BY id", -1, &st, nullptr);
    std::uint64_t readable = 0;
    while ((rc == SQLITE_OK || rc == SQLITE_ROW) && (rc = sqlite3_step(st)) == SQLITE_ROW) {
      const TimestampNs stamp = sqlite3_column_int64(st, 1);
      account(sqlite3_column_int64(st, 0), 1, stamp, stamp);
      ++readable;
    }
    sqlite3_finalize(st);
    problems_.push_back(path.string() + ": damaged (" + scan_error + "); " + std::to_string(readable) +
                        " messages readable before the damage");
  }
  for (auto& [topic_id, s] : per_topic) {
    const auto t = file->topics.find(topic_id);
    if (t == file->topics.end()) {
      problems_.push_back(path.string() + ": " + std::to_string(s.message_count) + " messages of unknown topic id " +
                          std::to_string(topic_id) + " (skipped)");
      continue;
    }
    s.topic = t->second;
    // Named captures, not the bindings: clang before 16 cannot capture a structured binding (fuzz_rosbag2).
    auto merged = std::find_if(stats_.begin(), stats_.end(),
                               [&name = s.topic.name](const TopicStats& x) { return x.topic.name == name; });
    if (merged == stats_.end()) {
      stats_.push_back(s);
    } else {
      merged->first_ns = merged->message_count == 0 ? s.first_ns : std::min(merged->first_ns, s.first_ns);
      merged->last_ns = merged->message_count == 0 ? s.last_ns : std::max(merged->last_ns, s.last_ns);
      merged->message_count += s.message_count;
    }
    if (info.message_count == 0) {
      info.starting_time_ns = s.first_ns;
      info.duration_ns = saturating_sub(s.last_ns, s.first_ns);
    } else {
      const TimestampNs first = std::min(info.starting_time_ns, s.first_ns);
      const TimestampNs last = std::max(saturating_add(info.starting_time_ns, info.duration_ns), s.last_ns);
      info.starting_time_ns = first;
      info.duration_ns = saturating_sub(last, first);
    }
    info.message_count += s.message_count;
  }
  for (const auto& [id, t] : file->topics) {
    const auto counted = per_topic.find(id);
    file->topic_counts.push_back(TopicCount{t, counted == per_topic.end() ? 0 : counted->second.message_count});
  }
  // Topics declared but without messages still appear (count 0).
  for (const auto& [id, t] : file->topics) {
    if (std::none_of(stats_.begin(), stats_.end(), [&name = t.name](const TopicStats& x) { return x.topic.name == name; })) {
      stats_.push_back(TopicStats{t, 0, 0, 0});
    }
  }
  if (file->damaged && file->has_info_tables) {
    if (sqlite3_open_v2(path.c_str(), &file->info_db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
      sqlite3_exec(file->info_db, "PRAGMA writable_schema=ON", nullptr, nullptr, nullptr);
    } else {
      sqlite3_close(file->info_db);
      file->info_db = nullptr;
      problems_.push_back(path.string() + ": cannot open it again for the writer side table (no source stamps)");
    }
  }
  actual_.relative_file_paths.push_back(info.path);
  actual_.files.push_back(info);
  open_.push_back(std::move(file));
}

const std::vector<TopicCount>& BagReader::file_topics(std::size_t index) const { return open_.at(index)->topic_counts; }

BagSummary BagReader::summary() const {
  BagSummary s;
  s.path = path_.string();
  std::error_code ec;
  for (const fs::path& f : files_) {
    s.files.push_back(f.filename().string());
    const auto size = fs::file_size(f, ec);
    if (!ec) s.size_bytes += size;
  }
  s.message_count = actual_.message_count;
  s.start_ns = actual_.starting_time_ns;
  s.end_ns = actual_.starting_time_ns + actual_.duration_ns;
  for (const TopicStats& t : stats_) {
    s.topics.push_back(TopicSummary{t.topic.name, t.topic.type, t.message_count, t.first_ns, t.last_ns});
  }
  s.problems = problems_;
  return s;
}

BagReader::Cursor BagReader::messages(ReadOptions options) const { return Cursor(*this, std::move(options)); }

BagReader::Cursor::Cursor(const BagReader& reader, ReadOptions options)
    : reader_(&reader), options_(std::move(options)) {}

BagReader::Cursor::~Cursor() { close_statement(); }

BagReader::Cursor::Cursor(Cursor&& other) noexcept
    : reader_(other.reader_),
      options_(std::move(other.options_)),
      file_index_(other.file_index_),
      statement_(std::exchange(other.statement_, nullptr)),
      info_statement_(std::exchange(other.info_statement_, nullptr)),
      statement_file_(other.statement_file_) {}

BagReader::Cursor& BagReader::Cursor::operator=(Cursor&& other) noexcept {
  if (this != &other) {
    close_statement();
    reader_ = other.reader_;
    options_ = std::move(other.options_);
    file_index_ = other.file_index_;
    statement_ = std::exchange(other.statement_, nullptr);
    info_statement_ = std::exchange(other.info_statement_, nullptr);
    statement_file_ = other.statement_file_;
  }
  return *this;
}

void BagReader::Cursor::close_statement() {
  sqlite3_finalize(statement_);
  sqlite3_finalize(info_statement_);
  statement_ = nullptr;
  info_statement_ = nullptr;
}

Status BagReader::Cursor::open_next_file() {
  const bool filtered = !options_.topics.empty() || !options_.types.empty();
  auto selects = [&](const TopicInfo& topic) {
    auto listed = [](const std::vector<std::string>& list, const std::string& value) {
      return list.empty() || std::find(list.begin(), list.end(), value) != list.end();
    };
    return listed(options_.topics, topic.name) && listed(options_.types, topic.type);
  };
  while (file_index_ < reader_->open_.size()) {
    const File& file = *reader_->open_[file_index_];
    statement_file_ = file_index_++;
    if (file.db == nullptr) continue;
    // The topic filters become the file's topic ids, so that sqlite reads the selected rows only.
    std::string topic_ids;
    for (const auto& [id, topic] : file.topics) {
      if (filtered && selects(topic)) topic_ids += (topic_ids.empty() ? "" : ",") + std::to_string(id);
    }
    if (filtered && topic_ids.empty()) continue;  // nothing of this file is selected
    const std::string topic_filter = filtered ? " AND m.topic_id IN (" + topic_ids + ")" : "";
    std::string sql;
    if (file.damaged) {
      // Table scan in rowid order, no index, no join: read up to the damage.
      sql =
          "SELECT m.topic_id,m.timestamp,m.data,NULL,NULL,m.id FROM messages m NOT INDEXED "
          "WHERE m.timestamp>=?1 AND m.timestamp<=?2" +
          topic_filter + " ORDER BY m.id";
      if (file.info_db != nullptr) {
        sqlite3_prepare_v2(file.info_db,
                           "SELECT i.source_timestamp,w.guid FROM cooptraj_message_info i "
                           "LEFT JOIN cooptraj_writers w ON w.id=i.writer_id WHERE i.message_id=?1",
                           -1, &info_statement_, nullptr);
      }
    } else {
      sql = file.has_info_tables
                ? "SELECT m.topic_id,m.timestamp,m.data,i.source_timestamp,w.guid,m.id FROM messages m "
                  "LEFT JOIN cooptraj_message_info i ON i.message_id=m.id "
                  "LEFT JOIN cooptraj_writers w ON w.id=i.writer_id "
                : "SELECT m.topic_id,m.timestamp,m.data,NULL,NULL,m.id FROM messages m ";
      sql += "WHERE m.timestamp>=?1 AND m.timestamp<=?2" + topic_filter + " ORDER BY m.timestamp,m.id";
    }
    const int rc = sqlite3_prepare_v2(file.db, sql.c_str(), -1, &statement_, nullptr);
    if (rc != SQLITE_OK) {
      Status s = sqlite_status(file.db, rc, file.path, "read messages");
      close_statement();
      return s;
    }
    sqlite3_bind_int64(statement_, 1, options_.begin_ns.value_or(std::numeric_limits<TimestampNs>::min()));
    sqlite3_bind_int64(statement_, 2, options_.end_ns.value_or(std::numeric_limits<TimestampNs>::max()));
    return Status::ok();
  }
  return Status::ok();
}

Result<bool> BagReader::Cursor::next(StoredMessage& out) {
  for (;;) {
    if (statement_ == nullptr) {
      if (file_index_ >= reader_->open_.size()) return false;
      if (Status s = open_next_file(); !s) return s;
      if (statement_ == nullptr) return false;
    }
    const File& file = *reader_->open_[statement_file_];
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_DONE) {
      close_statement();
      continue;
    }
    if (rc != SQLITE_ROW) {
      Status s = sqlite_status(file.db, rc, file.path, "read messages");
      close_statement();  // go on with the next file
      return s;
    }
    const auto topic = file.topics.find(sqlite3_column_int64(statement_, 0));
    if (topic == file.topics.end()) continue;  // counted as a problem when the file was opened
    out.topic = topic->second.name;
    out.receive_stamp_ns = sqlite3_column_int64(statement_, 1);
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(statement_, 2));
    const int size = sqlite3_column_bytes(statement_, 2);
    out.cdr.assign(data, data + size);
    out.source_stamp_ns = sqlite3_column_int64(statement_, 3);
    out.writer_id = column_text(statement_, 4);
    if (info_statement_ != nullptr) {  // damaged file: side-table row if it is readable
      sqlite3_reset(info_statement_);
      sqlite3_bind_int64(info_statement_, 1, sqlite3_column_int64(statement_, 5));
      if (sqlite3_step(info_statement_) == SQLITE_ROW) {
        out.source_stamp_ns = sqlite3_column_int64(info_statement_, 0);
        out.writer_id = column_text(info_statement_, 1);
      }
    }
    return true;
  }
}

}  // namespace cooptraj::bag
