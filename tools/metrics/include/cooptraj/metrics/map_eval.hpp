#pragma once
/// @file map_eval.hpp
/// Accuracy of a point-cloud map build (`fusion_server map build`) against a
/// cooptraj-sim drive's truth (`fusion_server map eval`):
///  - the trajectory: each of the three estimates of trajectory.csv (fused,
///    GNSS/INS only, odometry only) against the agent's true body pose
///    (truth_agents.csv) interpolated at true time = row time - clock offset;
///  - the map: how far each point is from the static world (the ground of
///    ground_profile.csv and the surfaces of clutter.csv's boxes);
///  - dynamic remnants: map points inside a moving vehicle's truth box.
/// Pure: the readers parse streams, the evaluation takes plain data.

#include <cstdint>
#include <istream>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/hdmap/tile_map.hpp"
#include "cooptraj/hdmap/trajectory_file.hpp"
#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/ground_truth.hpp"

namespace cooptraj::metrics {

/// One station of the road's reference line (ground_profile.csv): the ground
/// is level across the road at height z_m.
struct GroundStation {
  double u_m = 0;              ///< arc length along the reference line [m]
  double x_m = 0, y_m = 0;     ///< station, map frame [m]
  double z_m = 0;              ///< ground height there [m]
};

/// Reads ground_profile.csv (header with u_m, x_m, y_m, z_m in any order).
/// A missing column, a malformed row or fewer than two stations is
/// kInvalidArgument naming `name` (and the line).
[[nodiscard]] Result<std::vector<GroundStation>> read_ground_profile(std::istream& in, std::string_view name);

/// The static world of a drive: the ground and the static boxes, with grid
/// indexes so that a query costs a few dozen distance evaluations.
class StaticWorld {
 public:
  /// `ground`: the reference line's stations in order (at least two); `boxes`: the static objects (invalid
  /// boxes, e.g. of zero size, are left out). Throws cooptraj::ConfigError for fewer than two stations.
  StaticWorld(std::vector<GroundStation> ground, std::vector<OrientedBox3D> boxes);

  /// The boxes of clutter.csv rows.
  [[nodiscard]] static std::vector<OrientedBox3D> boxes_of(std::span<const ClutterSample> clutter);

  /// Ground height under (x, y) [m]: the height at the nearest point of the
  /// reference line (its nearest station's segments, linearly interpolated).
  [[nodiscard]] double ground_z_m(double x_m, double y_m) const;

  /// Distance from `p` (map frame) to the nearest static surface [m]:
  /// min(|z - ground_z_m(x, y)|, the distance to the surface of any box).
  [[nodiscard]] double distance_m(const Eigen::Vector3d& p) const;
  /// As distance_m, with the ground height under p already known.
  [[nodiscard]] double distance_m(const Eigen::Vector3d& p, double ground_z_m) const;

 private:
  struct Grid {
    double x0 = 0, y0 = 0, cell_m = 10;
    long nx = 0, ny = 0;
    [[nodiscard]] std::optional<std::size_t> cell_of(double x_m, double y_m) const;
  };
  [[nodiscard]] std::size_t nearest_station(double x_m, double y_m) const;
  [[nodiscard]] double box_distance_m(std::size_t box, const Eigen::Vector3d& p) const;

