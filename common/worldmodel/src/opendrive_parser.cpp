// OpenDRIVE XML -> opendrive::Document (pugixml). See opendrive.hpp for what
// is fatal and what is counted.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <pugixml.hpp>
#include <sstream>
#include <unordered_set>

#include "cooptraj/worldmodel/opendrive.hpp"
#include "xml_numbers.hpp"

namespace cooptraj::worldmodel::opendrive {

double piecewise_value(const std::vector<Cubic>& records, double s_query) noexcept {
  if (records.empty()) return 0.0;
  auto it = std::upper_bound(records.begin(), records.end(), s_query,
                             [](double s, const Cubic& c) { return s < c.s; });
  if (it != records.begin()) --it;
  return it->value(s_query);
}

const Lane* LaneSection::lane(int id) const noexcept {
  if (id == 0) return &center;
  const std::vector<Lane>& side = id > 0 ? left : right;
  const std::size_t index = static_cast<std::size_t>(std::abs(id)) - 1;
  if (index < side.size() && side[index].id == id) return &side[index];
  for (const Lane& l : side) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

std::optional<std::size_t> Document::road_index(std::string_view id) const {
  const auto it = road_by_id_.find(std::string(id));
  if (it == road_by_id_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::size_t> Document::junction_index(std::string_view id) const {
  const auto it = junction_by_id_.find(std::string(id));
  if (it == junction_by_id_.end()) return std::nullopt;
  return it->second;
}

void Document::rebuild_index() {
  road_by_id_.clear();
  junction_by_id_.clear();
  for (std::size_t i = 0; i < roads.size(); ++i) road_by_id_.emplace(roads[i].id, i);
  for (std::size_t i = 0; i < junctions.size(); ++i) junction_by_id_.emplace(junctions[i].id, i);
}

std::string ParseReport::summary() const {
  std::ostringstream out;
  bool first = true;
  for (const auto& [name, count] : ignored) {
    out << (first ? "ignored: " : ", ") << name << " x" << count;
    first = false;
  }
  if (warning_count > 0) out << (first ? "" : "; ") << warning_count << (warning_count == 1 ? " warning" : " warnings");
  return out.str();
}

namespace {

using detail::parse_number;

/// Longest road or geometry record accepted [m]: longer is a broken file (and
/// would make sampling and spiral integration unbounded).
constexpr double kMaxRoadLengthM = 1e6;

/// Most heading one arc or spiral record may turn through [rad]: ten full
/// circles, more than any road (a car park's helix ramp turns a few). A
/// spiral is integrated in pieces of 0.25 rad of turn from its start for every
/// point sampled on it, so an absurd curvature (a fuzzed spiral of 402 1/m
/// over 30 m turns 12,000 rad) made one map take minutes; tiny records of high
/// curvature, which converted maps do hold, turn little and stay accepted.
constexpr double kMaxGeometryTurnRad = 20 * std::numbers::pi;

/// Steepest superelevation (roll) accepted [rad]: 45 deg, steeper than any banked track.
constexpr double kMaxRollRad = std::numbers::pi / 4;

/// Widest lane accepted [m]: real lanes are under 10 m, medians and shoulders of junction areas some tens.
constexpr double kMaxLaneWidthM = 100.0;

/// The largest |value| of cubic `c` from its start to `end` (sampled at 65 points).
double largest_magnitude(const Cubic& c, double end) {
  double worst = std::abs(c.value(c.s));
  for (int k = 1; k <= 64 && end > c.s; ++k) worst = std::max(worst, std::abs(c.value(c.s + (end - c.s) * k / 64.0)));
  return worst;
}

/// Children a road may have that this reader does not model (counted).
constexpr std::string_view kIgnoredRoadChildren[] = {"objects", "signals", "surface", "railroad", "userData",
                                                    "include", "dataQuality"};

class Parser {
 public:
  Parser(std::string_view text, const ParseOptions& options, ParseReport& report)
      : text_(text), options_(options), report_(report), lines_(text) {}

  Document run() {
    pugi::xml_document xml;
    const pugi::xml_parse_result parsed =
        xml.load_buffer(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!parsed) {
      throw MapError(where(parsed.offset) + "not a readable XML document: " + parsed.description());
    }
    const pugi::xml_node root = xml.child("OpenDRIVE");
    if (!root) throw MapError(options_.source_name + ":1: no <OpenDRIVE> root element");
    for (const pugi::xml_node child : root.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      if (name == "header") {
        read_header(child);
      } else if (name == "road") {
        read_road(child);
      } else if (name == "junction") {
        read_junction(child);
      } else {
        ++report_.ignored[std::string(name)];  // controller, junctionGroup, station, userData, ...
      }
    }
    document_.rebuild_index();
    return std::move(document_);
  }

 private:
  std::string where(std::ptrdiff_t offset) const {
    return options_.source_name + ":" + std::to_string(lines_.line_of(offset)) + ": ";
  }

  void warn(const pugi::xml_node& node, const std::string& message) {
    ++report_.warning_count;
    if (report_.warnings.size() < options_.max_listed) {
      report_.warnings.push_back(where(node.offset_debug()) + message);
    }
  }

  /// A number attribute; `fallback` when absent; a counted warning (and the
  /// fallback) when unreadable.
  double number(const pugi::xml_node& node, const char* name, double fallback) {
    const pugi::xml_attribute attr = node.attribute(name);
    if (!attr) return fallback;
    const std::optional<double> value = parse_number(attr.value());
    if (!value) {
      warn(node, std::string("<") + node.name() + "> " + name + "='" + attr.value() + "' is not a finite number");
      return fallback;
    }
    return *value;
  }

  /// A number attribute that geometry cannot do without: MapError when absent or unreadable.
  double required(const pugi::xml_node& node, const char* name, const std::string& road_id) {
    const pugi::xml_attribute attr = node.attribute(name);
    const std::optional<double> value = attr ? parse_number(attr.value()) : std::nullopt;
    if (!value) {
      throw MapError(where(node.offset_debug()) + "road " + road_id + ": <" + node.name() + "> " +
                     (attr ? std::string(name) + "='" + attr.value() + "' is not a finite number"
                           : std::string("has no ") + name));
    }
    return *value;
  }

  Cubic cubic(const pugi::xml_node& node, double s) {
    return Cubic{s, number(node, "a", 0), number(node, "b", 0), number(node, "c", 0), number(node, "d", 0)};
  }

  void read_header(const pugi::xml_node& header) {
    Header& h = document_.header;
    h.rev_major = static_cast<int>(number(header, "revMajor", 1));
    h.rev_minor = static_cast<int>(number(header, "revMinor", 0));
    h.name = header.attribute("name").value();
    for (const pugi::xml_node child : header.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      if (name == "geoReference") {
        h.geo_reference = std::string(detail::trim(child.child_value()));
        if (h.geo_reference.empty()) {
          for (const pugi::xml_node part : child.children()) {
            if (part.type() == pugi::node_cdata || part.type() == pugi::node_pcdata) {
              h.geo_reference += part.value();
            }
          }
          h.geo_reference = std::string(detail::trim(h.geo_reference));
        }
      } else if (name == "offset") {
        h.offset_x = number(child, "x", 0);
        h.offset_y = number(child, "y", 0);
        h.offset_z = number(child, "z", 0);
        h.offset_hdg = number(child, "hdg", 0);
      } else {
        ++report_.ignored["header/" + std::string(name)];
      }
    }
  }

  static RoadLink::Contact contact_of(std::string_view text) {
    if (text == "start") return RoadLink::Contact::kStart;
    if (text == "end") return RoadLink::Contact::kEnd;
    return RoadLink::Contact::kNone;
  }

  RoadLink road_link(const pugi::xml_node& node) {
    RoadLink link;
    const std::string_view type = node.attribute("elementType").value();
    link.id = node.attribute("elementId").value();
    link.contact = contact_of(node.attribute("contactPoint").value());
    if (type == "road") {
      link.element = RoadLink::Element::kRoad;
      if (link.contact == RoadLink::Contact::kNone) {
        warn(node, "road link to road " + link.id + " has no contactPoint; taken as 'start'");
        link.contact = RoadLink::Contact::kStart;
      }
    } else if (type == "junction") {
      link.element = RoadLink::Element::kJunction;
    } else {
      warn(node, "link elementType '" + std::string(type) + "' is not road or junction; ignored");
    }
    return link;
  }

  static std::optional<double> speed_of(const pugi::xml_node& speed) {
    const std::optional<double> max = parse_number(speed.attribute("max").value());
    if (!max || *max <= 0) return std::nullopt;
    const std::string_view unit = speed.attribute("unit").value();
    if (unit == "km/h") return *max / 3.6;
    if (unit == "mph") return *max * 0.44704;
    return *max;  // m/s is the default unit
  }

  void read_geometry(const pugi::xml_node& node, Road& road) {
    Geometry g;
    g.s = required(node, "s", road.id);
    g.x = required(node, "x", road.id);
    g.y = required(node, "y", road.id);
    g.hdg = required(node, "hdg", road.id);
    g.length = required(node, "length", road.id);
    if (g.length < 0 || g.length > kMaxRoadLengthM) {
      throw MapError(where(node.offset_debug()) + "road " + road.id + ": <geometry> length " + std::to_string(g.length) +
                     " m is outside [0, " + std::to_string(static_cast<int>(kMaxRoadLengthM)) + "]");
    }
    pugi::xml_node element;
    for (const pugi::xml_node child : node.children()) {
      if (child.type() == pugi::node_element) {
        element = child;
        break;
      }
    }
    const std::string_view kind = element ? element.name() : "";
    if (kind == "line") {
      g.kind = Geometry::Kind::kLine;
    } else if (kind == "arc") {
      g.kind = Geometry::Kind::kArc;
      g.curvature = required(element, "curvature", road.id);
    } else if (kind == "spiral") {
      g.kind = Geometry::Kind::kSpiral;
      g.curv_start = required(element, "curvStart", road.id);
      g.curv_end = required(element, "curvEnd", road.id);
    } else if (kind == "poly3") {
      g.kind = Geometry::Kind::kPoly3;
      g.a = required(element, "a", road.id);
      g.b = required(element, "b", road.id);
      g.c = required(element, "c", road.id);
      g.d = required(element, "d", road.id);
    } else if (kind == "paramPoly3") {
      g.kind = Geometry::Kind::kParamPoly3;
      g.au = required(element, "aU", road.id);
      g.bu = required(element, "bU", road.id);
      g.cu = required(element, "cU", road.id);
      g.du = required(element, "dU", road.id);
      g.av = required(element, "aV", road.id);
      g.bv = required(element, "bV", road.id);
      g.cv = required(element, "cV", road.id);
      g.dv = required(element, "dV", road.id);
      const std::string_view range = element.attribute("pRange").value();
      g.normalized = range != "arcLength";
    } else {
      throw MapError(where(node.offset_debug()) + "road " + road.id + ": <geometry> has no line, arc, spiral, " +
                     "poly3 or paramPoly3" + (kind.empty() ? std::string() : " (found <" + std::string(kind) + ">)"));
    }
    double turn = 0.0;  // [rad]
    if (g.kind == Geometry::Kind::kArc) turn = std::abs(g.curvature) * g.length;
    if (g.kind == Geometry::Kind::kSpiral) turn = std::max(std::abs(g.curv_start), std::abs(g.curv_end)) * g.length;
    if (!(turn <= kMaxGeometryTurnRad)) {
      throw MapError(where(node.offset_debug()) + "road " + road.id + ": <" + std::string(kind) + "> of " +
                     std::to_string(g.length) + " m would turn the heading by " + std::to_string(turn) +
                     " rad, more than " + std::to_string(static_cast<int>(kMaxGeometryTurnRad)) +
                     " (its curvature is no road's)");
    }
    road.plan_view.push_back(g);
  }

  void read_lane(const pugi::xml_node& node, const LaneSection& section, Lane& lane, const std::string& road_id) {
    lane.type = node.attribute("type").value();
    if (lane.type.empty()) lane.type = "none";
    const std::string_view direction = node.attribute("direction").value();
    lane.both_directions = lane.type == "bidirectional" || direction == "both";
    lane.reversed = direction == "reversed";
    for (const pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      const double s = section.s + number(child, "sOffset", 0);
      if (name == "width" || name == "border") {
        if (lane.id == 0) {
          warn(child, "road " + road_id + ": centre lane has a <" + std::string(name) + ">; ignored");
          continue;
        }
        (name == "width" ? lane.width : lane.border).push_back(cubic(child, s));
      } else if (name == "roadMark") {
        RoadMark mark;
        mark.s = s;
        mark.type = child.attribute("type").value();
        if (mark.type.empty()) mark.type = "none";
        mark.color = child.attribute("color").value();
        mark.lane_change = child.attribute("laneChange").value();
        lane.marks.push_back(std::move(mark));
        for (const pugi::xml_node detail : child.children()) {
          if (detail.type() == pugi::node_element) ++report_.ignored["roadMark/" + std::string(detail.name())];
        }
      } else if (name == "link") {
        for (const pugi::xml_node l : child.children()) {
          const std::string_view which = l.name();
          if (which != "predecessor" && which != "successor") continue;
          const std::optional<int> id = detail::parse_integer<int>(l.attribute("id").value());
          if (!id) {
            warn(l, "road " + road_id + " lane " + std::to_string(lane.id) + ": <" + std::string(which) +
                        "> id='" + l.attribute("id").value() + "' is not a lane id; ignored");
            continue;
          }
          (which == "predecessor" ? lane.predecessor : lane.successor) = *id;
        }
      } else if (name == "speed") {
        lane.speed_mps = speed_of(child);
      } else {
        ++report_.ignored["lane/" + std::string(name)];  // height, material, visibility, access, rule, userData
      }
    }
    const auto by_s = [](const auto& a, const auto& b) { return a.s < b.s; };
    std::stable_sort(lane.width.begin(), lane.width.end(), by_s);
    std::stable_sort(lane.border.begin(), lane.border.end(), by_s);
    std::stable_sort(lane.marks.begin(), lane.marks.end(), by_s);
  }

  void read_side(const pugi::xml_node& side_node, int sign, LaneSection& section, const std::string& road_id) {
    std::vector<Lane>& side = sign > 0 ? section.left : section.right;
    for (const pugi::xml_node node : side_node.children("lane")) {
      const std::optional<int> id = detail::parse_integer<int>(node.attribute("id").value());
      if (!id || (sign > 0 && *id <= 0) || (sign < 0 && *id >= 0) || (sign == 0 && *id != 0)) {
        warn(node, "road " + road_id + ": lane id '" + node.attribute("id").value() + "' does not belong in <" +
                       side_node.name() + ">; lane ignored");
        continue;
      }
      Lane lane;
      lane.id = *id;
      read_lane(node, section, lane, road_id);
      if (sign == 0) {
        section.center = std::move(lane);
      } else {
        side.push_back(std::move(lane));
      }
    }
    if (sign == 0) return;
    std::sort(side.begin(), side.end(), [](const Lane& a, const Lane& b) { return std::abs(a.id) < std::abs(b.id); });
    // Ids must run 1, 2, 3 (or -1, -2, -3) without gaps or repeats: the borders are summed inward-out.
    for (std::size_t i = 0; i < side.size(); ++i) {
      if (std::abs(side[i].id) != static_cast<int>(i) + 1) {
        warn(side_node, "road " + road_id + " section s=" + std::to_string(section.s) + ": lane ids on the " +
                            (sign > 0 ? "left" : "right") + " are not consecutive from " + (sign > 0 ? "1" : "-1") +
                            "; lanes from id " + std::to_string(side[i].id) + " outward ignored");
        side.resize(i);
        break;
      }
    }
  }

  void read_lanes(const pugi::xml_node& lanes, Road& road) {
    for (const pugi::xml_node child : lanes.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      if (name == "laneOffset") {
        road.lane_offset.push_back(cubic(child, number(child, "s", 0)));
      } else if (name == "laneSection") {
        LaneSection section;
        section.s = number(child, "s", 0);
        if (child.attribute("singleSide").as_bool()) ++report_.ignored["laneSection@singleSide"];
        for (const pugi::xml_node side : child.children()) {
          const std::string_view side_name = side.name();
          if (side_name == "left") {
            read_side(side, +1, section, road.id);
          } else if (side_name == "right") {
            read_side(side, -1, section, road.id);
          } else if (side_name == "center") {
            read_side(side, 0, section, road.id);
          } else if (side.type() == pugi::node_element) {
            ++report_.ignored["laneSection/" + std::string(side_name)];
          }
        }
        road.sections.push_back(std::move(section));
      } else {
        ++report_.ignored["lanes/" + std::string(name)];
      }
    }
  }

  void read_road(const pugi::xml_node& node) {
    Road road;
    road.id = node.attribute("id").value();
    road.name = node.attribute("name").value();
    road.line = lines_.line_of(node.offset_debug());
    road.junction = node.attribute("junction").value();
    if (road.junction.empty()) road.junction = "-1";
    road.left_hand_traffic = std::string_view(node.attribute("rule").value()) == "LHT";
    if (road.id.empty()) throw MapError(where(node.offset_debug()) + "<road> has no id");
    if (!seen_roads_.insert(road.id).second) {
      warn(node, "road " + road.id + " appears twice; the second is ignored");
      return;
    }
    road.length = required(node, "length", road.id);
    if (road.length < 0 || road.length > kMaxRoadLengthM) {
      throw MapError(where(node.offset_debug()) + "road " + road.id + ": length " + std::to_string(road.length) +
                     " m is outside [0, " + std::to_string(static_cast<int>(kMaxRoadLengthM)) + "]");
    }
    for (const pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      if (name == "link") {
        for (const pugi::xml_node l : child.children()) {
          const std::string_view which = l.name();
          if (which == "predecessor") road.predecessor = road_link(l);
          if (which == "successor") road.successor = road_link(l);
          if (which == "neighbor") ++report_.ignored["road/link/neighbor"];
        }
      } else if (name == "type") {
        RoadType type;
        type.s = number(child, "s", 0);
        type.type = child.attribute("type").value();
        if (const pugi::xml_node speed = child.child("speed")) type.speed_mps = speed_of(speed);
        road.types.push_back(std::move(type));
      } else if (name == "planView") {
        for (const pugi::xml_node g : child.children("geometry")) read_geometry(g, road);
      } else if (name == "elevationProfile") {
        for (const pugi::xml_node e : child.children("elevation")) road.elevation.push_back(cubic(e, number(e, "s", 0)));
      } else if (name == "lateralProfile") {
        for (const pugi::xml_node e : child.children()) {
          if (e.type() != pugi::node_element) continue;
          if (std::string_view(e.name()) == "superelevation") {
            road.superelevation.push_back(cubic(e, number(e, "s", 0)));
          } else {
            ++report_.ignored["lateralProfile/" + std::string(e.name())];  // shape, crossfall
          }
        }
      } else if (name == "lanes") {
        read_lanes(child, road);
      } else if (std::find(std::begin(kIgnoredRoadChildren), std::end(kIgnoredRoadChildren), name) !=
                 std::end(kIgnoredRoadChildren)) {
        ++report_.ignored[std::string(name)];
      } else {
        ++report_.ignored["road/" + std::string(name)];
      }
    }
    if (road.plan_view.empty()) {
      throw MapError(where(node.offset_debug()) + "road " + road.id + ": no <planView> geometry");
    }
    const auto by_s = [](const auto& a, const auto& b) { return a.s < b.s; };
    std::stable_sort(road.plan_view.begin(), road.plan_view.end(), by_s);
    std::stable_sort(road.elevation.begin(), road.elevation.end(), by_s);
    std::stable_sort(road.superelevation.begin(), road.superelevation.end(), by_s);
    // A roll beyond kMaxRollRad is no road's: such a record is read as flat, with a warning. (Found by
    // fuzz_opendrive: a cubic term of 2 rolled the road through thousands of turns over 80 m, and the
    // lane borders that follow it took 20,000 points each.)
    for (std::size_t i = 0; i < road.superelevation.size(); ++i) {
      Cubic& c = road.superelevation[i];
      const double end = i + 1 < road.superelevation.size() ? road.superelevation[i + 1].s : road.length;
      const double worst = largest_magnitude(c, end);
      if (!(worst <= kMaxRollRad)) {
        warn(node, "road " + road.id + ": superelevation at s=" + std::to_string(c.s) + " reaches " +
                       std::to_string(worst) + " rad (more than " + std::to_string(kMaxRollRad) + "); read as flat");
        c = Cubic{c.s, 0, 0, 0, 0};
      }
    }
    std::stable_sort(road.lane_offset.begin(), road.lane_offset.end(), by_s);
    std::stable_sort(road.sections.begin(), road.sections.end(), by_s);
    std::stable_sort(road.types.begin(), road.types.end(), by_s);
    if (road.sections.empty()) warn(node, "road " + road.id + " has no <laneSection>; it gets no lanelets");
    // Sections start inside the road; one past its end would have no length.
    while (!road.sections.empty() && road.sections.back().s >= road.length && road.sections.size() > 1) {
      warn(node, "road " + road.id + ": laneSection at s=" + std::to_string(road.sections.back().s) +
                     " starts at or past the road's end; ignored");
      road.sections.pop_back();
    }
    for (std::size_t i = 0; i < road.sections.size(); ++i) {
      road.sections[i].s = std::clamp(road.sections[i].s, 0.0, road.length);
      road.sections[i].s_end = i + 1 < road.sections.size() ? road.sections[i + 1].s : road.length;
    }
    // A width polynomial wider than kMaxLaneWidthM somewhere is no lane's: read as 0 (as an unreadable
    // width is), with a warning. (Found by fuzz_opendrive: a cubic term of 5 made a lane 7.8 km wide and
    // its borders 20,000 points long.)
    for (LaneSection& section : road.sections) {
      for (std::vector<Lane>* side : {&section.left, &section.right}) {
        for (Lane& lane : *side) {
          for (std::size_t k = 0; k < lane.width.size(); ++k) {
            const double end = k + 1 < lane.width.size() ? lane.width[k + 1].s : section.s_end;
            if (!(largest_magnitude(lane.width[k], end) <= kMaxLaneWidthM)) {
              warn(node, "road " + road.id + " lane " + std::to_string(lane.id) + ": width at s=" +
                             std::to_string(lane.width[k].s) + " grows past " +
                             std::to_string(static_cast<int>(kMaxLaneWidthM)) + " m; read as 0");
              lane.width[k] = Cubic{lane.width[k].s, 0, 0, 0, 0};
            }
          }
        }
      }
    }
    document_.roads.push_back(std::move(road));
  }

  void read_junction(const pugi::xml_node& node) {
    Junction junction;
    junction.id = node.attribute("id").value();
    junction.name = node.attribute("name").value();
    for (const pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string_view name = child.name();
      if (name != "connection") {
        ++report_.ignored["junction/" + std::string(name)];  // priority, controller, surface
        continue;
      }
      Connection c;
      c.id = child.attribute("id").value();
      c.incoming_road = child.attribute("incomingRoad").value();
      c.connecting_road = child.attribute("connectingRoad").value();
      if (c.connecting_road.empty()) c.connecting_road = child.attribute("linkedRoad").value();  // direct junctions
      c.contact = contact_of(child.attribute("contactPoint").value());
      if (c.contact == RoadLink::Contact::kNone) {
        warn(child, "junction " + junction.id + " connection " + c.id + " has no contactPoint; taken as 'start'");
        c.contact = RoadLink::Contact::kStart;
      }
      for (const pugi::xml_node l : child.children("laneLink")) {
        const std::optional<int> from = detail::parse_integer<int>(l.attribute("from").value());
        const std::optional<int> to = detail::parse_integer<int>(l.attribute("to").value());
        if (!from || !to) {
          warn(l, "junction " + junction.id + " connection " + c.id + ": laneLink without numeric from/to; ignored");
          continue;
        }
        c.lane_links.emplace_back(*from, *to);
      }
      junction.connections.push_back(std::move(c));
    }
    document_.junctions.push_back(std::move(junction));
  }

  std::string_view text_;
  const ParseOptions& options_;
  ParseReport& report_;
  detail::LineTable lines_;
  Document document_;
  std::unordered_set<std::string> seen_roads_;
};

}  // namespace

Document parse(std::string_view xml_text, const ParseOptions& options, ParseReport& report) {
  return Parser(xml_text, options, report).run();
}

}  // namespace cooptraj::worldmodel::opendrive
