// Gap filling (paper eqs. position_x, position_y, p_fused).

#include "cooptraj/postprocess/reconstruction.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/postprocess/kalman.hpp"

namespace cooptraj::postprocess {

FusionWeights fusion_weights(double dt_s, double gap_s) {
  if (!(gap_s > 0)) return {};
  const double r = std::clamp(dt_s / gap_s, 0.0, 1.0);
  return {1.0 - r, r};
}

namespace {

/// Displacement per unit speed after `dt_s` [s] (negative: before) on a path
/// starting with `heading_rad` and turning at `turn_rate` [rad/s].
std::pair<double, double> arc_displacement(double heading_rad, double turn_rate, double dt_s) {
  if (std::abs(turn_rate * dt_s) < 1e-6) return {std::cos(heading_rad) * dt_s, std::sin(heading_rad) * dt_s};
  const double h1 = heading_rad + turn_rate * dt_s;
  return {(std::sin(h1) - std::sin(heading_rad)) / turn_rate, (std::cos(heading_rad) - std::cos(h1)) / turn_rate};
}

}  // namespace

double gap_mean_speed(const GapEnd& old_end, const GapEnd& new_start) {
  if (new_start.time_ns <= old_end.time_ns) return 0.0;
  const double T = to_seconds(new_start.time_ns - old_end.time_ns);
  if (old_end.s_m && new_start.s_m) return std::abs(*new_start.s_m - *old_end.s_m) / T;
  const double chord = std::hypot(new_start.x_m - old_end.x_m, new_start.y_m - old_end.y_m);
  const double half_turn = 0.5 * std::abs(wrap_angle(new_start.heading_rad - old_end.heading_rad));
  const double arc = half_turn < 1e-6 ? chord : chord * half_turn / std::sin(half_turn);
  return arc / T;
}

std::vector<GapSample> reconstruct_gap(const GapEnd& old_end, const GapEnd& new_start, DurationNs sample_period_ns) {
  std::vector<GapSample> out;
  if (sample_period_ns <= 0 || new_start.time_ns <= old_end.time_ns) return out;
  const double T = to_seconds(new_start.time_ns - old_end.time_ns);
  const double dheading = wrap_angle(new_start.heading_rad - old_end.heading_rad);
  const double turn_rate = dheading / T;  // [rad/s]
  const bool frenet = old_end.s_m && new_start.s_m;
  for (TimestampNs t = old_end.time_ns + sample_period_ns; t < new_start.time_ns - sample_period_ns / 2;
       t += sample_period_ns) {
    const double dt = to_seconds(t - old_end.time_ns);   // since the old end
    const double dt_b = T - dt;                          // until the new start
    const FusionWeights w = fusion_weights(dt, T);
    // Forward prediction from the old end, backward from the new start (eqs.
    // position_x, position_y), each along the arc that turns the old heading
    // into the new one over the gap (a straight line when they agree): on a
    // curved road a straight prediction leaves the lane.
    const auto [fx, fy] = arc_displacement(old_end.heading_rad, turn_rate, dt);
    const auto [bx, by] = arc_displacement(new_start.heading_rad, turn_rate, -dt_b);
    const double xf = old_end.x_m + old_end.speed_mps * fx;
    const double yf = old_end.y_m + old_end.speed_mps * fy;
    const double xb = new_start.x_m + new_start.speed_mps * bx;
    const double yb = new_start.y_m + new_start.speed_mps * by;
    GapSample g;
    g.time_ns = t;
    g.x_m = w.forward * xf + w.backward * xb;  // eq. p_fused
    g.y_m = w.forward * yf + w.backward * yb;
    g.heading_rad = wrap_angle(old_end.heading_rad + w.backward * dheading);
    g.speed_mps = w.forward * old_end.speed_mps + w.backward * new_start.speed_mps;
    g.weight_forward = w.forward;
    g.forward_x_m = xf;
    g.forward_y_m = yf;
    g.backward_x_m = xb;
    g.backward_y_m = yb;
    if (frenet) {
      const double sf = *old_end.s_m + old_end.speed_mps * dt;
      const double sb = *new_start.s_m - new_start.speed_mps * dt_b;
      g.s_m = w.forward * sf + w.backward * sb;
      if (old_end.d_m && new_start.d_m) g.d_m = w.forward * *old_end.d_m + w.backward * *new_start.d_m;
    }
    out.push_back(g);
  }
  return out;
}

}  // namespace cooptraj::postprocess
