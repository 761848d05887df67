// Discontinuity (ID switch) detection: fuzzy score, gates, global assignment.

#include "cooptraj/postprocess/linking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cooptraj/common/error.hpp"

namespace cooptraj::postprocess {

double membership(double alpha, double alpha_thresh, double sigma) {
  const double a = std::abs(alpha);
  if (a < alpha_thresh) return 1.0;
  const double z = (a - alpha_thresh) / sigma;
  return std::exp(-0.5 * z * z);
}

namespace {

struct Offset {
  double downtrack_m = 0, crosstrack_m = 0;
};

// |downtrack change| may differ from the map-frame distance by a lane change
// and the lanes' curvature, not by more.
constexpr double kFrenetChordToleranceM = 4.0;
constexpr double kFrenetChordToleranceRatio = 0.05;
/// A lane's width, for the sideways displacement of a lane change [m] (the
/// widest usual lane: 3.75 m).
constexpr double kLaneWidthM = 3.75;

/// Downtrack and crosstrack of the new start relative to the old end: Frenet
/// when both have it on one reference line, else along and across the old
/// end's heading. Two reference lines (a ramp's and the freeway's) show as a
/// downtrack change the map-frame distance does not have.
Offset offset_of(const PieceEnd& old_end, const PieceEnd& new_start) {
  const double ex = new_start.x_m - old_end.x_m, ey = new_start.y_m - old_end.y_m;
  if (old_end.s_m && new_start.s_m) {
    const double ds = *new_start.s_m - *old_end.s_m;
    const double chord = std::hypot(ex, ey);
    if (std::abs(std::abs(ds) - chord) <= kFrenetChordToleranceM + kFrenetChordToleranceRatio * chord) {
      return {ds, (old_end.d_m && new_start.d_m) ? *new_start.d_m - *old_end.d_m : 0.0};
    }
  }
  const double c = std::cos(old_end.heading_rad), s = std::sin(old_end.heading_rad);
  return {ex * c + ey * s, ex * s - ey * c};  // crosstrack positive right
}

double squared(double x) { return x * x; }

/// Speed differences and residuals count beyond this many standard errors of the speeds.
constexpr double kSpeedErrorZ = 2.0;

struct EndSpeed {
  double mean_mps = 0;        ///< the speed across the gap
  double mean_sigma_mps = 0;  ///< its standard error (0: unknown)
  double diff_sigma_mps = 0;  ///< standard error of the difference of the two (0: unknown)
};

EndSpeed end_speed(const PieceEnd& a, const PieceEnd& b) {
  if (!(a.speed_sigma_mps > 0) || !(b.speed_sigma_mps > 0)) return {0.5 * (a.speed_mps + b.speed_mps), 0, 0};
  const double wa = 1.0 / squared(a.speed_sigma_mps), wb = 1.0 / squared(b.speed_sigma_mps);
  return {(wa * a.speed_mps + wb * b.speed_mps) / (wa + wb), std::sqrt(1.0 / (wa + wb)),
          std::hypot(a.speed_sigma_mps, b.speed_sigma_mps)};
}

/// |lane id change| from the old end to the new start; 0 when either is unknown.
int lanes_changed(const PieceEnd& old_end, const PieceEnd& new_start) {
  return old_end.lane_id && new_start.lane_id ? std::abs(*new_start.lane_id - *old_end.lane_id) : 0;
}

}  // namespace

LinkScore score_link(const PieceEnd& old_end, const PieceEnd& new_start, const LinkConfig& config) {
  LinkScore score;
  // The new piece may start a little before the old one ends: the tracker
  // coasted the old track a few ticks while it already had the new one.
  const DurationNs max_overlap_ns = static_cast<DurationNs>(config.max_overlap_s * 1e9);
  if (new_start.time_ns <= old_end.time_ns - max_overlap_ns ||
      (max_overlap_ns == 0 && new_start.time_ns <= old_end.time_ns)) {
    score.gate = LinkGate::kNotAfter;
    return score;
  }
  const double dt = to_seconds(new_start.time_ns - old_end.time_ns);  // < 0 when they overlap
  score.gap_s = dt;
  if (dt > config.horizon_s) {
    score.gate = LinkGate::kBeyondHorizon;
    return score;
  }
  const double adt = std::abs(dt);
  const auto [ds, dd] = offset_of(old_end, new_start);
  // Lane consistency.
  score.lane_change = lanes_changed(old_end, new_start);
  const bool lane_jump = score.lane_change > config.max_lane_change;
  if (lane_jump || std::abs(dd) > config.lateral_tolerance_m + config.max_lateral_speed_mps * adt) {
    score.gate = LinkGate::kLane;
    return score;
  }
  // Displacement across the gap against the ends' speed: within the ends'
  // position error plus a speed band that widens with the gap. With both
  // speeds' standard errors known, the speed is their inverse-variance mean
  // (a short piece's poor speed counts little) and the band grows by its
  // error; otherwise the plain mean.
  const EndSpeed v = end_speed(old_end, new_start);
  const double v_mean = v.mean_mps;
  score.implied_speed_mps = adt > 0 ? ds / dt : v_mean;
  const double band =
      config.implied_speed_tolerance_mps + 0.5 * config.max_accel_mps2 * adt + kSpeedErrorZ * v.mean_sigma_mps;
  // A track that ends has lost its vehicle's boxes: its last centre may sit
  // up to a box length off along the road (anchored at the wrong end of a
  // partial view). Above reanchor_min_speed_mps no other vehicle drives that
  // close in the lane, so that much of the downtrack residual is allowed.
  const double reanchor = config.reanchor_min_speed_mps > 0 && v_mean >= config.reanchor_min_speed_mps
                              ? std::max(old_end.length_m, new_start.length_m)
                              : 0.0;
  const double residual = std::max(0.0, std::abs(ds - v_mean * dt) - reanchor);
  if ((adt > 0 && std::abs(score.implied_speed_mps) > config.max_speed_mps &&
       std::abs(ds) > config.displacement_tolerance_m + reanchor) ||
      residual > config.displacement_tolerance_m + band * adt) {
    score.gate = LinkGate::kImpliedSpeed;
    return score;
  }
  // eq. predicted downtrack: the mean of the forward (old end) and backward
  // (new start) prediction errors is ds - v_mean dt (each prediction weighted
  // like its speed when the errors are known), less the re-anchoring allowance:
  // the residual above.
  const double norm = std::max(v_mean * adt * config.eta, config.downtrack_norm_floor_m);
  score.alpha_downtrack = residual / norm;  // eq. normalized downtrack
  // The speed difference beyond what the two estimates' errors explain.
  score.alpha_speed =
      std::max(0.0, std::abs(new_start.speed_mps - old_end.speed_mps) - kSpeedErrorZ * v.diff_sigma_mps) /
      std::max(old_end.speed_mps, config.min_speed_mps);
  const double l = std::max(old_end.length_m, 0.1), w = std::max(old_end.width_m, 0.1);
  score.alpha_box = 0.5 * (std::abs(old_end.length_m - new_start.length_m) / l +
                           std::abs(old_end.width_m - new_start.width_m) / w);
  score.theta_downtrack = membership(score.alpha_downtrack, config.downtrack_thresh, config.downtrack_sigma);
  score.theta_speed = membership(score.alpha_speed, config.speed_thresh, config.speed_sigma);
  score.theta_box = membership(score.alpha_box, config.box_thresh, config.box_sigma);
  score.theta = config.k_downtrack * score.theta_downtrack + config.k_speed * score.theta_speed +
                config.k_box * score.theta_box;  // eq. total_weights
  if (score.theta < config.score_threshold) score.gate = LinkGate::kBelowThreshold;
  return score;
}


std::vector<Link> decide_links(std::span<const PieceEnd> ends, std::span<const PieceEnd> starts,
                               const LinkConfig& config) {
  std::vector<Link> links;
  if (ends.empty() || starts.empty()) return links;
  std::vector<LinkScore> scores(ends.size() * starts.size());
  // Maximum total Theta (less the lane-change penalty) over admissible pairs =
  // minimum of -Theta + penalty, where an inadmissible pair costs 0 (the same
  // as leaving both unassigned).
  std::vector<double> cost(ends.size() * starts.size(), 0.0);
  bool any = false;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    for (std::size_t j = 0; j < starts.size(); ++j) {
      if (ends[i].id == starts[j].id) {
        scores[i * starts.size() + j].gate = LinkGate::kNotAfter;
        continue;
      }
      scores[i * starts.size() + j] = score_link(ends[i], starts[j], config);
      if (scores[i * starts.size() + j].gate == LinkGate::kPassed) {
        const LinkScore& sc = scores[i * starts.size() + j];
        cost[i * starts.size() + j] = -sc.theta + config.lane_change_penalty * sc.lane_change;
        any = true;
      }
    }
  }
  if (!any) return links;
  const std::vector<int> assignment = min_cost_assignment(cost, ends.size(), starts.size());
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (assignment[i] < 0) continue;
    const auto j = static_cast<std::size_t>(assignment[i]);
    const LinkScore& s = scores[i * starts.size() + j];
    if (s.gate != LinkGate::kPassed) continue;
    links.push_back({i, j, s});
  }
  return links;
}

