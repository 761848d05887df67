// libFuzzer harness: arbitrary bytes as a Lanelet2 OSM document through the
// reader, strict and lenient (chosen by the input's size), with automatic and
// lat/lon coordinates. MapError is the documented answer to a broken map; on
// success every coordinate is finite and every index points into the map.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "cooptraj/worldmodel/osm.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_osm invariant broken: %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::worldmodel;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  OsmLoadOptions options;
  options.lenient = size % 3 != 0;
  options.coordinates = size % 3 == 2 ? OsmCoordinates::kLatLon : OsmCoordinates::kAuto;
  options.source_name = "fuzz.osm";
  try {
    const OsmLoadResult result = load_osm(text, options);
    const LaneletMap& map = result.map;
    if (!options.lenient && !result.problems.empty()) fail("strict loading listed problems instead of throwing");
    for (const MapPoint& p : map.points) {
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) fail("non-finite map point");
      const auto index = map.point_index(p.id);
      if (!index || map.points[*index].id != p.id) fail("point index disagrees with the points");
    }
    for (const LineString& l : map.line_strings) {
      for (const std::size_t i : l.points) {
        if (i >= map.points.size()) fail("line string point index out of range");
      }
    }
    for (const Lanelet& l : map.lanelets) {
      if (l.left >= map.line_strings.size() || l.right >= map.line_strings.size()) fail("lanelet bound out of range");
      if (!map.lanelet_index(l.id)) fail("lanelet missing from its index");
    }
    if (map.lanelets.size() > result.lanelets_in_file) fail("more lanelets than the file has");
    for (const MapProblem& problem : result.problems) (void)problem.to_string(options.source_name);
  } catch (const MapError&) {
  }
  return 0;
}
