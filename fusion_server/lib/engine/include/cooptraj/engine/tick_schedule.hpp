#pragma once
/// @file tick_schedule.hpp
/// The fusion cadence on a clock that only moves forward (the live clock or
/// the agents' data time): which ticks are due by a given instant. Ticks sit on
/// multiples of the period since the epoch (the synchronizer's grid). A clock
/// that leaps far ahead (an agent stamping wall time, a gap in a recording) is
/// not ticked through period by period: the schedule resumes
/// `max_catch_up_ticks` before the new time and counts what it jumped over.
/// Pure; shared by the daemon's engine thread and the batch mode.

#include <cstdint>
#include <optional>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj::engine {

/// Ticks due at one call of TickSchedule::advance.
struct DueTicks {
  std::vector<TimestampNs> ticks_ns;  ///< ascending tick instants [ns since epoch]
  std::int64_t skipped = 0;           ///< ticks jumped over by a clock leap
};

class TickSchedule {
 public:
  /// `period_ns` > 0; `max_catch_up_ticks` >= 1 (10 s at 10 Hz: 100).
  TickSchedule(DurationNs period_ns, std::int64_t max_catch_up_ticks);

  /// The ticks at or before `now_ns` not yet returned. The first call starts
  /// the grid at the first tick at or after `now_ns`; a `now_ns` <= 0 (no data
  /// yet) returns nothing.
  [[nodiscard]] DueTicks advance(TimestampNs now_ns);

  /// The next tick that will be due; nullopt before the first advance with data.
  [[nodiscard]] std::optional<TimestampNs> next_ns() const noexcept { return next_ns_; }

  /// The first grid instant at or after `t_ns`.
  [[nodiscard]] TimestampNs at_or_after(TimestampNs t_ns) const noexcept;

 private:
  DurationNs period_ns_;
  std::int64_t max_catch_up_ticks_;
  std::optional<TimestampNs> next_ns_;
};

}  // namespace cooptraj::engine
