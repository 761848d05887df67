#pragma once
/// @file tracker.hpp
/// Multi-object tracker of the fusion server (paper, sec. "Object tracking"):
/// (1) Kalman filter prediction of every track to the batch instant,
/// (2) Hungarian association of predictions and detections on the Euclidean
///     distance between positions (Mahalanobis distance and 3D / BEV IoU are
///     options), solved per gated component,
/// (3) track management: births from unmatched detections, tentative ->
///     confirmed after enough hits, coasting while unseen, deletion after a
///     configurable time unseen; ids are unique and never reused.
///
///     Tracker tracker(config);
///     for (const DetectionBatch& batch : batches) {
///       if (Status s = tracker.update(batch); !s) { ... counted in tracker.stats() ... }
///       for (const Track& t : tracker.tracks()) ...
///     }
///
/// Pure: no clock, no threads, no I/O. Time comes only from batch stamps.

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/common/assignment.hpp"
#include "cooptraj/config/problems.hpp"
#include "cooptraj/tracking/motion_model.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::tracking {

/// What the association minimises.
enum class AssociationCost {
  kEuclidean,    ///< distance between predicted and detected centres [m] (the paper's choice)
  kMahalanobis,  ///< squared Mahalanobis distance of the position innovation [-]
  kIou3d,        ///< 1 - 3D IoU of predicted and detected boxes
  kIouBev,       ///< 1 - bird's-eye-view IoU
};

/// YAML spellings: "euclidean", "mahalanobis", "iou_3d", "iou_bev".
inline constexpr std::array<std::pair<std::string_view, AssociationCost>, 4> kAssociationCostNames{{
    {"euclidean", AssociationCost::kEuclidean},
    {"mahalanobis", AssociationCost::kMahalanobis},
    {"iou_3d", AssociationCost::kIou3d},
    {"iou_bev", AssociationCost::kIouBev},
}};

/// How the cost matrix is solved.
enum class AssociationSolver {
  kHungarian,  ///< optimal (paper), per gated component
  kGreedy,     ///< cheapest pair first; a baseline
};

/// YAML spellings: "hungarian", "greedy".
inline constexpr std::array<std::pair<std::string_view, AssociationSolver>, 2> kAssociationSolverNames{{
    {"hungarian", AssociationSolver::kHungarian},
    {"greedy", AssociationSolver::kGreedy},
}};

/// Every tuning knob of the tracker; the defaults suit freeway traffic seen by
/// LiDAR at 10 Hz. See deploy/config/tracker.yaml for the documented file.
struct TrackerConfig {
  MotionModel motion_model = MotionModel::kConstantVelocity;
  ProcessNoise process_noise;

  // Measurement noise (standard deviations), used when a detection carries no covariance.
  double position_std_m = 0.3;   ///< x, y [m]
  double vertical_std_m = 0.2;   ///< z [m]
  double yaw_std_rad = 0.2;      ///< heading [rad]
  double dimension_std_m = 0.3;  ///< length, width, height [m]

  // Initial uncertainty of the unobserved states of a new track.
  double initial_velocity_std_mps = 10.0;       ///< [m/s]
  double initial_acceleration_std_mps2 = 3.0;   ///< [m/s^2] (CA)
  double initial_yaw_rate_std_rps = 0.5;        ///< [rad/s] (CTRV)

