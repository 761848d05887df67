#pragma once
/// @file plausibility.hpp
/// Physical plausibility of a trajectory table, in the terms of the NGSIM
/// re-extraction literature (Punzo, Borzacchiello, Ciuffo 2011; Montanino and
/// Punzo 2015): how often acceleration and jerk leave what vehicles do, how
/// often jerk changes sign, whether speed agrees with the positions, and
/// whether two vehicles overlap. Pure: a table in, figures out.
///
/// Per track (rows sorted by time; gaps longer than `max_step_s` split it):
/// acceleration a_k = (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1}) from speed_sv
/// (central difference), jerk j_k = (a_{k+1} - a_k) / (t_{k+1} - t_k).

#include <cstddef>
#include <span>
#include <string>

#include "cooptraj/output/output_table.hpp"

namespace cooptraj::postprocess {

/// Bounds of the plausibility figures (defaults from the literature above).
struct PlausibilityConfig {
  double max_jerk_mps3 = 15.0;           ///< |jerk| beyond this is implausible [m/s^3]
  double min_accel_mps2 = -6.0;          ///< harder braking is implausible for normal traffic [m/s^2]
  double max_accel_mps2 = 5.0;           ///< [m/s^2]
  double jerk_sign_deadband_mps3 = 1.0;  ///< jerk sign changes count only between |jerk| above this [m/s^3]
  double max_step_s = 0.5;               ///< a larger time step splits a track (no derivative across it) [s]
  double overlap_iou = 0.1;              ///< two boxes at one instant with BEV IoU above this overlap
};

/// The figures for one table.
struct Plausibility {
  std::size_t rows = 0;
  std::size_t accel_samples = 0;       ///< rows with an acceleration (a neighbour on each side)
  std::size_t accel_out_of_range = 0;  ///< outside [min_accel, max_accel]
  std::size_t jerk_samples = 0;
  std::size_t jerk_beyond = 0;  ///< |jerk| > max_jerk
  std::size_t jerk_sign_inversions = 0;
  double duration_s = 0;                 ///< summed over the tracks' differentiable spans [s]
  double speed_consistency_rms_mps = 0;  ///< RMS of speed_sv - |displacement| / dt between consecutive rows [m/s]
  double speed_consistency_p95_mps = 0;  ///< its 95th percentile of the absolute value [m/s]
  std::size_t instants = 0;              ///< distinct times with two or more rows
  std::size_t overlapping_pairs = 0;     ///< pairs of rows at one time whose boxes overlap (BEV IoU > overlap_iou)
  std::size_t rows_in_overlaps = 0;

  [[nodiscard]] double accel_out_of_range_share() const {
    return accel_samples ? static_cast<double>(accel_out_of_range) / static_cast<double>(accel_samples) : 0.0;
  }
  [[nodiscard]] double jerk_beyond_share() const {
    return jerk_samples ? static_cast<double>(jerk_beyond) / static_cast<double>(jerk_samples) : 0.0;
  }
  [[nodiscard]] double jerk_sign_inversions_per_s() const {
    return duration_s > 0 ? static_cast<double>(jerk_sign_inversions) / duration_s : 0.0;
  }
};

/// The figures of `rows` (any order).
[[nodiscard]] Plausibility measure_plausibility(std::span<const output::OutputRow> rows,
                                                const PlausibilityConfig& config = {});

/// One line for a terminal: "jerk beyond 15 m/s^3 2.18 %, acceleration outside [-6, 5] m/s^2 0.84 %, ...".
[[nodiscard]] std::string plausibility_summary(const Plausibility& p, const PlausibilityConfig& config = {});

/// As a JSON object (counts, shares, the bounds used).
[[nodiscard]] std::string plausibility_to_json(const Plausibility& p, const PlausibilityConfig& config = {});

}  // namespace cooptraj::postprocess
