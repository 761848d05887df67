// Live UDP receiver (Linux sockets).

#include "cooptraj/lidar_io/udp_packet_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar_io {
namespace {

in_addr parse_ipv4(const std::string& text, const std::string& what) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) throw IoError("udp source: bad " + what + " '" + text + "'");
  return a;
}

TimestampNs wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

UdpPacketSource::UdpPacketSource(const UdpSourceConfig& config)
    : config_(config), buffer_(config.max_datagram_bytes + 1) {
  const std::string where = config_.bind_address + ":" + std::to_string(config_.port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw IoError("udp source " + where + ": socket() failed: " + std::strerror(errno));
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw IoError("udp source " + where + ": " + what + ": " + reason);
  };
  const int one = 1;
  if (!config_.multicast_group.empty()) {
    // Several receivers may share a multicast port.
    if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) fail("SO_REUSEADDR");
  }
  if (config_.receive_buffer_bytes > 0) {
    const int size = config_.receive_buffer_bytes;
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof(size)) != 0) fail("SO_RCVBUF");
  }
  socklen_t len = sizeof(granted_buffer_);
  ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &granted_buffer_, &len);
#ifdef SO_RXQ_OVFL
  // The kernel reports its cumulative drop count of this socket with every datagram.
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one));
#endif
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(config_.port);
  try {
    addr.sin_addr = parse_ipv4(config_.bind_address, "bind address");
  } catch (const IoError&) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) fail("bind");
  sockaddr_in bound{};
  socklen_t bound_len = sizeof(bound);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len) == 0) bound_port_ = ntohs(bound.sin_port);
  if (!config_.multicast_group.empty()) {
    ip_mreq mreq{};
    try {
      mreq.imr_multiaddr = parse_ipv4(config_.multicast_group, "multicast group");
      mreq.imr_interface = parse_ipv4(config_.multicast_interface, "multicast interface");
    } catch (const IoError&) {
      ::close(fd_);
      fd_ = -1;
      throw;
    }
    if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) fail("joining " + config_.multicast_group);
  }
}

UdpPacketSource::~UdpPacketSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpPacketSource::describe() const {
  std::string s = "udp " + config_.bind_address + ":" + std::to_string(bound_port_);
  if (!config_.multicast_group.empty()) s += " group " + config_.multicast_group;
  return s;
}

std::optional<RawPacket> UdpPacketSource::next() {
  pollfd pfd{fd_, POLLIN, 0};
  const int ready = ::poll(&pfd, 1, config_.poll_timeout_ms);
  if (ready <= 0) {
    if (ready < 0 && errno != EINTR) ++stats_.errors;
    return std::nullopt;
  }
  iovec iov{buffer_.data(), buffer_.size()};
  alignas(cmsghdr) char control[64];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  const TimestampNs now = wall_now_ns();
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++stats_.errors;
    return std::nullopt;
  }
#ifdef SO_RXQ_OVFL
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      stats_.dropped += drops - (have_kernel_drops_ ? last_kernel_drops_ : 0U);
      last_kernel_drops_ = drops;
      have_kernel_drops_ = true;
    }
  }
#endif
  if ((msg.msg_flags & MSG_TRUNC) != 0 || static_cast<std::size_t>(n) > config_.max_datagram_bytes) {
    ++stats_.truncated;
    return std::nullopt;
  }
  if (clock_.check(now)) ++stats_.clock_jumps;
  RawPacket p;
  p.stamp_ns = now;
  p.bytes.assign(buffer_.begin(), buffer_.begin() + n);
  ++stats_.packets;
  stats_.bytes += p.bytes.size();
  return p;
}

}  // namespace cooptraj::lidar_io
