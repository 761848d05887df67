// libFuzzer harness: arbitrary bytes as a ROS 1 bag through the adapter
// (rosbag_storage, not instrumented, reads it from a per-process temp file on
// tmpfs where there is one: it takes paths only), converting NavSatFix, Imu
// and PointCloud2. IoError at open and a status per message are the
// documented answers; a converted message's sizes agree with its bytes.
#include <dlfcn.h>
#include <link.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/ros1/bag.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_ros1_bag invariant broken: %s\n", what);
  std::abort();
}

const std::filesystem::path& temp_file() {
  static const std::filesystem::path path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                 : std::filesystem::temp_directory_path()) /
      ("cooptraj_fuzz_ros1." + std::to_string(::getpid()) + ".bag");
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::ros1;
  {
    std::ofstream out(temp_file(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    BagReader reader(temp_file(), BagQuery{{}, {MessageType::kNavSatFix, MessageType::kImu, MessageType::kPointCloud2}});
    BagMessage message;
    std::size_t seen = 0;
    while (seen < 10000) {
      const auto more = reader.next(message);
      ++seen;
      if (!more) {
        if (more.status().message().empty()) fail("message error without a message");
        continue;
      }
      if (!more.value()) break;
      if (const auto* cloud = std::get_if<PointCloud2>(&message.message)) {
        if (cloud->data.size() > size * 256) fail("point cloud larger than the bag could hold");
      }
    }
    if (seen > reader.size() + 1) fail("more messages than the selection holds");
  } catch (const cooptraj::IoError&) {
  }
  return 0;
}

namespace {
/// Every rosbag::Bag loads rosbag_storage's encryption plugins (pluginlib: the plugin library with
/// libgpgme and its dependencies) and unloads them when it is destroyed; for a harness that opens
/// one bag per input, that dlopen / dlclose and LeakSanitizer's scan after each run (the loads
/// leave allocations behind) were most of its time (~60 inputs/s). Loaded once more here and never
/// unloaded (RTLD_NODELETE), they stay mapped and class_loader revives their factories. The
/// plugin library sits in ros/ beside librosbag_storage; without it the harness only runs slower.
void keep_encryption_plugins_loaded() {
  std::string storage;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "librosbag_storage.so") != nullptr) {
          *static_cast<std::string*>(out) = info->dlpi_name;
          return 1;
        }
        return 0;
      },
      &storage);
  const std::filesystem::path plugins =
      std::filesystem::path(storage).parent_path() / "ros" / "librosbag_default_encryption_plugins.so";
  if (storage.empty() || dlopen(plugins.c_str(), RTLD_NOW | RTLD_NODELETE) == nullptr) {
    std::fprintf(stderr, "fuzz_ros1_bag: %s not loaded ahead (%s); each bag loads it\n", plugins.c_str(),
                 storage.empty() ? "librosbag_storage not found" : dlerror());
  }
}
}  // namespace

// rosbag_storage (not ours) sizes its record buffer by the record's header
// length as claimed, up to 4 GiB, before reading it; the pages are never
// touched, so RSS stays small, but libFuzzer's malloc limit (= -rss_limit_mb)
// would report every such bag. This harness's malloc limit is 4.1 GiB (flags
// after this one on the command line still win).
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  std::atexit([] { std::filesystem::remove(temp_file()); });
  keep_encryption_plugins_loaded();
  static std::vector<char*> args;
  static char malloc_limit[] = "-malloc_limit_mb=4200";
  args.assign(*argv, *argv + *argc);
  args.insert(args.begin() + 1, malloc_limit);
  args.push_back(nullptr);
  *argc = static_cast<int>(args.size() - 1);
  *argv = args.data();
  return 0;
}
