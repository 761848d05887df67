// Independent reference OpenDRIVE reader for tests; see xodr_reference.hpp.
#include "xodr_reference.hpp"

#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace cooptraj::test::xodr {
namespace {

using detail::Cubic;
using detail::Geometry;

// 8-point Gauss-Legendre rule on [-1, 1].
constexpr std::array<double, 4> kGlX = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> kGlW = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

/// Integrates f over [a, b] with n panels of the 8-point Gauss-Legendre rule.
/// f returns an Eigen vector type or a double.
template <class F>
auto integrate(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  decltype(f(a)) sum = f(a) * 0.0;
  for (int i = 0; i < n; ++i) {
    const double mid = a + (i + 0.5) * h;
    for (std::size_t j = 0; j < kGlX.size(); ++j) {
      const double off = 0.5 * h * kGlX[j];
      sum = sum + (f(mid - off) + f(mid + off)) * (kGlW[j] * 0.5 * h);
    }
  }
  return sum;
}

/// Number of panels so each spans at most max_len and at most 0.25 / rate.
int panels(double span, double max_len, double rate) {
  const double n = std::max(std::abs(span) / max_len, std::abs(span) * rate / 0.25);
  return std::max(1, static_cast<int>(std::ceil(n)));
}

/// Value of the last record with start <= s, evaluated at s - start; 0 if none.
double eval_cubic(const std::vector<Cubic>& records, double s) {
  auto it = std::upper_bound(records.begin(), records.end(), s, [](double v, const Cubic& r) { return v < r.s; });
  if (it == records.begin()) return 0.0;
  --it;
  return (*it)(s - it->s);
}

void sort_by_s(std::vector<Cubic>& v) {
  std::stable_sort(v.begin(), v.end(), [](const Cubic& l, const Cubic& r) { return l.s < r.s; });
}

double required(const pugi::xml_node& n, const char* name) {
  const pugi::xml_attribute a = n.attribute(name);
  if (!a) {
    throw std::runtime_error(std::string("xodr: <") + n.name() + "> lacks attribute " + name);
  }
  return a.as_double();
}

/// Reads cubic records (children named child) with start attribute s_name.
std::vector<Cubic> read_cubics(const pugi::xml_node& parent, const char* child, const char* s_name) {
  std::vector<Cubic> out;
  for (const pugi::xml_node n : parent.children(child)) {
    out.push_back({n.attribute(s_name).as_double(), n.attribute("a").as_double(), n.attribute("b").as_double(),
                   n.attribute("c").as_double(), n.attribute("d").as_double()});
  }
  sort_by_s(out);
  return out;
}

detail::RoadLink read_road_link(const pugi::xml_node& n) {
  if (!n) return {};
  return {n.attribute("elementType").as_string(), n.attribute("elementId").as_string(),
          n.attribute("contactPoint").as_string()};
}

Geometry read_geometry(const pugi::xml_node& n) {
  Geometry g;
  g.s = required(n, "s");
  g.x = required(n, "x");
  g.y = required(n, "y");
  g.hdg = required(n, "hdg");
  g.length = required(n, "length");
  const pugi::xml_node c = n.first_child();
  const std::string kind = c ? c.name() : "";
  if (kind == "line") {
    g.kind = Geometry::Kind::Line;
  } else if (kind == "arc") {
    g.kind = Geometry::Kind::Arc;
    g.k0 = required(c, "curvature");
  } else if (kind == "spiral") {
    g.kind = Geometry::Kind::Spiral;
    g.k0 = required(c, "curvStart");
    g.k1 = required(c, "curvEnd");
  } else if (kind == "poly3") {
    g.kind = Geometry::Kind::Poly3;
    g.a = c.attribute("a").as_double();
    g.b = c.attribute("b").as_double();
    g.c = c.attribute("c").as_double();
    g.d = c.attribute("d").as_double();
  } else if (kind == "paramPoly3") {
    g.kind = Geometry::Kind::ParamPoly3;
    g.au = c.attribute("aU").as_double();
    g.bu = c.attribute("bU").as_double();
    g.cu = c.attribute("cU").as_double();
    g.du = c.attribute("dU").as_double();
    g.av = c.attribute("aV").as_double();
    g.bv = c.attribute("bV").as_double();
    g.cv = c.attribute("cV").as_double();
    g.dv = c.attribute("dV").as_double();
    const std::string range = c.attribute("pRange").as_string("normalized");
    if (range != "normalized" && range != "arcLength") {
      throw std::runtime_error("xodr: unknown paramPoly3 pRange '" + range + "'");
    }
    g.normalized = range == "normalized";
  } else {
    throw std::runtime_error("xodr: unknown geometry type '" + kind + "'");
  }
  return g;
}

/// Rotates local (u, v) by hdg and adds the record origin.
Eigen::Vector3d place(const Geometry& g, double u, double v, double heading) {
  const double c = std::cos(g.hdg);
  const double s = std::sin(g.hdg);
  return {g.x + c * u - s * v, g.y + s * u + c * v, heading};
}

Eigen::Vector3d eval_spiral(const Geometry& g, double ds) {
  const double rate = g.length > 0 ? (g.k1 - g.k0) / g.length : 0.0;  // dk/ds
  auto theta = [&](double u) { return g.hdg + g.k0 * u + 0.5 * rate * u * u; };
  auto dir = [&](double u) { return Eigen::Vector2d(std::cos(theta(u)), std::sin(theta(u))); };
  const double kmax = std::max(std::abs(g.k0), std::abs(g.k0 + rate * ds));
  const Eigen::Vector2d p = integrate(dir, 0.0, ds, panels(ds, 5.0, kmax));
  return {g.x + p.x(), g.y + p.y(), theta(ds)};
}

Eigen::Vector3d eval_poly3(const Geometry& g, double ds) {
  auto dv = [&](double u) { return g.b + u * (2 * g.c + 3 * g.d * u); };
  auto speed = [&](double u) { return std::sqrt(1.0 + dv(u) * dv(u)); };
  auto arc = [&](double u) {
    const double curv = std::max(std::abs(2 * g.c), std::abs(2 * g.c + 6 * g.d * u));
    return integrate(speed, 0.0, u, panels(u, 1.0, curv));
  };
  // Invert arc(u) = ds: arc is increasing with slope >= 1, so u lies between 0 and ds.
  double lo = std::min(0.0, ds);
  double hi = std::max(0.0, ds);
  double u = ds;
  for (int it = 0; it < 100; ++it) {
    const double f = arc(u) - ds;
    if (std::abs(f) < 1e-12) break;
    (f > 0 ? hi : lo) = u;
    double next = u - f / speed(u);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - u) < 1e-14) break;
    u = next;
  }
  const double v = g.a + u * (g.b + u * (g.c + u * g.d));
  return place(g, u, v, g.hdg + std::atan(dv(u)));
}

