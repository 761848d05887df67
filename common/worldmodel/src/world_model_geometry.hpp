#pragma once
// World model, internal: planar geometry of lanelets (bounds, centerlines,
// polygons) and the plain point / segment / polygon arithmetic the spatial
// index, the queries and Frenet share. Map frame [m].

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

bool point_in_polygon(const std::vector<Vec2>& poly, double x, double y);

double segment_distance_sq(const Vec2& a, const Vec2& b, double x, double y);

double polygon_distance(const std::vector<Vec2>& poly, double x, double y);

double box_distance(const LaneletGeometry& g, double x, double y);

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
Projection project_range(const LaneletGeometry& g, double x, double y, bool extend_start, bool extend_end,
                         const std::uint32_t* subset, std::size_t count);

}  // namespace cooptraj::worldmodel::detail
