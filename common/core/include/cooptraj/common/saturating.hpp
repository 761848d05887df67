#pragma once
/// @file saturating.hpp
/// Stamp arithmetic that cannot overflow: stamps read from bad input (a
/// damaged bag, a hostile agent) may be anything in int64, and a difference
/// or sum of two of them clamps to the int64 range instead of being
/// undefined.

#include <cstdint>
#include <limits>

namespace cooptraj {

/// a - b, clamped to the int64 range.
constexpr std::int64_t saturating_sub(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (__builtin_sub_overflow(a, b, &r)) {
    return b > 0 ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max();
  }
  return r;
}

/// a + b, clamped to the int64 range.
constexpr std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) {
    return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  }
  return r;
}

}  // namespace cooptraj
