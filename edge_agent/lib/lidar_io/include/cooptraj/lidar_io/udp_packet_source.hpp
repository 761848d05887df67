#pragma once
/// @file udp_packet_source.hpp
/// Live Velodyne packets from a UDP socket (Linux): unicast or multicast,
/// configurable receive buffer, kernel drop counting (SO_RXQ_OVFL) and
/// truncation detection (MSG_TRUNC).

#include <string>

#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::lidar_io {

/// Socket settings.
struct UdpSourceConfig {
  std::string bind_address = "0.0.0.0";   ///< local address to bind
  std::uint16_t port = 2368;              ///< Velodyne data port (position packets: 8308)
  std::string multicast_group;            ///< join this IPv4 group when non-empty
  std::string multicast_interface = "0.0.0.0";  ///< local interface address for the group
  int receive_buffer_bytes = 8 * 1024 * 1024;   ///< SO_RCVBUF request [bytes] (the kernel may cap it)
  int poll_timeout_ms = 100;              ///< next() waits at most this long [ms]
  std::size_t max_datagram_bytes = 2048;  ///< larger datagrams are counted as truncated
};

/// UDP receiver. Time stamps are the host's receipt time (CLOCK_REALTIME).
class UdpPacketSource final : public PacketSource {
 public:
  /// Opens and binds the socket; throws cooptraj::IoError naming the address
  /// when that fails (port in use, bad address, multicast join refused).
  explicit UdpPacketSource(const UdpSourceConfig& config);
  ~UdpPacketSource() override;
  UdpPacketSource(const UdpPacketSource&) = delete;
  UdpPacketSource& operator=(const UdpPacketSource&) = delete;

  std::optional<RawPacket> next() override;
  [[nodiscard]] bool finished() const override { return false; }
  [[nodiscard]] PacketSourceStats stats() const override { return stats_; }
  [[nodiscard]] std::string describe() const override;
  /// The bound port (useful with port 0 = any free port).
  [[nodiscard]] std::uint16_t bound_port() const noexcept { return bound_port_; }
  /// The receive buffer the kernel granted [bytes].
  [[nodiscard]] int receive_buffer_bytes() const noexcept { return granted_buffer_; }

 private:
  UdpSourceConfig config_;
  int fd_ = -1;
  std::uint16_t bound_port_ = 0;
  int granted_buffer_ = 0;
  std::uint32_t last_kernel_drops_ = 0;
  bool have_kernel_drops_ = false;
  std::vector<std::uint8_t> buffer_;
  PacketSourceStats stats_;
  ClockJumpDetector clock_;
};

}  // namespace cooptraj::lidar_io
