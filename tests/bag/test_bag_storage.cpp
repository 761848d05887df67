// BagWriter / BagReader over real sqlite3 files in a temp dir: round trip,
// the rosbag2 schema checked independently with Python's sqlite3, splitting,
// a writer that dies without closing, a full disk (RLIMIT_FSIZE), corrupt and
// truncated files, stale and broken metadata.yaml.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <random>

#include "bag_test_support.hpp"
#include "cooptraj/bag/format.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::bag {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr TimestampNs kStart = 1'700'000'000'000'000'000;

std::vector<std::uint8_t> payload(std::uint32_t seed, std::size_t size) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> out(size);
  for (auto& b : out) b = static_cast<std::uint8_t>(rng());
  out[0] = 0x00;
  out[1] = 0x01;  // CDR little endian encapsulation header
  out[2] = out[3] = 0x00;
  return out;
}

std::string writer_guid(int i) { return std::string(31, 'a') + static_cast<char>('0' + i); }

/// Writes `n` messages on two topics, 10 ms apart, payload size 64 + i.
void write_bag(const fs::path& dir, int n, BagWriterOptions options = {}) {
  BagWriter writer(dir, options);
  const std::size_t tracks = writer.add_topic({"cooptraj/tracks", "cooptraj_msgs/msg/TrackArray", "cdr",
                                               offered_qos_profiles_yaml({})}).value();
  const std::size_t ego = writer.add_topic({"cooptraj/ego_state", "cooptraj_msgs/msg/EgoState", "cdr",
                                            offered_qos_profiles_yaml({})}).value();
  for (int i = 0; i < n; ++i) {
    const auto data = payload(static_cast<std::uint32_t>(i), 64 + static_cast<std::size_t>(i));
    ASSERT_TRUE(writer.write(i % 3 == 0 ? ego : tracks, kStart + i * 10 * kNsPerMs, kStart - 5000 + i,
                             writer_guid(i % 2), data).is_ok());
  }
  ASSERT_TRUE(writer.close().is_ok());
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(BagStorage, RoundTripKeepsBytesStampsAndWriters) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  write_bag(dir, 30);
  ASSERT_TRUE(fs::exists(dir / "metadata.yaml"));
  ASSERT_TRUE(fs::exists(dir / "run_0.db3"));
  EXPECT_FALSE(fs::exists(dir / "run_0.db3-wal")) << "a closed bag needs no WAL file";

  BagReader reader(dir);
  EXPECT_TRUE(reader.problems().empty()) << reader.problems().front();
  EXPECT_EQ(reader.metadata().message_count, 30U);
  EXPECT_EQ(reader.metadata().starting_time_ns, kStart);
  EXPECT_EQ(reader.metadata().duration_ns, 29 * 10 * kNsPerMs);
  ASSERT_EQ(reader.topic_stats().size(), 2U);
  auto cursor = reader.messages();
  StoredMessage m;
  int i = 0;
  for (;; ++i) {
    Result<bool> got = cursor.next(m);
    ASSERT_TRUE(got.is_ok()) << got.status().to_string();
    if (!got.value()) break;
    EXPECT_EQ(m.topic, i % 3 == 0 ? "cooptraj/ego_state" : "cooptraj/tracks");
    EXPECT_EQ(m.receive_stamp_ns, kStart + i * 10 * kNsPerMs);
    EXPECT_EQ(m.source_stamp_ns, kStart - 5000 + i);
    EXPECT_EQ(m.writer_id, writer_guid(i % 2));
    EXPECT_EQ(m.cdr, payload(static_cast<std::uint32_t>(i), 64 + static_cast<std::size_t>(i)));
  }
  EXPECT_EQ(i, 30);

  // metadata.yaml agrees with the database.
  auto claimed = parse_metadata_yaml(read_text(dir / "metadata.yaml"));
  ASSERT_TRUE(claimed.is_ok());
  EXPECT_EQ(claimed->message_count, 30U);
  EXPECT_TRUE(compare_metadata(*claimed, reader.metadata()).empty());
}

