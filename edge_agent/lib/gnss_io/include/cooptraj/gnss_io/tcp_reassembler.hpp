#pragma once
/// @file tcp_reassembler.hpp
/// Rebuilds the byte stream of one TCP direction from captured segments:
/// in order by sequence number (32-bit wrap-around handled), retransmitted /
/// overlapping bytes dropped, out-of-order segments held until the gap fills.
/// A gap that never fills (a segment the capture missed) is skipped once more
/// than `max_pending_segments` wait behind it, and counted. Pure.

#include <cstdint>
#include <map>
#include <vector>

namespace cooptraj::gnss_io {

/// Counters of one reassembled direction.
struct TcpReassemblyStats {
  std::uint64_t segments = 0;
  std::uint64_t duplicate_bytes = 0;  ///< retransmitted bytes dropped
  std::uint64_t out_of_order = 0;     ///< segments that arrived ahead of a gap
  std::uint64_t gaps = 0;             ///< gaps skipped (bytes lost in the capture)
  std::uint64_t gap_bytes = 0;
};

/// One TCP direction.
class TcpReassembler {
 public:
  explicit TcpReassembler(std::size_t max_pending_segments = 64) : max_pending_(max_pending_segments) {}

  /// Adds a segment; appends newly in-order bytes to `out`.
  void add(std::uint32_t sequence, const std::vector<std::uint8_t>& payload, std::vector<std::uint8_t>& out);
  /// Flushes held segments, skipping gaps (end of capture).
  void flush(std::vector<std::uint8_t>& out);

  [[nodiscard]] const TcpReassemblyStats& stats() const noexcept { return stats_; }

 private:
  void drain(std::vector<std::uint8_t>& out);
  bool started_ = false;
  std::uint32_t next_ = 0;  ///< next expected sequence number
  std::size_t max_pending_;
  std::map<std::uint32_t, std::vector<std::uint8_t>> pending_;  ///< held segments by sequence number
  TcpReassemblyStats stats_;
};

}  // namespace cooptraj::gnss_io
