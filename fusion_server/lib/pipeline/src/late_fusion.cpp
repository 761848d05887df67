#include "cooptraj/pipeline/late_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::pipeline {
namespace {

/// Boxes whose bounding square spans more cells than this are compared with
/// every box instead of being filed in the grid.
constexpr std::int64_t kMaxCellsPerBox = 256;

/// Cell coordinate of a map coordinate. Clamped before the integer cast (no
/// UB for huge values); the grid key keeps only 16 bits per axis, so far-apart
/// cells may share a key, which adds candidates but never loses one.
std::int64_t cell_of(double v_m, double cell_m) {
  const double c = std::floor(v_m / cell_m);
  return static_cast<std::int64_t>(std::clamp(c, -1e15, 1e15));
}

std::uint32_t cell_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint32_t>(static_cast<std::uint16_t>(ix)) << 16U) |
         static_cast<std::uint32_t>(static_cast<std::uint16_t>(iy));
}

double bounding_radius(const OrientedBox2D& b) { return 0.5 * std::hypot(b.length, b.width); }

bool classes_agree(ObjectClass a, ObjectClass b) {
  return a == b || a == ObjectClass::kUnknown || b == ObjectClass::kUnknown;
}

Eigen::Matrix3d to_matrix(const Covariance3& c) {
  Eigen::Matrix3d m;
  m << c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8];
  return m;
}

Covariance3 to_array(const Eigen::Matrix3d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)};
}

/// The information matrix C^-1 of a covariance, or of sigma^2 I when C is not
/// symmetric positive definite (e.g. all zero = unknown).
Eigen::Matrix3d information(const Covariance3& c, double default_sigma_m) {
  const Eigen::Matrix3d m = to_matrix(c);
  const bool finite = m.allFinite();
  const bool symmetric = finite && (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + m.cwiseAbs().maxCoeff());
  if (symmetric) {
    const Eigen::LLT<Eigen::Matrix3d> llt(m);
    if (llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 1e-9) {
      return llt.solve(Eigen::Matrix3d::Identity());
    }
  }
  return Eigen::Matrix3d::Identity() / (default_sigma_m * default_sigma_m);
}

tracking::Detection to_detection(const DetectedBox& b) {
  tracking::Detection d;
  d.x = b.center_x;
  d.y = b.center_y;
  d.z = b.center_z;
  d.length = b.length;
  d.width = b.width;
  d.height = b.height;
  d.yaw = b.yaw;
  d.score = b.score;
  d.object_class = b.class_label;
  d.position_covariance = b.position_covariance;
  return d;
}

}  // namespace

config::Problems problems(const FusionConfig& c) {
  config::Problems out;
  const config::Range<double> positive{0.0, std::numeric_limits<double>::infinity(), true, true};  // finite, > 0
  config::require_in(out, "iou_threshold", c.iou_threshold, config::Range{0.0, 1.0, false, true});
  config::require_in(out, "grid_cell", c.grid_cell_m, positive);
  config::require_in(out, "default_position_sigma", c.default_position_sigma_m, positive);
  return out;
}

void validate(const FusionConfig& c) { config::throw_if_problems("fusion", problems(c)); }

LateFusion::LateFusion(const FusionConfig& config) : config_(config) { validate(config_); }

void LateFusion::consider(std::uint32_t a, std::uint32_t b) {
  if (agents_[a] == agents_[b]) return;  // one agent's boxes are never fused with each other
  if (config_.require_same_class && !classes_agree(classes_[a], classes_[b])) return;
  ++stats_.iou_evaluations;
  const double iou = config_.iou == IouKind::kBev ? iou_bev(shapes_[a].bev, shapes_[b].bev) : iou_3d(shapes_[a], shapes_[b]);
  if (iou > config_.iou_threshold) edges_.push_back({a, b, iou});
}

void LateFusion::find_pairs_all() {
  const auto n = static_cast<std::uint32_t>(shapes_.size());
  for (std::uint32_t a = 0; a < n; ++a) {
    for (std::uint32_t b = a + 1; b < n; ++b) consider(a, b);
  }
}

