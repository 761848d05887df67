// `fusion_server map eval`: a point-cloud map build against the simulator's truth (see cmd_map_eval.hpp).

#include "cmd_map_eval.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/hdmap/trajectory_file.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/metrics/map_eval.hpp"

namespace cooptraj::fusion {

namespace {

namespace fs = std::filesystem;

struct MapEvalOptions {
  fs::path map_dir;
  fs::path sim_dir;
  std::string agent;  ///< empty: report.json's
  fs::path json_out;  ///< empty: MAPDIR/eval.json
  metrics::MapEvalConfig config;
};

/// The resolved path, as errors name it.
std::string resolved(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

std::ifstream open_input(const fs::path& path, std::ios::openmode mode = std::ios::in) {
  std::ifstream in(path, mode);
  if (!in) throw IoError("cannot read " + resolved(path));
  return in;
}

/// A reader's result, or an error naming the file (the readers name it as given: the resolved path).
template <typename T>
T value_or_throw(Result<T> r, const fs::path& path) {
  if (!r) {
    const std::string m = r.status().message();  // status() is a copy
    throw IoError(m.rfind(resolved(path), 0) == 0 ? m : resolved(path) + ": " + m);
  }
  return std::move(r).value();
}

/// The mapping agent from report.json.
std::string agent_of_report(const fs::path& path) {
  std::ifstream in = open_input(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(resolved(path) + ": not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("agent") || !j["agent"].is_string() || j["agent"].get<std::string>().empty()) {
    throw IoError(resolved(path) + ": agent: missing or not a string (give --agent)");
  }
  return j["agent"].get<std::string>();
}

/// What the manifest says about the agent.
struct AgentManifest {
  std::uint64_t vehicle_id = 0;
  std::vector<metrics::TimeInterval> outages;  ///< true time
};

AgentManifest agent_manifest(const fs::path& path, const std::string& agent) {
  const std::string name = resolved(path);
  if (!fs::exists(path)) throw IoError("cannot read " + name);
  const YAML::Node m = config::parse_file(path);
  const auto fail = [&](const std::string& key, const std::string& why) -> void {
    throw ConfigError(name + ": " + key + ": " + why);
  };
  TimestampNs start_ns = 0;
  try {
    if (!m["start_time_ns"]) fail("start_time_ns", "missing");
    start_ns = m["start_time_ns"].as<TimestampNs>();
  } catch (const YAML::Exception&) {
    fail("start_time_ns", "not an integer");
  }
  if (!m["agents"] || !m["agents"].IsSequence()) fail("agents", "missing or not a list");
  for (std::size_t i = 0; i < m["agents"].size(); ++i) {
    const YAML::Node a = m["agents"][i];
    if (!a["id"] || a["id"].as<std::string>() != agent) continue;
    const std::string key = fmt::format("agents[{}]", i);
    AgentManifest out;
    try {
      if (a["vehicle_id"]) out.vehicle_id = a["vehicle_id"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(key + ".vehicle_id", "not a non-negative integer");
    }
    const YAML::Node outages = a["gnss"] ? a["gnss"]["outages"] : YAML::Node();
    if (!outages) return out;
    if (!outages.IsSequence()) fail(key + ".gnss.outages", "not a list of [start_s, end_s]");
    for (std::size_t k = 0; k < outages.size(); ++k) {
      const std::string ok = fmt::format("{}.gnss.outages[{}]", key, k);
      double s = 0, e = 0;
      try {
        if (!outages[k].IsSequence() || outages[k].size() != 2) fail(ok, "not [start_s, end_s]");
        s = outages[k][0].as<double>();
        e = outages[k][1].as<double>();
      } catch (const YAML::Exception&) {
        fail(ok, "not two numbers");
      }
      if (!std::isfinite(s) || !std::isfinite(e) || e < s) fail(ok, "needs finite start_s <= end_s");
      out.outages.push_back({start_ns + static_cast<DurationNs>(std::llround(s * 1e9)),
                             start_ns + static_cast<DurationNs>(std::llround(e * 1e9))});
    }
    return out;
  }
  throw ConfigError(name + ": agents: no agent '" + agent + "'");
}

void print_trajectory(std::string_view name, const metrics::TrajectoryErrors& e) {
  fmt::print("  {:<9} {:>6} {:>5.1f}% {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>9.3f} {:>9.3f} {:>9.3f}\n", name, e.rows,
             100.0 * e.coverage, e.horizontal_rmse_m, e.horizontal_max_m, e.rmse_3d_m, e.yaw_rmse_deg,
             e.relative_mean_pct, e.outage_horizontal_rmse_m, e.clear_horizontal_rmse_m);
}

int run_map_eval(const MapEvalOptions& o) {
  const std::string agent = o.agent.empty() ? agent_of_report(o.map_dir / "report.json") : o.agent;
  const fs::path json_out = o.json_out.empty() ? o.map_dir / "eval.json" : o.json_out;

  // The map build.
  const fs::path pcd_path = o.map_dir / "pointcloud_map.pcd";
  std::ifstream pcd_in = open_input(pcd_path, std::ios::in | std::ios::binary);
  const std::vector<hdmap::MapPoint> points = value_or_throw(hdmap::read_pcd(pcd_in), pcd_path);
  const fs::path trajectory_path = o.map_dir / "trajectory.csv";
  std::ifstream trajectory_in = open_input(trajectory_path);
  const auto trajectory = value_or_throw(hdmap::read_trajectory_csv(trajectory_in, resolved(trajectory_path)), trajectory_path);

  // The simulator's truth.
  const AgentManifest manifest = agent_manifest(o.sim_dir / "manifest.yaml", agent);
  const fs::path agents_path = o.sim_dir / "truth_agents.csv";
  std::ifstream agents_in = open_input(agents_path);
  const auto truth_agents = value_or_throw(metrics::read_truth_agents_strict(agents_in, resolved(agents_path)), agents_path);
  const fs::path vehicles_path = o.sim_dir / "truth_vehicles.csv";
  std::ifstream vehicles_in = open_input(vehicles_path);
  metrics::GroundTruthReadReport vehicles_report;
  const auto vehicles = value_or_throw(
      metrics::read_ground_truth_csv(vehicles_in, resolved(vehicles_path), vehicles_report), vehicles_path);
  if (!vehicles_report.problems.empty()) throw IoError(vehicles_report.problems.front());  // "path:line: reason"
  const fs::path clutter_path = o.sim_dir / "clutter.csv";
  std::ifstream clutter_in = open_input(clutter_path);
  const auto clutter = value_or_throw(metrics::read_clutter_strict(clutter_in, resolved(clutter_path)), clutter_path);
  const fs::path ground_path = o.sim_dir / "ground_profile.csv";
  std::ifstream ground_in = open_input(ground_path);
  auto ground = value_or_throw(metrics::read_ground_profile(ground_in, resolved(ground_path)), ground_path);

  const metrics::StaticWorld world(std::move(ground), metrics::StaticWorld::boxes_of(clutter));
  metrics::MapEvalInputs in;
  in.agent = agent;
  in.self_vehicle_id = manifest.vehicle_id;
  in.points = points;
  in.trajectory = trajectory;
  in.truth_agents = truth_agents;
  in.vehicles = vehicles;
  in.outages = manifest.outages;
  const auto result = metrics::evaluate_map_build(in, world, o.config);
  if (!result) throw ConfigError(resolved(agents_path) + ": " + result.status().message());
  const metrics::MapEvalResult& r = *result;

  fmt::print("map eval: agent {}, {} trajectory rows, {} GNSS outages, {} map points\n", agent, trajectory.size(),
             r.outages, r.map.points);
  fmt::print("  {:<9} {:>6} {:>6} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9}\n", "estimate", "rows", "cover", "rmse_h",
             "max_h", "rmse_3d", "yaw_deg", fmt::format("rel%/{:.0f}m", o.config.relative_distance_m), "outage_h",
             "clear_h");
  print_trajectory("fused", r.fused);
  print_trajectory("gnss", r.gnss);
  print_trajectory("odometry", r.odometry);
  fmt::print("  map: {:.1f}% of points within {:.2f} m of the static world; distance mean {:.3f} m, median {:.3f} m, "
             "p95 {:.3f} m\n",
             100.0 * r.map.within_tolerance_share, o.config.surface_tolerance_m, r.map.mean_m, r.map.median_m,
             r.map.p95_m);
  fmt::print("  dynamic remnants: {} points ({:.3f}%), {} of them self-returns\n", r.remnants.points,
             100.0 * r.remnants.share, r.remnants.self_points);
  const std::string json = metrics::map_eval_json(r);
  write_file_atomically(json_out, [&](std::ostream& out) { out << json; });
  fmt::print("  -> {}\n", json_out.string());
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_map_eval_command(CLI::App& map) {
  CLI::App* cmd = map.add_subcommand(
      "eval", "score a map build (map build's folder) against the cooptraj-sim drive it was built from: trajectory "
              "errors, distance to the static world, dynamic remnants");
  auto o = std::make_shared<MapEvalOptions>();
  cmd->add_option("--map", o->map_dir, "map build folder (pointcloud_map.pcd, trajectory.csv, report.json)")->required();
  cmd->add_option("--sim", o->sim_dir,
                  "cooptraj-sim output folder (manifest.yaml, truth_agents.csv, truth_vehicles.csv, clutter.csv, "
                  "ground_profile.csv)")
      ->required();
  cmd->add_option("--agent", o->agent, "the mapping agent (default: report.json's \"agent\")");
  cmd->add_option("--json", o->json_out, "where to write the metrics (default MAPDIR/eval.json)");
  cmd->add_option("--tolerance", o->config.surface_tolerance_m,
                  "a map point this close to a static surface is on it [m]")
      ->capture_default_str()
      ->check(app::finite_above(0.0, 10.0));
  cmd->add_option("--relative-distance", o->config.relative_distance_m,
                  "true path length of the relative (drift) error [m]")
      ->capture_default_str()
      ->check(app::finite_above(0.0, 1e5));
  cmd->add_option("--moving-speed", o->config.moving_speed_mps, "a truth vehicle faster than this is moving [m/s]")
      ->capture_default_str()
      ->check(app::finite_number(0.0, 1e3));
  cmd->add_option("--road-margin", o->config.road_surface_margin_m,
                  "points this little above the ground under a vehicle are road surface, not remnants [m]")
      ->capture_default_str()
      ->check(app::finite_number(0.0, 10.0));
  return [o]() { return run_map_eval(*o); };
}

}  // namespace cooptraj::fusion
