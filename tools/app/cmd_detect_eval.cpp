#include "cmd_detect_eval.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/metrics/detection_eval.hpp"

namespace cooptraj::edge {

namespace {

struct DetectEvalOptions {
  std::filesystem::path sim_dir;
  std::string agent = "cav1";
  std::filesystem::path detections;
  std::filesystem::path json_out;
  std::uint32_t min_points = 20;
  double match_distance_m = 2.0;
  std::vector<double> bins{0, 20, 40, 60};
};

template <typename T, typename Reader>
std::vector<T> read_file(const std::filesystem::path& path, Reader reader) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + path.string());
  std::size_t skipped = 0;
  auto rows = reader(in, path.string(), skipped);
  if (!rows) throw Error(rows.status().message());
  if (skipped > 0) std::cerr << path.string() << ": " << skipped << " malformed rows skipped\n";
  return std::move(rows).value();
}

nlohmann::json to_json(const metrics::RangeBinMetrics& m) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"from_m", m.from_m},
          {"to_m", m.to_m},
          {"truth", m.truth},
          {"found", m.found},
          {"detections", m.detections},
          {"false_positives", m.false_positives},
          {"clutter_detections", m.clutter_detections},
          {"recall", m.recall},
          {"precision", m.precision},
          {"median_centre_error_m", num(m.median_centre_error_m)},
          {"median_heading_error_deg", num(m.median_heading_error_deg)},
          {"median_length_error_m", num(m.median_length_error_m)},
          {"median_width_error_m", num(m.median_width_error_m)}};
}

int run_detect_eval(const DetectEvalOptions& o) {
  const std::filesystem::path manifest_path = o.sim_dir / "manifest.yaml";
  const YAML::Node manifest = config::parse_file(manifest_path);
  metrics::DetectionEvalConfig config;
  config.agent = o.agent;
  config.min_points = o.min_points;
  config.match_distance_m = o.match_distance_m;
  config.range_bins_m = o.bins;
  bool found = false;
  for (const YAML::Node& a : manifest["agents"]) {
    if (a["id"].as<std::string>() != o.agent) continue;
    found = true;
    const YAML::Node mount = a["lidar"]["mount"];
    config.lidar_mount = {mount["x"].as<double>(), mount["y"].as<double>(), mount["z"].as<double>(),
                          mount["roll"].as<double>(), mount["pitch"].as<double>(), mount["yaw"].as<double>()};
    config.rotation_period_s = 60.0 / a["lidar"]["rpm"].as<double>();
  }
  if (!found) throw ConfigError(manifest_path.string() + ": no agent '" + o.agent + "'");

  const auto vehicles = read_file<metrics::TruthVehicleSample>(o.sim_dir / "truth_vehicles.csv", metrics::read_truth_vehicles);
  const auto agents = read_file<metrics::TruthAgentSample>(o.sim_dir / "truth_agents.csv", metrics::read_truth_agents);
  const auto clutter = read_file<metrics::ClutterSample>(o.sim_dir / "clutter.csv", metrics::read_clutter);
  const auto detections = read_file<metrics::DetectionSample>(o.detections, metrics::read_detections);
  const auto result = metrics::evaluate_detections(vehicles, agents, clutter, detections, config);
  if (!result) throw Error(result.status().message());

  fmt::print("agent {}: {} frames ({} outside the truth), vehicles with >= {} points must be found, gate {:.1f} m\n",
             o.agent, result->frames, result->frames_without_pose, o.min_points, o.match_distance_m);
  fmt::print("{:>9} {:>6} {:>6} {:>7} {:>9} {:>5} {:>8} {:>10} {:>11}\n", "range_m", "truth", "recall", "prec.",
             "FP(clut)", "", "centre_m", "heading_deg", "len/wid_m");
  const auto row = [](const metrics::RangeBinMetrics& m) {
    fmt::print("{:>4.0f}-{:<4.0f} {:>6} {:>6.3f} {:>7.3f} {:>5}({:>3}) {:>8.3f} {:>10.2f} {:>5.2f}/{:<5.2f}\n", m.from_m,
               m.to_m, m.truth, m.recall, m.precision, m.false_positives, m.clutter_detections, m.median_centre_error_m,
               m.median_heading_error_deg, m.median_length_error_m, m.median_width_error_m);
  };
  for (const auto& b : result->bins) row(b);
  row(result->overall);
  if (!o.json_out.empty()) {
    nlohmann::json j;
    j["agent"] = o.agent;
    j["frames"] = result->frames;
    j["min_points"] = o.min_points;
    j["match_distance_m"] = o.match_distance_m;
    j["bins"] = nlohmann::json::array();
    for (const auto& b : result->bins) j["bins"].push_back(to_json(b));
    j["overall"] = to_json(result->overall);
    std::ofstream out(o.json_out);
    out << j.dump(2) << "\n";
    if (!out) throw IoError("cannot write " + o.json_out.string());
  }
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_detect_eval_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "detect-eval", "score `detect` output against a cooptraj-sim run's ground truth, by range bin");
  auto o = std::make_shared<DetectEvalOptions>();
  cmd->add_option("--sim", o->sim_dir, "cooptraj-sim output folder (manifest.yaml, truth_*.csv, clutter.csv)")
      ->required();
  cmd->add_option("--agent", o->agent, "agent whose LiDAR the detections are from")->capture_default_str();
  cmd->add_option("--detections", o->detections, "CSV written by `edge_agent detect`")->required();
  cmd->add_option("--json", o->json_out, "also write the metrics as JSON");
  cmd->add_option("--min-points", o->min_points, "truth vehicles with fewer returns are don't care")
      ->capture_default_str();
  cmd->add_option("--match-distance", o->match_distance_m, "bird's-eye centre gate [m]")->capture_default_str();
  cmd->add_option("--bins", o->bins, "range bin edges [m]")->capture_default_str();
  return [o]() -> int { return run_detect_eval(*o); };
}

}  // namespace cooptraj::edge
