#pragma once
// Internal helpers of the detection library.

#include <cmath>
#include <numbers>

namespace cooptraj::detection::detail {

/// atan2 to about 1e-5 rad (minimax polynomial), several times faster than
/// std::atan2; used only to pick polar-grid sectors.
inline float fast_atan2(float y, float x) noexcept {
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  const float mx = ax > ay ? ax : ay;
  if (mx == 0.0F) return 0.0F;
  const float a = (ax < ay ? ax : ay) / mx;
  const float s = a * a;
  float r = ((-0.0464964749F * s + 0.15931422F) * s - 0.327622764F) * s * a + a;
  if (ay > ax) r = std::numbers::pi_v<float> / 2 - r;
  if (x < 0) r = std::numbers::pi_v<float> - r;
  if (y < 0) r = -r;
  return r;
}

}  // namespace cooptraj::detection::detail
