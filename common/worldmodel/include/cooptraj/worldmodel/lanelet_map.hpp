#pragma once
/// @file lanelet_map.hpp
/// The in-memory Lanelet2 map: points, line strings, lanelets, multipolygon
/// areas and regulatory elements, all in the map frame (see geodesy::MapFrame).
/// Plain data; references between primitives are indices into the map's
/// vectors (never dangling: the loader and the builders check them). Ids are
/// the OSM ids of the file (Lanelet2's InvalId = 0 is never a valid id; JOSM
/// writes negative ids for unsaved primitives, which are kept as they are).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace cooptraj::worldmodel {

/// OSM / Lanelet2 id of a primitive.
using Id = std::int64_t;
/// Lanelet2's invalid id: "no lanelet".
inline constexpr Id kInvalidId = 0;

/// One OSM tag (`<tag k=.. v=..>`).
struct Attribute {
  std::string key;
  std::string value;
};
/// Tags of a primitive, in file order.
using AttributeList = std::vector<Attribute>;

/// The value of tag `key`, or nullptr.
[[nodiscard]] const std::string* find_attribute(const AttributeList& attributes, std::string_view key);
/// The value of tag `key`, or `fallback`.
[[nodiscard]] std::string attribute_or(const AttributeList& attributes, std::string_view key,
                                       std::string_view fallback);

/// A map point (OSM node).
struct MapPoint {
  Id id = kInvalidId;
  double x_m = 0;  ///< map frame x (east) [m]
  double y_m = 0;  ///< map frame y (north) [m]
  double z_m = 0;  ///< map frame z (up) [m]; from `ele` (0 when absent)
  AttributeList attributes;  ///< tags other than the coordinate tags
};

/// A line string (OSM way): an ordered list of points.
struct LineString {
  Id id = kInvalidId;
  std::vector<std::size_t> points;  ///< indices into LaneletMap::points, in way order
  AttributeList attributes;         ///< e.g. type=line_thin, subtype=dashed
};

/// One member of a regulatory element relation.
struct RelationMember {
  enum class Kind { kNode, kWay, kRelation };
  Kind kind = Kind::kWay;
  std::string role;  ///< e.g. refers, ref_line, yield, right_of_way
  Id ref = kInvalidId;
};

/// A regulatory element (relation type=regulatory_element), kept as parsed:
/// its members are checked to exist in the map.
struct RegulatoryElement {
  Id id = kInvalidId;
  std::vector<RelationMember> members;
  AttributeList attributes;  ///< e.g. subtype=traffic_light
};

/// A lanelet (relation type=lanelet). Bounds are stored as the way; the
/// `*_inverted` flags say whether the lanelet runs against the way's order, so
/// that both bounds (and the centerline) run in the driving direction, left
/// bound on the left. The loader sets the flags like Lanelet2 does when the
/// two ways of a lanelet point in opposite directions.
struct Lanelet {
  Id id = kInvalidId;
  std::size_t left = 0;               ///< index into LaneletMap::line_strings
  std::size_t right = 0;              ///< index into LaneletMap::line_strings
  std::optional<std::size_t> centerline;  ///< role=centerline, if the file has one
  bool left_inverted = false;
  bool right_inverted = false;
  bool centerline_inverted = false;
  std::vector<std::size_t> regulatory_elements;  ///< indices into LaneletMap::regulatory_elements
  AttributeList attributes;                      ///< e.g. subtype=road, one_way=yes
};

/// A multipolygon area (relation type=multipolygon): outer and inner ways.
struct Area {
  Id id = kInvalidId;
  std::vector<std::size_t> outer;  ///< indices into LaneletMap::line_strings
  std::vector<std::size_t> inner;  ///< indices into LaneletMap::line_strings
  std::vector<std::size_t> regulatory_elements;
  AttributeList attributes;  ///< e.g. subtype=parking
};

/// A Lanelet2 map in the map frame.
struct LaneletMap {
  std::vector<MapPoint> points;
  std::vector<LineString> line_strings;
  std::vector<Lanelet> lanelets;
  std::vector<Area> areas;
  std::vector<RegulatoryElement> regulatory_elements;
  /// The frame lat/lon were projected with (and that write_osm uses by
  /// default); empty when the map was read from local_x/local_y without a
  /// grid square and without a configured frame.
  std::optional<geodesy::MapFrame> frame;

  /// Index of the point / line string / lanelet with that id, or nullopt.
  [[nodiscard]] std::optional<std::size_t> point_index(Id id) const;
  [[nodiscard]] std::optional<std::size_t> line_string_index(Id id) const;
  [[nodiscard]] std::optional<std::size_t> lanelet_index(Id id) const;
  /// Rebuilds the id -> index tables; call after editing the vectors by hand
  /// (the loader and the builders do it).
  void rebuild_index();

 private:
  std::unordered_map<Id, std::size_t> point_by_id_;
  std::unordered_map<Id, std::size_t> line_string_by_id_;
  std::unordered_map<Id, std::size_t> lanelet_by_id_;
};

/// A malformed map in strict loading: the message names source, line, element and id.
class MapError : public Error {
 public:
  explicit MapError(const std::string& what) : Error(what) {}
};

}  // namespace cooptraj::worldmodel
