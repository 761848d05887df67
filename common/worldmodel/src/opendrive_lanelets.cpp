// opendrive::Document -> LaneletMap: border line strings sampled to the chord
// tolerance, lanelets per lane and section, lane ends joined where the file
// links them. See opendrive.hpp for the rules.

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include "cooptraj/worldmodel/opendrive.hpp"

namespace cooptraj::worldmodel::opendrive {

std::string BuildReport::summary() const {
  std::ostringstream out;
  out << lanelets << " lanelets; lane links " << links_joined << '/' << links << " joined";
  if (links_apart > 0) out << ", " << links_apart << " with ends apart";
  if (links_missing_target > 0) out << ", " << links_missing_target << " to missing roads or lanes";
  if (lanes_too_narrow > 0) out << "; " << lanes_too_narrow << " zero-width lanes skipped";
  if (lanes_unusable > 0) out << "; " << lanes_unusable << " lanes with unusable geometry skipped";
  if (mixed_road_marks > 0) out << "; " << mixed_road_marks << " borders with mixed road marks";
  return out.str();
}

namespace {

constexpr std::size_t kMaxListedWarnings = 50;
/// Longest first split of a border before the chord test [m]: the test looks
/// at five interior points, so a long interval could hide a wiggle.
constexpr double kMaxInitialPieceM = 25.0;
/// Shortest interval the chord test still splits [m].
constexpr double kMinPieceM = 1e-3;
/// Most points of one border line string: a border that needs more (a broken
/// polynomial) is kept at this resolution and reported.
constexpr std::size_t kMaxBorderPoints = 20'000;
/// Largest inertial coordinate a map point may have [m].
constexpr double kMaxCoordinateM = 1e8;

/// Distance of p from segment a-b (3D).
double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

/// End of a lane: road, section, lane id, at the section's end (true) or start.
struct LaneEnd {
  std::size_t road = 0;
  std::size_t section = 0;
  int lane = 0;
  bool at_end = false;
  auto key() const { return std::tuple(road, section, lane, at_end); }
  bool operator<(const LaneEnd& o) const { return key() < o.key(); }
};

int inner_of(int lane) { return lane > 0 ? lane - 1 : lane + 1; }

class Builder {
 public:
  Builder(const Document& document, const LaneletBuildOptions& options, BuildReport& report)
      : doc_(document), options_(options), report_(report) {}

  LaneletMap run() {
    plan_lanes();
    sample_borders();
    join_section_joints();
    join_links();
    emit();
    report_.lanelets = map_.lanelets.size();
    map_.rebuild_index();
    return std::move(map_);
  }

 private:
  struct Border {
    std::size_t road = 0, section = 0;
    int lane = 0;
    std::vector<Eigen::Vector3d> points;  ///< along s
    std::size_t first_slot = 0, last_slot = 0;
  };
  struct PlannedLanelet {
    std::size_t road = 0, section = 0;
    int lane = 0;
  };

  void warn(const std::string& message) {
    if (report_.warnings.size() < kMaxListedWarnings) report_.warnings.push_back(message);
  }

  std::string lane_name(const LaneEnd& e) const {
    const Road& r = doc_.roads[e.road];
    return "road " + r.id + " section " + std::to_string(e.section) + " lane " + std::to_string(e.lane) +
           (e.at_end ? " end" : " start");
  }

  /// Calls fn(road index, section index, lane) for every lane but the centre
  /// ones, in file order: road, section, left lanes outward, right lanes outward.
  template <typename F>
  void for_each_lane(F&& fn) const {
    for (std::size_t r = 0; r < doc_.roads.size(); ++r) {
      for (std::size_t k = 0; k < doc_.roads[r].sections.size(); ++k) {
        const LaneSection& section = doc_.roads[r].sections[k];
        for (const std::vector<Lane>* side : {&section.left, &section.right}) {
          for (const Lane& lane : *side) fn(r, k, lane);
        }
      }
    }
  }

