// load_map_file: the one place the applications open map files.

#include "cooptraj/worldmodel/map_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cooptraj/common/error.hpp"

namespace cooptraj::worldmodel {

MapFormat map_format_of(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".xodr" ? MapFormat::kOpenDrive : MapFormat::kLanelet2Osm;
}

namespace {

/// A map without one lanelet matches no track to a road: refused, not loaded silently.
void require_lanelets(const MapFile& file, const std::string& name) {
  if (!file.map.lanelets.empty()) return;
  throw MapError("map " + name + " holds no lanelets (" + file.summary + "): nothing to place tracks on");
}

}  // namespace

MapFile load_map_file(const std::filesystem::path& path, const MapFileOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError("map '" + path.string() + "' is a folder, not a map file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open map '" + path.string() + "'");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError("cannot read map '" + path.string() + "'");
  const std::string name = path.string();

  MapFile out;
  out.format = map_format_of(path);
  if (out.format == MapFormat::kOpenDrive) {
    opendrive::LoadOptions o;
    o.frame = options.frame;
    o.placement = options.placement;
    o.enu_at_geo_reference = options.enu_at_geo_reference;
    o.lanelets = options.lanelets;
    o.reference_lines = options.reference_lines;
    o.source_name = name;
    opendrive::LoadResult loaded = opendrive::load_opendrive(text, o);
    for (const std::string& w : loaded.parse.warnings) out.warnings.push_back(w);
    for (const std::string& w : loaded.build.warnings) out.warnings.push_back(name + ": " + w);
    out.summary = "map " + name + ": OpenDRIVE, " + loaded.summary();
    out.map = std::move(loaded.map);
    out.opendrive = std::move(loaded.document);
    out.reference_lines = std::move(loaded.reference_lines);
    require_lanelets(out, name);
    return out;
  }
  OsmLoadOptions o;
  o.lenient = options.lenient;
  o.coordinates = options.coordinates;
  o.frame = options.frame;
  o.source_name = name;
  OsmLoadResult loaded = load_osm(std::string_view(text), o);
  for (const MapProblem& p : loaded.problems) out.warnings.push_back(p.to_string(name));
  std::ostringstream summary;
  summary << "map " << name << ": Lanelet2 OSM, " << loaded.map.lanelets.size() << " lanelets";
  if (!loaded.problems.empty()) summary << ", " << loaded.problems.size() << " problems skipped";
  out.summary = summary.str();
  out.map = std::move(loaded.map);
  require_lanelets(out, name);
  return out;
}

}  // namespace cooptraj::worldmodel