  // Association.
  AssociationCost association_cost = AssociationCost::kEuclidean;
  AssociationSolver association_solver = AssociationSolver::kHungarian;
  bool euclidean_bev = false;           ///< true: Euclidean distance in x, y only
  double max_distance_m = 3.0;          ///< gate for kEuclidean [m]
  /// Kinematic gate, any cost: a track moving like a vehicle takes no box whose
  /// centre lies farther across its direction of travel than this plus
  /// lateral_gate_speed_mps times the time since its last box. A vehicle does
  /// not move sideways by a lane (>= 3.5 m) in 0.1 s; a partial view moves the
  /// centre by at most half a width, an agent's pose error by some more. 0 = off [m].
  double lateral_gate_m = 2.5;
  double lateral_gate_speed_mps = 2.0;  ///< [m/s] (a lane change's lateral speed)
  double max_mahalanobis_sq = 11.34;    ///< gate for kMahalanobis [-] (chi^2, 3 dof, 99 %)
  double min_iou = 0.05;                ///< gate for the IoU costs [-]
  bool gate_by_class = true;            ///< only same classes associate (unknown matches any)
  /// ... except car and truck, which associate with each other: far away the
  /// detector's class of one vehicle flips with the few rings that hit it.
  /// The track's class is the one most of its boxes had.
  bool vehicle_classes_compatible = true;
  /// ... and a track moving like a vehicle (vehicle_min_speed_mps) takes
  /// boxes of any class: a person or bicycle does not move like that, a
  /// fragment of an occluded vehicle (classed by its small size) does.
  bool fragments_of_fast_tracks = true;
  /// A detection that knows its sensor and is shorter (narrower) than the
  /// track is a partial view: only its faces towards the sensor were
  /// measured. It is then taken as those faces on a box of the track's size
  /// (its centre moved away from the sensor, its size not a measurement),
  /// both for the association and the update.
  bool anchor_partial_views = true;
  /// ... and a track moving faster than this is a road vehicle, at least
  /// `vehicle_min_length_m` x `vehicle_min_width_m` even when every view so
  /// far was one face (a vehicle seen only from behind), its length axis
  /// along its travel [m/s]; 0 = off. Needs velocities over the ground (a
  /// map frame), not relative to a moving sensor.
  double vehicle_min_speed_mps = 8.0;
  /// ... or faster than this when most of its boxes were cars or trucks: the
  /// class already tells it from a person or a bicycle, the speed has only to
  /// make its direction of travel trustworthy and stay above a person's walk
  /// (a pedestrian track whose first boxes were classed car keeps its size).
  /// Turning and queueing city traffic moves at 2-8 m/s [m/s]; 0 = off.
  double road_vehicle_min_speed_mps = 3.0;
  double vehicle_min_length_m = 4.0;  ///< [m]
  double vehicle_min_width_m = 1.6;   ///< [m]
  /// ... and at most this wide (a track of class car: car_max_width_m): a
  /// wider state is an earlier view's wrong axes (a face taken for a side);
  /// with partial views anchored such a state would never shrink and would
  /// hold its centre off by half the excess [m]; 0 = no cap.
  double vehicle_max_width_m = 3.0;
  double car_max_width_m = 2.2;  ///< [m]
  /// A box whose length runs across the track is a face (a rear or front)
  /// up to this length; a longer one is a partial view the detector grew
  /// along the wrong axis: its faces towards the sensor are used, its size
  /// is not [m].
  double max_face_width_m = 3.0;
  /// A detection grown from a partial view (its visible extents shorter than
  /// the box) measures only its faces towards the sensor; a grown extent
  /// longer than the track's (its class's typical size) counts as a
  /// measurement of the track's size with this standard deviation, a shorter
  /// one not at all [m]; 0 = never (the size comes from measured extents only).
  double grown_dimension_std_m = 0.7;
  /// A track moving like a vehicle whose box measured (not grown) this wide
  /// or wider counts the box as a truck's, whatever its class: passenger
  /// cars, large SUVs and pickups included, are at most ~2.1 m wide (body,
  /// without mirrors), trucks and buses 2.5-2.6 m; this splits the two with
  /// 0.2 m of measurement error either side [m]; 0 = off.
  double truck_min_width_m = 2.3;
  /// A truck of which less than 0.8 of this length was ever measured (only
  /// its rear or front, a side behind other vehicles) is at least this long:
  /// a weak measurement (grown_dimension_std_m) like the detector's guesses,
  /// except from a truck box whose length was measured whole (a short rigid
  /// truck). The detector's typical truck (ClassSize truck.typical_length_m) [m].
  double truck_typical_length_m = 10.0;

