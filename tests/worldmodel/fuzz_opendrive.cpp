// libFuzzer harness: arbitrary bytes as an OpenDRIVE document through the
// parser, the lanelet builder and the world model, with a lane query at the
// first map point. A MapError is the documented answer to a broken file;
// anything else escaping, a crash or a sanitizer report is a bug.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cooptraj/worldmodel/opendrive.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace odr = cooptraj::worldmodel::opendrive;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    odr::ParseReport parse_report;
    const odr::Document document = odr::parse(text, {}, parse_report);
    odr::LaneletBuildOptions options;
    options.chord_tolerance_m = 0.05;  // fewer points per input: more inputs per second
    odr::BuildReport build_report;
    cooptraj::worldmodel::LaneletMap map = odr::build_lanelets(document, options, build_report);
    (void)build_report.summary();
    (void)parse_report.summary();
    if (map.points.empty()) return 0;
    const double x = map.points.front().x_m;
    const double y = map.points.front().y_m;
    // The world model indexes its whole extent: a mutated width polynomial that
    // throws borders thousands of kilometres out makes that slow (not wrong), so
    // only maps of a plausible size go on to it.
    double extent = 0;
    for (const auto& p : map.points) extent = std::max({extent, std::abs(p.x_m - x), std::abs(p.y_m - y)});
    if (extent > 20'000 || map.points.size() > 200'000) return 0;
    const cooptraj::worldmodel::WorldModel model(std::move(map));
    (void)model.query(x + 0.5, y - 0.5, 0.3);
  } catch (const cooptraj::worldmodel::MapError&) {
  }
  return 0;
}
