#pragma once
/// @file angles.hpp
/// The project's one set of angle wraps: every module wraps headings, yaw
/// differences and azimuths through these (inline: detection calls them per point).

#include <cmath>
#include <limits>
#include <numbers>

namespace cooptraj {

namespace detail {
/// `a` wrapped to (-half_turn, half_turn]; exact for inputs already in range. NaN and infinities give NaN.
[[nodiscard]] inline double wrap_symmetric(double a, double half_turn) noexcept {
  if (!std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  if (a > -half_turn && a <= half_turn) return a;              // common case, exact
  double wrapped = std::fmod(a + half_turn, 2.0 * half_turn);  // in (-2 half_turn, 2 half_turn)
  if (wrapped <= 0.0) wrapped += 2.0 * half_turn;              // in (0, 2 half_turn]
  return wrapped - half_turn;
}
}  // namespace detail

/// Angle wrapped to (-pi, pi] [rad]. NaN and infinities give NaN.
[[nodiscard]] inline double wrap_angle(double angle_rad) noexcept {
  return detail::wrap_symmetric(angle_rad, std::numbers::pi);
}

/// Angle wrapped to (-180, 180] [deg]. NaN and infinities give NaN.
[[nodiscard]] inline double wrap_degrees(double angle_deg) noexcept { return detail::wrap_symmetric(angle_deg, 180.0); }

/// The angle of an axis (a direction modulo pi, e.g. a box heading without its
/// front) in (-pi/2, pi/2] [rad].
[[nodiscard]] inline double wrap_axis_angle(double angle_rad) noexcept {
  constexpr double kPi = std::numbers::pi;
  double a = std::fmod(angle_rad, kPi);
  if (a <= -kPi / 2) a += kPi;
  if (a > kPi / 2) a -= kPi;
  return a;
}

/// Angle wrapped to [0, 360) [deg] (a compass azimuth).
[[nodiscard]] inline double wrap_degrees_360(double angle_deg) noexcept {
  double a = std::fmod(angle_deg, 360.0);
  if (a < 0) a += 360.0;
  return a >= 360.0 ? 0.0 : a;
}

}  // namespace cooptraj