Eigen::Vector3d eval_param_poly3(const Geometry& g, double ds) {
  const double p = g.normalized ? (g.length > 0 ? ds / g.length : 0.0) : ds;
  const double u = g.au + p * (g.bu + p * (g.cu + p * g.du));
  const double v = g.av + p * (g.bv + p * (g.cv + p * g.dv));
  const double du = g.bu + p * (2 * g.cu + 3 * g.du * p);
  const double dv = g.bv + p * (2 * g.cv + 3 * g.dv * p);
  const double local = (du == 0.0 && dv == 0.0) ? 0.0 : std::atan2(dv, du);
  return place(g, u, v, g.hdg + local);
}

using Endpoint = std::tuple<std::string, std::size_t, int, bool>;

}  // namespace

namespace detail {

Eigen::Vector3d eval_geometry(const Geometry& g, double ds) {
  switch (g.kind) {
    case Geometry::Kind::Line: return {g.x + ds * std::cos(g.hdg), g.y + ds * std::sin(g.hdg), g.hdg};
    case Geometry::Kind::Arc: {
      // Chord form, stable for tiny curvature: chord 2 sin(k ds/2)/k at hdg + k ds/2.
      const double half = 0.5 * g.k0 * ds;
      const double chord = std::abs(half) < 1e-9 ? ds : std::sin(half) / half * ds;
      return {g.x + chord * std::cos(g.hdg + half), g.y + chord * std::sin(g.hdg + half), g.hdg + 2 * half};
    }
    case Geometry::Kind::Spiral: return eval_spiral(g, ds);
    case Geometry::Kind::Poly3: return eval_poly3(g, ds);
    case Geometry::Kind::ParamPoly3: return eval_param_poly3(g, ds);
  }
  throw std::logic_error("xodr: bad geometry kind");
}

}  // namespace detail

