#pragma once
/// @file pcap_packet_source.hpp
/// Replays Velodyne UDP payloads from a pcap / pcapng capture (through
/// cooptraj::capture), as fast as possible or paced at (a multiple of) the
/// recorded rate.

#include <filesystem>
#include <memory>

#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::capture {
class PcapReader;
}

namespace cooptraj::lidar_io {

/// Replay settings.
struct PcapSourceConfig {
  std::uint16_t port = 0;          ///< keep UDP datagrams from / to this port only; 0 = any
  bool real_time = false;          ///< pace packets at their recorded spacing
  double speed = 1.0;              ///< pace factor when real_time (2 = twice as fast)
};

/// pcap / pcapng replay source.
class PcapPacketSource final : public PacketSource {
 public:
  /// Throws cooptraj::IoError naming the file when it cannot be opened or is not a capture.
  PcapPacketSource(const std::filesystem::path& path, const PcapSourceConfig& config);
  ~PcapPacketSource() override;
  PcapPacketSource(const PcapPacketSource&) = delete;
  PcapPacketSource& operator=(const PcapPacketSource&) = delete;

  std::optional<RawPacket> next() override;
  [[nodiscard]] bool finished() const override { return finished_; }
  [[nodiscard]] PacketSourceStats stats() const override;
  [[nodiscard]] std::string describe() const override;
  /// Why reading stopped early (empty when the file ended normally).
  [[nodiscard]] std::string end_reason() const override;

 private:
  std::filesystem::path path_;
  PcapSourceConfig config_;
  std::unique_ptr<capture::PcapReader> reader_;
  bool finished_ = false;
  bool paced_ = false;
  TimestampNs first_capture_ns_ = 0;
  std::int64_t first_wall_ns_ = 0;
  PacketSourceStats stats_;
  ClockJumpDetector clock_;
};

}  // namespace cooptraj::lidar_io
