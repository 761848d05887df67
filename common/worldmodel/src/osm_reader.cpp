// Lanelet2 OSM reader (pugixml). See osm.hpp for the coordinate and error rules.

#include <GeographicLib/MGRS.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <iterator>
#include <map>
#include <pugixml.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "cooptraj/worldmodel/osm.hpp"
#include "xml_numbers.hpp"

namespace cooptraj::worldmodel {

std::string MapProblem::to_string(std::string_view source_name) const {
  std::ostringstream out;
  out << source_name << ':' << line << ": " << element;
  if (id != kInvalidId) out << ' ' << id;
  out << ": " << message;
  return out.str();
}

namespace {

using detail::parse_number;

std::optional<Id> parse_id(std::string_view text) { return detail::parse_integer<Id>(text); }

/// SW corner of an MGRS 100 km grid square, in UTM.
struct GridSquare {
  int zone = 0;
  bool north = true;
  double easting_m = 0;
  double northing_m = 0;
};

class Reader {
 public:
  Reader(std::string_view text, const OsmLoadOptions& options) : text_(text), options_(options), lines_(text) {}

  OsmLoadResult run() {
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed =
        doc.load_buffer(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!parsed) {
      throw MapError(options_.source_name + ":" + std::to_string(line_of(parsed.offset)) +
                     ": not a readable XML document: " + parsed.description());
    }
    const pugi::xml_node osm = doc.child("osm");
    if (!osm) throw MapError(options_.source_name + ":1: no <osm> root element");

    read_nodes(osm);
    read_ways(osm);
    read_relations(osm);
    result_.map.rebuild_index();
    return std::move(result_);
  }

 private:
  std::size_t line_of(std::ptrdiff_t offset) const { return lines_.line_of(offset); }

  /// Records a problem; throws in strict mode.
  void problem(const pugi::xml_node& node, const char* element, Id id, const std::string& message) {
    MapProblem p{line_of(node.offset_debug()), element, id, message};
    if (!options_.lenient) throw MapError(p.to_string(options_.source_name));
    result_.problems.push_back(std::move(p));
  }

  static AttributeList tags_of(const pugi::xml_node& element) {
    AttributeList tags;
    for (const pugi::xml_node tag : element.children("tag")) {
      tags.push_back({tag.attribute("k").value(), tag.attribute("v").value()});
    }
    return tags;
  }

  static std::string tag_value(const pugi::xml_node& element, const char* key) {
    for (const pugi::xml_node tag : element.children("tag")) {
      if (std::string_view(tag.attribute("k").value()) == key) return tag.attribute("v").value();
    }
    return {};
  }

  static bool has_tag(const pugi::xml_node& element, const char* key) {
    for (const pugi::xml_node tag : element.children("tag")) {
      if (std::string_view(tag.attribute("k").value()) == key) return true;
    }
    return false;
  }

  std::optional<Id> element_id(const pugi::xml_node& element, const char* kind) {
    const pugi::xml_attribute attr = element.attribute("id");
    const std::optional<Id> id = attr ? parse_id(attr.value()) : std::nullopt;
    if (!id) {
      problem(element, kind, kInvalidId,
              attr ? "id '" + std::string(attr.value()) + "' is not an integer" : "has no id");
    }
    return id;
  }

  void choose_coordinates(const pugi::xml_node& first_node) {
    OsmCoordinates mode = options_.coordinates;
    if (mode == OsmCoordinates::kAuto) {
      const bool local = has_tag(first_node, "local_x") && has_tag(first_node, "local_y");
      const bool mgrs = has_tag(first_node, "mgrs_code");
      mode = (local && (!options_.frame || mgrs)) ? OsmCoordinates::kLocalXY : OsmCoordinates::kLatLon;
    }
    result_.coordinates_used = mode;
    if (options_.frame) result_.map.frame.emplace(*options_.frame);  // ConfigError propagates
  }

