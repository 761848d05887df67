#pragma once
/// @file detection_stage.hpp
/// The agent's detection stage: one LiDAR rotation in, boxes out (LiDAR
/// frame), with the segmentation backend chosen by config:
///  - `geometric` (default): detection::Detector (ground removal, grid
///    clustering, convex hull + rotating calipers with heading correction);
///  - `cnn_seg`: the Apollo-style CNN segmentation (cnn_seg::CnnSegmenter,
///    weights the user supplies) finds the objects' points; the same box
///    fitting turns them into boxes; a box takes the CNN's class when the CNN
///    names one and the mean of both scores.
/// Pure apart from the CNN model files, which the segmenter reads once at
/// construction (IoError / ConfigError naming the file).

#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "cooptraj/cnn_seg/cluster2d.hpp"
#include "cooptraj/cnn_seg/cnn_segmenter.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/detection/detector.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::edge {

/// Settings of the detection stage.
struct DetectionStageConfig {
  enum class Backend : std::uint8_t { kGeometric, kCnnSeg };
  Backend backend = Backend::kGeometric;
  detection::DetectorConfig detector;  ///< ROI, ground, clustering (geometric), box fitting (both)
  cnn_seg::CnnSegConfig cnn;           ///< backend cnn_seg: model files, grid, thresholds
};

/// Binds `backend` (geometric | cnn_seg), `cnn_seg` (model_path, config_path,
/// input_name, output names, num_classes, rows, cols, range_m, min/max_height_m,
/// objectness/confidence thresholds, min_points) and every DetectorConfig key
/// at the same level, so an existing `detection:` section stays valid.
void bind(config::Node& node, DetectionStageConfig& config);

/// The spellings of `detection.backend` and of detect's --backend.
inline constexpr std::array<config::EnumName<DetectionStageConfig::Backend>, 2> kDetectionBackendNames{{
    {"geometric", DetectionStageConfig::Backend::kGeometric},
    {"cnn_seg", DetectionStageConfig::Backend::kCnnSeg},
}};

/// Finds the objects' points of a cloud (the CNN seam; tests inject their own).
using ClusterSource = std::function<std::vector<cnn_seg::CnnCluster>(const lidar::PointCloud&)>;

/// Runs the configured backend. One instance per sensor; not thread-safe.
class DetectionStage {
 public:
  /// Throws ConfigError for a bad config, IoError / ConfigError naming the
  /// model file when the CNN model cannot be used.
  explicit DetectionStage(const DetectionStageConfig& config);
  /// The cnn_seg path with clusters from `source` instead of the network.
  DetectionStage(const DetectionStageConfig& config, ClusterSource source);
  ~DetectionStage();
  DetectionStage(const DetectionStage&) = delete;
  DetectionStage& operator=(const DetectionStage&) = delete;

  /// Boxes of one cloud (LiDAR frame); bad points and clusters are counted in the result.
  [[nodiscard]] detection::DetectionResult detect(const lidar::PointCloud& cloud);

  [[nodiscard]] const DetectionStageConfig& config() const noexcept { return config_; }
  /// Totals of the box fitting and (geometric backend) segmentation over every call.
  [[nodiscard]] const detection::DetectionCounters& totals() const noexcept { return detector_.totals(); }

 private:
  DetectionStageConfig config_;
  detection::Detector detector_;
  std::unique_ptr<cnn_seg::CnnSegmenter> segmenter_;
  ClusterSource source_;
  std::vector<cnn_seg::CnnCluster> clusters_;
};

}  // namespace cooptraj::edge
