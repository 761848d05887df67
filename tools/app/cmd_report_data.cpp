// `fusion_server report-data`: the demo report's computed data (see cmd_report_data.hpp).

#include "cmd_report_data.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "cmd_postprocess.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/report/report_data.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "sample_files.hpp"

namespace cooptraj::fusion {

namespace {

namespace fs = std::filesystem;

struct ReportDataOptions {
  fs::path out;
  fs::path json;
  report::ReportSettings settings;
};

std::string resolved(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

/// The simulator's manifest: start, tick, agents, map and map frame.
struct Manifest {
  std::optional<TimestampNs> start_ns;
  double tick_s = 0.1;
  std::vector<report::AgentInfo> agents;
  std::string map = "map.osm";
  std::optional<geodesy::MapFrameConfig> frame;
};

Manifest read_manifest(const fs::path& path) {
  Manifest m;
  if (!fs::exists(path)) return m;
  const YAML::Node doc = config::parse_file(path);
  try {
    if (const YAML::Node n = doc["start_time_ns"]) m.start_ns = n.as<TimestampNs>();
    if (const YAML::Node truth = doc["truth"]; truth && truth.IsMap() && truth["tick_s"]) {
      m.tick_s = truth["tick_s"].as<double>();
    }
    if (const YAML::Node n = doc["map"]) m.map = n.as<std::string>();
    for (const YAML::Node& a : doc["agents"]) {
      report::AgentInfo info{a["id"].as<std::string>(), a["kind"] ? a["kind"].as<std::string>() : "", std::nullopt};
      if (a["vehicle_id"]) info.vehicle_id = a["vehicle_id"].as<std::uint64_t>();
      m.agents.push_back(std::move(info));
    }
    if (const YAML::Node f = doc["map_frame"]; f && f["origin"]) {
      geodesy::MapFrameConfig frame;
      frame.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;  // the simulator's
      if (f["kind"]) {
        const auto kind = config::enum_value(app::kMapFrameKindNames, f["kind"].as<std::string>());
        if (!kind) throw ConfigError(resolved(path) + ": map_frame.kind is not one of " +
                                     config::enum_spellings(app::kMapFrameKindNames));
        frame.kind = *kind;
      }
      frame.origin = {f["origin"]["latitude_deg"].as<double>(), f["origin"]["longitude_deg"].as<double>(),
                      f["origin"]["altitude_m"] ? f["origin"]["altitude_m"].as<double>() : 0.0};
      m.frame = frame;
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError(resolved(path) + ": " + e.what());
  }
  if (!(m.tick_s > 0)) throw ConfigError(resolved(path) + ": truth.tick_s must be > 0");
  return m;
}

std::optional<report::NamedTable> read_table_optional(const fs::path& path) {
  if (!fs::exists(path)) return std::nullopt;
  output::ReadReport read;
  report::NamedTable t{path.filename().string(), read_table_file(path, read)};
  for (const std::string& p : read.problems) std::cerr << "warning: " << p << '\n';
  return t;
}

/// The server's detections.csv (time_s, agent_id, x_m, y_m, ...).
std::optional<std::vector<report::DetectionPoint>> read_detections(const fs::path& path) {
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + resolved(path));
  std::string record;
  if (!read_csv_record(in, record)) return std::vector<report::DetectionPoint>{};
  const std::vector<std::string> header = split_csv(record);
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw IoError(resolved(path) + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ct = column("time_s"), ca = column("agent_id"), cx = column("x_m"), cy = column("y_m");
  const std::size_t need = std::max({ct, ca, cx, cy}) + 1;
  std::vector<report::DetectionPoint> out;
  std::size_t skipped = 0;
  while (read_csv_record(in, record)) {
    if (record.empty()) continue;
    const std::vector<std::string> c = split_csv(record);
    report::DetectionPoint d;
    if (c.size() < need || !parse_csv_time(c[ct], d.time_ns) || !parse_csv_number(c[cx], d.x_m) ||
        !parse_csv_number(c[cy], d.y_m)) {
      ++skipped;
      continue;
    }
    d.agent = c[ca];
    out.push_back(std::move(d));
  }
  if (skipped > 0) std::cerr << "warning: " << path.string() << ": " << skipped << " malformed rows skipped\n";
  return out;
}

std::optional<std::vector<metrics::GroundTruthRow>> read_truth(const fs::path& path) {
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + resolved(path));
  metrics::GroundTruthReadReport read;
  auto rows = metrics::read_ground_truth_csv(in, path.string(), read);
  if (!rows) throw IoError(resolved(path) + ": " + rows.status().message());
  for (const std::string& p : read.problems) std::cerr << "warning: " << p << '\n';
  return std::move(rows).value();
}

nlohmann::json read_json_optional(const fs::path& path) {
  if (!fs::exists(path)) return nullptr;
  std::ifstream in(path);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw IoError(resolved(path) + ": not valid JSON");
  return j;
}

int run_report_data(const ReportDataOptions& o) {
  if (!fs::is_directory(o.out)) throw IoError(resolved(o.out) + " is not a folder");
  if (!(o.settings.gate_m > 0) || !(o.settings.window_s > 0)) throw ConfigError("--gate and --window must be > 0");
  const fs::path sim = o.out / "sim";
  const Manifest manifest = read_manifest(sim / "manifest.yaml");

  report::ReportInputs in;
  in.start_ns = manifest.start_ns;
  in.tick_s = manifest.tick_s;
  in.agents = manifest.agents;
  std::optional<worldmodel::WorldModel> world;
  const fs::path map_path = sim / manifest.map;
  if (fs::exists(map_path)) {
    worldmodel::MapFileOptions map_options;
    map_options.frame = manifest.frame;
    worldmodel::MapFile loaded = worldmodel::load_map_file(map_path, map_options);
    for (const std::string& w : loaded.warnings) std::cerr << "warning: " << w << '\n';
    world.emplace(std::move(loaded.map));
    in.world = &*world;
    in.map_name = "sim/" + manifest.map;
  }
  in.truth = read_truth(sim / "truth_vehicles.csv");
  in.truth_vehicles =
      read_optional_sample_file<metrics::TruthVehicleSample>(sim / "truth_vehicles.csv", metrics::read_truth_vehicles);
  in.truth_agents =
      read_optional_sample_file<metrics::TruthAgentSample>(sim / "truth_agents.csv", metrics::read_truth_agents);
  in.fused = read_table_optional(o.out / "tracks.csv");
  in.refined = read_table_optional(o.out / "tracks_refined.csv");
  in.detections = read_detections(o.out / "detections.csv");
  in.postprocess = read_json_optional(o.out / "eval" / "postprocess.json");

  const nlohmann::json doc = report::report_data(in, o.settings);
  const fs::path json_path = o.json.empty() ? o.out / "eval" / "report_data.json" : o.json;
  std::error_code ec;
  if (json_path.has_parent_path()) fs::create_directories(json_path.parent_path(), ec);
  write_file_atomically(json_path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
  std::cerr << "report-data: wrote " << json_path.string() << '\n';
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_report_data_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("report-data", "what the demo's HTML report shows, computed, as JSON");
  auto o = std::make_shared<ReportDataOptions>();
  cmd->add_option("out", o->out, "the demo's output folder (sim/, tracks.csv, tracks_refined.csv, eval/ ...)")
      ->required();
  cmd->add_option("--json", o->json, "file to write (default OUT/eval/report_data.json)");
  cmd->add_option("--min-points", o->settings.min_points,
                  "truth vehicles with fewer LiDAR returns from every agent are don't care (eval's --min-points; 20)")
      ->check(app::integer_in(0, 1000000));
  cmd->add_option("--gate", o->settings.gate_m, "eval's centre gate [m] (2)")
      ->check(app::finite_above(0.0, 1e3));
  cmd->add_option("--window", o->settings.window_s, "seconds of each piece shown beside the repaired gap (3)")
      ->check(app::finite_above(0.0, 3600.0));
  return [o]() { return run_report_data(*o); };
}

}  // namespace cooptraj::fusion
