// Convex-hull box fitting (paper Sec. "3D bounding box"; Naujoks and Wuensche
// 2018), the L-shape alternative, partial-view expansion, class, score and
// covariance.

#include "cooptraj/detection/box_fitting.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "fast_math.hpp"

namespace cooptraj::detection {
namespace {

double cross(Point2 o, Point2 a, Point2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }
double dot(Point2 a, Point2 b) { return a.x * b.x + a.y * b.y; }
Point2 sub(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }
double dist2(Point2 a, Point2 b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }

/// Mean of `points` (not empty).
Point2 centroid(std::span<const Point2> points) {
  Point2 c{0, 0};
  for (const auto& p : points) {
    c.x += p.x;
    c.y += p.y;
  }
  return {c.x / static_cast<double>(points.size()), c.y / static_cast<double>(points.size())};
}

/// Squared distance from `p` to the segment [a, b].
double segment_distance2(Point2 p, Point2 a, Point2 b) {
  const Point2 ab = sub(b, a);
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? dot(sub(p, a), ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const Point2 q{a.x + t * ab.x, a.y + t * ab.y};
  return dist2(p, q);
}

/// Projections of `points` on the unit axis (cos h, sin h): [min, max].
std::pair<double, double> extent(std::span<const Point2> points, double cos_h, double sin_h) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto& p : points) {
    const double c = p.x * cos_h + p.y * sin_h;
    lo = std::min(lo, c);
    hi = std::max(hi, c);
  }
  return {lo, hi};
}

/// Standard deviation of the points across their principal axis [m].
double minor_spread(std::span<const Point2> points) {
  if (points.size() < 2) return 0;
  double mx = 0, my = 0;
  for (const auto& p : points) {
    mx += p.x;
    my += p.y;
  }
  mx /= static_cast<double>(points.size());
  my /= static_cast<double>(points.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : points) {
    sxx += (p.x - mx) * (p.x - mx);
    sxy += (p.x - mx) * (p.y - my);
    syy += (p.y - my) * (p.y - my);
  }
  const double n = static_cast<double>(points.size());
  sxx /= n;
  sxy /= n;
  syy /= n;
  // The smaller eigenvalue of [[sxx, sxy], [sxy, syy]].
  const double half_trace = 0.5 * (sxx + syy);
  const double det = sxx * syy - sxy * sxy;
  const double minor = half_trace - std::sqrt(std::max(0.0, half_trace * half_trace - det));
  return std::sqrt(std::max(0.0, minor));
}

/// Grows the interval [lo, hi] on an axis to at least `target` long, away
/// from the sensor's projection `s`. A sensor between the two ends saw both
/// (the side of a car beside it): that extent is measured and stays.
void grow_away(double& lo, double& hi, double target, double s) {
  const double extra = target - (hi - lo);
  if (extra <= 0) return;
  if (s <= lo) {
    hi += extra;
  } else if (s >= hi) {
    lo -= extra;
  }
}

/// Whether the continuation of a box side, grown from [lo, hi] to `target`
/// along axis `along` away from the sensor (at `s` on that axis, `s_other`
/// on the other, where the box spans [other_lo, other_hi]), could have been
/// seen by the LiDAR: no when the sensor faces the box head-on, or when
/// something lies at or in front of the continuation's edge towards the sensor.
bool continuation_hidden(double lo, double hi, double target, double s, double other_lo, double other_hi,
                         double s_other, Point2 along, Point2 across, const OcclusionMap& occlusion, std::int32_t self,
                         double margin_m) {
  const double extra = target - (hi - lo);
  if (extra <= 0 || (s > lo && s < hi)) return false;           // nothing to grow (grow_away would not either)
  if (s_other >= other_lo && s_other <= other_hi) return true;  // head-on: behind the face itself
  const double edge = s_other < other_lo ? other_lo : other_hi;
  const double end = s <= lo ? hi : lo;
  const double dir = s <= lo ? 1.0 : -1.0;
  for (const double f : {0.25, 0.5, 1.0}) {
    const double a = end + dir * std::max(f * extra, 0.3);
    const Point2 p{a * along.x + edge * across.x, a * along.y + edge * across.y};
    if (occlusion.hidden(p, self, margin_m)) return true;
  }
  return false;
}

}  // namespace

OcclusionMap::OcclusionMap(double bin_deg, double max_range_m)
    : bin_rad_(bin_deg * std::numbers::pi / 180.0),
      max_range_m_(max_range_m),
      sectors_(static_cast<std::size_t>(std::ceil(2 * std::numbers::pi / bin_rad_))) {}