RefMap RefMap::load(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_file(path.c_str());
  if (!res) throw std::runtime_error("xodr: cannot parse " + path + ": " + res.description());
  return from_xml(doc.child("OpenDRIVE"));
}

RefMap RefMap::load_text(const std::string& xml) {
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_string(xml.c_str());
  if (!res) throw std::runtime_error(std::string("xodr: cannot parse text: ") + res.description());
  return from_xml(doc.child("OpenDRIVE"));
}

RefMap RefMap::from_xml(const pugi::xml_node& root) {
  if (!root) throw std::runtime_error("xodr: no <OpenDRIVE> root element");
  RefMap map;
  for (const pugi::xml_node rn : root.children("road")) {
    RefRoad r{};
    if (!rn.attribute("id")) throw std::runtime_error("xodr: <road> without id");
    r.id = rn.attribute("id").as_string();
    r.junction = rn.attribute("junction").as_string("-1");
    r.length = required(rn, "length");
    r.lht = std::string(rn.attribute("rule").as_string()) == "LHT";
    r.predecessor = read_road_link(rn.child("link").child("predecessor"));
    r.successor = read_road_link(rn.child("link").child("successor"));

    for (const pugi::xml_node gn : rn.child("planView").children("geometry")) {
      r.geometry.push_back(read_geometry(gn));
    }
    std::stable_sort(r.geometry.begin(), r.geometry.end(),
                     [](const Geometry& a, const Geometry& b) { return a.s < b.s; });
    r.elevation = read_cubics(rn.child("elevationProfile"), "elevation", "s");
    r.superelevation = read_cubics(rn.child("lateralProfile"), "superelevation", "s");
    const pugi::xml_node lanes = rn.child("lanes");
    r.lane_offset = read_cubics(lanes, "laneOffset", "s");

    for (const pugi::xml_node sn : lanes.children("laneSection")) {
      RefSection sec{required(sn, "s"), 0.0, {}};
      std::vector<detail::LaneData> data;
      for (const char* side : {"left", "right"}) {
        for (const pugi::xml_node ln : sn.child(side).children("lane")) {
          const int id = ln.attribute("id").as_int();
          if (id == 0) continue;
          sec.lanes.push_back({id, ln.attribute("type").as_string()});
          detail::LaneData d;
          d.width = read_cubics(ln, "width", "sOffset");
          d.border = read_cubics(ln, "border", "sOffset");
          for (const pugi::xml_node p : ln.child("link").children("predecessor")) {
            d.predecessors.push_back(p.attribute("id").as_int());
          }
          for (const pugi::xml_node p : ln.child("link").children("successor")) {
            d.successors.push_back(p.attribute("id").as_int());
          }
          data.push_back(std::move(d));
        }
      }
      r.sections.push_back(std::move(sec));
      r.lane_data.push_back(std::move(data));
    }
    for (std::size_t i = 0; i < r.sections.size(); ++i) {
      r.sections[i].s1 = i + 1 < r.sections.size() ? r.sections[i + 1].s0 : r.length;
    }
    if (!map.index_.emplace(r.id, map.roads_.size()).second) {
      throw std::runtime_error("xodr: duplicate road id " + r.id);
    }
    map.roads_.push_back(std::move(r));
  }
  map.build_links(root);
  return map;
}

