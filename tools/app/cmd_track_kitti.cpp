// `fusion_server track-kitti`: the tracker core on the KITTI tracking benchmark.
//
// For every <seq>.txt in --detections (AB3DMOT PointRCNN format), reads
// <calib>/<seq>.txt, converts each camera box to the Velodyne (vehicle) frame,
// runs one Tracker per sequence (frames at a fixed period) and writes
// <out>/<seq>.txt in the KITTI tracking result format, in camera coordinates,
// with the 2D box of the associated detection passed through.

#include "cmd_track_kitti.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/tracking/kitti.hpp"
#include "cooptraj/tracking/tracker.hpp"

namespace cooptraj::fusion {

/// What the runner does around the tracker.
struct KittiRunConfig {
  DurationNs frame_period_ns = 100 * kNsPerMs;  ///< KITTI frame spacing [ns] (10 Hz)
  bool score_is_logit = true;                   ///< detector scores are logits: apply the logistic function
  bool report_coasting = true;                  ///< also write confirmed tracks not seen in this frame
  DurationNs report_coasting_max_ns = 500 * kNsPerMs;  ///< ... while unseen for at most this long [ns]
  double image_width_px = 1242;                 ///< image 2 size, to clip projected boxes of coasting tracks [px]
  double image_height_px = 375;                 ///< [px]
  double min_visible_fraction = 0.5;            ///< a coasting track whose projected box is less inside the image is not written
  bool report_tentative = true;                 ///< also write tentative tracks
  /// ... with their score times this: a track not yet confirmed is less sure
  /// than its box; low, it is left out at the high score thresholds of the
  /// sAMOTA sweep and adds recall at the low ones [-]
  double tentative_score_scale = 0.5;
};

/// The whole track-kitti configuration file.
struct TrackKittiConfig {
  tracking::TrackerConfig tracker;
  KittiRunConfig kitti;
};

void bind(config::Node& n, KittiRunConfig& c) {
  n.optional_duration("frame_period", c.frame_period_ns);
  if (c.frame_period_ns <= 0) n.fail("frame_period", "must be > 0");
  n.optional("score_is_logit", c.score_is_logit);
  n.optional("report_coasting", c.report_coasting);
  n.optional("report_tentative", c.report_tentative);
  n.optional("tentative_score_scale", c.tentative_score_scale, config::Range{0.0, 1.0});
  n.optional_duration("report_coasting_max", c.report_coasting_max_ns);
  n.optional("image_width_px", c.image_width_px, config::greater_than(0.0));
  n.optional("image_height_px", c.image_height_px, config::greater_than(0.0));
  n.optional("min_visible_fraction", c.min_visible_fraction, config::Range{0.0, 1.0});
}

void bind(config::Node& n, TrackKittiConfig& c) {
  n.optional("tracker", c.tracker);
  n.optional("kitti", c.kitti);
}

/// The built-in KITTI configuration (same values as deploy/config/tracker_kitti.yaml),
/// used when no --config is given.
TrackKittiConfig kitti_default_config() {
  TrackKittiConfig c;
  c.tracker = tracking::kitti::tuned_tracker_config();
  return c;
}

namespace {

struct SequenceSummary {
  std::size_t frames = 0;
  std::size_t detections = 0;
  std::size_t bad_lines = 0;
  std::size_t rows = 0;
  std::uint64_t tracks = 0;
  std::uint64_t invalid = 0;
};

tracking::kitti::Calibration read_calibration(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open calibration file '" + path.string() + "'");
  Result<tracking::kitti::Calibration> calib = tracking::kitti::parse_calibration(in);
  if (!calib) throw IoError("bad calibration file '" + path.string() + "': " + calib.status().message());
  return *calib;
}

/// Clips a projected box to the image; false when too little of it is inside.
bool clip_to_image(Eigen::Vector4d& bbox, const KittiRunConfig& c) {
  const double full = (bbox[2] - bbox[0]) * (bbox[3] - bbox[1]);
  Eigen::Vector4d clipped(std::clamp(bbox[0], 0.0, c.image_width_px), std::clamp(bbox[1], 0.0, c.image_height_px),
                          std::clamp(bbox[2], 0.0, c.image_width_px), std::clamp(bbox[3], 0.0, c.image_height_px));
  const double inside = (clipped[2] - clipped[0]) * (clipped[3] - clipped[1]);
  if (!(full > 0.0) || inside < c.min_visible_fraction * full) return false;
  bbox = clipped;
  return true;
}

ObjectClass class_of(int type) {
  switch (type) {
    case 1: return ObjectClass::kPedestrian;
    case 2: return ObjectClass::kCar;
    case 3: return ObjectClass::kCyclist;
    default: return ObjectClass::kUnknown;
  }
}

SequenceSummary run_sequence(const std::filesystem::path& detection_path, const std::filesystem::path& calib_path,
                             const std::filesystem::path& out_path, const TrackKittiConfig& config) {
  namespace kitti = tracking::kitti;
  const kitti::Calibration calib = read_calibration(calib_path);
  std::ifstream in(detection_path);
  if (!in) throw IoError("cannot open detection file '" + detection_path.string() + "'");
  kitti::PointRcnnFile file = kitti::parse_pointrcnn(in);
  if (in.bad()) throw IoError("read error in '" + detection_path.string() + "'");
  for (const std::string& e : file.errors) std::cerr << detection_path.string() << ": skipped " << e << "\n";
  if (file.bad_lines > file.errors.size()) {
    std::cerr << detection_path.string() << ": skipped " << file.bad_lines - file.errors.size()
              << " more bad lines\n";
  }
  std::stable_sort(file.detections.begin(), file.detections.end(),
                   [](const auto& a, const auto& b) { return a.frame < b.frame; });

  std::ofstream out(out_path);
  if (!out) throw IoError("cannot write '" + out_path.string() + "'");

  SequenceSummary summary;
  summary.detections = file.detections.size();
  summary.bad_lines = file.bad_lines;
  tracking::Tracker tracker(config.tracker);
  tracking::DetectionBatch batch;
  std::vector<const kitti::PointRcnnDetection*> source;
  const int last_frame = file.detections.empty() ? -1 : file.detections.back().frame;
  std::size_t next = 0;
  for (int frame = 0; frame <= last_frame; ++frame) {
    batch.stamp_ns = static_cast<TimestampNs>(frame + 1) * config.kitti.frame_period_ns;
    batch.detections.clear();
    source.clear();
    for (; next < file.detections.size() && file.detections[next].frame == frame; ++next) {
      const kitti::PointRcnnDetection& d = file.detections[next];
      tracking::Detection det =
          kitti::to_vehicle(kitti::CameraBox{d.x, d.y, d.z, d.h, d.w, d.l, d.rotation_y}, calib);
      const double s = config.kitti.score_is_logit ? 1.0 / (1.0 + std::exp(-d.score)) : d.score;
      det.score = static_cast<float>(s);
      det.object_class = class_of(d.type);
      batch.detections.push_back(std::move(det));
      source.push_back(&d);
    }
    if (Status s = tracker.update(batch); !s) {
      std::cerr << detection_path.string() << ": frame " << frame << ": " << s.to_string() << "\n";
      continue;
    }
    ++summary.frames;
    for (const tracking::Track& t : tracker.tracks()) {
      const bool seen = t.detection_index >= 0;
      const bool report = seen ? (t.status == TrackStatus::kConfirmed || config.kitti.report_tentative)
                               : (t.status == TrackStatus::kCoasting && config.kitti.report_coasting &&
                                  t.time_since_update_ns <= config.kitti.report_coasting_max_ns);
      if (!report) continue;
      const kitti::CameraBox box = kitti::to_camera(t.x, t.y, t.z, t.length, t.width, t.height, t.heading, calib);
      Eigen::Vector4d bbox;
      if (seen) {
        const auto* d = source[static_cast<std::size_t>(t.detection_index)];
        bbox = Eigen::Vector4d(d->x1, d->y1, d->x2, d->y2);
      } else if (!kitti::project_to_image(box, calib, bbox) || !clip_to_image(bbox, config.kitti)) {
        continue;
      }
      const double score = t.status == TrackStatus::kTentative ? config.kitti.tentative_score_scale * t.score : t.score;
      out << kitti::format_result_line(frame, t.id, "Car", kitti::observation_angle(box), bbox, box, score) << '\n';
      ++summary.rows;
    }
  }
  summary.tracks = tracker.stats().tracks_born;
  summary.invalid = tracker.stats().invalid_detections;
  out.flush();
  if (!out) throw IoError("write error on '" + out_path.string() + "'");
  return summary;
}

}  // namespace

app::SubcommandAction add_track_kitti_command(CLI::App& parent) {
  struct Options {
    std::string detections;
    std::string out;
    std::string config_path;
    std::string calib;
    std::vector<std::string> overrides;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = parent.add_subcommand("track-kitti", "run the tracker on KITTI PointRCNN detections");
  cmd->add_option("--detections", options->detections, "folder of PointRCNN detection files <seq>.txt")->required();
  cmd->add_option("--out", options->out, "folder for the KITTI tracking result files")->required();
  cmd->add_option("-c,--config", options->config_path, "YAML file with 'tracker' and 'kitti' sections");
  cmd->add_option("--calib", options->calib, "calibration folder (default: 'calib' beside the detections folder)");
  cmd->add_option("-s,--set", options->overrides, "override a config key, e.g. --set tracker.max_distance_m=2.5");
  return [options]() -> int {
    TrackKittiConfig config = kitti_default_config();
    if (!options->config_path.empty()) {
      config = config::load_file<TrackKittiConfig>(options->config_path, {}, options->overrides);
    } else if (!options->overrides.empty()) {
      throw ConfigError("--set needs --config");
    }
    tracking::validate(config.tracker);
    namespace fs = std::filesystem;
    const fs::path det_dir(options->detections);
    if (!fs::is_directory(det_dir)) throw IoError("detections folder '" + det_dir.string() + "' does not exist");
    fs::path calib_dir = options->calib.empty() ? fs::absolute(det_dir).lexically_normal().parent_path() / "calib"
                                                : fs::path(options->calib);
    if (options->calib.empty() && det_dir.filename().empty()) {
      calib_dir = fs::absolute(det_dir).lexically_normal().parent_path().parent_path() / "calib";
    }
    if (!fs::is_directory(calib_dir)) throw IoError("calibration folder '" + calib_dir.string() + "' does not exist");
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(det_dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".txt") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw IoError("no <seq>.txt detection files in '" + det_dir.string() + "'");
    for (const fs::path& f : files) {  // fail before writing anything
      if (!fs::is_regular_file(calib_dir / f.filename())) {
        throw IoError("no calibration file '" + (calib_dir / f.filename()).string() + "' for '" + f.string() + "'");
      }
    }
    app::make_output_folder(options->out, "--out");
    SequenceSummary total;
    for (const fs::path& f : files) {
      const SequenceSummary s =
          run_sequence(f, calib_dir / f.filename(), fs::path(options->out) / f.filename(), config);
      std::cout << f.stem().string() << ": " << s.frames << " frames, " << s.detections << " detections ("
                << s.bad_lines << " bad lines, " << s.invalid << " invalid boxes), " << s.tracks << " tracks, "
                << s.rows << " result rows\n";
      total.frames += s.frames;
      total.rows += s.rows;
      total.bad_lines += s.bad_lines;
    }
    std::cout << "track-kitti: " << files.size() << " sequences, " << total.frames << " frames, " << total.rows
              << " rows, " << total.bad_lines << " bad lines -> " << options->out << "\n";
    return exit_code::kOk;
  };
}

}  // namespace cooptraj::fusion
