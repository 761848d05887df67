#pragma once
// World model, internal: the spatial index. A uniform grid over the road
// lanelets answers "which lanelets may hold this point"; per-lanelet band
// tables answer point-in-polygon, boundary distance and centerline projection
// without scanning every edge / segment. Built once, immutable, map frame [m].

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

}  // namespace cooptraj::worldmodel::detail
