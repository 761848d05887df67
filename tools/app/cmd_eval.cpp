// `fusion_server eval`: evaluation of trajectory tables and KITTI results.
// File reading and writing live here; the metrics library parses streams.

#include "cmd_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/metrics/kitti.hpp"
#include "cooptraj/metrics/track_eval.hpp"
#include "cooptraj/output/output_table.hpp"
#include "cooptraj/postprocess/plausibility.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "frame_options.hpp"
#include "turn_counts.hpp"

namespace cooptraj::fusion {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// JSON has no infinity or NaN: such values are written as null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct EvalOptions {
  // table mode
  std::string truth_path;
  std::string tracks_path;
  double max_range_m = 0;  // 0 = no limit
  std::string match = "center";
  double gate_m = 2.0;
  double min_bev_iou = 0.3;
  double time_tolerance_s = 0.005;
  std::string frames = "truth";
  std::string classes = "all";
  std::vector<double> range_bins_m = {0, 20, 40, 60, 80, 100, 150};
  bool skip_tentative = false;
  std::uint32_t min_points = 0;  ///< truth with a visible_by column: fewer returns = don't care
  std::string map_path;           ///< turn movements per approach on this map (empty: none)
  std::optional<double> origin_lat_deg, origin_lon_deg;
  double origin_alt_m = 0;
  geodesy::MapFrameConfig::Kind frame_kind = geodesy::MapFrameConfig::Kind::kUtm;
  // KITTI mode
  bool kitti = false;
  std::string labels_dir;
  std::string results_dir;
  std::string seqmap_path;
  std::vector<std::string> sequences;
  std::string object_class = "car";
  bool kitti_2d = false;
  double min_iou = -1;  // <0 = protocol default (0.25 3D, 0.5 2D)
  bool independent_passes = false;
  int recall_points = 41;  // sAMOTA's recall levels k / (recall_points - 1)
  // both
  std::string out_path;
  bool quiet = false;
};

void write_json(const json& doc, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw IoError("cannot write " + path.string());
  out << doc.dump(2) << '\n';
  if (!out) throw IoError("cannot write " + path.string());
}

// ---------------------------------------------------------------- KITTI ---

json to_json(const metrics::KittiClearMot& m) {
  return json{{"score_threshold", number(m.score_threshold)},
              {"recall_threshold", m.recall_threshold},
              {"sMOTA", number(m.smota)},
              {"MOTA", number(m.mota)},
              {"MOTP", number(m.motp)},
              {"MODA", number(m.moda)},
              {"MODP", number(m.modp)},
              {"MOTAL", number(m.motal)},
              {"precision", m.precision},
              {"recall", m.recall},
              {"F1", m.f1},
              {"FAR", m.far},
              {"TP", m.tp},
              {"ignored_TP", m.itp},
              {"FP", m.fp},
              {"FN", m.fn},
              {"ignored_FN", m.ifn},
              {"id_switches", m.id_switches},
              {"fragmentations", m.fragmentations},
              {"MT", m.mt},
              {"PT", m.pt},
              {"ML", m.ml},
              {"MT_count", m.mt_count},
              {"PT_count", m.pt_count},
              {"ML_count", m.ml_count},
              {"gt_objects", m.n_gt},
              {"ignored_gt_objects", m.n_igt},
              {"tracker_objects", m.n_tr},
              {"ignored_tracker_objects", m.n_itr},
              {"gt_trajectories", m.gt_trajectories},
              {"ignored_gt_trajectories", m.ignored_trajectories},
              {"tracker_trajectories", m.tr_trajectories},
              {"frames", m.frames}};
}

std::vector<metrics::KittiObject> read_kitti_file(const fs::path& path, std::size_t& skipped,
                                                  std::vector<std::string>& problems) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open " + path.string());
  metrics::KittiReadReport report;
  auto objects = metrics::parse_kitti_tracking(in, path.string(), report);
  if (in.bad()) throw IoError("cannot read " + path.string());
  skipped += report.skipped;
  problems.insert(problems.end(), report.problems.begin(), report.problems.end());
  return objects;
}

