#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server map eval --map MAPDIR --sim SIMDIR [--agent ID] [--json OUT]`:
/// a map build (`map build`: pointcloud_map.pcd, trajectory.csv, report.json)
/// against the cooptraj-sim drive it was built from (manifest.yaml,
/// truth_agents.csv, truth_vehicles.csv, clutter.csv, ground_profile.csv):
/// the errors of the fused, GNSS-only and odometry-only trajectories, the
/// map's distance to the static world and its dynamic remnants
/// (metrics::evaluate_map_build). Prints a summary to stdout and writes the
/// JSON to OUT (default MAPDIR/eval.json) atomically. --agent defaults to
/// report.json's "agent". A missing or malformed input is one error naming
/// its resolved path (and line).
/// Adds `eval` to the `map` group `map`.
app::SubcommandAction add_map_eval_command(CLI::App& map);
}  // namespace cooptraj::fusion
