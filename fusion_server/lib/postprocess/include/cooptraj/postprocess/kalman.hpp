#pragma once
/// @file kalman.hpp
/// De-noising and outlier rejection of one trajectory (paper section
/// "Trajectory de-noising and outlier rejection"): an extended Kalman filter,
/// the chi-square test of the normalised innovation (paper eqs. innovation,
/// statistics variable, chi square condition), replacement of an outlier by the
/// prediction, then a backward Rauch-Tung-Striebel pass.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/postprocess/config.hpp"

namespace cooptraj::postprocess {

/// Chi-square quantile T with P(lambda >= T) = false_alarm_rate for `dof`
/// degrees of freedom (Boost.Math). E.g. dof 2, rate 0.01 -> 9.2103.
/// Throws cooptraj::ConfigError when dof < 1 or the rate is outside (0, 1).
[[nodiscard]] double chi_square_threshold(int dof, double false_alarm_rate);

/// Robust standard deviation of white measurement noise from the second
/// differences z[k+1] - 2 z[k] + z[k-1] of uniformly sampled signals (a
/// second difference of white noise has variance 6 sigma^2, and the signal's
/// own curvature is small at 10 Hz): the MAD gives a robust scale (1.4826 *
/// MAD), then the RMS of the differences within 3 of it, corrected for the
/// truncation, divided by sqrt(6). Outliers (each spoils three differences)
/// do not inflate it. std::nullopt with fewer than 8 differences.
[[nodiscard]] std::optional<double> robust_sigma_from_second_differences(std::vector<double> second_differences);

/// Robust standard deviation of zero-mean-ish `values`: 1.4826 * MAD, then
/// the RMS within 3 of it corrected for the truncation (the scale step of
/// robust_sigma_from_second_differences). std::nullopt with fewer than 8.
[[nodiscard]] std::optional<double> robust_sigma(std::vector<double> values);

/// Scale of heavy-tailed values: the 95th percentile of |value - median|
/// over 1.96, the sigma of a normal that holds as much within 1.96 sigma.
/// Sees a long tail a MAD-based scale cuts off (errors correlated over
/// seconds), not the last 5 % (outliers). std::nullopt with fewer than 8.
[[nodiscard]] std::optional<double> sigma_from_95th_percentile(std::vector<double> values);

/// How the speed and heading columns of a track agree with its positions:
/// per sample k whose neighbours k - h and k + h are at least `min_span_s`
/// apart, the speed minus |p[k+h] - p[k-h]| / dt (with the span), and, where
/// that chord is at least `min_chord_m`, the heading minus the chord's
/// direction [rad] (with the chord). A tracker's speed and heading are
/// filtered from its positions and box: their error is correlated over many
/// samples, which second differences do not see, this does.
struct MotionResiduals {
  std::vector<double> speed_mps, span_s;
  std::vector<double> heading_rad, chord_m;
};
void append_motion_residuals(std::span<const TimestampNs> times_ns, std::span<const double> x,
                             std::span<const double> y, std::span<const double> heading_rad,
                             std::span<const double> speed, std::size_t h, double min_span_s, double min_chord_m,
                             MotionResiduals& out);

/// Appends the second differences of `values` sampled at `times_ns` to `out`,
/// using only triples with equal spacing (within 1 %).
void append_second_differences(std::span<const TimestampNs> times_ns, std::span<const double> values,
                               std::vector<double>& out);

/// Map-frame measurement y_m = [x_m, y_m, phi_m, v_m] (paper).
struct MapMeasurement {
  TimestampNs time_ns = 0;
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;  ///< any branch; innovations are wrapped
  double speed_mps = 0;
};

/// Measurement noise of the map-frame filter (standard deviations).
struct MapNoise {
  double position_sigma_m = 0.3;    ///< [m] per axis
  double heading_sigma_rad = 0.035; ///< [rad]
  double speed_sigma_mps = 0.3;     ///< [m/s]
};

/// Map-frame state: the paper's [x_m, y_m, phi_m, v_m, a_m] augmented by the
/// turn rate that the constant turn rate and acceleration (CTRA) model needs.
struct MapState {
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;  ///< unwrapped along the track
  double speed_mps = 0;
  double accel_mps2 = 0;
  double yaw_rate_radps = 0;
};

/// What filtering one trajectory produced; vectors parallel to the input.
template <typename State>
struct TrackFilterResult {
  std::vector<State> states;     ///< smoothed (or filtered when smoothing is off)
  std::vector<bool> outlier;     ///< measurement rejected by the chi-square test
  std::vector<double> lambda;    ///< test statistic lambda_k (0 at a (re)start)
  std::size_t restarts = 0;      ///< restarts after max_consecutive_rejections
  double nis_sum = 0;            ///< sum of lambda over accepted measurements (consistency check)
  std::size_t nis_count = 0;     ///< accepted measurements tested
};

/// Filters and smooths one map-frame trajectory with the CTRA model. Times must
/// increase strictly; an empty input gives an empty result.
[[nodiscard]] TrackFilterResult<MapState> smooth_map_track(std::span<const MapMeasurement> measurements,
                                                           const MapNoise& noise, const FilterConfig& config);

/// Frenet measurement y_f = [x_f, v_f] (paper) plus the crosstrack when known.
struct FrenetMeasurement {
  TimestampNs time_ns = 0;
  double s_m = 0;                 ///< downtrack [m]
  double speed_mps = 0;           ///< along-road speed [m/s]
  std::optional<double> d_m;      ///< crosstrack [m], positive right
};

/// Measurement noise of the Frenet filters (standard deviations).
struct FrenetNoise {
  double s_sigma_m = 0.3;
  double d_sigma_m = 0.3;
  double speed_sigma_mps = 0.3;
};

/// Frenet state: the paper's [x_f, v_f, a_f] (constant acceleration model) and,
/// beyond the paper, the crosstrack [d, d_dot] (constant rate model).
struct FrenetState {
  double s_m = 0;
  double speed_mps = 0;
  double accel_mps2 = 0;
  std::optional<double> d_m;
  double d_rate_mps = 0;
};

/// Filters and smooths one Frenet trajectory: the longitudinal test has 2
/// degrees of freedom, the crosstrack test 1; a sample is an outlier when either
/// rejects it. The crosstrack filter runs only when every sample has d.
[[nodiscard]] TrackFilterResult<FrenetState> smooth_frenet_track(std::span<const FrenetMeasurement> measurements,
                                                                 const FrenetNoise& noise, const FilterConfig& config);

/// Heading sequence made continuous: each value moved by a multiple of 2 pi to
/// within pi of its predecessor [rad].
[[nodiscard]] std::vector<double> unwrap_angles(std::span<const double> angles_rad);

}  // namespace cooptraj::postprocess
