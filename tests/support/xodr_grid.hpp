#pragma once
// Generator of large synthetic OpenDRIVE 1.6 junction networks (a grid of
// intersections) for benchmarks and tests. Header-only, no dependencies.
//
// Layout:
//  * Intersection (r, c) lies at (c * block_m, r * block_m).
//  * Ordinary roads (junction="-1") join horizontally and vertically adjacent
//    intersections. A road's reference line is its centre line; it starts
//    junction_half_m after one intersection centre and ends junction_half_m before
//    the next, running along +x (horizontal roads) or +y (vertical roads).
//    Lanes: n+1 (sidewalk) .. 1 | 0 | -1 .. -n, -(n+1) (sidewalk).
//  * With curved, each road bends sideways and back (two reverse curves, a
//    gentle "S" out and an "S" back): horizontal roads use three arcs, vertical
//    roads two paramPoly3 records with pRange="arcLength" (dp/ds stays within
//    0.3% of 1; the record length is the true arc length). A straight
//    stretch of 20% of the road stays at each end, so the ends lie exactly on the
//    grid axis with the axis heading.
//  * Every intersection with at least two arms is a junction (an intersection with
//    one arm, at the end of a 1 x N grid, has none and its road end is unlinked). From every arm it
//    has one connecting road per lane for straight on (lane k to lane k), one for
//    the turn towards the driving side (right in RHT, left in LHT) from the
//    outermost driving lane to the outermost lane, and one for the opposite turn
//    from the innermost lane to the innermost lane; movements towards missing arms
//    are left out, and there are no U-turns.
//  * A connecting road carries one lane, of lane_width_m, and runs in its driving
//    direction: lane -1 in RHT, lane 1 in LHT (OpenDRIVE: right lanes drive along
//    s in RHT, left lanes in LHT). Its reference line is the lane's inner border
//    (the one towards the centre line of the incoming road), so it starts exactly
//    on the incoming lane's inner border end and ends on the outgoing lane's inner
//    border start. Geometry: a line for straight on, line + arc + line joining
//    the two border rays with exact position and heading for turns.
//  * Ids: ordinary roads 0 .. roads-1 (horizontal first), junctions roads + r *
//    cols + c, connecting roads after that; all ids are unique across kinds.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace cooptraj::testing {

/// Shape of the generated grid network.
struct XodrGridOptions {
  int rows = 4, cols = 4;       ///< Intersections in the grid (rows along y, cols along x).
  double block_m = 120;         ///< Distance between adjacent intersection centres [m].
  int lanes_per_direction = 2;  ///< Driving lanes each way.
  double lane_width_m = 3.5;    ///< Width of every driving lane [m].
  double sidewalk_m = 2.0;      ///< Width of the outermost sidewalk lane on each side; 0 = none [m].
  double junction_half_m = 15;  ///< Distance from an intersection centre to where its junction starts [m].
  bool curved = true;           ///< Roads between junctions bend sideways and back instead of running straight.
  bool lht = false;             ///< rule="LHT" on every road (left-hand traffic).
};

/// Counts the generator knows (for tests).
struct XodrGridCounts {
  int roads;                ///< Ordinary roads (junction="-1").
  int junctions;            ///< <junction> elements.
  int connecting_roads;     ///< Roads inside junctions (one <connection> each).
  int junction_lane_links;  ///< <laneLink> elements in all junctions.
};

