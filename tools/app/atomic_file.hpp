#pragma once
/// @file atomic_file.hpp
/// Writing an output file so a failed run leaves no half file: the content
/// goes to `<path>.partial`, which is renamed over `path` once complete.

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <system_error>

#include "cooptraj/common/error.hpp"

namespace cooptraj::fusion {

/// Calls `write(out)` on a temporary file next to `path`, then renames it to `path`.
/// @throws IoError naming the file when it cannot be written or renamed
///   (the temporary file is removed).
inline void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  std::filesystem::path temporary = path;
  temporary += ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write '" + temporary.string() + "'");
    write(out);
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw IoError("writing '" + temporary.string() + "' failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw IoError("cannot rename '" + temporary.string() + "' to '" + path.string() + "': " + ec.message());
}

}  // namespace cooptraj::fusion
