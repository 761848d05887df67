#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// The `map` subcommand group.
///   fusion_server map convert --in MAP.xodr --out MAP.osm
///       [--origin-lat DEG --origin-lon DEG [--origin-alt M] [--frame local_enu|utm]]
///       [--chord-tolerance M] [--link-tolerance M] [--local-xy]
/// writes the Lanelet2 OSM of a map (OpenDRIVE, or Lanelet2 OSM again) with
/// lat/lon on every node. Without --origin-* the file's geoReference places it
/// (PROJ); with them the file's x/y plane is put at that origin (its 0, 0),
/// as a local tangent plane (local_enu, default) or a UTM grid (utm). The
/// output is written to a temporary file and renamed, so a failed run leaves
/// no half map. One summary line goes to stderr, with the lanelets, links
/// joined and what was skipped.
///   fusion_server map eval --map MAPDIR --sim SIMDIR [--agent ID] [--json OUT]
/// scores a point-cloud map build against its simulated drive (cmd_map_eval.hpp).
app::SubcommandAction add_map_command(CLI::App& parent);
}  // namespace cooptraj::fusion
