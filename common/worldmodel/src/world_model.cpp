// World model: geometry, topology, lanes, spatial grid and queries.

#include "cooptraj/worldmodel/world_model.hpp"

#include <algorithm>
#include <numbers>
#include <queue>
#include <unordered_map>

#include "cooptraj/common/angles.hpp"

namespace cooptraj::worldmodel {

namespace {

using Vec2 = Eigen::Vector2d;

std::vector<Vec2> bound_points(const LaneletMap& map, std::size_t line, bool inverted) {
  std::vector<Vec2> out;
  const auto& indices = map.line_strings[line].points;
  out.reserve(indices.size());
  for (const std::size_t i : indices) out.emplace_back(map.points[i].x_m, map.points[i].y_m);
  if (inverted) std::reverse(out.begin(), out.end());
  return out;
}

/// Normalised arc length of each vertex (all 0..1); {0, .., 1} for a degenerate line.
std::vector<double> normalised_params(const std::vector<Vec2>& line) {
  std::vector<double> t(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) t[i] = t[i - 1] + (line[i] - line[i - 1]).norm();
  const double total = t.back();
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = total > 0 ? t[i] / total : static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(1, t.size() - 1));
  }
  t.back() = 1.0;
  return t;
}

Vec2 interpolate(const std::vector<Vec2>& line, const std::vector<double>& t, double at) {
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return line.front();
  if (it == t.end()) return line.back();
  const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
  const double span = t[i + 1] - t[i];
  const double f = span > 0 ? (at - t[i]) / span : 0.0;
  return line[i] + f * (line[i + 1] - line[i]);
}

std::vector<Vec2> midline(const std::vector<Vec2>& left, const std::vector<Vec2>& right) {
  const std::vector<double> tl = normalised_params(left);
  const std::vector<double> tr = normalised_params(right);
  std::vector<double> t;
  t.reserve(tl.size() + tr.size());
  std::merge(tl.begin(), tl.end(), tr.begin(), tr.end(), std::back_inserter(t));
  std::vector<Vec2> out;
  double last = -1;
  for (const double at : t) {
    if (at - last < 1e-9) continue;
    last = at;
    out.push_back(0.5 * (interpolate(left, tl, at) + interpolate(right, tr, at)));
  }
  return out;
}

bool point_in_polygon(const std::vector<Vec2>& poly, double x, double y) {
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

double segment_distance_sq(const Vec2& a, const Vec2& b, double x, double y) {
  const double abx = b.x() - a.x(), aby = b.y() - a.y();
  const double apx = x - a.x(), apy = y - a.y();
  const double len2 = abx * abx + aby * aby;
  double t = len2 > 0 ? (apx * abx + apy * aby) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = apx - t * abx, dy = apy - t * aby;
  return dx * dx + dy * dy;
}

double polygon_distance(const std::vector<Vec2>& poly, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) best = std::min(best, segment_distance_sq(poly[j], poly[i], x, y));
  return std::sqrt(best);
}

std::int64_t band_of(const LaneletGeometry& g, double x, double y);

/// Projection of a point on a centerline (CARMA trackPos).
struct Projection {
  double s = std::numeric_limits<double>::quiet_NaN();
  double d = std::numeric_limits<double>::quiet_NaN();
  double distance = std::numeric_limits<double>::infinity();
  double heading = std::numeric_limits<double>::quiet_NaN();
};

