#pragma once
// World model, internal: the spatial index. A uniform grid over the road
// lanelets answers "which lanelets may hold this point"; per-lanelet band
// tables answer point-in-polygon, boundary distance and centerline projection
// without scanning every edge / segment. Built once, immutable, map frame [m].

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/worldmodel/world_model.hpp"
#include "world_model_geometry.hpp"

namespace cooptraj::worldmodel::detail {

class SpatialIndex {
 public:
  /// Band tables for every lanelet of `geometry` (built with the on-road
  /// margin of `config`) and a grid over the `road` lanelets (indices into
  /// `geometry`), its cell grid_cell_m grown to stay below max_grid_cells.
  SpatialIndex(std::span<const LaneletGeometry> geometry, std::span<const std::uint32_t> road,
               const WorldModelConfig& config);

  /// Road lanelets whose polygon (expanded by the margin) may hold the point,
  /// in index order; empty outside the grid. The point must be finite.
  [[nodiscard]] std::span<const std::uint32_t> candidates(double x, double y) const;

  // `g` below is the geometry of lanelet `index`, as given to the constructor.

  /// Point in polygon (crossing number, ray along +x): only edges spanning the
  /// point's y can cross the ray, and they are all listed in its y band.
  [[nodiscard]] bool inside(const LaneletGeometry& g, std::size_t index, double x, double y) const;
  /// Distance to the polygon's boundary when it is at most the margin the bands
  /// were built with; otherwise some value above that margin.
  [[nodiscard]] double boundary_distance(const LaneletGeometry& g, std::size_t index, double x, double y) const;
  /// Closest centerline point (CARMA trackPos). Looks at the segments of the
  /// point's band (plus the two end segments, whose extensions reach beyond any
  /// band); that answer is exact when it is within the band's reach, since every
  /// closer segment then reaches the band. Otherwise all segments are scanned.
  [[nodiscard]] Projection project(const LaneletGeometry& g, std::size_t index, double x, double y, bool extend_start,
                                   bool extend_end) const;

 private:
  /// Acceleration tables of one lanelet. Polygon edges (expanded by the
  /// on-road margin) are listed per band of y (the point-in-polygon ray runs
  /// along +x, so only the edges of the point's y band can cross it); centre
  /// segments (expanded by `reach_m`) per band across the longer axis of the
  /// box (`axis` 0 = x, 1 = y).
  struct Bands {
    double edge_band_origin = 0;
    double edge_band_width = 1;
    std::vector<std::uint32_t> edge_begin, edges;  ///< CSR per y band
    int axis = 0;
    double band_origin = 0;
    double band_width = 1;
    std::vector<std::uint32_t> segment_begin, segments;  ///< CSR per axis band
    double reach_m = 0;  ///< max distance of a polygon vertex to the centerline + margin [m]
  };
  /// Grid over the road lanelets: cell (ix, iy) covers
  /// [x0 + ix * cell, x0 + (ix + 1) * cell) x [y0 + iy * cell, ...).
  struct Grid {
    double x0 = 0;
    double y0 = 0;
    double cell = 1;
    std::int64_t nx = 0;
    std::int64_t ny = 0;
    std::vector<std::uint32_t> begin;  // nx * ny + 1
    std::vector<std::uint32_t> items;
  };

  static Bands build_bands(const LaneletGeometry& g, double margin);
  static std::int64_t band_of(const Bands& b, double x, double y);
  static std::int64_t edge_band_of(const Bands& b, double y);
  void build_grid(std::span<const LaneletGeometry> geometry, std::span<const std::uint32_t> road,
                  const WorldModelConfig& config);