namespace xodr_grid_detail {

constexpr double kPi = std::numbers::pi;

/// Arms of an intersection, by outward direction.
enum Arm { kEast = 0, kNorth = 1, kWest = 2, kSouth = 3 };

/// Throws std::invalid_argument unless the options describe a drawable grid.
inline void validate(const XodrGridOptions& o) {
  auto fail = [](const char* what) { throw std::invalid_argument(std::string("make_xodr_grid: ") + what); };
  if (o.rows < 1 || o.cols < 1 || o.rows * o.cols < 2) fail("need at least two intersections");
  if (o.lanes_per_direction < 1) fail("lanes_per_direction must be >= 1");
  if (!(o.lane_width_m > 0)) fail("lane_width_m must be > 0");
  if (!(o.sidewalk_m >= 0)) fail("sidewalk_m must be >= 0");
  const double half_width = o.lanes_per_direction * o.lane_width_m + o.sidewalk_m;
  if (!(o.junction_half_m > half_width)) fail("junction_half_m must exceed the half road width (lanes + sidewalk)");
  if (!(o.block_m > 2 * o.junction_half_m)) fail("block_m must exceed 2 * junction_half_m");
}

inline int horizontal_roads(const XodrGridOptions& o) { return o.rows * (o.cols - 1); }
inline int ordinary_roads(const XodrGridOptions& o) { return horizontal_roads(o) + (o.rows - 1) * o.cols; }
/// Road from (r, c) to (r, c + 1).
inline int horizontal_id(const XodrGridOptions& o, int r, int c) { return r * (o.cols - 1) + c; }
/// Road from (r, c) to (r + 1, c).
inline int vertical_id(const XodrGridOptions& o, int r, int c) { return horizontal_roads(o) + r * o.cols + c; }
inline int junction_id(const XodrGridOptions& o, int r, int c) { return ordinary_roads(o) + r * o.cols + c; }

/// One arm of an intersection: the ordinary road there and the end touching the junction.
struct ArmRoad {
  bool exists = false;
  int road = -1;
  bool at_end = false;  ///< The road's end (not its start) touches the junction.
  double x = 0, y = 0;  ///< Reference line point at the touching end.
  double road_hdg = 0;  ///< Heading of the road's reference line there (0 or pi/2).
};

inline std::array<ArmRoad, 4> arms_of(const XodrGridOptions& o, int r, int c) {
  const double cx = c * o.block_m, cy = r * o.block_m, h = o.junction_half_m;
  std::array<ArmRoad, 4> a{};
  if (c + 1 < o.cols) a[kEast] = {true, horizontal_id(o, r, c), false, cx + h, cy, 0.0};
  if (r + 1 < o.rows) a[kNorth] = {true, vertical_id(o, r, c), false, cx, cy + h, kPi / 2};
  if (c > 0) a[kWest] = {true, horizontal_id(o, r, c - 1), true, cx - h, cy, 0.0};
  if (r > 0) a[kSouth] = {true, vertical_id(o, r - 1, c), true, cx, cy - h, kPi / 2};
  return a;
}

inline int arm_count(const std::array<ArmRoad, 4>& a) {
  return static_cast<int>(std::count_if(a.begin(), a.end(), [](const ArmRoad& x) { return x.exists; }));
}

/// One movement through a junction: from arm `from` lane index k_in to arm `to` lane index k_out.
struct Movement {
  std::size_t from, to;  ///< Arm indices (Arm).
  int k_in, k_out;       ///< Lane index counted from the centre line, 1 .. lanes_per_direction.
};

/// All movements of the junction with arms a, in a fixed order.
inline std::vector<Movement> movements(const XodrGridOptions& o, const std::array<ArmRoad, 4>& a) {
  std::vector<Movement> out;
  if (arm_count(a) < 2) return out;
  const int n = o.lanes_per_direction;
  // Entering from arm d the vehicle heads towards (d + 2); a right turn leaves by
  // arm d + 1, a left turn by arm d + 3.
  for (std::size_t d = 0; d < 4; ++d) {
    if (!a[d].exists) continue;
    const std::size_t straight = (d + 2) % 4;
    const std::size_t near_turn = o.lht ? (d + 3) % 4 : (d + 1) % 4;  // towards the driving side
    const std::size_t far_turn = o.lht ? (d + 1) % 4 : (d + 3) % 4;
    if (a[straight].exists) {
      for (int k = 1; k <= n; ++k) out.push_back({d, straight, k, k});
    }
    if (a[near_turn].exists) out.push_back({d, near_turn, n, n});
    if (a[far_turn].exists) out.push_back({d, far_turn, 1, 1});
  }
  return out;
}

/// Shortest decimal text that reads back as exactly v ("0" for zeros).
inline void append_number(std::string& out, double v) {
  if (v == 0) v = 0;  // no "-0"
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (res.ec != std::errc()) throw std::runtime_error("make_xodr_grid: cannot format number");
  out.append(buf.data(), res.ptr);
}

/// Small XML text builder: attributes are appended as ` name="value"`.
class Xml {
 public:
  std::string text;

