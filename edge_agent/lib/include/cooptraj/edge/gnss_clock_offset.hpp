#pragma once
/// @file gnss_clock_offset.hpp
/// The agent's clock offset, measured: a live GNSS/INS stream carries GNSS time
/// and arrives on this machine's clock, so each sample gives
/// `receive stamp - GNSS time` = clock offset + transport delay. Over a sliding
/// window the smallest of these is the offset (plus the shortest delay, well
/// under a millisecond on a serial line, UDP or TCP nearby), and the median
/// above it is the stream's typical latency. Pure; time is a parameter.

#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

#include "cooptraj/common/time.hpp"

namespace cooptraj::edge {

class GnssClockOffset {
 public:
  /// `window_ns` (> 0): samples received this long before the newest are forgotten.
  explicit GnssClockOffset(DurationNs window_ns = 10 * kNsPerSecond);

  /// One sample: its arrival on this machine's clock and its GNSS time [ns since the Unix epoch].
  void add(TimestampNs receive_ns, TimestampNs gnss_ns);

  /// This machine's clock minus GNSS time [ns]: the window's lower envelope; empty before any sample.
  [[nodiscard]] std::optional<DurationNs> offset_ns() const;
  /// Median delay above the envelope [ns] (>= 0); empty before any sample.
  [[nodiscard]] std::optional<DurationNs> latency_ns() const;
  /// Samples added so far.
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }

 private:
  DurationNs window_ns_;
  std::deque<std::pair<TimestampNs, DurationNs>> window_;  ///< (receive, receive - GNSS), by arrival
  std::uint64_t samples_ = 0;
};

}  // namespace cooptraj::edge
