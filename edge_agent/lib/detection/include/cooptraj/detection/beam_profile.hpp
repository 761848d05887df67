#pragma once
// How many returns a sensor's rotation holds per elevation: what a solid
// object's silhouette would return, to tell a van from a tree.

#include <array>
#include <cstddef>

#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// Returns of one rotation by elevation (bins of the elevation's tangent,
/// z / horizontal range, 0.004 wide: ~0.23 deg; +-0.6: ~+-31 deg).
class BeamProfile {
 public:
  /// Counts the returns of `cloud` beyond 1 m (every 7th: 7 is prime to the
  /// laser counts, so every beam is sampled; the count is scaled back).
  void build(const lidar::PointCloud& cloud);

  /// Returns a solid object would give that spans `azimuth_rad` of the
  /// rotation and the elevations whose tangents lie in [tan_lo, tan_hi]:
  /// the rotation's returns in that band times the share of the turn. Beams
  /// that return nothing elsewhere (the sky) count as none, so the estimate
  /// is from below. 0 before `build` or for an empty cloud.
  [[nodiscard]] double solid_returns(double azimuth_rad, double tan_lo, double tan_hi) const;

  static constexpr double kBinTan = 0.004;
  static constexpr double kMaxTan = 0.6;
  static constexpr std::size_t kBins = 300;  ///< 2 kMaxTan / kBinTan

 private:
  std::array<double, kBins> returns_{};
};

}  // namespace cooptraj::detection
