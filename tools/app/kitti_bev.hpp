#pragma once
/// @file kitti_bev.hpp
/// A bird's-eye picture of one evaluated KITTI frame, for a person to see what
/// the detector missed and where its false boxes are.

#include <filesystem>

#include "cooptraj/metrics/kitti_detection.hpp"

namespace cooptraj::tools {

/// Writes a PNG (0.1 m per pixel, x forward = up, 10 m grid, image 2's view
/// edges): LiDAR points grey by height; labels green when found, red when
/// missed, orange when ignored; detections cyan when they found a label,
/// magenta when false, yellow when ignored, blue when not scored (unknown).
/// IoError naming the file when it cannot be written.
void write_kitti_bev(const std::filesystem::path& png, const metrics::KittiDetectionFrame& frame,
                     const metrics::KittiFrameReport& report, const metrics::KittiDetectionEvalConfig& config);

}  // namespace cooptraj::tools