  std::vector<Bands> bands_;  ///< per lanelet
  Grid grid_;
};

// The lookups, inline: the queries call them for every candidate lanelet.

inline std::span<const std::uint32_t> SpatialIndex::candidates(double x, double y) const {
  const Grid& grid = grid_;
  const double fx = std::floor((x - grid.x0) / grid.cell);
  const double fy = std::floor((y - grid.y0) / grid.cell);
  if (fx < 0 || fy < 0 || fx >= static_cast<double>(grid.nx) || fy >= static_cast<double>(grid.ny)) return {};
  const auto c = static_cast<std::size_t>(static_cast<std::int64_t>(fy) * grid.nx + static_cast<std::int64_t>(fx));
  return std::span<const std::uint32_t>(grid.items).subspan(grid.begin[c], grid.begin[c + 1] - grid.begin[c]);
}

/// Centre-segment band of a point along the lanelet's axis, or -1 outside.
inline std::int64_t SpatialIndex::band_of(const Bands& tables, double x, double y) {
  const double v = tables.axis == 0 ? x : y;
  const double f = std::floor((v - tables.band_origin) / tables.band_width);
  if (f < 0 || f >= static_cast<double>(tables.segment_begin.size() - 1)) return -1;
  return static_cast<std::int64_t>(f);
}

/// Edge band of a y coordinate, or -1 outside.
inline std::int64_t SpatialIndex::edge_band_of(const Bands& tables, double y) {
  const double f = std::floor((y - tables.edge_band_origin) / tables.edge_band_width);
  if (f < 0 || f >= static_cast<double>(tables.edge_begin.size() - 1)) return -1;
  return static_cast<std::int64_t>(f);
}

inline bool SpatialIndex::inside(const LaneletGeometry& g, std::size_t index, double x, double y) const {
  const Bands& tables = bands_[index];
  const std::int64_t b = edge_band_of(tables, y);
  if (b < 0) return false;
  const auto& poly = g.polygon;
  const std::size_t n = poly.size();
  bool inside = false;
  for (std::uint32_t k = tables.edge_begin[b]; k < tables.edge_begin[b + 1]; ++k) {
    const std::size_t i = tables.edges[k];
    const std::size_t j = i == 0 ? n - 1 : i - 1;
    const double yi = poly[i].y(), yj = poly[j].y();
    if ((yi > y) != (yj > y)) {
      const double x_cross = poly[j].x() + (y - yj) * (poly[i].x() - poly[j].x()) / (yi - yj);
      if (x < x_cross) inside = !inside;
    }
  }
  return inside;
}

inline double SpatialIndex::boundary_distance(const LaneletGeometry& g, std::size_t index, double x, double y) const {
  const Bands& tables = bands_[index];
  const std::int64_t b = edge_band_of(tables, y);
  if (b < 0) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  const auto& poly = g.polygon;
  const std::size_t n = poly.size();
  for (std::uint32_t k = tables.edge_begin[b]; k < tables.edge_begin[b + 1]; ++k) {
    const std::size_t i = tables.edges[k];
    const std::size_t j = i == 0 ? n - 1 : i - 1;
    best = std::min(best, segment_distance_sq(poly[j], poly[i], x, y));
  }
  return std::sqrt(best);
}

inline Projection SpatialIndex::project(const LaneletGeometry& g, std::size_t index, double x, double y,
                                        bool extend_start, bool extend_end) const {
  const Bands& tables = bands_[index];
  const std::int64_t b = tables.segment_begin.empty() ? -1 : band_of(tables, x, y);
  if (b >= 0) {
    const std::uint32_t k0 = tables.segment_begin[b], k1 = tables.segment_begin[b + 1];
    Projection p = project_range(g, x, y, extend_start, extend_end, tables.segments.data() + k0, k1 - k0);
    const std::uint32_t ends[2] = {0, static_cast<std::uint32_t>(g.centre.size() - 2)};
    const Projection e = project_range(g, x, y, extend_start, extend_end, ends, 2);
    if (e.distance < p.distance) p = e;
    if (p.distance <= tables.reach_m) return p;
  }
  return project_range(g, x, y, extend_start, extend_end, nullptr, 0);
}

}  // namespace cooptraj::worldmodel::detail