  std::optional<GridSquare> grid_square(const std::string& code) {
    std::size_t digits = 0;
    while (digits < code.size() && digits < 2 && std::isdigit(static_cast<unsigned char>(code[digits]))) {
      ++digits;
    }
    if (digits == 0 || code.size() < digits + 3) return std::nullopt;
    const std::string prefix = code.substr(0, digits + 3);
    if (const auto it = squares_.find(prefix); it != squares_.end()) return it->second;
    GridSquare square;
    try {
      int precision = 0;
      GeographicLib::MGRS::Reverse(prefix, square.zone, square.north, square.easting_m, square.northing_m,
                                   precision, false);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    if (square.zone < 1 || square.zone > 60) return std::nullopt;  // UPS squares are not supported
    squares_.emplace(prefix, square);
    return square;
  }

  /// Map coordinates of a local_x/local_y node.
  std::optional<Eigen::Vector3d> local_to_map(const pugi::xml_node& node, Id id, double x, double y,
                                              double ele) {
    const std::string code = tag_value(node, "mgrs_code");
    if (code.empty()) {
      if (result_.map.frame) {
        problem(node, "node", id, "has local_x/local_y but no mgrs_code: cannot place it in the configured frame");
        return std::nullopt;
      }
      return Eigen::Vector3d(x, y, ele);
    }
    const std::optional<GridSquare> square = grid_square(code);
    if (!square) {
      problem(node, "node", id, "mgrs_code '" + code + "' is not a valid MGRS grid square");
      return std::nullopt;
    }
    if (!result_.map.frame) {
      // The map's own frame: UTM of the square's zone, its SW corner subtracted.
      // A damaged square (a letter that puts it far outside its zone) has no corner.
      const Result<geodesy::GeoPoint> corner =
          geodesy::try_from_utm({square->easting_m, square->northing_m, 0.0, square->zone, square->north});
      if (!corner) {
        problem(node, "node", id, "mgrs_code '" + code + "': " + corner.status().message());
        return std::nullopt;
      }
      geodesy::MapFrameConfig config;
      config.kind = geodesy::MapFrameConfig::Kind::kUtm;
      config.origin = *corner;
      config.utm_zone = square->zone;
      result_.map.frame.emplace(config);
    }
    const geodesy::MapFrame& frame = *result_.map.frame;
    const double easting = square->easting_m + x;
    const double northing = square->northing_m + y;
    if (frame.config().kind == geodesy::MapFrameConfig::Kind::kUtm && frame.utm_zone() == square->zone &&
        frame.utm_north() == square->north) {
      const Eigen::Vector3d offset = frame.utm_offset_m();
      return Eigen::Vector3d(easting - offset.x(), northing - offset.y(), ele - offset.z());
    }
    const Result<geodesy::GeoPoint> geo =
        geodesy::try_from_utm({easting, northing, ele, square->zone, square->north});
    if (!geo) {
      problem(node, "node", id, "local_x/local_y outside its UTM zone: " + geo.status().message());
      return std::nullopt;
    }
    const Result<Eigen::Vector3d> p = frame.try_to_map(*geo);
    if (!p) {
      problem(node, "node", id, "cannot project into the map frame: " + p.status().message());
      return std::nullopt;
    }
    return *p;
  }

  void read_nodes(const pugi::xml_node& osm) {
    bool first = true;
    for (const pugi::xml_node node : osm.children("node")) {
      ++result_.nodes_in_file;
      if (first) {
        choose_coordinates(node);
        first = false;
      }
      const std::optional<Id> id = element_id(node, "node");
      if (!id) continue;
      if (point_by_id_.count(*id) != 0) {
        problem(node, "node", *id, "duplicate node id");
        continue;
      }
      double ele = 0;
      const std::string ele_text = tag_value(node, "ele");
      if (!ele_text.empty()) {
        const std::optional<double> value = parse_number(ele_text);
        if (!value) {
          problem(node, "node", *id, "ele '" + ele_text + "' is not a number");
          continue;
        }
        ele = *value;
      }
      std::optional<Eigen::Vector3d> p_map;
      if (result_.coordinates_used == OsmCoordinates::kLocalXY) {
        const std::string xs = tag_value(node, "local_x");
        const std::string ys = tag_value(node, "local_y");
        const std::optional<double> x = parse_number(xs);
        const std::optional<double> y = parse_number(ys);
        if (!x || !y) {
          problem(node, "node", *id,
                  "local_x '" + xs + "' / local_y '" + ys + "' missing or not numbers");
          continue;
        }
        p_map = local_to_map(node, *id, *x, *y, ele);
      } else {
        const std::string lat_text = node.attribute("lat").value();
        const std::string lon_text = node.attribute("lon").value();
        const std::optional<double> lat = parse_number(lat_text);
        const std::optional<double> lon = parse_number(lon_text);
        if (!lat || !lon) {
          problem(node, "node", *id, "lat '" + lat_text + "' / lon '" + lon_text + "' missing or not numbers");
          continue;
        }
        if (std::abs(*lat) > 90.0) {
          problem(node, "node", *id, "lat " + lat_text + " is outside [-90, 90]");
          continue;
        }
        if (!result_.map.frame) {
          geodesy::MapFrameConfig config;  // the map's own frame: UTM, first node's UTM subtracted
          config.origin = {*lat, *lon, 0.0};
          try {
            result_.map.frame.emplace(config);
          } catch (const Error& e) {
            problem(node, "node", *id, std::string("cannot define the map frame here: ") + e.what());
            continue;
          }
        }
        const Result<Eigen::Vector3d> p = result_.map.frame->try_to_map({*lat, *lon, ele});
        if (!p) {
          problem(node, "node", *id, "cannot project into the map frame: " + p.status().message());
          continue;
        }
        p_map = *p;
      }
      if (!p_map) continue;
      MapPoint point;
      point.id = *id;
      point.x_m = p_map->x();
      point.y_m = p_map->y();
      point.z_m = p_map->z();
      for (Attribute& tag : tags_of(node)) {
        if (tag.key == "ele" || tag.key == "local_x" || tag.key == "local_y" || tag.key == "mgrs_code") continue;
        point.attributes.push_back(std::move(tag));
      }
      point_by_id_.emplace(*id, result_.map.points.size());
      result_.map.points.push_back(std::move(point));
    }
  }

  void read_ways(const pugi::xml_node& osm) {
    for (const pugi::xml_node way : osm.children("way")) {
      ++result_.ways_in_file;
      const std::optional<Id> id = element_id(way, "way");
      if (!id) continue;
      if (way_by_id_.count(*id) != 0) {
        problem(way, "way", *id, "duplicate way id");
        continue;
      }
      LineString line;
      line.id = *id;
      bool ok = true;
      for (const pugi::xml_node nd : way.children("nd")) {
        const std::optional<Id> ref = parse_id(nd.attribute("ref").value());
        const auto it = ref ? point_by_id_.find(*ref) : point_by_id_.end();
        if (it == point_by_id_.end()) {
          problem(way, "way", *id,
                  ref ? "references missing node " + std::to_string(*ref)
                      : "has an nd whose ref '" + std::string(nd.attribute("ref").value()) + "' is not an id");
          ok = false;
          break;
        }
        line.points.push_back(it->second);
      }
      if (!ok) continue;
      // A way without nodes (JOSM leaves deleted ones behind) is kept, as Lanelet2 does;
      // a lanelet that uses it as a bound is reported there.
      line.attributes = tags_of(way);
      way_by_id_.emplace(*id, result_.map.line_strings.size());
      result_.map.line_strings.push_back(std::move(line));
    }
  }

  static RelationMember::Kind member_kind(std::string_view type) {
    if (type == "node") return RelationMember::Kind::kNode;
    if (type == "relation") return RelationMember::Kind::kRelation;
    return RelationMember::Kind::kWay;
  }

  void read_relations(const pugi::xml_node& osm) {
    // Every relation id in the file (regulatory elements may refer to any relation).
    std::unordered_set<Id> relation_ids;
    for (const pugi::xml_node rel : osm.children("relation")) {
      if (const std::optional<Id> id = parse_id(rel.attribute("id").value())) relation_ids.insert(*id);
    }
    std::unordered_set<Id> seen;
    // Pass 1: regulatory elements, so lanelets and areas can refer to them.
    for (const pugi::xml_node rel : osm.children("relation")) {
      ++result_.relations_in_file;
      const std::optional<Id> id = element_id(rel, "relation");
      if (!id) continue;
      if (!seen.insert(*id).second) {
        problem(rel, "relation", *id, "duplicate relation id");
        continue;
      }
      const std::string type = tag_value(rel, "type");
      if (type == "lanelet") ++result_.lanelets_in_file;
      if (type != "regulatory_element") continue;
      RegulatoryElement element;
      element.id = *id;
      for (const pugi::xml_node m : rel.children("member")) {
        RelationMember member;
        member.kind = member_kind(m.attribute("type").value());
        member.role = m.attribute("role").value();
        const std::optional<Id> ref = parse_id(m.attribute("ref").value());
        bool exists = false;
        if (ref) {
          switch (member.kind) {
            case RelationMember::Kind::kNode: exists = point_by_id_.count(*ref) != 0; break;
            case RelationMember::Kind::kWay: exists = way_by_id_.count(*ref) != 0; break;
            case RelationMember::Kind::kRelation: exists = relation_ids.count(*ref) != 0; break;
          }
        }
        if (!exists) {
          problem(rel, "relation", *id,
                  "regulatory element member (role '" + member.role + "') references missing " +
                      m.attribute("type").value() + " " + m.attribute("ref").value());
          continue;  // lenient: the member is dropped, the element kept
        }
        member.ref = *ref;
        element.members.push_back(std::move(member));
      }
      element.attributes = tags_of(rel);
      regelem_by_id_.emplace(*id, result_.map.regulatory_elements.size());
      result_.map.regulatory_elements.push_back(std::move(element));
    }
    // Pass 2: lanelets and areas (duplicates were reported in pass 1).
    std::unordered_set<Id> done;
    for (const pugi::xml_node rel : osm.children("relation")) {
      const std::optional<Id> id = parse_id(rel.attribute("id").value());
      if (!id || !done.insert(*id).second) continue;
      const std::string type = tag_value(rel, "type");
      if (type == "lanelet") {
        read_lanelet(rel, *id);
      } else if (type == "multipolygon") {
        read_area(rel, *id);
      }
    }
  }

  std::optional<std::size_t> way_member(const pugi::xml_node& rel, const pugi::xml_node& m, Id id,
                                        const std::string& role) {
    const std::optional<Id> ref = parse_id(m.attribute("ref").value());
    const auto it = ref ? way_by_id_.find(*ref) : way_by_id_.end();
    if (std::string_view(m.attribute("type").value()) != "way" || it == way_by_id_.end()) {
      problem(rel, "relation", id,
              "member '" + role + "' references missing way " + std::string(m.attribute("ref").value()));
      return std::nullopt;
    }
    return it->second;
  }

  std::vector<std::size_t> regelem_members(const pugi::xml_node& rel, Id id) {
    std::vector<std::size_t> out;
    for (const pugi::xml_node m : rel.children("member")) {
      if (std::string_view(m.attribute("role").value()) != "regulatory_element") continue;
      const std::optional<Id> ref = parse_id(m.attribute("ref").value());
      const auto it = ref ? regelem_by_id_.find(*ref) : regelem_by_id_.end();
      if (it == regelem_by_id_.end()) {
        problem(rel, "relation", id,
                "references missing regulatory element " + std::string(m.attribute("ref").value()));
        continue;  // lenient: the reference is dropped
      }
      out.push_back(it->second);
    }
    return out;
  }

  void read_lanelet(const pugi::xml_node& rel, Id id) {
    std::optional<std::size_t> left;
    std::optional<std::size_t> right;
    std::optional<std::size_t> centre;
    for (const pugi::xml_node m : rel.children("member")) {
      const std::string role = m.attribute("role").value();
      std::optional<std::size_t>* slot = role == "left"         ? &left
                                         : role == "right"      ? &right
                                         : role == "centerline" ? &centre
                                                                : nullptr;
      if (slot == nullptr) continue;
      if (slot->has_value()) {
        problem(rel, "relation", id, "lanelet has more than one '" + role + "' member");
        return;
      }
      *slot = way_member(rel, m, id, role);
      if (!slot->has_value()) return;
    }
    if (!left || !right) {
      problem(rel, "relation", id,
              std::string("lanelet has no ") + (!left && !right ? "left and no right" : !left ? "left" : "right") +
                  " bound");
      return;
    }
    const auto& lines = result_.map.line_strings;
    for (const auto& [index, role] : {std::pair{*left, "left"}, std::pair{*right, "right"}}) {
      if (lines[index].points.size() < 2) {
        problem(rel, "relation", id,
                std::string("lanelet ") + role + " bound (way " + std::to_string(lines[index].id) +
                    ") has fewer than 2 nodes");
        return;
      }
    }
    Lanelet lanelet;
    lanelet.id = id;
    lanelet.left = *left;
    lanelet.right = *right;
    lanelet.centerline = centre;
    lanelet.regulatory_elements = regelem_members(rel, id);
    lanelet.attributes = tags_of(rel);
    orient(lanelet);
    result_.map.lanelets.push_back(std::move(lanelet));
  }

  Eigen::Vector2d xy(std::size_t point) const {
    const MapPoint& p = result_.map.points[point];
    return {p.x_m, p.y_m};
  }

  /// Lanelet2's rule: bounds that point in opposite directions are aligned;
  /// the direction is the one that keeps the left bound on the left.
  void orient(Lanelet& lanelet) const {
    const auto& l = result_.map.line_strings[lanelet.left].points;
    const auto& r = result_.map.line_strings[lanelet.right].points;
    const Eigen::Vector2d l0 = xy(l.front()), l1 = xy(l.back()), r0 = xy(r.front()), r1 = xy(r.back());
    const bool opposite = (l0 - r0).norm() + (l1 - r1).norm() > (l0 - r1).norm() + (l1 - r0).norm();
    lanelet.left_inverted = false;
    lanelet.right_inverted = opposite;
    if (opposite) {
      // Direction along the left way; the left bound must lie left of the right one.
      const Eigen::Vector2d dir = l1 - l0;
      const Eigen::Vector2d to_left = 0.5 * (l0 + l1) - 0.5 * (r0 + r1);
      if (dir.x() * to_left.y() - dir.y() * to_left.x() < 0) {
        lanelet.left_inverted = true;
        lanelet.right_inverted = false;
      }
    }
    if (lanelet.centerline) {
      const auto& c = result_.map.line_strings[*lanelet.centerline].points;
      const Eigen::Vector2d start = lanelet.left_inverted ? l1 : l0;
      lanelet.centerline_inverted = (xy(c.back()) - start).norm() < (xy(c.front()) - start).norm();
    }
  }

  void read_area(const pugi::xml_node& rel, Id id) {
    Area area;
    area.id = id;
    for (const pugi::xml_node m : rel.children("member")) {
      const std::string role = m.attribute("role").value();
      if (role != "outer" && role != "inner") continue;
      const std::optional<std::size_t> way = way_member(rel, m, id, role);
      if (!way) return;
      (role == "outer" ? area.outer : area.inner).push_back(*way);
    }
    if (area.outer.empty()) {
      problem(rel, "relation", id, "multipolygon has no outer way");
      return;
    }
    area.regulatory_elements = regelem_members(rel, id);
    area.attributes = tags_of(rel);
    result_.map.areas.push_back(std::move(area));
  }

  std::string_view text_;
  const OsmLoadOptions& options_;
  detail::LineTable lines_;
  OsmLoadResult result_;
  std::unordered_map<Id, std::size_t> point_by_id_;
  std::unordered_map<Id, std::size_t> way_by_id_;
  std::unordered_map<Id, std::size_t> regelem_by_id_;
  std::map<std::string, GridSquare> squares_;
};

}  // namespace

OsmLoadResult load_osm(std::string_view xml_text, const OsmLoadOptions& options) {
  return Reader(xml_text, options).run();
}

OsmLoadResult load_osm(std::istream& in, const OsmLoadOptions& options) {
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw MapError(options.source_name + ": read error");
  return load_osm(std::string_view(text), options);
}

}  // namespace cooptraj::worldmodel
