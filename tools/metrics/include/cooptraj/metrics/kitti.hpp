#pragma once
/// @file kitti.hpp
/// The KITTI tracking benchmark: its text format and its CLEAR MOT evaluation
/// as done by AB3DMOT's scripts/KITTI/evaluate.py (itself derived from the
/// official KITTI devkit), including AB3DMOT's score sweep (sAMOTA, AMOTA,
/// AMOTP over 40 recall levels).
///
/// Protocol, per frame (see evaluate_kitti for the per-sequence steps):
///  - loaded: objects whose type contains the class name or its neighbour
///    ("car" -> Car, Van; "pedestrian" -> Pedestrian, Person_sitting); label
///    DontCare boxes are kept as don't-care regions; other classes are dropped;
///    objects with track id -1 that are not DontCare are dropped.
///  - association: Hungarian on cost 1 - IoU, pairs with IoU < min_iou are
///    forbidden. IoU = 3D IoU of the camera-frame boxes (rotated BEV overlap
///    in the x-z plane times the vertical overlap) or 2D image IoU.
///  - an unmatched result is ignored (neither FP nor TP) when it is a
///    neighbour class (Van for Car), when its 2D box height is <= min_height_px,
///    or when more than dontcare_min_overlap of its 2D box lies in a DontCare box.
///  - a label is ignored when it is a neighbour class, or its occlusion >
///    max_occlusion, or its truncation > max_truncation; a matched result of an
///    ignored label is ignored too (the devkit's "ignored true positive").
///  - MOTA = 1 - (FN + FP + IDS) / n_gt over non-ignored labels; MOTP = mean
///    IoU of all matches (ignored ones included, as the devkit does).
///  - ID switches, fragmentations and MT/PT/ML come from each label
///    trajectory's per-frame match history, skipping ignored frames.
/// Coordinates: KITTI camera frame (x right, y down, z forward), (x, y, z) is
/// the bottom centre of the box, rotation_y about the camera y axis [rad].

#include <cstdint>
#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"