void LateFusion::find_pairs_grid() {
  const auto n = static_cast<std::uint32_t>(shapes_.size());
  const double cell = config_.grid_cell_m;
  struct Span {
    std::int64_t x0, x1, y0, y1;
  };
  std::vector<Span> spans(n);
  std::vector<bool> is_oversized(n, false);
  cell_keys_.clear();
  oversized_.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    const OrientedBox2D& b = shapes_[i].bev;
    const double r = bounding_radius(b);
    Span s{cell_of(b.cx - r, cell), cell_of(b.cx + r, cell), cell_of(b.cy - r, cell), cell_of(b.cy + r, cell)};
    spans[i] = s;
    if ((s.x1 - s.x0 + 1) * (s.y1 - s.y0 + 1) > kMaxCellsPerBox) {
      is_oversized[i] = true;
      oversized_.push_back(i);
      continue;
    }
    for (std::int64_t ix = s.x0; ix <= s.x1; ++ix) {
      for (std::int64_t iy = s.y0; iy <= s.y1; ++iy) {
        cell_keys_.push_back((static_cast<std::uint64_t>(cell_key(ix, iy)) << 32U) | i);
      }
    }
  }
  std::sort(cell_keys_.begin(), cell_keys_.end());
  seen_.assign(n, UINT32_MAX);
  for (std::uint32_t a = 0; a < n; ++a) {
    if (is_oversized[a]) continue;
    const Span& s = spans[a];
    for (std::int64_t ix = s.x0; ix <= s.x1; ++ix) {
      for (std::int64_t iy = s.y0; iy <= s.y1; ++iy) {
        const std::uint64_t lo = static_cast<std::uint64_t>(cell_key(ix, iy)) << 32U;
        // Entries of one cell are sorted by index: start just after `a`.
        auto it = std::upper_bound(cell_keys_.begin(), cell_keys_.end(), lo | a);
        for (; it != cell_keys_.end() && (*it & 0xFFFFFFFF00000000ULL) == lo; ++it) {
          const auto b = static_cast<std::uint32_t>(*it & 0xFFFFFFFFULL);
          if (seen_[b] == a) continue;
          seen_[b] = a;
          consider(a, b);
        }
      }
    }
  }
  // Oversized boxes meet every box once (pairs of two oversized boxes once).
  for (const std::uint32_t o : oversized_) {
    for (std::uint32_t b = 0; b < n; ++b) {
      if (b == o || (is_oversized[b] && b < o)) continue;
      consider(std::min(o, b), std::max(o, b));
    }
  }
}

