#include "cooptraj/sim/live_pacer.hpp"

#include <utility>

namespace cooptraj::sim {

namespace {

TimestampNs round_up(TimestampNs t_ns, DurationNs step_ns) {
  if (step_ns <= 1) return t_ns;
  const TimestampNs r = t_ns % step_ns;
  return r == 0 ? t_ns : t_ns + (r > 0 ? step_ns - r : -r);
}

}  // namespace

LivePacer::LivePacer(const Clock& clock, DurationNs lead_ns, Sleep sleep, DurationNs align_ns)
    : clock_(clock), sleep_(std::move(sleep)),
      start_ns_(round_up(clock.now_ns() + (lead_ns > 0 ? lead_ns : 0), align_ns)) {}

DurationNs LivePacer::wait_until(TimestampNs stamp_ns) const {
  // The clock is read again after every sleep: sleeps may end early or late, and the clock may step.
  for (TimestampNs now_ns = clock_.now_ns();; now_ns = clock_.now_ns()) {
    if (now_ns >= stamp_ns) return now_ns - stamp_ns;
    sleep_(stamp_ns - now_ns);
  }
}

}  // namespace cooptraj::sim