std::size_t OcclusionMap::sector_of(double x, double y) const {
  const auto az = static_cast<double>(detail::fast_atan2(static_cast<float>(y), static_cast<float>(x)));
  const auto k = static_cast<std::size_t>(std::max(0.0, az + std::numbers::pi) / bin_rad_);
  return std::min(k, sectors_.size() - 1);
}

void OcclusionMap::build(const lidar::PointCloud& cloud, std::span<const std::uint32_t> obstacles,
                         std::span<const std::int32_t> label) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  for (Sector& b : sectors_) b = {{kNone, kNone}, {-2, -2}};
  for (const std::uint32_t i : obstacles) {
    const auto& p = cloud.points[i];
    const float r = std::sqrt(p.x_m * p.x_m + p.y_m * p.y_m);
    const std::int32_t l = i < label.size() ? label[i] : -1;
    Sector& b = sectors_[sector_of(p.x_m, p.y_m)];
    if (l == b.label[0]) {
      b.range[0] = std::min(b.range[0], r);
    } else if (r < b.range[0]) {
      b.range[1] = b.range[0];
      b.label[1] = b.label[0];
      b.range[0] = r;
      b.label[0] = l;
    } else if (l == b.label[1]) {
      b.range[1] = std::min(b.range[1], r);
    } else if (r < b.range[1]) {
      b.range[1] = r;
      b.label[1] = l;
    }
  }
}

bool OcclusionMap::hidden(Point2 p, std::int32_t self, double margin_m) const {
  const double r = std::hypot(p.x, p.y);
  if (r > max_range_m_) return true;
  const std::size_t n = sectors_.size();
  const std::size_t k = sector_of(p.x, p.y);
  for (const std::size_t j : {(k + n - 1) % n, k, (k + 1) % n}) {
    const Sector& b = sectors_[j];
    const float nearest = b.label[0] != self || self < 0 ? b.range[0] : b.range[1];
    if (nearest < r + margin_m) return true;  // something at or in front of it
  }
  return false;
}

std::vector<Point2> drop_interior_points(std::span<const Point2> points) {
  std::vector<Point2> out;
  if (points.size() < 9) {
    out.assign(points.begin(), points.end());
    return out;
  }
  // Extreme points in eight directions, in counter-clockwise order.
  std::array<std::size_t, 8> ext{};
  std::array<double, 8> best{};
  best.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = points[i].x;
    const double y = points[i].y;
    const std::array<double, 8> score{-y, x - y, x, x + y, y, y - x, -x, -x - y};
    for (std::size_t d = 0; d < 8; ++d) {
      if (score[d] > best[d]) {
        best[d] = score[d];
        ext[d] = i;
      }
    }
  }
  std::vector<Point2> poly;
  for (const std::size_t e : ext) {
    const Point2 p = points[e];
    if (poly.empty() || !(poly.back() == p)) poly.push_back(p);
  }
  while (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
  if (poly.size() < 3) {
    out.assign(points.begin(), points.end());
    return out;
  }
  out.reserve(points.size() / 4 + 8);
  for (const auto& p : points) {
    bool inside = true;
    for (std::size_t i = 0; i < poly.size() && inside; ++i) {
      inside = cross(poly[i], poly[(i + 1) % poly.size()], p) > 1e-9;
    }
    if (!inside) out.push_back(p);
  }
  return out;
}

std::vector<Point2> convex_hull(std::span<const Point2> points) {
  // Graham scan in Andrew's monotone-chain form: points sorted by (x, y), which
  // is a strict weak order even for nearly collinear input (a polar-angle sort
  // by cross products is not), then the lower and upper chains.
  std::vector<Point2> pts(points.begin(), points.end());
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Point2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 1e-12) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = pts.size() - 1; i-- > 0;) {  // upper chain
    const Point2 p = pts[i];
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p) <= 1e-12) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);  // the last point is the first
  if (hull.size() < 3) {
    // All collinear: the two ends.
    return {pts.front(), pts.back()};
  }
  // Start at the lowest (then leftmost) point.
  const auto first = std::min_element(hull.begin(), hull.end(), [](const Point2& a, const Point2& b) {
    return a.y < b.y || (a.y == b.y && a.x < b.x);
  });
  std::rotate(hull.begin(), first, hull.end());
  return hull;
}

Point2 axis_aligned_extent(std::span<const Point2> points) {
  if (points.empty()) return {0, 0};
  double x_lo = points[0].x, x_hi = x_lo, y_lo = points[0].y, y_hi = y_lo;
  for (const auto& p : points) {
    x_lo = std::min(x_lo, p.x);
    x_hi = std::max(x_hi, p.x);
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
  }
  return {x_hi - x_lo, y_hi - y_lo};
}