Projection project_range(const LaneletGeometry& g, double x, double y, bool extend_start, bool extend_end,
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

/// Closest centerline point (CARMA trackPos). Looks at the segments of the
/// point's band (plus the two end segments, whose extensions reach beyond any
/// band); that answer is exact when it is within the band's reach, since every
/// closer segment then reaches the band. Otherwise all segments are scanned.
Projection project(const LaneletGeometry& g, double x, double y, bool extend_start, bool extend_end) {
  const std::int64_t b = g.segment_begin.empty() ? -1 : band_of(g, x, y);
  if (b >= 0) {
    const std::uint32_t k0 = g.segment_begin[b], k1 = g.segment_begin[b + 1];
    Projection p = project_range(g, x, y, extend_start, extend_end, g.segments.data() + k0, k1 - k0);
    const std::uint32_t ends[2] = {0, static_cast<std::uint32_t>(g.centre.size() - 2)};
    const Projection e = project_range(g, x, y, extend_start, extend_end, ends, 2);
    if (e.distance < p.distance) p = e;
    if (p.distance <= g.reach_m) return p;
  }
  return project_range(g, x, y, extend_start, extend_end, nullptr, 0);
}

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

/// Centre-segment band of a point along the lanelet's axis, or -1 outside.
std::int64_t band_of(const LaneletGeometry& g, double x, double y) {
  const double v = g.axis == 0 ? x : y;
  const double f = std::floor((v - g.band_origin) / g.band_width);
  if (f < 0 || f >= static_cast<double>(g.segment_begin.size() - 1)) return -1;
  return static_cast<std::int64_t>(f);
}

/// Edge band of a y coordinate, or -1 outside.
std::int64_t edge_band_of(const LaneletGeometry& g, double y) {
  const double f = std::floor((y - g.edge_band_origin) / g.edge_band_width);
  if (f < 0 || f >= static_cast<double>(g.edge_begin.size() - 1)) return -1;
  return static_cast<std::int64_t>(f);
}

/// Point in polygon (crossing number, ray along +x): only edges spanning the
/// point's y can cross the ray, and they are all listed in its y band.
bool inside_banded(const LaneletGeometry& g, double x, double y) {
  const std::int64_t b = edge_band_of(g, y);
  if (b < 0) return false;
  const auto& poly = g.polygon;
  const std::size_t n = poly.size();
  bool inside = false;
  for (std::uint32_t k = g.edge_begin[b]; k < g.edge_begin[b + 1]; ++k) {
    const std::size_t i = g.edges[k];
    const std::size_t j = i == 0 ? n - 1 : i - 1;
    const double yi = poly[i].y(), yj = poly[j].y();
    if ((yi > y) != (yj > y)) {
      const double x_cross = poly[j].x() + (y - yj) * (poly[i].x() - poly[j].x()) / (yi - yj);
      if (x < x_cross) inside = !inside;
    }
  }
  return inside;
}

/// Distance to the polygon's boundary when it is at most the margin the bands
/// were built with; otherwise some value above that margin.
double boundary_distance_banded(const LaneletGeometry& g, double x, double y) {
  const std::int64_t b = edge_band_of(g, y);
  if (b < 0) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  const auto& poly = g.polygon;
  const std::size_t n = poly.size();
  for (std::uint32_t k = g.edge_begin[b]; k < g.edge_begin[b + 1]; ++k) {
    const std::size_t i = g.edges[k];
    const std::size_t j = i == 0 ? n - 1 : i - 1;
    best = std::min(best, segment_distance_sq(poly[j], poly[i], x, y));
  }
  return std::sqrt(best);
}

double box_distance(const LaneletGeometry& g, double x, double y) {
  const double dx = std::max({g.min.x() - x, 0.0, x - g.max.x()});
  const double dy = std::max({g.min.y() - y, 0.0, y - g.max.y()});
  return std::hypot(dx, dy);
}

bool lane_change_allowed(const LineString& line) {
  if (const std::string* v = find_attribute(line.attributes, "lane_change")) return *v == "yes";
  const std::string type = attribute_or(line.attributes, "type", "");
  const std::string subtype = attribute_or(line.attributes, "subtype", "");
  return type == "virtual" || subtype == "dashed";
}

void build_bands(LaneletGeometry& g, double margin) {
  const Vec2 extent = g.max - g.min;
  // Edge bands along y, ~1 m high.
  const double height = std::max(extent.y(), 1e-6);
  const auto edge_bands = static_cast<std::size_t>(std::clamp(std::ceil(height), 1.0, 1024.0));
  g.edge_band_origin = g.min.y() - margin - 1e-9;
  g.edge_band_width = (height + 2 * margin + 2e-9) / static_cast<double>(edge_bands);
  const std::size_t n = g.polygon.size();
  std::vector<std::pair<double, double>> ranges;
  for (std::size_t i = 0; i < n; ++i) {  // edge i runs from vertex i-1 to vertex i
    const double a = g.polygon[i == 0 ? n - 1 : i - 1].y(), b = g.polygon[i].y();
    ranges.emplace_back(std::min(a, b) - margin, std::max(a, b) + margin);
  }
  fill_bands(g.edge_band_origin, g.edge_band_width, edge_bands, ranges, g.edge_begin, g.edges);
  // Centre-segment bands across the longer axis, ~2 m wide.
  g.axis = extent.x() >= extent.y() ? 0 : 1;
  const double length = std::max(extent[g.axis], 1e-6);
  const auto bands = static_cast<std::size_t>(std::clamp(std::ceil(length / 2.0), 1.0, 1024.0));
  g.band_origin = g.min[g.axis] - margin - 1e-9;
  g.band_width = (length + 2 * margin + 2e-9) / static_cast<double>(bands);
  double reach = 0;
  for (const Vec2& p : g.polygon) {
    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < g.centre.size(); ++k) d2 = std::min(d2, segment_distance_sq(g.centre[k], g.centre[k + 1], p.x(), p.y()));
    reach = std::max(reach, std::sqrt(d2));
  }
  g.reach_m = reach + margin + 1.0;
  ranges.clear();
  for (std::size_t k = 0; k + 1 < g.centre.size(); ++k) {
    const double a = g.centre[k][g.axis], b = g.centre[k + 1][g.axis];
    ranges.emplace_back(std::min(a, b) - g.reach_m, std::max(a, b) + g.reach_m);
  }
  fill_bands(g.band_origin, g.band_width, bands, ranges, g.segment_begin, g.segments);
}

}  // namespace

