#include "cooptraj/detection/side_by_side.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/detection/box_fitting.hpp"

namespace cooptraj::detection {

std::optional<SideBySideCut> SideBySide::cut(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                                             double ground_z_m, const SideBySideConfig& config) {
  if (cluster.size() < 2 * std::max(config.min_side_points, config.min_window_points) || config.window_m <= 0) {
    return std::nullopt;
  }
  // Cheap tests first (most clusters are no pair): the top, and the
  // axis-aligned extent, which lies between a rectangle's long side / sqrt(2)
  // and its diagonal.
  double top = -std::numeric_limits<double>::infinity();
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto i : cluster) {
    const auto& p = cloud.points[i];
    top = std::max(top, static_cast<double>(p.z_m) - ground_z_m);
    x_lo = std::min(x_lo, static_cast<double>(p.x_m)), x_hi = std::max(x_hi, static_cast<double>(p.x_m));
    y_lo = std::min(y_lo, static_cast<double>(p.y_m)), y_hi = std::max(y_hi, static_cast<double>(p.y_m));
  }
  if (top < config.min_height_m || top > config.max_height_m) return std::nullopt;
  const double aligned = std::max(x_hi - x_lo, y_hi - y_lo);
  if (aligned < config.min_length_m / std::numbers::sqrt2 || aligned > std::hypot(config.max_length_m, config.max_depth_m)) {
    return std::nullopt;
  }
  points_.clear();
  for (const auto i : cluster) points_.push_back({cloud.points[i].x_m, cloud.points[i].y_m});
  const std::optional<Rectangle> rect = min_area_rectangle(convex_hull(drop_interior_points(points_)));
  if (!rect) return std::nullopt;
  // The long side's direction: the rectangle's length may be either side.
  const bool along = rect->length >= rect->width;
  const double length = along ? rect->length : rect->width;
  const double depth = along ? rect->width : rect->length;
  if (length < config.min_length_m || length > config.max_length_m || depth > config.max_depth_m) return std::nullopt;
  const double heading = along ? rect->heading : rect->heading + std::numbers::pi / 2;
  const double ch = std::cos(heading);
  const double sh = std::sin(heading);

  samples_.clear();
  for (const auto i : cluster) {
    const auto& p = cloud.points[i];
    samples_.push_back({p.x_m * ch + p.y_m * sh, static_cast<double>(p.z_m) - ground_z_m});
  }
  std::sort(samples_.begin(), samples_.end(), [](const Sample& a, const Sample& b) { return a.u < b.u; });
  // The tops are measured in steps of the beams' spacing at the cluster's
  // range: the median step between the heights of its returns (steps under
  // 3 cm are returns of one beam). A drop of one step is no gap between heads.
  heights_.clear();
  for (const Sample& s : samples_) heights_.push_back(s.h);
  std::sort(heights_.begin(), heights_.end());
  steps_.clear();
  for (std::size_t k = 1; k < heights_.size(); ++k) {
    if (heights_[k] - heights_[k - 1] >= 0.03) steps_.push_back(heights_[k] - heights_[k - 1]);
  }
  double beam_step = 0;
  if (!steps_.empty()) {
    const auto mid = steps_.begin() + static_cast<std::ptrdiff_t>(steps_.size() / 2);
    std::nth_element(steps_.begin(), mid, steps_.end());
    beam_step = *mid;
  }
  const double head_drop = std::max(config.head_drop_m, 1.5 * beam_step);
  // Bins of a quarter window along the long side: a window is 4 bins.
  const double lo = samples_.front().u;
  const double step = config.window_m / 4;
  const std::size_t bins = static_cast<std::size_t>((samples_.back().u - lo) / step) + 1;
  counts_.assign(bins, 0);
  tops_.assign(bins, -std::numeric_limits<double>::infinity());
  for (const Sample& s : samples_) {
    const std::size_t b = std::min(bins - 1, static_cast<std::size_t>((s.u - lo) / step));
    ++counts_[b];
    tops_[b] = std::max(tops_[b], s.h);
  }
  if (bins < 8) return std::nullopt;
  // Returns of the window from bin k (k + 4 <= bins); the fullest window and
  // the top from the left up to k and from the right down to k.
  const std::size_t windows = bins - 3;
  window_.assign(windows, 0);
  for (std::size_t k = 0; k < windows; ++k) window_[k] = counts_[k] + counts_[k + 1] + counts_[k + 2] + counts_[k + 3];
  fullest_left_ = window_;
  for (std::size_t k = 1; k < windows; ++k) fullest_left_[k] = std::max(fullest_left_[k], fullest_left_[k - 1]);
  fullest_right_ = window_;
  for (std::size_t k = windows - 1; k-- > 0;) fullest_right_[k] = std::max(fullest_right_[k], fullest_right_[k + 1]);
  top_left_ = tops_;
  for (std::size_t k = 1; k < bins; ++k) top_left_[k] = std::max(top_left_[k], top_left_[k - 1]);
  top_right_ = tops_;
  for (std::size_t k = bins - 1; k-- > 0;) top_right_[k] = std::max(top_right_[k], top_right_[k + 1]);
  points_left_.assign(bins + 1, 0);
  for (std::size_t k = 0; k < bins; ++k) points_left_[k + 1] = points_left_[k] + counts_[k];

  // A cut at bin boundary j: its window is bins j-2 .. j+1, the left side
  // bins 0 .. j-3, the right side bins j+2 .. bins-1; each side is at least
  // min_side_m wide.
  const auto first = static_cast<std::size_t>(std::ceil(config.min_side_m / step - 1e-9));
  std::optional<SideBySideCut> best;
  std::size_t best_count = std::numeric_limits<std::size_t>::max();
  for (std::size_t j = std::max<std::size_t>(first, 6); j + first <= bins && j + 2 + 4 <= bins; ++j) {
    const std::size_t valley = window_[j - 2];
    if (valley >= best_count) continue;
    const double valley_top = std::max({tops_[j - 2], tops_[j - 1], tops_[j], tops_[j + 1]});
    const std::size_t left = fullest_left_[j - 6];
    const std::size_t right = fullest_right_[j + 2];
    const double left_top = top_left_[j - 3];
    const double right_top = top_right_[j + 2];
    if (left_top < config.min_height_m || right_top < config.min_height_m) continue;
    if (std::min(left, right) < config.min_window_points) continue;
    if (static_cast<double>(valley) > config.valley_ratio * static_cast<double>(std::min(left, right))) continue;
    if (valley_top > std::min(left_top, right_top) - head_drop) continue;
    if (points_left_[j] < config.min_side_points || points_left_[bins] - points_left_[j] < config.min_side_points) {
      continue;
    }
    best_count = valley;
    best = SideBySideCut{heading, lo + static_cast<double>(j) * step};
  }
  return best;
}

}  // namespace cooptraj::detection
