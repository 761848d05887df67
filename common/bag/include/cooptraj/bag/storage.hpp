#pragma once
/// @file storage.hpp
/// Bags on disk: BagWriter and BagReader over rosbag2-compatible sqlite3
/// files (layout in format.hpp). This is the file adapter; the format logic it
/// uses is pure and lives in format.hpp.
///
/// Crash safety: each file is in WAL mode with synchronous=NORMAL, and the
/// writer commits a transaction at least every `commit_max_messages` messages;
/// the recorder also calls `commit()` on a timer, so a process killed with
/// SIGKILL loses at most the last commit interval and the file opens cleanly
/// (sqlite replays the WAL). metadata.yaml is written at creation and by
/// `write_metadata()` / `close()`; BagReader trusts the databases and reports
/// where a stale metadata.yaml disagrees.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/bag/format.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace cooptraj::bag {

/// How a BagWriter writes. Every field has a usable default.
struct BagWriterOptions {
  SplitPolicy split;                        ///< when to start the next .db3 file
  std::size_t commit_max_messages = 10000;  ///< commit after this many messages [messages]
  /// Baseline for the benchmark: one transaction per message (slow, fully durable per sample).
  bool transaction_per_message = false;
  bool wal = true;                          ///< WAL journal (crash safety without fsync per commit)
};

/// One recorded message as it is stored.
struct StoredMessage {
  std::string topic;
  TimestampNs receive_stamp_ns = 0;   ///< messages.timestamp [ns since epoch]
  TimestampNs source_stamp_ns = 0;    ///< writer's source time [ns since epoch]; 0 when unknown
  std::string writer_id;              ///< writer GUID (32 hex digits); empty when unknown
  std::vector<std::uint8_t> cdr;      ///< CDR including the 4-byte encapsulation header
};

/// Writes a bag directory. Not thread-safe: one recording thread owns it.
class BagWriter {
 public:
  /// Creates `directory` (it must not exist, or be empty), its first .db3 and
  /// metadata.yaml. Throws cooptraj::IoError naming the path.
  BagWriter(const std::filesystem::path& directory, BagWriterOptions options = {});
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Registers a topic; returns its index for `write`. A topic already
  /// registered under the same name returns its index again.
  [[nodiscard]] Result<std::size_t> add_topic(const TopicInfo& topic);

  /// Stores one message of topic `topic_index`. Errors (disk full, I/O) are
  /// returned with the file named; after one, the writer refuses further writes
  /// and what was committed before stays readable.
  Status write(std::size_t topic_index, TimestampNs receive_stamp_ns, TimestampNs source_stamp_ns,
               std::string_view writer_id, std::span<const std::uint8_t> cdr);

  /// Commits the open transaction (call on a timer: it bounds what a crash loses).
  Status commit();
  /// Rewrites metadata.yaml (atomically, via a temporary file) and the
  /// current file's `metadata` row from what was written so far.
  Status write_metadata();
  /// Commits, writes metadata and closes the file. Idempotent.
  Status close();

  /// The bag's metadata as of the last write.
  [[nodiscard]] BagMetadata metadata() const;
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return directory_; }
  /// Bytes in the current file [bytes] (pages + WAL, approximately).
  [[nodiscard]] std::uint64_t current_file_size_bytes() const;
  /// The first error, or ok.
  [[nodiscard]] const Status& failure() const noexcept { return failure_; }

 private:
  Status open_file();
  Status close_file();
  /// Inserts one row of the topics table of the open file; the sqlite result (SQLITE_DONE on success).
  int insert_topic_row(std::size_t id, const TopicInfo& topic);
  Status fail(Status status);
  Status exec(const char* sql);
  Status begin_if_needed();

  std::filesystem::path directory_;
  std::string bag_name_;
  BagWriterOptions options_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_message_ = nullptr;
  sqlite3_stmt* insert_info_ = nullptr;
  bool in_transaction_ = false;
  std::size_t uncommitted_ = 0;
  std::uint64_t file_bytes_written_ = 0;  ///< payload bytes since the file was opened
  std::vector<TopicCount> topics_;
  std::vector<bool> topic_in_file_;
  std::vector<std::pair<std::string, std::int64_t>> writers_;  ///< guid -> cooptraj_writers.id (current file)
  BagMetadata metadata_;
  std::int64_t next_message_id_ = 1;
  Status failure_;
  bool closed_ = false;
};