  // Detection filtering.
  float min_detection_score = 0.0F;     ///< lower scores are ignored (counted) [-]
  float min_birth_score = 0.0F;         ///< an unmatched detection starts a track from this score [-]
  /// No track is born from a detection closer than this to a track updated in
  /// the same batch (a duplicate box of that object), if the detection has a
  /// class, only when its box overlaps the track's (a vehicle abreast in the
  /// next lane, 2.8-3.2 m apart on city streets, does not; an unknown box is a
  /// fragment whose extent says little) [m]; 0 = off.
  double birth_exclusion_m = 3.0;
  /// ... nor from one whose centre lies within this of such a track's box
  /// (a box of a long vehicle's far end) [m]; 0 = off.
  double birth_exclusion_box_m = 1.0;
  /// Two confirmed tracks whose centres stay within duplicate_distance_m,
  /// moving alike (velocity difference <= duplicate_speed_mps), for
  /// duplicate_batches batches in a row are one object (two agents' boxes the
  /// late fusion could not merge, each keeping its own track): the younger id
  /// goes, the older keeps the state that saw the latest box [m]; 0 = off.
  double duplicate_distance_m = 2.0;
  double duplicate_speed_mps = 2.0;  ///< [m/s]
  int duplicate_batches = 3;
  double max_dimension_m = 40.0;        ///< a box side above this is rejected (counted) [m]
  double max_abs_coordinate_m = 1.0e6;  ///< |x|, |y|, |z| above this is rejected (counted) [m]

  // Track management.
  std::uint32_t min_hits_to_confirm = 3;      ///< hits for tentative -> confirmed
  std::uint32_t startup_confirm_batches = 0;  ///< tracks updated in the first N batches confirm at once
                                              ///< (nothing has a history yet at start-up)
  DurationNs max_coast_ns = kNsPerSecond;     ///< a confirmed track unseen longer is deleted [ns]
  DurationNs max_tentative_coast_ns = 0;      ///< a tentative track unseen longer is deleted [ns]

  // Output shaping.
  bool resolve_heading_with_velocity = true;  ///< flip the heading by pi when it opposes the velocity
  double heading_flip_min_speed_mps = 2.0;    ///< ... only above this speed [m/s]
  double score_smoothing = 0.5;  ///< weight of the newest detection score in the track score, (0, 1]
  /// While a track is unseen its score halves every this long: the score says
  /// how sure the track is now, a coasting track's position is a guess [ns];
  /// 0 = the score keeps its last value.
  DurationNs coast_score_half_life_ns = 0;

  bool operator==(const TrackerConfig&) const = default;
};

/// Reads a `TrackerConfig` from YAML (config module; keys as the field names,
/// durations with units, e.g. `max_coast: 1s`). Throws ConfigError.
void bind(config::Node& node, TrackerConfig& config);
/// Reads `ProcessNoise` from YAML.
void bind(config::Node& node, ProcessNoise& noise);

/// The unusable values of `config` (e.g. a non-positive noise), keyed by their
/// YAML keys; `bind` reports the first at its place in the file.
[[nodiscard]] config::Problems problems(const TrackerConfig& config);
/// Throws ConfigError "tracker: <key>: <problem>" for the first of `problems(config)`
/// (the Tracker constructor calls it, for configs built in code).
void validate(const TrackerConfig& config);

/// Counters over the tracker's life.
struct TrackerStats {
  std::uint64_t batches = 0;                ///< accepted batches
  std::uint64_t out_of_order_batches = 0;   ///< rejected: stamp not after the previous one
  std::uint64_t detections = 0;             ///< detections seen in accepted batches
  std::uint64_t invalid_detections = 0;     ///< rejected: NaN / infinite / absurd box
  std::uint64_t low_score_detections = 0;   ///< ignored: below min_detection_score
  std::uint64_t associations = 0;           ///< detection-to-track updates
  std::uint64_t tracks_born = 0;
  std::uint64_t tracks_confirmed = 0;
  std::uint64_t tracks_deleted = 0;
  std::uint64_t tracks_diverged = 0;        ///< deleted because the filter produced a non-finite state
  std::uint64_t births_suppressed = 0;      ///< unmatched detections next to an updated track (duplicates)
  std::uint64_t lateral_gate_rejections = 0;  ///< track-box pairs beyond the lateral (kinematic) gate
  std::uint64_t duplicates_merged = 0;      ///< tracks dropped as duplicates of an older track
};

/// The multi-object tracker. Not thread-safe; one instance per stream.
class Tracker {
 public:
  /// Throws ConfigError for an invalid config (see `validate`).
  explicit Tracker(const TrackerConfig& config);

