#pragma once
/// @file track_eval.hpp
/// Multi-object tracking metrics of a trajectory table against ground truth:
/// CLEAR MOT (MOTA, MOTP, ID switches, fragmentations, MT/PT/ML, FP, FN),
/// HOTA (DetA, AssA, LocA averaged over the localisation thresholds alpha =
/// 0.05 ... 0.95) and position / speed / heading RMSE of the matches, overall
/// and by range bin. All positions in the map frame, BEV.
///
/// Per frame (CLEAR MOT, Bernardin & Stiefelhagen 2008, as py-motmetrics):
///  1. a ground-truth object keeps the hypothesis it was last matched to when
///     both are present and the pair is still within the gate;
///  2. the others are assigned by the Hungarian method on the gated cost
///     (centre distance [m], or 1 - BEV IoU);
///  3. a match whose hypothesis differs from the object's last matched
///     hypothesis is an ID switch.
/// Don't-care ground truth (not visible, or beyond max_range_m from the
/// reference) takes part in the matching, but neither it nor its hypothesis
/// is counted; an unmatched hypothesis beyond max_range_m is not counted.
/// Fragmentation = per object, the number of tracked runs (over its counted
/// frames) minus one. MT / ML: tracked in > 80 % / < 20 % of its counted frames.
/// IDF1 over the same counted objects.
/// HOTA (Luiten et al. 2021, as TrackEval) uses similarity
/// max(0, 1 - d / max_center_distance_m) in centre-distance mode and the BEV
/// IoU in IoU mode, on counted objects only.

#include <cstdint>
#include <map>
#include <span>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/output/output_table.hpp"

