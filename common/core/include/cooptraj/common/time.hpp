#pragma once
/// @file time.hpp
/// Time in CoopTraj: int64 nanoseconds since the Unix epoch (UTC) for every
/// sensor and receive stamp. Plain integers keep stamps exact across DDS, CSV
/// and recordings; helpers convert to seconds only at the edges.

#include <cstdint>

namespace cooptraj {

/// Nanoseconds since 1970-01-01T00:00:00Z.
using TimestampNs = std::int64_t;
/// A signed span of time [ns].
using DurationNs = std::int64_t;

inline constexpr DurationNs kNsPerMs = 1'000'000;
inline constexpr DurationNs kNsPerSecond = 1'000'000'000;

/// Seconds (double) from nanoseconds.
constexpr double to_seconds(DurationNs ns) { return static_cast<double>(ns) * 1e-9; }
/// Nanoseconds from seconds, rounded to the nearest nanosecond.
constexpr DurationNs from_seconds(double s) {
  const double ns = s * 1e9;
  return static_cast<DurationNs>(ns < 0.0 ? ns - 0.5 : ns + 0.5);
}
constexpr DurationNs from_milliseconds(double ms) { return from_seconds(ms * 1e-3); }

}  // namespace cooptraj
