#pragma once
/// @file cmd_postprocess.hpp
/// `fusion_server postprocess --in TRACKS.csv --out REFINED.csv [--map MAP.osm]
/// [--report REPORT.json] [--config postprocess.yaml]`: de-noising, outlier
/// rejection, ID-switch repair and gap reconstruction of an output table.

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/postprocess/postprocess.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {

/// The command's options (paths as given).
struct PostprocessOptions {
  std::filesystem::path in;      ///< input table (never modified)
  std::filesystem::path out;     ///< refined table (written atomically: temp file, then rename)
  std::filesystem::path map;     ///< Lanelet2 map; empty = use the input's Frenet columns
  std::filesystem::path report;  ///< JSON report; empty = none
  std::filesystem::path config;  ///< YAML with a `postprocess` section; empty = built-in defaults
  std::vector<std::string> overrides;  ///< "postprocess.filter.false_alarm_rate=0.01"
  /// Map frame the table was written in (the server's map_frame.origin), for
  /// --map; NaN = the map's own frame (UTM minus its first node).
  double origin_lat_deg = std::numeric_limits<double>::quiet_NaN();
  double origin_lon_deg = std::numeric_limits<double>::quiet_NaN();
  double origin_alt_m = 0.0;           ///< with --map: map frame origin altitude [m]
  geodesy::MapFrameConfig::Kind frame_kind = geodesy::MapFrameConfig::Kind::kUtm;  ///< with --map: utm | local_enu (the server's map_frame.kind)
};

/// Loads the config (defaults, or `path` section `postprocess`, then overrides).
/// Throws ConfigError naming file and key.
postprocess::PostprocessConfig load_postprocess_config(const std::filesystem::path& path,
                                                       const std::vector<std::string>& overrides);

/// Reads an output table, throwing cooptraj::Error naming the file when it
/// cannot be opened or a required column is missing; malformed rows are
/// skipped and counted in `report`.
std::vector<output::OutputRow> read_table_file(const std::filesystem::path& path, output::ReadReport& report);

/// Writes a table to `path` through a temporary file and a rename. Throws IoError.
void write_table_file(const std::filesystem::path& path, const std::vector<output::OutputRow>& rows,
                      const std::vector<std::string>& extra_columns);

/// Runs the command; returns the exit code. Throws cooptraj::Error on bad
/// files or config (the output is then not written).
int run_postprocess(const PostprocessOptions& options);

/// The `postprocess` subcommand.
app::SubcommandAction add_postprocess_command(CLI::App& parent);

}  // namespace cooptraj::fusion
