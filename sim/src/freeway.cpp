// Analytic freeway geometry and its lanelet map (see freeway.hpp).

#include "cooptraj/sim/freeway.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace cooptraj::sim {

using worldmodel::AttributeList;
using worldmodel::Lanelet;
using worldmodel::LineString;
using worldmodel::MapPoint;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("freeway spec: " + what);
}

double curvature(const FreewaySpec& s) { return s.curve_angle_rad == 0 ? 0.0 : std::copysign(1.0 / s.curve_radius_m, s.curve_angle_rad); }
double arc_length(const FreewaySpec& s) { return std::abs(s.curve_angle_rad) * s.curve_radius_m; }

}  // namespace

FreewayGeometry::FreewayGeometry(const FreewaySpec& spec) : spec_(spec) {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0; };
  require(spec.lanes >= 1 && spec.lanes <= 20, "lanes must be in 1..20");
  require(finite_positive(spec.lane_width_m), "lane_width_m must be > 0");
  require(std::isfinite(spec.straight_in_m) && spec.straight_in_m >= 0, "straight_in_m must be >= 0");
  require(std::isfinite(spec.straight_out_m) && spec.straight_out_m >= 0, "straight_out_m must be >= 0");
  require(finite_positive(spec.curve_radius_m), "curve_radius_m must be > 0");
  require(std::isfinite(spec.curve_angle_rad) && std::abs(spec.curve_angle_rad) < 6.0, "|curve_angle_rad| must be < 6");
  require(spec.curve_angle_rad >= 0 || spec.curve_radius_m > (spec.lanes + 1) * spec.lane_width_m,
          "a right turn needs curve_radius_m larger than the road width");
  require(finite_positive(spec.lanelet_length_m), "lanelet_length_m must be > 0");
  require(finite_positive(spec.sample_spacing_m), "sample_spacing_m must be > 0");
  require(std::isfinite(spec.start_x_m) && std::isfinite(spec.start_y_m) && std::isfinite(spec.start_heading_rad) &&
              std::isfinite(spec.elevation_m),
          "start pose and elevation must be finite");
  require(length_m() > 0, "the road has zero length");
  if (spec.on_ramp) {
    require(finite_positive(spec.ramp_entry_length_m), "ramp_entry_length_m must be > 0");
    require(std::isfinite(spec.ramp_angle_rad) && spec.ramp_angle_rad >= 0 && spec.ramp_angle_rad <= 0.5,
            "ramp_angle_rad must be in [0, 0.5]");
    require(std::isfinite(spec.ramp_merge_start_m) && spec.ramp_merge_start_m >= 0, "ramp_merge_start_m must be >= 0");
    require(finite_positive(spec.acceleration_length_m), "acceleration_length_m must be > 0");
    require(finite_positive(spec.taper_length_m), "taper_length_m must be > 0");
    require(spec.ramp_merge_start_m + spec.acceleration_length_m + spec.taper_length_m <= spec.straight_in_m,
            "the on-ramp (merge start + acceleration + taper) must lie on the first straight");
  }
}

double FreewayGeometry::length_m() const { return spec_.straight_in_m + arc_length(spec_) + spec_.straight_out_m; }

FreewayPose FreewayGeometry::at(double u, double offset_right_m) const {
  u = std::clamp(u, 0.0, length_m());
  const double h0 = spec_.start_heading_rad;
  const double k = curvature(spec_);
  const double la = arc_length(spec_);
  double x = spec_.start_x_m, y = spec_.start_y_m, h = h0;
  const double l1 = std::min(u, spec_.straight_in_m);
  x += l1 * std::cos(h0);
  y += l1 * std::sin(h0);
  if (u > spec_.straight_in_m && k != 0) {
    const double v = std::min(u - spec_.straight_in_m, la);
    h = h0 + k * v;
    x += (std::sin(h) - std::sin(h0)) / k;
    y -= (std::cos(h) - std::cos(h0)) / k;
  }
  if (u > spec_.straight_in_m + la) {
    const double v = u - spec_.straight_in_m - la;
    x += v * std::cos(h);
    y += v * std::sin(h);
  }
  return {x + offset_right_m * std::sin(h), y - offset_right_m * std::cos(h), h};
}

double FreewayGeometry::offset_arc_length_m(double u, double offset_right_m) const {
  u = std::clamp(u, 0.0, length_m());
  // ds = (1 + kappa * offset) du on the arc: s = u + offset * (heading(u) - heading(0)).
  return u + offset_right_m * (at(u, 0).heading_rad - spec_.start_heading_rad);
}