// Seqmap lines as in the devkit: "0000 empty 000000 000153".
std::vector<std::pair<std::string, int>> read_seqmap(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open " + path.string());
  std::vector<std::pair<std::string, int>> out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string seq, empty;
    long first = 0, last = 0;
    if (!(ss >> seq)) continue;
    if (!(ss >> empty >> first >> last) || last < first) {
      throw IoError(path.string() + ":" + std::to_string(line_no) + ": expected 'SEQ empty FIRST LAST'");
    }
    char name[32];
    std::snprintf(name, sizeof name, "%04d", std::atoi(seq.c_str()));
    out.emplace_back(name, static_cast<int>(last - first + 1));
  }
  return out;
}

int run_kitti(const EvalOptions& o) {
  if (o.labels_dir.empty() || o.results_dir.empty()) throw ConfigError("eval --kitti needs --labels DIR and --results DIR");
  const fs::path labels_dir(o.labels_dir), results_dir(o.results_dir);
  if (!fs::is_directory(labels_dir)) throw IoError("not a directory: " + labels_dir.string());
  if (!fs::is_directory(results_dir)) throw IoError("not a directory: " + results_dir.string());

  std::vector<std::pair<std::string, int>> seqs;  // name, frames (0 = from data)
  if (!o.seqmap_path.empty()) {
    seqs = read_seqmap(o.seqmap_path);
  } else if (!o.sequences.empty()) {
    for (const std::string& s : o.sequences) seqs.emplace_back(s, 0);
  } else {
    for (const auto& entry : fs::directory_iterator(labels_dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".txt") seqs.emplace_back(entry.path().stem().string(), 0);
    }
    std::sort(seqs.begin(), seqs.end());
  }
  if (seqs.empty()) throw IoError("no label files (*.txt) in " + labels_dir.string());

  std::vector<metrics::KittiSequence> data;
  std::size_t skipped_labels = 0, skipped_results = 0;
  std::vector<std::string> problems;
  for (const auto& [name, frames] : seqs) {
    metrics::KittiSequence s;
    s.name = name;
    s.num_frames = frames;
    s.labels = read_kitti_file(labels_dir / (name + ".txt"), skipped_labels, problems);
    const fs::path result_file = results_dir / (name + ".txt");
    if (!fs::exists(result_file)) throw IoError("missing result file " + result_file.string() + " (one per label sequence)");
    s.results = read_kitti_file(result_file, skipped_results, problems);
    data.push_back(std::move(s));
  }

  metrics::KittiEvalConfig config;
  config.object_class = o.object_class;
  config.use_3d_iou = !o.kitti_2d;
  config.min_iou = o.min_iou >= 0 ? o.min_iou : (o.kitti_2d ? 0.5 : 0.25);
  config.ab3dmot_side_effects = !o.independent_passes;
  config.num_sample_points = o.recall_points;
  const metrics::KittiEvalResult r = metrics::evaluate_kitti(data, config);

  if (!o.quiet) {
    std::printf("KITTI tracking evaluation: %zu sequences, class %s, %s IoU >= %.2f\n", r.sequences,
                config.object_class.c_str(), config.use_3d_iou ? "3D" : "2D", config.min_iou);
    if (skipped_labels + skipped_results > 0) {
      std::printf("skipped lines: %zu labels, %zu results\n", skipped_labels, skipped_results);
      for (const std::string& p : problems) std::printf("  %s\n", p.c_str());
    }
    if (r.duplicate_results > 0) std::printf("result rows skipped as duplicate (frame, id): %zu\n", r.duplicate_results);
    std::printf("  sAMOTA   AMOTA   AMOTP\n  %6.2f  %6.2f  %6.2f\n", 100 * r.samota, 100 * r.amota, 100 * r.amotp);
    const auto print = [](const char* title, const metrics::KittiClearMot& m) {
      std::printf("%s (score threshold %g)\n", title, m.score_threshold);
      std::printf("  %7s %7s %7s %6s %6s %5s %5s %6s %6s %6s %6s %6s\n", "sMOTA", "MOTA", "MOTP", "MT", "ML", "IDS",
                  "FRAG", "Prec", "Recall", "TP", "FP", "FN");
      std::printf("  %7.2f %7.2f %7.2f %6.2f %6.2f %5lld %5lld %6.2f %6.2f %6lld %6lld %6lld\n", 100 * m.smota,
                  100 * m.mota, 100 * m.motp, 100 * m.mt, 100 * m.ml, static_cast<long long>(m.id_switches),
                  static_cast<long long>(m.fragmentations), 100 * m.precision, 100 * m.recall,
                  static_cast<long long>(m.tp), static_cast<long long>(m.fp), static_cast<long long>(m.fn));
    };
    print("best MOTA over the sweep", r.best);
    print("all results", r.all);
  }

  json doc;
  doc["mode"] = "kitti";
  doc["labels"] = labels_dir.string();
  doc["results"] = results_dir.string();
  doc["config"] = {{"class", config.object_class},       {"iou", config.use_3d_iou ? "3d" : "2d"},
                   {"min_iou", config.min_iou},          {"min_height_px", config.min_height_px},
                   {"max_occlusion", config.max_occlusion}, {"max_truncation", config.max_truncation},
                   {"dontcare_min_overlap", config.dontcare_min_overlap},
                   {"num_sample_points", config.num_sample_points},
                   {"ab3dmot_side_effects", config.ab3dmot_side_effects}};
  json names = json::array();
  for (const auto& s : data) names.push_back(s.name);
  doc["sequences"] = names;
  doc["sAMOTA"] = number(r.samota);
  doc["AMOTA"] = number(r.amota);
  doc["AMOTP"] = number(r.amotp);
  doc["best"] = to_json(r.best);
  doc["all"] = to_json(r.all);
  json sweep = json::array();
  for (const auto& m : r.sweep) sweep.push_back(to_json(m));
  doc["sweep"] = sweep;
  doc["skipped_label_lines"] = skipped_labels;
  doc["skipped_result_lines"] = skipped_results;
  doc["duplicate_result_rows"] = r.duplicate_results;
  doc["problems"] = problems;
  const fs::path out = o.out_path.empty() ? results_dir / ("eval_kitti_" + config.object_class + ".json") : fs::path(o.out_path);
  write_json(doc, out);
  if (!o.quiet) std::printf("wrote %s\n", out.string().c_str());
  return exit_code::kOk;
}