std::optional<Rectangle> min_area_rectangle(std::span<const Point2> hull) {
  const std::size_t n = hull.size();
  if (n == 0) return std::nullopt;
  if (n == 1) return Rectangle{hull[0], 0.0, 0.0, 0.0};
  if (n == 2) {
    const Point2 d = sub(hull[1], hull[0]);
    return Rectangle{{(hull[0].x + hull[1].x) / 2, (hull[0].y + hull[1].y) / 2},
                     wrap_axis_angle(std::atan2(d.y, d.x)), std::sqrt(dot(d, d)), 0.0};
  }
  // Rotating calipers: for each edge i the far point k (across the edge) and
  // the extreme points j (max along the edge) and m (min) move forward only.
  auto at = [&](std::size_t i) { return hull[i % n]; };
  std::size_t j = 1;
  std::size_t k = 1;
  std::size_t m = 0;
  Rectangle best{};
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = at(i);
    const Point2 e = sub(at(i + 1), a);
    const double len = std::sqrt(dot(e, e));
    if (len <= 0) continue;
    const Point2 u{e.x / len, e.y / len};
    const Point2 nrm{-u.y, u.x};  // left of the edge: the inside of a counter-clockwise hull
    if (i == 0) {
      k = 1;
      j = 1;
    }
    for (std::size_t g = 0; g < n && dot(sub(at(k + 1), a), nrm) > dot(sub(at(k), a), nrm); ++g) ++k;
    for (std::size_t g = 0; g < n && dot(sub(at(j + 1), a), u) > dot(sub(at(j), a), u); ++g) ++j;
    if (i == 0) m = k;
    for (std::size_t g = 0; g < n && dot(sub(at(m + 1), a), u) < dot(sub(at(m), a), u); ++g) ++m;
    const double u_hi = dot(sub(at(j), a), u);
    const double u_lo = dot(sub(at(m), a), u);
    const double h = dot(sub(at(k), a), nrm);
    const double area = (u_hi - u_lo) * h;
    if (area < best_area) {
      best_area = area;
      const double cu = (u_hi + u_lo) / 2;
      best.center = {a.x + u.x * cu + nrm.x * h / 2, a.y + u.y * cu + nrm.y * h / 2};
      best.heading = std::atan2(u.y, u.x);
      best.length = u_hi - u_lo;
      best.width = h;
    }
  }
  if (best.width > best.length) {
    std::swap(best.width, best.length);
    best.heading += std::numbers::pi / 2;
  }
  best.heading = wrap_axis_angle(best.heading);
  return best;
}

