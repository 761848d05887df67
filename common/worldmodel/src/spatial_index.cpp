// World model: building the spatial index (band tables per lanelet, grid over the road lanelets).

#include "spatial_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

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

/// Per grid row, ranges [first, last] of cell columns.
using RowCells = std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>>;

/// The cells of rows iy0..iy1 and columns ix0..ix1 (cell (ix, iy) centred at x0 + (ix + 0.5) * cell,
/// y0 + (iy + 0.5) * cell) whose centre is inside `poly` (crossing number along +x, as
/// point_in_polygon) or within `reach` of its boundary, possibly with some more near the boundary.
/// Found from the edges alone: an edge's cells in a row are its x range within `reach` of the
/// row's centre line, widened by `reach`; the inside ones lie between pairs of the row's crossings.
RowCells cells_near_polygon(const std::vector<Vec2>& poly, double x0, double y0, double cell, std::int64_t ix0,
                            std::int64_t ix1, std::int64_t iy0, std::int64_t iy1, double reach) {
  const auto row_count = static_cast<std::size_t>(iy1 - iy0 + 1);
  RowCells rows(row_count);
  std::vector<std::vector<double>> crossings(row_count);
  const double wide = reach * (1 + 1e-9) + 1e-9;  // rounding must not lose a cell on the limit
  const auto centre_y = [&](std::int64_t iy) { return y0 + (static_cast<double>(iy) + 0.5) * cell; };
  // The cells (along x from x0 or along y from y0) whose centre lies in [lo, hi], clamped to [first, last].
  const auto index_range = [&](double lo, double hi, double origin, std::int64_t first, std::int64_t last) {
    const double a = std::ceil((lo - origin) / cell - 0.5), b = std::floor((hi - origin) / cell - 0.5);
    const auto f = static_cast<double>(first), l = static_cast<double>(last);
    return std::pair{static_cast<std::int64_t>(std::clamp(a, f, l + 1)), static_cast<std::int64_t>(std::clamp(b, f - 1, l))};
  };
  const auto add_cells = [&](std::int64_t iy, double lo, double hi) {
    const auto [first, last] = index_range(lo, hi, x0, ix0, ix1);
    if (first <= last) rows[static_cast<std::size_t>(iy - iy0)].emplace_back(first, last);
  };
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {  // the edge from vertex j = i - 1 to vertex i
    const Vec2& a = poly[i == 0 ? n - 1 : i - 1];
    const Vec2& b = poly[i];
    const double y_lo = std::min(a.y(), b.y()), y_hi = std::max(a.y(), b.y());
    const auto [r0, r1] = index_range(y_lo - wide, y_hi + wide, y0, iy0, iy1);
    for (std::int64_t iy = r0; iy <= r1; ++iy) {
      const double cy = centre_y(iy);
      double xa = std::min(a.x(), b.x()), xb = std::max(a.x(), b.x());
      if (a.y() != b.y()) {
        // The part of the edge within `wide` of the centre line, and where the line crosses it.
        const double t1 = std::clamp((cy - wide - a.y()) / (b.y() - a.y()), 0.0, 1.0);
        const double t2 = std::clamp((cy + wide - a.y()) / (b.y() - a.y()), 0.0, 1.0);
        const double x1 = a.x() + t1 * (b.x() - a.x()), x2 = a.x() + t2 * (b.x() - a.x());
        xa = std::min(x1, x2);
        xb = std::max(x1, x2);
        if ((b.y() > cy) != (a.y() > cy)) {
          crossings[static_cast<std::size_t>(iy - iy0)].push_back(a.x() + (cy - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
        }
      }
      add_cells(iy, xa - wide, xb + wide);
    }
  }
  for (std::size_t r = 0; r < row_count; ++r) {
    // A centre is inside when an odd number of crossings lie to its right: between the 1st and 2nd,
    // the 3rd and 4th, ... (a closed polygon's count is even).
    std::vector<double>& c = crossings[r];
    std::sort(c.begin(), c.end());
    for (std::size_t k = 0; k + 1 < c.size(); k += 2) add_cells(iy0 + static_cast<std::int64_t>(r), c[k], c[k + 1]);
  }
  return rows;
}

/// How far the vertices of the polygon lie from the centre line at most [m]:
/// exact for any lanelet of sensible shape, never less than the truth (the
/// bands only need a reach that is not too short).
/// The centre line's segments are taken in chunks of kChunk with their
/// bounding boxes. Each vertex is measured against the chunks around the one
/// nearest the previous vertex (polygon neighbours lie near each other, and
/// the left bound runs forward, the reversed right bound back). On a lanelet
/// of at most kWholeChunks chunks it is then measured against every other
/// chunk whose box lies nearer than the nearest segment found so far. A longer
/// lanelet keeps the nearest of the chunks around: an upper bound, exact
/// unless its borders fold back over the centre line (a fuzzed width
/// polynomial). Testing every vertex against every segment took minutes for a
/// lanelet of 20,000 border points.
double centre_reach(const LaneletGeometry& g) {
  constexpr std::size_t kChunk = 32;        // segments per chunk
  constexpr std::size_t kAround = 2;        // chunks on each side of the previous vertex's
  constexpr std::size_t kWholeChunks = 64;  // lanelets of up to this many chunks are searched whole
  struct Chunk {
    Vec2 lo, hi;
    std::size_t first, last;  // segments first .. last-1 (vertices first .. last)
  };
  std::vector<Chunk> chunks;
  for (std::size_t k = 0; k + 1 < g.centre.size(); k += kChunk) {
    Chunk c{g.centre[k], g.centre[k], k, std::min(k + kChunk, g.centre.size() - 1)};
    for (std::size_t j = k; j <= c.last; ++j) {
      c.lo = c.lo.cwiseMin(g.centre[j]);
      c.hi = c.hi.cwiseMax(g.centre[j]);
    }
    chunks.push_back(c);
  }
  if (chunks.empty()) return 0.0;
  double reach = 0;
  std::size_t hint = 0;
  for (const Vec2& p : g.polygon) {
    const auto nearest_in = [&](const Chunk& c) {
      double d2 = std::numeric_limits<double>::infinity();
      for (std::size_t k = c.first; k < c.last; ++k) {
        d2 = std::min(d2, segment_distance_sq(g.centre[k], g.centre[k + 1], p.x(), p.y()));
      }
      return d2;
    };
    const auto box_d2 = [&](const Chunk& c) {
      const double dx = std::max({0.0, c.lo.x() - p.x(), p.x() - c.hi.x()});
      const double dy = std::max({0.0, c.lo.y() - p.y(), p.y() - c.hi.y()});
      return dx * dx + dy * dy;
    };
    const std::size_t around_lo = hint > kAround ? hint - kAround : 0;
    const std::size_t around_hi = std::min(chunks.size() - 1, hint + kAround);
    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t c = around_lo; c <= around_hi; ++c) {
      const double e = nearest_in(chunks[c]);
      if (e < d2) {
        d2 = e;
        hint = c;
      }
    }
    if (chunks.size() <= kWholeChunks) {
      for (std::size_t c = 0; c < chunks.size(); ++c) {
        if ((c >= around_lo && c <= around_hi) || box_d2(chunks[c]) >= d2) continue;
        const double e = nearest_in(chunks[c]);
        if (e < d2) {
          d2 = e;
          hint = c;
        }
      }
    }
    reach = std::max(reach, std::sqrt(d2));
  }
  return reach;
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
  tables.reach_m = centre_reach(g) + margin + 1.0;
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
    const auto iy0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((g.min.y() - margin - grid.y0) / cell)));
    const auto iy1 = std::min(grid.ny - 1, static_cast<std::int64_t>(std::floor((g.max.y() + margin - grid.y0) / cell)));
    if (g.polygon.empty() || iy1 < iy0) continue;
    // Any point of a cell may be inside or within the margin when its centre is inside the polygon
    // or within `reach` of its boundary. Per row of cells, those centres lie in x ranges found from
    // the edges alone (the edges reaching the row, and where the row's centre line crosses them),
    // so the cost goes with the cells near the lanelet, not with its bounding box (a long diagonal
    // lanelet's box holds up to max_grid_cells cells, each tested against every edge).
    const auto ix0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((g.min.x() - margin - grid.x0) / cell)));
    const auto ix1 = std::min(grid.nx - 1, static_cast<std::int64_t>(std::floor((g.max.x() + margin - grid.x0) / cell)));
    RowCells rows = cells_near_polygon(g.polygon, grid.x0, grid.y0, cell, ix0, ix1, iy0, iy1, reach);
    for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
      auto& ranges = rows[static_cast<std::size_t>(iy - iy0)];
      std::sort(ranges.begin(), ranges.end());
      std::int64_t next = 0;  // the columns before it are taken already
      for (const auto& [first, last] : ranges) {
        for (std::int64_t ix = std::max(first, next); ix <= last; ++ix) {
          pairs.emplace_back(static_cast<std::uint32_t>(iy * grid.nx + ix), i);
        }
        next = std::max(next, last + 1);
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
