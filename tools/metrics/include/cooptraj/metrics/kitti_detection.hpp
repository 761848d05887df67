#pragma once
/// @file kitti_detection.hpp
/// Accuracy of a LiDAR detector on KITTI object frames (label_2 + calib +
/// velodyne), in bird's-eye view, per class group.
///
/// Protocol, per frame:
///  - Labels are in the rectified camera frame (bottom centre, rotation_y);
///    they are brought to the Velodyne frame with R0_rect and Tr_velo_to_cam
///    (tracking::kitti::to_vehicle). KITTI labels only what the front camera
///    sees, so a label counts only when its centre projects into image 2
///    (P2, image size from the config).
///  - A label of a group's types (vehicles: Car, Van; pedestrians + cyclists:
///    Pedestrian, Cyclist) must be found when, besides lying in the view, it is
///    within `max_range_m` (BEV distance from the LiDAR), its occlusion is at
///    most `max_occlusion` and at least `min_points` LiDAR points lie inside
///    its box. A group label that fails a filter, and every label of the
///    group's ignored types (vehicles: Truck, Tram, Misc; pedestrians +
///    cyclists: Person_sitting, Misc), is an ignore region.
///  - Detections of a group are the boxes whose label is one of the group's
///    detection labels (vehicles: car, truck; pedestrians + cyclists:
///    pedestrian, cyclist); unknown boxes claim no class and are not scored.
///  - Strict matching at a BEV IoU threshold follows the KITTI devkit: each
///    label to be found takes, among the unassigned detections with IoU >= the
///    threshold, the one of highest score (a true positive); an ignore region
///    does the same and the detection it takes is ignored. An unmatched
///    detection is ignored when its centre lies outside the view or beyond
///    `max_range_m`, when more than `ignore_overlap` of its footprint lies in an
///    ignore region, or when more than `ignore_overlap` of its image box
///    (projected with P2) lies in a DontCare box; otherwise it is a false
///    positive.
///  - Recall and precision use every detection (the detector's operating
///    point). AP sweeps the detections' scores over all frames: precision is
///    interpolated (the highest precision at a recall >= r) and averaged over
///    11 recall levels {0, 0.1, ..., 1} (the devkit's old metric) and over 40
///    levels {1/40, ..., 1} (its current one).
///  - Loose matching: one-to-one, nearest centres first, BEV centre distance
///    below `loose_distance_m`; loose recall, and the centre and yaw errors of
///    these matches (yaw modulo 180 deg: a box's heading has no front).

#include <array>
#include <cstdint>
#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/kitti.hpp"
#include "cooptraj/tracking/kitti.hpp"

namespace cooptraj::metrics {

/// A class group: which label types must be found and which detection labels claim them.
struct KittiClassGroup {
  std::string name;                          ///< e.g. "vehicles"
  std::vector<std::string> label_types;      ///< KITTI types, e.g. Car, Van
  std::vector<std::string> detection_labels; ///< detector labels, e.g. car, truck
  std::vector<std::string> ignored_types;    ///< KITTI types whose boxes are ignore regions, e.g. Truck
};

/// Settings of the evaluation; the defaults are the ones the README reports.
struct KittiDetectionEvalConfig {
  double max_range_m = 40.0;     ///< labels and detections beyond this BEV range do not count [m]
  int max_occlusion = 2;         ///< labels more occluded are ignore regions
  std::uint32_t min_points = 10; ///< labels with fewer LiDAR points inside are ignore regions
  double loose_distance_m = 1.5; ///< loose match: BEV centre distance below this [m]
  double ignore_overlap = 0.5;   ///< share of a detection inside an ignore region / DontCare to ignore it
  int image_width_px = 1242;     ///< image 2 size (KITTI's is 1224..1242 x 370..376) [px]
  int image_height_px = 375;     ///< [px]
  std::vector<double> iou_thresholds{0.5, 0.7};
  std::vector<KittiClassGroup> groups{
      {"vehicles", {"Car", "Van"}, {"car", "truck"}, {"Truck", "Tram", "Misc"}},
      {"pedestrians_cyclists", {"Pedestrian", "Cyclist"}, {"pedestrian", "cyclist"}, {"Person_sitting", "Misc"}},
  };
};

/// One frame's inputs: the labels, the calibration, the LiDAR points (Velodyne
/// frame, for the points-inside-box filter) and the detected boxes (Velodyne
/// frame, the `edge_agent detect` CSV rows).
struct KittiDetectionFrame {
  std::string name;  ///< e.g. "000008"
  std::vector<KittiObject> labels;
  tracking::kitti::Calibration calib;
  std::vector<Eigen::Vector3f> points;
  std::vector<DetectionSample> detections;
};

/// Metrics at one IoU threshold.
struct KittiIouMetrics {
  double iou = 0;
  std::uint64_t true_positives = 0, false_positives = 0;
  double recall = 0, precision = 0;  ///< at the detector's operating point (every detection)
  double ap11 = 0, ap40 = 0;         ///< BEV average precision
};

/// Metrics of one class group over all frames.
struct KittiGroupMetrics {
  std::string name;
  std::uint64_t labels = 0;          ///< labels that had to be found
  std::uint64_t ignored_labels = 0;  ///< ignore regions of this group (filtered labels, ignored types)
  std::uint64_t detections = 0;      ///< the group's detections, before matching
  std::vector<KittiIouMetrics> by_iou;
  std::uint64_t loose_found = 0;
  double loose_recall = 0;
  double median_centre_error_m = 0, mean_centre_error_m = 0;  ///< loose matches, BEV
  double median_yaw_error_deg = 0;                            ///< loose matches, modulo 180
};

/// What became of one label or detection at the first IoU threshold.
enum class KittiOutcome : std::uint8_t {
  kNotScored = 0,  ///< a detection of no group (unknown), a label of no group
  kFound,          ///< a label found / a detection that found one
  kMissed,         ///< a label to be found that was not
  kIgnored,        ///< an ignore region / an ignored detection
  kFalse,          ///< a false positive
};

/// Per frame, per group: what was missed and what was false (for reading one frame).
struct KittiFrameReport {
  std::string name;
  /// Per label (DontCare included, kNotScored) and per detection, in the
  /// frame's order: the outcome in the group that scored it.
  std::vector<KittiOutcome> labels, detections;
  struct Group {
    std::uint64_t labels = 0, found = 0, false_positives = 0;  ///< at the first IoU threshold
    std::uint64_t loose_found = 0;
  };
  std::vector<Group> groups;  ///< in the order of the config's groups
};

struct KittiDetectionEvalResult {
  std::uint64_t frames = 0;
  std::vector<KittiGroupMetrics> groups;
  std::vector<KittiFrameReport> frame_reports;
};

/// Evaluates the frames. kInvalidArgument for a config without IoU thresholds
/// or groups, or with a threshold outside (0, 1].
[[nodiscard]] Result<KittiDetectionEvalResult> evaluate_kitti_detections(std::span<const KittiDetectionFrame> frames,
                                                                         const KittiDetectionEvalConfig& config);

/// Interpolated average precision of score-ranked detections: `ranked` holds
/// (score, is_true_positive) of every non-ignored detection, `positives` the
/// labels to be found; `levels` recall levels (11: 0, 0.1, .., 1; 40: 1/40, .., 1).
[[nodiscard]] double average_precision(std::vector<std::pair<double, bool>> ranked, std::uint64_t positives,
                                       int levels);

}  // namespace cooptraj::metrics
