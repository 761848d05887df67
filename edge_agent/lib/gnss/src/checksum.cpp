#include "cooptraj/gnss/checksum.hpp"

#include <array>

namespace cooptraj::gnss {
namespace {

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t crc = i;
    for (int j = 0; j < 8; ++j) crc = (crc & 1U) ? (crc >> 1) ^ 0xEDB88320U : crc >> 1;
    table[i] = crc;
  }
  return table;
}
constexpr auto kTable = make_table();

}  // namespace

std::uint32_t novatel_crc32(const std::uint8_t* data, std::size_t size) noexcept {
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < size; ++i) crc = (crc >> 8) ^ kTable[(crc ^ data[i]) & 0xFFU];
  return crc;
}

std::uint32_t novatel_crc32(std::string_view text) noexcept {
  return novatel_crc32(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

std::uint8_t nmea_checksum(std::string_view body) noexcept {
  std::uint8_t x = 0;
  for (const char c : body) x ^= static_cast<std::uint8_t>(c);
  return x;
}

}  // namespace cooptraj::gnss
