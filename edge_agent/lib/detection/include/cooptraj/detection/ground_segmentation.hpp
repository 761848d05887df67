#pragma once
/// @file ground_segmentation.hpp
/// Ground segmentation on a polar grid (sectors x radial bins). In each sector
/// the walk goes outward bin by bin and tracks the local ground height and
/// slope: a bin's lowest point continues the ground when it is within
/// `max_step_m + tan(max_slope_rad) * distance` of the height predicted from
/// the previous ground bin (slopes, crowned roads, curbs), unless the bin rises
/// and spreads over `obstacle_spread_m` (an object standing there). Points up
/// to `ground_threshold_m` above their bin's ground are ground. No global plane.

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// Splits points into ground and obstacles; keeps the ground height map of the
/// last frame for box fitting. Reuses its buffers from frame to frame.
class GroundSegmenter {
 public:
  /// `max_range_m`: the polar grid's extent (the ROI's max range) [m].
  /// Throws cooptraj::ConfigError for a non-positive sector count, bin length or range.
  GroundSegmenter(const GroundConfig& config, double max_range_m);

  /// Classifies the points `candidates` (indices into `cloud`, all finite).
  /// Obstacle indices go to `obstacles`, ground indices to `ground` when it is
  /// not null (both cleared first). Counts points_ground, points_above_objects
  /// and points_obstacle in `counters`.
  void segment(const lidar::PointCloud& cloud, std::span<const std::uint32_t> candidates,
               std::vector<std::uint32_t>& obstacles, std::vector<std::uint32_t>* ground, DetectionCounters& counters);

  /// The local ground height [m, LiDAR frame] at (x, y) estimated in the last
  /// `segment` call (the nominal -sensor_height outside the grid or before any call).
  [[nodiscard]] double ground_z_at(double x_m, double y_m) const;

 private:
  [[nodiscard]] std::int32_t cell_of(float x, float y) const;

  GroundConfig config_;
  double max_range_m_;
  std::size_t bins_;
  double tan_slope_;
  float inv_bin_;          ///< 1 / bin_length_m [1/m]
  float sectors_per_rad_;  ///< sector_count / (2 pi) [1/rad]
  std::vector<float> cell_min_z_;
  std::vector<float> cell_max_z_;
  std::vector<float> cell_ground_z_;
  std::vector<std::int32_t> point_cell_;
};

}  // namespace cooptraj::detection
