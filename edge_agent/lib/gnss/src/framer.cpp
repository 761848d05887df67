#include "cooptraj/gnss/framer.hpp"

#include <cstring>
#include <string>

#include "cooptraj/gnss/checksum.hpp"

namespace cooptraj::gnss {
namespace {

constexpr std::uint8_t kSync0 = 0xAA, kSync1 = 0x44, kSyncLong = 0x12, kSyncShort = 0x13;
constexpr std::size_t kLongHeaderMin = 28;
constexpr std::size_t kShortHeader = 12;

int hex_value(std::uint8_t c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool printable(std::uint8_t c) noexcept { return c >= 0x20 && c <= 0x7E; }

std::uint32_t read_u32le(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

const char* to_string(FrameKind kind) noexcept {
  switch (kind) {
    case FrameKind::kNovatelBinary: return "novatel-binary";
    case FrameKind::kNovatelBinaryShort: return "novatel-binary-short";
    case FrameKind::kNovatelAscii: return "novatel-ascii";
    case FrameKind::kNovatelAsciiShort: return "novatel-ascii-short";
    case FrameKind::kNmea: return "nmea";
  }
  return "unknown";
}

Framer::Framer(FramerConfig config) : config_(config) {}

void Framer::push(std::span<const std::uint8_t> bytes) {
  if (start_ > 0 && start_ >= buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  stats_.bytes += bytes.size();
}

void Framer::consume(std::size_t n) { start_ += n; }

Framer::Try Framer::try_binary(std::size_t at, Frame& out, Status& why) {
  const std::size_t avail = buffer_.size() - at;
  const std::uint8_t* p = buffer_.data() + at;
  if (avail < 3) {
    // Reject early when the bytes we have already rule out a sync.
    if (avail >= 2 && p[1] != kSync1) return Try::kReject;
    return Try::kNeedMore;
  }
  if (p[1] != kSync1 || (p[2] != kSyncLong && p[2] != kSyncShort)) return Try::kReject;
  std::size_t total = 0;
  FrameKind kind = FrameKind::kNovatelBinary;
  if (p[2] == kSyncLong) {
    if (avail < 10) return Try::kNeedMore;
    const std::size_t header_len = p[3];
    if (header_len < kLongHeaderMin) {
      why = Status(StatusCode::kInvalidArgument, "NovAtel binary header length " + std::to_string(header_len) + " < 28");
      return Try::kReject;
    }
    const std::size_t body_len = static_cast<std::size_t>(p[8]) | (static_cast<std::size_t>(p[9]) << 8);
    total = header_len + body_len + 4;
  } else {
    kind = FrameKind::kNovatelBinaryShort;
    if (avail < 4) return Try::kNeedMore;
    total = kShortHeader + p[3] + 4;
  }
  if (total > config_.max_binary_bytes) {
    ++stats_.oversize;
    why = Status(StatusCode::kOutOfRange, "NovAtel binary message of " + std::to_string(total) + " bytes > limit");
    return Try::kReject;
  }
  if (avail < total) return Try::kNeedMore;
  const std::uint32_t expected = read_u32le(p + total - 4);
  const std::uint32_t actual = novatel_crc32(p, total - 4);
  if (expected != actual) {
    ++stats_.bad_checksum;
    why = Status(StatusCode::kInvalidArgument, "NovAtel binary CRC mismatch");
    return Try::kReject;
  }
  out.kind = kind;
  out.bytes.assign(p, p + total);
  return Try::kFrame;
}

Framer::Try Framer::try_line(std::size_t at, Frame& out, Status& why) {
  const std::uint8_t* p = buffer_.data() + at;
  const std::size_t avail = buffer_.size() - at;
  const bool nmea = p[0] == '$';
  const std::size_t crc_digits = nmea ? 2 : 8;
  const std::size_t limit = config_.max_line_bytes;
  // NMEA addresses and NovAtel log names are upper-case letters and digits:
  // "# comment" or "$ 12" is no message (garbage, not a checksum failure).
  if (avail >= 2 && !((p[1] >= 'A' && p[1] <= 'Z') || (p[1] >= '0' && p[1] <= '9'))) return Try::kReject;
  for (std::size_t i = 1; i < avail; ++i) {
    if (i >= limit) {
      ++stats_.oversize;
      why = Status(StatusCode::kOutOfRange, "line longer than " + std::to_string(limit) + " bytes");
      return Try::kReject;
    }
    const std::uint8_t c = p[i];
    if (c == '*') {
      if (avail < i + 1 + crc_digits) return Try::kNeedMore;
      std::uint32_t expected = 0;
      for (std::size_t k = 0; k < crc_digits; ++k) {
        const int v = hex_value(p[i + 1 + k]);
        if (v < 0) {
          ++stats_.bad_checksum;
          why = Status(StatusCode::kInvalidArgument, "malformed checksum field");
          return Try::kReject;
        }
        expected = (expected << 4) | static_cast<std::uint32_t>(v);
      }
      const std::string_view body(reinterpret_cast<const char*>(p + 1), i - 1);
      const std::uint32_t actual = nmea ? nmea_checksum(body) : novatel_crc32(body);
      if (actual != expected) {
        ++stats_.bad_checksum;
        why = Status(StatusCode::kInvalidArgument, nmea ? "NMEA checksum mismatch" : "NovAtel ASCII CRC mismatch");
        return Try::kReject;
      }
      out.kind = nmea ? FrameKind::kNmea : (p[0] == '%' ? FrameKind::kNovatelAsciiShort : FrameKind::kNovatelAscii);
      out.bytes.assign(p, p + i + 1 + crc_digits);
      return Try::kFrame;
    }
    if (c == '\r' || c == '\n') {
      if (nmea && !config_.nmea_require_checksum && i > 6) {
        out.kind = FrameKind::kNmea;
        out.bytes.assign(p, p + i);
        return Try::kFrame;
      }
      // A '#' / '%' line without the header/body separator is no NovAtel log
      // (e.g. a comment in a saved log): garbage, not a checksum failure.
      if (!nmea && std::memchr(p, ';', i) == nullptr) return Try::kReject;
      ++stats_.bad_checksum;
      why = Status(StatusCode::kInvalidArgument, nmea ? "NMEA sentence without checksum" : "NovAtel ASCII log without CRC");
      return Try::kReject;
    }
    if (!printable(c)) {
      why = Status(StatusCode::kInvalidArgument, "non-printable byte inside a text message");
      return Try::kReject;
    }
  }
  return Try::kNeedMore;
}

std::optional<Frame> Framer::next(Status* problem) {
  if (problem) *problem = Status::ok();
  while (start_ < buffer_.size()) {
    // Skip to the next possible start of a message.
    std::size_t at = start_;
    while (at < buffer_.size()) {
      const std::uint8_t c = buffer_[at];
      if (config_.enable_novatel && (c == kSync0 || c == '#' || c == '%')) break;
      if (config_.enable_nmea && c == '$') break;
      ++at;
    }
    stats_.garbage_bytes += at - start_;
    consume(at - start_);
    if (start_ >= buffer_.size()) break;

    Frame frame;
    Status why;
    const Try t = buffer_[start_] == kSync0 ? try_binary(start_, frame, why) : try_line(start_, frame, why);
    if (t == Try::kFrame) {
      consume(frame.bytes.size());
      ++stats_.frames;
      return frame;
    }
    if (t == Try::kNeedMore && !at_end_) return std::nullopt;
    if (t == Try::kNeedMore) {
      ++stats_.truncated;
      why = Status(StatusCode::kTruncated, "message cut off by the end of the stream");
    }
    if (problem && !why.is_ok()) *problem = why;
    ++stats_.garbage_bytes;
    consume(1);
  }
  buffer_.clear();
  start_ = 0;
  return std::nullopt;
}

}  // namespace cooptraj::gnss
