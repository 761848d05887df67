#pragma once
/// @file serial_source.hpp
/// A receiver on a serial port (RS-232 / USB-serial): termios raw mode, 8N1,
/// no flow control, the configured baud rate.

#include <string>

#include "cooptraj/gnss_io/byte_source.hpp"

namespace cooptraj::gnss_io {

/// Serial port settings.
struct SerialConfig {
  std::string device = "/dev/ttyUSB0";  ///< character device
  int baud = 115200;                    ///< one of 4800 9600 19200 38400 57600 115200 230400 460800 921600
};

/// termios speed constant of a baud rate; 0 when unsupported.
[[nodiscard]] unsigned serial_speed_constant(int baud) noexcept;

/// Reads a serial port. Not thread-safe.
class SerialByteSource final : public ByteSource {
 public:
  /// Opens and configures the port. @throws cooptraj::ConfigError for an
  /// unsupported baud rate, cooptraj::IoError naming the device when it cannot
  /// be opened or configured.
  explicit SerialByteSource(SerialConfig config, ClockFn clock = system_clock_ns);
  ~SerialByteSource() override;
  SerialByteSource(const SerialByteSource&) = delete;
  SerialByteSource& operator=(const SerialByteSource&) = delete;

  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return at_end_; }
  [[nodiscard]] std::string describe() const override;
  /// The file descriptor (for tests that check the termios settings).
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  SerialConfig config_;
  ClockFn clock_;
  int fd_ = -1;
  bool at_end_ = false;
};

}  // namespace cooptraj::gnss_io
