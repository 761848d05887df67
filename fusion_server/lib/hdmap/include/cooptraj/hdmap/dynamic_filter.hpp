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
#include <optional>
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

/// The free-space check (in the spirit of Removert and ERASOR: a point a later scan sees through was not static):
/// one scan as a range image, asked about map points in its sensor frame.
struct RangeImageConfig {
  double azimuth_resolution_deg = 0.4;    ///< pixel width (twice a VLP-32C's firing step at 600 rpm) [deg]
  double elevation_resolution_deg = 0.5;  ///< pixel height [deg]
  double margin_m = 0.5;                  ///< a return this much beyond a point is "seen through" [m] ...
  double margin_fraction = 0.02;          ///< ... plus this fraction of the point's range
  double hit_tolerance_m = 0.3;           ///< a return this close to a point's range is a hit [m]
};

/// A scan's range image: per pixel the nearest return's range.
class RangeImage {
 public:
  /// `points`: the scan in its sensor frame.
  RangeImage(std::span<const MapPoint> points, const RangeImageConfig& config);
  /// What the scan says of a point given in its sensor frame: unknown outside the image, in an empty pixel or
  /// behind the pixel's return; a hit within hit_tolerance_m; seen through when the return lies beyond it by the
  /// margin.
  [[nodiscard]] FreeSpace classify(float x, float y, float z) const noexcept;

 private:
  [[nodiscard]] std::optional<std::size_t> pixel(float x, float y, float z) const noexcept;
  RangeImageConfig config_;
  int columns_ = 0, rows_ = 0;
  double min_elevation_deg_ = -30;
  std::vector<float> range_;  ///< nearest return per pixel, +inf = none
};

/// Removes from `points` (in place, order kept) those inside any of `boxes` (same frame), grown as configured.
DynamicFilterCounts remove_points_in_boxes(std::vector<MapPoint>& points, std::span<const DetectedBox> boxes,
                                           const DynamicFilterConfig& config);

}  // namespace cooptraj::hdmap
