#pragma once
/// @file osm.hpp
/// Lanelet2 OSM (XML) reading and writing, from / to memory. Opening files is
/// the caller's business (fusion_server/app/cmd_frenet.cpp).
///
/// Coordinates. A node carries lat/lon (and optionally an `ele` tag), or, in
/// Autoware's variant, `local_x`/`local_y` tags (metres, east/north inside
/// the 100 km MGRS grid square named by its `mgrs_code` tag, i.e. UTM minus
/// the square's south-west corner) beside lat/lon. Projection to the map frame:
///  - lat/lon: `geodesy::MapFrame::to_map` with the configured frame, or with
///    the map's own frame = UTM (standard zone) with the UTM of the first node
///    of the file (altitude 0) subtracted, when none is configured;
///  - local_x/local_y + mgrs_code: UTM = grid square corner (GeographicLib
///    MGRS) + local; then map = UTM - frame offset when the frame is UTM in the
///    same zone (exact), else via geodetic coordinates. Without a configured
///    frame the map's own frame is UTM of the square's zone with the square's
///    corner subtracted, so map x/y equal local_x/local_y;
///  - local_x/local_y without mgrs_code and without a frame: map = local, no
///    frame (lat/lon inputs cannot be related to such a map).
///
/// Errors. Strict loading (default) throws MapError at the first problem:
/// "<source>:<line>: <element> <id>: <what>". Lenient loading lists every
/// problem, skips the broken element and everything that depends on it (a way
/// with a missing node is dropped; a lanelet with a dropped or missing bound is
/// dropped) and loads the rest. An unreadable XML document throws in both modes.

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::worldmodel {

/// Which node coordinates the loader uses.
enum class OsmCoordinates {
  kAuto,     ///< local_x/local_y when the first node has them and (no frame is configured or it has mgrs_code), else lat/lon
  kLatLon,   ///< lat/lon attributes (and the ele tag)
  kLocalXY,  ///< local_x/local_y tags (and the ele tag)
};

/// Options of load_osm.
struct OsmLoadOptions {
  bool lenient = false;  ///< false: throw MapError at the first problem; true: list problems, load the rest
  OsmCoordinates coordinates = OsmCoordinates::kAuto;
  /// Map frame to project into; nullopt = the map's own frame (see file comment).
  std::optional<geodesy::MapFrameConfig> frame;
  std::string source_name = "<osm>";  ///< used in messages (e.g. the file name)
};

/// One problem found while loading.
struct MapProblem {
  std::size_t line = 0;  ///< 1-based line in the source (0 = unknown)
  std::string element;   ///< "node", "way", "relation" or "osm"
  Id id = kInvalidId;
  std::string message;
  /// "<source>:<line>: <element> <id>: <message>"
  [[nodiscard]] std::string to_string(std::string_view source_name) const;
};

/// What load_osm found.
struct OsmLoadResult {
  LaneletMap map;
  std::vector<MapProblem> problems;  ///< empty in strict mode (it throws instead)
  std::size_t nodes_in_file = 0;
  std::size_t ways_in_file = 0;
  std::size_t relations_in_file = 0;
  std::size_t lanelets_in_file = 0;  ///< relations tagged type=lanelet
  OsmCoordinates coordinates_used = OsmCoordinates::kLatLon;
};

/// Parses a Lanelet2 OSM document.
/// @throws MapError for unreadable XML, and (strict) for the first problem.
/// @throws cooptraj::ConfigError for an invalid configured frame.
[[nodiscard]] OsmLoadResult load_osm(std::string_view xml_text, const OsmLoadOptions& options = {});
/// Reads the stream to its end and parses it (see the string overload).
[[nodiscard]] OsmLoadResult load_osm(std::istream& in, const OsmLoadOptions& options = {});

/// Options of write_osm.
struct OsmWriteOptions {
  bool write_local_xy = false;  ///< also write local_x/local_y tags (the map coordinates)
  int lat_lon_decimals = 11;    ///< 1e-11 deg ~ 1 micrometre
};

/// Writes `map` as Lanelet2 OSM; map coordinates are turned into lat/lon and
/// `ele` with `frame`. Ids are written as they are; bounds in way order.
/// @throws cooptraj::Error when a point cannot be projected.
void write_osm(const LaneletMap& map, std::ostream& out, const geodesy::MapFrame& frame,
               const OsmWriteOptions& options = {});

}  // namespace cooptraj::worldmodel
