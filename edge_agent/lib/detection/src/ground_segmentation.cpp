// Polar-grid ground segmentation with a per-sector outward walk.

#include "cooptraj/detection/ground_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "fast_math.hpp"

namespace cooptraj::detection {

GroundSegmenter::GroundSegmenter(const GroundConfig& config, double max_range_m)
    : config_(config), max_range_m_(max_range_m) {
  config::throw_if_problems("ground segmentation", problems(config_));
  if (!(max_range_m_ > 0)) throw ConfigError("ground segmentation: max_range_m must be > 0");
  bins_ = static_cast<std::size_t>(std::ceil(max_range_m_ / config_.bin_length_m)) + 1;
  tan_slope_ = std::tan(config_.max_slope_rad);
  inv_bin_ = static_cast<float>(1.0 / config_.bin_length_m);
  sectors_per_rad_ = static_cast<float>(static_cast<double>(config_.sector_count) / (2.0 * std::numbers::pi));
  const std::size_t cells = bins_ * config_.sector_count;
  cell_min_z_.assign(cells, std::numeric_limits<float>::infinity());
  cell_max_z_.assign(cells, -std::numeric_limits<float>::infinity());
  cell_ground_z_.assign(cells, static_cast<float>(-config_.sensor_height_m));
}

std::int32_t GroundSegmenter::cell_of(float x, float y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return 0;  // never from the detector (ROI drops them); no UB
  const float r = std::sqrt(x * x + y * y);
  auto bin = static_cast<std::size_t>(r * inv_bin_);
  if (bin >= bins_) bin = bins_ - 1;
  const float az = detail::fast_atan2(y, x) + std::numbers::pi_v<float>;  // [0, 2 pi]
  auto sector = static_cast<std::size_t>(az * sectors_per_rad_);
  if (sector >= config_.sector_count) sector = config_.sector_count - 1;
  return static_cast<std::int32_t>(sector * bins_ + bin);
}

double GroundSegmenter::ground_z_at(double x_m, double y_m) const {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || std::hypot(x_m, y_m) > max_range_m_) {
    return -config_.sensor_height_m;
  }
  return cell_ground_z_[static_cast<std::size_t>(cell_of(static_cast<float>(x_m), static_cast<float>(y_m)))];
}

void GroundSegmenter::segment(const lidar::PointCloud& cloud, std::span<const std::uint32_t> candidates,
                              std::vector<std::uint32_t>& obstacles, std::vector<std::uint32_t>* ground,
                              DetectionCounters& counters) {
  obstacles.clear();
  if (ground != nullptr) ground->clear();
  std::fill(cell_min_z_.begin(), cell_min_z_.end(), std::numeric_limits<float>::infinity());
  std::fill(cell_max_z_.begin(), cell_max_z_.end(), -std::numeric_limits<float>::infinity());
  point_cell_.resize(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto& p = cloud.points[candidates[k]];
    const std::int32_t c = cell_of(p.x_m, p.y_m);
    point_cell_[k] = c;
    auto& lo = cell_min_z_[static_cast<std::size_t>(c)];
    auto& hi = cell_max_z_[static_cast<std::size_t>(c)];
    lo = std::min(lo, p.z_m);
    hi = std::max(hi, p.z_m);
  }

  // Walk every sector outward, tracking the ground height and slope.
  const double bin = config_.bin_length_m;
  for (std::size_t s = 0; s < config_.sector_count; ++s) {
    double h_prev = -config_.sensor_height_m;
    double r_prev = 0.0;
    double slope = 0.0;
    for (std::size_t b = 0; b < bins_; ++b) {
      const std::size_t c = s * bins_ + b;
      const double r = (static_cast<double>(b) + 0.5) * bin;
      const double dr = r - r_prev;
      const double predicted = h_prev + slope * dr;
      cell_ground_z_[c] = static_cast<float>(predicted);
      const float lo = cell_min_z_[c];
      if (!std::isfinite(lo)) continue;
      const double dz = lo - predicted;
      // The slope allowance runs over at most two bins: after a gap (occlusion)
      // the prediction follows the tracked slope, the tolerance does not widen.
      const double tolerance = config_.max_step_m + tan_slope_ * std::min(dr, 2.0 * bin);
      const bool rising_object =
          dz > 0.5 * config_.max_step_m && (cell_max_z_[c] - lo) > config_.obstacle_spread_m;
      const bool outlier_below = dz < -(2.0 * tolerance + 0.3);  // multipath / noise under the road
      if (dz <= tolerance && !rising_object && !outlier_below) {
        const double step_slope = std::clamp((lo - h_prev) / dr, -tan_slope_, tan_slope_);
        slope = 0.5 * slope + 0.5 * step_slope;
        h_prev = lo;
        r_prev = r;
        cell_ground_z_[c] = lo;
      }
    }
  }

  obstacles.reserve(candidates.size());
  const double thr = config_.ground_threshold_m;
  const double top = config_.max_obstacle_height_m;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto idx = candidates[k];
    const double above = cloud.points[idx].z_m - cell_ground_z_[static_cast<std::size_t>(point_cell_[k])];
    if (above <= thr) {
      ++counters.points_ground;
      if (ground != nullptr) ground->push_back(idx);
    } else if (above > top) {
      ++counters.points_above_objects;
    } else {
      ++counters.points_obstacle;
      obstacles.push_back(idx);
    }
  }
}

}  // namespace cooptraj::detection
