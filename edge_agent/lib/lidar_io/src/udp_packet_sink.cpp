// UDP sender (Linux sockets).

#include "cooptraj/lidar_io/udp_packet_sink.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar_io {

UdpPacketSink::UdpPacketSink(const UdpSinkConfig& config) : config_(config) {
  const std::string where = describe();
  sockaddr_in destination{};
  sockaddr_in local{};
  if (inet_pton(AF_INET, config_.destination_address.c_str(), &destination.sin_addr) != 1) {
    throw IoError(where + ": bad destination address '" + config_.destination_address + "'");
  }
  if (inet_pton(AF_INET, config_.bind_address.c_str(), &local.sin_addr) != 1) {
    throw IoError(where + ": bad bind address '" + config_.bind_address + "'");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw IoError(where + ": socket() failed: " + std::strerror(errno));
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw IoError(where + ": " + what + ": " + reason);
  };
  const int one = 1;
  if (config_.allow_broadcast && ::setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof(one)) != 0)
    fail("SO_BROADCAST");
  if (config_.send_buffer_bytes > 0) {
    const int size = config_.send_buffer_bytes;
    if (::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &size, sizeof(size)) != 0) fail("SO_SNDBUF");
  }
  if (IN_MULTICAST(ntohl(destination.sin_addr.s_addr))) {
    const int ttl = config_.multicast_ttl;
    if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl)) != 0) fail("IP_MULTICAST_TTL");
  }
  local.sin_family = AF_INET;
  local.sin_port = htons(config_.bind_port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) fail("bind");
  sockaddr_in bound{};
  socklen_t bound_len = sizeof(bound);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len) == 0) bound_port_ = ntohs(bound.sin_port);
  // Not connect()ed: like a sensor, the sink keeps sending when no one
  // listens (a connected socket would report ICMP port-unreachable errors).
  destination_ip_ = destination.sin_addr.s_addr;
}

UdpPacketSink::~UdpPacketSink() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpPacketSink::describe() const {
  return "udp -> " + config_.destination_address + ":" + std::to_string(config_.destination_port);
}

Status UdpPacketSink::send(std::span<const std::uint8_t> payload) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(config_.destination_port);
  to.sin_addr.s_addr = destination_ip_;
  const ssize_t n = ::sendto(fd_, payload.data(), payload.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  if (n == static_cast<ssize_t>(payload.size())) {
    ++stats_.datagrams;
    stats_.bytes += payload.size();
    return Status::ok();
  }
  ++stats_.errors;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    return {StatusCode::kUnavailable, describe() + ": send buffer full"};
  }
  return {StatusCode::kIoError,
          describe() + ": send failed: " + std::string(n < 0 ? std::strerror(errno) : "short write")};
}

}  // namespace cooptraj::lidar_io
