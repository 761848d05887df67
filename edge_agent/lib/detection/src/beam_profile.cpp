// Returns of one rotation by elevation (see beam_profile.hpp).

#include "cooptraj/detection/beam_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cooptraj::detection {
namespace {

constexpr std::size_t kStride = 7;

std::size_t bin_of(double tan_el) {
  const double b = std::floor((tan_el + BeamProfile::kMaxTan) / BeamProfile::kBinTan);
  return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(BeamProfile::kBins - 1)));
}

}  // namespace

void BeamProfile::build(const lidar::PointCloud& cloud) {
  returns_.fill(0.0);
  for (std::size_t i = 0; i < cloud.points.size(); i += kStride) {
    const auto& p = cloud.points[i];
    const double r2 = static_cast<double>(p.x_m) * p.x_m + static_cast<double>(p.y_m) * p.y_m;
    if (!(r2 >= 1.0) || !std::isfinite(p.z_m)) continue;
    returns_[bin_of(p.z_m / std::sqrt(r2))] += static_cast<double>(kStride);
  }
}

double BeamProfile::solid_returns(double azimuth_rad, double tan_lo, double tan_hi) const {
  if (!(azimuth_rad > 0) || !(tan_hi >= tan_lo)) return 0;
  double band = 0;
  for (std::size_t b = bin_of(tan_lo), last = bin_of(tan_hi); b <= last; ++b) band += returns_[b];
  return band * std::min(azimuth_rad, 2.0 * std::numbers::pi) / (2.0 * std::numbers::pi);
}

}  // namespace cooptraj::detection