// ---------------------------------------------------------------- table ---

json to_json(const metrics::ErrorStats& e) {
  return json{{"matches", e.count},
              {"position_rmse_m", e.position_rmse_m},
              {"position_mean_m", e.position_mean_m},
              {"speed_rmse_mps", e.speed_rmse_mps},
              {"heading_rmse_deg", e.heading_rmse_deg}};
}

void print_problems(const char* what, std::size_t skipped, const std::vector<std::string>& problems) {
  if (skipped == 0) return;
  std::printf("%s: %zu rows skipped as malformed\n", what, skipped);
  for (const std::string& p : problems) std::printf("  %s\n", p.c_str());
}

int run_table(const EvalOptions& o) {
  if (o.truth_path.empty() || o.tracks_path.empty()) throw ConfigError("eval needs --truth GT.csv and --tracks TRACKS.csv (or --kitti)");
  metrics::TrackEvalConfig config;
  if (o.match == "center") {
    config.match = metrics::MatchMetric::kCenterDistance;
  } else if (o.match == "iou") {
    config.match = metrics::MatchMetric::kBevIou;
  } else {
    throw ConfigError("--match must be 'center' or 'iou', not '" + o.match + "'");
  }
  if (!(o.gate_m > 0)) throw ConfigError("--gate-m must be > 0");
  if (!(o.min_bev_iou > 0 && o.min_bev_iou <= 1)) throw ConfigError("--min-bev-iou must be in (0, 1]");
  if (!(o.time_tolerance_s >= 0)) throw ConfigError("--time-tolerance-s must be >= 0");
  if (!(o.max_range_m >= 0)) throw ConfigError("--max-range must be >= 0");
  if (o.frames == "truth") {
    config.frames = metrics::FrameSelection::kAllTruthFrames;
  } else if (o.frames == "tracks") {
    config.frames = metrics::FrameSelection::kTrackTicks;
  } else {
    throw ConfigError("--frames must be 'truth' or 'tracks', not '" + o.frames + "'");
  }
  if (!metrics::parse_class_group(o.classes, config.classes)) {
    throw ConfigError("--classes must be 'all', 'vehicles' or 'persons', not '" + o.classes + "'");
  }
  config.max_center_distance_m = o.gate_m;
  config.min_bev_iou = o.min_bev_iou;
  config.time_tolerance_ns = from_seconds(o.time_tolerance_s);
  config.max_range_m = o.max_range_m;
  config.range_bin_edges_m = o.range_bins_m;
  config.skip_tentative = o.skip_tentative;

  std::ifstream truth_in(o.truth_path);
  if (!truth_in) throw IoError("cannot open " + o.truth_path);
  metrics::GroundTruthReadReport truth_report;
  auto truth = metrics::read_ground_truth_csv(truth_in, o.truth_path, truth_report);
  if (!truth) throw IoError(truth.status().message());
  metrics::mark_sparse_truth_dont_care(truth.value(), o.min_points);
  std::ifstream tracks_in(o.tracks_path);
  if (!tracks_in) throw IoError("cannot open " + o.tracks_path);
  output::ReadReport tracks_report;
  auto tracks = output::read_table(tracks_in, o.tracks_path, tracks_report);
  if (!tracks) throw IoError(tracks.status().message());

  std::vector<metrics::TrackMatch> matches;
  const metrics::TrackEvalResult r = metrics::evaluate_tracks(*truth, *tracks, config, &matches);

  if (!o.quiet) {
    std::printf("Tracking evaluation: %s vs %s\n", o.tracks_path.c_str(), o.truth_path.c_str());
    std::printf("classes: %s, match: %s, frames: %s, time tolerance %.3f s, max range %s\n", o.classes.c_str(),
                config.match == metrics::MatchMetric::kCenterDistance ? ("centre distance <= " + std::to_string(o.gate_m) + " m").c_str()
                                                                      : ("BEV IoU >= " + std::to_string(o.min_bev_iou)).c_str(),
                o.frames.c_str(), o.time_tolerance_s, o.max_range_m > 0 ? (std::to_string(o.max_range_m) + " m").c_str() : "none");
    print_problems("truth", truth_report.skipped, truth_report.problems);
    print_problems("tracks", tracks_report.skipped, tracks_report.problems);
    if (r.track_rows_outside_frames > 0) std::printf("track rows with no truth tick within the tolerance: %lld\n", static_cast<long long>(r.track_rows_outside_frames));
    if (r.duplicate_rows > 0) std::printf("duplicate (tick, id) rows skipped: %lld\n", static_cast<long long>(r.duplicate_rows));
    std::printf("  %7s %7s %6s %6s %6s %7s %7s %7s %6s %6s %6s %6s\n", "MOTA", "MOTP", "HOTA", "DetA", "AssA", "GT", "FP", "FN", "IDS", "FRAG", "MT", "ML");
    std::printf("  %7.2f %7.3f %6.2f %6.2f %6.2f %7lld %7lld %7lld %6lld %6lld %6lld %6lld\n", 100 * r.mota, r.motp,
                100 * r.hota.hota, 100 * r.hota.deta, 100 * r.hota.assa, static_cast<long long>(r.gt_objects),
                static_cast<long long>(r.fp), static_cast<long long>(r.fn), static_cast<long long>(r.id_switches),
                static_cast<long long>(r.fragmentations), static_cast<long long>(r.mostly_tracked), static_cast<long long>(r.mostly_lost));
    std::printf("  IDF1 %.2f (IDP %.2f, IDR %.2f)\n", 100 * r.idf1, 100 * r.idp, 100 * r.idr);
    std::printf("  MOTP unit: %s; GT trajectories %lld (PT %lld), track ids %lld\n",
                config.match == metrics::MatchMetric::kCenterDistance ? "m (mean centre distance)" : "mean BEV IoU",
                static_cast<long long>(r.gt_trajectories), static_cast<long long>(r.partially_tracked),
                static_cast<long long>(r.tracker_trajectories));
    std::printf("  %-13s %7s %7s %7s %7s %7s %9s %9s %9s\n", "range [m]", "GT", "TP", "FN", "FP", "recall", "pos RMSE", "spd RMSE", "hdg RMSE");
    const auto row = [](const std::string& label, std::int64_t gt, std::int64_t tp, std::int64_t fn, std::int64_t fp, double recall, const metrics::ErrorStats& e) {
      std::printf("  %-13s %7lld %7lld %7lld %7lld %7.3f %9.3f %9.3f %9.2f\n", label.c_str(), static_cast<long long>(gt), static_cast<long long>(tp),
                  static_cast<long long>(fn), static_cast<long long>(fp), recall, e.position_rmse_m, e.speed_rmse_mps, e.heading_rmse_deg);
    };
    for (const auto& b : r.range_bins) {
      char label[64];
      if (std::isinf(b.max_m)) {
        std::snprintf(label, sizeof label, ">= %g", b.min_m);
      } else {
        std::snprintf(label, sizeof label, "%g - %g", b.min_m, b.max_m);
      }
      row(label, b.gt, b.tp, b.fn, b.fp, b.recall, b.errors);
    }
    row("all", r.gt_objects, r.tp, r.fn, r.fp, r.recall, r.errors);
    std::printf("  RMSE units: position m, speed m/s, heading deg\n");
  }
  // A table with both vehicles and people in its truth: each group on its own as well.
  json groups = json::object();
  const bool has_persons = std::any_of(truth->begin(), truth->end(), [](const metrics::GroundTruthRow& g) {
    return metrics::in_group(metrics::ClassGroup::kPersons, g.object_class);
  });
  if (has_persons) {
    for (const metrics::ClassGroup g : {metrics::ClassGroup::kVehicles, metrics::ClassGroup::kPersons}) {
      metrics::TrackEvalConfig group_config = config;
      group_config.classes = g;
      const metrics::TrackEvalResult gr = g == config.classes ? r : metrics::evaluate_tracks(*truth, *tracks, group_config);
      groups[metrics::class_group_name(g)] = {
          {"GT", gr.gt_objects}, {"TP", gr.tp}, {"FP", gr.fp}, {"FN", gr.fn}, {"id_switches", gr.id_switches},
          {"MOTA", number(gr.mota)}, {"HOTA", gr.hota.hota}, {"recall", gr.recall}, {"precision", gr.precision},
          {"gt_trajectories", gr.gt_trajectories}, {"errors", to_json(gr.errors)}};
      if (!o.quiet) {
        std::printf("  %-8s GT %lld, recall %.3f, precision %.3f, MOTA %.2f, IDS %lld, position RMSE %.3f m\n",
                    metrics::class_group_name(g), static_cast<long long>(gr.gt_objects), gr.recall, gr.precision,
                    100 * gr.mota, static_cast<long long>(gr.id_switches), gr.errors.position_rmse_m);
      }
    }
  }
  // Physical plausibility of the tracks, next to the truth's own (a real hard brake is in both).
  std::vector<output::OutputRow> truth_rows;
  truth_rows.reserve(truth->size());
  for (const metrics::GroundTruthRow& g : *truth) truth_rows.push_back(metrics::as_output_row(g));
  const postprocess::Plausibility tracks_plausibility = postprocess::measure_plausibility(*tracks);
  const postprocess::Plausibility truth_plausibility = postprocess::measure_plausibility(truth_rows);
  if (!o.quiet) {
    std::printf("  plausibility tracks %s\n", postprocess::plausibility_summary(tracks_plausibility).c_str());
    std::printf("  plausibility truth  %s\n", postprocess::plausibility_summary(truth_plausibility).c_str());
  }

  json doc;
  doc["mode"] = "table";
  doc["truth"] = o.truth_path;
  doc["tracks"] = o.tracks_path;
  doc["config"] = {{"match", o.match}, {"gate_m", o.gate_m}, {"min_bev_iou", o.min_bev_iou},
                   {"time_tolerance_s", o.time_tolerance_s}, {"frames", o.frames},
                   {"max_range_m", o.max_range_m}, {"range_bins_m", config.range_bin_edges_m},
                   {"skip_tentative", o.skip_tentative}, {"min_points", o.min_points}, {"classes", o.classes}};
  doc["MOTA"] = number(r.mota);
  doc["MOTP"] = number(r.motp);
  doc["MOTP_unit"] = config.match == metrics::MatchMetric::kCenterDistance ? "m" : "bev_iou";
  doc["HOTA"] = r.hota.hota;
  doc["DetA"] = r.hota.deta;
  doc["AssA"] = r.hota.assa;
  doc["LocA"] = r.hota.loca;
  doc["HOTA_alpha"] = {{"alpha", r.hota.alphas}, {"HOTA", r.hota.hota_per_alpha}, {"DetA", r.hota.deta_per_alpha}, {"AssA", r.hota.assa_per_alpha}};
  doc["IDF1"] = r.idf1;
  doc["IDP"] = r.idp;
  doc["IDR"] = r.idr;
  doc["IDTP"] = r.idtp;
  doc["IDFP"] = r.idfp;
  doc["IDFN"] = r.idfn;
  doc["precision"] = r.precision;
  doc["recall"] = r.recall;
  doc["frames"] = r.frames;
  doc["GT"] = r.gt_objects;
  doc["TP"] = r.tp;
  doc["FP"] = r.fp;
  doc["FN"] = r.fn;
  doc["id_switches"] = r.id_switches;
  doc["fragmentations"] = r.fragmentations;
  json switches = json::array();
  for (const auto& e : metrics::id_switch_events(matches)) {
    switches.push_back({{"time_s", to_seconds(e.time_ns)},
                        {"truth_id", e.truth_id},
                        {"from_track", e.from_track_id},
                        {"to_track", e.to_track_id}});
  }
  doc["id_switch_events"] = switches;
  doc["mostly_tracked"] = r.mostly_tracked;
  doc["partially_tracked"] = r.partially_tracked;
  doc["mostly_lost"] = r.mostly_lost;
  doc["gt_trajectories"] = r.gt_trajectories;
  doc["tracker_trajectories"] = r.tracker_trajectories;
  doc["tracker_objects"] = r.tracker_objects;
  doc["dont_care_gt"] = r.dont_care_gt;
  doc["dont_care_tracker"] = r.dont_care_tracker;
  doc["errors"] = to_json(r.errors);
  json bins = json::array();
  for (const auto& b : r.range_bins) {
    bins.push_back({{"min_m", b.min_m}, {"max_m", number(b.max_m)}, {"GT", b.gt}, {"TP", b.tp}, {"FN", b.fn}, {"FP", b.fp},
                    {"recall", b.recall}, {"precision", b.precision}, {"errors", to_json(b.errors)}});
  }
  doc["range_bins"] = bins;
  if (has_persons) doc["class_groups"] = groups;
  doc["plausibility"] = {{"tracks", json::parse(postprocess::plausibility_to_json(tracks_plausibility))},
                         {"truth", json::parse(postprocess::plausibility_to_json(truth_plausibility))}};
  doc["input"] = {{"truth_rows", truth_report.rows}, {"truth_rows_skipped", truth_report.skipped},
                  {"track_rows", tracks_report.rows}, {"track_rows_skipped", tracks_report.skipped},
                  {"track_rows_outside_frames", r.track_rows_outside_frames}, {"duplicate_rows", r.duplicate_rows},
                  {"problems_truth", truth_report.problems}, {"problems_tracks", tracks_report.problems}};
  if (!o.map_path.empty()) {
    // Turn movements per approach: the truth's passages through the map's junctions against the table's.
    worldmodel::MapFileOptions map_options;
    map_options.frame = origin_frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m, o.frame_kind);
    const worldmodel::MapFile loaded = worldmodel::load_map_file(o.map_path, map_options);
    const worldmodel::WorldModel world(loaded.map);
    const worldmodel::Junctions junctions(world);
    const TurnCounts turns = count_turns(world, junctions, *truth, *tracks);
    if (!o.quiet) {
      std::printf("  turn movements per approach (%s): %zu of %zu observable truth passages counted in their "
                  "approach and turn (%.1f %%), %zu counted too many, %zu truth passages not observable\n",
                  o.map_path.c_str(), turns.counted, turns.truth_passages, 100 * turns.accuracy(), turns.overcounted,
                  turns.truth_unobservable);
      std::printf("  %-22s %-9s %6s %6s\n", "approach lanelet", "turn", "truth", "tracks");
      for (const TurnCountCell& c : turns.cells) {
        std::printf("  %-22lld %-9s %6zu %6zu\n", static_cast<long long>(c.approach), worldmodel::turn_name(c.turn),
                    c.truth, c.tracks);
      }
    }
    doc["turn_movements"] = to_json(turns);
  }
  fs::path out;
  if (o.out_path.empty()) {
    const fs::path tracks_path(o.tracks_path);
    out = tracks_path.parent_path() / (tracks_path.stem().string() + "_eval.json");
  } else {
    out = o.out_path;
  }
  write_json(doc, out);
  if (!o.quiet) std::printf("wrote %s\n", out.string().c_str());
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_eval_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("eval", "evaluate tracks against ground truth (tables or KITTI)");
  auto o = std::make_shared<EvalOptions>();
  cmd->add_option("--truth", o->truth_path, "ground-truth CSV of a simulated drive");
  cmd->add_option("--tracks", o->tracks_path, "output table (CSV) to evaluate");
  cmd->add_option("--max-range", o->max_range_m, "ignore objects farther than M from the reference [m]; 0 = all")
      ->check(app::finite_number(0.0, 1e5));
  cmd->add_option("--match", o->match, "association: center (centre distance, default) or iou (BEV IoU)");
  cmd->add_option("--gate-m", o->gate_m, "centre-distance gate and HOTA zero-similarity distance [m] (default 2)")
      ->check(app::finite_above(0.0, 1e3));
  cmd->add_option("--min-bev-iou", o->min_bev_iou, "BEV IoU gate with --match iou (default 0.3)")
      ->check(app::finite_above(0.0, 1.0));
  cmd->add_option("--time-tolerance-s", o->time_tolerance_s, "an output row belongs to the nearest truth tick within this [s] (default 0.005)")
      ->check(app::finite_above(0.0, 10.0));
  cmd->add_option("--frames", o->frames, "evaluated ticks: truth (every truth tick, default) or tracks (ticks with output rows)");
  cmd->add_option("--range-bins", o->range_bins_m, "lower edges of the range bins [m], e.g. 0,20,40 (last bin open)")->delimiter(',')
      ->check(app::finite_number(0.0, 1e5));
  cmd->add_option("--classes", o->classes,
                  "counted objects: all (default), vehicles (car, truck, unknown) or persons (pedestrians, "
                  "cyclists); a truth with people reports both groups as well");
  cmd->add_flag("--skip-tentative", o->skip_tentative, "drop output rows whose status is tentative");
  cmd->add_option("--min-points", o->min_points,
                  "simulator truth (visible_by): vehicles whose best agent had fewer LiDAR returns are don't care "
                  "(default 0: any return counts)")
      ->check(app::integer_in(0, 1000000));
  cmd->add_option("--map", o->map_path,
                  "Lanelet2 or OpenDRIVE map: also count turn movements per approach (truth vs tracks)");
  add_origin_options(*cmd, o->origin_lat_deg, o->origin_lon_deg, o->origin_alt_m,
                     {"--map: map frame origin latitude [deg] (default: the map's own frame)",
                      "--map: map frame origin longitude [deg]", "--map: map frame origin altitude [m] (default 0)"});
  app::add_enum_option(*cmd, "--frame", o->frame_kind, app::kMapFrameKindNames,
                       "--map: map frame kind with --origin-*: utm (default) or local_enu");
  cmd->add_flag("--kitti", o->kitti, "KITTI tracking protocol (AB3DMOT evaluation) on --labels / --results");
  cmd->add_option("--labels", o->labels_dir, "KITTI label_02 directory (one SEQ.txt per sequence)");
  cmd->add_option("--results", o->results_dir, "KITTI results directory (SEQ.txt with scores)");
  cmd->add_option("--seqmap", o->seqmap_path, "KITTI seqmap ('SEQ empty FIRST LAST' lines); sets sequences and frame counts");
  cmd->add_option("--sequences", o->sequences, "sequence names to evaluate (default: every label file)")->delimiter(',');
  cmd->add_option("--class", o->object_class, "KITTI class: car, pedestrian, cyclist");
  cmd->add_flag("--kitti-2d", o->kitti_2d, "use 2D image IoU instead of 3D IoU");
  cmd->add_option("--min-iou", o->min_iou, "association IoU threshold (default 0.25 3D, 0.5 2D)")
      ->check(app::finite_above(0.0, 1.0));
  cmd->add_flag("--independent-passes", o->independent_passes,
                "evaluate each sweep pass independently (no AB3DMOT side effects: sticky 'matched' flag, re-averaged scores)");
  cmd->add_option("--recall-points", o->recall_points,
                  "sAMOTA's recall levels k / (N - 1) (default 41, AB3DMOT's; a finer grid, e.g. 401, gives a "
                  "smoother sAMOTA for comparing trackers)")
      ->check(app::integer_in(2, 100000));
  cmd->add_option("--out", o->out_path, "JSON output file (default: next to the tracks / results)");
  cmd->add_flag("-q,--quiet", o->quiet, "do not print the table");
  return [o]() -> int {
    if (o->kitti) return run_kitti(*o);
    return run_table(*o);
  };
}

}  // namespace cooptraj::fusion
