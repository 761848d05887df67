#pragma once
/// @file framer.hpp
/// Finds NovAtel binary (long and short header), NovAtel ASCII ('#', '%') and
/// NMEA ('$') messages in an arbitrary byte stream: garbage between messages,
/// messages split across reads, command responses ("<OK", "[COM1]") and false
/// sync bytes inside binary data. A frame is handed out only when its CRC /
/// checksum holds; a candidate that fails is skipped by one byte so a real
/// message hidden behind a false sync is still found. Pure: bytes in, frames out.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"

namespace cooptraj::gnss {

/// What kind of message a frame holds.
enum class FrameKind : std::uint8_t { kNovatelBinary, kNovatelBinaryShort, kNovatelAscii, kNovatelAsciiShort, kNmea };

/// "novatel-binary", "novatel-binary-short", "novatel-ascii", "novatel-ascii-short", "nmea".
const char* to_string(FrameKind kind) noexcept;

/// One complete, checksum-verified message. ASCII/NMEA frames exclude the line end.
struct Frame {
  FrameKind kind = FrameKind::kNmea;
  std::vector<std::uint8_t> bytes;
  [[nodiscard]] std::string_view text() const noexcept {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
};

/// Limits and options of the framer.
struct FramerConfig {
  std::size_t max_binary_bytes = 16384;  ///< longest NovAtel binary message accepted [bytes]
  std::size_t max_line_bytes = 1024;     ///< longest ASCII log / NMEA sentence [bytes]
  bool nmea_require_checksum = true;     ///< false: accept NMEA sentences without "*hh"
  bool enable_novatel = true;            ///< look for NovAtel binary and ASCII
  bool enable_nmea = true;               ///< look for '$' sentences
};

/// What the framer saw, cumulative.
struct FramerStats {
  std::uint64_t bytes = 0;          ///< bytes pushed
  std::uint64_t frames = 0;         ///< frames handed out
  std::uint64_t garbage_bytes = 0;  ///< bytes that belonged to no valid frame
  std::uint64_t bad_checksum = 0;   ///< candidates whose CRC / checksum failed
  std::uint64_t oversize = 0;       ///< candidates longer than the limits
  std::uint64_t truncated = 0;      ///< a candidate cut off by the end of the stream (`finish`)
};

/// Streaming message framer. Not thread-safe.
class Framer {
 public:
  explicit Framer(FramerConfig config = {});

  /// Appends bytes read from the stream.
  void push(std::span<const std::uint8_t> bytes);
  /// The next complete frame, or nullopt when more bytes are needed. `problem`
  /// (if not null) receives the status of the last rejected candidate since the
  /// previous call (ok when none), for rate-limited logging.
  std::optional<Frame> next(Status* problem = nullptr);
  /// Marks the end of the stream: from now on `next` treats a candidate that
  /// needs more bytes as truncated (counted, skipped) and keeps looking for
  /// complete frames behind it; call `next` until it returns nullopt.
  void finish() noexcept { at_end_ = true; }

  [[nodiscard]] const FramerStats& stats() const noexcept { return stats_; }
  /// Bytes waiting for completion.
  [[nodiscard]] std::size_t buffered() const noexcept { return buffer_.size() - start_; }

 private:
  enum class Try { kFrame, kNeedMore, kReject };
  Try try_binary(std::size_t at, Frame& out, Status& why);
  Try try_line(std::size_t at, Frame& out, Status& why);
  void consume(std::size_t n);

  FramerConfig config_;
  FramerStats stats_;
  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;  ///< first unconsumed byte in buffer_
  bool at_end_ = false;
};

}  // namespace cooptraj::gnss
