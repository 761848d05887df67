// Analytic OpenDRIVE geometry: reference lines, lane borders, surface points,
// and the lane type -> Lanelet2 subtype table.

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cooptraj/worldmodel/opendrive.hpp"

namespace cooptraj::worldmodel::opendrive {

namespace {

// 5-point Gauss-Legendre nodes and weights on [-1, 1]: exact for degree 9.
constexpr std::array<double, 5> kGaussNodes = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                               0.5384693101056831, 0.9061798459386640};
constexpr std::array<double, 5> kGaussWeights = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                                 0.4786286704993665, 0.2369268850561891};

/// Integral of f over [a, b], composite 5-point Gauss-Legendre on pieces of at most `piece` length
/// (at most 2^20 pieces: the parser bounds what the callers ask far below that).
template <typename F>
double integrate(F&& f, double a, double b, double piece) {
  if (!(b > a)) return 0.0;
  constexpr double kMaxPieces = 1 << 20;
  const double pieces = std::ceil((b - a) / piece);
  const int n = pieces >= 1 ? static_cast<int>(std::min(pieces, kMaxPieces)) : 1;
  const double h = (b - a) / n;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double mid = a + (i + 0.5) * h;
    for (std::size_t k = 0; k < kGaussNodes.size(); ++k) sum += kGaussWeights[k] * f(mid + 0.5 * h * kGaussNodes[k]);
  }
  return 0.5 * h * sum;
}

/// Local (u, v) and local heading of a geometry at ds, before the rotation by hdg.
struct Local {
  double u = 0, v = 0, heading = 0;
};

Local spiral(const Geometry& g, double ds) {
  const double k0 = g.curv_start;
  const double rate = g.length > 0 ? (g.curv_end - g.curv_start) / g.length : 0.0;
  const auto theta = [&](double u) { return u * (k0 + 0.5 * rate * u); };
  // Pieces over which the heading turns by at most 0.25 rad (and <= 50 m): five
  // Gauss nodes integrate cos/sin of it with an error far below a micrometre.
  const double k_max = std::max({std::abs(g.curv_start), std::abs(g.curv_end), 1e-9});
  const double piece = std::min(50.0, 0.25 / k_max);
  return Local{integrate([&](double u) { return std::cos(theta(u)); }, 0.0, ds, piece),
               integrate([&](double u) { return std::sin(theta(u)); }, 0.0, ds, piece), theta(ds)};
}

Local poly3(const Geometry& g, double ds) {
  const auto slope = [&](double u) { return g.b + u * (2 * g.c + 3 * g.d * u); };
  const auto speed = [&](double u) { return std::sqrt(1.0 + slope(u) * slope(u)); };
  // s is arc length along the curve: solve arc(u) = ds by Newton from u = ds.
  double u = ds;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const double error = integrate(speed, 0.0, u, 1.0) - ds;
    u -= error / speed(u);
    if (std::abs(error) < 1e-9) break;
  }
  const double v = g.a + u * (g.b + u * (g.c + u * g.d));
  return Local{u, v, std::atan(slope(u))};
}

Local param_poly3(const Geometry& g, double ds) {
  const double p = g.normalized ? (g.length > 0 ? ds / g.length : 0.0) : ds;
  const double u = g.au + p * (g.bu + p * (g.cu + p * g.du));
  const double v = g.av + p * (g.bv + p * (g.cv + p * g.dv));
  const double du = g.bu + p * (2 * g.cu + 3 * g.du * p);
  const double dv = g.bv + p * (2 * g.cv + 3 * g.dv * p);
  return Local{u, v, (du == 0 && dv == 0) ? 0.0 : std::atan2(dv, du)};
}

