#pragma once
/// @file types.hpp
/// Small types shared by the detection stages: clusters, 2D points and the
/// per-frame counters.

#include <cstdint>
#include <vector>

namespace cooptraj::detection {

/// One cluster: indices into the cloud's `points` (what any segmentation,
/// e.g. a CNN backend, hands to box fitting).
using Cluster = std::vector<std::uint32_t>;

/// A point of the ground plane (bird's-eye view) in the LiDAR frame [m].
struct Point2 {
  double x = 0;
  double y = 0;
  bool operator==(const Point2&) const = default;
};

/// What happened to the points and clusters of one frame (all counts).
struct DetectionCounters {
  std::uint64_t points_in = 0;            ///< points handed in
  std::uint64_t points_non_finite = 0;    ///< NaN / inf coordinates, dropped
  std::uint64_t points_outside_roi = 0;   ///< outside the range / height limits
  std::uint64_t points_self_vehicle = 0;  ///< inside the self-vehicle box
  std::uint64_t points_ground = 0;        ///< classified as ground
  std::uint64_t points_above_objects = 0; ///< higher above the local ground than any object
  std::uint64_t points_obstacle = 0;      ///< left for clustering
  std::uint64_t clusters = 0;             ///< clusters found (before size checks)
  std::uint64_t clusters_too_few_points = 0;   ///< below min_points (1-2 point blobs)
  std::uint64_t clusters_too_many_points = 0;  ///< above max_points
  std::uint64_t clusters_oversized = 0;        ///< footprint above max_footprint_m (walls)
  std::uint64_t clusters_bad_indices = 0;      ///< given clusters with out-of-range / non-finite indices
  std::uint64_t clusters_split_at_seam = 0;    ///< on the rotation seam: one side kept (seam_gap)
  std::uint64_t clusters_split = 0;            ///< too large for one road user: clustered again into pieces
  std::uint64_t clusters_split_side_by_side = 0;  ///< people side by side: cut in two (split_side_by_side)
  std::uint64_t boxes_seam_twins = 0;          ///< the other side of an object on the seam (seam_twin_speed_mps)
  std::uint64_t boxes_low_score = 0;      ///< fitted, below min_score
  std::uint64_t boxes_unknown_dropped = 0;  ///< unknown class with keep_unknown = false
  std::uint64_t boxes_overlap_suppressed = 0;  ///< mostly inside a box of more points (a fragment of it)
  std::uint64_t boxes_split_fragments = 0;     ///< pieces of a split cluster too short for a car, or truck-sized: dropped
  std::uint64_t boxes = 0;                ///< boxes returned

  /// Adds `other` field by field (totals over frames).
  DetectionCounters& operator+=(const DetectionCounters& other);
};

}  // namespace cooptraj::detection
