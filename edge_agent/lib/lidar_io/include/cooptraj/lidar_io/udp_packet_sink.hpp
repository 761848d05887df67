#pragma once
/// @file udp_packet_sink.hpp
/// Sends UDP datagrams (e.g. simulated Velodyne packets) to host:port: live
/// streaming on loopback or a LAN, the sending twin of UdpPacketSource.
/// Pacing is the caller's job: send() sends at once.

#include <cstdint>
#include <span>
#include <string>

#include "cooptraj/common/status.hpp"

namespace cooptraj::lidar_io {

/// Socket settings.
struct UdpSinkConfig {
  std::string destination_address = "127.0.0.1";  ///< IPv4 address (unicast, broadcast or multicast)
  std::uint16_t destination_port = 2368;          ///< Velodyne data port
  std::string bind_address = "0.0.0.0";           ///< local source address
  std::uint16_t bind_port = 0;                    ///< local source port (0 = any; a Velodyne sends from 2368)
  bool allow_broadcast = false;                   ///< SO_BROADCAST, needed for 255.255.255.255 / subnet broadcast
  int multicast_ttl = 1;                          ///< IP_MULTICAST_TTL for a multicast destination
  int send_buffer_bytes = 0;                      ///< SO_SNDBUF request [bytes], 0 = system default
};

/// Counters of the sink.
struct UdpSinkStats {
  std::uint64_t datagrams = 0;  ///< datagrams sent
  std::uint64_t bytes = 0;      ///< payload bytes sent
  std::uint64_t errors = 0;     ///< sends the kernel refused (buffer full, no route, too large)
};

/// UDP sender (Linux sockets).
class UdpPacketSink {
 public:
  /// Opens and binds the socket; throws cooptraj::IoError naming the address
  /// when that fails (bad address, port in use).
  explicit UdpPacketSink(const UdpSinkConfig& config);
  ~UdpPacketSink();
  UdpPacketSink(const UdpPacketSink&) = delete;
  UdpPacketSink& operator=(const UdpPacketSink&) = delete;

  /// Sends one datagram without blocking. kUnavailable when the send buffer
  /// is full, kIoError on any other refusal; counted, never thrown.
  Status send(std::span<const std::uint8_t> payload);

  [[nodiscard]] const UdpSinkStats& stats() const noexcept { return stats_; }
  /// "udp -> 127.0.0.1:2368".
  [[nodiscard]] std::string describe() const;
  /// The bound local port.
  [[nodiscard]] std::uint16_t bound_port() const noexcept { return bound_port_; }

 private:
  UdpSinkConfig config_;
  int fd_ = -1;
  std::uint16_t bound_port_ = 0;
  std::uint32_t destination_ip_ = 0;  ///< network byte order
  UdpSinkStats stats_;
};

}  // namespace cooptraj::lidar_io
