// cannelloni over UDP (Linux sockets): the codec is cooptraj::can::cannelloni.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::can_io {
namespace {

/// The largest UDP payload over IPv4 fits: no datagram is ever cut.
constexpr std::size_t kMaxUdpPayload = 65536;

TimestampNs to_ns(const timespec& ts) noexcept {
  return static_cast<TimestampNs>(ts.tv_sec) * kNsPerSecond + static_cast<TimestampNs>(ts.tv_nsec);
}

}  // namespace

UdpCanBus::UdpCanBus(UdpCanConfig config, const Clock& clock)
    : config_(std::move(config)), clock_(clock), buffer_(kMaxUdpPayload) {
  const std::string where = "can udp " + config_.bind_address + ":" + std::to_string(config_.port) + ": ";
  const auto parse_ipv4 = [&](const std::string& text, const char* what) {
    in_addr a{};
    if (inet_pton(AF_INET, text.c_str(), &a) != 1) throw IoError(where + "bad " + what + " '" + text + "'");
    return a;
  };
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(config_.port);
  addr.sin_addr = parse_ipv4(config_.bind_address, "bind address");
  ip_mreq group{};
  if (!config_.multicast_group.empty()) {
    group.imr_multiaddr = parse_ipv4(config_.multicast_group, "multicast group");
    group.imr_interface = parse_ipv4(config_.multicast_interface, "multicast interface");
  }
  if (!config_.remote_address.empty()) remote_ip_ = parse_ipv4(config_.remote_address, "remote address").s_addr;

  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw IoError(where + "socket() failed: " + std::strerror(errno));
  // From here on, a failure closes the socket before throwing.
  const auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw IoError(where + what + ": " + reason);
  };
  const int one = 1;
  // Several receivers may share a multicast port.
  if (!config_.multicast_group.empty() && ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    fail("SO_REUSEADDR");
  }
  if (config_.receive_buffer_bytes > 0 &&
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &config_.receive_buffer_bytes, sizeof(int)) != 0) {
    fail("SO_RCVBUF");
  }
  // Not fatal when refused: the clock stamps instead, and drops go uncounted.
  if (config_.kernel_timestamps && ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0) {
    config_.kernel_timestamps = false;
  }
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) fail("bind");
  sockaddr_in bound{};
  socklen_t bound_len = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len) == 0) bound_port_ = ntohs(bound.sin_port);
  if (!config_.multicast_group.empty() && ::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &group, sizeof group) != 0) {
    fail("joining " + config_.multicast_group);
  }
}

UdpCanBus::~UdpCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpCanBus::name() const {
  std::string s = "udp:" + config_.bind_address + ":" + std::to_string(bound_port_);
  if (!config_.multicast_group.empty()) s += " group " + config_.multicast_group;
  return s;
}

CanBusCounters UdpCanBus::counters() const {
  CanBusCounters c = counters_;
  c.lost_datagrams = receiver_.counters().lost_datagrams;
  return c;
}

Result<can::CanFrame> UdpCanBus::receive(DurationNs timeout_ns) {
  if (pending_.empty()) {
    pollfd p{fd_, POLLIN, 0};
    const int timeout_ms = timeout_ns <= 0 ? 0 : static_cast<int>((timeout_ns + kNsPerMs - 1) / kNsPerMs);
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) return Status{StatusCode::kUnavailable, "interrupted"};
      return Status{StatusCode::kIoError, name() + ": poll: " + std::strerror(errno)};
    }
    if (ready == 0) return Status{StatusCode::kUnavailable, "timeout"};

    iovec iov{buffer_.data(), buffer_.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        return Status{StatusCode::kUnavailable, "no datagram"};
      }
      return Status{StatusCode::kIoError, name() + ": recvmsg: " + std::strerror(errno)};
    }
    std::optional<TimestampNs> kernel_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        kernel_ns = to_ns(ts);
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.kernel_drops += drops - last_drop_count_;  // the kernel reports a running total
        last_drop_count_ = drops;
      }
    }
    const TimestampNs stamp_ns = kernel_ns.value_or(clock_.now_ns());

    can::cannelloni::DecodedDatagram d =
        receiver_.decode(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)));
    for (can::CanFrame& f : d.frames) {
      f.interface = config_.interface;
      f.receive_stamp_ns = stamp_ns;
      pending_.push_back(std::move(f));
    }
    if (d.fault != can::cannelloni::Fault::kNone) {
      ++counters_.rejected;
      ++counters_.rejected_by_reason[can::cannelloni::status_code(d.fault)];
      return d.status();
    }
    if (pending_.empty()) return Status{StatusCode::kUnavailable, "empty datagram"};
  }
  can::CanFrame frame = std::move(pending_.front());
  pending_.pop_front();
  ++counters_.frames;
  if (frame.error) ++counters_.error_frames;
  return frame;
}

Status UdpCanBus::send(const can::CanFrame& frame) {
  if (config_.remote_address.empty()) return {StatusCode::kUnavailable, name() + ": no remote to send to"};
  auto datagrams = can::cannelloni::encode_datagrams(std::span(&frame, 1), send_sequence_);
  if (!datagrams) return datagrams.status();
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(config_.remote_port);
  to.sin_addr.s_addr = remote_ip_;
  const std::vector<std::uint8_t>& bytes = datagrams->front();
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n != static_cast<ssize_t>(bytes.size())) {
    return {StatusCode::kIoError, name() + " -> " + config_.remote_address + ":" + std::to_string(config_.remote_port) +
                                      ": sendto: " + (n < 0 ? std::strerror(errno) : "short write")};
  }
  ++counters_.sent;
  return Status::ok();
}

}  // namespace cooptraj::can_io
