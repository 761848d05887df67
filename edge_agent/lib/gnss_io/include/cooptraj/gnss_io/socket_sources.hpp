#pragma once
/// @file socket_sources.hpp
/// A receiver on the network: UDP (NovAtel ICOM / NMEA broadcast) and TCP
/// client (NovAtel ICOM port, NTRIP-free raw TCP servers).

#include <cstdint>
#include <string>

#include "cooptraj/gnss_io/byte_source.hpp"

namespace cooptraj::gnss_io {

/// UDP listener settings.
struct UdpConfig {
  std::string bind_address = "0.0.0.0";  ///< IPv4 address to bind
  std::uint16_t port = 3001;             ///< 0 = any free port (see `port()`)
  int receive_buffer_bytes = 1 << 20;    ///< SO_RCVBUF request [bytes]
};

/// One datagram per read. Not thread-safe.
class UdpByteSource final : public ByteSource {
 public:
  /// @throws cooptraj::ConfigError for a bad address, cooptraj::IoError when the socket cannot be bound.
  explicit UdpByteSource(UdpConfig config, ClockFn clock = system_clock_ns);
  ~UdpByteSource() override;
  UdpByteSource(const UdpByteSource&) = delete;
  UdpByteSource& operator=(const UdpByteSource&) = delete;
  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return false; }
  [[nodiscard]] std::string describe() const override;
  /// The bound port (useful with port 0).
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

 private:
  UdpConfig config_;
  ClockFn clock_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

/// TCP client settings.
struct TcpClientConfig {
  std::string host = "127.0.0.1";  ///< IPv4 address or host name
  std::uint16_t port = 3001;
  DurationNs connect_timeout_ns = 5 * kNsPerSecond;  ///< [ns]
};

/// Connects once; the stream ends when the peer closes. Not thread-safe.
class TcpClientByteSource final : public ByteSource {
 public:
  /// @throws cooptraj::IoError naming host:port when the connection fails or times out.
  explicit TcpClientByteSource(TcpClientConfig config, ClockFn clock = system_clock_ns);
  ~TcpClientByteSource() override;
  TcpClientByteSource(const TcpClientByteSource&) = delete;
  TcpClientByteSource& operator=(const TcpClientByteSource&) = delete;
  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return at_end_; }
  [[nodiscard]] std::string describe() const override;

 private:
  TcpClientConfig config_;
  ClockFn clock_;
  int fd_ = -1;
  bool at_end_ = false;
};

}  // namespace cooptraj::gnss_io
