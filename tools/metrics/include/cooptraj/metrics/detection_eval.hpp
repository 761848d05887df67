#pragma once
/// @file detection_eval.hpp
/// Accuracy of a LiDAR detector against the simulator's ground truth, in the
/// LiDAR frame of one agent, by range bin.
///
/// For every detection frame (one rotation, stamped on the agent's clock):
///  - the true time is the stamp minus the agent's clock offset;
///  - every truth vehicle other than the agent itself is interpolated to the
///    instant the rotating LiDAR swept its azimuth (rotation start + the
///    azimuth's share of the period; the rotation starts at `scan_phase_deg`),
///    and expressed in the LiDAR frame through the agent's true body pose
///    (truth_agents.csv, interpolated) and the LiDAR mount;
///  - a vehicle with at least `min_points` LiDAR returns from this agent at
///    the nearest truth tick must be found (recall); one with fewer but some
///    returns is "don't care" (finding it is no false positive, missing it no
///    miss); detections are matched one-to-one, nearest centres first, within
///    `match_distance_m` (bird's-eye);
///  - a detection matched to nothing is a false positive; those within
///    `match_distance_m` of static clutter (clutter.csv) are also counted as
///    clutter detections (the map filter removes them later).
/// Range = bird's-eye distance of the true centre from the LiDAR (for false
/// positives: of the detection).

#include <cstdint>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::metrics {

/// A truth vehicle at one tick (truth_vehicles.csv).
struct TruthVehicleSample {
  std::uint64_t id = 0;
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0, heading_deg = 0;
  double length_m = 0, width_m = 0, height_m = 0;
  std::map<std::string, std::uint32_t, std::less<>> points_by_agent;  ///< visible_by
  std::string agent;  ///< non-empty: this vehicle is that agent
};

/// An agent's true body pose at one tick (truth_agents.csv).
struct TruthAgentSample {
  std::string agent;
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0, roll_deg = 0, pitch_deg = 0, heading_deg = 0;
  double clock_offset_s = 0;
};

/// A static clutter box (clutter.csv), map frame.
struct ClutterSample {
  std::uint64_t id = 0;
  std::string kind;
  double x_m = 0, y_m = 0;    ///< box centre [m]
  double z_m = 0;             ///< box centre height (the simulator: ground + height / 2) [m]
  double heading_deg = 0;     ///< yaw of the length axis, ENU [deg]
  double length_m = 0, width_m = 0, height_m = 0;  ///< [m]; 0 when the lenient reader found no box columns
};

/// One detected box of a frame (the `edge_agent detect` CSV, LiDAR frame).
struct DetectionSample {
  std::uint64_t frame = 0;
  TimestampNs time_ns = 0;  ///< rotation stamp, agent clock
  double x_m = 0, y_m = 0, z_m = 0, length_m = 0, width_m = 0, height_m = 0, yaw_rad = 0;
  double score = 0;
  std::string label;
  std::uint32_t points = 0;
};

/// CSV readers; malformed rows are skipped and counted in `skipped`. A
/// missing column is an error naming the file and the column.
[[nodiscard]] Result<std::vector<TruthVehicleSample>> read_truth_vehicles(std::istream& in, std::string_view name,
                                                                          std::size_t& skipped);
[[nodiscard]] Result<std::vector<TruthAgentSample>> read_truth_agents(std::istream& in, std::string_view name,
                                                                      std::size_t& skipped);
[[nodiscard]] Result<std::vector<ClutterSample>> read_clutter(std::istream& in, std::string_view name,
                                                              std::size_t& skipped);
/// As read_truth_agents and read_clutter, but a malformed row is an error
/// (kInvalidArgument "name:line: reason"), and clutter needs its box columns
/// (z_m, heading_deg, length, width, height): for evaluations that must not
/// silently drop truth (map eval).
[[nodiscard]] Result<std::vector<TruthAgentSample>> read_truth_agents_strict(std::istream& in, std::string_view name);
[[nodiscard]] Result<std::vector<ClutterSample>> read_clutter_strict(std::istream& in, std::string_view name);
[[nodiscard]] Result<std::vector<DetectionSample>> read_detections(std::istream& in, std::string_view name,
                                                                   std::size_t& skipped);

/// An agent's true body pose (T_map_base) at `t`, interpolated between the
/// samples of `series` (one agent's, sorted by time); nullopt outside them.
[[nodiscard]] std::optional<Pose> truth_agent_pose_at(const std::vector<TruthAgentSample>& series, TimestampNs t);

/// Settings of the evaluation.
struct DetectionEvalConfig {
  std::string agent = "cav1";
  Pose3D lidar_mount;                     ///< T_base_lidar [m, rad]
  double rotation_period_s = 0.1;         ///< 600 rpm
  double scan_phase_deg = 0;              ///< azimuth where rotations start (Velodyne: clockwise from +x) [deg]
  std::uint32_t min_points = 20;          ///< truth vehicles with fewer returns are don't care
  double match_distance_m = 2.0;          ///< bird's-eye centre gate [m]
  std::vector<double> range_bins_m{0, 20, 40, 60};  ///< bin edges [m]
};

/// Metrics of one range bin.
struct DetectionRangeBin {
  double from_m = 0, to_m = 0;
  std::uint64_t truth = 0;           ///< vehicles that had to be found
  std::uint64_t found = 0;           ///< of them, matched
  std::uint64_t detections = 0;      ///< detections matched to a vehicle (incl. don't care) or false
  std::uint64_t false_positives = 0;
  std::uint64_t clutter_detections = 0;  ///< false positives on static clutter
  double recall = 0, precision = 0;
  double median_centre_error_m = 0;  ///< bird's-eye, matched
  double median_heading_error_deg = 0;  ///< modulo 180, matched
  double median_length_error_m = 0, median_width_error_m = 0;  ///< |detected - true|, matched
};

/// The whole evaluation.
struct DetectionEvalResult {
  std::uint64_t frames = 0;
  std::uint64_t frames_without_pose = 0;  ///< outside the truth's time span (skipped)
  std::vector<DetectionRangeBin> bins;
  DetectionRangeBin overall;  ///< over all bins (from the first edge to the last)
};

/// Evaluates `detections` against the truth. kInvalidArgument when the agent
/// has no truth rows.
[[nodiscard]] Result<DetectionEvalResult> evaluate_detections(const std::vector<TruthVehicleSample>& vehicles,
                                                              const std::vector<TruthAgentSample>& agents,
                                                              const std::vector<ClutterSample>& clutter,
                                                              const std::vector<DetectionSample>& detections,
                                                              const DetectionEvalConfig& config);

}  // namespace cooptraj::metrics
