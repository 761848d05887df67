#pragma once
/// @file sample_files.hpp
/// Reading one of the metrics library's sample tables (truth vehicles, truth
/// agents, clutter, detections: `metrics::read_*`) from a file, for the tools.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj {

/// The rows `reader` finds in `path`; malformed rows are skipped and counted on stderr.
/// @throws IoError naming the resolved path when it cannot be opened; Error for a bad header.
template <typename T, typename Reader>
std::vector<T> read_sample_file(const std::filesystem::path& path, Reader reader) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + std::filesystem::absolute(path).string());
  std::size_t skipped = 0;
  auto rows = reader(in, path.string(), skipped);
  if (!rows) throw Error(rows.status().message());
  if (skipped > 0) std::cerr << path.string() << ": " << skipped << " malformed rows skipped\n";
  return std::move(rows).value();
}

/// As read_sample_file, nullopt when the file does not exist.
template <typename T, typename Reader>
std::optional<std::vector<T>> read_optional_sample_file(const std::filesystem::path& path, Reader reader) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  return read_sample_file<T>(path, reader);
}

}  // namespace cooptraj
