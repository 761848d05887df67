#include "cooptraj/can/frame.hpp"

#include <array>

namespace cooptraj::can {

const char* to_string(StampSource s) noexcept {
  switch (s) {
    case StampSource::kReceive: return "receive";
    case StampSource::kSensor: return "sensor";
    case StampSource::kSensorElseReceive: return "sensor_else_receive";
  }
  return "receive";
}

bool parse_stamp_source(std::string_view name, StampSource& out) noexcept {
  for (const StampSource s : {StampSource::kReceive, StampSource::kSensor, StampSource::kSensorElseReceive}) {
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

std::optional<TimestampNs> select_stamp(StampSource policy, std::optional<TimestampNs> sensor_stamp_ns,
                                        TimestampNs receive_stamp_ns) noexcept {
  switch (policy) {
    case StampSource::kReceive: return receive_stamp_ns;
    case StampSource::kSensor: return sensor_stamp_ns;
    case StampSource::kSensorElseReceive: return sensor_stamp_ns.value_or(receive_stamp_ns);
  }
  return receive_stamp_ns;
}

std::uint8_t fd_dlc_to_len(std::uint8_t dlc) noexcept {
  static constexpr std::array<std::uint8_t, 16> kLen = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return kLen[dlc & 0x0FU];
}

bool is_valid_fd_len(std::size_t len) noexcept {
  if (len <= 8) return true;
  for (std::uint8_t dlc = 9; dlc < 16; ++dlc) {
    if (fd_dlc_to_len(dlc) == len) return true;
  }
  return false;
}

}  // namespace cooptraj::can
