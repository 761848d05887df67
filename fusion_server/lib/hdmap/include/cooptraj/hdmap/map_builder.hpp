#pragma once
/// @file map_builder.hpp
/// The point-cloud map builder (paper section "HD map"), one scan at a time:
///  1. the scan (sensor frame, deskewed to its stamp by the caller) loses the
///     returns nearer than min_range_m (the vehicle itself) and beyond
///     max_range_m, then the points in the detector's boxes (dynamic_filter.hpp);
///  2. NDT aligns it to the local map (the last local_map_keyframes
///     keyframes), starting from the previous fused pose moved by the GNSS/INS
///     motion since the previous scan (without fixes: the wheel odometry, else
///     the previous odometry motion, constant velocity); a match that fails to converge or moves the
///     guess by more than max_match_correction_m / _deg is a failure, and the
///     motion model alone predicts (with matchless_* noise);
///  3. the pose filter (pose_filter.hpp) predicts with the odometry increment
///     T_prev_curr = T_map_prev^-1 T_map_ndt (x, y and yaw averaged with the
///     wheel odometry's, weighted by their variances) and updates with the GNSS/INS fix
///     at the stamp, when there is one (chi-square gated);
///  4. every keyframe_distance_m of fused travel the scan becomes a keyframe:
///     its points, in the map frame at the fused pose, enter the voxel tiles
///     and the local map.
/// Odometry alone (the increments chained from the first pose) and the GNSS
/// pose are kept beside the fused one for the trajectory table.
///
/// Pure: plain data in, rows and tiles out; time is the scans' stamps.

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/config/problems.hpp"
#include "cooptraj/hdmap/dynamic_filter.hpp"
#include "cooptraj/hdmap/pose_filter.hpp"
#include "cooptraj/hdmap/scan_matcher.hpp"
#include "cooptraj/hdmap/tile_map.hpp"
#include "cooptraj/hdmap/trajectory_file.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::hdmap {

/// Map builder settings (the YAML keys of `map build`'s config are these names).
struct MapBuildConfig {
  double keyframe_distance_m = 5.0;     ///< a keyframe every this much fused travel (the paper: 5 m) [m]
  double min_range_m = 3.0;             ///< nearer returns are the vehicle itself [m]
  double max_range_m = 80.0;            ///< farther returns are sparse and their angular error grows [m]
  std::size_t local_map_keyframes = 20; ///< the NDT target: the last this many keyframes
  double finished_tile_distance_m = 150.0;  ///< tiles farther from the vehicle are finished (written, freed) [m]
  double max_match_correction_m = 1.5;      ///< a match moving the guess further is a failure [m]
  double max_match_correction_deg = 3.0;    ///< likewise in rotation [deg]
  /// Odometry noise of one matched scan: sigma = odometry_sigma_m + odometry_sigma_per_m * distance, per axis.
  /// Measured, not wished: scans matched to a map built on RTK poses differ from those poses by 0.16 m / 0.22 deg
  /// RMS at 2.7 m per scan (a simulated freeway with traffic alongside), so the filter must not trust them more.
  double odometry_sigma_m = 0.05;        ///< [m]
  double odometry_sigma_per_m = 0.04;    ///< [m per m travelled]
  double odometry_sigma_deg = 0.25;      ///< roll, pitch, yaw of one matched scan [deg]
  double matchless_sigma_m = 0.3;        ///< per axis, one scan predicted by the motion model alone [m]
  double matchless_sigma_deg = 0.5;      ///< [deg]
  /// A fix's attitude noise (EgoState carries the position covariance only).
  double gnss_roll_pitch_sigma_deg = 0.05;  ///< [deg]
  double gnss_yaw_sigma_deg = 0.1;          ///< [deg]
  double min_position_sigma_m = 0.01;       ///< floor under a fix's reported position sigma [m]
  /// GNSS errors are correlated in time (multipath, atmosphere, the ambiguity search of RTK float; first-order
  /// Gauss-Markov models of them use correlation times of tens of seconds to minutes): fixes closer than this hold
  /// about one fix's information, so each update's covariance is scaled by correlation / interval (0 = white noise).
  /// 10 s is the short end of that range (the simulator's own noise uses 10 s, so it does not validate this value).
  double gnss_correlation_time_s = 10.0;    ///< [s]
  /// Wheel odometry (CAN speed and yaw rate): its noise per scan interval. Speed from wheel rotation is off by
  /// the tyre's effective radius (0.2-1 % with wear and pressure); a car does not slide sideways; a CAN yaw-rate
  /// sensor drifts by about 0.1 deg/s.
  double wheel_distance_sigma_fraction = 0.005;  ///< of the distance driven
  double wheel_lateral_sigma_m = 0.02;           ///< [m]
  double wheel_yaw_rate_sigma_deg_s = 0.1;       ///< [deg/s]
  ScanMatcherConfig matcher;
  PoseFilterConfig filter;
  TileMapConfig tiles;
  DynamicFilterConfig dynamic;
  /// The free-space check: each keyframe, as a range image, votes on the map voxels in its range; voxels above
  /// the ground band (ground_band_m over the body's ground plane, where grazing beams make ranges ambiguous)
  /// seen through more often than hit, at least free_space.min_seen_through times, are dropped.
  RangeImageConfig range_image;
  FreeSpaceRule free_space;
  double ground_band_m = 0.3;  ///< [m]
  /// Scans further apart than this (or out of order) are a time jump: left out (see add_scan) [s].
  double max_scan_gap_s = 1.0;
};