std::optional<double> near_face_direction(std::span<const Point2> points, Point2 sensor, double sector_m,
                                          double min_length_m, double max_rms_m, std::size_t min_sectors) {
  min_sectors = std::max<std::size_t>(min_sectors, 3);
  if (points.size() < min_sectors || !(sector_m > 0)) return std::nullopt;
  const Point2 c = centroid(points);
  const Point2 view = sub(c, sensor);
  const double range = std::sqrt(dot(view, view));
  if (range < 1e-6) return std::nullopt;
  // Bearings relative to the direction of the cluster as their tangents (no
  // wrap at +-pi, no atan2); a cluster reaching beside the sensor has no near face.
  double a_lo = std::numeric_limits<double>::infinity();
  double a_hi = -a_lo;
  auto azimuth = [&](Point2 p) {
    const Point2 v = sub(p, sensor);
    return (view.x * v.y - view.y * v.x) / dot(view, v);
  };
  for (const auto& p : points) {
    if (dot(view, sub(p, sensor)) <= 0.1 * range * range) return std::nullopt;
    const double a = azimuth(p);
    a_lo = std::min(a_lo, a);
    a_hi = std::max(a_hi, a);
  }
  constexpr std::size_t kMaxSectors = 64;
  const std::size_t sectors =
      std::clamp<std::size_t>(static_cast<std::size_t>((a_hi - a_lo) * range / sector_m) + 1, 1, kMaxSectors);
  std::array<double, kMaxSectors> nearest2;
  std::array<Point2, kMaxSectors> nearest;
  nearest2.fill(std::numeric_limits<double>::infinity());
  const double per_sector = static_cast<double>(sectors) / std::max(a_hi - a_lo, 1e-9);
  for (const auto& p : points) {
    const auto k = std::min(sectors - 1, static_cast<std::size_t>((azimuth(p) - a_lo) * per_sector));
    const double d2 = dist2(p, sensor);
    if (d2 < nearest2[k]) {
      nearest2[k] = d2;
      nearest[k] = p;
    }
  }
  std::array<Point2, kMaxSectors> face;
  std::size_t n = 0;
  for (std::size_t k = 0; k < sectors; ++k) {
    if (std::isfinite(nearest2[k])) face[n++] = sub(nearest[k], c);  // shifted by the centroid for range
  }
  if (n < min_sectors) return std::nullopt;
  // Principal axis of face[0, m): through their mean, its direction and the
  // RMS distance off it.
  struct Axis {
    Point2 mean;
    double direction, rms;
    [[nodiscard]] double off(Point2 p) const {
      return std::abs(-(p.x - mean.x) * std::sin(direction) + (p.y - mean.y) * std::cos(direction));
    }
  };
  auto axis = [&](std::size_t m) {
    const Point2 mean = centroid({face.data(), m});
    double cxx = 0, cxy = 0, cyy = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const double x = face[k].x - mean.x, y = face[k].y - mean.y;
      cxx += x * x;
      cxy += x * y;
      cyy += y * y;
    }
    const double half_trace = 0.5 * (cxx + cyy);
    const double minor = half_trace - std::sqrt(std::max(0.0, half_trace * half_trace - (cxx * cyy - cxy * cxy)));
    return Axis{mean, 0.5 * std::atan2(2.0 * cxy, cxx - cyy), std::sqrt(std::max(0.0, minor) / static_cast<double>(m))};
  };
  // A stray return (a mirror, the far side through the glass) in a quarter of
  // the sectors at most is dropped, the one farthest off the line first.
  const std::size_t min_kept = (3 * n + 3) / 4;
  Axis a = axis(n);
  while (a.rms > max_rms_m && n > min_kept) {
    std::size_t worst = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (a.off(face[k]) > a.off(face[worst])) worst = k;
    }
    face[worst] = face[--n];
    a = axis(n);
  }
  if (a.rms > max_rms_m) return std::nullopt;
  // The start of a side seen beside the face (an L with a short leg) tilts
  // the line by a few degrees: returns more than twice the RMS off it go.
  const double limit = 2.0 * a.rms;
  const auto kept = static_cast<std::size_t>(
      std::count_if(face.begin(), face.begin() + static_cast<std::ptrdiff_t>(n),
                    [&](Point2 p) { return a.off(p) <= limit; }));
  if (kept >= min_kept && kept >= 3 && kept < n) {
    const Axis line = a;
    n = static_cast<std::size_t>(std::remove_if(face.begin(), face.begin() + static_cast<std::ptrdiff_t>(n),
                                                [&](Point2 p) { return line.off(p) > limit; }) -
                                 face.begin());
    a = axis(n);
  }
  const double ch = std::cos(a.direction), sh = std::sin(a.direction);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = face[k].x * ch + face[k].y * sh;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  if (hi - lo < min_length_m) return std::nullopt;
  return wrap_axis_angle(a.direction);
}

double three_point_heading(std::span<const Point2> hull, std::span<const Point2> points, Point2 sensor,
                           double support_distance_m) {
  if (hull.size() < 2) return 0.0;
  const Point2 view = sub(centroid(hull), sensor);
  // Azimuths relative to the direction of the cluster: no wrap at +-pi.
  std::size_t i_min = 0;
  std::size_t i_max = 0;
  std::size_t i_near = 0;
  double a_min = std::numeric_limits<double>::infinity();
  double a_max = -a_min;
  double r_min = a_min;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2 v = sub(hull[i], sensor);
    const double a = std::atan2(view.x * v.y - view.y * v.x, dot(view, v));
    if (a < a_min) {
      a_min = a;
      i_min = i;
    }
    if (a > a_max) {
      a_max = a;
      i_max = i;
    }
    const double r = dot(v, v);
    if (r < r_min) {
      r_min = r;
      i_near = i;
    }
  }
  const Point2 p0 = hull[i_near];
  const Point2 p1 = hull[i_min];
  const Point2 p2 = hull[i_max];
  const double tol2 = support_distance_m * support_distance_m;
  auto support = [&](Point2 a, Point2 b) {
    if (dist2(a, b) < 1e-12) return std::size_t{0};
    std::size_t count = 0;
    for (const auto& p : points) count += segment_distance2(p, a, b) <= tol2 ? 1 : 0;
    return count;
  };
  Point2 a = p1;
  Point2 b = p2;  // one face seen (the nearest point lies on the line between the extremes)
  if (segment_distance2(p0, p1, p2) > tol2) {
    const std::size_t s1 = support(p0, p1);
    const std::size_t s2 = support(p0, p2);
    a = p0;
    b = (s1 > s2 || (s1 == s2 && dist2(p0, p1) >= dist2(p0, p2))) ? p1 : p2;
  }
  if (dist2(a, b) < 1e-12) return 0.0;
  double heading = std::atan2(b.y - a.y, b.x - a.x);
  // The direction of the leg refined by the principal axis of its supporting
  // points (the hull points alone carry the range noise of single returns);
  // only for a leg long against the support band.
  if (std::sqrt(dist2(a, b)) <= 4 * support_distance_m) return wrap_axis_angle(heading);
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : points) {
    if (segment_distance2(p, a, b) > tol2) continue;
    // Shifted by `a` for numerical range.
    const double x = p.x - a.x;
    const double y = p.y - a.y;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
  }
  if (n >= 3) {
    const double cxx = sxx - sx * sx / n;
    const double cxy = sxy - sx * sy / n;
    const double cyy = syy - sy * sy / n;
    heading = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  }
  return wrap_axis_angle(heading);
}