struct WorldModel::Grid {
  double x0 = 0;
  double y0 = 0;
  double cell = 1;
  std::int64_t nx = 0;
  std::int64_t ny = 0;
  std::vector<std::uint32_t> begin;  // nx * ny + 1
  std::vector<std::uint32_t> items;
};

struct WorldModel::Candidate {
  bool found = false;
  std::uint32_t index = 0;
  bool inside = false;
  bool heading_ok = false;
  double polygon_distance = 0;
  Projection projection;
};

WorldModel::WorldModel(LaneletMap map, const WorldModelConfig& config) : map_(std::move(map)), config_(config) {
  if (!std::isfinite(config_.on_road_margin_m) || config_.on_road_margin_m < 0) {
    throw ConfigError("world model: on_road_margin_m must be finite and >= 0");
  }
  if (!std::isfinite(config_.grid_cell_m) || config_.grid_cell_m <= 0) {
    throw ConfigError("world model: grid_cell_m must be finite and > 0");
  }
  if (!std::isfinite(config_.heading_tolerance_rad) || config_.heading_tolerance_rad < 0) {
    throw ConfigError("world model: heading_tolerance_rad must be finite and >= 0");
  }
  if (map_.lanelets.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw ConfigError("world model: too many lanelets");
  }
  map_.rebuild_index();
  build_geometry();
  build_topology();
  build_lanes();
  build_grid();
}

