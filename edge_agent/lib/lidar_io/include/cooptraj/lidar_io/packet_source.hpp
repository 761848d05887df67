#pragma once
/// @file packet_source.hpp
/// Where raw lidar packets come from: one interface, with a live UDP socket,
/// a pcap / pcapng replay, a rosbag2 VelodyneScan replay and an in-memory
/// implementation. Sources count what they drop and skip; they never throw
/// after construction.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj::lidar_io {

/// One UDP payload with the time it was received / captured.
struct RawPacket {
  TimestampNs stamp_ns = 0;             ///< receipt time (ns since the Unix epoch)
  std::vector<std::uint8_t> bytes;
};

/// Counters every source keeps.
struct PacketSourceStats {
  std::uint64_t packets = 0;       ///< packets handed out
  std::uint64_t bytes = 0;         ///< payload bytes handed out
  std::uint64_t dropped = 0;       ///< lost before we saw them (kernel queue overflow)
  std::uint64_t truncated = 0;     ///< datagrams / records cut short
  std::uint64_t skipped = 0;       ///< not for us (other port, other topic, not UDP, ...)
  std::uint64_t errors = 0;        ///< read or parse errors
  std::uint64_t clock_jumps = 0;   ///< receipt time went backwards or jumped forward > 1 s
  std::uint64_t damaged_records = 0;  ///< recordings: records with a damaged header, passed over
  std::uint64_t skipped_bytes = 0;    ///< recordings: bytes passed over to the next valid record
};

/// A source of raw packets.
class PacketSource {
 public:
  virtual ~PacketSource() = default;
  /// The next packet; nullopt when none is available now (live: poll timeout)
  /// or any more (replay: end reached, see `finished()`).
  virtual std::optional<RawPacket> next() = 0;
  /// True when the source will never deliver another packet.
  [[nodiscard]] virtual bool finished() const = 0;
  [[nodiscard]] virtual PacketSourceStats stats() const = 0;
  /// Why the source ended before its data did (a read error); empty when it ended normally or has no end.
  [[nodiscard]] virtual std::string end_reason() const { return {}; }
  /// Human-readable origin, e.g. "pcap file x.pcap" or "udp 0.0.0.0:2368".
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// Hands out packets from memory (tests, tools).
class MemoryPacketSource final : public PacketSource {
 public:
  explicit MemoryPacketSource(std::vector<RawPacket> packets) : packets_(std::move(packets)) {}
  std::optional<RawPacket> next() override;
  [[nodiscard]] bool finished() const override { return index_ >= packets_.size(); }
  [[nodiscard]] PacketSourceStats stats() const override { return stats_; }
  [[nodiscard]] std::string describe() const override { return "memory"; }

 private:
  std::vector<RawPacket> packets_;
  std::size_t index_ = 0;
  PacketSourceStats stats_;
};

/// Counts clock jumps of a stream of receipt times (backwards, or forward by
/// more than `max_forward_ns`).
class ClockJumpDetector {
 public:
  explicit ClockJumpDetector(DurationNs max_forward_ns = 1'000'000'000) : max_forward_ns_(max_forward_ns) {}
  /// True when `stamp_ns` jumps relative to the previous stamp.
  bool check(TimestampNs stamp_ns);

 private:
  DurationNs max_forward_ns_;
  bool have_ = false;
  TimestampNs previous_ = 0;
};

}  // namespace cooptraj::lidar_io