/// Every problem of `config`, keyed by its YAML key (empty when valid).
[[nodiscard]] config::Problems problems(const MapBuildConfig& config);
/// The YAML binding (the `map_build` section of deploy/config/map_build.yaml).
void bind(config::Node& node, MapBuildConfig& config);

/// A GNSS/INS fix at a scan's stamp.
struct GnssFix {
  Pose3D T_map_body;
  Matrix6d covariance = Matrix6d::Identity();  ///< (x, y, z, roll, pitch, yaw) [m^2, rad^2]
};

/// The covariance of a fix: its reported ENU position covariance (floored), the configured attitude noise.
[[nodiscard]] Matrix6d fix_covariance(const Covariance3& position_covariance, const MapBuildConfig& config);

/// The wheel odometry (CAN) over the interval since the previous scan.
struct WheelOdometry {
  double distance_m = 0;  ///< driven, signed (reverse < 0) [m]
  double yaw_rad = 0;     ///< turned, counter-clockwise positive [rad]
};

/// One scan for the builder.
struct ScanInput {
  TimestampNs stamp_ns = 0;           ///< the rotation's stamp (agent clock)
  std::vector<MapPoint> points;       ///< sensor frame, deskewed to stamp_ns
  std::span<const DetectedBox> boxes; ///< the detector's boxes of this scan, sensor frame
  std::optional<GnssFix> gnss;        ///< the fix at the stamp, if one covers it
  /// The body's motion since the previous scan from GNSS/INS (T_prev_curr), when fixes cover both stamps:
  /// the matching's starting guess (otherwise the odometry's previous motion, constant velocity).
  std::optional<Pose> motion_hint;
  /// CAN speed and yaw rate since the previous scan: fused with the scan match along the road, across it and in
  /// yaw, where a freeway's flat ground and sparse roadside leave NDT weak; the guess when there is no motion_hint.
  std::optional<WheelOdometry> wheel;
};

/// What one scan gave.
struct ScanOutput {
  TrajectoryRow row;
  bool keyframe = false;
  std::uint64_t map_points = 0;   ///< points it added to the map (keyframes only)
  ScanMatch match;                ///< the alignment (unconverged for the first scan)
  bool matched = false;           ///< the alignment was used
  GnssVerdict gnss;               ///< what became of the fix
};