TEST(BagStorage, ReadsTimeWindowAndTopicSubset) {
  TempDir tmp;
  write_bag(tmp.path() / "run", 30);
  BagReader reader(tmp.path() / "run" / "run_0.db3");  // one file works too
  ReadOptions options;
  options.begin_ns = kStart + 100 * kNsPerMs;
  options.end_ns = kStart + 200 * kNsPerMs;
  options.topics = {"cooptraj/ego_state"};
  auto cursor = reader.messages(options);
  StoredMessage m;
  std::vector<TimestampNs> stamps;
  while (cursor.next(m).value()) stamps.push_back(m.receive_stamp_ns);
  // i in 10..20 with i % 3 == 0: 12, 15, 18
  ASSERT_EQ(stamps.size(), 3U);
  EXPECT_EQ(stamps[0], kStart + 120 * kNsPerMs);
  EXPECT_EQ(stamps[2], kStart + 180 * kNsPerMs);
}

// Two topics of one type and one of another, written out of time order into
// two files (split by duration): a type filter, alone or with a topic filter,
// reads file by file and in each file by receive time, then insertion order.
TEST(BagStorage, ReadsTopicsOfTheNamedTypesFileByFile) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "typed";
  const std::string scan_type = "velodyne_msgs/msg/VelodyneScan";
  BagWriterOptions options;
  options.split.max_bag_duration_ns = 100 * kNsPerMs;
  {
    BagWriter writer(dir, options);
    const std::size_t a = writer.add_topic({"/a/scan", scan_type, "cdr", ""}).value();
    const std::size_t gnss = writer.add_topic({"/gnss", "cooptraj_msgs/msg/RawBytes", "cdr", ""}).value();
    const std::size_t b = writer.add_topic({"/b/scan", scan_type, "cdr", ""}).value();
    // Message k (1..8) has 16 + k payload bytes.
    const std::vector<std::pair<std::size_t, DurationNs>> messages = {
        {gnss, 0}, {a, 50}, {b, 20}, {gnss, 20}, {a, 20},  // file 0
        {b, 150}, {a, 10}, {gnss, 105}};                    // file 1: +150 ms starts it
    for (std::size_t k = 0; k < messages.size(); ++k) {
      ASSERT_TRUE(writer.write(messages[k].first, kStart + messages[k].second * kNsPerMs, 0, "",
                               payload(static_cast<std::uint32_t>(k), 17 + k)));
    }
    ASSERT_TRUE(writer.close());
  }
  const BagReader reader(dir);
  ASSERT_EQ(reader.files().size(), 2U);
  auto read = [&](std::vector<std::string> topics, std::vector<std::string> types) {
    ReadOptions only;
    only.topics = std::move(topics);
    only.types = std::move(types);
    auto cursor = reader.messages(only);
    StoredMessage m;
    std::vector<std::size_t> got;
    while (cursor.next(m).value()) got.push_back(m.cdr.size() - 16);
    return got;
  };
  EXPECT_EQ(read({}, {scan_type}), (std::vector<std::size_t>{3, 5, 2, 7, 6}));
  EXPECT_EQ(read({"/a/scan"}, {scan_type}), (std::vector<std::size_t>{5, 2, 7}));
  EXPECT_EQ(read({"/gnss"}, {scan_type}), std::vector<std::size_t>{}) << "both filters apply";
  EXPECT_EQ(read({"/gnss"}, {}), (std::vector<std::size_t>{1, 4, 8}));
  EXPECT_EQ(read({}, {"std_msgs/msg/String"}), std::vector<std::size_t>{});

  // Each file's topics table, in id order, with the file's counts.
  auto names_and_counts = [&](std::size_t file) {
    std::vector<std::pair<std::string, std::uint64_t>> out;
    for (const TopicCount& t : reader.file_topics(file)) out.emplace_back(t.topic.name, t.message_count);
    return out;
  };
  using Counts = std::vector<std::pair<std::string, std::uint64_t>>;
  EXPECT_EQ(names_and_counts(0), (Counts{{"/a/scan", 2}, {"/gnss", 2}, {"/b/scan", 1}}));
  EXPECT_EQ(names_and_counts(1), (Counts{{"/a/scan", 1}, {"/gnss", 1}, {"/b/scan", 1}}));
  EXPECT_EQ(reader.file_topics(0).front().topic.type, scan_type);
  EXPECT_THROW((void)reader.file_topics(2), std::out_of_range);
}

