#pragma once
/// @file frame.hpp
/// One CAN / CAN FD frame as CoopTraj sees it, independent of where it came
/// from (SocketCAN, a candump log, memory), and the stamping policy.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "cooptraj/common/stamp_source.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::can {

/// Largest payload of a classic CAN frame [bytes].
inline constexpr std::size_t kMaxClassicLen = 8;
/// Largest payload of a CAN FD frame [bytes].
inline constexpr std::size_t kMaxFdLen = 64;
/// Largest standard (11-bit) identifier.
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
/// Largest extended (29-bit) identifier.
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;

/// CAN FD flags (the candump `##<flags>` nibble, Linux canfd_frame.flags).
inline constexpr std::uint8_t kFdFlagBrs = 0x01;  ///< bit rate switch
inline constexpr std::uint8_t kFdFlagEsi = 0x02;  ///< error state indicator

/// One received frame.
struct CanFrame {
  std::uint32_t id = 0;       ///< 11- or 29-bit identifier (no flag bits); for error frames the error class bits
  bool extended = false;      ///< 29-bit identifier
  bool fd = false;            ///< CAN FD frame
  bool remote = false;        ///< remote transmission request (classic only)
  bool error = false;         ///< error frame (id holds CAN_ERR_* class bits, data the details)
  std::uint8_t fd_flags = 0;  ///< kFdFlagBrs | kFdFlagEsi (CAN FD only)
  std::uint8_t len = 0;       ///< payload length [bytes], <= 8 classic, <= 64 FD; requested DLC for remote frames
  std::array<std::uint8_t, kMaxFdLen> data{};  ///< payload, first `len` bytes valid
  std::string interface;                       ///< e.g. "can0"
  /// Capture time from the device clock (SocketCAN hardware timestamp), when the device gives one.
  std::optional<TimestampNs> sensor_stamp_ns;
  /// Time the host received the frame (kernel software stamp, log stamp or receive clock).
  TimestampNs receive_stamp_ns = 0;

  /// The valid payload bytes.
  [[nodiscard]] std::span<const std::uint8_t> payload() const noexcept { return {data.data(), len}; }
  bool operator==(const CanFrame&) const = default;
};

/// Which stamp a frame's output carries (shared with the other drivers).
using cooptraj::parse_stamp_source;
using cooptraj::select_stamp;
using cooptraj::StampSource;
using cooptraj::to_string;

/// Payload length of a CAN FD DLC code 0..15 (0..8, 12, 16, 20, 24, 32, 48, 64).
[[nodiscard]] std::uint8_t fd_dlc_to_len(std::uint8_t dlc) noexcept;
/// Whether `len` is a valid CAN FD payload length.
[[nodiscard]] bool is_valid_fd_len(std::size_t len) noexcept;

}  // namespace cooptraj::can
