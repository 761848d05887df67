#pragma once
// World model, internal: planar geometry of lanelets (bounds, centerlines,
// polygons) and the plain point / segment / polygon arithmetic the spatial
// index, the queries and Frenet share. Map frame [m]. The arithmetic is inline
// here so that each part compiles it into its loops, as when all was one file.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/worldmodel/lanelet_map.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::worldmodel::detail {

using Vec2 = Eigen::Vector2d;

/// Centerline (with its arc lengths), polygon and bounding box of a lanelet;
/// `road` is left false (the world model decides it from the subtype).
LaneletGeometry lanelet_geometry(const LaneletMap& map, const Lanelet& lanelet);

inline bool point_in_polygon(const std::vector<Vec2>& poly, double x, double y) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double yi = poly[i].y(), yj = poly[j].y();
    if ((yi > y) != (yj > y)) {
      const double x_cross = poly[j].x() + (y - yj) * (poly[i].x() - poly[j].x()) / (yi - yj);
      if (x < x_cross) inside = !inside;
    }
  }
  return inside;
}

inline double segment_distance_sq(const Vec2& a, const Vec2& b, double x, double y) {
  const double abx = b.x() - a.x(), aby = b.y() - a.y();
  const double apx = x - a.x(), apy = y - a.y();
  const double len2 = abx * abx + aby * aby;
  double t = len2 > 0 ? (apx * abx + apy * aby) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = apx - t * abx, dy = apy - t * aby;
  return dx * dx + dy * dy;
}

inline double polygon_distance(const std::vector<Vec2>& poly, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) best = std::min(best, segment_distance_sq(poly[j], poly[i], x, y));
  return std::sqrt(best);
}

inline double box_distance(const LaneletGeometry& g, double x, double y) {
  const double dx = std::max({g.min.x() - x, 0.0, x - g.max.x()});
  const double dy = std::max({g.min.y() - y, 0.0, y - g.max.y()});
  return std::hypot(dx, dy);
}

/// Projection of a point on a centerline (CARMA trackPos).
struct Projection {
  double s = std::numeric_limits<double>::quiet_NaN();
  double d = std::numeric_limits<double>::quiet_NaN();
  double distance = std::numeric_limits<double>::infinity();
  double heading = std::numeric_limits<double>::quiet_NaN();
};

/// Closest point on the centre segments listed in `subset` (`count` of them),
/// or on every segment when `subset` is null; the first / last segment is
/// extended beyond its end when `extend_start` / `extend_end`.
inline Projection project_range(const LaneletGeometry& g, double x, double y, bool extend_start, bool extend_end,
                                const std::uint32_t* subset, std::size_t count) {
  Projection best;
  double best_d2 = std::numeric_limits<double>::infinity();
  std::size_t best_i = 0;
  double best_t = 0;
  const std::size_t segments = g.centre.size() - 1;
  const std::size_t total = subset != nullptr ? count : segments;
  for (std::size_t k = 0; k < total; ++k) {
    const std::size_t i = subset != nullptr ? subset[k] : k;
    const Vec2& a = g.centre[i];
    const Vec2& b = g.centre[i + 1];
    const double abx = b.x() - a.x(), aby = b.y() - a.y();
    const double len2 = abx * abx + aby * aby;
    if (len2 <= 0) continue;
    const double apx = x - a.x(), apy = y - a.y();
    double t = (apx * abx + apy * aby) / len2;
    if (t < 0 && !(i == 0 && extend_start)) t = 0;
    if (t > 1 && !(i + 1 == segments && extend_end)) t = 1;
    const double dx = apx - t * abx, dy = apy - t * aby;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best_i = i;
      best_t = t;
    }
  }
  if (!std::isfinite(best_d2)) return best;  // degenerate centerline
  const Vec2& a = g.centre[best_i];
  const Vec2 ab = g.centre[best_i + 1] - a;
  const double len = ab.norm();
  const double cross = ab.x() * (y - a.y()) - ab.y() * (x - a.x());
  best.distance = std::sqrt(best_d2);
  best.s = g.centre_s[best_i] + best_t * len;
  best.d = cross > 0 ? -best.distance : best.distance;  // positive to the right
  best.heading = std::atan2(ab.y(), ab.x());
  return best;
}

}  // namespace cooptraj::worldmodel::detail