tracking::DetectionBatch LateFusion::fuse(std::span<const MapBox> boxes, std::span<const std::string> agent_ids,
                                          TimestampNs stamp_ns, CandidateSearch search) {
  stats_ = FusionStats{};
  stats_.boxes_in = boxes.size();
  valid_.clear();
  shapes_.clear();
  agents_.clear();
  classes_.clear();
  edges_.clear();
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const MapBox& m = boxes[i];
    const OrientedBox3D shape = to_oriented_box(m.box);
    const bool score_ok = std::isfinite(m.box.score);
    if (!is_valid(shape) || !score_ok || m.agent_index >= agent_ids.size()) {
      ++stats_.boxes_invalid;
      continue;
    }
    valid_.push_back(static_cast<std::uint32_t>(i));
    shapes_.push_back(shape);
    agents_.push_back(m.agent_index);
    classes_.push_back(m.box.class_label);
  }
  if (search == CandidateSearch::kGrid) {
    find_pairs_grid();
  } else {
    find_pairs_all();
  }
  stats_.candidate_pairs = edges_.size();

  // Adjacency in compressed rows.
  const std::size_t n = valid_.size();
  std::vector<std::uint32_t> offsets(n + 1, 0);
  for (const Edge& e : edges_) {
    ++offsets[e.a + 1];
    ++offsets[e.b + 1];
  }
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  std::vector<std::uint32_t> neighbour(2 * edges_.size());
  std::vector<double> neighbour_iou(2 * edges_.size());
  for (const Edge& e : edges_) {
    neighbour[fill[e.a]] = e.b;
    neighbour_iou[fill[e.a]++] = e.iou;
    neighbour[fill[e.b]] = e.a;
    neighbour_iou[fill[e.b]++] = e.iou;
  }

  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0U);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const float sa = boxes[valid_[a]].box.score;
    const float sb = boxes[valid_[b]].box.score;
    if (sa != sb) return sa > sb;
    if (agents_[a] != agents_[b]) return agents_[a] < agents_[b];
    return a < b;
  });

  tracking::DetectionBatch out;
  out.stamp_ns = stamp_ns;
  out.detections.reserve(n);
  std::vector<bool> assigned(n, false);
  std::vector<std::uint32_t> members;
  std::vector<double> member_iou;
  for (const std::uint32_t keeper : order) {
    if (assigned[keeper]) continue;
    assigned[keeper] = true;
    members.clear();
    members.push_back(keeper);
    // Best unassigned partner per other agent: scan neighbours, keep the best
    // per agent in `members` (the cluster is small, a linear search is enough).
    member_iou.assign(1, 1.0);
    for (std::uint32_t k = offsets[keeper]; k < offsets[keeper + 1]; ++k) {
      const std::uint32_t cand = neighbour[k];
      if (assigned[cand]) continue;
      const double iou = neighbour_iou[k];
      bool placed = false;
      for (std::size_t m = 1; m < members.size(); ++m) {
        if (agents_[members[m]] != agents_[cand]) continue;
        placed = true;
        if (iou > member_iou[m] || (iou == member_iou[m] && cand < members[m])) {
          members[m] = cand;
          member_iou[m] = iou;
        }
      }
      if (!placed) {
        members.push_back(cand);
        member_iou.push_back(iou);
      }
    }
    for (std::size_t m = 1; m < members.size(); ++m) assigned[members[m]] = true;
    std::sort(members.begin() + 1, members.end(), [&](std::uint32_t a, std::uint32_t b) {
      return agents_[a] != agents_[b] ? agents_[a] < agents_[b] : a < b;
    });

    // The kept box as its sensor measured it: where, when, and from where
    // (which faces of the object it could see).
    const MapBox& kept = boxes[valid_[keeper]];
    tracking::Detection det = to_detection(kept.box);
    det.x = kept.measured_x_m;
    det.y = kept.measured_y_m;
    det.capture_offset_ns = std::clamp<DurationNs>(kept.capture_ns - stamp_ns, -kNsPerSecond, kNsPerSecond);
    det.has_sensor = true;
    det.sensor_x = kept.sensor_x_m;
    det.sensor_y = kept.sensor_y_m;
    det.visible_length = kept.box.visible_length;
    det.visible_width = kept.box.visible_width;
    if (config_.merge == MergeStrategy::kCovarianceWeighted && members.size() > 1) {
      Eigen::Matrix3d info_sum = Eigen::Matrix3d::Zero();
      Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
      for (const std::uint32_t m : members) {
        const DetectedBox& b = boxes[valid_[m]].box;
        const Eigen::Matrix3d info = information(b.position_covariance, config_.default_position_sigma_m);
        info_sum += info;
        weighted += info * Eigen::Vector3d(b.center_x, b.center_y, b.center_z);
      }
      const Eigen::Matrix3d P = info_sum.inverse();
      const Eigen::Vector3d x = P * weighted;
      det.x = x.x();
      det.y = x.y();
      det.z = x.z();
      det.capture_offset_ns = 0;  // a blend of the boxes brought to the fusion instant
      det.visible_length = det.visible_width = 0;  // ... whose faces are no one sensor's
      det.position_covariance = to_array(0.5 * (P + P.transpose()));
    }
    det.observed_by.reserve(members.size());
    for (const std::uint32_t m : members) det.observed_by.push_back(agent_ids[agents_[m]]);
    stats_.boxes_merged += members.size() - 1;
    out.detections.push_back(std::move(det));
  }
  stats_.detections_out = out.detections.size();
  return out;
}

}  // namespace cooptraj::pipeline
