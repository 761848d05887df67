#pragma once
/// @file opendrive.hpp
/// ASAM OpenDRIVE (.xodr) road networks: the parsed document, its analytic
/// geometry, and the Lanelet2 map built from it. From / to memory only; the
/// caller opens files (worldmodel/map_file.hpp does it for the applications).
///
/// Coordinates. OpenDRIVE's inertial frame: x east, y north, z up [m]. A road
/// has a reference line (planView: line, arc, spiral, poly3, paramPoly3)
/// parameterised by s [m]; t [m] is lateral, positive LEFT of the reference
/// line; the surface point of (s, t) is reference(s) + t * cos(sup) * left
/// normal, z = elevation(s) + t * sin(sup), where sup is the superelevation
/// (roll) at s. The centre lane (id 0) lies at t = laneOffset(s); lane k > 0
/// is left, k < 0 right; the outer border of a lane is the inner one plus
/// (left) or minus (right) its width polynomial, or, for a lane described by
/// `<border>` records only, that polynomial's t from the reference line.
///
/// Lanelets. One lanelet per lane (width > 0 somewhere) per lane section.
/// Each lane border of a section is one line string shared by the two lanes it
/// separates; it is sampled so the chord error against the analytic curve is
/// at most LaneletBuildOptions::chord_tolerance_m. Lanes drive along s on the
/// right (id < 0) and against s on the left in right-hand traffic (the road's
/// `rule`, a lane's `direction`), which sets the bound order and the
/// `*_inverted` flags; a border only lanes against s use is written against s,
/// so that in Lanelet2 OSM (a lanelet runs along its left way) every
/// direction reads back. Where two
/// lanes are linked (lane links between sections and roads, junction
/// connections and their laneLinks) and their ends meet within
/// link_tolerance_m, the ends share one point, so the world model sees them as
/// successors exactly as Lanelet2 does (same point ids). Tags on each lanelet:
/// type=lanelet, subtype (from the lane type, see lanelet_subtype), location
/// (urban for road type town*, else nonurban), one_way, speed_limit when the
/// road gives one, and where it came from: opendrive:road, opendrive:junction
/// (-1 outside junctions), opendrive:section (index), opendrive:section_s,
/// opendrive:lane, opendrive:lane_type. Border line strings carry
/// opendrive:road, opendrive:section, opendrive:border (the lane id whose
/// outer border it is, 0 = centre lane) and type/subtype from the road mark.
/// Ids are stable for a given file: lanelets 1..N in file order (road,
/// section, left lanes outward, then right lanes outward), then line strings,
/// then points.
///
/// Errors. Unreadable XML, no <OpenDRIVE> root, a road without planView
/// geometry, a non-finite number in geometry, or a road or geometry record
/// longer than 1,000 km throw MapError naming the source, line, road and
/// element. Everything else that cannot be used (an unreadable width, lane ids
/// with gaps, a link to a missing road or lane, lane ends too far apart to
/// join, an element this reader does not model) is counted in the reports and
/// skipped; an unknown lane type keeps its name as the subtype (not road).

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/common/status.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::worldmodel::opendrive {

/// A cubic a + b ds + c ds^2 + d ds^3 starting at s (ds = s_query - s).
struct Cubic {
  double s = 0;  ///< start [m] (absolute along the road for road-level records; lane section relative + sOffset for lane records, made absolute by the parser)
  double a = 0, b = 0, c = 0, d = 0;
  [[nodiscard]] double value(double s_query) const noexcept {
    const double ds = s_query - s;
    return a + ds * (b + ds * (c + ds * d));
  }
};
/// Value of a piecewise cubic (records sorted by s, the last one starting at or
/// before s_query applies; before the first, the first one); 0 when empty.
[[nodiscard]] double piecewise_value(const std::vector<Cubic>& records, double s_query) noexcept;

/// One planView geometry record.
struct Geometry {
  enum class Kind { kLine, kArc, kSpiral, kPoly3, kParamPoly3 };
  Kind kind = Kind::kLine;
  double s = 0;       ///< start along the road [m]
  double x = 0, y = 0;  ///< start [m]
  double hdg = 0;     ///< start heading [rad]
  double length = 0;  ///< [m]
  double curvature = 0;  ///< arc [1/m]
  double curv_start = 0, curv_end = 0;  ///< spiral [1/m]
  double a = 0, b = 0, c = 0, d = 0;    ///< poly3: v(u) in the local frame
  double au = 0, bu = 0, cu = 0, du = 0;  ///< paramPoly3 u(p)
  double av = 0, bv = 0, cv = 0, dv = 0;  ///< paramPoly3 v(p)
  bool normalized = true;  ///< paramPoly3 pRange: true = p in [0, 1], false = arcLength (p in [0, length])
};

/// A point of a reference line.
struct ReferencePoint {
  double x = 0, y = 0;  ///< [m]
  double heading = 0;   ///< [rad], counter-clockwise from +x
};

/// A road mark record of a lane (its outer border).
struct RoadMark {
  double s = 0;  ///< absolute start along the road [m]
  std::string type = "none";  ///< solid, broken, solid solid, solid broken, broken solid, broken broken, botts dots, grass, curb, edge, none
  std::string color = "standard";
  std::string lane_change;  ///< increase, decrease, both, none; empty = not given
};

/// A lane of a lane section.
struct Lane {
  int id = 0;
  std::string type = "driving";  ///< as written (case kept)
  std::vector<Cubic> width;   ///< absolute s; empty for the centre lane
  std::vector<Cubic> border;  ///< absolute s; used only when width is empty
  std::vector<RoadMark> marks;
  std::optional<int> predecessor, successor;  ///< lane ids in the neighbouring section / road
  bool both_directions = false;  ///< type bidirectional or direction="both"
  bool reversed = false;         ///< direction="reversed"
  std::optional<double> speed_mps;  ///< <speed max> of the lane
};

/// A lane section: lanes sorted by id, left (1, 2, ...), centre, right (-1, -2, ...).
struct LaneSection {
  double s = 0;      ///< start [m]
  double s_end = 0;  ///< next section's start or the road's length [m]
  std::vector<Lane> left;   ///< ids 1, 2, ... (inner to outer)
  std::vector<Lane> right;  ///< ids -1, -2, ... (inner to outer)
  Lane center;
  /// The lane with this id, or nullptr.
  [[nodiscard]] const Lane* lane(int id) const noexcept;
};

/// Where a road's start or end connects.
struct RoadLink {
  enum class Element { kNone, kRoad, kJunction };
  enum class Contact { kNone, kStart, kEnd };
  Element element = Element::kNone;
  std::string id;
  Contact contact = Contact::kNone;  ///< of the linked road (roads only)
};

/// A road type record (<type s type> with an optional <speed max unit>).
struct RoadType {
  double s = 0;
  std::string type;  ///< e.g. town, rural, motorway
  std::optional<double> speed_mps;
};

/// One road.
struct Road {
  std::string id;
  std::string name;
  double length = 0;
  std::string junction = "-1";  ///< id of the junction it belongs to; "-1" = none
  bool left_hand_traffic = false;  ///< rule="LHT"
  RoadLink predecessor, successor;
  std::vector<Geometry> plan_view;   ///< sorted by s
  std::vector<Cubic> elevation;      ///< sorted by s
  std::vector<Cubic> superelevation; ///< sorted by s [rad]
  std::vector<Cubic> lane_offset;    ///< sorted by s
  std::vector<LaneSection> sections; ///< sorted by s
  std::vector<RoadType> types;
  std::size_t line = 0;  ///< line of <road> in the source

  [[nodiscard]] bool in_junction() const noexcept { return junction != "-1"; }
};

/// A junction connection with its lane links (from: incoming road lane, to: connecting road lane).
struct Connection {
  std::string id;
  std::string incoming_road;
  std::string connecting_road;
  RoadLink::Contact contact = RoadLink::Contact::kStart;  ///< contact point on the connecting road
  std::vector<std::pair<int, int>> lane_links;
};

/// A junction.
struct Junction {
  std::string id;
  std::string name;
  std::vector<Connection> connections;
};

/// The <header>.
struct Header {
  int rev_major = 1, rev_minor = 0;
  std::string name;
  std::string geo_reference;  ///< PROJ string as written; empty when absent
  double offset_x = 0, offset_y = 0, offset_z = 0, offset_hdg = 0;  ///< <offset>: projected = rotate(hdg) * inertial + (x, y, z)
};

/// A parsed OpenDRIVE document.
struct Document {
  Header header;
  std::vector<Road> roads;
  std::vector<Junction> junctions;
  /// Index of the road / junction with that id, or nullopt.
  [[nodiscard]] std::optional<std::size_t> road_index(std::string_view id) const;
  [[nodiscard]] std::optional<std::size_t> junction_index(std::string_view id) const;
  /// Rebuilds the id tables (the parser does it).
  void rebuild_index();

 private:
  std::unordered_map<std::string, std::size_t> road_by_id_;
  std::unordered_map<std::string, std::size_t> junction_by_id_;
};

/// What the parser counted and skipped.
struct ParseReport {
  /// Elements this reader does not model, by name (objects, signals, lateral
  /// shape, lane height, ...), with how often they occur.
  std::map<std::string, std::size_t> ignored;
  /// Problems that were skipped (first max_listed kept), and how many there were.
  std::vector<std::string> warnings;
  std::size_t warning_count = 0;
  /// One line: "N roads, M junctions; ignored: objects x12, signals x3; 2 warnings".
  [[nodiscard]] std::string summary() const;
};

/// Options of parse.
struct ParseOptions {
  std::string source_name = "<xodr>";  ///< used in messages
  std::size_t max_listed = 50;        ///< warnings kept in ParseReport::warnings
};

/// Parses an OpenDRIVE document.
/// @throws MapError for unreadable XML, a missing root, a road without
///   geometry or non-finite geometry (see the file comment).
[[nodiscard]] Document parse(std::string_view xml_text, const ParseOptions& options, ParseReport& report);

/// Reference line point of a road at s (clamped to [0, length]).
[[nodiscard]] ReferencePoint reference_point(const Road& road, double s);
/// t of the outer border of lane `lane_id` of section `section` at s (0 = the
/// centre lane, i.e. the lane offset) [m].
/// @throws std::out_of_range for a section index or lane id the road lacks.
[[nodiscard]] double border_t(const Road& road, std::size_t section, int lane_id, double s);
/// Inertial point of (s, t) on the road surface (see the file comment) [m].
[[nodiscard]] Eigen::Vector3d surface_point(const Road& road, double s, double t);

/// Lanelet2 subtype of an OpenDRIVE lane type: road (driving, entry, onRamp,
/// connectingRamp, slipLane, bidirectional, mwyEntry, HOV, taxi; highway on motorways), exit (exit, mwyExit,
/// offRamp), bus_lane, bicycle_lane (biking), walkway (sidewalk, walking),
/// crosswalk; any other type (shoulder, border, parking, median, stop,
/// restricted, curb, none, rail, tram, ...) is kept lower-cased, which the
/// world model does not count as road.
[[nodiscard]] std::string lanelet_subtype(std::string_view lane_type, std::string_view road_type);

/// Options of build_lanelets.
struct LaneletBuildOptions {
  double chord_tolerance_m = 0.02;  ///< max distance of the analytic border from its line string [m]
  double link_tolerance_m = 0.10;   ///< linked lane ends further apart than this stay unconnected [m]
  double min_lane_width_m = 0.01;   ///< a lane never wider than this gets no lanelet [m]
};

/// What build_lanelets made and could not make.
struct BuildReport {
  std::size_t lanelets = 0;
  std::size_t lanes_too_narrow = 0;  ///< lanes never wider than min_lane_width_m
  std::size_t lanes_unusable = 0;    ///< lanes whose borders are not finite or far off (broken polynomials)
  std::size_t links = 0;             ///< lane links declared (sections, roads, junction laneLinks)
  std::size_t links_joined = 0;      ///< of those, lane ends now sharing their points
  std::size_t links_missing_target = 0;  ///< to a road, junction or lane the file lacks
  std::size_t links_apart = 0;       ///< ends further apart than link_tolerance_m (lane openings, bad maps)
  double max_join_gap_m = 0;         ///< largest distance between two joined ends [m]
  std::size_t mixed_road_marks = 0;  ///< borders whose road mark changes inside a section (the longest is used)
  std::vector<std::string> warnings; ///< the first problems, named
  /// One line: "1,234 lanelets; links 456/460 joined (...)".
  [[nodiscard]] std::string summary() const;
};

/// Builds the Lanelet2 map of a document in the inertial frame (map x/y/z =
/// OpenDRIVE x/y/z; no geographic frame set).
[[nodiscard]] LaneletMap build_lanelets(const Document& document, const LaneletBuildOptions& options,
                                        BuildReport& report);

/// The header's geoReference as a projection (PROJ): inertial coordinates ->
/// header offset -> projected coordinates -> geodetic. Vertical datum parts
/// (`+geoidgrids`, `+vunits`) are dropped: heights stay the file's z. Not
/// safe to share between threads (one PROJ context per object).
class GeoReference {
 public:
  /// @throws cooptraj::ConfigError naming the string when the header has no
  ///   geoReference or PROJ cannot read it.
  explicit GeoReference(const Header& header);
  ~GeoReference();
  GeoReference(GeoReference&&) noexcept;
  GeoReference& operator=(GeoReference&&) noexcept;
  GeoReference(const GeoReference&) = delete;
  GeoReference& operator=(const GeoReference&) = delete;

  /// Geodetic position of an inertial point, or kInvalidArgument when the
  /// projection cannot invert it.
  [[nodiscard]] Result<geodesy::GeoPoint> to_geo(const Eigen::Vector3d& inertial) const;
  /// The definition handed to PROJ.
  [[nodiscard]] const std::string& definition() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// How the OpenDRIVE plane is placed in the configured map frame.
enum class Placement {
  kAuto,          ///< geoReference when the file has one that PROJ reads, else kOrigin
  kGeoReference,  ///< inertial -> (header offset) -> geoReference projection -> lat/lon -> map frame
  kOrigin,        ///< the inertial plane is the map frame's plane: map x/y/z = inertial x/y/z
};

/// Options of load_opendrive.
struct LoadOptions {
  /// Map frame to place the map in; nullopt = map coordinates are the
  /// inertial ones, and LaneletMap::frame stays empty.
  std::optional<geodesy::MapFrameConfig> frame;
  /// Without `frame`: place the map in a local east-north-up frame at the
  /// geodetic position of inertial (0, 0, 0) through the geoReference (so it
  /// has lat/lon); ConfigError when the file has no usable geoReference.
  bool enu_at_geo_reference = false;
  Placement placement = Placement::kAuto;
  LaneletBuildOptions lanelets;
  bool reference_lines = false;  ///< also sample the roads' reference lines (LoadResult::reference_lines)
  std::string source_name = "<xodr>";
};

/// Road coordinates of a point: s along the road's reference line as the file
/// defines it, t the horizontal distance from it, positive left [m].
struct RoadCoordinates {
  double s_m = 0;
  double t_m = 0;
};

/// The roads' reference lines in map coordinates, sampled every 0.25 m and at
/// every geometry record with their directions; a point's foot is found by
/// Newton on the curve between two vertices (the chord bent by their turn),
/// so s and t stay within 0.1 mm of the file's (test_opendrive measures it).
class ReferenceLines {
 public:
  /// One road's line: map x/y, the road's s and the line's direction (map yaw [rad]) at each vertex.
  struct Line {
    std::vector<Eigen::Vector2d> points;
    std::vector<double> s;
    std::vector<double> heading;
  };
  ReferenceLines() = default;
  explicit ReferenceLines(std::vector<Line> lines) : lines_(std::move(lines)) {}
  /// Inertial samples of every road of a document, in document order (map = inertial).
  [[nodiscard]] static std::vector<Line> sample(const Document& document);
  /// s/t of a map point relative to road `road_index` (document order): the
  /// closest segment (the ends extended); nullopt for an index out of range.
  [[nodiscard]] std::optional<RoadCoordinates> locate(std::size_t road_index, double x_m, double y_m) const;

 private:
  std::vector<Line> lines_;
};

/// What load_opendrive made.
struct LoadResult {
  LaneletMap map;
  Document document;
  ParseReport parse;
  BuildReport build;
  Placement placement_used = Placement::kOrigin;
  /// "geoReference '+proj=...'" / "inertial = map frame" / "inertial (no frame)".
  std::string placement_note;
  /// The reference lines in map coordinates, when LoadOptions::reference_lines.
  std::optional<ReferenceLines> reference_lines;
  /// The parse and build summaries and the placement, one line.
  [[nodiscard]] std::string summary() const;
};

/// Parses, builds the lanelets and places them in the frame.
/// @throws MapError as parse; ConfigError for an invalid frame, for
///   kGeoReference without a geoReference PROJ accepts, or for map points the
///   frame cannot hold (named).
[[nodiscard]] LoadResult load_opendrive(std::string_view xml_text, const LoadOptions& options = {});

}  // namespace cooptraj::worldmodel::opendrive
