#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// The `frenet` subcommand: lane queries for a CSV of points on a Lanelet2 map.
///   fusion_server frenet --map MAP.osm --points IN.csv --out OUT.csv [--latlon]
///       [--origin-lat DEG --origin-lon DEG [--origin-alt M] [--frame utm|local_enu] [--utm-zone N]]
///       [--coordinates auto|latlon|local] [--margin M] [--lenient]
/// IN.csv has a header naming columns x,y (map frame [m]) or, with --latlon, lat,lon [deg];
/// an optional `heading` column gives the yaw [rad] (map frame; with --latlon: ENU at the
/// point), `heading_deg` the same in degrees. OUT.csv repeats each input row and adds
/// lanelet_id,lane_id,total_lanes,s,d,on_road (s, d [m]; d positive right; empty s, d and
/// zero ids off the road; on_road 1/0). Rows that cannot be read are reported with their line and skipped.
/// The map frame is the --origin one when given, else the map's own (osm.hpp).
app::SubcommandAction add_frenet_command(CLI::App& parent);
}  // namespace cooptraj::fusion