/// Counters of a build.
struct MapBuildCounts {
  std::uint64_t scans = 0;
  std::uint64_t skipped_before_first_fix = 0;  ///< scans before GNSS placed the map (a drive with GNSS)
  std::uint64_t matched = 0;
  std::uint64_t match_failed = 0;
  std::uint64_t keyframes = 0;
  std::uint64_t gnss_accepted = 0;
  std::uint64_t gnss_rejected = 0;
  std::uint64_t gnss_resets = 0;
  std::uint64_t without_gnss = 0;              ///< scans no fix covered
  std::uint64_t with_wheel_odometry = 0;       ///< scans with CAN speed and yaw rate
  std::uint64_t points_in = 0;                 ///< returns offered
  std::uint64_t out_of_range = 0;              ///< nearer than min_range_m or beyond max_range_m
  DynamicFilterCounts dynamic;                 ///< the detector-box rule, over every scan
  double travelled_m = 0;                      ///< fused path length
  std::uint64_t time_jumps = 0;                ///< scans left out: stamp out of order or beyond max_scan_gap_s
  std::uint64_t gaps_bridged = 0;              ///< real gaps in the recording the timeline continued across
  std::uint64_t seen_through_voxels = 0;       ///< map voxels the free-space check dropped (finished tiles)
  std::uint64_t seen_through_points = 0;       ///< the scan points they held
};

/// The builder.
class MapBuilder {
 public:
  /// `T_base_sensor`: the LiDAR mount. `gnss_expected`: the drive has GNSS, so scans before the first fix are
  /// skipped (without it the map frame is the first scan's body frame). Throws cooptraj::ConfigError.
  MapBuilder(const MapBuildConfig& config, const Pose& T_base_sensor, bool gnss_expected);

  /// Without GNSS: where the first scan's body is in the map (a surveyed start, a roadside unit's pole); the map
  /// frame is the first body frame otherwise. Call before the first scan.
  void place_start(const Pose& T_map_body) { start_T_map_body_ = T_map_body; }

  /// One scan; nothing when it came before the first fix or was left out for a time jump.
  [[nodiscard]] std::optional<ScanOutput> add_scan(ScanInput scan);

  /// The sensor's motion over the last scan interval, in the sensor frame at its start, and the interval [s]:
  /// the deskew motion for the next scan when no GNSS covers it. None before two scans.
  [[nodiscard]] std::optional<std::pair<Pose, double>> last_sensor_motion() const;

  /// Tiles farther than finished_tile_distance_m from the vehicle, taken out.
  [[nodiscard]] std::vector<Tile> take_finished_tiles();
  /// Every remaining tile (at the end of the drive).
  [[nodiscard]] std::vector<Tile> take_all_tiles();

  /// The counters so far, the free-space check's (kept by the tiles) included.
  [[nodiscard]] MapBuildCounts counts() const noexcept;
  /// Voxels held in memory now.
  [[nodiscard]] std::size_t voxels() const noexcept { return tiles_.voxels(); }
  [[nodiscard]] const MapBuildConfig& config() const noexcept { return config_; }

 private:
  void add_keyframe(const std::vector<MapPoint>& points, const Pose& T_map_sensor);

  MapBuildConfig config_;
  Pose T_base_sensor_;
  bool gnss_expected_;
  ScanMatcher matcher_;
  PoseFilter filter_;
  KeyframeSelector keyframes_;
  VoxelTileMap tiles_;
  std::deque<std::vector<MapPoint>> local_map_;  ///< recent keyframes, map frame, downsampled
  std::optional<Pose> start_T_map_body_;         ///< place_start()
  std::optional<Pose> previous_T_map_body_;      ///< fused, previous scan
  std::optional<TimestampNs> previous_stamp_ns_;
  std::optional<TimestampNs> jump_stamp_ns_;     ///< the last scan left out for a time jump
  Pose increment_ = Pose::Identity();            ///< odometry motion over the previous interval (body frame)
  double increment_dt_s_ = 0;
  Pose odometry_T_map_body_ = Pose::Identity();  ///< odometry alone
  MapBuildCounts counts_;  ///< all but the free-space counts, which the tiles keep
};

}  // namespace cooptraj::hdmap
