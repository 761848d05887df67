#pragma once
/// @file pose_buffer.hpp
/// Time-ordered agent poses (T_map_body from GNSS/INS) and the pose at any
/// stamp between them: position linear, roll / pitch linear, yaw along the
/// shorter arc. Stamps a little past either end are extrapolated from the two
/// nearest samples, up to a configured bound. Pure: time is a parameter, no
/// locking (the app layer serialises access).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::edge {

/// Options of a pose buffer.
struct PoseBufferConfig {
  std::size_t capacity = 6000;                    ///< samples kept; the oldest is evicted beyond [samples]
  DurationNs max_extrapolation_ns = 100 * kNsPerMs;  ///< largest distance past the first / last sample [ns]
  DurationNs max_gap_ns = kNsPerSecond;           ///< no interpolation across a larger gap between samples [ns]
};

/// One stored pose.
struct PoseSample {
  TimestampNs stamp_ns = 0;  ///< [ns]
  Pose3D pose;               ///< T_map_body [m, rad]
};

/// Counters of a pose buffer. Every field only grows.
struct PoseBufferStats {
  std::uint64_t added = 0;
  std::uint64_t duplicates = 0;    ///< rejected: stamp equal to the newest sample's
  std::uint64_t out_of_order = 0;  ///< rejected: stamp older than the newest sample's
  std::uint64_t non_finite = 0;    ///< rejected: NaN / inf in the pose
  std::uint64_t evicted = 0;       ///< dropped at capacity
  std::uint64_t interpolated = 0;  ///< lookups between two samples (or exactly on one)
  std::uint64_t extrapolated = 0;  ///< lookups within max_extrapolation_ns past an end
  std::uint64_t too_new = 0;       ///< failed lookups: beyond the newest sample + max_extrapolation
  std::uint64_t too_old = 0;       ///< failed lookups: before the oldest sample - max_extrapolation
  std::uint64_t gaps = 0;          ///< failed lookups: inside a gap larger than max_gap_ns
  std::uint64_t empty = 0;         ///< failed lookups: no sample yet
};

/// Where a lookup stands relative to the samples.
enum class PoseCoverage : std::uint8_t {
  kCovered,      ///< between the oldest and the newest sample
  kAfterNewest,  ///< newer than every sample (more may come)
  kBeforeOldest, ///< older than every sample
  kEmpty,        ///< no sample
};

/// The buffer. Not thread-safe.
class PoseBuffer {
 public:
  explicit PoseBuffer(PoseBufferConfig config = {});

  /// Appends a sample. Errors (nothing stored, counted): kInvalidArgument for
  /// a non-finite value, kOutOfOrder for a stamp at or before the newest one.
  Status add(TimestampNs stamp_ns, const Pose3D& T_map_body);

  /// T_map_body at `stamp_ns`. Errors (counted): kUnavailable when empty,
  /// kOutOfRange beyond the extrapolation bound or inside a too-large gap.
  Result<Pose3D> at(TimestampNs stamp_ns);

  /// Where `stamp_ns` lies relative to the samples (does not count).
  [[nodiscard]] PoseCoverage coverage(TimestampNs stamp_ns) const noexcept;
  /// Drops every sample older than `stamp_ns`, keeping the last one before it
  /// (so that `stamp_ns` can still be interpolated).
  void trim_before(TimestampNs stamp_ns);

  [[nodiscard]] std::size_t size() const noexcept { return samples_.size(); }
  [[nodiscard]] bool full() const noexcept { return samples_.size() >= config_.capacity; }
  [[nodiscard]] std::optional<TimestampNs> oldest_ns() const noexcept;
  [[nodiscard]] std::optional<TimestampNs> newest_ns() const noexcept;
  [[nodiscard]] const PoseBufferStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const PoseBufferConfig& config() const noexcept { return config_; }

 private:
  PoseBufferConfig config_;
  std::deque<PoseSample> samples_;
  PoseBufferStats stats_;
};

/// The pose a fraction `f` of the way from `a` to `b` (f outside [0, 1]
/// extrapolates): position, roll and pitch linear, yaw along the shorter arc,
/// wrapped to (-pi, pi].
[[nodiscard]] Pose3D interpolate_pose(const Pose3D& a, const Pose3D& b, double f) noexcept;

}  // namespace cooptraj::edge