  void open(int depth, std::string_view tag) {
    text.append(static_cast<std::size_t>(2 * depth), ' ');
    text += '<';
    text += tag;
  }
  void attr(std::string_view name, std::string_view value) {
    text += ' ';
    text += name;
    text += "=\"";
    text += value;
    text += '"';
  }
  void attr(std::string_view name, int value) { attr(name, std::string_view(std::to_string(value))); }
  void attr(std::string_view name, double value) {
    text += ' ';
    text += name;
    text += "=\"";
    append_number(text, value);
    text += '"';
  }
  /// Attribute for a coordinate or heading: rounding noise below 1e-12 becomes 0.
  void coord(std::string_view name, double value) { attr(name, std::abs(value) < 1e-12 ? 0.0 : value); }
  void end_open() { text += ">\n"; }
  void end_empty() { text += "/>\n"; }
  void close(int depth, std::string_view tag) {
    text.append(static_cast<std::size_t>(2 * depth), ' ');
    text += "</";
    text += tag;
    text += ">\n";
  }
  /// <tag a="0" b="0" c="0" d="0" .../> cubic record with first attribute s_name = s.
  void cubic(int depth, std::string_view tag, std::string_view s_name, double s, double a) {
    open(depth, tag);
    attr(s_name, s);
    attr("a", a);
    attr("b", 0.0);
    attr("c", 0.0);
    attr("d", 0.0);
    end_empty();
  }
};

/// One planView geometry record.
struct Record {
  enum class Kind { kLine, kArc, kParamPoly3 };
  Kind kind = Kind::kLine;
  double s = 0, x = 0, y = 0, hdg = 0, length = 0;
  double curvature = 0;           ///< Arc.
  double bu = 1, cv = 0, dv = 0;  ///< ParamPoly3: u = bu p, v = cv p^2 + dv p^3 (others 0).
};

inline double wrap_angle(double a) {
  a = std::remainder(a, 2 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}

/// End pose (x, y, heading) of a record, by the OpenDRIVE formulas.
inline std::array<double, 3> end_pose(const Record& g) {
  switch (g.kind) {
    case Record::Kind::kLine: return {g.x + g.length * std::cos(g.hdg), g.y + g.length * std::sin(g.hdg), g.hdg};
    case Record::Kind::kArc: {
      const double half = 0.5 * g.curvature * g.length;
      const double chord = std::abs(half) < 1e-9 ? g.length : std::sin(half) / half * g.length;
      return {g.x + chord * std::cos(g.hdg + half), g.y + chord * std::sin(g.hdg + half), g.hdg + 2 * half};
    }
    case Record::Kind::kParamPoly3: {
      const double p = g.length;
      const double u = g.bu * p, v = p * p * (g.cv + p * g.dv);
      const double du = g.bu, dv = p * (2 * g.cv + 3 * g.dv * p);
      const double c = std::cos(g.hdg), s = std::sin(g.hdg);
      return {g.x + c * u - s * v, g.y + s * u + c * v, g.hdg + std::atan2(dv, du)};
    }
  }
  return {g.x, g.y, g.hdg};
}

/// Builds a chain of records: each new record starts where the previous one ends.
class Chain {
 public:
  Chain(double x, double y, double hdg) : x_(x), y_(y), hdg_(hdg) {}
  void line(double length) { add({Record::Kind::kLine, 0, 0, 0, 0, length, 0, 1, 0, 0}); }
  void arc(double curvature, double length) { add({Record::Kind::kArc, 0, 0, 0, 0, length, curvature, 1, 0, 0}); }
  /// Cubic sideways shift by `offset` over `forward` metres (zero slope at both ends).
  void shift(double offset, double forward) {
    // v(q) = offset (3 t^2 - 2 t^3), t = q / forward; arc length by 16 x 8-point Gauss-Legendre.
    constexpr std::array<double, 4> gx = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                          0.9602898564975363};
    constexpr std::array<double, 4> gw = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                          0.1012285362903763};
    auto speed = [&](double q) {
      const double t = q / forward;
      const double slope = 6 * offset / forward * t * (1 - t);
      return std::sqrt(1 + slope * slope);
    };
    constexpr int kPanels = 16;
    const double h = forward / kPanels;
    double length = 0;
    for (int i = 0; i < kPanels; ++i) {
      const double mid = (i + 0.5) * h;
      for (std::size_t j = 0; j < gx.size(); ++j) {
        length += (speed(mid - 0.5 * h * gx[j]) + speed(mid + 0.5 * h * gx[j])) * gw[j] * 0.5 * h;
      }
    }
    // Parameter p in [0, length]: u = forward / length * p, v = offset (3 (p/L)^2 - 2 (p/L)^3).
    add({Record::Kind::kParamPoly3, 0, 0, 0, 0, length, 0, forward / length, 3 * offset / (length * length),
         -2 * offset / (length * length * length)});
  }
  const std::vector<Record>& records() const { return records_; }
  double length() const { return s_; }

