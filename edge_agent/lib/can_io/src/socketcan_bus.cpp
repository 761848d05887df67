// SocketCAN raw socket adapter (Linux). The only file that includes the
// kernel's CAN headers.

#include <sys/socket.h>
#include <time.h>  // struct timespec, before linux/errqueue.h

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/errqueue.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::can_io {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

TimestampNs to_ns(const timespec& ts) noexcept {
  return static_cast<TimestampNs>(ts.tv_sec) * kNsPerSecond + static_cast<TimestampNs>(ts.tv_nsec);
}

}  // namespace

SocketCanBus::SocketCanBus(SocketCanConfig config, const Clock& clock) : config_(std::move(config)), clock_(clock) {
  const std::string where = "SocketCAN interface '" + config_.interface + "': ";
  if (config_.interface.empty() || config_.interface.size() >= IFNAMSIZ) {
    throw IoError(where + "interface name must have 1.." + std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      throw IoError(where + "this kernel has no CAN support (AF_CAN unavailable)");
    }
    throw IoError(where + "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errno_text(err));
  }
  // From here on, a failure closes the socket before throwing.
  auto fail = [&](const std::string& what, int err) {
    ::close(fd_);
    fd_ = -1;
    throw IoError(where + what + (err != 0 ? ": " + errno_text(err) : std::string()));
  };
  const unsigned int index = ::if_nametoindex(config_.interface.c_str());
  if (index == 0) fail("no such interface (is the driver loaded and the link up?)", 0);

  if (config_.fd_frames) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
      fail("CAN_RAW_FD_FRAMES refused (kernel without CAN FD?)", errno);
    }
  }
  if (!config_.filters.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(config_.filters.size());
    for (const CanFilter& f : config_.filters) {
      can_filter k{};
      k.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
      // Matching on the EFF flag keeps 11- and 29-bit ids apart.
      k.can_mask = (f.extended ? (f.mask & CAN_EFF_MASK) : (f.mask & CAN_SFF_MASK)) | CAN_EFF_FLAG;
      if (f.invert) k.can_id |= CAN_INV_FILTER;
      filters.push_back(k);
    }
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
      fail("CAN_RAW_FILTER refused", errno);
    }
  }
  if (config_.error_frames) {
    const can_err_mask_t mask = config_.error_mask & CAN_ERR_MASK;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
      fail("CAN_RAW_ERR_FILTER refused", errno);
    }
  }
  if (config_.hardware_timestamps || config_.software_timestamps) {
    unsigned int flags = 0;
    if (config_.software_timestamps) flags |= SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE;
    if (config_.hardware_timestamps) flags |= SOF_TIMESTAMPING_RX_HARDWARE | SOF_TIMESTAMPING_RAW_HARDWARE;
    if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPING, &flags, sizeof flags) != 0) {
      fail("SO_TIMESTAMPING refused", errno);
    }
  }
  {
    const int on = 1;  // a drop counter with every message; not fatal when refused
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  }
  if (config_.receive_buffer_bytes > 0) {
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &config_.receive_buffer_bytes, sizeof(int)) != 0) {
      fail("SO_RCVBUF refused", errno);
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) fail("bind failed", errno);
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

Result<can::CanFrame> SocketCanBus::receive(DurationNs timeout_ns) {
  pollfd p{fd_, POLLIN, 0};
  const int timeout_ms = timeout_ns <= 0 ? 0 : static_cast<int>((timeout_ns + kNsPerMs - 1) / kNsPerMs);
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return Status{StatusCode::kUnavailable, "interrupted"};
    return Status{StatusCode::kIoError, config_.interface + ": poll: " + errno_text(errno)};
  }
  if (ready == 0) return Status{StatusCode::kUnavailable, "timeout"};

  canfd_frame raw{};
  iovec iov{&raw, sizeof raw};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(scm_timestamping)) + CMSG_SPACE(sizeof(timespec)) +
                                CMSG_SPACE(sizeof(std::uint32_t)) + 64];
  msghdr msg{};
  sockaddr_can from{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Status{StatusCode::kUnavailable, "no frame"};
    return Status{StatusCode::kIoError, config_.interface + ": recvmsg: " + errno_text(errno)};
  }
  if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) {
    ++counters_.rejected;
    ++counters_.rejected_by_reason[StatusCode::kTruncated];
    return Status{StatusCode::kTruncated, "read " + std::to_string(n) + " bytes, not a CAN or CAN FD frame"};
  }

  can::CanFrame frame;
  frame.interface = config_.interface;
  std::optional<TimestampNs> software;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPING) {
      scm_timestamping ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      if (ts.ts[0].tv_sec != 0 || ts.ts[0].tv_nsec != 0) software = to_ns(ts.ts[0]);
      if (ts.ts[2].tv_sec != 0 || ts.ts[2].tv_nsec != 0) frame.sensor_stamp_ns = to_ns(ts.ts[2]);
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      counters_.kernel_drops += drops - last_drop_count_;  // the kernel reports a running total
      last_drop_count_ = drops;
    }
  }
  frame.receive_stamp_ns = software.value_or(clock_.now_ns());

  const canid_t id = raw.can_id;
  frame.error = (id & CAN_ERR_FLAG) != 0;
  frame.extended = !frame.error && (id & CAN_EFF_FLAG) != 0;
  frame.remote = !frame.error && (id & CAN_RTR_FLAG) != 0;
  frame.id = frame.error ? (id & CAN_ERR_MASK) : frame.extended ? (id & CAN_EFF_MASK) : (id & CAN_SFF_MASK);
  frame.fd = n == static_cast<ssize_t>(CANFD_MTU);
  const std::size_t max_len = frame.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  if (raw.len > max_len) {
    ++counters_.rejected;
    ++counters_.rejected_by_reason[StatusCode::kOutOfRange];
    return Status{StatusCode::kOutOfRange,
                  "frame length " + std::to_string(raw.len) + " above " + std::to_string(max_len)};
  }
  frame.len = raw.len;
  if (frame.fd) frame.fd_flags = raw.flags & (CANFD_BRS | CANFD_ESI);
  if (!frame.remote) std::memcpy(frame.data.data(), raw.data, frame.len);
  ++counters_.frames;
  if (frame.error) ++counters_.error_frames;
  return frame;
}

Status SocketCanBus::send(const can::CanFrame& frame) {
  if (frame.error) return {StatusCode::kInvalidArgument, "cannot send an error frame"};
  canfd_frame raw{};
  raw.can_id = frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  if (frame.remote) raw.can_id |= CAN_RTR_FLAG;
  const std::size_t max_len = frame.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  if (frame.len > max_len || (frame.fd && !can::is_valid_fd_len(frame.len))) {
    return {StatusCode::kOutOfRange, "payload length " + std::to_string(frame.len) + " not valid"};
  }
  if (frame.fd && !config_.fd_frames) return {StatusCode::kInvalidArgument, "CAN FD disabled on this bus"};
  raw.len = frame.len;
  if (frame.fd) raw.flags = frame.fd_flags & (CANFD_BRS | CANFD_ESI);
  std::memcpy(raw.data, frame.data.data(), frame.len);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::write(fd_, &raw, size);
  if (n != static_cast<ssize_t>(size)) {
    return {StatusCode::kIoError, config_.interface + ": write: " + (n < 0 ? errno_text(errno) : "short write")};
  }
  ++counters_.sent;
  return Status::ok();
}

}  // namespace cooptraj::can_io
