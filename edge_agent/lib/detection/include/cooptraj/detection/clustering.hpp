#pragma once
/// @file clustering.hpp
/// Obstacle clustering on a bird's-eye grid: occupied cells are linked to the
/// occupied cells inside a range-adaptive ellipse around the line of sight,
/// semi-axes d_t(r) = min(base_distance_m + distance_per_range * r, max_distance_m)
/// across it and d_r(r) (radial_* settings) along it (r: horizontal range of
/// the cell from the sensor); beyond d_t only cells of similar top height
/// (radial_height_tolerance_m) link. Connected components by union-find.
/// Linear in the number of points; the grid is reused.

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// The grid clustering backend.
class GridClusterer {
 public:
  /// `max_range_m`: half the grid's extent (the ROI's max range); points
  /// outside it are ignored. Throws cooptraj::ConfigError for bad sizes.
  GridClusterer(const ClusterConfig& config, double max_range_m);

  /// Clusters the points `indices` of `cloud` into `clusters` (its content is
  /// replaced): every cluster of any size (sizes are checked by the caller).
  /// Non-finite points and points outside the grid are left out.
  void cluster(const lidar::PointCloud& cloud, std::span<const std::uint32_t> indices, std::vector<Cluster>& clusters);

  /// The link distance across the line of sight, d_t, at horizontal range `range_m` [m].
  [[nodiscard]] double link_distance_m(double range_m) const;
  /// The link distance along the line of sight, d_r, at horizontal range `range_m` [m].
  [[nodiscard]] double radial_link_distance_m(double range_m) const;

 private:
  std::int32_t find(std::int32_t i);

  ClusterConfig config_;
  double max_range_m_;
  std::int32_t side_;  ///< cells per grid row
  std::vector<std::int32_t> grid_;   ///< cell -> occupied slot, -1 when empty
  std::vector<std::uint64_t> occupied_bits_;  ///< one bit per cell (a cache-friendly first test)
  std::vector<std::int32_t> occupied_cell_;  ///< slot -> cell
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> point_slot_;
  std::vector<std::int32_t> root_cluster_;
  /// The cell offsets (dx, dy) of a half plane inside the link ellipse, per
  /// range band and line-of-sight direction: list `band * kDirections + dir`
  /// is offsets_[list_begin_[i] .. list_begin_[i + 1]).
  static constexpr std::size_t kDirections = 64;  ///< over [0, pi): the ellipse is symmetric
  double band_m_ = 2.0;                            ///< range band width [m]
  std::vector<std::pair<std::int16_t, std::int16_t>> offsets_;
  std::vector<std::uint32_t> list_begin_;
  /// Per list: offsets_[list_begin_[i] .. list_short_end_[i]) lie within d_t
  /// (linked at any height), the rest only in the elongated part.
  std::vector<std::uint32_t> list_short_end_;
  std::vector<float> slot_top_z_;  ///< highest point per occupied slot [m]
};

/// The reference backend: pcl::EuclideanClusterExtraction with a fixed 3D
/// tolerance on a k-d tree (PCL stays inside pcl_euclidean.cpp).
class PclEuclideanClusterer {
 public:
  /// Throws cooptraj::ConfigError for a non-positive tolerance.
  explicit PclEuclideanClusterer(const ClusterConfig& config);
  ~PclEuclideanClusterer();
  PclEuclideanClusterer(const PclEuclideanClusterer&) = delete;
  PclEuclideanClusterer& operator=(const PclEuclideanClusterer&) = delete;

  /// Same contract as GridClusterer::cluster.
  void cluster(const lidar::PointCloud& cloud, std::span<const std::uint32_t> indices, std::vector<Cluster>& clusters);

 private:
  struct Impl;
  ClusterConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cooptraj::detection