void WorldModel::build_geometry() {
  geometry_.resize(map_.lanelets.size());
  for (std::size_t i = 0; i < map_.lanelets.size(); ++i) {
    const Lanelet& l = map_.lanelets[i];
    LaneletGeometry& g = geometry_[i];
    const std::vector<Vec2> left = bound_points(map_, l.left, l.left_inverted);
    const std::vector<Vec2> right = bound_points(map_, l.right, l.right_inverted);
    std::vector<Vec2> centre = l.centerline ? bound_points(map_, *l.centerline, l.centerline_inverted)
                                            : midline(left, right);
    // Consecutive duplicates carry no direction; keep at least two vertices.
    g.centre.clear();
    for (const Vec2& p : centre) {
      if (g.centre.empty() || (p - g.centre.back()).norm() > 1e-9) g.centre.push_back(p);
    }
    if (g.centre.empty()) g.centre.push_back(left.front());
    if (g.centre.size() == 1) g.centre.push_back(g.centre.front());
    g.centre_s.assign(g.centre.size(), 0.0);
    for (std::size_t k = 1; k < g.centre.size(); ++k) {
      g.centre_s[k] = g.centre_s[k - 1] + (g.centre[k] - g.centre[k - 1]).norm();
    }
    g.polygon = left;
    g.polygon.insert(g.polygon.end(), right.rbegin(), right.rend());
    g.min = g.polygon.front();
    g.max = g.polygon.front();
    for (const Vec2& p : g.polygon) {
      g.min = g.min.cwiseMin(p);
      g.max = g.max.cwiseMax(p);
    }
    build_bands(g, config_.on_road_margin_m);
    const std::string subtype = attribute_or(l.attributes, "subtype", "road");
    g.road = std::find(config_.road_subtypes.begin(), config_.road_subtypes.end(), subtype) !=
             config_.road_subtypes.end();
    if (g.road) road_.push_back(static_cast<std::uint32_t>(i));
  }
}

void WorldModel::build_topology() {
  const std::size_t n = map_.lanelets.size();
  successors_.assign(n, {});
  predecessors_.assign(n, {});
  left_.assign(n, -1);
  right_.assign(n, -1);
  opposite_left_.assign(n, -1);
  auto endpoint = [&](std::size_t line, bool inverted, bool end) {
    const auto& pts = map_.line_strings[line].points;
    return static_cast<std::uint64_t>((end != inverted) ? pts.back() : pts.front());
  };
  auto key = [](std::uint64_t a, std::uint64_t b) { return (a << 32) ^ b; };
  std::unordered_multimap<std::uint64_t, std::uint32_t> by_start;
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    by_start.emplace(key(endpoint(l.left, l.left_inverted, false), endpoint(l.right, l.right_inverted, false)), i);
  }
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    const auto range =
        by_start.equal_range(key(endpoint(l.left, l.left_inverted, true), endpoint(l.right, l.right_inverted, true)));
    for (auto it = range.first; it != range.second; ++it) {
      const Lanelet& next = map_.lanelets[it->second];
      // The key is a hash: confirm the points.
      if (endpoint(next.left, next.left_inverted, false) != endpoint(l.left, l.left_inverted, true) ||
          endpoint(next.right, next.right_inverted, false) != endpoint(l.right, l.right_inverted, true) ||
          it->second == i) {
        continue;
      }
      successors_[i].push_back(it->second);
      predecessors_[it->second].push_back(i);
    }
  }
  for (auto& v : successors_) std::sort(v.begin(), v.end());
  for (auto& v : predecessors_) std::sort(v.begin(), v.end());

  // Neighbours through shared line strings.
  struct Use {
    std::uint32_t lanelet;
    bool is_left;
    bool inverted;
  };
  std::unordered_map<std::size_t, std::vector<Use>> uses;
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    uses[l.left].push_back({i, true, l.left_inverted});
    uses[l.right].push_back({i, false, l.right_inverted});
  }
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    for (const Use& u : uses[l.left]) {
      if (u.lanelet == i) continue;
      if (!u.is_left && u.inverted == l.left_inverted && left_[i] < 0) {
        left_[i] = u.lanelet;
        right_[u.lanelet] = i;
      }
      if (u.is_left && u.inverted != l.left_inverted && opposite_left_[i] < 0) opposite_left_[i] = u.lanelet;
    }
  }
}