const RefRoad& RefMap::road(const std::string& id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) throw std::out_of_range("xodr: no road " + id);
  return roads_[it->second];
}

Eigen::Vector3d RefMap::reference(const std::string& road_id, double s) const {
  const RefRoad& r = road(road_id);
  if (r.geometry.empty()) throw std::runtime_error("xodr: road " + road_id + " has no geometry");
  s = std::clamp(s, 0.0, r.length);
  auto it =
      std::upper_bound(r.geometry.begin(), r.geometry.end(), s, [](double v, const Geometry& g) { return v < g.s; });
  if (it != r.geometry.begin()) --it;
  return detail::eval_geometry(*it, s - it->s);
}

double RefMap::border_t(const std::string& road_id, std::size_t section, int lane_id, double s) const {
  const RefRoad& r = road(road_id);
  if (section >= r.sections.size()) throw std::out_of_range("xodr: bad section index");
  s = std::clamp(s, 0.0, r.length);
  double t = eval_cubic(r.lane_offset, s);
  if (lane_id == 0) return t;
  const RefSection& sec = r.sections[section];
  const auto& data = r.lane_data[section];
  auto find = [&](int id) -> const detail::LaneData* {
    for (std::size_t i = 0; i < sec.lanes.size(); ++i) {
      if (sec.lanes[i].id == id) return &data[i];
    }
    return nullptr;
  };
  if (!find(lane_id)) throw std::out_of_range("xodr: no lane " + std::to_string(lane_id));
  const double ds = s - sec.s0;
  const int sign = lane_id > 0 ? 1 : -1;
  for (int k = 1; k <= std::abs(lane_id); ++k) {
    const detail::LaneData* lane = find(sign * k);
    if (!lane) continue;  // a missing inner lane has zero width
    if (!lane->width.empty()) {
      t += sign * eval_cubic(lane->width, ds);
    } else if (!lane->border.empty()) {
      t = eval_cubic(lane->border, ds);
    }
  }
  return t;
}

Eigen::Vector3d RefMap::surface(const std::string& road_id, double s, double t) const {
  const RefRoad& r = road(road_id);
  s = std::clamp(s, 0.0, r.length);
  const Eigen::Vector3d ref = reference(road_id, s);
  const double sup = eval_cubic(r.superelevation, s);
  const double lateral = t * std::cos(sup);
  return {ref.x() - lateral * std::sin(ref.z()), ref.y() + lateral * std::cos(ref.z()),
          eval_cubic(r.elevation, s) + t * std::sin(sup)};
}

bool RefMap::has_lane(const std::string& road_id, std::size_t section, int lane) const {
  const auto it = index_.find(road_id);
  if (it == index_.end()) return false;
  const RefRoad& r = roads_[it->second];
  if (section >= r.sections.size()) return false;
  const auto& lanes = r.sections[section].lanes;
  return std::any_of(lanes.begin(), lanes.end(), [&](const RefLane& l) { return l.id == lane; });
}

void RefMap::add_link(const RefLink& l) {
  if (!has_lane(l.road_a, l.section_a, l.lane_a) || !has_lane(l.road_b, l.section_b, l.lane_b)) {
    return;
  }
  for (const RefLink& o : links_) {
    const Endpoint a{l.road_a, l.section_a, l.lane_a, l.at_end_a};
    const Endpoint b{l.road_b, l.section_b, l.lane_b, l.at_end_b};
    const Endpoint oa{o.road_a, o.section_a, o.lane_a, o.at_end_a};
    const Endpoint ob{o.road_b, o.section_b, o.lane_b, o.at_end_b};
    if ((a == oa && b == ob) || (a == ob && b == oa)) return;
  }
  links_.push_back(l);
}

