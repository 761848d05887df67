#pragma once
/// @file preprocess.hpp
/// First stage: drop non-finite points, points outside the region of interest
/// and points on the self vehicle.

#include <cstdint>
#include <vector>

#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// Writes the indices of the points of `cloud` that pass `roi` to `kept`
/// (cleared first, cloud order) and counts the others in `counters`
/// (points_in, points_non_finite, points_outside_roi, points_self_vehicle).
void filter_roi(const lidar::PointCloud& cloud, const RoiConfig& roi, std::vector<std::uint32_t>& kept,
                DetectionCounters& counters);

}  // namespace cooptraj::detection