namespace cooptraj::metrics {

/// How a ground-truth object and a hypothesis are compared.
enum class MatchMetric {
  kCenterDistance,  ///< BEV centre distance, gate max_center_distance_m
  kBevIou,          ///< BEV IoU of the oriented boxes, gate min_bev_iou
};

/// Which ground-truth ticks are evaluated.
enum class FrameSelection {
  kAllTruthFrames,  ///< every ground-truth tick (a tick with no output rows = all missed)
  kTrackTicks,      ///< only ticks with at least one output row within the time tolerance
};

/// Which objects an evaluation counts, as per-class benchmarks do (a pedestrian track is no vehicle's):
///  - kAll: everything;
///  - kVehicles: truth of class car, truck or unknown, matched to hypotheses of those classes; other truth
///    takes part in the matching as don't care, pedestrian and cyclist hypotheses take no part;
///  - kPersons: truth of class pedestrian or cyclist, matched to hypotheses of those classes or unknown
///    (an unknown hypothesis that matches nothing is no false positive); other truth is don't care, car
///    and truck hypotheses take no part.
enum class ClassGroup { kAll, kVehicles, kPersons };
[[nodiscard]] const char* class_group_name(ClassGroup group) noexcept;
/// "all", "vehicles" or "persons"; false for another name.
[[nodiscard]] bool parse_class_group(std::string_view name, ClassGroup& group) noexcept;
/// Whether a truth object, or a hypothesis that matches nothing, of class `c` is counted in `group`.
[[nodiscard]] bool in_group(ClassGroup group, ObjectClass c) noexcept;
/// Whether a hypothesis of class `c` takes part in the matching of `group` (its own classes and unknown).
[[nodiscard]] bool matches_in_group(ClassGroup group, ObjectClass c) noexcept;

/// Evaluation settings.
struct TrackEvalConfig {
  ClassGroup classes = ClassGroup::kAll;
  MatchMetric match = MatchMetric::kCenterDistance;
  double max_center_distance_m = 2.0;  ///< gate of the centre distance [m]; also HOTA's zero-similarity distance
  double min_bev_iou = 0.3;            ///< gate of the BEV IoU (kBevIou)
  DurationNs time_tolerance_ns = 5 * kNsPerMs;  ///< an output row belongs to the nearest truth tick within this [ns]
  FrameSelection frames = FrameSelection::kAllTruthFrames;
  double max_range_m = 0;              ///< objects farther than this from the reference are don't care [m]; 0 = none
  /// Lower edges of the range bins [m], ascending; the last bin is open-ended.
  std::vector<double> range_bin_edges_m = {0, 20, 40, 60, 80, 100, 150};
  bool skip_tentative = false;         ///< drop output rows with status "tentative"
  double mostly_tracked_ratio = 0.8;   ///< MT: tracked in more than this fraction of frames
  double mostly_lost_ratio = 0.2;      ///< ML: tracked in less than this fraction of frames
};

/// One object in one frame, map frame.
struct FrameObject {
  std::uint64_t id = 0;
  double x_m = 0, y_m = 0;             ///< BEV centre [m]
  double length_m = 0, width_m = 0;    ///< [m]
  double heading_deg = 0;              ///< ENU, CCW from east [deg]
  double speed_mps = 0;                ///< [m/s]
  /// Ground truth: not counted (e.g. not visible). A hypothesis: not counted when it matches nothing
  /// (a class outside the evaluated group).
  bool dont_care = false;
};

/// Root-mean-square errors of matched pairs.
struct ErrorStats {
  std::int64_t count = 0;         ///< matched pairs
  double position_rmse_m = 0;     ///< sqrt(mean(dx^2 + dy^2)) [m]
  double position_mean_m = 0;     ///< mean centre distance [m]
  double speed_rmse_mps = 0;      ///< [m/s]
  double heading_rmse_deg = 0;    ///< difference wrapped to (-180, 180] [deg]
};

/// Counts and errors of objects whose range lies in [min_m, max_m).
struct RangeBinMetrics {
  double min_m = 0, max_m = 0;    ///< max_m = +inf for the last bin [m]
  std::int64_t gt = 0, tp = 0, fn = 0, fp = 0;  ///< gt, tp, fn by truth range; fp by hypothesis range
  double recall = 0, precision = 0;
  ErrorStats errors;
};

/// HOTA and its parts, averaged over alpha; per-alpha curves alongside.
struct HotaMetrics {
  double hota = 0, deta = 0, assa = 0, loca = 0;
  std::vector<double> alphas, hota_per_alpha, deta_per_alpha, assa_per_alpha;
};

/// Everything an evaluation reports.
struct TrackEvalResult {
  std::int64_t frames = 0;
  std::int64_t gt_objects = 0;         ///< counted truth objects (sum over frames)
  std::int64_t tracker_objects = 0;    ///< counted hypotheses (sum over frames)
  std::int64_t dont_care_gt = 0, dont_care_tracker = 0;
  std::int64_t tp = 0, fp = 0, fn = 0, id_switches = 0, fragmentations = 0;
  std::int64_t gt_trajectories = 0, tracker_trajectories = 0;
  std::int64_t mostly_tracked = 0, partially_tracked = 0, mostly_lost = 0;
  double mota = 0;                     ///< 1 - (FN + FP + IDS) / GT; -inf without truth
  double motp = 0;                     ///< mean centre distance [m] (centre mode) or mean BEV IoU (IoU mode)
  double precision = 0, recall = 0;
  ErrorStats errors;
  std::vector<RangeBinMetrics> range_bins;
  HotaMetrics hota;
  /// Identity metrics (Ristani et al. 2016): the one-to-one truth-id to
  /// track-id assignment that maximises the frames where the pair is within
  /// the gate; IDF1 = 2 IDTP / (GT + tracker objects).
  double idf1 = 0, idp = 0, idr = 0;
  std::int64_t idtp = 0, idfp = 0, idfn = 0;
  // Input bookkeeping (evaluate_tracks):
  std::int64_t track_rows_outside_frames = 0;  ///< output rows with no truth tick within the tolerance
  std::int64_t duplicate_rows = 0;             ///< second row of the same id in the same frame (skipped)
};

/// A ground-truth object and the hypothesis it was matched to in one frame
/// (steps 1 and 2 above), don't-care objects included.
struct TrackMatch {
  TimestampNs time_ns = 0;      ///< the truth tick
  std::uint64_t truth_id = 0;
  std::uint64_t track_id = 0;
  std::size_t track_row = 0;    ///< index of the hypothesis' row in the evaluated table
  double distance_m = 0;        ///< BEV centre distance [m]
  bool counted = true;          ///< false for don't-care truth
};

/// Frame-by-frame CLEAR MOT / HOTA accumulator.
class MotAccumulator {
 public:
  explicit MotAccumulator(const TrackEvalConfig& config);
  /// Adds one frame. `gt_range_m` / `hyp_range_m` are the objects' distances
  /// from the reference [m] (same order as the objects; empty = 0 for all).
  /// `matched`, when given, receives the frame's matched (gt index, hyp index) pairs.
  void add_frame(std::span<const FrameObject> gt, std::span<const FrameObject> hyp,
                 std::span<const double> gt_range_m = {}, std::span<const double> hyp_range_m = {},
                 std::vector<std::pair<std::size_t, std::size_t>>* matched = nullptr);
  /// The metrics of all frames added so far.
  [[nodiscard]] TrackEvalResult result() const;

