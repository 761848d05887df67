#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// The `export` subcommand: the output table as a car-following dataset.
///   fusion_server export --format ngsim|highd --in TABLE.csv --out DIR
///       [--map MAP.osm|MAP.xodr [--origin-lat DEG --origin-lon DEG [--origin-alt M] [--frame utm|local_enu]]]
///       [--units ft|m] [--lane-width M] [--max-gap M]
/// writes DIR/trajectories.csv (NGSIM's columns; feet by default) or
/// DIR/01_recordingMeta.csv, 01_tracksMeta.csv, 01_tracks.csv (highD's), with
/// each vehicle's preceding / following (and, for highD, left and right)
/// vehicles, headways and time to collision (cooptraj/export/trajectory_export.hpp).
/// With --map the lanes come from the world model (the map frame the table was
/// written in: --origin-* as for postprocess); without, from the table's lane
/// and Frenet columns. Files are written through temporary files; one summary
/// line goes to stderr.
app::SubcommandAction add_export_command(CLI::App& parent);
}  // namespace cooptraj::fusion
