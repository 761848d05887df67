#pragma once
/// @file live_pacer.hpp
/// The schedule of `cooptraj-sim --live`: every datagram carries stamps of the
/// simulated drive, and the drive's time *is* the pacer's clock, so an item
/// stamped t is sent when the clock reads t, whatever the launch instant.
/// The drive starts `lead_ns` after the pacer is made (or up to one tick
/// later, on the clock's tick grid), so that the first stretch of the drive
/// can be simulated before it is due. Pure: the clock and
/// the way to wait are injected (a ManualClock in tests).

#include <functional>

#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::sim {

class LivePacer {
 public:
  /// Waits about `duration_ns` (> 0) of the clock's time.
  using Sleep = std::function<void(DurationNs duration_ns)>;

  /// Reads `clock` once: the drive starts at that reading + `lead_ns` (>= 0), rounded up to a
  /// whole multiple of `align_ns` (> 0; 1 = no rounding): the drive's ticks fall on the clock's
  /// tick grid, as a server ticking on that clock has them. Items are still sent at their stamps.
  LivePacer(const Clock& clock, DurationNs lead_ns, Sleep sleep, DurationNs align_ns = 1);

  /// Stamp of the drive's first instant [ns since the Unix epoch, the clock's time].
  [[nodiscard]] TimestampNs start_ns() const noexcept { return start_ns_; }

  /// Returns once the clock reads at least `stamp_ns` (at once when it already
  /// does); the result is how late that is: clock - stamp [ns], >= 0.
  DurationNs wait_until(TimestampNs stamp_ns) const;

 private:
  const Clock& clock_;
  Sleep sleep_;
  TimestampNs start_ns_;
};

}  // namespace cooptraj::sim