/// Per-topic numbers found in the databases.
struct TopicStats {
  TopicInfo topic;
  std::uint64_t message_count = 0;
  TimestampNs first_ns = 0;  ///< [ns since epoch]
  TimestampNs last_ns = 0;   ///< [ns since epoch]
};

/// What to read. A message is read when it passes every filter that is set.
struct ReadOptions {
  std::optional<TimestampNs> begin_ns;  ///< inclusive [ns since epoch]
  std::optional<TimestampNs> end_ns;    ///< inclusive [ns since epoch]
  std::vector<std::string> topics;      ///< topic names; empty = all
  /// Topic types, ROS style (e.g. "velodyne_msgs/msg/VelodyneScan"), as each
  /// file's topics table gives them; empty = all.
  std::vector<std::string> types;
};

/// Reads a bag: a directory (with or without metadata.yaml) or one .db3 file.
class BagReader {
 public:
  /// Opens every storage file. Files that cannot be read are reported in
  /// `problems()`; throws cooptraj::IoError naming the path when nothing at
  /// all is readable (no such path, no .db3 file, or none readable).
  explicit BagReader(const std::filesystem::path& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// Metadata reconstructed from the databases (what is really there).
  [[nodiscard]] const BagMetadata& metadata() const noexcept { return actual_; }
  /// metadata.yaml as found, if there was a readable one.
  [[nodiscard]] const std::optional<BagMetadata>& metadata_file() const noexcept { return claimed_; }
  /// Per-topic counts and time range from the databases.
  [[nodiscard]] const std::vector<TopicStats>& topic_stats() const noexcept { return stats_; }
  /// Unreadable or corrupt files, a missing or stale metadata.yaml, ...: one line each, naming the file.
  [[nodiscard]] const std::vector<std::string>& problems() const noexcept { return problems_; }
  /// The storage files, in order: by the split index N of NAME_N.db3, files without one last.
  [[nodiscard]] const std::vector<std::filesystem::path>& files() const noexcept { return files_; }
  /// The topics table of storage file `files()[index]` in id order, each topic
  /// with its message count in that file; empty for a file that could not be
  /// read. Throws std::out_of_range for an index past `files()`.
  [[nodiscard]] const std::vector<TopicCount>& file_topics(std::size_t index) const;
  /// The summary `info` prints.
  [[nodiscard]] BagSummary summary() const;

  /// Iterates messages file by file (in `files()` order), in each file by
  /// receive time, then by insertion order (messages.id); a damaged file (see
  /// `problems()`) in insertion order up to the damage.
  class Cursor {
   public:
    ~Cursor();
    Cursor(Cursor&&) noexcept;
    Cursor& operator=(Cursor&&) noexcept;
    Cursor(const Cursor&) = delete;
    Cursor& operator=(const Cursor&) = delete;
    /// true: `out` holds the next message; false: the end. A status error
    /// (corrupt page, I/O) names the file; the next call goes on with the next file.
    [[nodiscard]] Result<bool> next(StoredMessage& out);

   private:
    friend class BagReader;
    Cursor(const BagReader& reader, ReadOptions options);
    Status open_next_file();
    void close_statement();
    const BagReader* reader_;
    ReadOptions options_;
    std::size_t file_index_ = 0;
    sqlite3_stmt* statement_ = nullptr;
    sqlite3_stmt* info_statement_ = nullptr;  ///< side-table lookup in damaged files
    std::size_t statement_file_ = 0;
  };

  /// A cursor over the messages `options` selects.
  [[nodiscard]] Cursor messages(ReadOptions options = {}) const;

 private:
  struct File;
  void open_file(const std::filesystem::path& path);

  std::filesystem::path path_;
  std::vector<std::filesystem::path> files_;
  std::vector<std::unique_ptr<File>> open_;
  std::optional<BagMetadata> claimed_;
  BagMetadata actual_;
  std::vector<TopicStats> stats_;
  std::vector<std::string> problems_;
};

}  // namespace cooptraj::bag
