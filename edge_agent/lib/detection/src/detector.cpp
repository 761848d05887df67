// The detection pipeline: ROI -> ground -> clusters -> boxes.

#include "cooptraj/detection/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/detection/preprocess.hpp"

namespace cooptraj::detection {
namespace {

const DetectorConfig& validated(const DetectorConfig& config) {
  validate(config);
  return config;
}

}  // namespace

Detector::Detector(const DetectorConfig& config)
    : config_(validated(config)),
      ground_segmenter_(config_.ground, config_.roi.max_range_m),
      grid_(config_.cluster, config_.roi.max_range_m),
      fitter_(config_.box),
      occlusion_(config_.box.occlusion_sector_deg, config_.roi.max_range_m) {
  if (config_.cluster.backend == ClusterBackend::kPclEuclidean) {
    pcl_ = std::make_unique<PclEuclideanClusterer>(config_.cluster);
  }
}

Detector::~Detector() = default;

DetectionResult Detector::detect(const lidar::PointCloud& cloud) {
  DetectionResult result;
  filter_roi(cloud, config_.roi, roi_, result.counters);
  ground_segmenter_.segment(cloud, roi_, obstacles_, &ground_, result.counters);
  if (pcl_) {
    pcl_->cluster(cloud, obstacles_, clusters_);
  } else {
    grid_.cluster(cloud, obstacles_, clusters_);
  }
  fit_all(cloud, clusters_, result);
  totals_ += result.counters;
  return result;
}

DetectionResult Detector::detect_clusters(const lidar::PointCloud& cloud, std::span<const Cluster> clusters) {
  DetectionResult result;
  filter_roi(cloud, config_.roi, roi_, result.counters);
  ground_segmenter_.segment(cloud, roi_, obstacles_, &ground_, result.counters);
  // Keep only valid indices of finite points; a cluster that loses any is counted.
  clusters_.resize(clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    auto& out = clusters_[c];
    out.clear();
    bool bad = false;
    for (const auto i : clusters[c]) {
      if (i >= cloud.points.size()) {
        bad = true;
        continue;
      }
      const auto& p = cloud.points[i];
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) {
        bad = true;
        continue;
      }
      out.push_back(i);
    }
    result.counters.clusters_bad_indices += bad ? 1 : 0;
  }
  fit_all(cloud, clusters_, result);
  totals_ += result.counters;
  return result;
}

namespace {

/// When the rotating LiDAR saw a cluster: the mean firing time of its points
/// minus the frame stamp [ns] (clouds without per-point times, e.g. PCD or
/// KITTI files, give 0 = the frame stamp).
std::int32_t capture_offset_ns(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster) {
  double offset_ns = 0;
  std::size_t timed = 0;
  for (const auto i : cluster) {
    const TimestampNs t = cloud.points[i].stamp_ns;
    if (t == 0 || cloud.stamp_ns == 0) continue;
    offset_ns += static_cast<double>(t - cloud.stamp_ns);
    ++timed;
  }
  if (timed > 0) offset_ns /= static_cast<double>(timed);
  return static_cast<std::int32_t>(std::clamp(offset_ns, -1e9, 1e9));
}

/// The points of `cluster` fired on one side of the rotation seam, the side
/// with more points, when its firing times have a gap longer than `min_gap`
/// (see DetectorConfig::seam_gap_ns); nullopt when there is no such gap.
std::optional<Cluster> seam_side(const lidar::PointCloud& cloud, const Cluster& cluster, DurationNs min_gap) {
  if (min_gap <= 0 || cluster.size() < 2) return std::nullopt;
  TimestampNs lo = std::numeric_limits<TimestampNs>::max();
  TimestampNs hi = std::numeric_limits<TimestampNs>::min();
  for (const auto i : cluster) {
    const TimestampNs t = cloud.points[i].stamp_ns;
    if (t == 0) return std::nullopt;  // untimed points: nothing to tell
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  if (hi - lo <= min_gap) return std::nullopt;
  Cluster by_time = cluster;
  std::sort(by_time.begin(), by_time.end(),
            [&](std::uint32_t a, std::uint32_t b) { return cloud.points[a].stamp_ns < cloud.points[b].stamp_ns; });
  std::size_t split = 0;
  DurationNs widest = 0;
  for (std::size_t k = 1; k < by_time.size(); ++k) {
    const DurationNs gap = cloud.points[by_time[k]].stamp_ns - cloud.points[by_time[k - 1]].stamp_ns;
    if (gap > widest) {
      widest = gap;
      split = k;
    }
  }
  if (widest <= min_gap) return std::nullopt;
  const bool early = split >= by_time.size() - split;
  Cluster kept(early ? by_time.begin() : by_time.begin() + static_cast<std::ptrdiff_t>(split),
               early ? by_time.begin() + static_cast<std::ptrdiff_t>(split) : by_time.end());
  std::sort(kept.begin(), kept.end());
  return kept;
}

/// First to last firing time of a cloud; 0 without per-point times.
DurationNs rotation_span_ns(const lidar::PointCloud& cloud) {
  TimestampNs lo = std::numeric_limits<TimestampNs>::max();
  TimestampNs hi = std::numeric_limits<TimestampNs>::min();
  for (const auto& p : cloud.points) {
    if (p.stamp_ns == 0) continue;
    lo = std::min(lo, p.stamp_ns);
    hi = std::max(hi, p.stamp_ns);
  }
  return hi > lo ? hi - lo : 0;
}

}  // namespace

void Detector::fit_all(const lidar::PointCloud& cloud, std::span<const Cluster> clusters, DetectionResult& result) {
  auto& n = result.counters;
  kept_clusters_.clear();
  const bool occlusion = config_.box.expand_partial_views && config_.box.expand_only_if_hidden;
  if (occlusion) {
    labels_.assign(cloud.points.size(), -1);
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      for (const auto i : clusters[c]) labels_[i] = static_cast<std::int32_t>(c);
    }
    occlusion_.build(cloud, obstacles_, labels_);
  }
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const Cluster& whole = clusters[c];
    ++n.clusters;
    const std::optional<Cluster> one_side = seam_side(cloud, whole, config_.seam_gap_ns);
    if (one_side) ++n.clusters_split_at_seam;
    const Cluster& cluster = one_side ? *one_side : whole;
    if (cluster.size() < config_.cluster.min_points) {
      ++n.clusters_too_few_points;
      continue;
    }
    if (cluster.size() > config_.cluster.max_points) {
      ++n.clusters_too_many_points;
      continue;
    }
    // Local ground under the cluster: at its lowest point's cell.
    std::uint32_t lowest = cluster.front();
    for (const auto i : cluster) {
      if (cloud.points[i].z_m < cloud.points[lowest].z_m) lowest = i;
    }
    const double ground_z = ground_segmenter_.ground_z_at(cloud.points[lowest].x_m, cloud.points[lowest].y_m);
    auto fit = fitter_.fit(cloud, cluster, ground_z, occlusion ? &occlusion_ : nullptr, static_cast<std::int32_t>(c));
    if (!fit) {
      ++n.clusters_oversized;
      continue;
    }
    if (fit->box.class_label == ObjectClass::kUnknown && !config_.keep_unknown) {
      ++n.boxes_unknown_dropped;
      continue;
    }
    if (fit->box.score < config_.min_score) {
      ++n.boxes_low_score;
      continue;
    }
    kept_clusters_.push_back(cluster);
    fit->box.capture_offset_ns = capture_offset_ns(cloud, cluster);
    result.boxes.push_back(fit->box);
  }
  suppress_fragments(result, config_.seam_twin_speed_mps > 0 ? rotation_span_ns(cloud) : 0);
  n.boxes += result.boxes.size();
}