double FreewayGeometry::lane_centre_offset_m(int lane) const { return (lane - 0.5) * spec_.lane_width_m; }

double FreewayGeometry::ramp_entry_length_m() const { return spec_.ramp_entry_length_m; }

double FreewayGeometry::ramp_length_m() const {
  const double slope = spec_.lane_width_m / (2 * spec_.taper_length_m);
  return spec_.ramp_entry_length_m + spec_.acceleration_length_m + spec_.taper_length_m * std::sqrt(1 + slope * slope);
}

FreewayPose FreewayGeometry::ramp_centre(double s) const {
  const double w = spec_.lane_width_m;
  const double oc = lane_centre_offset_m(spec_.lanes + 1);
  const FreewayPose join = at(spec_.ramp_merge_start_m, oc);
  const double entry = spec_.ramp_entry_length_m;
  if (s <= entry) {
    const double h = join.heading_rad + spec_.ramp_angle_rad;
    const double back = entry - s;
    return {join.x_m - back * std::cos(h), join.y_m - back * std::sin(h), h};
  }
  s -= entry;
  if (s <= spec_.acceleration_length_m) return at(spec_.ramp_merge_start_m + s, oc);
  s -= spec_.acceleration_length_m;
  const double slope = w / (2 * spec_.taper_length_m);
  const double du = std::min(s / std::sqrt(1 + slope * slope), spec_.taper_length_m);
  const double tau = du / spec_.taper_length_m;
  const double u = spec_.ramp_merge_start_m + spec_.acceleration_length_m + du;
  FreewayPose p = at(u, spec_.lanes * w + 0.5 * w * (1 - tau));
  p.heading_rad += std::atan(slope);  // the centre drifts left (towards the road) along the taper
  return p;
}

namespace {

class Builder {
 public:
  explicit Builder(const FreewaySpec& spec) : spec_(spec), geo_(spec), next_id_(spec.first_id) {}

