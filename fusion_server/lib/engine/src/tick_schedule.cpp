#include "cooptraj/engine/tick_schedule.hpp"

#include <algorithm>

#include "cooptraj/pipeline/sync.hpp"

namespace cooptraj::engine {

TickSchedule::TickSchedule(DurationNs period_ns, std::int64_t max_catch_up_ticks)
    : period_ns_(std::max<DurationNs>(1, period_ns)), max_catch_up_ticks_(std::max<std::int64_t>(1, max_catch_up_ticks)) {}

TimestampNs TickSchedule::at_or_after(TimestampNs t_ns) const noexcept {
  return pipeline::grid_tick_at_or_after(t_ns, period_ns_);
}

DueTicks TickSchedule::advance(TimestampNs now_ns) {
  DueTicks due;
  if (now_ns <= 0) return due;
  if (!next_ns_) next_ns_ = at_or_after(now_ns);
  const DurationNs horizon_ns = max_catch_up_ticks_ * period_ns_;
  if (now_ns - *next_ns_ > horizon_ns) {
    const TimestampNs resume_ns = at_or_after(now_ns - horizon_ns);
    due.skipped = (resume_ns - *next_ns_) / period_ns_;
    next_ns_ = resume_ns;
  }
  while (*next_ns_ <= now_ns) {
    due.ticks_ns.push_back(*next_ns_);
    *next_ns_ += period_ns_;
  }
  return due;
}

}  // namespace cooptraj::engine