void WorldModel::build_lanes() {
  const std::size_t n = map_.lanelets.size();
  lane_id_.assign(n, 0);
  total_lanes_.assign(n, 0);
  for (const std::uint32_t i : road_) {
    int left_count = 0;
    int right_count = 0;
    std::vector<std::int64_t> visited{i};
    for (std::int64_t j = left_[i]; j >= 0 && std::find(visited.begin(), visited.end(), j) == visited.end();
         j = left_[static_cast<std::size_t>(j)]) {
      visited.push_back(j);
      ++left_count;
    }
    for (std::int64_t j = right_[i]; j >= 0 && std::find(visited.begin(), visited.end(), j) == visited.end();
         j = right_[static_cast<std::size_t>(j)]) {
      visited.push_back(j);
      ++right_count;
    }
    lane_id_[i] = left_count + 1;
    total_lanes_[i] = left_count + right_count + 1;
  }

  // Lane chains: follow unique successor / unique predecessor links.
  chain_of_.assign(n, 0);
  chain_start_s_.assign(n, 0.0);
  std::vector<bool> assigned(n, false);
  auto continues = [&](std::uint32_t from) -> std::int64_t {
    if (successors_[from].size() != 1) return -1;
    const std::uint32_t next = successors_[from].front();
    return predecessors_[next].size() == 1 ? static_cast<std::int64_t>(next) : -1;
  };
  auto walk = [&](std::uint32_t start) {
    std::vector<std::uint32_t> chain;
    double s = 0;
    for (std::int64_t j = start; j >= 0 && !assigned[static_cast<std::size_t>(j)];
         j = continues(static_cast<std::uint32_t>(j))) {
      const auto k = static_cast<std::uint32_t>(j);
      assigned[k] = true;
      chain_of_[k] = static_cast<std::uint32_t>(chains_.size());
      chain_start_s_[k] = s;
      s += geometry_[k].centre_s.back();
      chain.push_back(k);
    }
    chains_.push_back(std::move(chain));
  };
  for (const std::uint32_t i : road_) {
    const bool has_unique_pred =
        predecessors_[i].size() == 1 && continues(predecessors_[i].front()) == static_cast<std::int64_t>(i);
    if (!has_unique_pred) walk(i);
  }
  for (const std::uint32_t i : road_) {
    if (!assigned[i]) walk(i);  // pure cycles (ring roads): broken at the lowest index
  }

  edges_.assign(n, {});
  for (const std::uint32_t i : road_) {
    for (const std::uint32_t s : successors_[i]) {
      edges_[i].push_back({s, RoutingEdge::Kind::kSuccessor, geometry_[i].centre_s.back()});
    }
    const Lanelet& l = map_.lanelets[i];
    if (left_[i] >= 0 && lane_change_allowed(map_.line_strings[l.left])) {
      edges_[i].push_back({static_cast<std::uint32_t>(left_[i]), RoutingEdge::Kind::kLeft, config_.lane_change_cost_m});
    }
    if (right_[i] >= 0 && lane_change_allowed(map_.line_strings[l.right])) {
      edges_[i].push_back(
          {static_cast<std::uint32_t>(right_[i]), RoutingEdge::Kind::kRight, config_.lane_change_cost_m});
    }
  }
}

