// Lanelet2 OSM writer: the inverse of osm_reader.cpp for lat/lon maps.

#include <cstdio>
#include <ostream>
#include <string>

#include "cooptraj/worldmodel/osm.hpp"

namespace cooptraj::worldmodel {

namespace {

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

/// Writes the tags; `type` first when the primitive has none (maps built in memory).
void write_tags(std::ostream& out, const AttributeList& tags, const char* default_type = nullptr) {
  if (default_type != nullptr && find_attribute(tags, "type") == nullptr) {
    out << "    <tag k=\"type\" v=\"" << default_type << "\"/>\n";
  }
  for (const Attribute& tag : tags) {
    out << "    <tag k=\"" << escape(tag.key) << "\" v=\"" << escape(tag.value) << "\"/>\n";
  }
}

void write_way_member(std::ostream& out, const LaneletMap& map, std::size_t line, const char* role) {
  out << "    <member type=\"way\" role=\"" << role << "\" ref=\"" << map.line_strings.at(line).id << "\"/>\n";
}

void write_regelem_members(std::ostream& out, const LaneletMap& map, const std::vector<std::size_t>& regelems) {
  for (const std::size_t r : regelems) {
    out << "    <member type=\"relation\" role=\"regulatory_element\" ref=\""
        << map.regulatory_elements.at(r).id << "\"/>\n";
  }
}

const char* kind_name(RelationMember::Kind kind) {
  switch (kind) {
    case RelationMember::Kind::kNode: return "node";
    case RelationMember::Kind::kWay: return "way";
    case RelationMember::Kind::kRelation: return "relation";
  }
  return "way";
}

}  // namespace

void write_osm(const LaneletMap& map, std::ostream& out, const geodesy::MapFrame& frame,
               const OsmWriteOptions& options) {
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<osm version=\"0.6\" generator=\"cooptraj\">\n";
  for (const MapPoint& p : map.points) {
    const geodesy::GeoPoint geo = frame.to_geo(Eigen::Vector3d(p.x_m, p.y_m, p.z_m));
    out << "  <node id=\"" << p.id << "\" lat=\"" << fixed(geo.latitude_deg, options.lat_lon_decimals)
        << "\" lon=\"" << fixed(geo.longitude_deg, options.lat_lon_decimals) << "\">\n";
    out << "    <tag k=\"ele\" v=\"" << fixed(geo.altitude_m, 4) << "\"/>\n";
    if (options.write_local_xy) {
      out << "    <tag k=\"local_x\" v=\"" << fixed(p.x_m, 4) << "\"/>\n";
      out << "    <tag k=\"local_y\" v=\"" << fixed(p.y_m, 4) << "\"/>\n";
    }
    write_tags(out, p.attributes);
    out << "  </node>\n";
  }
  for (const LineString& line : map.line_strings) {
    out << "  <way id=\"" << line.id << "\">\n";
    for (const std::size_t point : line.points) out << "    <nd ref=\"" << map.points.at(point).id << "\"/>\n";
    write_tags(out, line.attributes);
    out << "  </way>\n";
  }
  for (const RegulatoryElement& r : map.regulatory_elements) {
    out << "  <relation id=\"" << r.id << "\">\n";
    for (const RelationMember& m : r.members) {
      out << "    <member type=\"" << kind_name(m.kind) << "\" role=\"" << escape(m.role) << "\" ref=\"" << m.ref
          << "\"/>\n";
    }
    write_tags(out, r.attributes, "regulatory_element");
    out << "  </relation>\n";
  }
  for (const Lanelet& l : map.lanelets) {
    out << "  <relation id=\"" << l.id << "\">\n";
    write_way_member(out, map, l.left, "left");
    write_way_member(out, map, l.right, "right");
    if (l.centerline) write_way_member(out, map, *l.centerline, "centerline");
    write_regelem_members(out, map, l.regulatory_elements);
    write_tags(out, l.attributes, "lanelet");
    out << "  </relation>\n";
  }
  for (const Area& a : map.areas) {
    out << "  <relation id=\"" << a.id << "\">\n";
    for (const std::size_t w : a.outer) write_way_member(out, map, w, "outer");
    for (const std::size_t w : a.inner) write_way_member(out, map, w, "inner");
    write_regelem_members(out, map, a.regulatory_elements);
    write_tags(out, a.attributes, "multipolygon");
    out << "  </relation>\n";
  }
  out << "</osm>\n";
  if (!out) throw IoError("write_osm: the output stream failed");
}

}  // namespace cooptraj::worldmodel
