#pragma once
/// @file checksum.hpp
/// Checksums of the GNSS protocols.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cooptraj::gnss {

/// NovAtel's CRC32Value/CalculateBlockCRC32: reflected CRC-32, polynomial
/// 0xEDB88320, initial value 0, no final XOR. For binary logs it covers header
/// and body; for ASCII logs the characters between '#' and '*' (exclusive).
[[nodiscard]] std::uint32_t novatel_crc32(const std::uint8_t* data, std::size_t size) noexcept;
/// `novatel_crc32` over the bytes of a string.
[[nodiscard]] std::uint32_t novatel_crc32(std::string_view text) noexcept;

/// NMEA 0183 checksum: XOR of the characters between '$' and '*' (exclusive).
[[nodiscard]] std::uint8_t nmea_checksum(std::string_view body) noexcept;

}  // namespace cooptraj::gnss