void WorldModel::build_grid() {
  auto grid = std::make_shared<Grid>();
  const double margin = config_.on_road_margin_m;
  if (road_.empty()) {
    grid->begin.assign(1, 0);
    grid_ = std::move(grid);
    return;
  }
  Vec2 lo = geometry_[road_.front()].min, hi = geometry_[road_.front()].max;
  for (const std::uint32_t i : road_) {
    lo = lo.cwiseMin(geometry_[i].min);
    hi = hi.cwiseMax(geometry_[i].max);
  }
  lo.array() -= margin + 1e-6;
  hi.array() += margin + 1e-6;
  const double area = (hi.x() - lo.x()) * (hi.y() - lo.y());
  double cell = std::max(config_.grid_cell_m, std::sqrt(area / static_cast<double>(std::max<std::size_t>(1, config_.max_grid_cells))));
  grid->x0 = lo.x();
  grid->y0 = lo.y();
  grid->cell = cell;
  grid->nx = static_cast<std::int64_t>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  grid->ny = static_cast<std::int64_t>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  const double reach = cell * std::numbers::sqrt2 / 2 + margin;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (cell, lanelet)
  for (const std::uint32_t i : road_) {
    const LaneletGeometry& g = geometry_[i];
    const auto ix0 = static_cast<std::int64_t>(std::floor((g.min.x() - margin - grid->x0) / cell));
    const auto ix1 = static_cast<std::int64_t>(std::floor((g.max.x() + margin - grid->x0) / cell));
    const auto iy0 = static_cast<std::int64_t>(std::floor((g.min.y() - margin - grid->y0) / cell));
    const auto iy1 = static_cast<std::int64_t>(std::floor((g.max.y() + margin - grid->y0) / cell));
    for (std::int64_t iy = std::max<std::int64_t>(0, iy0); iy <= std::min(grid->ny - 1, iy1); ++iy) {
      for (std::int64_t ix = std::max<std::int64_t>(0, ix0); ix <= std::min(grid->nx - 1, ix1); ++ix) {
        const double cx = grid->x0 + (static_cast<double>(ix) + 0.5) * cell;
        const double cy = grid->y0 + (static_cast<double>(iy) + 0.5) * cell;
        // Conservative: any point of the cell may be inside or within the margin.
        if (point_in_polygon(g.polygon, cx, cy) || polygon_distance(g.polygon, cx, cy) <= reach) {
          pairs.emplace_back(static_cast<std::uint32_t>(iy * grid->nx + ix), i);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  const auto cells = static_cast<std::size_t>(grid->nx * grid->ny);
  grid->begin.assign(cells + 1, 0);
  grid->items.reserve(pairs.size());
  for (const auto& [c, l] : pairs) {
    ++grid->begin[c + 1];
    grid->items.push_back(l);
  }
  for (std::size_t c = 0; c < cells; ++c) grid->begin[c + 1] += grid->begin[c];
  grid_ = std::move(grid);
}

bool WorldModel::consider(std::uint32_t index, double x, double y, double heading, bool reference,
                          Candidate& best) const {
  const LaneletGeometry& g = geometry_[index];
  const double margin = config_.on_road_margin_m;
  if (x < g.min.x() - margin || x > g.max.x() + margin || y < g.min.y() - margin || y > g.max.y() + margin) {
    return false;
  }
  Candidate c;
  c.index = index;
  c.inside = reference ? point_in_polygon(g.polygon, x, y) : inside_banded(g, x, y);
  if (!c.inside) {
    c.polygon_distance = reference ? polygon_distance(g.polygon, x, y) : boundary_distance_banded(g, x, y);
    if (c.polygon_distance > margin) return false;
  }
  c.projection = reference ? project_range(g, x, y, true, true, nullptr, 0) : project(g, x, y, true, true);
  if (!std::isfinite(c.projection.s)) return false;
  c.heading_ok = !std::isfinite(heading) ||
                 std::abs(wrap_angle(heading - c.projection.heading)) <= config_.heading_tolerance_rad;
  c.found = true;
  bool better = !best.found;
  if (!better) {
    if (c.inside != best.inside) {
      better = c.inside;
    } else if (c.heading_ok != best.heading_ok) {
      better = c.heading_ok;
    } else {
      const double mine = c.inside ? std::abs(c.projection.d) : c.polygon_distance;
      const double theirs = best.inside ? std::abs(best.projection.d) : best.polygon_distance;
      better = mine < theirs || (mine == theirs && map_.lanelets[index].id < map_.lanelets[best.index].id);
    }
  }
  if (better) best = c;
  return better;
}

LaneQuery WorldModel::finish(const Candidate& best, double, double) const {
  LaneQuery q;
  if (!best.found) return q;
  q.on_road = true;
  q.inside = best.inside;
  q.lanelet_index = best.index;
  q.lanelet_id = map_.lanelets[best.index].id;
  q.lane_id = lane_id_[best.index];
  q.total_lanes = total_lanes_[best.index];
  q.lane_chain = chain_of_[best.index];
  q.s_lanelet_m = best.projection.s;
  q.s_m = chain_start_s_[best.index] + best.projection.s;
  q.d_m = best.projection.d;
  q.distance_to_road_m = best.inside ? 0.0 : best.polygon_distance;
  q.lanelet_heading_rad = best.projection.heading;
  return q;
}

LaneQuery WorldModel::query(double x_m, double y_m, double heading_rad) const {
  Candidate best;
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return finish(best, x_m, y_m);
  const Grid& grid = *grid_;
  const double fx = std::floor((x_m - grid.x0) / grid.cell);
  const double fy = std::floor((y_m - grid.y0) / grid.cell);
  if (fx < 0 || fy < 0 || fx >= static_cast<double>(grid.nx) || fy >= static_cast<double>(grid.ny)) {
    return finish(best, x_m, y_m);
  }
  const auto c = static_cast<std::size_t>(static_cast<std::int64_t>(fy) * grid.nx + static_cast<std::int64_t>(fx));
  for (std::uint32_t k = grid.begin[c]; k < grid.begin[c + 1]; ++k) consider(grid.items[k], x_m, y_m, heading_rad, false, best);
  return finish(best, x_m, y_m);
}

LaneQuery WorldModel::query_linear_scan(double x_m, double y_m, double heading_rad) const {
  Candidate best;
  if (std::isfinite(x_m) && std::isfinite(y_m)) {
    for (const std::uint32_t i : road_) consider(i, x_m, y_m, heading_rad, true, best);
  }
  return finish(best, x_m, y_m);
}

LaneQuery WorldModel::query_box(const OrientedBox2D& box) const {
  LaneQuery q = query(box.cx, box.cy, box.yaw);
  if (q.on_road || !is_valid(box)) return q;
  for (const Eigen::Vector2d& corner : corners(box)) {
    const LaneQuery cq = query(corner.x(), corner.y(), box.yaw);
    if (cq.on_road) {
      // Centre off road, footprint touches the road: on road, no lanelet of the centre.
      q.on_road = true;
      q.distance_to_road_m = cq.distance_to_road_m;
      break;
    }
  }
  return q;
}

FrenetPoint WorldModel::frenet_in_lanelet(std::size_t lanelet_index, double x_m, double y_m) const {
  FrenetPoint f;
  if (lanelet_index >= geometry_.size() || !std::isfinite(x_m) || !std::isfinite(y_m)) return f;
  const Projection p = project(geometry_[lanelet_index], x_m, y_m, true, true);
  f.s_m = p.s;
  f.d_m = p.d;
  f.heading_rad = p.heading;
  f.lanelet_id = map_.lanelets[lanelet_index].id;
  return f;
}

Result<FrenetRoute> WorldModel::make_route(std::span<const Id> lanelet_ids) const {
  FrenetRoute route;
  for (std::size_t k = 0; k < lanelet_ids.size(); ++k) {
    const std::optional<std::size_t> index = map_.lanelet_index(lanelet_ids[k]);
    if (!index) return Status(StatusCode::kNotFound, "route: no lanelet " + std::to_string(lanelet_ids[k]));
    const auto i = static_cast<std::uint32_t>(*index);
    if (k > 0) {
      const auto& succ = successors_[route.lanelets.back()];
      if (std::find(succ.begin(), succ.end(), i) == succ.end()) {
        return Status(StatusCode::kInvalidArgument, "route: lanelet " + std::to_string(lanelet_ids[k]) +
                                                        " does not follow lanelet " + std::to_string(lanelet_ids[k - 1]));
      }
    }
    route.lanelets.push_back(i);
    route.start_s_m.push_back(route.length_m);
    route.length_m += geometry_[i].centre_s.back();
  }
  return route;
}

FrenetRoute WorldModel::lane_route(std::size_t lanelet_index) const {
  FrenetRoute route;
  if (lanelet_index >= geometry_.size() || !geometry_[lanelet_index].road) {
    if (lanelet_index < geometry_.size()) {
      route.lanelets.push_back(static_cast<std::uint32_t>(lanelet_index));
      route.start_s_m.push_back(0);
      route.length_m = geometry_[lanelet_index].centre_s.back();
    }
    return route;
  }
  for (const std::uint32_t i : chains_[chain_of_[lanelet_index]]) {
    route.lanelets.push_back(i);
    route.start_s_m.push_back(route.length_m);
    route.length_m += geometry_[i].centre_s.back();
  }
  return route;
}

FrenetPoint WorldModel::to_frenet(const FrenetRoute& route, double x_m, double y_m) const {
  FrenetPoint f;
  if (route.lanelets.empty() || !std::isfinite(x_m) || !std::isfinite(y_m)) return f;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t last = route.lanelets.size() - 1;
  for (std::size_t k = 0; k <= last; ++k) {
    const std::uint32_t i = route.lanelets[k];
    if (i >= geometry_.size()) continue;
    // The centerline lies inside the polygon's box: a box farther than the best is no better.
    if (box_distance(geometry_[i], x_m, y_m) > best) continue;
    const Projection p = project(geometry_[i], x_m, y_m, k == 0, k == last);
    if (p.distance < best) {
      best = p.distance;
      f.s_m = route.start_s_m[k] + p.s;
      f.d_m = p.d;
      f.heading_rad = p.heading;
      f.lanelet_id = map_.lanelets[i].id;
    }
  }
  return f;
}

RelativeFrenet WorldModel::relative_frenet(const FrenetRoute& route, double sv_x_m, double sv_y_m, double cav_x_m,
                                           double cav_y_m) const {
  const FrenetPoint sv = to_frenet(route, sv_x_m, sv_y_m);
  const FrenetPoint cav = to_frenet(route, cav_x_m, cav_y_m);
  return {sv.s_m - cav.s_m, sv.d_m - cav.d_m};
}

namespace {
const std::vector<std::uint32_t>& empty_list() {
  static const std::vector<std::uint32_t> empty;
  return empty;
}
std::optional<std::uint32_t> as_index(std::int64_t v) {
  if (v < 0) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}
}  // namespace

const std::vector<std::uint32_t>& WorldModel::successors(std::size_t i) const {
  return i < successors_.size() ? successors_[i] : empty_list();
}
const std::vector<std::uint32_t>& WorldModel::predecessors(std::size_t i) const {
  return i < predecessors_.size() ? predecessors_[i] : empty_list();
}
std::optional<std::uint32_t> WorldModel::left_neighbour(std::size_t i) const {
  return i < left_.size() ? as_index(left_[i]) : std::nullopt;
}
std::optional<std::uint32_t> WorldModel::right_neighbour(std::size_t i) const {
  return i < right_.size() ? as_index(right_[i]) : std::nullopt;
}
std::optional<std::uint32_t> WorldModel::opposite_left_neighbour(std::size_t i) const {
  return i < opposite_left_.size() ? as_index(opposite_left_[i]) : std::nullopt;
}
int WorldModel::lane_id(std::size_t i) const { return i < lane_id_.size() ? lane_id_[i] : 0; }
int WorldModel::total_lanes(std::size_t i) const { return i < total_lanes_.size() ? total_lanes_[i] : 0; }
bool WorldModel::is_road(std::size_t i) const { return i < geometry_.size() && geometry_[i].road; }
double WorldModel::lanelet_length_m(std::size_t i) const {
  return i < geometry_.size() ? geometry_[i].centre_s.back() : 0.0;
}
const std::vector<RoutingEdge>& WorldModel::routing_edges(std::size_t i) const {
  static const std::vector<RoutingEdge> empty;
  return i < edges_.size() ? edges_[i] : empty;
}

std::optional<std::vector<std::uint32_t>> WorldModel::shortest_path(std::size_t from, std::size_t to) const {
  const std::size_t n = geometry_.size();
  if (from >= n || to >= n) return std::nullopt;
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> parent(n, -1);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[from] = 0;
  open.emplace(0.0, static_cast<std::uint32_t>(from));
  while (!open.empty()) {
    const auto [c, i] = open.top();
    open.pop();
    if (c > cost[i]) continue;
    if (i == to) break;
    for (const RoutingEdge& e : edges_[i]) {
      if (c + e.cost_m < cost[e.to]) {
        cost[e.to] = c + e.cost_m;
        parent[e.to] = i;
        open.emplace(cost[e.to], e.to);
      }
    }
  }
  if (!std::isfinite(cost[to])) return std::nullopt;
  std::vector<std::uint32_t> path;
  for (std::int64_t i = static_cast<std::int64_t>(to); i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    path.push_back(static_cast<std::uint32_t>(i));
  }
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace cooptraj::worldmodel