  FreewayMap build() {
    const FreewaySpec& s = spec_;
    const double w = s.lane_width_m;
    const int lanes = s.lanes;
    // Cuts along the reference line.
    std::vector<double> breaks{0.0, s.straight_in_m, s.straight_in_m + arc_length(s), geo_.length_m()};
    const double a0 = s.ramp_merge_start_m;
    const double a1 = a0 + s.acceleration_length_m;
    const double a2 = a1 + s.taper_length_m;
    if (s.on_ramp) breaks.insert(breaks.end(), {a0, a1, a2});
    std::sort(breaks.begin(), breaks.end());
    std::vector<double> cuts;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
      const double span = breaks[i + 1] - breaks[i];
      if (span <= 1e-9) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil(span / s.lanelet_length_m - 1e-9)));
      for (int p = 0; p < pieces; ++p) cuts.push_back(breaks[i] + span * p / pieces);
    }
    cuts.push_back(geo_.length_m());

    // Shared cut nodes of the main boundaries (offset j * w, j = 0..lanes).
    std::vector<std::vector<std::size_t>> cut_node(cuts.size());
    for (std::size_t k = 0; k < cuts.size(); ++k) {
      for (int j = 0; j <= lanes; ++j) cut_node[k].push_back(point(geo_.at(cuts[k], j * w)));
    }
    std::map<std::pair<std::size_t, int>, std::size_t> centre_cut;  // (cut, lane) -> point
    auto centre_cut_node = [&](std::size_t k, int lane, const FreewayPose& p) {
      const auto key = std::make_pair(k, lane);
      if (const auto it = centre_cut.find(key); it != centre_cut.end()) return it->second;
      return centre_cut[key] = point(p);
    };
    std::map<std::size_t, std::size_t> outer_cut;  // cut -> node of the ramp lane's outer bound

    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double u0 = cuts[k], u1 = cuts[k + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((u1 - u0) / s.sample_spacing_m - 1e-9)));
      auto sample_line = [&](std::size_t first, std::size_t last, auto&& offset_at) {
        std::vector<std::size_t> pts{first};
        for (int i = 1; i < n; ++i) {
          const double u = u0 + (u1 - u0) * i / n;
          pts.push_back(point(geo_.at(u, offset_at(u))));
        }
        pts.push_back(last);
        return pts;
      };
      const bool in_accel = s.on_ramp && u0 >= a0 - 1e-9 && u1 <= a1 + 1e-9;
      const bool in_taper = s.on_ramp && u0 >= a1 - 1e-9 && u1 <= a2 + 1e-9;
      std::vector<std::size_t> boundary(lanes + 1);
      for (int j = 0; j <= lanes; ++j) {
        const bool edge = j == 0 || (j == lanes && !in_accel && !in_taper);
        boundary[j] = line(sample_line(cut_node[k][j], cut_node[k + 1][j], [&](double) { return j * w; }),
                           {{"type", "line_thin"}, {"subtype", edge ? "solid" : "dashed"}});
      }
      for (int lane = 1; lane <= lanes; ++lane) {
        const double oc = geo_.lane_centre_offset_m(lane);
        std::optional<std::size_t> centre;
        if (s.write_centerlines) {
          centre = line(sample_line(centre_cut_node(k, lane, geo_.at(u0, oc)), centre_cut_node(k + 1, lane, geo_.at(u1, oc)),
                                    [&](double) { return oc; }),
                        {{"type", "centerline"}});
        }
        lanelet(boundary[lane - 1], boundary[lane], centre, {kInvalidId, FreewayLanelet::Part::kMain, lane, u0, u1});
      }
      if (in_accel || in_taper) {
        auto outer_node = [&](std::size_t cut) {
          if (const auto it = outer_cut.find(cut); it != outer_cut.end()) return it->second;
          return outer_cut[cut] = point(geo_.at(cuts[cut], (lanes + 1) * w));
        };
        const auto taper_offset = [&](double u) { return (lanes + 1) * w - w * std::clamp((u - a1) / (a2 - a1), 0.0, 1.0); };
        std::size_t first = 0, last = 0;
        if (in_accel) {
          first = outer_node(k);
          last = outer_node(k + 1);
        } else {
          first = outer_cut.count(k) ? outer_cut[k] : (outer_cut[k] = point(geo_.at(u0, taper_offset(u0))));
          last = u1 >= a2 - 1e-9 ? cut_node[k + 1][lanes] : (outer_cut[k + 1] = point(geo_.at(u1, taper_offset(u1))));
        }
        const std::size_t right = in_accel
                                      ? line(sample_line(first, last, [&](double) { return (lanes + 1) * w; }),
                                             {{"type", "line_thin"}, {"subtype", "solid"}})
                                      : line(sample_line(first, last, taper_offset), {{"type", "line_thin"}, {"subtype", "solid"}});
        std::optional<std::size_t> centre;
        if (s.write_centerlines) {
          const auto centre_offset = [&](double u) { return in_accel ? (lanes + 0.5) * w : 0.5 * (lanes * w + taper_offset(u)); };
          centre = line(sample_line(centre_cut_node(k, lanes + 1, geo_.at(u0, centre_offset(u0))),
                                    centre_cut_node(k + 1, lanes + 1, geo_.at(u1, centre_offset(u1))), centre_offset),
                        {{"type", "centerline"}});
        }
        lanelet(boundary[lanes], right, centre,
                {kInvalidId, in_accel ? FreewayLanelet::Part::kAcceleration : FreewayLanelet::Part::kTaper, lanes + 1, u0, u1});
      }
      if (s.on_ramp && std::abs(u0 - a0) < 1e-9) entry_join_ = {cut_node[k][lanes], outer_cut.at(k), k};
    }
    if (s.on_ramp) build_entry(a0);
    out_.map.rebuild_index();
    // Lanelets in driving order of their id; the entry was built last but is listed as built.
    return std::move(out_);
  }

 private:
  struct Join {
    std::size_t left = 0, right = 0, cut = 0;
  };

  void build_entry(double a0) {
    const FreewaySpec& s = spec_;
    const double w = s.lane_width_m;
    const double entry = s.ramp_entry_length_m;
    const FreewayPose start = geo_.ramp_centre(0);
    const double h = start.heading_rad;
    const Eigen::Vector2d normal_left(-std::sin(h), std::cos(h));
    const Eigen::Vector2d c0(start.x_m, start.y_m);
    const MapPoint& jl = out_.map.points[entry_join_.left];
    const MapPoint& jr = out_.map.points[entry_join_.right];
    const Eigen::Vector2d l0 = c0 + 0.5 * w * normal_left, r0 = c0 - 0.5 * w * normal_left;
    const Eigen::Vector2d l1(jl.x_m, jl.y_m), r1(jr.x_m, jr.y_m);
    const int pieces = std::max(1, static_cast<int>(std::ceil(entry / s.lanelet_length_m - 1e-9)));
    std::size_t left_prev = point(l0), right_prev = point(r0), centre_prev = point(c0);
    for (int p = 0; p < pieces; ++p) {
      const double f0 = static_cast<double>(p) / pieces, f1 = static_cast<double>(p + 1) / pieces;
      const int n = std::max(1, static_cast<int>(std::ceil((f1 - f0) * entry / s.sample_spacing_m - 1e-9)));
      const bool last = p + 1 == pieces;
      auto make = [&](std::size_t first, const Eigen::Vector2d& a, const Eigen::Vector2d& b, std::size_t end_node,
                      bool use_end) {
        std::vector<std::size_t> pts{first};
        for (int i = 1; i <= n; ++i) {
          const double f = f0 + (f1 - f0) * i / n;
          if (i == n && use_end) {
            pts.push_back(end_node);
          } else {
            pts.push_back(point(Eigen::Vector2d(a + f * (b - a))));
          }
        }
        return pts;
      };
      const FreewayPose join_centre = geo_.ramp_centre(entry);
      const Eigen::Vector2d c1(join_centre.x_m, join_centre.y_m);
      std::vector<std::size_t> lp = make(left_prev, l0, l1, entry_join_.left, last);
      std::vector<std::size_t> rp = make(right_prev, r0, r1, entry_join_.right, last);
      left_prev = lp.back();
      right_prev = rp.back();
      const std::size_t left = line(lp, {{"type", "line_thin"}, {"subtype", "solid"}});
      const std::size_t right = line(rp, {{"type", "line_thin"}, {"subtype", "solid"}});
      std::optional<std::size_t> centre;
      if (s.write_centerlines) {
        // The entry centre ends where the acceleration lane's centre starts.
        const std::size_t join_node = centre_join();
        std::vector<std::size_t> cp = make(centre_prev, c0, c1, join_node, last);
        centre_prev = cp.back();
        centre = line(cp, {{"type", "centerline"}});
      }
      lanelet(left, right, centre, {kInvalidId, FreewayLanelet::Part::kRampEntry, s.lanes + 1, a0, a0});
    }
  }

  /// The acceleration lane's first centre node (write_centerlines).
  std::size_t centre_join() const {
    for (std::size_t i = 0; i < out_.lanelets.size(); ++i) {
      if (out_.lanelets[i].part == FreewayLanelet::Part::kAcceleration) {
        const Lanelet& l = out_.map.lanelets[i];
        return out_.map.line_strings[*l.centerline].points.front();
      }
    }
    return 0;
  }

  std::size_t point(const FreewayPose& p) { return point(Eigen::Vector2d(p.x_m, p.y_m)); }
  std::size_t point(const Eigen::Vector2d& p) {
    MapPoint mp;
    mp.id = next_id_++;
    mp.x_m = p.x();
    mp.y_m = p.y();
    mp.z_m = spec_.elevation_m;
    out_.map.points.push_back(std::move(mp));
    return out_.map.points.size() - 1;
  }
  std::size_t line(std::vector<std::size_t> pts, AttributeList tags) {
    LineString l;
    l.id = next_id_++;
    l.points = std::move(pts);
    l.attributes = std::move(tags);
    out_.map.line_strings.push_back(std::move(l));
    return out_.map.line_strings.size() - 1;
  }
  void lanelet(std::size_t left, std::size_t right, std::optional<std::size_t> centre, FreewayLanelet info) {
    Lanelet l;
    l.id = next_id_++;
    l.left = left;
    l.right = right;
    l.centerline = centre;
    l.attributes = {{"type", "lanelet"}, {"subtype", "highway"}, {"location", "nonurban"}, {"one_way", "yes"},
                    {"participant:vehicle", "yes"}};
    info.id = l.id;
    out_.map.lanelets.push_back(std::move(l));
    out_.lanelets.push_back(info);
  }

  const FreewaySpec& spec_;
  FreewayGeometry geo_;
  Id next_id_;
  FreewayMap out_;
  Join entry_join_;
};

}  // namespace

FreewayMap make_freeway_map(const FreewaySpec& spec) { return Builder(spec).build(); }

}  // namespace cooptraj::sim
