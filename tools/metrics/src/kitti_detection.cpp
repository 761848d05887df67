#include "cooptraj/metrics/kitti_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/oriented_box.hpp"
#include "sample_stats.hpp"

namespace cooptraj::metrics {
namespace {

using tracking::kitti::Calibration;
using tracking::kitti::CameraBox;

bool contains(const std::vector<std::string>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

using detail::median;

/// A box in the Velodyne frame: footprint and vertical extent.
struct VeloBox {
  OrientedBox2D bev;
  double z_min = 0, z_max = 0;
};

/// The pixel where the rectified-camera point lands in image 2; false when it
/// is behind the camera or outside the image.
bool in_view(const Eigen::Vector3d& rect, const Calibration& calib, const KittiDetectionEvalConfig& config) {
  if (!calib.has_p2) return true;  // nothing to tell: everything counts
  const Eigen::Vector3d q = calib.P2 * rect.homogeneous();
  if (!(q.z() > 0.1)) return false;
  const double u = q.x() / q.z(), v = q.y() / q.z();
  return u >= 0 && v >= 0 && u < config.image_width_px && v < config.image_height_px;
}

std::uint32_t points_inside(const VeloBox& box, std::span<const Eigen::Vector3f> points) {
  const double c = std::cos(box.bev.yaw), s = std::sin(box.bev.yaw);
  const double hl = 0.5 * box.bev.length, hw = 0.5 * box.bev.width;
  const double reach2 = hl * hl + hw * hw;
  std::uint32_t n = 0;
  for (const auto& p : points) {
    const double dx = p.x() - box.bev.cx, dy = p.y() - box.bev.cy;
    if (dx * dx + dy * dy > reach2 || p.z() < box.z_min || p.z() > box.z_max) continue;
    const double u = c * dx + s * dy, w = -s * dx + c * dy;
    if (std::abs(u) <= hl && std::abs(w) <= hw) ++n;
  }
  return n;
}

double bev_iou(const OrientedBox2D& a, const OrientedBox2D& b) {
  const double inter = intersection_area(a, b);
  const double uni = area(a) + area(b) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

/// Share of the image box a = (x1 y1 x2 y2) inside b.
double image_overlap_of_a(const Eigen::Vector4d& a, const KittiObject& b) {
  const double w = std::min(a[2], b.x2) - std::max(a[0], b.x1);
  const double h = std::min(a[3], b.y2) - std::max(a[1], b.y1);
  const double own = (a[2] - a[0]) * (a[3] - a[1]);
  if (w <= 0 || h <= 0 || own <= 0) return 0;
  return w * h / own;
}

/// One label of a frame as the evaluation sees it.
struct Label {
  std::size_t index = 0;  ///< in the frame's labels
  VeloBox box;
  std::string type;
  bool view = false;
  double range_m = 0;
  std::uint32_t points = 0;
  int occluded = 0;
};

/// One detection of a frame, with what does not depend on the group.
struct Detection {
  std::size_t index = 0;  ///< in the frame's detections
  const DetectionSample* sample = nullptr;
  OrientedBox2D bev;
  bool countable = false;  ///< centre in the view and within range
  bool in_dontcare = false;
};

/// A group's view of one frame: the labels to find, the ignore regions and its detections.
struct GroupFrame {
  std::vector<const Label*> care, ignore;
  std::vector<const Detection*> detections;  ///< by score, highest first
};

/// Strict matching of one group in one frame at one IoU threshold; appends
/// (score, true positive) of every non-ignored detection to `ranked` and,
/// when `report` is set, writes the outcomes of the group's labels and detections.
void match_strict(const GroupFrame& g, double iou, const KittiDetectionEvalConfig& config,
                  std::vector<std::pair<double, bool>>& ranked, std::uint64_t& tp, std::uint64_t& fp,
                  KittiFrameReport* report) {
  auto mark_label = [&](const Label& l, KittiOutcome o) {
    if (report) report->labels[l.index] = o;
  };
  auto mark = [&](std::size_t k, KittiOutcome o) {
    if (report) report->detections[g.detections[k]->index] = o;
  };
  std::vector<char> taken(g.detections.size(), 0);
  auto take_best = [&](const Label& label) -> std::ptrdiff_t {
    for (std::size_t k = 0; k < g.detections.size(); ++k) {  // highest score first
      if (!taken[k] && bev_iou(label.box.bev, g.detections[k]->bev) >= iou) {
        taken[k] = 1;
        return static_cast<std::ptrdiff_t>(k);
      }
    }
    return -1;
  };
  for (const Label* label : g.care) {
    const auto k = take_best(*label);
    mark_label(*label, k < 0 ? KittiOutcome::kMissed : KittiOutcome::kFound);
    if (k < 0) continue;
    ++tp;
    mark(static_cast<std::size_t>(k), KittiOutcome::kFound);
    ranked.emplace_back(g.detections[static_cast<std::size_t>(k)]->sample->score, true);
  }
  for (const Label* label : g.ignore) {
    mark_label(*label, KittiOutcome::kIgnored);
    const auto k = take_best(*label);
    if (k >= 0) mark(static_cast<std::size_t>(k), KittiOutcome::kIgnored);
  }
  for (std::size_t k = 0; k < g.detections.size(); ++k) {
    if (taken[k]) continue;
    const Detection& d = *g.detections[k];
    mark(k, KittiOutcome::kIgnored);
    if (!d.countable || d.in_dontcare) continue;
    const double own = area(d.bev);
    bool ignored = false;
    for (const Label* label : g.ignore) {
      if (own > 0 && intersection_area(d.bev, label->box.bev) > config.ignore_overlap * own) ignored = true;
    }
    if (ignored) continue;
    mark(k, KittiOutcome::kFalse);
    ++fp;
    ranked.emplace_back(d.sample->score, false);
  }
}

struct LooseMatch {
  double distance_m = 0;
  double yaw_error_deg = 0;
};

/// One-to-one, nearest centres first, below the loose distance.
std::vector<LooseMatch> match_loose(const GroupFrame& g, double max_distance_m) {
  struct Pair {
    double d;
    std::size_t label, det;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < g.care.size(); ++i) {
    for (std::size_t k = 0; k < g.detections.size(); ++k) {
      const double d = std::hypot(g.care[i]->box.bev.cx - g.detections[k]->bev.cx,
                                  g.care[i]->box.bev.cy - g.detections[k]->bev.cy);
      if (d < max_distance_m) pairs.push_back({d, i, k});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<char> used_label(g.care.size(), 0), used_det(g.detections.size(), 0);
  std::vector<LooseMatch> out;
  for (const auto& p : pairs) {
    if (used_label[p.label] || used_det[p.det]) continue;
    used_label[p.label] = used_det[p.det] = 1;
    // Modulo 180 deg, folded to [0, 90].
    double e = std::abs(wrap_angle(2.0 * (g.care[p.label]->box.bev.yaw - g.detections[p.det]->bev.yaw))) / 2.0;
    out.push_back({p.d, e * 180.0 / std::numbers::pi});
  }
  return out;
}

}  // namespace

double average_precision(std::vector<std::pair<double, bool>> ranked, std::uint64_t positives, int levels) {
  if (positives == 0 || levels <= 0) return 0;
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> precision, recall;
  std::uint64_t tp = 0;
  for (std::size_t k = 0; k < ranked.size(); ++k) {
    tp += ranked[k].second ? 1 : 0;
    precision.push_back(static_cast<double>(tp) / static_cast<double>(k + 1));
    recall.push_back(static_cast<double>(tp) / static_cast<double>(positives));
  }
  // Interpolated precision: the highest precision at this recall or beyond.
  for (std::size_t k = precision.size(); k-- > 1;) precision[k - 1] = std::max(precision[k - 1], precision[k]);
  double sum = 0;
  const int first = levels == 11 ? 0 : 1;
  const int last = levels == 11 ? 10 : levels;
  for (int i = first; i <= last; ++i) {
    const double r = static_cast<double>(i) / static_cast<double>(levels == 11 ? 10 : levels);
    const auto it = std::lower_bound(recall.begin(), recall.end(), r - 1e-12);
    if (it != recall.end()) sum += precision[static_cast<std::size_t>(it - recall.begin())];
  }
  return sum / static_cast<double>(last - first + 1);
}

Result<KittiDetectionEvalResult> evaluate_kitti_detections(std::span<const KittiDetectionFrame> frames,
                                                           const KittiDetectionEvalConfig& config) {
  if (config.iou_thresholds.empty() || config.groups.empty()) {
    return Status{StatusCode::kInvalidArgument, "KITTI detection evaluation needs IoU thresholds and class groups"};
  }
  for (const double t : config.iou_thresholds) {
    if (!(t > 0 && t <= 1)) {
      return Status{StatusCode::kInvalidArgument, "IoU threshold outside (0, 1]: " + std::to_string(t)};
    }
  }
  const std::size_t n_groups = config.groups.size(), n_iou = config.iou_thresholds.size();
  KittiDetectionEvalResult result;
  result.frames = frames.size();
  result.groups.resize(n_groups);
  std::vector<std::vector<std::vector<std::pair<double, bool>>>> ranked(n_groups,
                                                                        std::vector<std::vector<std::pair<double, bool>>>(n_iou));
  std::vector<std::vector<double>> centre_errors(n_groups), yaw_errors(n_groups);
  for (std::size_t gi = 0; gi < n_groups; ++gi) {
    result.groups[gi].name = config.groups[gi].name;
    result.groups[gi].by_iou.resize(n_iou);
    for (std::size_t t = 0; t < n_iou; ++t) result.groups[gi].by_iou[t].iou = config.iou_thresholds[t];
  }

  for (const auto& frame : frames) {
    const Eigen::Affine3d T_rect_velo = frame.calib.T_rect_velo();
    std::vector<Label> labels;
    std::vector<const KittiObject*> dontcare;
    labels.reserve(frame.labels.size());
    for (std::size_t li = 0; li < frame.labels.size(); ++li) {
      const auto& o = frame.labels[li];
      if (o.type == "DontCare") {
        dontcare.push_back(&o);
        continue;
      }
      const auto v = tracking::kitti::to_vehicle(CameraBox{o.x, o.y, o.z, o.h, o.w, o.l, o.rotation_y}, frame.calib);
      Label l;
      l.index = li;
      l.box = {{v.x, v.y, v.length, v.width, v.yaw}, v.z - 0.5 * v.height, v.z + 0.5 * v.height};
      l.type = o.type;
      l.view = in_view(Eigen::Vector3d(o.x, o.y - 0.5 * o.h, o.z), frame.calib, config);
      l.range_m = std::hypot(v.x, v.y);
      l.points = points_inside(l.box, frame.points);
      l.occluded = o.occluded;
      labels.push_back(std::move(l));
    }
    std::vector<Detection> detections;
    detections.reserve(frame.detections.size());
    for (std::size_t di = 0; di < frame.detections.size(); ++di) {
      const auto& s = frame.detections[di];
      Detection d;
      d.index = di;
      d.sample = &s;
      d.bev = {s.x_m, s.y_m, s.length_m, s.width_m, s.yaw_rad};
      const Eigen::Vector3d rect = T_rect_velo * Eigen::Vector3d(s.x_m, s.y_m, s.z_m);
      d.countable = in_view(rect, frame.calib, config) && std::hypot(s.x_m, s.y_m) <= config.max_range_m;
      Eigen::Vector4d bbox;
      const CameraBox cam = tracking::kitti::to_camera(s.x_m, s.y_m, s.z_m, s.length_m, s.width_m, s.height_m,
                                                       s.yaw_rad, frame.calib);
      if (!dontcare.empty() && tracking::kitti::project_to_image(cam, frame.calib, bbox)) {
        bbox[0] = std::clamp(bbox[0], 0.0, static_cast<double>(config.image_width_px));
        bbox[2] = std::clamp(bbox[2], 0.0, static_cast<double>(config.image_width_px));
        bbox[1] = std::clamp(bbox[1], 0.0, static_cast<double>(config.image_height_px));
        bbox[3] = std::clamp(bbox[3], 0.0, static_cast<double>(config.image_height_px));
        for (const auto* dc : dontcare) {
          if (image_overlap_of_a(bbox, *dc) > config.ignore_overlap) d.in_dontcare = true;
        }
      }
      detections.push_back(d);
    }
    std::sort(detections.begin(), detections.end(),
              [](const Detection& a, const Detection& b) { return a.sample->score > b.sample->score; });

    KittiFrameReport report;
    report.name = frame.name;
    report.groups.resize(n_groups);
    report.labels.assign(frame.labels.size(), KittiOutcome::kNotScored);
    report.detections.assign(frame.detections.size(), KittiOutcome::kNotScored);
    for (std::size_t gi = 0; gi < n_groups; ++gi) {
      const KittiClassGroup& group = config.groups[gi];
      KittiGroupMetrics& m = result.groups[gi];
      GroupFrame g;
      for (const auto& l : labels) {
        if (contains(group.label_types, l.type)) {
          const bool care = l.view && l.range_m <= config.max_range_m && l.occluded <= config.max_occlusion &&
                            l.points >= config.min_points;
          (care ? g.care : g.ignore).push_back(&l);
        } else if (contains(group.ignored_types, l.type)) {
          g.ignore.push_back(&l);
        }
      }
      for (const auto& d : detections) {
        if (contains(group.detection_labels, d.sample->label)) g.detections.push_back(&d);
      }
      m.labels += g.care.size();
      m.ignored_labels += g.ignore.size();
      m.detections += g.detections.size();
      for (std::size_t t = 0; t < n_iou; ++t) {
        std::uint64_t tp = 0, fp = 0;
        match_strict(g, config.iou_thresholds[t], config, ranked[gi][t], tp, fp, t == 0 ? &report : nullptr);
        m.by_iou[t].true_positives += tp;
        m.by_iou[t].false_positives += fp;
        if (t == 0) {
          report.groups[gi].found = tp;
          report.groups[gi].false_positives = fp;
        }
      }
      const auto loose = match_loose(g, config.loose_distance_m);
      m.loose_found += loose.size();
      for (const auto& lm : loose) {
        centre_errors[gi].push_back(lm.distance_m);
        yaw_errors[gi].push_back(lm.yaw_error_deg);
      }
      report.groups[gi].labels = g.care.size();
      report.groups[gi].loose_found = loose.size();
    }
    result.frame_reports.push_back(std::move(report));
  }

  for (std::size_t gi = 0; gi < n_groups; ++gi) {
    KittiGroupMetrics& m = result.groups[gi];
    const auto ratio = [](std::uint64_t a, std::uint64_t b) {
      return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
    };
    for (std::size_t t = 0; t < n_iou; ++t) {
      auto& x = m.by_iou[t];
      x.recall = ratio(x.true_positives, m.labels);
      x.precision = ratio(x.true_positives, x.true_positives + x.false_positives);
      x.ap11 = average_precision(ranked[gi][t], m.labels, 11);
      x.ap40 = average_precision(ranked[gi][t], m.labels, 40);
    }
    m.loose_recall = ratio(m.loose_found, m.labels);
    m.median_centre_error_m = median(centre_errors[gi]);
    double sum = 0;
    for (const double e : centre_errors[gi]) sum += e;
    m.mean_centre_error_m =
        centre_errors[gi].empty() ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(centre_errors[gi].size());
    m.median_yaw_error_deg = median(yaw_errors[gi]);
  }
  return result;
}

}  // namespace cooptraj::metrics
