#include "cooptraj/detection/side_by_side.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/detection/box_fitting.hpp"

namespace cooptraj::detection {

namespace {

/// Returns and top within [lo, hi) of the samples (sorted by u).
struct Window {
  std::size_t count = 0;
  double top = -std::numeric_limits<double>::infinity();
};

template <typename Samples>
Window window(const Samples& samples, double lo, double hi) {
  Window w;
  auto it = std::lower_bound(samples.begin(), samples.end(), lo, [](const auto& s, double v) { return s.u < v; });
  for (; it != samples.end() && it->u < hi; ++it) {
    ++w.count;
    w.top = std::max(w.top, it->h);
  }
  return w;
}

}  // namespace

std::optional<SideBySideCut> SideBySide::cut(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                                             double ground_z_m, const SideBySideConfig& config) {
  if (cluster.size() < 2 * config.min_side_points || config.window_m <= 0) return std::nullopt;
  std::vector<Point2> points;
  points.reserve(cluster.size());
  double top = -std::numeric_limits<double>::infinity();
  for (const auto i : cluster) {
    const auto& p = cloud.points[i];
    points.push_back({p.x_m, p.y_m});
    top = std::max(top, static_cast<double>(p.z_m) - ground_z_m);
  }
  if (top < config.min_height_m || top > config.max_height_m) return std::nullopt;
  const std::optional<Rectangle> rect = min_area_rectangle(convex_hull(drop_interior_points(points)));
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
  const double lo = samples_.front().u;
  const double hi = samples_.back().u;
  const double half = config.window_m / 2;
  const double step = config.window_m / 4;

  // Each side's fullest window and top, for a cut at u.
  auto side = [&](double from, double to) {
    Window best;
    for (double a = from; a + config.window_m <= to + 1e-9; a += step) {
      best.count = std::max(best.count, window(samples_, a, a + config.window_m).count);
    }
    best.top = window(samples_, from, to + 1e-9).top;
    return best;
  };

  std::optional<SideBySideCut> best;
  std::size_t best_count = std::numeric_limits<std::size_t>::max();
  for (double u = lo + config.min_side_m; u <= hi - config.min_side_m + 1e-9; u += step) {
    const Window valley = window(samples_, u - half, u + half);
    if (valley.count >= best_count) continue;
    const Window left = side(lo, u - half);
    const Window right = side(u + half, hi);
    const auto side_points = [&](double from, double to) { return window(samples_, from, to).count; };
    if (left.top < config.min_height_m || right.top < config.min_height_m) continue;
    if (std::min(left.count, right.count) < config.min_window_points) continue;
    if (static_cast<double>(valley.count) > config.valley_ratio * static_cast<double>(std::min(left.count, right.count))) {
      continue;
    }
    if (valley.top > std::min(left.top, right.top) - head_drop) continue;
    if (side_points(lo, u) < config.min_side_points || side_points(u, hi + 1) < config.min_side_points) continue;
    best_count = valley.count;
    best = SideBySideCut{heading, u};
  }
  return best;
}

}  // namespace cooptraj::detection
