#include "cooptraj/gnss_io/socket_sources.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::gnss_io {
namespace {

Status wait_readable(int fd, DurationNs timeout_ns, const std::string& what) {
  pollfd p{fd, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<DurationNs>(0, timeout_ns / kNsPerMs));
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return {StatusCode::kUnavailable, "interrupted"};
    return {StatusCode::kIoError, what + ": poll: " + std::strerror(errno)};
  }
  if (r == 0) return {StatusCode::kUnavailable, "timeout"};
  return Status::ok();
}

}  // namespace

UdpByteSource::UdpByteSource(UdpConfig config, ClockFn clock) : config_(std::move(config)), clock_(std::move(clock)) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(config_.port);
  if (inet_pton(AF_INET, config_.bind_address.c_str(), &addr.sin_addr) != 1) {
    throw ConfigError("udp bind address '" + config_.bind_address + "' is not an IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw IoError(std::string("udp socket: ") + std::strerror(errno));
  const int one = 1;
  (void)setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  (void)setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &config_.receive_buffer_bytes, sizeof config_.receive_buffer_bytes);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError("udp " + config_.bind_address + ":" + std::to_string(config_.port) + ": cannot bind: " + why);
  }
  socklen_t len = sizeof addr;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

UdpByteSource::~UdpByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpByteSource::describe() const { return "udp " + config_.bind_address + ":" + std::to_string(port_); }

Status UdpByteSource::read(ByteChunk& out, DurationNs timeout_ns) {
  if (Status s = wait_readable(fd_, timeout_ns, describe()); !s) return s;
  out.bytes.resize(65536);
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, out.bytes.data(), out.bytes.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    out.bytes.clear();
    if (errno == EAGAIN || errno == EINTR) return {StatusCode::kUnavailable, "no data"};
    return {StatusCode::kIoError, describe() + ": recvfrom: " + std::strerror(errno)};
  }
  out.bytes.resize(static_cast<std::size_t>(n));
  out.has_receive_time = true;
  out.receive_stamp_ns = clock_();
  // One stream per sender, so interleaved senders do not corrupt each other's messages.
  out.stream_id = ntohl(from.sin_addr.s_addr) ^ (static_cast<std::uint32_t>(ntohs(from.sin_port)) << 16);
  if (n == 0) return {StatusCode::kUnavailable, "empty datagram"};
  return Status::ok();
}

TcpClientByteSource::TcpClientByteSource(TcpClientConfig config, ClockFn clock)
    : config_(std::move(config)), clock_(std::move(clock)) {
  const std::string where = config_.host + ":" + std::to_string(config_.port);
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int rc = getaddrinfo(config_.host.c_str(), std::to_string(config_.port).c_str(), &hints, &res); rc != 0) {
    throw IoError("tcp " + where + ": cannot resolve: " + gai_strerror(rc));
  }
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    freeaddrinfo(res);
    throw IoError(std::string("tcp socket: ") + std::strerror(errno));
  }
  int rc = ::connect(fd_, res->ai_addr, res->ai_addrlen);
  freeaddrinfo(res);
  if (rc != 0 && errno != EINPROGRESS) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError("tcp " + where + ": cannot connect: " + why);
  }
  if (rc != 0) {
    pollfd p{fd_, POLLOUT, 0};
    rc = ::poll(&p, 1, static_cast<int>(config_.connect_timeout_ns / kNsPerMs));
    int err = 0;
    socklen_t len = sizeof err;
    if (rc <= 0 || getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
      ::close(fd_);
      throw IoError("tcp " + where + ": cannot connect: " + (rc == 0 ? std::string("timeout") : std::strerror(err)));
    }
  }
}

TcpClientByteSource::~TcpClientByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string TcpClientByteSource::describe() const { return "tcp " + config_.host + ":" + std::to_string(config_.port); }

Status TcpClientByteSource::read(ByteChunk& out, DurationNs timeout_ns) {
  if (at_end_) return {StatusCode::kUnavailable, "connection closed"};
  if (Status s = wait_readable(fd_, timeout_ns, describe()); !s) return s;
  out.bytes.resize(16384);
  const ssize_t n = ::recv(fd_, out.bytes.data(), out.bytes.size(), MSG_DONTWAIT);
  if (n < 0) {
    out.bytes.clear();
    if (errno == EAGAIN || errno == EINTR) return {StatusCode::kUnavailable, "no data"};
    at_end_ = true;
    return {StatusCode::kIoError, describe() + ": recv: " + std::strerror(errno)};
  }
  if (n == 0) {
    out.bytes.clear();
    at_end_ = true;
    return {StatusCode::kUnavailable, "connection closed by peer"};
  }
  out.bytes.resize(static_cast<std::size_t>(n));
  out.has_receive_time = true;
  out.receive_stamp_ns = clock_();
  out.stream_id = 0;
  return Status::ok();
}

}  // namespace cooptraj::gnss_io
