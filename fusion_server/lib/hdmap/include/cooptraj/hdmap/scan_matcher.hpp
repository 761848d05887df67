#pragma once
/// @file scan_matcher.hpp
/// Scan-to-map matching for the map builder (paper section "HD map": NDT
/// scan matching gives the LiDAR odometry): PCL's NormalDistributionsTransform
/// (Magnusson 2009) aligns one scan, voxel-downsampled, to a target built from
/// the recent keyframes (the local map), starting from a guess. PCL's types
/// stay inside the implementation.
///
/// Pure: points in memory, no files, no clock.

#include <memory>
#include <span>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/hdmap/tile_map.hpp"

namespace cooptraj::hdmap {

/// NDT settings (PCL's names in brackets).
struct ScanMatcherConfig {
  double resolution_m = 1.0;       ///< NDT cell edge [Resolution] [m]
  double step_size_m = 0.1;        ///< largest More-Thuente step [StepSize] [m]
  double epsilon = 0.01;           ///< convergence: smallest transformation change [TransformationEpsilon]
  int max_iterations = 30;         ///< [MaximumIterations]
  double source_voxel_m = 1.0;     ///< the scan is downsampled to this voxel edge before matching [m]
  double target_voxel_m = 0.2;     ///< the local map is downsampled to this voxel edge (NDT needs >= 6 points per cell) [m]
  std::size_t min_source_points = 100;  ///< fewer points after downsampling: no match attempted
  /// Without a motion measurement the guess may be metres off (a drive's first scans, a GNSS outage): NDT
  /// first aligns at this coarser cell edge (its basin is about one cell), then at resolution_m [m].
  double coarse_resolution_m = 3.0;
};

/// The outcome of one alignment.
struct ScanMatch {
  Pose T_map_sensor = Pose::Identity();  ///< the aligned scan's pose
  bool converged = false;                 ///< PCL converged within max_iterations
  int iterations = 0;
  double likelihood = 0;                  ///< NDT's score per point at the result (PCL's transformation likelihood)
  std::size_t source_points = 0;          ///< points matched (after downsampling)
};

/// One NDT target and its alignments.
class ScanMatcher {
 public:
  /// Throws cooptraj::ConfigError on an invalid configuration.
  explicit ScanMatcher(const ScanMatcherConfig& config);
  ~ScanMatcher();
  ScanMatcher(const ScanMatcher&) = delete;
  ScanMatcher& operator=(const ScanMatcher&) = delete;

  /// Replaces the target with `points` (map frame), downsampled to target_voxel_m.
  void set_target(std::span<const MapPoint> points);
  [[nodiscard]] bool has_target() const noexcept;
  /// Points in the target after downsampling.
  [[nodiscard]] std::size_t target_points() const noexcept;

  /// Aligns `scan` (sensor frame) to the target from `guess` (T_map_sensor).
  /// Without a target, or with too few points, returns the guess unconverged.
  /// `coarse_first`: align at coarse_resolution_m first (a guess from no measurement).
  [[nodiscard]] ScanMatch align(std::span<const MapPoint> scan, const Pose& guess, bool coarse_first = false);

  /// `points` downsampled to one centroid per voxel of edge `voxel_m` (intensity averaged).
  [[nodiscard]] static std::vector<MapPoint> downsample(std::span<const MapPoint> points, double voxel_m);

 private:
  struct Impl;
  ScanMatcherConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cooptraj::hdmap