// Independent check: Python's sqlite3 reads the schema rosbag2 Humble expects.
TEST(BagStorage, PythonSqliteSeesRosbag2Schema) {
  TempDir tmp;
  write_bag(tmp.path() / "run", 30);
  const fs::path db = tmp.path() / "run" / "run_0.db3";
  const std::string script = R"PY(
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
def cols(t): return [r[1] for r in c.execute('PRAGMA table_info(%s)' % t)]
assert cols('schema') == ['schema_version', 'ros_distro'], cols('schema')
assert cols('metadata') == ['id', 'metadata_version', 'metadata'], cols('metadata')
assert cols('topics') == ['id', 'name', 'type', 'serialization_format', 'offered_qos_profiles'], cols('topics')
assert cols('messages') == ['id', 'topic_id', 'timestamp', 'data'], cols('messages')
assert list(c.execute('SELECT schema_version, ros_distro FROM schema')) == [(3, 'humble')]
idx = [r for r in c.execute("SELECT name, sql FROM sqlite_master WHERE type='index' AND tbl_name='messages'")]
assert any('timestamp' in (s or '') for n, s in idx), idx
topics = dict((r[0], r[1:]) for r in c.execute('SELECT name, type, serialization_format, offered_qos_profiles FROM topics'))
assert topics['cooptraj/tracks'][0] == 'cooptraj_msgs/msg/TrackArray', topics
assert all(v[1] == 'cdr' for v in topics.values()), topics
assert all(v[2].startswith('- history: ') for v in topics.values()), topics
counts = dict(c.execute('SELECT t.name, COUNT(*) FROM messages m JOIN topics t ON t.id = m.topic_id GROUP BY t.name'))
assert counts == {'cooptraj/tracks': 20, 'cooptraj/ego_state': 10}, counts
first = c.execute('SELECT data FROM messages ORDER BY timestamp LIMIT 1').fetchone()[0]
assert first[:4] == b'\x00\x01\x00\x00' and len(first) == 64, first[:4]
meta = c.execute('SELECT metadata_version, metadata FROM metadata').fetchone()
assert meta[0] == 5 and 'rosbag2_bagfile_information' in meta[1], meta
n = c.execute('SELECT COUNT(*) FROM cooptraj_message_info').fetchone()[0]
assert n == 30, n
print('ok')
)PY";
  const fs::path script_file = tmp.path() / "check.py";
  std::ofstream(script_file) << script;
  const std::string command = "python3 " + script_file.string() + " " + db.string() + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[4096];
  std::string output;
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int rc = ::pclose(pipe);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_EQ(output, "ok\n");
}

TEST(BagStorage, SplitsBySizeAndByDuration) {
  TempDir tmp;
  BagWriterOptions by_size;
  by_size.split.max_bag_size_bytes = 1000;  // ~9 messages of ~110 bytes each
  write_bag(tmp.path() / "size", 60, by_size);
  BagReader sized(tmp.path() / "size");
  EXPECT_GT(sized.files().size(), 4U);
  EXPECT_TRUE(sized.problems().empty()) << sized.problems().front();
  EXPECT_EQ(sized.metadata().message_count, 60U);
  auto cursor = sized.messages();
  StoredMessage m;
  TimestampNs last = 0;
  int n = 0;
  while (cursor.next(m).value()) {
    EXPECT_GT(m.receive_stamp_ns, last);
    last = m.receive_stamp_ns;
    ++n;
  }
  EXPECT_EQ(n, 60);

  BagWriterOptions by_duration;
  by_duration.split.max_bag_duration_ns = 100 * kNsPerMs;  // 10 messages per file
  write_bag(tmp.path() / "dur", 60, by_duration);
  BagReader timed(tmp.path() / "dur");
  ASSERT_EQ(timed.files().size(), 6U);
  EXPECT_EQ(timed.metadata().files[3].message_count, 10U);
  EXPECT_EQ(timed.metadata().files[3].path, "dur_3.db3");
  auto claimed = parse_metadata_yaml(read_text(tmp.path() / "dur" / "metadata.yaml"));
  ASSERT_TRUE(claimed.is_ok());
  EXPECT_EQ(claimed->relative_file_paths.size(), 6U);
}

