#include "cmd_detect_eval.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/kitti_detection.hpp"
#include "kitti_bev.hpp"
#include "sample_files.hpp"

namespace cooptraj::edge {

namespace {

struct DetectEvalOptions {
  std::filesystem::path sim_dir;
  std::string agent = "cav1";
  std::filesystem::path detections;
  std::filesystem::path json_out;
  std::optional<std::uint32_t> min_points;  ///< default: 20 (sim), 10 (KITTI)
  double match_distance_m = 2.0;
  std::vector<double> bins{0, 20, 40, 60};
  // --kitti
  bool kitti = false;
  std::filesystem::path labels, calib, velodyne;
  double max_range_m = 40.0;
  int image_width_px = 1242, image_height_px = 375;
  bool per_frame = false;
  std::filesystem::path draw_dir;
};

/// A metric as JSON: null where it is undefined (a median of nothing).
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const metrics::DetectionRangeBin& m) {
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

void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw IoError("cannot write " + std::filesystem::absolute(path).string());
}

int run_detect_eval(const DetectEvalOptions& o) {
  const std::filesystem::path manifest_path = o.sim_dir / "manifest.yaml";
  const YAML::Node manifest = config::parse_file(manifest_path);
  metrics::DetectionEvalConfig config;
  config.agent = o.agent;
  config.min_points = o.min_points.value_or(20);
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

  const auto vehicles = read_sample_file<metrics::TruthVehicleSample>(o.sim_dir / "truth_vehicles.csv", metrics::read_truth_vehicles);
  const auto agents = read_sample_file<metrics::TruthAgentSample>(o.sim_dir / "truth_agents.csv", metrics::read_truth_agents);
  const auto clutter = read_sample_file<metrics::ClutterSample>(o.sim_dir / "clutter.csv", metrics::read_clutter);
  const auto detections = read_sample_file<metrics::DetectionSample>(o.detections, metrics::read_detections);
  const auto result = metrics::evaluate_detections(vehicles, agents, clutter, detections, config);
  if (!result) throw Error(result.status().message());

  fmt::print("agent {}: {} frames ({} outside the truth), vehicles with >= {} points must be found, gate {:.1f} m\n",
             o.agent, result->frames, result->frames_without_pose, config.min_points, o.match_distance_m);
  fmt::print("{:>9} {:>6} {:>6} {:>7} {:>9} {:>5} {:>8} {:>10} {:>11}\n", "range_m", "truth", "recall", "prec.",
             "FP(clut)", "", "centre_m", "heading_deg", "len/wid_m");
  const auto row = [](const metrics::DetectionRangeBin& m) {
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
    j["min_points"] = config.min_points;
    j["match_distance_m"] = o.match_distance_m;
    j["bins"] = nlohmann::json::array();
    for (const auto& b : result->bins) j["bins"].push_back(to_json(b));
    j["overall"] = to_json(result->overall);
    write_json(o.json_out, j);
  }
  return exit_code::kOk;
}

/// The frames of a KITTI object folder: every label file with its calib,
/// velodyne scan and detection CSV (a missing one is an error naming it).
std::vector<metrics::KittiDetectionFrame> load_kitti_frames(const DetectEvalOptions& o) {
  std::error_code ec;
  for (const auto* dir : {&o.labels, &o.calib, &o.velodyne, &o.detections}) {
    if (!std::filesystem::is_directory(*dir, ec)) {
      throw IoError(std::filesystem::absolute(*dir).string() + ": not a folder");
    }
  }
  std::vector<std::filesystem::path> label_files;
  for (const auto& e : std::filesystem::directory_iterator(o.labels)) {
    if (e.is_regular_file() && e.path().extension() == ".txt") label_files.push_back(e.path());
  }
  std::sort(label_files.begin(), label_files.end());
  if (label_files.empty()) throw IoError(std::filesystem::absolute(o.labels).string() + ": no .txt label file");
  std::vector<metrics::KittiDetectionFrame> frames;
  auto open = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    if (!in) throw IoError(std::filesystem::absolute(p).string() + ": cannot read");
    return in;
  };
  for (const auto& label_file : label_files) {
    const std::string stem = label_file.stem().string();
    metrics::KittiDetectionFrame f;
    f.name = stem;
    {
      std::ifstream in = open(label_file);
      metrics::KittiReadReport report;
      f.labels = metrics::parse_kitti_object_labels(in, label_file.string(), report);
      for (const auto& p : report.problems) std::cerr << p << "\n";
    }
    {
      const auto calib_file = o.calib / (stem + ".txt");
      std::ifstream in = open(calib_file);
      auto calib = tracking::kitti::parse_calibration(in);
      if (!calib) throw IoError(std::filesystem::absolute(calib_file).string() + ": " + calib.status().message());
      f.calib = *calib;
    }
    const auto cloud = lidar_io::read_kitti_bin_file(o.velodyne / (stem + ".bin"));
    f.points.reserve(cloud.points.size());
    for (const auto& p : cloud.points) f.points.emplace_back(p.x_m, p.y_m, p.z_m);
    f.detections = read_sample_file<metrics::DetectionSample>(o.detections / (stem + ".csv"), metrics::read_detections);
    frames.push_back(std::move(f));
  }
  return frames;
}