  /// Advances every track to `batch.stamp_ns`, associates, updates and manages
  /// tracks. `batch.stamp_ns` must increase from call to call: a stale or
  /// repeated stamp returns kOutOfOrder and leaves the tracks untouched.
  /// Invalid detections are skipped and counted (the batch is still used).
  Status update(const DetectionBatch& batch);

  /// Live tracks after the latest update (tentative, confirmed and coasting).
  [[nodiscard]] const std::vector<Track>& tracks() const noexcept { return tracks_; }
  /// Ids deleted by the latest update.
  [[nodiscard]] const std::vector<std::uint64_t>& deleted_ids() const noexcept { return deleted_ids_; }
  [[nodiscard]] const TrackerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const TrackerConfig& config() const noexcept { return config_; }
  /// Stamp of the latest accepted batch; 0 before the first.
  [[nodiscard]] TimestampNs stamp_ns() const noexcept { return last_stamp_ns_; }

 private:
  struct Filter {
    StateVector x;
    StateMatrix P;
    std::array<int, 5> class_votes{};  ///< boxes associated per ObjectClass
    int duplicate_streak = 0;          ///< consecutive batches next to an older track
    double longest_seen_m = 0;         ///< the longest extent along the track its boxes measured [m]
  };
  /// A detection's footprint as measured against one track, in the track's
  /// axes (a box whose length runs across the track, e.g. a vehicle's rear
  /// face, has its sides swapped and its yaw turned by 90 degrees).
  struct Footprint {
    double x, y, yaw, length, width;
    /// Standard deviation of a length (width) that is the detector's guess,
    /// not a measurement; 0 = measured (dimension_std_m) [m].
    double length_std = 0, width_std = 0;
    bool length_hidden = false;  ///< the far face along the length is hidden: `length` is the track's own or a guess
    double measured_width = 0;   ///< the width as measured (both sides seen, not grown); 0 = not measured [m]
    double measured_length = 0;  ///< the visible extent along the length, not grown (a lower bound) [m]
  };

  [[nodiscard]] bool is_valid(const Detection& d) const;
  [[nodiscard]] Footprint footprint(const StateVector& x, ObjectClass object_class, const Detection& d) const;
  void predict_all(double dt_s);
  void align_with_travel(Filter& f, ObjectClass object_class) const;
  /// Per track of the first `n`: whether it is a duplicate to drop (see
  /// TrackerConfig::duplicate_distance_m); updates the streaks.
  [[nodiscard]] std::vector<char> find_duplicates(std::size_t n);
  /// Counts a box's class for the track (one moving like a vehicle counts car
  /// and truck only); its class becomes the most counted.
  void vote_class(std::size_t ti, ObjectClass c);
  /// Whether a track of this state and class moves like a road vehicle
  /// (vehicle_min_speed_mps, road_vehicle_min_speed_mps).
  [[nodiscard]] bool moves_like_vehicle(const StateVector& x, ObjectClass object_class) const;
  /// Caps a vehicle's width at vehicle_max_width_m (car_max_width_m for cars).
  void cap_vehicle_width(Filter& f, ObjectClass object_class) const;
  void build_cost(const std::vector<Detection>& dets, const std::vector<int>& usable);
  void correct(std::size_t track_index, const Detection& det, int detection_index);
  void start_track(const Detection& det, int detection_index);
  void publish(std::size_t track_index);
  [[nodiscard]] Eigen::Matrix<double, kMeasurementSize, kMeasurementSize> measurement_noise(const Detection& d) const;

  TrackerConfig config_;
  std::vector<Track> tracks_;
  std::vector<Filter> filters_;  // parallel to tracks_
  std::vector<std::uint64_t> deleted_ids_;
  TrackerStats stats_;
  TimestampNs last_stamp_ns_ = 0;
  bool has_stamp_ = false;
  std::uint64_t next_id_ = 1;
  // Scratch, kept to avoid allocations per batch.
  std::vector<int> usable_;     // indices of the batch's usable detections
  CostMatrix cost_;             // tracks x usable detections
};

}  // namespace cooptraj::tracking
