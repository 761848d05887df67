#pragma once
/// @file map_file.hpp
/// Opens a map file for the applications: Lanelet2 OSM (.osm and anything
/// else) or OpenDRIVE (.xodr), chosen by the extension. The file adapter of
/// the world model (target cooptraj::map_file); the parsers themselves stay
/// in memory (osm.hpp, opendrive.hpp).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"
#include "cooptraj/worldmodel/osm.hpp"

namespace cooptraj::worldmodel {

/// The format of a map file.
enum class MapFormat { kLanelet2Osm, kOpenDrive };

/// kOpenDrive for a `.xodr` extension (any case), else kLanelet2Osm.
[[nodiscard]] MapFormat map_format_of(const std::filesystem::path& path);

/// How to read a map file.
struct MapFileOptions {
  bool lenient = false;                                   ///< OSM: load what is valid, listing problems
  OsmCoordinates coordinates = OsmCoordinates::kAuto;     ///< OSM node coordinates
  std::optional<geodesy::MapFrameConfig> frame;           ///< map frame; nullopt = the map's own
  opendrive::Placement placement = opendrive::Placement::kAuto;  ///< OpenDRIVE: see opendrive::LoadOptions
  bool enu_at_geo_reference = false;  ///< OpenDRIVE without `frame`: see opendrive::LoadOptions
  opendrive::LaneletBuildOptions lanelets;                ///< OpenDRIVE: sampling and link tolerances
  bool reference_lines = false;  ///< OpenDRIVE: also keep the roads' reference lines (road s/t)
};

/// A loaded map file.
struct MapFile {
  LaneletMap map;
  MapFormat format = MapFormat::kLanelet2Osm;
  /// Problems worth a warning line each, already prefixed with the file name.
  std::vector<std::string> warnings;
  /// One line for the log: what was loaded (and, for OpenDRIVE, what was skipped).
  std::string summary;
  /// The OpenDRIVE document (reference lines, for road s/t), when the file is one.
  std::optional<opendrive::Document> opendrive;
  /// Its reference lines in map coordinates, with MapFileOptions::reference_lines.
  std::optional<opendrive::ReferenceLines> reference_lines;
};

/// Reads and parses a map file.
/// @throws cooptraj::IoError naming the path when it cannot be read;
///   MapError / ConfigError as load_osm and opendrive::load_opendrive.
[[nodiscard]] MapFile load_map_file(const std::filesystem::path& path, const MapFileOptions& options = {});

}  // namespace cooptraj::worldmodel