double lshape_heading(std::span<const Point2> points, double angle_step_rad, double min_distance_m) {
  if (points.size() < 2 || !(angle_step_rad > 0)) return 0.0;
  double best_theta = 0.0;
  double best_score = -1.0;
  std::vector<double> c1(points.size());
  std::vector<double> c2(points.size());
  for (double theta = 0.0; theta < std::numbers::pi / 2; theta += angle_step_rad) {
    const double ct = std::cos(theta);
    const double st = std::sin(theta);
    double lo1 = std::numeric_limits<double>::infinity();
    double hi1 = -lo1;
    double lo2 = lo1;
    double hi2 = hi1;
    for (std::size_t i = 0; i < points.size(); ++i) {
      c1[i] = points[i].x * ct + points[i].y * st;
      c2[i] = -points[i].x * st + points[i].y * ct;
      lo1 = std::min(lo1, c1[i]);
      hi1 = std::max(hi1, c1[i]);
      lo2 = std::min(lo2, c2[i]);
      hi2 = std::max(hi2, c2[i]);
    }
    // Closeness criterion (Zhang et al. 2017, Alg. 4): each point scores by
    // its distance to the nearer of the two nearest edges.
    double score = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double d1 = std::min(hi1 - c1[i], c1[i] - lo1);
      const double d2 = std::min(hi2 - c2[i], c2[i] - lo2);
      score += 1.0 / std::max(std::min(d1, d2), min_distance_m);
    }
    if (score > best_score) {
      best_score = score;
      best_theta = theta;
    }
  }
  return wrap_axis_angle(best_theta);
}

Rectangle enclosing_rectangle(std::span<const Point2> points, double heading) {
  Rectangle r;
  r.heading = heading;
  if (points.empty()) return r;
  const double ch = std::cos(heading);
  const double sh = std::sin(heading);
  const auto [u_lo, u_hi] = extent(points, ch, sh);
  const auto [v_lo, v_hi] = extent(points, -sh, ch);
  const double cu = (u_lo + u_hi) / 2;
  const double cv = (v_lo + v_hi) / 2;
  r.center = {cu * ch - cv * sh, cu * sh + cv * ch};
  r.length = u_hi - u_lo;
  r.width = v_hi - v_lo;
  return r;
}

BoxFitter::BoxFitter(const BoxFitConfig& config) : config_(config) {
  config::throw_if_problems("box fitting", problems(config_));
}

ObjectClass BoxFitter::classify(double length, double width, double height, double top_extent_ratio) const {
  return class_size(length, width, height, top_extent_ratio).first;
}

std::pair<ObjectClass, const ClassSize*> BoxFitter::class_size(double length, double width, double height,
                                                               double top_extent_ratio) const {
  auto fits = [&](const ClassSize& c) {
    return length >= c.min_length_m && length <= c.max_length_m && width <= c.max_width_m &&
           height >= c.min_height_m && height <= c.max_height_m;
  };
  if (fits(config_.pedestrian)) return {ObjectClass::kPedestrian, &config_.pedestrian};
  // A bicycle and its rider: narrow, and the top third (the rider) much shorter than the bicycle.
  if (fits(config_.cyclist) && top_extent_ratio < 0.6) return {ObjectClass::kCyclist, &config_.cyclist};
  if (fits(config_.car)) return {ObjectClass::kCar, &config_.car};
  if (fits(config_.van)) return {ObjectClass::kCar, &config_.van};
  if (fits(config_.truck)) return {ObjectClass::kTruck, &config_.truck};
  return {ObjectClass::kUnknown, nullptr};
}