  std::vector<GroundStation> ground_;
  std::vector<OrientedBox3D> boxes_;
  std::vector<double> box_cos_, box_sin_;
  Grid grid_;
  std::vector<std::vector<std::uint32_t>> station_candidates_;  ///< per cell: stations that may be nearest
  std::vector<std::vector<std::uint32_t>> box_candidates_;      ///< per cell: boxes within the margin
};

/// A time interval [begin, end) [ns].
struct TimeInterval {
  TimestampNs begin_ns = 0;
  TimestampNs end_ns = 0;
  [[nodiscard]] bool contains(TimestampNs t) const noexcept { return t >= begin_ns && t < end_ns; }
};

/// Settings of the evaluation (defaults as `map eval` uses them).
struct MapEvalConfig {
  double surface_tolerance_m = 0.05;    ///< a map point this close to a static surface is "on" it [m]
  double relative_distance_m = 100.0;   ///< path length of the relative (drift) error [m]
  double moving_speed_mps = 0.5;        ///< a truth vehicle faster than this is moving [m/s]
  double road_surface_margin_m = 0.15;  ///< points this little above the ground are road surface, not remnants [m]
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Position and heading errors of one estimate; a metric over no rows is NaN.
struct TrajectoryErrors {
  std::uint64_t rows = 0;           ///< rows compared (estimate present, truth covers the instant)
  std::uint64_t missing = 0;        ///< rows without this estimate (GNSS outage), not errors
  std::uint64_t outside_truth = 0;  ///< rows whose true time is outside truth_agents.csv
  double coverage = kNaN;           ///< rows / (rows + missing)
  double horizontal_rmse_m = kNaN, horizontal_max_m = kNaN;
  double rmse_3d_m = kNaN, max_3d_m = kNaN;
  double yaw_rmse_deg = kNaN, yaw_max_deg = kNaN;  ///< wrapped to (-180, 180]
  /// Relative translation error (KITTI odometry): for each start row i, the
  /// first row j at least relative_distance_m of true path further;
  /// |translation of (est_i^-1 est_j)^-1 (true_i^-1 true_j)| / path(i, j) * 100.
  std::uint64_t relative_pairs = 0;
  double relative_mean_pct = kNaN, relative_max_pct = kNaN;
  /// Position RMSE of the rows inside the GNSS outages and outside them.
  std::uint64_t outage_rows = 0;
  double outage_horizontal_rmse_m = kNaN, outage_rmse_3d_m = kNaN;
  std::uint64_t clear_rows = 0;
  double clear_horizontal_rmse_m = kNaN, clear_rmse_3d_m = kNaN;
};

/// Which estimate of a trajectory row.
enum class TrajectoryEstimate { kFused, kGnss, kOdometry };
/// "fused", "gnss", "odometry".
[[nodiscard]] std::string_view trajectory_estimate_name(TrajectoryEstimate e) noexcept;

/// Errors of one estimate of `rows` against `truth` (one agent's rows, sorted
/// by time; its clock_offset_s = agent clock - true time). `outages` are in
/// true time. kInvalidArgument when `truth` is empty.
[[nodiscard]] Result<TrajectoryErrors> evaluate_trajectory(std::span<const hdmap::TrajectoryRow> rows,
                                                           TrajectoryEstimate estimate,
                                                           const std::vector<TruthAgentSample>& truth,
                                                           std::span<const TimeInterval> outages,
                                                           const MapEvalConfig& config = {});

/// How well the map lies on the static world.
struct MapAccuracy {
  std::uint64_t points = 0;
  std::uint64_t within_tolerance = 0;  ///< points within surface_tolerance_m of a static surface
  double within_tolerance_share = kNaN;
  double mean_m = kNaN, median_m = kNaN, p95_m = kNaN;  ///< distance to the nearest static surface
};

/// Map accuracy of `points` (map frame).
[[nodiscard]] MapAccuracy evaluate_map_accuracy(std::span<const hdmap::MapPoint> points, const StaticWorld& world,
                                                const MapEvalConfig& config = {});

/// Map points left by moving things.
struct DynamicRemnants {
  std::uint64_t points = 0;       ///< inside a moving vehicle's box at some tick (road surface excluded)
  double share = kNaN;            ///< points / map points
  std::uint64_t self_points = 0;  ///< of them, inside the mapping agent's own box (self-returns)
  std::uint64_t moving_boxes = 0; ///< truth rows (vehicle ticks) checked
};

/// Dynamic remnants of `points` against `vehicles` (truth_vehicles.csv, every
/// tick); `self_id` is the truth id of the mapping agent's own vehicle (0: none).
[[nodiscard]] DynamicRemnants evaluate_dynamic_remnants(std::span<const hdmap::MapPoint> points,
                                                        std::span<const GroundTruthRow> vehicles,
                                                        const StaticWorld& world, std::uint64_t self_id = 0,
                                                        const MapEvalConfig& config = {});

/// Everything `map eval` reads, parsed.
struct MapEvalInputs {
  std::string agent;                                ///< the mapping agent's id
  std::uint64_t self_vehicle_id = 0;                ///< its truth vehicle id (0: unknown)
  std::span<const hdmap::MapPoint> points;          ///< the map, map frame
  std::span<const hdmap::TrajectoryRow> trajectory; ///< trajectory.csv
  std::span<const TruthAgentSample> truth_agents;   ///< truth_agents.csv (every agent)
  std::span<const GroundTruthRow> vehicles;         ///< truth_vehicles.csv
  std::span<const TimeInterval> outages;            ///< the agent's GNSS outages, true time
};

/// The whole evaluation.
struct MapEvalResult {
  std::string agent;
  MapEvalConfig config;
  TrajectoryErrors fused, gnss, odometry;
  std::uint64_t outages = 0;  ///< GNSS outage intervals
  MapAccuracy map;
  DynamicRemnants remnants;
};

/// Evaluates a map build. kInvalidArgument when the agent has no truth rows.
[[nodiscard]] Result<MapEvalResult> evaluate_map_build(const MapEvalInputs& inputs, const StaticWorld& world,
                                                       const MapEvalConfig& config = {});

/// The result as a JSON document (2-space indent; NaN and infinities as null).
[[nodiscard]] std::string map_eval_json(const MapEvalResult& result);

}  // namespace cooptraj::metrics
