// Region of interest, self-vehicle and non-finite point removal.

#include "cooptraj/detection/preprocess.hpp"

#include <cmath>

namespace cooptraj::detection {

void filter_roi(const lidar::PointCloud& cloud, const RoiConfig& roi, std::vector<std::uint32_t>& kept,
                DetectionCounters& counters) {
  kept.clear();
  kept.reserve(cloud.points.size());
  const double min_r2 = roi.min_range_m * roi.min_range_m;
  const double max_r2 = roi.max_range_m * roi.max_range_m;
  counters.points_in += cloud.points.size();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) {
      ++counters.points_non_finite;
      continue;
    }
    const double r2 = static_cast<double>(p.x_m) * p.x_m + static_cast<double>(p.y_m) * p.y_m;
    if (r2 <= min_r2 || r2 > max_r2 || p.z_m < roi.min_z_m || p.z_m > roi.max_z_m) {
      ++counters.points_outside_roi;
      continue;
    }
    if (roi.remove_self_vehicle && p.x_m >= roi.self_min_x_m && p.x_m <= roi.self_max_x_m &&
        p.y_m >= roi.self_min_y_m && p.y_m <= roi.self_max_y_m && p.z_m >= roi.self_min_z_m &&
        p.z_m <= roi.self_max_z_m) {
      ++counters.points_self_vehicle;
      continue;
    }
    kept.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace cooptraj::detection