 private:
  void add(Record g) {
    if (!(g.length > 0)) return;
    g.s = s_;
    g.x = x_;
    g.y = y_;
    g.hdg = hdg_;
    const auto end = end_pose(g);
    x_ = end[0];
    y_ = end[1];
    hdg_ = end[2];
    s_ += g.length;
    records_.push_back(g);
  }
  double x_, y_, hdg_, s_ = 0;
  std::vector<Record> records_;
};

inline void write_plan_view(Xml& x, int depth, const std::vector<Record>& records) {
  x.open(depth, "planView");
  x.end_open();
  for (const Record& g : records) {
    x.open(depth + 1, "geometry");
    x.attr("s", g.s);
    x.coord("x", g.x);
    x.coord("y", g.y);
    x.coord("hdg", wrap_angle(g.hdg));
    x.attr("length", g.length);
    x.end_open();
    switch (g.kind) {
      case Record::Kind::kLine: x.open(depth + 2, "line"); break;
      case Record::Kind::kArc:
        x.open(depth + 2, "arc");
        x.attr("curvature", g.curvature);
        break;
      case Record::Kind::kParamPoly3:
        x.open(depth + 2, "paramPoly3");
        x.attr("aU", 0.0);
        x.attr("bU", g.bu);
        x.attr("cU", 0.0);
        x.attr("dU", 0.0);
        x.attr("aV", 0.0);
        x.attr("bV", 0.0);
        x.attr("cV", g.cv);
        x.attr("dV", g.dv);
        x.attr("pRange", "arcLength");
        break;
    }
    x.end_empty();
    x.close(depth + 1, "geometry");
  }
  x.close(depth, "planView");
}

/// Opening <road ...> plus <link>, <type>, <planView> and a flat <elevationProfile>.
inline void write_road_head(Xml& x, const XodrGridOptions& o, const std::string& name, int id, int junction,
                            const Chain& chain, std::string_view link_xml) {
  x.open(1, "road");
  x.attr("name", name);
  x.attr("length", chain.length());
  x.attr("id", id);
  x.attr("junction", junction);
  x.attr("rule", o.lht ? "LHT" : "RHT");
  x.end_open();
  x.text += link_xml;
  x.open(2, "type");
  x.attr("s", 0.0);
  x.attr("type", "town");
  x.end_open();
  x.open(3, "speed");
  x.attr("max", 50);
  x.attr("unit", "km/h");
  x.end_empty();
  x.close(2, "type");
  write_plan_view(x, 2, chain.records());
  x.open(2, "elevationProfile");
  x.end_open();
  x.cubic(3, "elevation", "s", 0.0, 0.0);
  x.close(2, "elevationProfile");
}

inline void write_road_mark(Xml& x, int depth, std::string_view type, std::string_view lane_change) {
  x.open(depth, "roadMark");
  x.attr("sOffset", 0.0);
  x.attr("type", type);
  x.attr("weight", "standard");
  x.attr("color", "standard");
  if (type != "none") x.attr("width", 0.12);
  x.attr("laneChange", lane_change);
  x.end_empty();
}

/// One <lane> of an ordinary road (|id| <= n driving, n + 1 sidewalk).
inline void write_ordinary_lane(Xml& x, const XodrGridOptions& o, int id) {
  const int k = std::abs(id);
  const bool sidewalk = k > o.lanes_per_direction;
  x.open(5, "lane");
  x.attr("id", id);
  x.attr("type", sidewalk ? "sidewalk" : "driving");
  x.attr("level", "false");
  x.end_open();
  x.open(6, "width");
  x.attr("sOffset", 0.0);
  x.attr("a", sidewalk ? o.sidewalk_m : o.lane_width_m);
  x.attr("b", 0.0);
  x.attr("c", 0.0);
  x.attr("d", 0.0);
  x.end_empty();
  if (sidewalk) {
    write_road_mark(x, 6, "none", "none");
    x.open(6, "height");
    x.attr("sOffset", 0.0);
    x.attr("inner", 0.12);
    x.attr("outer", 0.12);
    x.end_empty();
  } else if (k == o.lanes_per_direction) {
    write_road_mark(x, 6, "solid", "none");  // outer border of the carriageway
  } else {
    write_road_mark(x, 6, "broken", "both");
  }
  x.close(5, "lane");
}