void RefMap::build_links(const pugi::xml_node& root) {
  // Section index at a road's contact point, or none when the road is unknown.
  auto contact_section = [&](const std::string& id, bool at_end) -> std::size_t {
    const auto it = index_.find(id);
    if (it == index_.end() || roads_[it->second].sections.empty()) return SIZE_MAX;
    return at_end ? roads_[it->second].sections.size() - 1 : 0;
  };

  // (1) and (2): lane links inside a road and across road-road links.
  for (const RefRoad& r : roads_) {
    const std::size_t n = r.sections.size();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < r.sections[i].lanes.size(); ++j) {
        const int lane = r.sections[i].lanes[j].id;
        const detail::LaneData& d = r.lane_data[i][j];
        for (const int k : d.successors) {
          if (i + 1 < n) {
            add_link({r.id, i, lane, true, r.id, i + 1, k, false});
          } else if (r.successor.type == "road" && (r.successor.contact == "start" || r.successor.contact == "end")) {
            const bool end = r.successor.contact == "end";
            const std::size_t sb = contact_section(r.successor.id, end);
            if (sb != SIZE_MAX) add_link({r.id, i, lane, true, r.successor.id, sb, k, end});
          }
        }
        for (const int k : d.predecessors) {
          if (i > 0) {
            add_link({r.id, i, lane, false, r.id, i - 1, k, true});
          } else if (r.predecessor.type == "road" &&
                     (r.predecessor.contact == "start" || r.predecessor.contact == "end")) {
            const bool end = r.predecessor.contact == "end";
            const std::size_t sb = contact_section(r.predecessor.id, end);
            if (sb != SIZE_MAX) add_link({r.id, i, lane, false, r.predecessor.id, sb, k, end});
          }
        }
      }
    }
  }

  // (3): junction connections (connectingRoad, or linkedRoad in direct junctions).
  for (const pugi::xml_node jn : root.children("junction")) {
    const std::string jid = jn.attribute("id").as_string();
    for (const pugi::xml_node cn : jn.children("connection")) {
      const std::string in_id = cn.attribute("incomingRoad").as_string();
      std::string conn_id = cn.attribute("connectingRoad").as_string();
      if (conn_id.empty()) conn_id = cn.attribute("linkedRoad").as_string();
      const std::string cp = cn.attribute("contactPoint").as_string();
      const auto in_it = index_.find(in_id);
      const auto conn_it = index_.find(conn_id);
      if (in_it == index_.end() || conn_it == index_.end() || (cp != "start" && cp != "end")) {
        continue;
      }
      const RefRoad& in = roads_[in_it->second];
      const RefRoad& conn = roads_[conn_it->second];
      const bool succ = in.successor.type == "junction" && in.successor.id == jid;
      const bool pred = in.predecessor.type == "junction" && in.predecessor.id == jid;
      if (!succ && !pred) continue;
      bool in_end = succ;
      if (succ && pred) {  // both ends at this junction: ask the connecting road
        const detail::RoadLink& back = cp == "start" ? conn.predecessor : conn.successor;
        if (back.type == "road" && back.id == in_id && !back.contact.empty()) {
          in_end = back.contact == "end";
        }
      }
      const bool conn_end = cp == "end";
      const std::size_t sa = contact_section(in_id, in_end);
      const std::size_t sb = contact_section(conn_id, conn_end);
      if (sa == SIZE_MAX || sb == SIZE_MAX) continue;
      for (const pugi::xml_node ll : cn.children("laneLink")) {
        add_link(
            {in_id, sa, ll.attribute("from").as_int(), in_end, conn_id, sb, ll.attribute("to").as_int(), conn_end});
      }
    }
  }
}

}  // namespace cooptraj::test::xodr
