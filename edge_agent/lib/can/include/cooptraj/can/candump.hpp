#pragma once
/// @file candump.hpp
/// The `candump -l` log format (can-utils), both directions:
///
///     (1436509052.249713) can0 080#0000000000000000     classic, 11-bit id
///     (1436509052.249713) can0 1F334455#R                remote frame, 29-bit id (8 hex digits)
///     (1436509052.249713) can0 12345678#R3               remote frame with DLC 3
///     (1436509052.249713) can1 123##1112233               CAN FD, flags nibble 1 (BRS), 3 bytes
///     (1436509052.249713123) can0 20000080#0000000000000000   error frame (CAN_ERR_FLAG), ns fraction
///
/// Hex digits may be upper or lower case; the fraction may have any 1..9
/// digits (6 = µs as candump writes, 9 = ns). A 3-hex-digit id is standard,
/// 8 digits extended (bit 29 `0x20000000` marks an error frame). The log stamp
/// becomes the frame's receive stamp (candump records the kernel's software
/// receive time); it carries no sensor stamp.

#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <string_view>

#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::can {

/// Parses one `candump -l` line (trailing '\r' / spaces allowed). Errors:
/// kInvalidArgument (garbage, bad hex, bad id, odd digit count), kTruncated
/// (line ends early), kOutOfRange (payload longer than the frame type allows).
[[nodiscard]] Result<CanFrame> parse_candump_line(std::string_view line);

/// The `candump -l` line of `frame`, no newline: upper-case hex, a 6-digit
/// (µs) fraction when the receive stamp is whole microseconds, else 9 digits.
[[nodiscard]] std::string format_candump_line(const CanFrame& frame);

/// Reader options.
struct CandumpReaderConfig {
  /// A stamp this much after the previous one counts as a forward clock jump [ns].
  DurationNs max_forward_jump_ns = 10 * kNsPerSecond;
  /// A stamp this much before the previous one counts as a backward clock jump
  /// [ns]; small reorderings (several interfaces) are normal.
  DurationNs max_backward_step_ns = 100 * kNsPerMs;
};

/// What a reader saw, per reason. Bad lines are skipped, never fatal.
struct CandumpCounters {
  std::uint64_t lines = 0;                        ///< every line read, blank ones included
  std::uint64_t blank_lines = 0;                  ///< empty or whitespace-only lines (ignored, not rejected)
  std::uint64_t frames = 0;                       ///< frames returned
  std::uint64_t rejected = 0;                     ///< lines that were not a frame (the sum of by_reason)
  std::map<StatusCode, std::uint64_t> by_reason;  ///< rejected lines per StatusCode
  std::uint64_t clock_jumps_forward = 0;          ///< stamp jumped ahead by more than max_forward_jump_ns (frame kept)
  std::uint64_t clock_jumps_backward = 0;         ///< stamp went back by more than max_backward_step_ns (frame kept)
};

/// Reads frames from a `candump -l` stream one at a time. Pure: the caller
/// opens the stream. Not thread-safe.
class CandumpReader {
 public:
  /// One bad line: its 1-based number and why.
  struct Rejection {
    std::uint64_t line_number = 0;
    Status status;
  };
  /// What `next` produced: a frame, a rejected line, or the end of the stream.
  struct Item {
    enum class Kind : std::uint8_t { kFrame, kRejected, kEnd } kind = Kind::kEnd;
    CanFrame frame;       ///< valid for kFrame
    Rejection rejection;  ///< valid for kRejected
  };

  explicit CandumpReader(std::istream& input, CandumpReaderConfig config = {});

  /// The next frame or rejected line (skipping blank lines), or kEnd.
  [[nodiscard]] Item next();
  /// Counters so far.
  [[nodiscard]] const CandumpCounters& counters() const noexcept { return counters_; }

 private:
  std::istream& input_;
  CandumpReaderConfig config_;
  CandumpCounters counters_;
  bool have_last_stamp_ = false;
  TimestampNs last_stamp_ns_ = 0;
  std::string line_;
};

}  // namespace cooptraj::can