inline void write_center_lane(Xml& x, std::string_view mark) {
  x.open(4, "center");
  x.end_open();
  x.open(5, "lane");
  x.attr("id", 0);
  x.attr("type", "none");
  x.attr("level", "false");
  x.end_open();
  write_road_mark(x, 6, mark, mark == "none" ? "none" : "both");
  x.close(5, "lane");
  x.close(4, "center");
}

inline void write_ordinary_road(Xml& x, const XodrGridOptions& o, int id, const std::string& name, const Chain& chain,
                                int pred_junction, int succ_junction) {
  std::string link;
  if (pred_junction >= 0 || succ_junction >= 0) {
    link = "    <link>\n";
    if (pred_junction >= 0)
      link += "      <predecessor elementType=\"junction\" elementId=\"" + std::to_string(pred_junction) + "\"/>\n";
    if (succ_junction >= 0)
      link += "      <successor elementType=\"junction\" elementId=\"" + std::to_string(succ_junction) + "\"/>\n";
    link += "    </link>\n";
  }
  write_road_head(x, o, name, id, -1, chain, link);
  const int outer = o.lanes_per_direction + (o.sidewalk_m > 0 ? 1 : 0);
  x.text += "    <lanes>\n      <laneSection s=\"0\">\n        <left>\n";
  for (int k = outer; k >= 1; --k) write_ordinary_lane(x, o, k);
  x.text += "        </left>\n";
  write_center_lane(x, "broken");
  x.text += "        <right>\n";
  for (int k = 1; k <= outer; ++k) write_ordinary_lane(x, o, -k);
  x.text += "        </right>\n      </laneSection>\n    </lanes>\n  </road>\n";
}

/// Reference line of an ordinary road from (x0, y0) along hdg over `span` metres.
inline Chain ordinary_chain(const XodrGridOptions& o, double x0, double y0, double hdg, double span, bool poly,
                            bool flip) {
  Chain chain(x0, y0, hdg);
  if (!o.curved) {
    chain.line(span);
    return chain;
  }
  const double end = 0.2 * span, bend = span - 2 * end;
  const double offset = (flip ? -1.0 : 1.0) * std::min(2.0, 0.02 * span);  // peak sideways offset
  chain.line(end);
  if (poly) {
    chain.shift(offset, 0.5 * bend);
    chain.shift(-offset, 0.5 * bend);
  } else {
    // Arcs +k, -k, +k with turning angles a, -2a, a: sideways offset 2 (1 - cos a) / k
    // over 4 sin(a) / k metres, so tan(a / 2) = 2 offset / bend.
    const double a = 2 * std::atan(2 * std::abs(offset) / bend);
    const double k = (flip ? -1.0 : 1.0) * 4 * std::sin(a) / bend;
    const double l = a / std::abs(k);
    chain.arc(k, l);
    chain.arc(-k, 2 * l);
    chain.arc(k, l);
  }
  chain.line(end);
  return chain;
}

/// Lane of an arm used by a movement: its id and the pose of its inner border at the junction.
struct LaneEnd {
  int lane_id;
  double x, y, travel_hdg;  ///< Inner border point and driving direction there.
};

inline LaneEnd lane_end(const XodrGridOptions& o, const ArmRoad& arm, int k, bool incoming) {
  // Right lanes drive along s in RHT, left lanes in LHT.
  const int along_sign = o.lht ? 1 : -1;
  // Incoming lanes drive towards the touching end; outgoing ones away from it.
  const bool along = incoming == arm.at_end;
  const int eps = along ? along_sign : -along_sign;
  const double t = eps * (k - 1) * o.lane_width_m;
  return {eps * k, arm.x - t * std::sin(arm.road_hdg), arm.y + t * std::cos(arm.road_hdg),
          along ? arm.road_hdg : arm.road_hdg + kPi};
}

