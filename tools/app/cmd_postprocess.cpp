// `fusion_server postprocess`: the output table in, the refined table out.

#include "cmd_postprocess.hpp"

#include <cmath>

#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <system_error>

#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/postprocess/plausibility.hpp"
#include "atomic_file.hpp"
#include "frame_options.hpp"
#include "road_frame_loader.hpp"

namespace cooptraj::fusion {

postprocess::PostprocessConfig load_postprocess_config(const std::filesystem::path& path,
                                                       const std::vector<std::string>& overrides) {
  postprocess::PostprocessConfig config;
  if (!path.empty()) {
    config = config::load_file<postprocess::PostprocessConfig>(path, "postprocess", overrides);
  } else if (!overrides.empty()) {
    config = config::load_string<postprocess::PostprocessConfig>("postprocess: {}", "--set", "postprocess", overrides);
  }
  postprocess::validate(config);
  return config;
}

std::vector<output::OutputRow> read_table_file(const std::filesystem::path& path, output::ReadReport& report) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open input table '" + path.string() + "'");
  auto rows = output::read_table(in, path.string(), report);
  if (!rows) throw Error("bad input table '" + path.string() + "': " + rows.status().message());
  return std::move(rows).value();
}

void write_table_file(const std::filesystem::path& path, const std::vector<output::OutputRow>& rows,
                      const std::vector<std::string>& extra_columns) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << output::csv_header(extra_columns) << '\n';
    for (const auto& r : rows) out << output::csv_row(r, extra_columns) << '\n';
  });
}

namespace {

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(b, ec) && std::filesystem::equivalent(a, b, ec)) return true;
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
}

}  // namespace

int run_postprocess(const PostprocessOptions& options) {
  if (options.in.empty() || options.out.empty()) throw ConfigError("postprocess: --in and --out are required");
  if (same_file(options.in, options.out)) {
    throw ConfigError("postprocess: --out '" + options.out.string() + "' is the input file; the input is never modified");
  }
  if (!options.report.empty() && same_file(options.in, options.report)) {
    throw ConfigError("postprocess: --report '" + options.report.string() + "' is the input file");
  }
  const auto config = load_postprocess_config(options.config, options.overrides);
  std::unique_ptr<postprocess::RoadFrame> road;
  if (!options.map.empty()) {
    const auto given = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
    road = load_road_frame(options.map, origin_frame(given(options.origin_lat_deg), given(options.origin_lon_deg),
                                                     options.origin_alt_m, options.frame_kind));
  }

  output::ReadReport read;
  const auto rows = read_table_file(options.in, read);
  if (!read.defaulted_columns.empty()) {
    std::string names;
    for (const auto& c : read.defaulted_columns) names += (names.empty() ? "" : ", ") + c;
    std::cerr << "postprocess: " << options.in.string() << " has no " << names << ": their defaults are used\n";
  }
  const auto result = postprocess::postprocess(rows, read.extra_columns, config, road.get());
  write_table_file(options.out, result.rows, result.extra_columns);

  const auto& r = result.report;
  const postprocess::Plausibility before = postprocess::measure_plausibility(rows);
  const postprocess::Plausibility after = postprocess::measure_plausibility(result.rows);
  if (!options.report.empty()) {
    nlohmann::json j = nlohmann::json::parse(postprocess::report_to_json(r));
    j["input_file"] = options.in.string();
    j["output_file"] = options.out.string();
    j["read"] = {{"rows", read.rows},
                 {"skipped_malformed", read.skipped},
                 {"problems", read.problems},
                 {"defaulted_columns", read.defaulted_columns}};
    j["plausibility"] = {{"input", nlohmann::json::parse(postprocess::plausibility_to_json(before))},
                         {"output", nlohmann::json::parse(postprocess::plausibility_to_json(after))}};
    std::filesystem::path tmp = options.report;
    tmp += ".tmp";
    {
      std::ofstream out(tmp, std::ios::trunc);
      if (!out) throw IoError("cannot write report '" + tmp.string() + "'");
      out << j.dump(2) << '\n';
      if (!out) throw IoError("write to '" + tmp.string() + "' failed");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, options.report, ec);
    if (ec) throw IoError("cannot write report '" + options.report.string() + "': " + ec.message());
  }
  std::cout << "postprocess: " << options.in.string() << ": " << read.rows << " rows read, " << read.skipped
            << " malformed skipped";
  for (const auto& p : read.problems) std::cout << "\n  " << p;
  std::cout << "\n  skipped: " << r.skipped_nonfinite_rows << " non-finite, " << r.skipped_duplicate_rows
            << " duplicate times; " << r.reordered_rows << " out-of-order rows sorted; " << r.short_tracks
            << " short tracks (" << r.short_track_rows << " rows) passed through"
            << "\n  noise (" << (r.noise_estimated ? "estimated" : "fixed") << "): position "
            << r.map_noise.position_sigma_m << " m, heading " << r.map_noise.heading_sigma_rad * 57.29577951308232
            << " deg, speed " << r.map_noise.speed_sigma_mps << " m/s; Frenet from " << r.frenet_source
            << "\n  outliers replaced: " << r.outlier_rows << " rows (chi2 T = " << r.chi2_threshold_map
            << " for 4 dof); links: " << r.links.size() << "; reconstructed rows: " << r.reconstructed_rows
            << "\n  wrote " << r.output_rows << " rows, " << r.output_tracks << " tracks to " << options.out.string();
  std::cout << "\n  plausibility in:  " << postprocess::plausibility_summary(before)
            << "\n  plausibility out: " << postprocess::plausibility_summary(after) << '\n';
  return exit_code::kOk;
}

app::SubcommandAction add_postprocess_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "postprocess", "de-noise, reject outliers, repair ID switches and fill gaps in an output table");
  auto options = std::make_shared<PostprocessOptions>();
  cmd->add_option("--in", options->in, "input table (CSV, the fusion output table)")->required();
  cmd->add_option("--out", options->out, "refined table (CSV): same columns plus flags")->required();
  cmd->add_option("--map", options->map, "Lanelet2 map (.osm): recompute Frenet and lane columns");
  cmd->add_option("--report", options->report, "JSON report of what was done");
  add_origin_options(*cmd, options->origin_lat_deg, options->origin_lon_deg, options->origin_alt_m,
                     {"with --map: map frame origin latitude [deg] (the server's map_frame.origin; default: the map's own frame)",
                      "with --map: map frame origin longitude [deg]",
                      "with --map: map frame origin altitude [m] (default 0)"});
  app::add_enum_option(*cmd, "--frame", options->frame_kind, app::kMapFrameKindNames,
                       "with --map: the server's map_frame.kind, utm or local_enu");
  cmd->add_option("-c,--config", options->config, "YAML file with a 'postprocess' section (default: built-in)");
  cmd->add_option("-s,--set", options->overrides,
                  "override a key, e.g. --set postprocess.filter.false_alarm_rate=0.01 (repeatable)");
  return [options]() -> int { return run_postprocess(*options); };
}

}  // namespace cooptraj::fusion