void Detector::suppress_fragments(DetectionResult& result, DurationNs rotation_ns) {
  const bool overlaps = config_.max_overlap_of_smaller < 1.0;
  const bool twins = config_.seam_twin_speed_mps > 0 && rotation_ns > 0;
  if ((!overlaps && !twins) || result.boxes.size() < 2) return;
  // Fired in the first / last fifth of the rotation.
  auto early = [&](const DetectedBox& b) { return b.capture_offset_ns < rotation_ns / 5; };
  auto late = [&](const DetectedBox& b) { return b.capture_offset_ns > rotation_ns - rotation_ns / 5; };
  auto seam_twins = [&](const DetectedBox& a, const DetectedBox& b) {
    if (!twins || !((early(a) && late(b)) || (late(a) && early(b)))) return false;
    const double gap_s = to_seconds(std::abs(static_cast<DurationNs>(a.capture_offset_ns) - b.capture_offset_ns));
    const double reach = 0.5 * std::max(a.length, b.length) + config_.seam_twin_speed_mps * gap_s;
    return std::hypot(a.center_x - b.center_x, a.center_y - b.center_y) < reach;
  };
  // Boxes of more points first: a fragment is the box with fewer points.
  order_.resize(result.boxes.size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
    return result.boxes[a].point_count > result.boxes[b].point_count;
  });
  keep_.assign(result.boxes.size(), true);
  for (std::size_t oi = 1; oi < order_.size(); ++oi) {
    const std::size_t i = order_[oi];
    const OrientedBox2D small = to_oriented_box(result.boxes[i]).bev;
    const double own_area = area(small);
    if (own_area <= 0) continue;
    for (std::size_t oj = 0; oj < oi; ++oj) {
      const std::size_t j = order_[oj];
      if (!keep_[j]) continue;
      if (seam_twins(result.boxes[i], result.boxes[j])) {
        keep_[i] = false;
        ++result.counters.boxes_seam_twins;
        break;
      }
      if (overlaps &&
          intersection_area(small, to_oriented_box(result.boxes[j]).bev) >= config_.max_overlap_of_smaller * own_area) {
        keep_[i] = false;
        ++result.counters.boxes_overlap_suppressed;
        break;
      }
    }
  }
  std::size_t out = 0;
  for (std::size_t i = 0; i < result.boxes.size(); ++i) {
    if (!keep_[i]) continue;
    if (out != i) {
      result.boxes[out] = result.boxes[i];
      kept_clusters_[out] = std::move(kept_clusters_[i]);
    }
    ++out;
  }
  result.boxes.resize(out);
  kept_clusters_.resize(out);
}

}  // namespace cooptraj::detection