/// Line (+ arc + line) from pose a to pose b: exact in position and heading.
inline Chain connecting_chain(const LaneEnd& a, const LaneEnd& b) {
  Chain chain(a.x, a.y, a.travel_hdg);
  const double cx = std::cos(a.travel_hdg), cy = std::sin(a.travel_hdg);
  const double ex = std::cos(b.travel_hdg), ey = std::sin(b.travel_hdg);
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double det = cx * ey - cy * ex;  // sin of the turning angle
  if (std::abs(det) < 1e-9) {
    if (std::abs(cx * dy - cy * dx) > 1e-9) throw std::logic_error("make_xodr_grid: straight movement not collinear");
    chain.line(cx * dx + cy * dy);
    return chain;
  }
  // a + ta * dir_a = b - tb * dir_b: distances to the corner of the two rays.
  const double ta = (dx * ey - dy * ex) / det;
  const double tb = (cx * dy - cy * dx) / det;
  const double tangent = std::min(ta, tb);
  if (!(tangent > 0)) throw std::logic_error("make_xodr_grid: turn rays do not meet ahead");
  const double turn = wrap_angle(b.travel_hdg - a.travel_hdg);
  const double radius = tangent / std::tan(0.5 * std::abs(turn));
  if (ta - tangent > 1e-9) chain.line(ta - tangent);
  chain.arc((turn > 0 ? 1.0 : -1.0) / radius, radius * std::abs(turn));
  if (tb - tangent > 1e-9) chain.line(tb - tangent);
  return chain;
}

inline void write_connecting_road(Xml& x, const XodrGridOptions& o, int id, int junction, const std::string& name,
                                  const ArmRoad& in, const LaneEnd& lane_in, const ArmRoad& out,
                                  const LaneEnd& lane_out) {
  const Chain chain = connecting_chain(lane_in, lane_out);
  std::string link = "    <link>\n      <predecessor elementType=\"road\" elementId=\"" + std::to_string(in.road) +
                     "\" contactPoint=\"" + (in.at_end ? "end" : "start") +
                     "\"/>\n      <successor elementType=\"road\" elementId=\"" + std::to_string(out.road) +
                     "\" contactPoint=\"" + (out.at_end ? "end" : "start") + "\"/>\n    </link>\n";
  write_road_head(x, o, name, id, junction, chain, link);
  const int lane = o.lht ? 1 : -1;
  const std::string_view side = o.lht ? "left" : "right";
  x.text += "    <lanes>\n      <laneSection s=\"0\">\n";
  auto write_lane = [&] {
    x.open(4, side);
    x.end_open();
    x.open(5, "lane");
    x.attr("id", lane);
    x.attr("type", "driving");
    x.attr("level", "false");
    x.end_open();
    x.text += "            <link>\n";
    x.open(7, "predecessor");
    x.attr("id", lane_in.lane_id);
    x.end_empty();
    x.open(7, "successor");
    x.attr("id", lane_out.lane_id);
    x.end_empty();
    x.text += "            </link>\n";
    x.open(6, "width");
    x.attr("sOffset", 0.0);
    x.attr("a", o.lane_width_m);
    x.attr("b", 0.0);
    x.attr("c", 0.0);
    x.attr("d", 0.0);
    x.end_empty();
    write_road_mark(x, 6, "none", "none");
    x.close(5, "lane");
    x.close(4, side);
  };
  if (o.lht) write_lane();
  write_center_lane(x, "none");
  if (!o.lht) write_lane();
  x.text += "      </laneSection>\n    </lanes>\n  </road>\n";
}

}  // namespace xodr_grid_detail

/// Counts of what make_xodr_grid(o) writes; throws std::invalid_argument like it.
inline XodrGridCounts xodr_grid_counts(const XodrGridOptions& o) {
  namespace d = xodr_grid_detail;
  d::validate(o);
  XodrGridCounts n{d::ordinary_roads(o), 0, 0, 0};
  for (int r = 0; r < o.rows; ++r) {
    for (int c = 0; c < o.cols; ++c) {
      const auto arms = d::arms_of(o, r, c);
      if (d::arm_count(arms) < 2) continue;
      ++n.junctions;
      const int moves = static_cast<int>(d::movements(o, arms).size());
      n.connecting_roads += moves;
      n.junction_lane_links += moves;  // one laneLink per one-lane connecting road
    }
  }
  return n;
}

