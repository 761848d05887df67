#include "cooptraj/hdmap/dynamic_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj::hdmap {

DynamicFilterCounts remove_points_in_boxes(std::vector<MapPoint>& points, std::span<const DetectedBox> boxes,
                                           const DynamicFilterConfig& config) {
  std::vector<OrientedBox3D> grown;
  grown.reserve(boxes.size());
  for (const DetectedBox& b : boxes) {
    OrientedBox3D o = to_oriented_box(b);
    o.bev.length += 2 * config.box_margin_m;
    o.bev.width += 2 * config.box_margin_m;
    // Bottom lowered by below_bottom_m, top raised by the margin.
    o.cz += 0.5 * (config.box_margin_m - config.below_bottom_m);
    o.height += config.box_margin_m + config.below_bottom_m;
    grown.push_back(o);
  }
  DynamicFilterCounts counts;
  const auto inside_any = [&](const MapPoint& p) {
    const Eigen::Vector3d q(p.x, p.y, p.z);
    return std::any_of(grown.begin(), grown.end(), [&](const OrientedBox3D& o) { return contains(o, q); });
  };
  const auto end = std::remove_if(points.begin(), points.end(), inside_any);
  counts.in_detected_box = static_cast<std::uint64_t>(points.end() - end);
  points.erase(end, points.end());
  counts.kept = points.size();
  return counts;
}

RangeImage::RangeImage(std::span<const MapPoint> points, const RangeImageConfig& config) : config_(config) {
  columns_ = static_cast<int>(std::ceil(360.0 / config.azimuth_resolution_deg));
  rows_ = static_cast<int>(std::ceil(60.0 / config.elevation_resolution_deg));  // -30 to +30 deg
  range_.assign(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_), std::numeric_limits<float>::infinity());
  for (const MapPoint& p : points) {
    const auto at = pixel(p.x, p.y, p.z);
    if (!at) continue;
    const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    range_[*at] = std::min(range_[*at], r);
  }
}

std::optional<std::size_t> RangeImage::pixel(float x, float y, float z) const noexcept {
  const double planar = std::hypot(double(x), double(y));
  if (!(planar > 1e-3)) return std::nullopt;
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double azimuth = std::atan2(double(y), double(x)) * kDeg + 180.0;  // [0, 360]
  const double elevation = std::atan2(double(z), planar) * kDeg;
  const int c = std::min(columns_ - 1, static_cast<int>(azimuth / config_.azimuth_resolution_deg));
  const int r = static_cast<int>(std::floor((elevation - min_elevation_deg_) / config_.elevation_resolution_deg));
  if (c < 0 || r < 0 || r >= rows_) return std::nullopt;
  return static_cast<std::size_t>(r) * static_cast<std::size_t>(columns_) + static_cast<std::size_t>(c);
}

FreeSpace RangeImage::classify(float x, float y, float z) const noexcept {
  const auto at = pixel(x, y, z);
  if (!at) return FreeSpace::kUnknown;
  const float measured = range_[*at];
  if (!std::isfinite(measured)) return FreeSpace::kUnknown;
  const double r = std::sqrt(double(x) * x + double(y) * y + double(z) * z);
  if (std::abs(measured - r) <= config_.hit_tolerance_m) return FreeSpace::kHit;
  if (measured > r + config_.margin_m + config_.margin_fraction * r) return FreeSpace::kSeenThrough;
  return FreeSpace::kUnknown;  // occluded by something nearer, or too close to call
}

}  // namespace cooptraj::hdmap
