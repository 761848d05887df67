#include "cooptraj/sim/live_pacer.hpp"

#include <utility>

namespace cooptraj::sim {

LivePacer::LivePacer(const Clock& clock, DurationNs lead_ns, Sleep sleep)
    : clock_(clock), sleep_(std::move(sleep)), start_ns_(clock.now_ns() + (lead_ns > 0 ? lead_ns : 0)) {}

DurationNs LivePacer::wait_until(TimestampNs stamp_ns) const {
  // The clock is read again after every sleep: sleeps may end early or late, and the clock may step.
  for (TimestampNs now_ns = clock_.now_ns();; now_ns = clock_.now_ns()) {
    if (now_ns >= stamp_ns) return now_ns - stamp_ns;
    sleep_(stamp_ns - now_ns);
  }
}

}  // namespace cooptraj::sim