  /// Lanes with a lanelet: any lane wider than min_lane_width_m somewhere.
  void plan_lanes() {
    for_each_lane([&](std::size_t r, std::size_t k, const Lane& lane) {
      if (max_width(doc_.roads[r], k, lane.id) > options_.min_lane_width_m) {
        built_.insert({r, k, lane.id});
        planned_.push_back({r, k, lane.id});
      } else {
        ++report_.lanes_too_narrow;
      }
    });
  }

  double max_width(const Road& road, std::size_t k, int lane) const {
    const LaneSection& section = road.sections[k];
    const int samples = 16;
    double widest = 0;
    for (int i = 0; i <= samples; ++i) {
      const double s = section.s + (section.s_end - section.s) * i / samples;
      widest = std::max(widest, std::abs(border_t(road, k, lane, s) - border_t(road, k, inner_of(lane), s)));
    }
    return widest;
  }

  bool has_lanelet(std::size_t r, std::size_t k, int lane) const { return built_.count({r, k, lane}) > 0; }

  /// s values where the border's formula changes (its pieces are smooth between them).
  std::vector<double> breakpoints(const Road& road, std::size_t k, int lane) const {
    const LaneSection& section = road.sections[k];
    std::vector<double> s = {section.s, section.s_end};
    const auto add = [&](double value) {
      if (value > section.s && value < section.s_end) s.push_back(value);
    };
    for (const Geometry& g : road.plan_view) add(g.s);
    for (const Cubic& c : road.lane_offset) add(c.s);
    for (const Cubic& c : road.superelevation) add(c.s);
    for (const Cubic& c : road.elevation) add(c.s);
    const std::vector<Lane>& side = lane > 0 ? section.left : section.right;
    for (std::size_t i = 0; i < static_cast<std::size_t>(std::abs(lane)) && i < side.size(); ++i) {
      for (const Cubic& c : side[i].width) add(c.s);
      for (const Cubic& c : side[i].border) add(c.s);
    }
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return b - a < kMinPieceM; }), s.end());
    if (s.size() == 1) s.push_back(section.s_end);
    return s;
  }

  /// The outer border of lane `lane` of section k at s, on the road surface.
  static Eigen::Vector3d border_point(const Road& road, std::size_t k, int lane, double s) {
    return surface_point(road, s, border_t(road, k, lane, s));
  }

  void refine(const Road& road, std::size_t k, int lane, double a, const Eigen::Vector3d& pa, double b,
              const Eigen::Vector3d& pb, std::vector<Eigen::Vector3d>& out, int depth) const {
    const auto at = [&](double s) { return border_point(road, k, lane, s); };
    if (b - a > kMinPieceM && depth < 40 && out.size() < kMaxBorderPoints) {
      const double m = 0.5 * (a + b);
      const Eigen::Vector3d pm = at(m);
      double worst = distance_to_segment(pm, pa, pb);
      for (const double f : {1.0 / 6, 2.0 / 6, 4.0 / 6, 5.0 / 6}) {
        worst = std::max(worst, distance_to_segment(at(a + f * (b - a)), pa, pb));
      }
      if (worst > options_.chord_tolerance_m) {
        refine(road, k, lane, a, pa, m, pm, out, depth + 1);
        refine(road, k, lane, m, pm, b, pb, out, depth + 1);
        return;
      }
    }
    out.push_back(pb);
  }

  std::vector<Eigen::Vector3d> sample(const Road& road, std::size_t k, int lane) const {
    const auto at = [&](double s) { return border_point(road, k, lane, s); };
    const std::vector<double> s = breakpoints(road, k, lane);
    std::vector<Eigen::Vector3d> out = {at(s.front())};
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      const int pieces = std::max(1, static_cast<int>(std::ceil((s[i + 1] - s[i]) / kMaxInitialPieceM)));
      double a = s[i];
      Eigen::Vector3d pa = out.back();
      for (int p = 1; p <= pieces; ++p) {
        const double b = p == pieces ? s[i + 1] : s[i] + (s[i + 1] - s[i]) * p / pieces;
        const Eigen::Vector3d pb = at(b);
        refine(road, k, lane, a, pa, b, pb, out, 0);
        a = b;
        pa = pb;
      }
    }
    if (out.size() == 1) out.push_back(out.front());  // a zero-length section still needs two points
    return out;
  }

  static bool usable(const std::vector<Eigen::Vector3d>& points) {
    return std::all_of(points.begin(), points.end(), [](const Eigen::Vector3d& p) {
      return p.allFinite() && p.cwiseAbs().maxCoeff() < kMaxCoordinateM;
    });
  }

  /// Borders 0..n of each side of each section that a lanelet uses.
  void sample_borders() {
    std::set<std::tuple<std::size_t, std::size_t, int>> needed;
    for (const PlannedLanelet& p : planned_) {
      needed.insert({p.road, p.section, p.lane});
      needed.insert({p.road, p.section, inner_of(p.lane)});
    }
    for (const auto& [r, k, lane] : needed) {
      Border b;
      b.road = r;
      b.section = k;
      b.lane = lane;
      b.points = sample(doc_.roads[r], k, lane);
      if (!usable(b.points) || b.points.size() >= kMaxBorderPoints) {
        warn("road " + doc_.roads[r].id + " section " + std::to_string(k) + " border of lane " + std::to_string(lane) +
             (usable(b.points) ? ": more than " + std::to_string(kMaxBorderPoints) + " points needed"
                               : ": non-finite or far-off coordinates"));
        if (!usable(b.points)) continue;
      }
      b.first_slot = new_slot(b.points.front());
      b.last_slot = new_slot(b.points.back());
      border_index_.emplace(std::tuple(r, k, lane), borders_.size());
      borders_.push_back(std::move(b));
    }
    // A lanelet needs both its borders.
    std::erase_if(planned_, [&](const PlannedLanelet& p) {
      const bool lost = !border_index_.count({p.road, p.section, p.lane}) ||
                        !border_index_.count({p.road, p.section, inner_of(p.lane)});
      if (lost) {
        built_.erase({p.road, p.section, p.lane});
        ++report_.lanes_unusable;
      }
      return lost;
    });
  }

  std::size_t new_slot(const Eigen::Vector3d& p) {
    slot_position_.push_back(p);
    parent_.push_back(parent_.size());
    return parent_.size() - 1;
  }

  std::size_t find(std::size_t slot) {
    while (parent_[slot] != slot) {
      parent_[slot] = parent_[parent_[slot]];
      slot = parent_[slot];
    }
    return slot;
  }

  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;  // the lower slot (earlier road and section) keeps its exact position
  }

  /// The slot of a border's end, or nullopt when no lanelet uses that border.
  std::optional<std::size_t> slot(std::size_t r, std::size_t k, int lane, bool at_end) const {
    const auto it = border_index_.find(std::tuple(r, k, lane));
    if (it == border_index_.end()) return std::nullopt;
    const Border& b = borders_[it->second];
    return at_end ? b.last_slot : b.first_slot;
  }

  /// Within a road, borders meeting at a section joint are the same points.
  void join_section_joints() {
    std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> by_section;
    for (std::size_t i = 0; i < borders_.size(); ++i) by_section[{borders_[i].road, borders_[i].section}].push_back(i);
    for (const auto& [key, ending] : by_section) {
      const auto next = by_section.find({key.first, key.second + 1});
      if (next == by_section.end()) continue;
      for (const std::size_t a : ending) {
        for (const std::size_t b : next->second) {
          const double gap = (slot_position_[borders_[a].last_slot] - slot_position_[borders_[b].first_slot]).norm();
          if (gap <= options_.chord_tolerance_m) unite(borders_[a].last_slot, borders_[b].first_slot);
        }
      }
    }
  }

  /// Lane `lane` at the start or end of road `r` (first or last section).
  std::optional<LaneEnd> road_end(std::size_t r, bool at_end, int lane) const {
    const Road& road = doc_.roads[r];
    if (road.sections.empty()) return std::nullopt;
    const std::size_t k = at_end ? road.sections.size() - 1 : 0;
    if (road.sections[k].lane(lane) == nullptr) return std::nullopt;
    return LaneEnd{r, k, lane, at_end};
  }

  void declare(const LaneEnd& a, const LaneEnd& b) {
    std::pair<LaneEnd, LaneEnd> key = b < a ? std::pair(b, a) : std::pair(a, b);
    links_.insert(key);
  }

  /// Lane links of the file, as pairs of lane ends.
  void collect_links() {
    for_each_lane([&](std::size_t r, std::size_t k, const Lane& lane) {
      collect_lane_link(r, k, lane, lane.successor, true);
      collect_lane_link(r, k, lane, lane.predecessor, false);
    });
    for (const Junction& junction : doc_.junctions) {
      for (const Connection& c : junction.connections) collect_connection(junction, c);
    }
  }

  void collect_lane_link(std::size_t r, std::size_t k, const Lane& lane, const std::optional<int>& target,
                         bool successor) {
    if (!target) return;
    const Road& road = doc_.roads[r];
    const LaneEnd from{r, k, lane.id, successor};
    const bool inside = successor ? k + 1 < road.sections.size() : k > 0;
    if (inside) {
      const std::size_t other = successor ? k + 1 : k - 1;
      if (road.sections[other].lane(*target) == nullptr) {
        missing(lane_name(from) + ": linked lane " + std::to_string(*target) + " is not in the next section");
        return;
      }
      declare(from, LaneEnd{r, other, *target, !successor});
      return;
    }
    const RoadLink& link = successor ? road.successor : road.predecessor;
    if (link.element != RoadLink::Element::kRoad) return;  // junction lanes come from its connections
    const std::optional<std::size_t> other = doc_.road_index(link.id);
    if (!other) {
      missing(lane_name(from) + ": linked road " + link.id + " is not in the file");
      return;
    }
    const std::optional<LaneEnd> to = road_end(*other, link.contact == RoadLink::Contact::kEnd, *target);
    if (!to) {
      missing(lane_name(from) + ": road " + link.id + " has no lane " + std::to_string(*target) + " at its " +
              (link.contact == RoadLink::Contact::kEnd ? "end" : "start"));
      return;
    }
    declare(from, *to);
  }

  void collect_connection(const Junction& junction, const Connection& c) {
    const std::optional<std::size_t> incoming = doc_.road_index(c.incoming_road);
    const std::optional<std::size_t> connecting = doc_.road_index(c.connecting_road);
    if (!incoming || !connecting) {
      missing("junction " + junction.id + " connection " + c.id + ": road " +
              (!incoming ? c.incoming_road : c.connecting_road) + " is not in the file");
      return;
    }
    const Road& in = doc_.roads[*incoming];
    const bool connecting_end = c.contact == RoadLink::Contact::kEnd;
    // The end of the incoming road that touches the junction; when the file
    // does not say (or says both), the end nearer the connecting road's contact.
    const bool succ = in.successor.element == RoadLink::Element::kJunction && in.successor.id == junction.id;
    const bool pred = in.predecessor.element == RoadLink::Element::kJunction && in.predecessor.id == junction.id;
    bool incoming_end = succ;
    if (succ == pred) {
      const ReferencePoint contact =
          reference_point(doc_.roads[*connecting], connecting_end ? doc_.roads[*connecting].length : 0.0);
      const ReferencePoint start = reference_point(in, 0.0);
      const ReferencePoint end = reference_point(in, in.length);
      incoming_end = std::hypot(end.x - contact.x, end.y - contact.y) < std::hypot(start.x - contact.x, start.y - contact.y);
    }
    for (const auto& [from, to] : c.lane_links) {
      const std::optional<LaneEnd> a = road_end(*incoming, incoming_end, from);
      const std::optional<LaneEnd> b = road_end(*connecting, connecting_end, to);
      if (!a || !b) {
        missing("junction " + junction.id + " connection " + c.id + ": laneLink " + std::to_string(from) + " -> " +
                std::to_string(to) + " names a lane the road lacks");
        continue;
      }
      declare(*a, *b);
    }
  }

  void missing(const std::string& message) {
    ++report_.links_missing_target;
    warn(message);
  }

  /// Joins the ends of linked lanes that meet; counts those that do not.
  void join_links() {
    collect_links();
    for (const auto& [a, b] : links_) {
      if (!has_lanelet(a.road, a.section, a.lane) || !has_lanelet(b.road, b.section, b.lane)) continue;
      ++report_.links;
      const auto ai = slot(a.road, a.section, inner_of(a.lane), a.at_end);
      const auto ao = slot(a.road, a.section, a.lane, a.at_end);
      const auto bi = slot(b.road, b.section, inner_of(b.lane), b.at_end);
      const auto bo = slot(b.road, b.section, b.lane, b.at_end);
      // Borders usually meet inner to inner; when one road's reference line lies
      // beyond the other's lanes (a connecting road along a sidewalk) inner meets outer.
      const auto distance = [&](std::size_t x, std::size_t y) { return (slot_position_[x] - slot_position_[y]).norm(); };
      const double straight = std::max(distance(*ai, *bi), distance(*ao, *bo));
      const double crossed = std::max(distance(*ai, *bo), distance(*ao, *bi));
      const bool cross = crossed < straight;
      const double gap = cross ? crossed : straight;
      if (gap > options_.link_tolerance_m) {
        ++report_.links_apart;
        std::ostringstream m;
        m << lane_name(a) << " -> " << lane_name(b) << ": ends " << gap << " m apart, not joined";
        warn(m.str());
        continue;
      }
      unite(*ai, cross ? *bo : *bi);
      unite(*ao, cross ? *bi : *bo);
      ++report_.links_joined;
    }
  }

  static std::string road_type_at(const Road& road, double s) {
    std::string type;
    for (const RoadType& t : road.types) {
      if (t.s <= s + 1e-9) type = t.type;
    }
    return type;
  }

  static std::optional<double> speed_at(const Road& road, const Lane& lane, double s) {
    if (lane.speed_mps) return lane.speed_mps;
    std::optional<double> speed;
    for (const RoadType& t : road.types) {
      if (t.s <= s + 1e-9) speed = t.speed_mps;
    }
    return speed;
  }

  /// The road mark covering most of a section's length on a lane's outer border.
  const RoadMark* dominant_mark(const Lane& lane, const LaneSection& section) {
    if (lane.marks.empty()) return nullptr;
    std::map<std::string, double> length_of;
    const RoadMark* best = nullptr;
    double best_length = -1;
    for (std::size_t i = 0; i < lane.marks.size(); ++i) {
      const double a = std::max(lane.marks[i].s, section.s);
      const double b = std::min(i + 1 < lane.marks.size() ? lane.marks[i + 1].s : section.s_end, section.s_end);
      const double length = (length_of[lane.marks[i].type] += std::max(0.0, b - a));
      if (length > best_length) {
        best_length = length;
        best = &lane.marks[i];
      }
    }
    std::size_t kinds = 0;
    for (const auto& [type, length] : length_of) kinds += length > 0 ? 1 : 0;
    if (kinds > 1) ++report_.mixed_road_marks;
    return best;
  }

  /// Lanelet2 line type/subtype of a border from its road mark (see opendrive.hpp).
  static AttributeList mark_attributes(const RoadMark* mark, int lane) {
    const std::string type = mark ? mark->type : "none";
    AttributeList a;
    const auto line = [&](const char* subtype) {
      a.push_back({"type", "line_thin"});
      a.push_back({"subtype", subtype});
    };
    // Two-line marks are written inner line first; Lanelet2 names the left line
    // first, looking along the line string (along s): inner is left on the right side.
    const bool inner_left = lane <= 0;
    if (type == "solid") {
      line("solid");
    } else if (type == "broken" || type == "broken broken" || type == "botts dots") {
      line("dashed");
    } else if (type == "solid solid") {
      line("solid_solid");
    } else if (type == "solid broken") {
      line(inner_left ? "solid_dashed" : "dashed_solid");
    } else if (type == "broken solid") {
      line(inner_left ? "dashed_solid" : "solid_dashed");
    } else if (type == "curb") {
      a.push_back({"type", "curbstone"});
      a.push_back({"subtype", "high"});
    } else if (type == "edge" || type == "grass") {
      a.push_back({"type", "road_border"});
    } else {
      a.push_back({"type", "virtual"});
    }
    if (mark && !mark->lane_change.empty()) {
      if (mark->lane_change == "both") a.push_back({"lane_change", "yes"});
      if (mark->lane_change == "none") a.push_back({"lane_change", "no"});
    }
    if (mark && !mark->color.empty() && mark->color != "standard") a.push_back({"color", mark->color});
    return a;
  }

  static std::string number_text(double value) {
    std::ostringstream out;
    out.precision(12);
    out << value;
    return out.str();
  }

  void emit() {
    // Ids: lanelets 1..N, then line strings, then points.
    Id next_id = static_cast<Id>(planned_.size()) + 1;
    std::vector<std::size_t> point_of_slot(parent_.size(), SIZE_MAX);
    const auto point_for_slot = [&](std::size_t s) {
      const std::size_t root = find(s);
      report_.max_join_gap_m = std::max(report_.max_join_gap_m, (slot_position_[s] - slot_position_[root]).norm());
      if (point_of_slot[root] == SIZE_MAX) {
        point_of_slot[root] = map_.points.size();
        map_.points.push_back(MapPoint{kInvalidId, slot_position_[root].x(), slot_position_[root].y(),
                                       slot_position_[root].z(), {}});
      }
      return point_of_slot[root];
    };
    // Lanelet2 OSM has no flag for a bound run backwards: a lanelet whose two
    // ways point the same way runs along them. So a border only lanelets against
    // s use is written against s; one shared by both directions stays along s.
    std::vector<bool> along_s(planned_.size());
    std::vector<int> along_users(borders_.size(), 0), against_users(borders_.size(), 0);
    for (std::size_t i = 0; i < planned_.size(); ++i) {
      const PlannedLanelet& p = planned_[i];
      const Road& road = doc_.roads[p.road];
      // Right lanes drive along s in right-hand traffic, left lanes against it.
      bool along = (p.lane < 0) != road.left_hand_traffic;
      if (road.sections[p.section].lane(p.lane)->reversed) along = !along;
      along_s[i] = along;
      for (const int border : {p.lane, inner_of(p.lane)}) {
        ++(along ? along_users : against_users)[border_index_.at(std::tuple(p.road, p.section, border))];
      }
    }
    std::vector<bool> reversed(borders_.size());
    for (std::size_t i = 0; i < borders_.size(); ++i) reversed[i] = along_users[i] == 0 && against_users[i] > 0;

    std::vector<std::size_t> line_of_border(borders_.size());
    for (std::size_t i = 0; i < borders_.size(); ++i) {
      Border& b = borders_[i];
      const Road& road = doc_.roads[b.road];
      const LaneSection& section = road.sections[b.section];
      LineString line;
      line.id = next_id++;
      line.points.push_back(point_for_slot(b.first_slot));
      for (std::size_t p = 1; p + 1 < b.points.size(); ++p) {
        line.points.push_back(map_.points.size());
        map_.points.push_back(MapPoint{kInvalidId, b.points[p].x(), b.points[p].y(), b.points[p].z(), {}});
      }
      line.points.push_back(point_for_slot(b.last_slot));
      if (reversed[i]) std::reverse(line.points.begin(), line.points.end());
      line.attributes = mark_attributes(dominant_mark(*section.lane(b.lane), section), b.lane);
      line.attributes.push_back({"opendrive:road", road.id});
      line.attributes.push_back({"opendrive:section", std::to_string(b.section)});
      line.attributes.push_back({"opendrive:border", std::to_string(b.lane)});
      line_of_border[i] = map_.line_strings.size();
      map_.line_strings.push_back(std::move(line));
    }
    for (MapPoint& p : map_.points) p.id = next_id++;

    Id lanelet_id = 1;
    for (std::size_t i = 0; i < planned_.size(); ++i) {
      const PlannedLanelet& p = planned_[i];
      const Road& road = doc_.roads[p.road];
      const LaneSection& section = road.sections[p.section];
      const Lane& lane = *section.lane(p.lane);
      const std::size_t inner = border_index_.at(std::tuple(p.road, p.section, inner_of(p.lane)));
      const std::size_t outer = border_index_.at(std::tuple(p.road, p.section, p.lane));
      const std::size_t larger_t = p.lane < 0 ? inner : outer;  // the border further left looking along s
      const std::size_t smaller_t = p.lane < 0 ? outer : inner;
      const std::size_t left = along_s[i] ? larger_t : smaller_t;
      const std::size_t right = along_s[i] ? smaller_t : larger_t;
      Lanelet l;
      l.id = lanelet_id++;
      l.left = line_of_border[left];
      l.right = line_of_border[right];
      // A bound is inverted when its way runs against the lanelet.
      l.left_inverted = along_s[i] == reversed[left];
      l.right_inverted = along_s[i] == reversed[right];
      const std::string road_type = road_type_at(road, section.s);
      l.attributes.push_back({"type", "lanelet"});
      l.attributes.push_back({"subtype", lanelet_subtype(lane.type, road_type)});
      l.attributes.push_back({"location", road_type.rfind("town", 0) == 0 ? "urban" : "nonurban"});
      l.attributes.push_back({"one_way", lane.both_directions ? "no" : "yes"});
      if (const std::optional<double> speed = speed_at(road, lane, section.s)) {
        l.attributes.push_back({"speed_limit", number_text(*speed * 3.6)});  // Lanelet2 reads km/h
      }
      l.attributes.push_back({"opendrive:road", road.id});
      l.attributes.push_back({"opendrive:junction", road.junction});
      l.attributes.push_back({"opendrive:section", std::to_string(p.section)});
      l.attributes.push_back({"opendrive:section_s", number_text(section.s)});
      l.attributes.push_back({"opendrive:lane", std::to_string(p.lane)});
      l.attributes.push_back({"opendrive:lane_type", lane.type});
      map_.lanelets.push_back(std::move(l));
    }
  }

  const Document& doc_;
  const LaneletBuildOptions& options_;
  BuildReport& report_;
  LaneletMap map_;
  std::vector<PlannedLanelet> planned_;
  std::set<std::tuple<std::size_t, std::size_t, int>> built_;
  std::vector<Border> borders_;
  std::map<std::tuple<std::size_t, std::size_t, int>, std::size_t> border_index_;
  std::vector<Eigen::Vector3d> slot_position_;
  std::vector<std::size_t> parent_;
  std::set<std::pair<LaneEnd, LaneEnd>> links_;
};

}  // namespace

LaneletMap build_lanelets(const Document& document, const LaneletBuildOptions& options, BuildReport& report) {
  return Builder(document, options, report).run();
}

}  // namespace cooptraj::worldmodel::opendrive
