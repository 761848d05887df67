// Built-in Velodyne calibration tables (published values) and model helpers.
// Kept free of yaml-cpp so that the fuzzer can compile it directly.

#include <algorithm>
#include <array>
#include <cctype>
#include <numbers>
#include <string>

#include "cooptraj/lidar/calibration.hpp"

namespace cooptraj::lidar {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// VLP-16 user manual, table 9-1: elevation [deg] by laser id.
constexpr std::array<double, 16> kVlp16Elevation = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

// HDL-32E user manual, laser firing order: elevation [deg] by laser id.
constexpr std::array<double, 32> kHdl32eElevation = {
    -30.67, -9.33, -29.33, -8.00, -28.00, -6.67, -26.67, -5.33, -25.33, -4.00, -24.00,
    -2.67,  -22.67, -1.33, -21.33, 0.00,  -20.00, 1.33,  -18.67, 2.67,  -17.33, 4.00,
    -16.00, 5.33,  -14.67, 6.67,  -13.33, 8.00,  -12.00, 9.33,  -10.67, 10.67};

// VLP-32C user manual, table 9-2: elevation and azimuth offset [deg] by channel.
constexpr std::array<double, 32> kVlp32cElevation = {
    -25,    -1,     -1.667, -15.639, -11.31, 0,      -0.667, -8.843, -7.254, 0.333, -0.333,
    -6.148, -5.333, 1.333,  0.667,   -4,     -4.667, 1.667,  1,      -3.667, -3.333, 3.333,
    2.333,  -2.667, -3,     7,       4.667,  -2.333, -2,     15,     10.333, -1.333};
constexpr std::array<double, 32> kVlp32cAzimuthOffset = {
    1.4, -4.2, 1.4, -1.4, 1.4, -1.4, 4.2, -1.4, 1.4, -4.2, 1.4, -1.4, 4.2, -1.4, 4.2, -1.4,
    1.4, -4.2, 1.4, -4.2, 4.2, -1.4, 1.4, -1.4, 1.4, -1.4, 1.4, -4.2, 4.2, -1.4, 1.4, -1.4};

}  // namespace

const char* to_string(VelodyneModel model) noexcept {
  switch (model) {
    case VelodyneModel::kVlp16: return "vlp16";
    case VelodyneModel::kVlp32c: return "vlp32c";
    case VelodyneModel::kHdl32e: return "hdl32e";
  }
  return "unknown";
}

std::optional<VelodyneModel> parse_model(std::string_view name) noexcept {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  lower.erase(std::remove(lower.begin(), lower.end(), '-'), lower.end());
  if (lower == "vlp16") return VelodyneModel::kVlp16;
  if (lower == "vlp32c" || lower == "vlp32") return VelodyneModel::kVlp32c;
  if (lower == "hdl32e" || lower == "hdl32") return VelodyneModel::kHdl32e;
  return std::nullopt;
}

std::uint8_t product_id(VelodyneModel model) noexcept {
  switch (model) {
    case VelodyneModel::kVlp16: return 0x22;
    case VelodyneModel::kVlp32c: return 0x28;
    case VelodyneModel::kHdl32e: return 0x21;
  }
  return 0;
}

std::size_t laser_count(VelodyneModel model) noexcept { return model == VelodyneModel::kVlp16 ? 16 : 32; }

void Calibration::finalize() {
  std::sort(lasers.begin(), lasers.end(),
            [](const LaserCorrection& a, const LaserCorrection& b) { return a.laser_id < b.laser_id; });
  std::vector<std::size_t> order(lasers.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) {
    return lasers[a].vert_correction_rad < lasers[b].vert_correction_rad;
  });
  for (std::size_t r = 0; r < order.size(); ++r) lasers[order[r]].ring = static_cast<int>(r);
}

Calibration default_calibration(VelodyneModel model) {
  Calibration cal;
  auto add = [&cal](int id, double elevation_deg, double rot_correction_deg) {
    LaserCorrection c;
    c.laser_id = id;
    c.vert_correction_rad = elevation_deg * kDegToRad;
    c.rot_correction_rad = rot_correction_deg * kDegToRad;
    cal.lasers.push_back(c);
  };
  switch (model) {
    case VelodyneModel::kVlp16:
      cal.distance_resolution_m = 0.002;
      for (int i = 0; i < 16; ++i) add(i, kVlp16Elevation[static_cast<std::size_t>(i)], 0.0);
      break;
    case VelodyneModel::kHdl32e:
      cal.distance_resolution_m = 0.002;
      for (int i = 0; i < 32; ++i) add(i, kHdl32eElevation[static_cast<std::size_t>(i)], 0.0);
      break;
    case VelodyneModel::kVlp32c:
      cal.distance_resolution_m = 0.004;
      // The manual's azimuth offset is added to the azimuth; rot_correction is subtracted.
      for (int i = 0; i < 32; ++i) {
        add(i, kVlp32cElevation[static_cast<std::size_t>(i)], -kVlp32cAzimuthOffset[static_cast<std::size_t>(i)]);
      }
      break;
  }
  cal.finalize();
  return cal;
}

}  // namespace cooptraj::lidar
