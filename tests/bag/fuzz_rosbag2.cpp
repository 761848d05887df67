// libFuzzer harness: arbitrary bytes as a rosbag2 storage file (sqlite3
// .db3) through BagReader (from a per-process temp file, on tmpfs where there
// is one: the reader takes paths only), every message read by a cursor and the
// summary. IoError when nothing is readable and per-file problems / cursor
// statuses are the documented answers; what is read is counted consistently.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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
    if (errors == 0 && read > counted) fail("cursor read more messages than the topics count");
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
