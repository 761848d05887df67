// World model: building the spatial index (band tables per lanelet, grid over the road lanelets).

#include "spatial_index.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace cooptraj::worldmodel::detail {

namespace {

/// Bands of a lanelet: items whose [lo, hi] along the axis reach each band.
void fill_bands(double origin, double width, std::size_t bands, const std::vector<std::pair<double, double>>& ranges,
                std::vector<std::uint32_t>& begin, std::vector<std::uint32_t>& items) {
  std::vector<std::vector<std::uint32_t>> lists(bands);
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const auto b0 = static_cast<std::int64_t>(std::floor((ranges[k].first - origin) / width));
    const auto b1 = static_cast<std::int64_t>(std::floor((ranges[k].second - origin) / width));
    for (std::int64_t b = std::max<std::int64_t>(0, b0); b <= std::min<std::int64_t>(static_cast<std::int64_t>(bands) - 1, b1); ++b) {
      lists[static_cast<std::size_t>(b)].push_back(static_cast<std::uint32_t>(k));
    }
  }
  begin.assign(bands + 1, 0);
  items.clear();
  for (std::size_t b = 0; b < bands; ++b) {
    items.insert(items.end(), lists[b].begin(), lists[b].end());
    begin[b + 1] = static_cast<std::uint32_t>(items.size());
  }
}

}  // namespace

SpatialIndex::SpatialIndex(std::span<const LaneletGeometry> geometry, std::span<const std::uint32_t> road,
                           const WorldModelConfig& config) {
  bands_.reserve(geometry.size());
  for (const LaneletGeometry& g : geometry) bands_.push_back(build_bands(g, config.on_road_margin_m));
  build_grid(geometry, road, config);
}

SpatialIndex::Bands SpatialIndex::build_bands(const LaneletGeometry& g, double margin) {
  Bands tables;
  const Vec2 extent = g.max - g.min;
  // Edge bands along y, ~1 m high.
  const double height = std::max(extent.y(), 1e-6);
  const auto edge_bands = static_cast<std::size_t>(std::clamp(std::ceil(height), 1.0, 1024.0));
  tables.edge_band_origin = g.min.y() - margin - 1e-9;
  tables.edge_band_width = (height + 2 * margin + 2e-9) / static_cast<double>(edge_bands);
  const std::size_t n = g.polygon.size();
  std::vector<std::pair<double, double>> ranges;
  for (std::size_t i = 0; i < n; ++i) {  // edge i runs from vertex i-1 to vertex i
    const double a = g.polygon[i == 0 ? n - 1 : i - 1].y(), b = g.polygon[i].y();
    ranges.emplace_back(std::min(a, b) - margin, std::max(a, b) + margin);
  }
  fill_bands(tables.edge_band_origin, tables.edge_band_width, edge_bands, ranges, tables.edge_begin, tables.edges);
  // Centre-segment bands across the longer axis, ~2 m wide.
  tables.axis = extent.x() >= extent.y() ? 0 : 1;
  const double length = std::max(extent[tables.axis], 1e-6);
  const auto bands = static_cast<std::size_t>(std::clamp(std::ceil(length / 2.0), 1.0, 1024.0));
  tables.band_origin = g.min[tables.axis] - margin - 1e-9;
  tables.band_width = (length + 2 * margin + 2e-9) / static_cast<double>(bands);
  double reach = 0;
  for (const Vec2& p : g.polygon) {
    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < g.centre.size(); ++k) d2 = std::min(d2, segment_distance_sq(g.centre[k], g.centre[k + 1], p.x(), p.y()));
    reach = std::max(reach, std::sqrt(d2));
  }
  tables.reach_m = reach + margin + 1.0;
  ranges.clear();
  for (std::size_t k = 0; k + 1 < g.centre.size(); ++k) {
    const double a = g.centre[k][tables.axis], b = g.centre[k + 1][tables.axis];
    ranges.emplace_back(std::min(a, b) - tables.reach_m, std::max(a, b) + tables.reach_m);
  }
  fill_bands(tables.band_origin, tables.band_width, bands, ranges, tables.segment_begin, tables.segments);
  return tables;
}

void SpatialIndex::build_grid(std::span<const LaneletGeometry> geometry, std::span<const std::uint32_t> road,
                              const WorldModelConfig& config) {
  Grid& grid = grid_;
  const double margin = config.on_road_margin_m;
  if (road.empty()) {
    grid.begin.assign(1, 0);
    return;
  }
  Vec2 lo = geometry[road.front()].min, hi = geometry[road.front()].max;
  for (const std::uint32_t i : road) {
    lo = lo.cwiseMin(geometry[i].min);
    hi = hi.cwiseMax(geometry[i].max);
  }
  lo.array() -= margin + 1e-6;
  hi.array() += margin + 1e-6;
  const double area = (hi.x() - lo.x()) * (hi.y() - lo.y());
  double cell = std::max(config.grid_cell_m, std::sqrt(area / static_cast<double>(std::max<std::size_t>(1, config.max_grid_cells))));
  grid.x0 = lo.x();
  grid.y0 = lo.y();
  grid.cell = cell;
  grid.nx = static_cast<std::int64_t>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  grid.ny = static_cast<std::int64_t>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  const double reach = cell * std::numbers::sqrt2 / 2 + margin;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (cell, lanelet)
  for (const std::uint32_t i : road) {
    const LaneletGeometry& g = geometry[i];
    const auto ix0 = static_cast<std::int64_t>(std::floor((g.min.x() - margin - grid.x0) / cell));
    const auto ix1 = static_cast<std::int64_t>(std::floor((g.max.x() + margin - grid.x0) / cell));
    const auto iy0 = static_cast<std::int64_t>(std::floor((g.min.y() - margin - grid.y0) / cell));
    const auto iy1 = static_cast<std::int64_t>(std::floor((g.max.y() + margin - grid.y0) / cell));
    for (std::int64_t iy = std::max<std::int64_t>(0, iy0); iy <= std::min(grid.ny - 1, iy1); ++iy) {
      for (std::int64_t ix = std::max<std::int64_t>(0, ix0); ix <= std::min(grid.nx - 1, ix1); ++ix) {
        const double cx = grid.x0 + (static_cast<double>(ix) + 0.5) * cell;
        const double cy = grid.y0 + (static_cast<double>(iy) + 0.5) * cell;
        // Conservative: any point of the cell may be inside or within the margin.
        if (point_in_polygon(g.polygon, cx, cy) || polygon_distance(g.polygon, cx, cy) <= reach) {
          pairs.emplace_back(static_cast<std::uint32_t>(iy * grid.nx + ix), i);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  const auto cells = static_cast<std::size_t>(grid.nx * grid.ny);
  grid.begin.assign(cells + 1, 0);
  grid.items.reserve(pairs.size());
  for (const auto& [c, l] : pairs) {
    ++grid.begin[c + 1];
    grid.items.push_back(l);
  }
  for (std::size_t c = 0; c < cells; ++c) grid.begin[c + 1] += grid.begin[c];
}

}  // namespace cooptraj::worldmodel::detail
