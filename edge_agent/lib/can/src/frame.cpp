#include "cooptraj/can/frame.hpp"

#include <array>

namespace cooptraj::can {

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
