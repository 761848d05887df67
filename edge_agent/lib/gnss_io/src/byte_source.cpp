#include "cooptraj/gnss_io/byte_source.hpp"

#include <ctime>

#include "cooptraj/common/error.hpp"

namespace cooptraj::gnss_io {

TimestampNs system_clock_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimestampNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

MemoryByteSource::MemoryByteSource(std::vector<ByteChunk> chunks) : chunks_(chunks.begin(), chunks.end()) {}

Status MemoryByteSource::read(ByteChunk& out, DurationNs /*timeout_ns*/) {
  while (!chunks_.empty() && chunks_.front().bytes.empty()) chunks_.pop_front();
  if (chunks_.empty()) return {StatusCode::kUnavailable, "end of memory source"};
  out = std::move(chunks_.front());
  chunks_.pop_front();
  return Status::ok();
}

FileByteSource::FileByteSource(const std::filesystem::path& path, std::size_t chunk_bytes)
    : path_(path), in_(path, std::ios::binary), chunk_bytes_(chunk_bytes == 0 ? 4096 : chunk_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path.string() + ": is a directory, not a log file");
  if (!in_) throw IoError(path.string() + ": cannot open");
}

Status FileByteSource::read(ByteChunk& out, DurationNs /*timeout_ns*/) {
  if (at_end_) return {StatusCode::kUnavailable, "end of file"};
  out.bytes.resize(chunk_bytes_);
  in_.read(reinterpret_cast<char*>(out.bytes.data()), static_cast<std::streamsize>(chunk_bytes_));
  const auto n = static_cast<std::size_t>(in_.gcount());
  out.bytes.resize(n);
  out.has_receive_time = false;
  out.receive_stamp_ns = 0;
  out.stream_id = 0;
  if (in_.bad()) {
    at_end_ = true;
    return {StatusCode::kIoError, path_.string() + ": read error"};
  }
  if (n < chunk_bytes_) at_end_ = true;
  if (n == 0) return {StatusCode::kUnavailable, "end of file"};
  return Status::ok();
}

}  // namespace cooptraj::gnss_io
