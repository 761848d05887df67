#include "rotating_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::fusion {

RotatingFile::RotatingFile(std::filesystem::path path, std::string header, RotationConfig rotation)
    : path_(std::move(path)), header_(std::move(header)), rotation_(rotation) {
  open_part();
}

RotatingFile::~RotatingFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::filesystem::path RotatingFile::part_path(int part) const {
  if (part == 0) return path_;
  std::filesystem::path p = path_;
  p.replace_extension(std::to_string(part) + path_.extension().string());
  return p;
}

bool RotatingFile::write_all(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void RotatingFile::open_part() {
  if (fd_ >= 0) ::close(fd_);
  current_ = part_path(part_);
  fd_ = ::open(current_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw IoError("cannot create '" + std::filesystem::absolute(current_).string() + "': " + std::strerror(errno));
  }
  bytes_ = 0;
  committed_ = 0;
  part_has_data_ = false;
  if (!header_.empty()) {
    pending_ = header_ + '\n';
    bytes_ = pending_.size();
    (void)flush();
  }
}

void RotatingFile::begin_batch(TimestampNs data_time_ns) {
  if (failed_) return;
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
  if (failed_) return;
  pending_ += line;
  pending_ += '\n';
  bytes_ += line.size() + 1;
  ++lines_;
}

Status RotatingFile::flush() {
  if (!failed_ && !pending_.empty()) {
    if (write_all(pending_)) {
      committed_ += pending_.size();
    } else {
      failed_ = true;
      error_ = std::strerror(errno);
      // Cut the batch's partial bytes off again: the file ends with the last whole batch. (A file
      // that cannot be cut, /dev/full say, has nothing of it either.)
      if (::ftruncate(fd_, static_cast<off_t>(committed_)) != 0 && errno != EINVAL) {
        error_ += std::string("; cutting the partial batch off failed too: ") + std::strerror(errno);
      }
    }
    pending_.clear();
  }
  if (failed_) {
    return {StatusCode::kIoError, "writing '" + std::filesystem::absolute(current_).string() + "' failed: " + error_ +
                                      " (the file keeps the " + std::to_string(committed_) +
                                      " bytes of whole batches written before)"};
  }
  return Status::ok();
}

}  // namespace cooptraj::fusion