ReferencePoint evaluate(const Geometry& g, double ds) {
  switch (g.kind) {
    case Geometry::Kind::kLine:
      return {g.x + ds * std::cos(g.hdg), g.y + ds * std::sin(g.hdg), g.hdg};
    case Geometry::Kind::kArc: {
      const double k = g.curvature;
      const double heading = g.hdg + k * ds;
      if (std::abs(k * ds) < 1e-12) return {g.x + ds * std::cos(g.hdg), g.y + ds * std::sin(g.hdg), heading};
      return {g.x + (std::sin(heading) - std::sin(g.hdg)) / k, g.y - (std::cos(heading) - std::cos(g.hdg)) / k,
              heading};
    }
    case Geometry::Kind::kSpiral:
    case Geometry::Kind::kPoly3:
    case Geometry::Kind::kParamPoly3: {
      const Local l = g.kind == Geometry::Kind::kSpiral ? spiral(g, ds)
                      : g.kind == Geometry::Kind::kPoly3 ? poly3(g, ds)
                                                         : param_poly3(g, ds);
      const double c = std::cos(g.hdg);
      const double s = std::sin(g.hdg);
      return {g.x + c * l.u - s * l.v, g.y + s * l.u + c * l.v, g.hdg + l.heading};
    }
  }
  return {g.x, g.y, g.hdg};
}

}  // namespace

ReferencePoint reference_point(const Road& road, double s) {
  s = std::clamp(s, 0.0, std::max(road.length, 0.0));
  const std::vector<Geometry>& records = road.plan_view;
  if (records.empty()) return {};
  auto it = std::upper_bound(records.begin(), records.end(), s,
                             [](double value, const Geometry& g) { return value < g.s; });
  if (it != records.begin()) --it;
  return evaluate(*it, std::max(0.0, s - it->s));
}

double border_t(const Road& road, std::size_t section, int lane_id, double s) {
  const LaneSection& ls = road.sections.at(section);
  double t = piecewise_value(road.lane_offset, s);
  if (lane_id == 0) return t;
  const std::vector<Lane>& side = lane_id > 0 ? ls.left : ls.right;
  const double sign = lane_id > 0 ? 1.0 : -1.0;
  const std::size_t count = static_cast<std::size_t>(std::abs(lane_id));
  if (count > side.size()) {
    throw std::out_of_range("road " + road.id + " section " + std::to_string(section) + " has no lane " +
                            std::to_string(lane_id));
  }
  for (std::size_t k = 0; k < count; ++k) {
    const Lane& lane = side[k];
    if (!lane.width.empty()) {
      t += sign * piecewise_value(lane.width, s);
    } else if (!lane.border.empty()) {
      t = piecewise_value(lane.border, s);
    }
  }
  return t;
}

Eigen::Vector3d surface_point(const Road& road, double s, double t) {
  const ReferencePoint ref = reference_point(road, s);
  const double roll = piecewise_value(road.superelevation, s);
  const double lateral = t * std::cos(roll);
  return {ref.x - lateral * std::sin(ref.heading), ref.y + lateral * std::cos(ref.heading),
          piecewise_value(road.elevation, s) + t * std::sin(roll)};
}

