#include "cooptraj/edge/detection_stage.hpp"

#include <cmath>
#include <limits>

#include "cooptraj/detection/config_yaml.hpp"

namespace cooptraj::cnn_seg {

// The CNN settings as one flat section (bound here to keep the cnn_seg library free of YAML).
void bind(config::Node& n, CnnSegConfig& c) {
  n.required("model_path", c.model.model_path);
  n.optional("config_path", c.model.config_path);
  n.optional("input_name", c.model.input_name);
  n.optional("offset_output", c.model.offset_output);
  n.optional("objectness_output", c.model.objectness_output);
  n.optional("confidence_output", c.model.confidence_output);
  n.optional("height_output", c.model.height_output);
  n.optional("class_output", c.model.class_output);
  n.optional("num_classes", c.model.num_classes, config::Range{1, 64});
  n.optional("rows", c.features.rows);
  n.optional("cols", c.features.cols);
  n.optional("range_m", c.features.range_m);
  n.optional("min_height_m", c.features.min_height_m);
  n.optional("max_height_m", c.features.max_height_m);
  n.optional("objectness_threshold", c.cluster.objectness_threshold);
  n.optional("confidence_threshold", c.cluster.confidence_threshold);
  n.optional("height_threshold_m", c.cluster.height_threshold_m);
  n.optional("min_points", c.cluster.min_points);
  // The grid's and the clustering's rules, as their constructors check them.
  n.check(problems(c.features));
  n.check(problems(c.cluster));
}

}  // namespace cooptraj::cnn_seg

namespace cooptraj::edge {

void bind(config::Node& node, DetectionStageConfig& c) {
  node.optional("backend", c.backend, kDetectionBackendNames);
  if (node.has("cnn_seg")) node.required("cnn_seg", c.cnn);
  detection::bind(node, c.detector);
  if (c.backend == DetectionStageConfig::Backend::kCnnSeg && c.cnn.model.model_path.empty()) {
    node.fail("cnn_seg", "backend cnn_seg needs cnn_seg.model_path (CoopTraj ships no weights: bring your own)");
  }
}

DetectionStage::DetectionStage(const DetectionStageConfig& config) : config_(config), detector_(config.detector) {
  if (config_.backend == DetectionStageConfig::Backend::kCnnSeg) {
    segmenter_ = std::make_unique<cnn_seg::CnnSegmenter>(config_.cnn);
    source_ = [this](const lidar::PointCloud& cloud) {
      std::vector<cnn_seg::CnnCluster> out;
      (void)segmenter_->segment(cloud.points, out);  // a failed frame gives no clusters (counted by the segmenter)
      return out;
    };
  }
}

DetectionStage::DetectionStage(const DetectionStageConfig& config, ClusterSource source)
    : config_(config), detector_(config.detector), source_(std::move(source)) {
  config_.backend = DetectionStageConfig::Backend::kCnnSeg;
}

DetectionStage::~DetectionStage() = default;

detection::DetectionResult DetectionStage::detect(const lidar::PointCloud& cloud) {
  if (!source_) return detector_.detect(cloud);
  clusters_ = source_(cloud);
  std::vector<detection::Cluster> point_sets;
  point_sets.reserve(clusters_.size());
  // Centroid of each CNN cluster, to give each fitted box its cluster's class and score.
  std::vector<std::array<double, 2>> centroid(clusters_.size(), {0.0, 0.0});
  for (std::size_t i = 0; i < clusters_.size(); ++i) {
    point_sets.push_back(clusters_[i].point_indices);
    std::size_t n = 0;
    for (const std::uint32_t p : clusters_[i].point_indices) {
      if (p >= cloud.points.size()) continue;
      centroid[i][0] += cloud.points[p].x_m;
      centroid[i][1] += cloud.points[p].y_m;
      ++n;
    }
    if (n > 0) {
      centroid[i][0] /= static_cast<double>(n);
      centroid[i][1] /= static_cast<double>(n);
    }
  }
  detection::DetectionResult result = detector_.detect_clusters(cloud, point_sets);
  for (DetectedBox& b : result.boxes) {
    const double reach = 0.5 * std::hypot(b.length, b.width);
    double best = std::numeric_limits<double>::infinity();
    const cnn_seg::CnnCluster* owner = nullptr;
    for (std::size_t i = 0; i < clusters_.size(); ++i) {
      const double d = std::hypot(centroid[i][0] - b.center_x, centroid[i][1] - b.center_y);
      if (d <= reach && d < best) {
        best = d;
        owner = &clusters_[i];
      }
    }
    if (owner == nullptr) continue;
    if (owner->label != ObjectClass::kUnknown) b.class_label = owner->label;
    b.score = 0.5F * (b.score + owner->score);
  }
  return result;
}

}  // namespace cooptraj::edge