/// A complete OpenDRIVE 1.6 document as text; throws std::invalid_argument for bad options.
inline std::string make_xodr_grid(const XodrGridOptions& o) {
  namespace d = xodr_grid_detail;
  d::validate(o);
  const double reach = o.lanes_per_direction * o.lane_width_m + o.sidewalk_m + 2.0;  // beyond the outer centres

  d::Xml x;
  d::Xml junctions;
  const XodrGridCounts counts = xodr_grid_counts(o);
  x.text.reserve(4500u * static_cast<std::size_t>(counts.roads) +
                 1400u * static_cast<std::size_t>(counts.connecting_roads));
  junctions.text.reserve(160u * static_cast<std::size_t>(counts.connecting_roads));
  x.text += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OpenDRIVE>\n";
  x.open(1, "header");
  x.attr("revMajor", 1);
  x.attr("revMinor", 6);
  x.attr("name", "cooptraj_grid_" + std::to_string(o.rows) + "x" + std::to_string(o.cols));
  x.attr("version", "1");
  x.attr("north", (o.rows - 1) * o.block_m + reach);
  x.attr("south", -reach);
  x.attr("east", (o.cols - 1) * o.block_m + reach);
  x.attr("west", -reach);
  x.attr("vendor", "CoopTraj");
  x.end_empty();

  const double span = o.block_m - 2 * o.junction_half_m;
  auto junction_or_none = [&](int r, int c) {
    return d::arm_count(d::arms_of(o, r, c)) >= 2 ? d::junction_id(o, r, c) : -1;
  };
  for (int r = 0; r < o.rows; ++r) {
    for (int c = 0; c + 1 < o.cols; ++c) {
      const auto chain =
          d::ordinary_chain(o, c * o.block_m + o.junction_half_m, r * o.block_m, 0.0, span, false, (r + c) % 2 == 1);
      d::write_ordinary_road(x, o, d::horizontal_id(o, r, c), "h_" + std::to_string(r) + "_" + std::to_string(c), chain,
                             junction_or_none(r, c), junction_or_none(r, c + 1));
    }
  }
  for (int r = 0; r + 1 < o.rows; ++r) {
    for (int c = 0; c < o.cols; ++c) {
      const auto chain = d::ordinary_chain(o, c * o.block_m, r * o.block_m + o.junction_half_m, d::kPi / 2, span, true,
                                           (r + c) % 2 == 1);
      d::write_ordinary_road(x, o, d::vertical_id(o, r, c), "v_" + std::to_string(r) + "_" + std::to_string(c), chain,
                             junction_or_none(r, c), junction_or_none(r + 1, c));
    }
  }

  static constexpr std::array<const char*, 4> kArmNames = {"e", "n", "w", "s"};
  int next_road = d::ordinary_roads(o) + o.rows * o.cols;
  for (int r = 0; r < o.rows; ++r) {
    for (int c = 0; c < o.cols; ++c) {
      const auto arms = d::arms_of(o, r, c);
      if (d::arm_count(arms) < 2) continue;
      const int jid = d::junction_id(o, r, c);
      junctions.open(1, "junction");
      junctions.attr("id", jid);
      junctions.attr("name", "j_" + std::to_string(r) + "_" + std::to_string(c));
      junctions.attr("type", "default");
      junctions.end_open();
      int connection = 0;
      for (const d::Movement& m : d::movements(o, arms)) {
        const d::ArmRoad& in = arms[m.from];
        const d::ArmRoad& out = arms[m.to];
        const d::LaneEnd lane_in = d::lane_end(o, in, m.k_in, true);
        const d::LaneEnd lane_out = d::lane_end(o, out, m.k_out, false);
        const int id = next_road++;
        const std::string name =
            "c_" + std::to_string(jid) + "_" + kArmNames[m.from] + kArmNames[m.to] + "_" + std::to_string(m.k_in);
        d::write_connecting_road(x, o, id, jid, name, in, lane_in, out, lane_out);
        junctions.open(2, "connection");
        junctions.attr("id", connection++);
        junctions.attr("incomingRoad", in.road);
        junctions.attr("connectingRoad", id);
        junctions.attr("contactPoint", "start");
        junctions.end_open();
        junctions.open(3, "laneLink");
        junctions.attr("from", lane_in.lane_id);
        junctions.attr("to", o.lht ? 1 : -1);
        junctions.end_empty();
        junctions.close(2, "connection");
      }
      junctions.close(1, "junction");
    }
  }
  x.text += junctions.text;
  x.text += "</OpenDRIVE>\n";
  return std::move(x.text);
}

}  // namespace cooptraj::testing
