#include "rotating_file.hpp"

#include "cooptraj/common/error.hpp"

namespace cooptraj::fusion {

RotatingFile::RotatingFile(std::filesystem::path path, std::string header, RotationConfig rotation)
    : path_(std::move(path)), header_(std::move(header)), rotation_(rotation) {
  open_part();
}

RotatingFile::~RotatingFile() {
  if (file_ != nullptr) std::fclose(file_);
}

std::filesystem::path RotatingFile::part_path(int part) const {
  if (part == 0) return path_;
  std::filesystem::path p = path_;
  p.replace_extension(std::to_string(part) + path_.extension().string());
  return p;
}

void RotatingFile::open_part() {
  if (file_ != nullptr) {
    std::fflush(file_);
    std::fclose(file_);
  }
  current_ = part_path(part_);
  file_ = std::fopen(current_.c_str(), "w");
  if (file_ == nullptr) throw IoError("cannot create '" + current_.string() + "'");
  bytes_ = 0;
  part_has_data_ = false;
  if (!header_.empty()) {
    if (std::fputs(header_.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF) failed_ = true;
    bytes_ += header_.size() + 1;
  }
}

void RotatingFile::begin_batch(TimestampNs data_time_ns) {
  const bool too_big = rotation_.max_bytes > 0 && part_has_data_ && bytes_ >= rotation_.max_bytes;
  const bool too_old = rotation_.max_age_ns > 0 && part_has_data_ && data_time_ns - part_start_ns_ >= rotation_.max_age_ns;
  if (too_big || too_old) {
    ++part_;
    open_part();
  }
  if (!part_has_data_) {
    part_has_data_ = true;
    part_start_ns_ = data_time_ns;
  }
}

void RotatingFile::write_line(const std::string& line) {
  if (std::fputs(line.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF) failed_ = true;
  bytes_ += line.size() + 1;
  ++lines_;
}

Status RotatingFile::flush() {
  if (std::fflush(file_) != 0 || std::ferror(file_) != 0) failed_ = true;
  if (failed_) return {StatusCode::kIoError, "writing '" + current_.string() + "' failed (disk full?)"};
  return Status::ok();
}

}  // namespace cooptraj::fusion
