#pragma once
/// @file dynamic_filter.hpp
/// Dynamic-object removal before a scan enters the map (paper section "HD
/// map"): the points inside the detector's boxes of the same scan go, each box
/// grown by a margin around and above it; the ground under a box stays (the
/// box's bottom is the lowest point of its cluster, above the ground the
/// detector removed). Counted per rule, for the map builder's report.
///
/// Pure: points and boxes in one frame (the LiDAR's), no files.

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/hdmap/tile_map.hpp"

namespace cooptraj::hdmap {

/// Dynamic-object removal settings.
struct DynamicFilterConfig {
  double box_margin_m = 0.3;    ///< each box grows by this on every side and on top [m]
  double below_bottom_m = 0.0;  ///< points this far below a box's bottom go too [m] (0: the ground under it stays)
};

/// What the filter removed, by rule.
struct DynamicFilterCounts {
  std::uint64_t kept = 0;
  std::uint64_t in_detected_box = 0;  ///< inside a detector box (grown by the margins)
  DynamicFilterCounts& operator+=(const DynamicFilterCounts& o) {
    kept += o.kept;
    in_detected_box += o.in_detected_box;
    return *this;
  }
};

/// Removes from `points` (in place, order kept) those inside any of `boxes` (same frame), grown as configured.
DynamicFilterCounts remove_points_in_boxes(std::vector<MapPoint>& points, std::span<const DetectedBox> boxes,
                                           const DynamicFilterConfig& config);

}  // namespace cooptraj::hdmap