ReentryScore score_reentry(const PieceEnd& old_end, const PieceEnd& new_start, const ReentryConfig& config) {
  ReentryScore score;
  if (new_start.time_ns <= old_end.time_ns) {
    score.gate = ReentryGate::kNotAfter;
    return score;
  }
  const double dt = to_seconds(new_start.time_ns - old_end.time_ns);
  score.gap_s = dt;
  if (dt > config.horizon_s) {
    score.gate = ReentryGate::kBeyondHorizon;
    return score;
  }
  score.lane_change = lanes_changed(old_end, new_start);
  if (score.lane_change > config.max_lane_change) {
    score.gate = ReentryGate::kLane;
    return score;
  }
  score.accel_mps2 = (new_start.speed_mps - old_end.speed_mps) / dt;
  if (std::abs(score.accel_mps2) > config.max_accel_mps2) {
    score.gate = ReentryGate::kAcceleration;
    return score;
  }
  const double travel = 0.5 * (old_end.speed_mps + new_start.speed_mps) * dt;
  const double sigma = config.displacement_sigma_m + config.displacement_sigma_per_s * dt;
  // No path is shorter than the straight line: ends farther apart than the
  // travel (plus its error and the lanes it may change) are two vehicles,
  // whatever the downtrack says (on a road network the two ends may lie on
  // reference lines that do not join, and the downtrack along the old end's
  // heading ignores how far aside the new start is).
  const double chord = std::hypot(new_start.x_m - old_end.x_m, new_start.y_m - old_end.y_m);
  if (chord > std::abs(travel) + config.max_displacement_z * sigma + kLaneWidthM * config.max_lane_change) {
    score.gate = ReentryGate::kDisplacement;
    return score;
  }
  const double ds = offset_of(old_end, new_start).downtrack_m;
  score.displacement_residual_m = ds - travel;
  const double z = score.displacement_residual_m / sigma;
  if (std::abs(z) > config.max_displacement_z) {
    score.gate = ReentryGate::kDisplacement;
    return score;
  }
  score.cost = squared(score.accel_mps2 / config.accel_sigma_mps2) + squared(z) +
               config.lane_change_cost * score.lane_change +
               squared((new_start.piece_length_m - old_end.piece_length_m) / config.length_sigma_m);
  return score;
}

