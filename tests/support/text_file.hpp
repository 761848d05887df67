#pragma once
// A whole file as text, for tests that read what a program wrote (logs, reports); "" when it cannot be read.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace cooptraj::testing {

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace cooptraj::testing