 private:
  /// A pair of counted objects with non-zero similarity (sparse: most pairs of a frame have none).
  struct PairEntry {
    std::uint32_t gt = 0, hyp = 0;  ///< indices into the frame's id lists
    double similarity = 0;          ///< in (0, 1]
    bool within_gate = false;       ///< the pair passes the match gate
  };
  /// What HOTA and IDF1 need of a frame: counted ids and their similar pairs.
  struct HotaFrame {
    std::vector<std::uint64_t> gt_ids, hyp_ids;
    std::vector<PairEntry> pairs;
  };
  struct GtHistory {
    std::vector<char> tracked;  ///< per counted frame of this object: matched?
  };
  [[nodiscard]] std::size_t bin_of(double range_m) const;

  TrackEvalConfig config_;
  TrackEvalResult counts_;                                  // running counts
  std::vector<HotaFrame> hota_frames_;
  std::unordered_map<std::uint64_t, std::uint64_t> last_match_;  // gt id -> last matched hypothesis id
  std::map<std::uint64_t, GtHistory> histories_;            // counted truth objects
  std::unordered_set<std::uint64_t> tracker_ids_;           // counted hypotheses
  // Sums for errors: per range bin, and overall at index bins.size().
  std::vector<double> sq_pos_, abs_pos_, sq_speed_, sq_heading_;
  std::vector<std::int64_t> n_err_;
  double motp_sum_ = 0;
};

/// Evaluates an output table against ground truth: groups the truth by time
/// stamp into frames, attaches each output row to the nearest frame within
/// the time tolerance, measures ranges from the frame's reference position
/// (ref_x_m / ref_y_m of the truth rows, else the map origin) and runs the
/// accumulator over the frames in time order. `matches`, when given,
/// receives every frame's matches in time order.
[[nodiscard]] TrackEvalResult evaluate_tracks(std::span<const GroundTruthRow> truth,
                                              std::span<const output::OutputRow> tracks,
                                              const TrackEvalConfig& config,
                                              std::vector<TrackMatch>* matches = nullptr);

/// One ID switch: at `time_ns` the truth object `truth_id`, last matched to
/// `from_track_id`, is matched to `to_track_id`.
struct IdSwitchEvent {
  TimestampNs time_ns = 0;
  std::uint64_t truth_id = 0;
  std::uint64_t from_track_id = 0;
  std::uint64_t to_track_id = 0;
};

/// The ID switches in evaluate_tracks' `matches` (time order), by the
/// accumulator's rule: a counted match to another hypothesis than the truth
/// object's previous match (counted or not). Their number is the result's id_switches.
[[nodiscard]] std::vector<IdSwitchEvent> id_switch_events(std::span<const TrackMatch> matches);

/// Heading difference a - b wrapped to (-180, 180] [deg].
[[nodiscard]] double heading_difference_deg(double a_deg, double b_deg);

}  // namespace cooptraj::metrics
