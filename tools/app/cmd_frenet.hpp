#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// The `frenet` subcommand: lane queries for a CSV of points on a Lanelet2 or OpenDRIVE map.
///   fusion_server frenet --map MAP.osm|MAP.xodr --points IN.csv --out OUT.csv [--latlon]
///       [--origin-lat DEG --origin-lon DEG [--origin-alt M] [--frame utm|local_enu] [--utm-zone N]]
///       [--coordinates auto|latlon|local] [--margin M] [--lenient] [--road-st]
/// IN.csv has a header naming columns x,y (map frame [m]) or, with --latlon, lat,lon [deg];
/// an optional `heading` column gives the yaw [rad] (map frame; with --latlon: ENU at the
/// point), `heading_deg` the same in degrees. OUT.csv repeats each input row and adds
/// lanelet_id,lane_id,total_lanes,s,d,on_road (s, d [m]; d positive right; empty s, d and
/// zero ids off the road; on_road 1/0), and with --road-st (OpenDRIVE) road_id,road_s,road_t: the
/// road of the point's lanelet and s/t along its reference line as the .xodr defines them (t left
/// positive). Rows that cannot be read are reported with their line and skipped.
/// The map frame is the --origin one when given, else the map's own (osm.hpp; an .xodr's own x/y,
/// or with --latlon a local ENU frame placed by its geoReference).
app::SubcommandAction add_frenet_command(CLI::App& parent);
}  // namespace cooptraj::fusion
