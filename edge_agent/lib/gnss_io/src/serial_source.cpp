#include "cooptraj/gnss_io/serial_source.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::gnss_io {

unsigned serial_speed_constant(int baud) noexcept {
  switch (baud) {
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

SerialByteSource::SerialByteSource(SerialConfig config, ClockFn clock) : config_(std::move(config)), clock_(std::move(clock)) {
  const speed_t speed = serial_speed_constant(config_.baud);
  if (speed == 0) throw ConfigError("serial baud rate " + std::to_string(config_.baud) + " is not supported");
  fd_ = ::open(config_.device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw IoError(config_.device + ": cannot open serial port: " + std::strerror(errno));
  termios tio{};
  if (tcgetattr(fd_, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError(config_.device + ": not a serial port (tcgetattr: " + why + ")");
  }
  cfmakeraw(&tio);                       // no echo, no line editing, no CR/LF translation
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;   // 8N1, ignore modem lines
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0 || tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw IoError(config_.device + ": cannot configure serial port: " + why);
  }
  tcflush(fd_, TCIFLUSH);
}

SerialByteSource::~SerialByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SerialByteSource::describe() const {
  return "serial " + config_.device + " @ " + std::to_string(config_.baud) + " 8N1";
}

Status SerialByteSource::read(ByteChunk& out, DurationNs timeout_ns) {
  if (at_end_) return {StatusCode::kUnavailable, config_.device + ": closed"};
  pollfd p{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<DurationNs>(0, timeout_ns / kNsPerMs));
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return {StatusCode::kUnavailable, "interrupted"};
    return {StatusCode::kIoError, config_.device + ": poll: " + std::strerror(errno)};
  }
  if (r == 0) return {StatusCode::kUnavailable, "timeout"};
  out.bytes.resize(4096);
  const ssize_t n = ::read(fd_, out.bytes.data(), out.bytes.size());
  if (n < 0) {
    out.bytes.clear();
    if (errno == EAGAIN || errno == EINTR) return {StatusCode::kUnavailable, "no data"};
    if (errno == EIO) at_end_ = true;  // the device went away (USB unplugged, pty closed)
    return {StatusCode::kIoError, config_.device + ": read: " + std::strerror(errno)};
  }
  if (n == 0) {
    out.bytes.clear();
    if (p.revents & (POLLHUP | POLLERR)) at_end_ = true;
    return {StatusCode::kUnavailable, at_end_ ? "hang-up" : "no data"};
  }
  out.bytes.resize(static_cast<std::size_t>(n));
  out.has_receive_time = true;
  out.receive_stamp_ns = clock_();
  out.stream_id = 0;
  return Status::ok();
}

}  // namespace cooptraj::gnss_io
