#pragma once
// Test bags written by python3-rosbag: the caller's script body runs after
// `from ros1_raw_bag import *` (tests/support/ros1_raw_bag.py: Raw, s, and
// sys, struct, rosbag, genpy) with the bag's path as sys.argv[1].

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace cooptraj::testing {

/// Writes `dir`/write_bag.py and runs it to write `bag`; its output goes to
/// `dir`/log.txt. False when python3-rosbag is missing or the script fails
/// (the caller skips, naming the log).
inline bool write_ros1_bag_with_python(const std::filesystem::path& dir, const std::filesystem::path& bag,
                                       const std::string& script_body) {
  const auto script = dir / "write_bag.py";
  std::ofstream(script) << "import sys\nsys.path.insert(0, '" << COOPTRAJ_SOURCE_DIR
                        << "/tests/support')\nfrom ros1_raw_bag import *\n"
                        << script_body;
  const std::string cmd =
      "/usr/bin/python3 " + script.string() + " " + bag.string() + " > " + (dir / "log.txt").string() + " 2>&1";
  return std::system(cmd.c_str()) == 0 && std::filesystem::exists(bag);
}

}  // namespace cooptraj::testing
