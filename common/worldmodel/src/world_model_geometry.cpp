// World model: lanelet geometry (bounds, centerlines, polygons).

#include "world_model_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace cooptraj::worldmodel::detail {

namespace {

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

}  // namespace

LaneletGeometry lanelet_geometry(const LaneletMap& map, const Lanelet& l) {
  LaneletGeometry g;
  const std::vector<Vec2> left = bound_points(map, l.left, l.left_inverted);
  const std::vector<Vec2> right = bound_points(map, l.right, l.right_inverted);
  std::vector<Vec2> centre = l.centerline ? bound_points(map, *l.centerline, l.centerline_inverted)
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
  return g;
}

}  // namespace cooptraj::worldmodel::detail
