#pragma once
/// @file reconstruction.hpp
/// Gap filling between two linked pieces (paper section "Trajectory
/// reconstruction"): a constant speed and heading prediction forward from the
/// old piece's last sample and backward from the new piece's first sample
/// (paper eqs. position_x, position_y), fused with omega_forward = 1 - dt / T and
/// omega_backward = dt / T (eq. p_fused).

#include <optional>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj::postprocess {

/// Fusion weights at time `dt_s` after the old piece's end of a gap of `gap_s` [s].
struct FusionWeights {
  double forward = 1;   ///< omega_forward = 1 - dt / T
  double backward = 0;  ///< omega_backward = dt / T
};
[[nodiscard]] FusionWeights fusion_weights(double dt_s, double gap_s);

/// A trajectory end used for the prediction.
struct GapEnd {
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0;
  double heading_rad = 0;
  double speed_mps = 0;
  std::optional<double> s_m;   ///< Frenet downtrack, when both ends have it
  std::optional<double> d_m;   ///< Frenet crosstrack
};

/// One filled sample.
struct GapSample {
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0;
  double heading_rad = 0;   ///< interpolated along the shorter arc, in (-pi, pi]
  double speed_mps = 0;     ///< interpolated
  std::optional<double> s_m;  ///< fused like the position (constant-speed downtrack predictions)
  std::optional<double> d_m;  ///< interpolated
  double weight_forward = 1;
  double forward_x_m = 0, forward_y_m = 0;    ///< the forward prediction from the old end [m]
  double backward_x_m = 0, backward_y_m = 0;  ///< the backward prediction from the new start [m]
};

/// The mean speed the gap implies: the length of the arc from the old end to
/// the new start that turns the old heading into the new one, over the gap
/// [m/s]; 0 when the gap is not positive. Predictions at this speed from both
/// ends meet the other end (up to the chord's direction), whereas the pieces'
/// own end speeds carry their end-window noise into the whole gap.
[[nodiscard]] double gap_mean_speed(const GapEnd& old_end, const GapEnd& new_start);

/// Samples at old.time + k * period (k >= 1) strictly before new.time minus
/// half a period. Empty when the gap is not positive or the period is not.
[[nodiscard]] std::vector<GapSample> reconstruct_gap(const GapEnd& old_end, const GapEnd& new_start,
                                                     DurationNs sample_period_ns);

}  // namespace cooptraj::postprocess
