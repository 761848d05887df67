#include "cooptraj/cnn_seg/cnn_segmenter.hpp"

#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {

namespace {

const CnnSegConfig& checked(const CnnSegConfig& config) {
  if (config.model.num_classes < 1 ||
      static_cast<std::size_t>(config.model.num_classes) != config.cluster.class_labels.size()) {
    throw ConfigError("cnn_seg: model.num_classes is " + std::to_string(config.model.num_classes) +
                      " but cluster.class_labels has " + std::to_string(config.cluster.class_labels.size()) +
                      " labels");
  }
  return config;
}

}  // namespace

CnnSegmenter::CnnSegmenter(const CnnSegConfig& config) : CnnSegmenter(config, load_model_files(config.model)) {}

CnnSegmenter::CnnSegmenter(const CnnSegConfig& config, const ModelBytes& model)
    : generator_(checked(config).features),
      model_(model, config.model, config.features.rows, config.features.cols),
      clusterer_(config.cluster, config.features) {}

Status CnnSegmenter::segment(std::span<const lidar::LidarPoint> points, std::vector<CnnCluster>& clusters) {
  clusters.clear();
  ++stats_.frames;
  generator_.generate(points, features_);
  const FeatureStats& f = features_.stats;
  stats_.points_in += f.points_in;
  stats_.points_used += f.points_used;
  stats_.non_finite += f.non_finite;
  stats_.outside_height += f.outside_height;
  stats_.outside_grid += f.outside_grid;

  if (Status s = model_.infer(features_, outputs_); !s) {
    ++stats_.frames_failed;
    return s;
  }
  if (Status s = clusterer_.cluster(outputs_, features_, points, clusters, &cluster_stats_); !s) {
    ++stats_.frames_failed;
    return s;
  }
  stats_.clusters += clusters.size();
  return Status::ok();
}

}  // namespace cooptraj::cnn_seg
