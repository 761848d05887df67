#pragma once
/// @file rotating_file.hpp
/// Line-oriented output files that are written a whole batch at a time (so a
/// crash keeps every finished batch readable) and rotated by size or age:
/// name.csv, then name.1.csv, name.2.csv, ... each starting with the header
/// line. A batch the disk cannot take (full, removed, read-only) is cut off
/// again: the file keeps only whole batches, never a partial row.

#include <cstdint>
#include <filesystem>
#include <string>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::fusion {

struct RotationConfig {
  std::uint64_t max_bytes = 0;  ///< rotate when a file reaches this size [bytes]; 0 = never
  DurationNs max_age_ns = 0;    ///< rotate when a file is this old (by data time) [ns]; 0 = never
};

class RotatingFile {
 public:
  /// Opens `path` (truncating); `header` (may be empty) starts every part.
  /// Throws cooptraj::IoError naming the file when it cannot be created.
  RotatingFile(std::filesystem::path path, std::string header, RotationConfig rotation);
  ~RotatingFile();
  RotatingFile(const RotatingFile&) = delete;
  RotatingFile& operator=(const RotatingFile&) = delete;

  /// Starts a batch (one fusion tick): rotates first if the current part is
  /// too big or too old by `data_time_ns`, so a batch never spans two parts.
  void begin_batch(TimestampNs data_time_ns);
  /// Appends one line (newline added) to the batch held in memory.
  void write_line(const std::string& line);
  /// Writes the batch to the file. kIoError naming the file and the reason (e.g. "No space left
  /// on device") when it or an earlier one failed; the file is then cut back to its last whole
  /// batch and nothing more is written to it.
  Status flush();

  [[nodiscard]] std::uint64_t lines() const noexcept { return lines_; }
  [[nodiscard]] int parts() const noexcept { return part_ + 1; }
  [[nodiscard]] const std::filesystem::path& current_path() const noexcept { return current_; }

 private:
  void open_part();
  [[nodiscard]] std::filesystem::path part_path(int part) const;

  std::filesystem::path path_;
  std::string header_;
  RotationConfig rotation_;
  /// Writes `bytes` at the end of the part; false (errno set) when the OS took less.
  bool write_all(const std::string& bytes);

  int fd_ = -1;
  std::string pending_;         ///< the batch not yet written
  std::uint64_t committed_ = 0;  ///< bytes of whole batches in the current part
  std::string error_;
  std::filesystem::path current_;
  int part_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t lines_ = 0;
  TimestampNs part_start_ns_ = 0;
  bool part_has_data_ = false;
  bool failed_ = false;
};

}  // namespace cooptraj::fusion
