// `fusion_server export`: NGSIM / highD files from the output table (see cmd_export.hpp).

#include "cmd_export.hpp"

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "atomic_file.hpp"
#include "cmd_postprocess.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/export/trajectory_export.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "frame_options.hpp"

namespace cooptraj::fusion {

namespace {

struct ExportOptions {
  std::string format;
  std::filesystem::path in;
  std::filesystem::path out;
  std::filesystem::path map;
  std::optional<double> origin_lat_deg;
  std::optional<double> origin_lon_deg;
  double origin_alt_m = 0;
  geodesy::MapFrameConfig::Kind frame_kind = geodesy::MapFrameConfig::Kind::kUtm;
  std::string units = "ft";
  trajexport::ExportConfig config;
};

int run_export(const ExportOptions& o) {
  if (o.format != "ngsim" && o.format != "highd") {
    throw ConfigError("--format must be ngsim or highd, not '" + o.format + "'");
  }
  if (o.units != "ft" && o.units != "m") throw ConfigError("--units must be ft or m, not '" + o.units + "'");
  if (!(o.config.max_gap_m > 0) || !(o.config.lane_width_m > 0)) {
    throw ConfigError("--max-gap and --lane-width must be > 0");
  }
  trajexport::ExportConfig config = o.config;
  config.ngsim_units = o.units == "m" ? trajexport::ExportConfig::Units::kMetres : trajexport::ExportConfig::Units::kFeet;

  output::ReadReport read;
  const std::vector<output::OutputRow> rows = read_table_file(o.in, read);
  for (const std::string& p : read.problems) std::cerr << "warning: " << p << '\n';

  std::optional<worldmodel::WorldModel> model;
  if (!o.map.empty()) {
    worldmodel::MapFileOptions map_options;
    map_options.frame = origin_frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m, o.frame_kind);
    worldmodel::MapFile loaded = worldmodel::load_map_file(o.map, map_options);
    for (const std::string& w : loaded.warnings) std::cerr << "warning: " << w << '\n';
    model.emplace(std::move(loaded.map));
  }
  const std::vector<trajexport::LanePosition> positions =
      model ? trajexport::lane_positions_from_map(rows, *model) : trajexport::lane_positions_from_table(rows, config);
  const trajexport::Frames frames = trajexport::number_frames(rows);
  const std::vector<trajexport::Relations> relations = trajexport::car_following(rows, positions, frames, config);

  app::make_output_folder(o.out, "--out");
  trajexport::ExportSummary summary;
  if (o.format == "ngsim") {
    write_file_atomically(o.out / "trajectories.csv", [&](std::ostream& out) {
      summary = trajexport::write_ngsim(out, rows, positions, relations, frames, config);
    });
  } else {
    // Lane markings where the vehicles are: at the first vehicle row on the lanes.
    std::vector<double> markings;
    for (std::size_t i = 0; i < rows.size() && markings.empty(); ++i) {
      if (!positions[i].valid) continue;
      if (model) {
        markings = trajexport::lane_markings_at(*model, rows[i].pos_x_sv_m, rows[i].pos_y_sv_m,
                                                positions[i].lane_heading_rad);
      } else if (rows[i].total_lanes) {
        for (int k = 0; k <= *rows[i].total_lanes; ++k) markings.push_back(k * config.lane_width_m);
      }
    }
    std::ostringstream recording, tracks_meta;
    char prefix[8];
    std::snprintf(prefix, sizeof prefix, "%02d_", config.recording_id % 100);
    write_file_atomically(o.out / (std::string(prefix) + "tracks.csv"), [&](std::ostream& tracks) {
      summary = trajexport::write_highd(recording, tracks_meta, tracks, rows, positions, relations, frames, markings,
                                        config);
    });
    write_file_atomically(o.out / (std::string(prefix) + "tracksMeta.csv"),
                          [&](std::ostream& out) { out << tracks_meta.str(); });
    write_file_atomically(o.out / (std::string(prefix) + "recordingMeta.csv"),
                          [&](std::ostream& out) { out << recording.str(); });
  }
  std::cerr << "export " << o.format << ": " << o.in.string() << " -> " << o.out.string() << ": " << summary.rows
            << " rows of " << summary.vehicles << " vehicles (" << summary.with_preceding
            << " with a preceding vehicle); left out: " << summary.off_lanes << " rows off the lanes, "
            << summary.not_vehicles << " pedestrian / cyclist rows, " << read.skipped << " unreadable rows; lanes from "
            << (model ? "the map" : "the table's lane and Frenet columns") << '\n';
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_export_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("export", "the output table as NGSIM or highD files, with car-following pairs");
  auto o = std::make_shared<ExportOptions>();
  cmd->add_option("--format", o->format, "ngsim or highd")->required();
  cmd->add_option("--in", o->in, "output table (CSV or JSON lines, the paper's columns)")->required();
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--map", o->map, "map the table was written on (.osm or .xodr): lanes from the world model");
  add_origin_options(*cmd, o->origin_lat_deg, o->origin_lon_deg, o->origin_alt_m,
                     {"with --map: map frame origin latitude [deg] (the server's)",
                      "with --map: map frame origin longitude [deg]",
                      "with --map: map frame origin altitude [m]"});
  app::add_enum_option(*cmd, "--frame", o->frame_kind, app::kMapFrameKindNames, "with --map: utm (default) or local_enu");
  cmd->add_option("--units", o->units, "NGSIM units: ft (default, as NGSIM) or m");
  cmd->add_option("--lane-width", o->config.lane_width_m, "without --map: lane width for the lateral position [m] (3.7)")
      ->check(app::finite_above(0.0, 20.0));
  cmd->add_option("--max-gap", o->config.max_gap_m, "no preceding / following vehicle further than this [m] (250)")
      ->check(app::finite_above(0.0, 1e5));
  return [o]() { return run_export(*o); };
}

}  // namespace cooptraj::fusion
