#pragma once
// Helpers shared by the lidar tests: synthetic Velodyne packets and data paths.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace cooptraj::lidar::testing {

/// Path of a shared data file (../shared/data/...).
inline std::filesystem::path shared_data(const std::filesystem::path& relative) {
  return std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / relative;
}

/// A 1206-byte data packet; every block valid with azimuth start + b * step
/// (0.01 deg), every channel at `distance_units` with reflectivity `refl`.
inline std::vector<std::uint8_t> make_packet(std::uint16_t start_cdeg, std::uint16_t step_cdeg, std::uint16_t distance_units,
                                             std::uint8_t refl, std::uint32_t us_past_hour, std::uint8_t mode,
                                             std::uint8_t product) {
  std::vector<std::uint8_t> p(1206, 0);
  for (std::size_t b = 0; b < 12; ++b) {
    std::uint8_t* block = p.data() + b * 100;
    block[0] = 0xFF;
    block[1] = 0xEE;
    const std::uint16_t az = static_cast<std::uint16_t>((start_cdeg + b * step_cdeg) % 36000);
    block[2] = static_cast<std::uint8_t>(az & 0xFF);
    block[3] = static_cast<std::uint8_t>(az >> 8);
    for (std::size_t j = 0; j < 32; ++j) {
      block[4 + 3 * j] = static_cast<std::uint8_t>(distance_units & 0xFF);
      block[5 + 3 * j] = static_cast<std::uint8_t>(distance_units >> 8);
      block[6 + 3 * j] = refl;
    }
  }
  for (int i = 0; i < 4; ++i) p[1200 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(us_past_hour >> (8 * i));
  p[1204] = mode;
  p[1205] = product;
  return p;
}

/// Sets channel `j` of block `b`.
inline void set_channel(std::vector<std::uint8_t>& p, std::size_t b, std::size_t j, std::uint16_t distance_units,
                        std::uint8_t refl) {
  std::uint8_t* c = p.data() + b * 100 + 4 + 3 * j;
  c[0] = static_cast<std::uint8_t>(distance_units & 0xFF);
  c[1] = static_cast<std::uint8_t>(distance_units >> 8);
  c[2] = refl;
}

/// Sets the azimuth of block `b`.
inline void set_azimuth(std::vector<std::uint8_t>& p, std::size_t b, std::uint16_t cdeg) {
  p[b * 100 + 2] = static_cast<std::uint8_t>(cdeg & 0xFF);
  p[b * 100 + 3] = static_cast<std::uint8_t>(cdeg >> 8);
}

}  // namespace cooptraj::lidar::testing