namespace cooptraj::metrics {

/// One line of a KITTI tracking label or result file:
/// `frame track_id type truncated occluded alpha x1 y1 x2 y2 h w l x y z rotation_y [score]`.
struct KittiObject {
  int frame = 0;
  int track_id = -1;
  std::string type;        ///< as written, e.g. "Car", "Van", "DontCare"
  double truncated = 0;    ///< 0, 1, 2 in tracking labels (fraction in object labels)
  int occluded = 0;        ///< 0 visible, 1 partly, 2 largely occluded, 3 unknown
  double alpha = 0;        ///< observation angle [rad]
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;  ///< 2D image box [px]
  double h = 0, w = 0, l = 0;             ///< box height, width, length [m]
  double x = 0, y = 0, z = 0;             ///< bottom centre, camera frame [m]
  double rotation_y = 0;                  ///< yaw about camera y [rad]
  double score = -1;                      ///< confidence; -1 when the line has 17 fields
  bool has_score = false;
};

/// What reading a KITTI file found.
struct KittiReadReport {
  std::size_t rows = 0;     ///< lines accepted
  std::size_t skipped = 0;  ///< lines rejected (wrong field count, bad number)
  std::vector<std::string> problems;  ///< "name:line: reason", the first kMaxProblems
  static constexpr std::size_t kMaxProblems = 20;
};

/// Parses a KITTI tracking file (labels or results). Blank lines are skipped
/// silently; a line that does not have 17 or 18 fields, has a field that is
/// not a finite number where one is expected, or a frame outside
/// [0, 1000000), is skipped and reported. Never
/// fails as a whole (an empty stream gives an empty list).
[[nodiscard]] std::vector<KittiObject> parse_kitti_tracking(std::istream& in, std::string_view source_name,
                                                            KittiReadReport& report);

/// Parses a KITTI object label (or result) file: the same lines without the
/// leading "frame track_id" (15 fields, 16 with a score); frame and track_id
/// are -1. The same error policy.
[[nodiscard]] std::vector<KittiObject> parse_kitti_object_labels(std::istream& in, std::string_view source_name,
                                                                 KittiReadReport& report);

/// One KITTI line (no newline) in the same field order; score written when has_score.
[[nodiscard]] std::string kitti_tracking_line(const KittiObject& object);

/// 3D IoU of two KITTI boxes: rotated-rectangle overlap in the camera x-z
/// plane times the overlap of [y - h, y], over the union volume. In [0, 1].
[[nodiscard]] double kitti_iou_3d(const KittiObject& a, const KittiObject& b);

/// IoU of the 2D image boxes, in [0, 1].
[[nodiscard]] double kitti_iou_2d(const KittiObject& a, const KittiObject& b);

/// Evaluation settings; defaults are AB3DMOT's 3D Car evaluation.
struct KittiEvalConfig {
  std::string object_class = "car";  ///< "car", "pedestrian" or "cyclist" (case-insensitive)
  bool use_3d_iou = true;            ///< false = 2D image IoU (then use min_iou 0.5)
  double min_iou = 0.25;             ///< association threshold on IoU
  double min_height_px = 25;         ///< unmatched results with 2D height <= this are ignored [px]
  int max_occlusion = 2;             ///< labels with larger occlusion are ignored
  double max_truncation = 0;         ///< labels with larger truncation are ignored (AB3DMOT default)
  double dontcare_min_overlap = 0.5; ///< fraction of a result's 2D box inside a DontCare box to ignore it
  int num_sample_points = 41;        ///< recall levels are k / (num_sample_points - 1)
  /// AB3DMOT reuses its objects across the passes of the sweep, with two side
  /// effects: a result matched in an earlier pass is never ignored later (its
  /// "valid" flag stays set), and each object's score is overwritten by its
  /// track's mean, so later passes average those means (which can differ in
  /// the last bit and drop the track that defines a threshold). true
  /// reproduces its numbers exactly; false evaluates every pass independently
  /// from the raw scores.
  bool ab3dmot_side_effects = true;
};

/// One sequence: labels and results of the same frames.
struct KittiSequence {
  std::string name;                  ///< e.g. "0000"
  std::vector<KittiObject> labels;
  std::vector<KittiObject> results;
  int num_frames = 0;                ///< frames to evaluate; 0 = 1 + largest frame seen
};

/// CLEAR MOT numbers of one pass at one score threshold.
struct KittiClearMot {
  double score_threshold = 0;  ///< tracks with mean score below this were removed
  double recall_threshold = 1; ///< the r of sMOTA_r
  double mota = 0, motp = 0, moda = 0, modp = 0, motal = 0, smota = 0;
  double precision = 0, recall = 0, f1 = 0;
  double far = 0;              ///< false positives per frame
  std::int64_t tp = 0;         ///< matches, ignored ones included (devkit convention)
  std::int64_t itp = 0;        ///< ignored matches
  std::int64_t fp = 0, fn = 0, ifn = 0;
  std::int64_t id_switches = 0, fragmentations = 0;
  std::int64_t n_gt = 0;       ///< non-ignored label objects
  std::int64_t n_igt = 0;      ///< ignored label objects
  std::int64_t n_tr = 0;       ///< result objects after the score cut
  std::int64_t n_itr = 0;      ///< ignored result objects
  std::int64_t gt_trajectories = 0, ignored_trajectories = 0, tr_trajectories = 0;
  std::int64_t mt_count = 0, pt_count = 0, ml_count = 0;
  double mt = 0, pt = 0, ml = 0;  ///< fractions of non-ignored label trajectories
  std::int64_t frames = 0;
};

/// The full protocol: a pass without score cut, the recall-level thresholds
/// from the matched scores, one pass per threshold, the best-MOTA pass.
struct KittiEvalResult {
  KittiClearMot all;                  ///< no score cut (threshold -10000)
  KittiClearMot best;                 ///< at the threshold with the best MOTA
  std::vector<KittiClearMot> sweep;   ///< one entry per recall level
  double samota = 0, amota = 0, amotp = 0;  ///< sums over the sweep / (num_sample_points - 1)
  std::size_t duplicate_results = 0;  ///< result rows skipped: same (frame, id) twice
  std::size_t sequences = 0;
};

/// Thresholds of AB3DMOT's getThresholds: from the scores of the matches of
/// a full pass and the number of labels (tp + fn), the score thresholds that
/// reach recall k / (num_sample_points - 1), k = 1, 2, ..., with those recalls.
void kitti_recall_thresholds(std::vector<double> scores, std::int64_t num_gt, int num_sample_points,
                             std::vector<double>& thresholds, std::vector<double>& recalls);

/// One CLEAR MOT pass at `score_threshold` (each track's score is the mean of
/// its rows' scores; tracks below the threshold are removed), sMOTA at
/// `recall_threshold`.
[[nodiscard]] KittiClearMot evaluate_kitti_clear_mot(std::span<const KittiSequence> sequences,
                                                     const KittiEvalConfig& config,
                                                     double score_threshold = -10000,
                                                     double recall_threshold = 1.0);

/// The whole AB3DMOT protocol (see KittiEvalResult).
[[nodiscard]] KittiEvalResult evaluate_kitti(std::span<const KittiSequence> sequences,
                                             const KittiEvalConfig& config);

}  // namespace cooptraj::metrics