std::vector<ReferenceLines::Line> ReferenceLines::sample(const Document& document) {
  constexpr double kStepM = 0.25;
  std::vector<Line> lines;
  lines.reserve(document.roads.size());
  for (const Road& road : document.roads) {
    std::vector<double> s_values;
    for (const Geometry& g : road.plan_view) {
      const double end = std::min(g.s + g.length, road.length);
      const int n = std::max(1, static_cast<int>(std::ceil((end - g.s) / kStepM)));
      for (int i = 0; i < n; ++i) s_values.push_back(g.s + (end - g.s) * i / n);
    }
    s_values.push_back(road.length);
    std::sort(s_values.begin(), s_values.end());
    Line line;
    for (const double s : s_values) {
      const ReferencePoint p = reference_point(road, s);
      line.points.emplace_back(p.x, p.y);
      line.s.push_back(s);
      line.heading.push_back(p.heading);
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

namespace {

/// Unit tangent of a sampled line at vertex i.
Eigen::Vector2d tangent(const ReferenceLines::Line& line, std::size_t i) {
  return {std::cos(line.heading[i]), std::sin(line.heading[i])};
}

/// The curve between vertices i and i + 1 at fraction u: the chord bent by
/// the turn between the two directions (a parabola through both ends with
/// the arc's sagitta, L * turn / 8 at the middle).
Eigen::Vector2d curve_point(const ReferenceLines::Line& line, std::size_t i, double u) {
  const Eigen::Vector2d a = line.points[i];
  const Eigen::Vector2d ab = line.points[i + 1] - a;
  const double turn = std::remainder(line.heading[i + 1] - line.heading[i], 2 * std::numbers::pi);
  const Eigen::Vector2d left(-ab.y(), ab.x());  // |left| = chord length
  return a + u * ab - left * (0.5 * turn * u * (1 - u));
}

}  // namespace

std::optional<RoadCoordinates> ReferenceLines::locate(std::size_t road_index, double x_m, double y_m) const {
  if (road_index >= lines_.size() || lines_[road_index].points.size() < 2) return std::nullopt;
  const Line& line = lines_[road_index];
  const Eigen::Vector2d p(x_m, y_m);
  const std::size_t last = line.points.size() - 2;
  // The closest chord first.
  std::size_t i = 0;
  double u = 0, best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k <= last; ++k) {
    const Eigen::Vector2d a = line.points[k];
    const Eigen::Vector2d ab = line.points[k + 1] - a;
    const double len2 = ab.squaredNorm();
    if (len2 <= 0) continue;
    const double v = std::clamp((p - a).dot(ab) / len2, k == 0 ? -std::numeric_limits<double>::infinity() : 0.0,
                                k == last ? std::numeric_limits<double>::infinity() : 1.0);
    const double d = (a + v * ab - p).squaredNorm();
    if (d < best) {
      best = d;
      i = k;
      u = v;
    }
  }
  // The chord's direction is not the curve's: move the foot until p lies on
  // the normal of the direction blended between the vertices' directions,
  // stepping into the neighbouring chord when it leaves this one.
  for (int iteration = 0; iteration < 12; ++iteration) {
    const Eigen::Vector2d a = line.points[i];
    const Eigen::Vector2d ab = line.points[i + 1] - a;
    const Eigen::Vector2d t = ((1 - u) * tangent(line, i) + u * tangent(line, i + 1)).normalized();
    const Eigen::Vector2d offset = p - curve_point(line, i, u);
    // Newton on g(u) = offset . t: g' = -(ab . t) + turn * (offset . left normal);
    // the second term matters far off a tight curve.
    const double turn = std::remainder(line.heading[i + 1] - line.heading[i], 2 * std::numbers::pi);
    const double denominator = ab.dot(t) - turn * (offset.y() * t.x() - offset.x() * t.y());
    if (!(std::abs(denominator) > 0)) break;
    const double step = offset.dot(t) / denominator;
    u += step;
    if (u > 1 && i < last) {
      const double length = ab.norm();
      ++i;
      u = (u - 1) * length / std::max((line.points[i + 1] - line.points[i]).norm(), 1e-12);
    } else if (u < 0 && i > 0) {
      const double length = ab.norm();
      --i;
      u = 1 + u * length / std::max((line.points[i + 1] - line.points[i]).norm(), 1e-12);
    }
    if (std::abs(step) < 1e-9) break;
  }
  const Eigen::Vector2d foot = curve_point(line, i, u);
  const Eigen::Vector2d t = ((1 - u) * tangent(line, i) + u * tangent(line, i + 1)).normalized();
  const double d = (p - foot).norm();
  const double cross = t.x() * (p - foot).y() - t.y() * (p - foot).x();
  return RoadCoordinates{line.s[i] + u * (line.s[i + 1] - line.s[i]), cross >= 0 ? d : -d};
}

std::string lanelet_subtype(std::string_view lane_type, std::string_view road_type) {
  std::string type(lane_type);
  std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return std::tolower(c); });
  if (type == "driving" || type == "entry" || type == "onramp" || type == "connectingramp" || type == "sliplane" ||
      type == "bidirectional" || type == "mwyentry" || type == "hov" || type == "taxi") {
    return road_type == "motorway" ? "highway" : "road";
  }
  if (type == "exit" || type == "offramp" || type == "mwyexit") return "exit";
  if (type == "bus") return "bus_lane";
  if (type == "biking") return "bicycle_lane";
  if (type == "sidewalk" || type == "walking") return "walkway";
  if (type == "crosswalk") return "crosswalk";
  return type.empty() ? std::string("none") : type;
}

}  // namespace cooptraj::worldmodel::opendrive