std::vector<ReentryLink> decide_reentry_links(std::span<const PieceEnd> ends, std::span<const PieceEnd> starts,
                                              const std::vector<bool>& end_free, const std::vector<bool>& start_free,
                                              const ReentryConfig& config) {
  std::vector<ReentryLink> links;
  if (!config.enabled) return links;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const std::size_t n = ends.size(), m = starts.size();
  if (end_free.size() != n || start_free.size() != m) {
    throw Error("decide_reentry_links: one free flag per end and per start is needed");
  }
  std::vector<ReentryScore> scores(n * m);
  // Per end and per start: cheapest and second-cheapest candidate cost.
  struct Best {
    double cost = kNone, next = kNone;
    std::size_t index = 0;
    void offer(double c, std::size_t i) {
      if (c < cost) {
        next = cost;
        cost = c;
        index = i;
      } else {
        next = std::min(next, c);
      }
    }
  };
  std::vector<Best> by_end(n), by_start(m);
  for (std::size_t i = 0; i < n; ++i) {
    if (!end_free[i]) continue;
    for (std::size_t j = 0; j < m; ++j) {
      if (!start_free[j] || ends[i].id == starts[j].id) continue;
      ReentryScore& s = scores[i * m + j];
      s = score_reentry(ends[i], starts[j], config);
      if (s.gate != ReentryGate::kPassed) continue;
      by_end[i].offer(s.cost, j);
      by_start[j].offer(s.cost, i);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Best& e = by_end[i];
    if (e.cost > config.max_cost) continue;  // also: no candidate
    const Best& s = by_start[e.index];
    if (s.index != i) continue;
    const double margin = std::min(e.next, s.next) - e.cost;
    if (margin < config.min_margin) continue;
    links.push_back({i, e.index, scores[i * m + e.index], margin});
  }
  return links;
}

}  // namespace cooptraj::postprocess
