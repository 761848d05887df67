// libFuzzer harness: arbitrary bytes as a rosbag2 storage file (sqlite3
// .db3) through BagReader (from a per-process temp file, on tmpfs where there
// is one: the reader takes paths only), every message read by a cursor and the
// summary. IoError when nothing is readable and per-file problems / cursor
// statuses are the documented answers; what is read is counted consistently
// in a file sqlite itself finds intact (PRAGMA quick_check): a damaged one can
// disagree with itself (a table row missing from its index), and the reader
// does not check every page of every bag it opens.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sqlite3.h>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_rosbag2 invariant broken: %s\n", what);
  std::abort();
}

const std::filesystem::path& temp_file() {
  static const std::filesystem::path path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                 : std::filesystem::temp_directory_path()) /
      ("cooptraj_fuzz_rosbag2." + std::to_string(::getpid()) + ".db3");
  return path;
}

/// Whether sqlite's quick_check finds the file intact.
bool intact(const std::filesystem::path& file) {
  sqlite3* db = nullptr;
  bool ok = false;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      const auto* text = sqlite3_column_text(st, 0);
      ok = text != nullptr && std::string(reinterpret_cast<const char*>(text)) == "ok";
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return ok;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::bag;
  {
    std::ofstream out(temp_file(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const BagReader reader(temp_file());
    std::uint64_t counted = 0;
    for (const TopicStats& t : reader.topic_stats()) counted += t.message_count;
    auto cursor = reader.messages();
    StoredMessage message;
    std::uint64_t read = 0, errors = 0;
    for (int guard = 0; guard < 100000; ++guard) {
      const auto more = cursor.next(message);
      if (!more) {
        if (more.status().message().empty()) fail("cursor error without a message");
        if (++errors > 16) break;
        continue;
      }
      if (!more.value()) break;
      ++read;
      if (message.cdr.size() > size) fail("message larger than the file");
    }
    if (errors == 0 && read > counted && intact(temp_file())) fail("cursor read more messages than the topics count");
    (void)reader.summary();
    for (std::size_t i = 0; i < reader.files().size(); ++i) (void)reader.file_topics(i);
  } catch (const cooptraj::IoError&) {
  }
  return 0;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::atexit([] { std::filesystem::remove(temp_file()); });
  return 0;
}
