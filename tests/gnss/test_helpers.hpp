#pragma once
// Builders of hand-made GNSS messages for tests.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cooptraj/gnss/checksum.hpp"

namespace cooptraj::gnss::test {

/// "$" + body + "*hh".
inline std::string nmea(const std::string& body) {
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X", nmea_checksum(body));
  return "$" + body + cs;
}

/// "#" + content + "*crc32".
inline std::string novatel_ascii(const std::string& content_text, char lead = '#') {
  char cs[16];
  std::snprintf(cs, sizeof cs, "*%08x", novatel_crc32(content_text));
  return std::string(1, lead) + content_text + cs;
}

/// Appends little-endian bytes of a value.
template <typename T>
void put(std::vector<std::uint8_t>& out, T value) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

/// A long-header binary log with a valid CRC.
inline std::vector<std::uint8_t> novatel_binary(std::uint16_t id, std::uint16_t week, std::uint32_t ms,
                                                const std::vector<std::uint8_t>& body, std::uint8_t time_status = 180) {
  std::vector<std::uint8_t> m = {0xAA, 0x44, 0x12, 28};
  put<std::uint16_t>(m, id);
  m.push_back(0);  // message type: binary, original
  m.push_back(0x20);  // port COM1
  put<std::uint16_t>(m, static_cast<std::uint16_t>(body.size()));
  put<std::uint16_t>(m, 0);  // sequence
  m.push_back(0);            // idle
  m.push_back(time_status);
  put<std::uint16_t>(m, week);
  put<std::uint32_t>(m, ms);
  put<std::uint32_t>(m, 0);  // receiver status
  put<std::uint16_t>(m, 0);
  put<std::uint16_t>(m, 0);
  m.insert(m.end(), body.begin(), body.end());
  put<std::uint32_t>(m, novatel_crc32(m.data(), m.size()));
  return m;
}

/// A short-header binary log with a valid CRC.
inline std::vector<std::uint8_t> novatel_binary_short(std::uint16_t id, std::uint16_t week, std::uint32_t ms,
                                                      const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> m = {0xAA, 0x44, 0x13, static_cast<std::uint8_t>(body.size())};
  put<std::uint16_t>(m, id);
  put<std::uint16_t>(m, week);
  put<std::uint32_t>(m, ms);
  m.insert(m.end(), body.begin(), body.end());
  put<std::uint32_t>(m, novatel_crc32(m.data(), m.size()));
  return m;
}

/// INSPVA body (88 bytes).
inline std::vector<std::uint8_t> inspva_body(std::uint32_t week, double seconds, double lat, double lon, double h,
                                             double vn, double ve, double vu, double roll, double pitch, double azimuth,
                                             std::uint32_t status = 3) {
  std::vector<std::uint8_t> b;
  put(b, week);
  for (double v : {seconds, lat, lon, h, vn, ve, vu, roll, pitch, azimuth}) put(b, v);
  put(b, status);
  return b;
}

inline std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

}  // namespace cooptraj::gnss::test