std::optional<FitResult> BoxFitter::fit(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                                        double ground_z_m, const OcclusionMap* occlusion, std::int32_t self) {
  if (cluster.empty()) return std::nullopt;
  // 1. Project onto the ground plane; z range for the height.
  points_.clear();
  points_.reserve(cluster.size());
  double z_lo = std::numeric_limits<double>::infinity();
  double z_hi = -z_lo;
  for (const auto i : cluster) {
    const auto& p = cloud.points[i];
    points_.push_back({p.x_m, p.y_m});
    z_lo = std::min(z_lo, static_cast<double>(p.z_m));
    z_hi = std::max(z_hi, static_cast<double>(p.z_m));
  }
  // A cluster whose bounding box already has a side over sqrt(2) x the
  // footprint limit cannot fit (every enclosing rectangle is at least that
  // long): drop it before the hull (walls are the largest clusters).
  const Point2 aligned = axis_aligned_extent(points_);
  if (std::max(aligned.x, aligned.y) > std::numbers::sqrt2 * config_.max_footprint_m) {
    return std::nullopt;
  }
  // 2.-4. Interior points out, Graham scan, rotating calipers.
  const std::vector<Point2> candidates = drop_interior_points(points_);
  const std::vector<Point2> hull = convex_hull(candidates);
  const std::optional<Rectangle> min_rect = min_area_rectangle(hull);
  if (!min_rect || min_rect->length > config_.max_footprint_m) return std::nullopt;

  // 5. Heading.
  const Point2 sensor{0, 0};
  double heading = min_rect->heading;
  std::optional<double> near_face;  // direction of a straight face toward the sensor no wider than a vehicle
  switch (config_.heading) {
    case HeadingMethod::kThreePoint: {
      heading = three_point_heading(hull, points_, sensor, config_.leg_support_distance_m);
      // One face no wider than a vehicle nearest the sensor (a rear or a
      // front): its direction, not the hull's, whose extreme points may be
      // the roof's or a mirror's.
      // (A cluster smaller than a face has none: most are.)
      if (config_.face_max_rms_m > 0 && std::hypot(aligned.x, aligned.y) >= config_.face_min_length_m) {
        const auto face = near_face_direction(points_, sensor, config_.face_sector_m, config_.face_min_length_m,
                                              config_.face_max_rms_m, config_.face_min_points);
        if (face) {
          const auto [f_lo, f_hi] = extent(hull, std::cos(*face), std::sin(*face));
          if (f_hi - f_lo <= std::max(config_.car.max_width_m, config_.van.max_width_m)) near_face = face;
        }
        // The face's line is coarser than the legs refined by all their
        // supporting points: it replaces a heading off by more than
        // face_override_deg (modulo 90 deg: a rectangle's sides).
        if (near_face && std::abs(std::remainder(heading - *near_face, std::numbers::pi / 2)) >
                             config_.face_override_deg * std::numbers::pi / 180.0) {
          heading = *near_face;
        }
      }
      break;
    }
    case HeadingMethod::kLShape:
      heading = lshape_heading(points_, config_.lshape_angle_step_rad, config_.lshape_min_distance_m);
      break;
    case HeadingMethod::kMinAreaRect:
      break;
  }
  FitResult out;
  out.visible = enclosing_rectangle(hull, heading);

  // 6. Height: the z range, its bottom extended to the local ground when near.
  double bottom = z_lo;
  if (ground_z_m < z_lo && z_lo - ground_z_m <= config_.max_ground_gap_m) bottom = ground_z_m;
  const double height = z_hi - bottom;

  // 7. Class by the visible size, then expand vehicles along the hidden sides.
  const double ch = std::cos(heading);
  const double sh = std::sin(heading);
  auto [u_lo, u_hi] = extent(hull, ch, sh);
  auto [v_lo, v_hi] = extent(hull, -sh, ch);
  const double vis_u = u_hi - u_lo;
  const double vis_v = v_hi - v_lo;
  const double vis_long = std::max(vis_u, vis_v);
  const double vis_short = std::min(vis_u, vis_v);
  // Extent along the longer visible axis of the points in the top third.
  double top_lo = std::numeric_limits<double>::infinity();
  double top_hi = -top_lo;
  const double top_z = z_hi - height / 3.0;
  const bool long_is_u = vis_u >= vis_v;
  for (std::size_t k = 0; k < cluster.size(); ++k) {
    if (cloud.points[cluster[k]].z_m < top_z) continue;
    const Point2 p = points_[k];
    const double c = long_is_u ? p.x * ch + p.y * sh : -p.x * sh + p.y * ch;
    top_lo = std::min(top_lo, c);
    top_hi = std::max(top_hi, c);
  }
  const double top_ratio = vis_long > 1e-6 && top_hi >= top_lo ? (top_hi - top_lo) / vis_long : 1.0;
  auto [cls, class_size_of] = class_size(vis_long, vis_short, height, top_ratio);
  if (cls == ObjectClass::kCar && vis_short <= config_.cyclist.max_width_m && vis_long <= config_.cyclist.max_length_m) {
    // A car's faces lie across the line of sight, and a car is never this narrow across it: a thin short
    // cluster whose long side runs along the line of sight is a bicycle seen from behind or ahead (its
    // rider's head between two beams, so the top-third test missed the rider), or no vehicle.
    const double long_axis = long_is_u ? heading : heading + std::numbers::pi / 2;
    const double sight = std::atan2(out.visible.center.y, out.visible.center.x);
    if (std::abs(std::remainder(long_axis - sight, std::numbers::pi)) < std::numbers::pi / 4) {
      const bool cyclist = height >= config_.cyclist.min_height_m && height <= config_.cyclist.max_height_m;
      cls = cyclist ? ObjectClass::kCyclist : ObjectClass::kUnknown;
      class_size_of = cyclist ? &config_.cyclist : nullptr;
    }
  }
  if ((cls == ObjectClass::kCar || cls == ObjectClass::kTruck) && config_.min_vehicle_spread_m > 0 &&
      minor_spread(points_) < config_.min_vehicle_spread_m) {
    cls = ObjectClass::kUnknown;  // one plane: a wall or fence, not a vehicle
    class_size_of = nullptr;
  }
  if ((cls == ObjectClass::kCar || cls == ObjectClass::kTruck) && config_.max_vehicle_surface_scatter > 0) {
    out.surface_scatter = scatter_.median(cloud, cluster, config_.surface_scatter_radius_m);
    if (out.surface_scatter > config_.max_vehicle_surface_scatter) {
      cls = ObjectClass::kUnknown;  // no smooth surfaces: vegetation, not a vehicle
      class_size_of = nullptr;
    }
  }
  if ((cls == ObjectClass::kCar || cls == ObjectClass::kTruck) && config_.min_tall_vehicle_fill > 0 && beams_) {
    heights_.clear();
    for (const auto i : cluster) heights_.push_back(cloud.points[i].z_m);
    const auto q95 = heights_.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(heights_.size() - 1));
    std::nth_element(heights_.begin(), q95, heights_.end());
    if (static_cast<double>(*q95) - bottom > config_.tall_vehicle_height_m) {
      // The silhouette: the bearings and elevations the cluster's returns span
      // (bearings by their tangents about the cluster's direction: small spans).
      const Point2 view = out.visible.center;
      const double range = std::sqrt(dot(view, view));
      double b_lo = std::numeric_limits<double>::infinity(), b_hi = -b_lo, e_lo = b_lo, e_hi = -b_lo;
      for (const auto i : cluster) {
        const auto& p = cloud.points[i];
        const double along = view.x * p.x_m + view.y * p.y_m;
        if (along <= 0.1 * range * range) continue;  // beside the sensor: no silhouette to speak of
        const double b = (view.x * p.y_m - view.y * p.x_m) / along;
        const double e = p.z_m / std::sqrt(p.x_m * p.x_m + p.y_m * p.y_m);
        b_lo = std::min(b_lo, b), b_hi = std::max(b_hi, b);
        e_lo = std::min(e_lo, e), e_hi = std::max(e_hi, e);
      }
      const double solid = b_hi > b_lo ? beams_->solid_returns(std::atan(b_hi) - std::atan(b_lo), e_lo, e_hi) : 0.0;
      if (solid > 0) {
        out.face_fill = static_cast<double>(cluster.size()) / solid;
        if (out.face_fill < config_.min_tall_vehicle_fill) {
          cls = ObjectClass::kUnknown;  // sparse: a tree, pole or group of people, not a van or truck
          class_size_of = nullptr;
        }
      }
    }
  }
  bool length_along_u = long_is_u;
  if ((cls == ObjectClass::kCar || cls == ObjectClass::kTruck) && config_.expand_partial_views) {
    const ClassSize& size = *class_size_of;
    // One face no longer than a vehicle is wide: the rear or the front; the
    // length runs away from the sensor. So too when the roof behind a rear
    // makes the footprint square: the straight face nearest the sensor runs
    // along the longer visible side.
    const double long_axis = long_is_u ? heading : heading + std::numbers::pi / 2;
    const bool face_along_long =
        near_face && std::abs(std::remainder(long_axis - *near_face, std::numbers::pi)) < std::numbers::pi / 9;
    if (vis_long <= size.max_width_m && (vis_short < 0.5 * size.typical_width_m || face_along_long)) {
      length_along_u = !length_along_u;
    }
    const double target_u = length_along_u ? size.typical_length_m : size.typical_width_m;
    const double target_v = length_along_u ? size.typical_width_m : size.typical_length_m;
    const double su = sensor.x * ch + sensor.y * sh;
    const double sv = -sensor.x * sh + sensor.y * ch;
    const Point2 axis_u{ch, sh}, axis_v{-sh, ch};
    const bool check = config_.expand_only_if_hidden && occlusion != nullptr;
    const double margin = config_.occlusion_margin_m;
    const bool grow_u = !check || continuation_hidden(u_lo, u_hi, target_u, su, v_lo, v_hi, sv, axis_u, axis_v,
                                                      *occlusion, self, margin);
    const bool grow_v = !check || continuation_hidden(v_lo, v_hi, target_v, sv, u_lo, u_hi, su, axis_v, axis_u,
                                                      *occlusion, self, margin);
    if (grow_u) grow_away(u_lo, u_hi, target_u, su);
    if (grow_v) grow_away(v_lo, v_hi, target_v, sv);
    out.expanded = (u_hi - u_lo) > vis_u + 1e-9 || (v_hi - v_lo) > vis_v + 1e-9;
  } else if (cls == ObjectClass::kPedestrian && config_.expand_partial_views) {
    // A body's far half is never in view: the returns span its near surface,
    // and the box grows away from the sensor to a person's typical footprint
    // (no occlusion test: nothing else could have shown that half).
    const ClassSize& size = *class_size_of;
    grow_away(u_lo, u_hi, long_is_u ? size.typical_length_m : size.typical_width_m, sensor.x * ch + sensor.y * sh);
    grow_away(v_lo, v_hi, long_is_u ? size.typical_width_m : size.typical_length_m, -sensor.x * sh + sensor.y * ch);
    out.expanded = (u_hi - u_lo) > vis_u + 1e-9 || (v_hi - v_lo) > vis_v + 1e-9;
  }
  const double cu = (u_lo + u_hi) / 2;
  const double cv = (v_lo + v_hi) / 2;
  DetectedBox& box = out.box;
  box.center_x = cu * ch - cv * sh;
  box.center_y = cu * sh + cv * ch;
  box.center_z = (z_hi + bottom) / 2;
  box.height = height;
  if (length_along_u) {
    box.length = u_hi - u_lo;
    box.width = v_hi - v_lo;
    box.yaw = wrap_axis_angle(heading);
  } else {
    box.length = v_hi - v_lo;
    box.width = u_hi - u_lo;
    box.yaw = wrap_axis_angle(heading + std::numbers::pi / 2);
  }
  // What the returns span: a box grown beyond it is a partial view.
  box.visible_length = static_cast<float>(length_along_u ? vis_u : vis_v);
  box.visible_width = static_cast<float>(length_along_u ? vis_v : vis_u);
  box.class_label = cls;
  box.point_count = static_cast<std::uint32_t>(cluster.size());

  // 8. Score from point count, fit quality and range.
  std::size_t on_edge = 0;
  const Rectangle& vr = out.visible;
  const auto [vu_lo, vu_hi] = extent(hull, ch, sh);
  const auto [vv_lo, vv_hi] = extent(hull, -sh, ch);
  for (const auto& p : points_) {
    const double pu = p.x * ch + p.y * sh;
    const double pv = -p.x * sh + p.y * ch;
    const double d = std::min(std::min(pu - vu_lo, vu_hi - pu), std::min(pv - vv_lo, vv_hi - pv));
    on_edge += d <= config_.edge_tolerance_m ? 1 : 0;
  }
  out.fit_quality = static_cast<double>(on_edge) / static_cast<double>(points_.size());
  const double range = std::hypot(box.center_x, box.center_y);
  const double points_factor = 1.0 - std::exp(-static_cast<double>(cluster.size()) / config_.score_points_scale);
  const double range_factor = 1.0 / (1.0 + (range / config_.score_half_range_m) * (range / config_.score_half_range_m));
  const double class_factor = cls == ObjectClass::kUnknown ? config_.unknown_class_score_factor : 1.0;
  box.score = static_cast<float>(
      std::clamp(points_factor * (0.5 + 0.5 * out.fit_quality) * (0.5 + 0.5 * range_factor) * class_factor, 0.0, 1.0));

  // 9. Position covariance: radial / tangential sigma growing with range, plus
  // the shift that the expansion of a partial view made (half of it as sigma).
  const double sr = config_.sigma_base_m + config_.sigma_radial_per_range * range;
  const double st = config_.sigma_base_m + config_.sigma_tangential_per_range * range;
  const double ca = range > 1e-9 ? box.center_x / range : 1.0;
  const double sa = range > 1e-9 ? box.center_y / range : 0.0;
  const double dx = box.center_x - vr.center.x;
  const double dy = box.center_y - vr.center.y;
  const double shift2 = dx * dx + dy * dy;
  double cxx = sr * sr * ca * ca + st * st * sa * sa + 0.25 * dx * dx + 0.01 * shift2;
  double cyy = sr * sr * sa * sa + st * st * ca * ca + 0.25 * dy * dy + 0.01 * shift2;
  double cxy = (sr * sr - st * st) * ca * sa + 0.25 * dx * dy;
  const double sz = config_.sigma_z_m + config_.sigma_radial_per_range * range;
  box.position_covariance = {cxx, cxy, 0.0, cxy, cyy, 0.0, 0.0, 0.0, sz * sz};
  return out;
}

}  // namespace cooptraj::detection
