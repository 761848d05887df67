// The detection pipeline: ROI -> ground -> clusters -> boxes.

#include "cooptraj/detection/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/detection/box_fitting.hpp"
#include "cooptraj/detection/preprocess.hpp"

namespace cooptraj::detection {
namespace {

const DetectorConfig& validated(const DetectorConfig& config) {
  validate(config);
  return config;
}

/// The grids of the split levels (half the cell) span this range [m]: beyond
/// it the returns of one object are too sparse for a finer grid to separate
/// anything. The pieces of a split cluster lose its points beyond (the far
/// end of a wall, say); a cluster with no two pieces within stays whole.
constexpr double kSplitRangeM = 60.0;

/// The clustering settings of split level `level` (1, 2, ...): half the cell
/// (not below 0.1 m), the link distances across the line of sight scaled by
/// f = split_scale^level and those along it by f^2 (the long radial links
/// join a vehicle's roof scan lines, and walls and hedges beside a car too).
ClusterConfig split_config(const ClusterConfig& base, std::size_t level) {
  ClusterConfig c = base;
  const double f = std::pow(base.split_scale, static_cast<double>(level));
  c.cell_size_m = std::max(0.1, 0.5 * base.cell_size_m);
  c.base_distance_m *= f;
  c.distance_per_range *= f;
  c.max_distance_m *= f;
  c.radial_base_distance_m *= f * f;
  c.radial_distance_per_range *= f * f;
  c.radial_max_distance_m *= f * f;
  return c;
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
  // Two people side by side: each of a pedestrian's height, together one pedestrian's width deep and at most two
  // pedestrians' length (plus the window between them) long.
  const ClassSize& person = config_.box.pedestrian;
  side_by_side_config_.min_height_m = person.min_height_m;
  side_by_side_config_.max_height_m = person.max_height_m;
  side_by_side_config_.max_depth_m = person.max_width_m;
  side_by_side_config_.max_length_m = 2 * person.max_length_m + side_by_side_config_.window_m;
  side_by_side_config_.min_length_m = 2 * side_by_side_config_.min_side_m + side_by_side_config_.window_m;
  side_by_side_config_.valley_ratio = config_.cluster.side_by_side_valley_ratio;
  side_by_side_config_.head_drop_m = config_.cluster.side_by_side_head_drop_m;
  side_by_side_config_.min_side_points = config_.cluster.min_points;
  split_grids_.reserve(config_.cluster.split_levels);
  for (std::size_t level = 1; level <= config_.cluster.split_levels; ++level) {
    split_grids_.emplace_back(split_config(config_.cluster, level), std::min(config_.roi.max_range_m, kSplitRangeM));
  }
}

Detector::~Detector() = default;

DetectionResult Detector::detect(const lidar::PointCloud& cloud) {
  DetectionResult result;
  first_split_piece_ = std::numeric_limits<std::size_t>::max();
  filter_roi(cloud, config_.roi, roi_, result.counters);
  ground_segmenter_.segment(cloud, roi_, obstacles_, &ground_, result.counters);
  if (pcl_) {
    pcl_->cluster(cloud, obstacles_, clusters_);
  } else {
    grid_.cluster(cloud, obstacles_, clusters_);
    split_large(cloud, clusters_, result.counters);
    split_side_by_side(cloud, clusters_, result.counters);
  }
  fit_all(cloud, clusters_, result);
  totals_ += result.counters;
  return result;
}

DetectionResult Detector::detect_clusters(const lidar::PointCloud& cloud, std::span<const Cluster> clusters) {
  DetectionResult result;
  first_split_piece_ = std::numeric_limits<std::size_t>::max();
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

bool Detector::too_large(const lidar::PointCloud& cloud, const Cluster& cluster) {
  split_points_.clear();
  std::uint32_t lowest = cluster.front();
  float z_hi = -std::numeric_limits<float>::infinity();
  for (const auto i : cluster) {
    const auto& p = cloud.points[i];
    split_points_.push_back({p.x_m, p.y_m});
    if (p.z_m < cloud.points[lowest].z_m) lowest = i;
    z_hi = std::max(z_hi, p.z_m);
  }
  // Most clusters are small: no side of any enclosing rectangle exceeds the
  // diagonal of the axis-aligned one, so those need no hull.
  const BoxFitConfig& b = config_.box;
  const Point2 extent = axis_aligned_extent(split_points_);
  if (std::hypot(extent.x, extent.y) <= std::min(b.car.max_width_m, b.truck.max_width_m)) return false;
  const auto& low = cloud.points[lowest];
  const double height = z_hi - std::min<double>(low.z_m, ground_segmenter_.ground_z_at(low.x_m, low.y_m));
  const auto rect = min_area_rectangle(convex_hull(drop_interior_points(split_points_)));
  if (!rect) return false;
  const double length = std::max(rect->length, rect->width), width = std::min(rect->length, rect->width);
  const bool truck_tall = height >= b.truck.min_height_m;
  const double max_length = truck_tall ? b.truck.max_length_m : b.car.max_length_m;
  const double max_width = truck_tall ? b.truck.max_width_m : b.car.max_width_m;
  return length > max_length || width > max_width;
}

void Detector::split_large(const lidar::PointCloud& cloud, std::vector<Cluster>& clusters, DetectionCounters& counters) {
  first_split_piece_ = clusters.size();
  if (split_grids_.empty()) return;
  split_pending_.clear();
  // Clusters that fit stay where they are; the others move to the pending list.
  std::size_t out = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (clusters[c].size() >= config_.cluster.min_points && too_large(cloud, clusters[c])) {
      split_pending_.push_back(std::move(clusters[c]));
    } else {
      if (out != c) clusters[out] = std::move(clusters[c]);
      ++out;
    }
  }
  clusters.resize(out);
  first_split_piece_ = out;
  for (std::size_t level = 0; level < split_grids_.size() && !split_pending_.empty(); ++level) {
    split_next_.clear();
    for (auto& c : split_pending_) {
      split_grids_[level].cluster(cloud, c, split_pieces_);
      if (split_pieces_.size() < 2) {
        clusters.push_back(std::move(c));  // one piece: nothing to split
        continue;
      }
      ++counters.clusters_split;
      for (auto& piece : split_pieces_) {
        const bool again = level + 1 < split_grids_.size() && piece.size() >= config_.cluster.min_points &&
                           too_large(cloud, piece);
        (again ? split_next_ : clusters).push_back(std::move(piece));
      }
    }
    std::swap(split_pending_, split_next_);
  }
  for (auto& c : split_pending_) clusters.push_back(std::move(c));
}

void Detector::split_side_by_side(const lidar::PointCloud& cloud, std::vector<Cluster>& clusters,
                                  DetectionCounters& counters) {
  if (!config_.cluster.split_side_by_side) return;
  side_by_side_pieces_.clear();
  std::size_t out = 0;
  const std::size_t first_piece = std::min(first_split_piece_, clusters.size());
  std::size_t moved_pieces = 0;  // pieces of split_large that moved down with the clusters kept
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    Cluster& cluster = clusters[c];
    std::optional<SideBySideCut> cut;
    if (cluster.size() >= 2 * side_by_side_config_.min_window_points) {
      std::uint32_t lowest = cluster.front();
      for (const auto i : cluster) {
        if (cloud.points[i].z_m < cloud.points[lowest].z_m) lowest = i;
      }
      const double ground_z = ground_segmenter_.ground_z_at(cloud.points[lowest].x_m, cloud.points[lowest].y_m);
      cut = side_by_side_.cut(cloud, cluster, ground_z, side_by_side_config_);
    }
    if (!cut) {
      if (out != c) clusters[out] = std::move(cluster);
      moved_pieces += c >= first_piece ? 1 : 0;
      ++out;
      continue;
    }
    ++counters.clusters_split_side_by_side;
    const double ch = std::cos(cut->heading);
    const double sh = std::sin(cut->heading);
    Cluster first, second;
    for (const auto i : cluster) {
      const auto& p = cloud.points[i];
      (p.x_m * ch + p.y_m * sh > cut->u ? second : first).push_back(i);
    }
    side_by_side_pieces_.push_back(std::move(first));
    side_by_side_pieces_.push_back(std::move(second));
  }
  clusters.resize(out);
  // The clusters kept keep their order: the whole ones, then split_large's pieces, then these pieces.
  first_split_piece_ = out - moved_pieces;
  for (auto& piece : side_by_side_pieces_) clusters.push_back(std::move(piece));
}

void Detector::fit_all(const lidar::PointCloud& cloud, std::span<const Cluster> clusters, DetectionResult& result) {
  auto& n = result.counters;
  if (config_.box.min_tall_vehicle_fill > 0) {
    beams_.build(cloud);
    fitter_.set_beam_profile(&beams_);
  }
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
    // A piece of a split cluster that is no pedestrian or cyclist must show a
    // car's face: the rest of a split wall, hedge or tree is dropped, and so
    // is a truck-sized piece (a truck is cut from its neighbours at the
    // coarse grid already; a tall, long piece is a building's face).
    const bool person = fit->box.class_label == ObjectClass::kPedestrian || fit->box.class_label == ObjectClass::kCyclist;
    if (c >= first_split_piece_ && !person &&
        (fit->box.class_label == ObjectClass::kTruck ||
         std::max(fit->visible.length, fit->visible.width) < config_.cluster.split_min_vehicle_length_m)) {
      ++n.boxes_split_fragments;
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
