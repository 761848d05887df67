#pragma once
// How far the returns of a cluster are from lying on smooth surfaces: the
// shape test that tells a vehicle from vegetation of the same size.

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// Local surface scatter of a cluster (buffers reused between calls).
///
/// At each of up to `max_queries` points of the cluster (evenly spread over
/// it), the cluster's points within `radius_m` give a 3x3 covariance; its
/// smallest eigenvalue over the sum of the three is the share of the spread
/// that lies off the best local plane: ~0 on a smooth panel (a car's doors,
/// bonnet, roof, a truck's box: range noise of a few cm against a patch of
/// `radius_m`), up to 1/3 for points filling a volume. A bush, hedge or tree
/// returns from leaves at many depths, so the share stays high everywhere.
/// A cluster of more than 1,024 points is thinned evenly first (the share is
/// a ratio of spreads: the same at any density). The result is the median over the query points that have at least
/// `min_neighbours` neighbours; -1 when fewer than `min_samples` have (too
/// few or too sparse returns to tell: a distant car's dozen points).
class SurfaceScatter {
 public:
  double median(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster, double radius_m,
                std::size_t max_queries = 48, std::size_t min_neighbours = 6, std::size_t min_samples = 10);

 private:
  struct Cell {
    std::uint64_t key;  // of the cell the point lies in
    float x, y, z;      // the point [m]
  };
  std::vector<Cell> cells_;  // sorted by key

  std::vector<double> shares_;
};

}  // namespace cooptraj::detection