nlohmann::json to_json(const metrics::KittiGroupMetrics& m) {
  nlohmann::json j{{"name", m.name},
                   {"labels", m.labels},
                   {"ignored_labels", m.ignored_labels},
                   {"detections", m.detections},
                   {"loose_found", m.loose_found},
                   {"loose_recall", m.loose_recall},
                   {"median_centre_error_m", num(m.median_centre_error_m)},
                   {"mean_centre_error_m", num(m.mean_centre_error_m)},
                   {"median_yaw_error_deg", num(m.median_yaw_error_deg)},
                   {"by_iou", nlohmann::json::array()}};
  for (const auto& x : m.by_iou) {
    j["by_iou"].push_back({{"iou", x.iou},
                           {"true_positives", x.true_positives},
                           {"false_positives", x.false_positives},
                           {"recall", x.recall},
                           {"precision", x.precision},
                           {"ap11", x.ap11},
                           {"ap40", x.ap40}});
  }
  return j;
}

int run_kitti_detect_eval(const DetectEvalOptions& o) {
  metrics::KittiDetectionEvalConfig config;
  config.max_range_m = o.max_range_m;
  config.min_points = o.min_points.value_or(10);
  config.loose_distance_m = o.match_distance_m;
  config.image_width_px = o.image_width_px;
  config.image_height_px = o.image_height_px;
  const auto frames = load_kitti_frames(o);
  const auto result = metrics::evaluate_kitti_detections(frames, config);
  if (!result) throw Error(result.status().message());

  fmt::print("KITTI: {} frames; labels in image 2's view within {:.0f} m, occlusion <= {}, >= {} points; BEV IoU\n",
             result->frames, config.max_range_m, config.max_occlusion, config.min_points);
  fmt::print("{:<21} {:>6} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8}\n", "group", "labels", "dets",
             "R@.5", "P@.5", "AP@.5", "R@.7", "P@.7", "AP@.7", "looseR", "centre_m", "yaw_deg");
  for (const auto& g : result->groups) {
    const auto& a = g.by_iou.at(0);
    const auto& b = g.by_iou.size() > 1 ? g.by_iou[1] : a;
    fmt::print("{:<21} {:>6} {:>5} {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f} {:>8.3f} {:>8.2f}\n",
               g.name, g.labels, g.detections, a.recall, a.precision, a.ap40, b.recall, b.precision, b.ap40,
               g.loose_recall, g.median_centre_error_m, g.median_yaw_error_deg);
  }
  fmt::print("(AP: 40 recall levels; JSON also has the 11-level AP; loose: centre within {:.1f} m)\n",
             config.loose_distance_m);
  if (o.per_frame) {
    for (const auto& f : result->frame_reports) {
      fmt::print("{}:", f.name);
      for (std::size_t gi = 0; gi < f.groups.size(); ++gi) {
        const auto& g = f.groups[gi];
        fmt::print("  {} {}/{} found (loose {}), {} false", result->groups[gi].name, g.found, g.labels, g.loose_found,
                   g.false_positives);
      }
      fmt::print("\n");
    }
  }
  if (!o.draw_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.draw_dir, ec);
    if (ec) throw IoError(std::filesystem::absolute(o.draw_dir).string() + ": cannot create the folder: " + ec.message());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      tools::write_kitti_bev(o.draw_dir / (frames[i].name + ".png"), frames[i], result->frame_reports[i], config);
    }
    fmt::print("drew {} frames into {}\n", frames.size(), o.draw_dir.string());
  }
  if (!o.json_out.empty()) {
    nlohmann::json j;
    j["frames"] = result->frames;
    j["max_range_m"] = config.max_range_m;
    j["min_points"] = config.min_points;
    j["max_occlusion"] = config.max_occlusion;
    j["loose_distance_m"] = config.loose_distance_m;
    j["groups"] = nlohmann::json::array();
    for (const auto& g : result->groups) j["groups"].push_back(to_json(g));
    j["per_frame"] = nlohmann::json::array();
    for (const auto& f : result->frame_reports) {
      nlohmann::json fj{{"frame", f.name}};
      for (std::size_t gi = 0; gi < f.groups.size(); ++gi) {
        const auto& g = f.groups[gi];
        fj[result->groups[gi].name] = {{"labels", g.labels},
                                       {"found", g.found},
                                       {"loose_found", g.loose_found},
                                       {"false_positives", g.false_positives}};
      }
      j["per_frame"].push_back(fj);
    }
    write_json(o.json_out, j);
  }
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_detect_eval_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "detect-eval", "score `detect` output against a cooptraj-sim run's ground truth (by range bin), or with "
                     "--kitti against KITTI object labels (recall, precision, BEV AP per class group)");
  auto o = std::make_shared<DetectEvalOptions>();
  auto* kitti = cmd->add_flag("--kitti", o->kitti, "KITTI object frames: --labels, --calib, --velodyne, --detections DIR");
  auto* sim = cmd->add_option("--sim", o->sim_dir, "cooptraj-sim output folder (manifest.yaml, truth_*.csv, clutter.csv)");
  cmd->add_option("--agent", o->agent, "agent whose LiDAR the detections are from")->capture_default_str();
  cmd->add_option("--detections", o->detections,
                  "CSV written by `edge_agent detect` (--kitti: the folder of one CSV per frame, `detect --out DIR`)")
      ->required();
  cmd->add_option("--json", o->json_out, "also write the metrics as JSON");
  cmd->add_option("--min-points", o->min_points,
                  "truth objects with fewer LiDAR returns are don't care (default 20; --kitti: 10 inside the box)")
      ->check(app::integer_in(0, 1000000));
  cmd->add_option("--match-distance", o->match_distance_m,
                  "bird's-eye centre gate [m] (--kitti: the loose match, default 1.5)")
      ->check(app::finite_above(0.0, 1e3));
  cmd->add_option("--bins", o->bins, "range bin edges [m]")->capture_default_str()
      ->check(app::finite_number(0.0, 1e4));
  auto* labels = cmd->add_option("--labels", o->labels, "--kitti: label_2 folder (NNNNNN.txt, camera frame)");
  auto* calib = cmd->add_option("--calib", o->calib, "--kitti: calib folder (NNNNNN.txt)");
  auto* velodyne = cmd->add_option("--velodyne", o->velodyne, "--kitti: velodyne folder (NNNNNN.bin)");
  cmd->add_option("--max-range", o->max_range_m, "--kitti: labels and detections beyond this BEV range do not count [m]")
      ->capture_default_str()
      ->check(app::finite_above(0.0, 1e4));
  cmd->add_option("--image-width", o->image_width_px, "--kitti: image 2 width [px]")->capture_default_str()
      ->check(app::integer_in(1, 100000));
  cmd->add_option("--image-height", o->image_height_px, "--kitti: image 2 height [px]")->capture_default_str()
      ->check(app::integer_in(1, 100000));
  cmd->add_flag("--per-frame", o->per_frame, "--kitti: also print each frame's found / false counts");
  auto* draw = cmd->add_option("--draw", o->draw_dir, "--kitti: write a bird's-eye PNG of each frame into this folder");
  sim->excludes(kitti);
  for (auto* k : {labels, calib, velodyne, draw}) k->needs(kitti);
  return [o, cmd]() -> int {
    if (o->kitti) {
      if (o->labels.empty() || o->calib.empty() || o->velodyne.empty()) {
        throw ConfigError("detect-eval --kitti needs --labels, --calib and --velodyne");
      }
      if (cmd->count("--match-distance") == 0) o->match_distance_m = 1.5;
      return run_kitti_detect_eval(*o);
    }
    if (o->sim_dir.empty()) throw ConfigError("detect-eval needs --sim DIR (or --kitti)");
    return run_detect_eval(*o);
  };
}

}  // namespace cooptraj::edge