TEST(BagStorage, RefusesNonEmptyDirectory) {
  TempDir tmp;
  std::ofstream(tmp.path() / "something") << "x";
  EXPECT_THROW(BagWriter(tmp.path()), IoError);
  EXPECT_THROW(BagReader(tmp.path() / "nothing_here"), IoError);
}

// A writer that dies without close(): committed data survives, the WAL is
// replayed, metadata.yaml is stale and the reader says so.
// Stamps from a damaged file or a hostile agent may lie further apart than
// int64 holds: the summaries' durations clamp instead of wrapping (a bag
// fuzz_rosbag2 made had UBSan report the overflow).
TEST(BagStorage, StampsFurtherApartThanInt64HoldsGiveAClampedDuration) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "far";
  constexpr TimestampNs kEarly = std::numeric_limits<TimestampNs>::min() + 1000;
  constexpr TimestampNs kLate = std::numeric_limits<TimestampNs>::max() - 1000;
  {
    BagWriter writer(dir);
    const std::size_t t = writer.add_topic({"cooptraj/tracks", "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
    ASSERT_TRUE(writer.write(t, kLate, 0, "", payload(1, 100)).is_ok());
    ASSERT_TRUE(writer.write(t, kEarly, 0, "", payload(2, 100)).is_ok());
    ASSERT_TRUE(writer.write(t, kStart, 0, "", payload(3, 100)).is_ok());
    ASSERT_TRUE(writer.close().is_ok());
  }
  BagReader reader(dir);
  const BagMetadata& m = reader.metadata();
  EXPECT_EQ(m.message_count, 3U);
  EXPECT_EQ(m.starting_time_ns, kEarly);
  EXPECT_EQ(m.duration_ns, std::numeric_limits<DurationNs>::max());
  auto cursor = reader.messages();
  StoredMessage message;
  int n = 0;
  while (cursor.next(message).value()) ++n;
  EXPECT_EQ(n, 3);
}

TEST(BagStorage, WriterKilledWithoutCloseLeavesReadableBag) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "crash";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    BagWriter writer(dir);
    const std::size_t t = writer.add_topic({"cooptraj/tracks", "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
    for (int i = 0; i < 500; ++i) {
      if (!writer.write(t, kStart + i, 0, "", payload(static_cast<std::uint32_t>(i), 200)).is_ok()) ::_exit(3);
      if (i == 399 && !writer.commit().is_ok()) ::_exit(4);
    }
    ::kill(::getpid(), SIGKILL);  // 100 uncommitted messages die with it
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  EXPECT_TRUE(fs::exists(dir / "crash_0.db3-wal"));

  BagReader reader(dir);
  EXPECT_EQ(reader.metadata().message_count, 400U);
  bool stale_reported = false;
  for (const auto& p : reader.problems()) stale_reported = stale_reported || p.find("is stale") != std::string::npos;
  EXPECT_TRUE(stale_reported);
  auto cursor = reader.messages();
  StoredMessage m;
  int n = 0;
  while (cursor.next(m).value()) ++n;
  EXPECT_EQ(n, 400);
}

// A full disk (here: a file size limit) stops writing with one clear error;
// what was committed before stays readable.
TEST(BagStorage, FullDiskStopsWithClearErrorAndKeepsData) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "full";
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{2 * 1024 * 1024, 2 * 1024 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    BagWriterOptions options;
    options.commit_max_messages = 10;
    BagWriter writer(dir, options);
    const std::size_t t = writer.add_topic({"cooptraj/camera/image", "cooptraj_msgs/msg/CompressedImage", "cdr", ""}).value();
    std::string message = "no error";
    int written = 0;
    for (int i = 0; i < 1000; ++i) {
      Status s = writer.write(t, kStart + i, 0, "", payload(static_cast<std::uint32_t>(i), 16 * 1024));
      if (!s) {
        message = s.message();
        break;
      }
      ++written;
    }
    const bool refuses = !writer.write(t, kStart + 5000, 0, "", payload(1, 100)).is_ok();
    (void)writer.close();
    message = std::to_string(written) + (refuses ? " refuses " : " accepts ") + message;
    (void)!::write(pipe_fds[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string report;
  char buffer[1024];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof(buffer))) > 0;) report.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_NE(report.find(" refuses "), std::string::npos) << report;
  EXPECT_NE(report.find("disk full writing"), std::string::npos) << report;
  EXPECT_NE(report.find("full_0.db3"), std::string::npos) << "the error names the file: " << report;
  EXPECT_EQ(report.find("no error"), std::string::npos) << report;
  const int written = std::stoi(report);
  EXPECT_GT(written, 50);
  EXPECT_LT(written, 200);

  BagReader reader(dir);
  // Everything up to the last commit before the failure is kept.
  EXPECT_GE(reader.metadata().message_count, static_cast<std::uint64_t>(written / 10 * 10 - 10));
  EXPECT_LE(reader.metadata().message_count, static_cast<std::uint64_t>(written));
  auto cursor = reader.messages();
  StoredMessage m;
  std::uint64_t n = 0;
  while (cursor.next(m).value()) {
    EXPECT_EQ(m.cdr, payload(static_cast<std::uint32_t>(n), 16 * 1024));
    ++n;
  }
  EXPECT_EQ(n, reader.metadata().message_count);
}

TEST(BagStorage, StaleMetadataYamlIsReportedAndTheDatabaseTrusted) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  write_bag(dir, 30);
  BagMetadata old = parse_metadata_yaml(read_text(dir / "metadata.yaml")).value();
  old.message_count = 12;
  old.topics_with_message_count[0].message_count = 8;
  std::ofstream(dir / "metadata.yaml", std::ios::trunc) << to_metadata_yaml(old);
  BagReader reader(dir);
  EXPECT_EQ(reader.metadata().message_count, 30U);
  ASSERT_FALSE(reader.problems().empty());
  EXPECT_NE(reader.problems()[0].find((dir / "metadata.yaml").string()), std::string::npos) << reader.problems()[0];
  EXPECT_NE(reader.problems()[0].find("says 12"), std::string::npos) << reader.problems()[0];
}

