#pragma once
/// @file detector.hpp
/// The LiDAR object detector: point cloud in, 3D boxes out, in the LiDAR frame.
///   filter_roi -> GroundSegmenter -> GridClusterer (or PCL) -> BoxFitter.
/// Pure: no files, no middleware, no clock; one instance per sensor, not
/// thread-safe (buffers are reused between frames).

#include <memory>
#include <span>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/detection/box_fitting.hpp"
#include "cooptraj/detection/clustering.hpp"
#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/ground_segmentation.hpp"
#include "cooptraj/detection/side_by_side.hpp"
#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// The boxes of one frame and what happened on the way.
struct DetectionResult {
  std::vector<DetectedBox> boxes;  ///< LiDAR frame
  DetectionCounters counters;      ///< this frame
};

/// Runs the pipeline.
class Detector {
 public:
  /// Validates `config` (throws cooptraj::ConfigError).
  explicit Detector(const DetectorConfig& config);
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  /// Detects the objects of one cloud (e.g. a rotation). Never throws on bad
  /// points: they are counted in the result.
  [[nodiscard]] DetectionResult detect(const lidar::PointCloud& cloud);

  /// Fits boxes to clusters found elsewhere (e.g. a CNN segmentation): ground
  /// heights come from a ground segmentation of `cloud`; indices out of range
  /// or of non-finite points are skipped and counted; size checks as in `detect`.
  [[nodiscard]] DetectionResult detect_clusters(const lidar::PointCloud& cloud, std::span<const Cluster> clusters);

  /// The clusters of the last `detect` call (after the size checks) — for
  /// inspection and tests.
  [[nodiscard]] const std::vector<Cluster>& last_clusters() const noexcept { return kept_clusters_; }
  /// The ground points of the last call.
  [[nodiscard]] const std::vector<std::uint32_t>& last_ground() const noexcept { return ground_; }

  /// Totals over every call.
  [[nodiscard]] const DetectionCounters& totals() const noexcept { return totals_; }
  [[nodiscard]] const DetectorConfig& config() const noexcept { return config_; }

 private:
  void fit_all(const lidar::PointCloud& cloud, std::span<const Cluster> clusters, DetectionResult& result);
  /// Clusters again the clusters too large for one road user (ClusterConfig::split_levels).
  void split_large(const lidar::PointCloud& cloud, std::vector<Cluster>& clusters, DetectionCounters& counters);
  /// Cuts the clusters of two people side by side in two (ClusterConfig::split_side_by_side); the pieces go to
  /// the end, with split_large's.
  void split_side_by_side(const lidar::PointCloud& cloud, std::vector<Cluster>& clusters,
                          DetectionCounters& counters);
  /// True when no road user of the cluster's height has a footprint that large.
  [[nodiscard]] bool too_large(const lidar::PointCloud& cloud, const Cluster& cluster);
  /// Drops boxes mostly inside a box of more points (DetectorConfig::max_overlap_of_smaller)
  /// and the smaller of two seam twins (DetectorConfig::seam_twin_speed_mps) of a
  /// rotation spanning `rotation_ns`.
  void suppress_fragments(DetectionResult& result, DurationNs rotation_ns);

  DetectorConfig config_;
  GroundSegmenter ground_segmenter_;
  GridClusterer grid_;
  std::vector<GridClusterer> split_grids_;  ///< one per split level, finer each
  std::vector<Cluster> split_pending_, split_next_, split_pieces_;
  std::vector<Point2> split_points_;
  std::size_t first_split_piece_ = 0;  ///< clusters_ from here on came out of split_large or split_side_by_side
  SideBySide side_by_side_;
  SideBySideConfig side_by_side_config_;
  std::vector<Cluster> side_by_side_pieces_;
  std::unique_ptr<PclEuclideanClusterer> pcl_;
  BoxFitter fitter_;
  BeamProfile beams_;
  OcclusionMap occlusion_;
  std::vector<std::int32_t> labels_;  ///< per point: its cluster, -1 none (occlusion map)
  std::vector<std::uint32_t> roi_;
  std::vector<std::uint32_t> obstacles_;
  std::vector<std::uint32_t> ground_;
  std::vector<Cluster> clusters_;
  std::vector<Cluster> kept_clusters_;
  std::vector<std::size_t> order_;  ///< suppress_fragments scratch
  std::vector<bool> keep_;
  DetectionCounters totals_;
};

}  // namespace cooptraj::detection
