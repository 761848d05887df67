#pragma once
/// @file cnn_segmenter.hpp
/// Apollo-style CNN segmentation of one LiDAR rotation, the three stages of
/// the paper's section "Object detection based on Apollo CNN segmentation":
/// feature map -> OpenCV DNN inference -> cell clustering. The result is a
/// list of point clusters for the box fitter; no boxes are made here.
///
///   CnnSegmenter seg(config);              // throws IoError / ConfigError
///   std::vector<CnnCluster> clusters;
///   if (Status s = seg.segment(cloud.points, clusters); !s) { count, log }

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/cnn_seg/cluster2d.hpp"
#include "cooptraj/cnn_seg/cnn_model.hpp"
#include "cooptraj/cnn_seg/feature_map.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::cnn_seg {

/// Everything the segmenter needs. `model.num_classes` must equal
/// `cluster.class_labels.size()`.
struct CnnSegConfig {
  FeatureMapConfig features;  ///< grid and feature channels
  ModelConfig model;          ///< model files and blob names
  ClusterConfig cluster;      ///< clustering thresholds and class labels
};

/// Counters since construction.
struct SegmenterStats {
  std::uint64_t frames = 0;          ///< segment() calls
  std::uint64_t frames_failed = 0;   ///< calls that returned an error status
  std::uint64_t points_in = 0;       ///< points offered
  std::uint64_t points_used = 0;     ///< points that landed in a grid cell
  std::uint64_t non_finite = 0;      ///< NaN / infinite points skipped
  std::uint64_t outside_height = 0;  ///< points outside the height limits
  std::uint64_t outside_grid = 0;    ///< points outside the grid
  std::uint64_t clusters = 0;        ///< clusters returned
};

/// Feature map, network and clustering of one configuration. Not
/// thread-safe: one instance per thread.
class CnnSegmenter {
 public:
  /// Loads the model files named in `config.model` (see load_model_files) and
  /// checks the network (see CnnModel). Throws IoError / ConfigError naming the file.
  explicit CnnSegmenter(const CnnSegConfig& config);
  /// Same with a model already in memory.
  CnnSegmenter(const CnnSegConfig& config, const ModelBytes& model);

  /// Segments one cloud (sensor frame). Bad points are skipped and counted;
  /// an inference failure returns its status with `clusters` empty. Never throws.
  Status segment(std::span<const lidar::LidarPoint> points, std::vector<CnnCluster>& clusters);

  /// Counters since construction.
  [[nodiscard]] const SegmenterStats& stats() const noexcept { return stats_; }
  /// Feature map of the last segment() call.
  [[nodiscard]] const FeatureMap& last_features() const noexcept { return features_; }
  /// Network outputs of the last successful inference.
  [[nodiscard]] const CnnOutputs& last_outputs() const noexcept { return outputs_; }
  /// Clustering counters of the last segment() call.
  [[nodiscard]] const ClusterStats& last_cluster_stats() const noexcept { return cluster_stats_; }

 private:
  FeatureGenerator generator_;
  CnnModel model_;
  CellClusterer clusterer_;
  FeatureMap features_;
  CnnOutputs outputs_;
  ClusterStats cluster_stats_;
  SegmenterStats stats_;
};

}  // namespace cooptraj::cnn_seg