TEST(BagStorage, BrokenOrMissingMetadataYamlStillReadsTheDatabase) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  write_bag(dir, 30);
  std::ofstream(dir / "metadata.yaml", std::ios::trunc) << "rosbag2_bagfile_information: [1, 2";
  {
    BagReader reader(dir);
    EXPECT_EQ(reader.metadata().message_count, 30U);
    ASSERT_EQ(reader.problems().size(), 1U);
    EXPECT_NE(reader.problems()[0].find("metadata.yaml"), std::string::npos);
  }
  fs::remove(dir / "metadata.yaml");
  BagReader reader(dir);
  EXPECT_EQ(reader.metadata().message_count, 30U);
  ASSERT_EQ(reader.problems().size(), 1U);
  EXPECT_NE(reader.problems()[0].find("missing"), std::string::npos);
}

TEST(BagStorage, TruncatedDatabaseKeepsItsReadablePart) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  BagWriterOptions options;
  BagWriter writer(dir, options);
  const std::size_t t = writer.add_topic({"cooptraj/tracks", "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
  for (int i = 0; i < 400; ++i) {
    ASSERT_TRUE(writer.write(t, kStart + i * kNsPerMs, 0, "", payload(static_cast<std::uint32_t>(i), 2000)).is_ok());
  }
  ASSERT_TRUE(writer.close().is_ok());
  const fs::path db = dir / "run_0.db3";
  fs::resize_file(db, fs::file_size(db) / 2);

  BagReader reader(dir);  // does not throw: something is readable
  bool named = false;
  for (const auto& p : reader.problems()) named = named || p.find(db.string()) != std::string::npos;
  EXPECT_TRUE(named) << "a problem names the damaged file";
  auto cursor = reader.messages();
  StoredMessage m;
  int good = 0;
  int errors = 0;
  for (int guard = 0; guard < 1000; ++guard) {
    Result<bool> got = cursor.next(m);
    if (!got) {
      ++errors;
      EXPECT_NE(got.status().message().find(db.string()), std::string::npos) << got.status().message();
      continue;
    }
    if (!got.value()) break;
    EXPECT_EQ(m.cdr, payload(static_cast<std::uint32_t>(good), 2000));
    ++good;
  }
  EXPECT_GT(good, 50);
  EXPECT_LT(good, 400);
  EXPECT_LE(errors, 1);
}

TEST(BagStorage, DamagedFileReadsEachMessageOnce) {
  // Found by fuzz_rosbag2 (the file is its input, a two-topic bag with damaged schema, topic and
  // message rows): each writer side-table lookup made sqlite re-read the schema, which
  // re-prepared the cursor's statement from its first row, so the cursor handed out the same
  // message over and over.
  TempDir tmp;
  const fs::path db = tmp.path() / "damaged.db3";  // a copy: the reader opens it read-write
  fs::copy_file(fs::path(COOPTRAJ_BAG_TEST_DATA) / "damaged_schema_unknown_topics.db3", db);
  BagReader reader(db);
  bool named = false;
  for (const auto& p : reader.problems()) named = named || p.find(db.string()) != std::string::npos;
  EXPECT_TRUE(named) << "a problem names the damaged file";
  std::uint64_t counted = 0;
  for (const TopicStats& t : reader.topic_stats()) counted += t.message_count;
  EXPECT_EQ(counted, 1U) << "one message of a known topic";
  auto cursor = reader.messages();
  StoredMessage m;
  std::uint64_t read = 0;
  for (int guard = 0; guard < 100; ++guard) {
    Result<bool> got = cursor.next(m);
    ASSERT_TRUE(got.is_ok()) << got.status().to_string();
    if (!got.value()) break;
    ++read;
    EXPECT_EQ(m.topic, "/velodyne_packets");
  }
  EXPECT_EQ(read, counted);
}

TEST(BagStorage, GarbageFileIsNamedAndOtherFilesStillRead) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  BagWriterOptions options;
  options.split.max_bag_duration_ns = 100 * kNsPerMs;
  write_bag(dir, 30, options);  // run_0 .. run_2
  {
    std::ofstream garbage(dir / "run_1.db3", std::ios::binary | std::ios::trunc);
    std::mt19937 rng(7);
    for (int i = 0; i < 8192; ++i) garbage.put(static_cast<char>(rng()));
  }
  BagReader reader(dir);
  EXPECT_EQ(reader.metadata().message_count, 20U);
  bool named = false;
  for (const auto& p : reader.problems()) named = named || p.find("run_1.db3") != std::string::npos;
  EXPECT_TRUE(named);
  auto cursor = reader.messages();
  StoredMessage m;
  int n = 0;
  while (cursor.next(m).value()) ++n;
  EXPECT_EQ(n, 20);

  // Only garbage: a clear error naming the file.
  const fs::path lone = tmp.path() / "lone.db3";
  fs::copy_file(dir / "run_1.db3", lone);
  try {
    BagReader bad(lone);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("lone.db3"), std::string::npos) << e.what();
  }
}

TEST(BagStorage, UnknownTypesAreKeptAsText) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "run";
  {
    BagWriter writer(dir);
    const std::size_t t = writer.add_topic({"other/topic", "other_msgs/msg/Thing", "cdr", ""}).value();
    ASSERT_TRUE(writer.write(t, kStart, 0, "", payload(1, 10)).is_ok());
    ASSERT_TRUE(writer.close().is_ok());
  }
  BagReader reader(dir);
  ASSERT_EQ(reader.topic_stats().size(), 1U);
  EXPECT_EQ(reader.topic_stats()[0].topic.type, "other_msgs/msg/Thing");
  const std::string info = format_summary(reader.summary());
  EXPECT_NE(info.find("other_msgs/msg/Thing"), std::string::npos) << info;
}

}  // namespace
}  // namespace cooptraj::bag
