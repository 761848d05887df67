// `fusion_server map convert`: OpenDRIVE (or Lanelet2) -> Lanelet2 OSM (see cmd_map.hpp).

#include "cmd_map.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "atomic_file.hpp"
#include "cmd_map_build.hpp"
#include "cmd_map_eval.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/osm.hpp"
#include "frame_options.hpp"

namespace cooptraj::fusion {

namespace {

namespace wm = cooptraj::worldmodel;

struct ConvertOptions {
  std::string in_path;
  std::string out_path;
  std::optional<double> origin_lat_deg;
  std::optional<double> origin_lon_deg;
  double origin_alt_m = 0;
  geodesy::MapFrameConfig::Kind frame_kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  double chord_tolerance_m = wm::opendrive::LaneletBuildOptions{}.chord_tolerance_m;
  double link_tolerance_m = wm::opendrive::LaneletBuildOptions{}.link_tolerance_m;
  bool local_xy = false;
};

int run_convert(const ConvertOptions& o) {
  if (!(o.chord_tolerance_m > 0) || !(o.link_tolerance_m >= 0)) {
    throw ConfigError("--chord-tolerance must be > 0 and --link-tolerance >= 0");
  }
  wm::MapFileOptions options;
  options.lanelets.chord_tolerance_m = o.chord_tolerance_m;
  options.lanelets.link_tolerance_m = o.link_tolerance_m;
  options.frame = origin_frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m, o.frame_kind);
  if (options.frame) {
    options.placement = wm::opendrive::Placement::kOrigin;
  } else {
    options.enu_at_geo_reference = true;
  }
  const wm::MapFile loaded = wm::load_map_file(o.in_path, options);
  for (const std::string& w : loaded.warnings) std::cerr << "warning: " << w << '\n';
  if (!loaded.map.frame) {
    throw ConfigError("map '" + o.in_path + "' has no geographic frame; give --origin-lat/--origin-lon");
  }

  const std::filesystem::path out_path(o.out_path);
  write_file_atomically(out_path, [&](std::ostream& out) {
    wm::OsmWriteOptions write;
    write.write_local_xy = o.local_xy;
    wm::write_osm(loaded.map, out, *loaded.map.frame, write);
  });
  std::cerr << "map convert: " << loaded.summary << " -> " << out_path.string() << '\n';
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_map_command(CLI::App& parent) {
  CLI::App* map = parent.add_subcommand(
      "map", "map tools: convert OpenDRIVE to Lanelet2 OSM, build a point-cloud map, evaluate a map build");
  map->require_subcommand(1);
  CLI::App* cmd = map->add_subcommand("convert", "write a map (OpenDRIVE .xodr or Lanelet2 .osm) as Lanelet2 OSM");
  auto o = std::make_shared<ConvertOptions>();
  cmd->add_option("--in", o->in_path, "input map: OpenDRIVE (.xodr) or Lanelet2 OSM")->required();
  cmd->add_option("--out", o->out_path, "output Lanelet2 OSM")->required();
  add_origin_options(*cmd, o->origin_lat_deg, o->origin_lon_deg, o->origin_alt_m,
                     {"latitude of the map's x/y origin [deg] (default: place by the file's geoReference)",
                      "longitude of the map's x/y origin [deg]",
                      "altitude of the origin [m] (default 0)"});
  app::add_enum_option(*cmd, "--frame", o->frame_kind, app::kMapFrameKindNames,
                       "plane at the origin: local_enu (default) or utm");
  cmd->add_option("--chord-tolerance", o->chord_tolerance_m,
                  "largest distance of a lane border from its lanelet bound [m] (default 0.02)")
      ->check(app::finite_above(0.0, 100.0));
  cmd->add_option("--link-tolerance", o->link_tolerance_m,
                  "linked lane ends further apart stay unconnected [m] (default 0.1)")
      ->check(app::finite_above(0.0, 100.0));
  cmd->add_flag("--local-xy", o->local_xy, "also write local_x/local_y tags (the map coordinates)");
  const app::SubcommandAction build = add_map_build_command(*map);
  const app::SubcommandAction eval = add_map_eval_command(*map);
  return [o, cmd, map, build, eval]() {
    if (cmd->parsed()) return run_convert(*o);
    return map->got_subcommand("build") ? build() : eval();
  };
}

}  // namespace cooptraj::fusion
