#include "replay_timeline.hpp"

#include <chrono>

namespace cooptraj::edge {

bool ReplayTimeline::arrive(std::optional<TimestampNs> first_stamp_ns) {
  std::unique_lock lock(mutex_);
  if (first_stamp_ns && (!first_ns_ || *first_stamp_ns < *first_ns_)) first_ns_ = first_stamp_ns;
  if (--waiting_for_ <= 0) {
    start_wall_ns_ = start_at_ns_ > 0 ? start_at_ns_ : clock_.now_ns();
    released_ = true;
    cv_.notify_all();
  }
  while (!released_) {
    if (stop_.requested()) return false;
    cv_.wait_for(lock, std::chrono::milliseconds(50));
  }
  lock.unlock();
  if (start_at_ns_ > 0) {
    const TimestampNs wait_ns = start_at_ns_ - clock_.now_ns();
    if (wait_ns > 0 && stop_.sleep_for(std::chrono::nanoseconds(wait_ns))) return false;
  }
  return !stop_.requested();
}

bool ReplayTimeline::wait_until_due(TimestampNs stamp_ns) {
  if (speed_ <= 0 || !first_ns_) return !stop_.requested();
  const auto due_ns = start_wall_ns_ + static_cast<DurationNs>(static_cast<double>(stamp_ns - *first_ns_) / speed_);
  const TimestampNs now_ns = clock_.now_ns();
  if (due_ns > now_ns) return !stop_.sleep_for(std::chrono::nanoseconds(due_ns - now_ns));
  return !stop_.requested();
}

void ReplayTimeline::set_participants(int participants) {
  std::lock_guard lock(mutex_);
  waiting_for_ = participants;
}

}  // namespace cooptraj::edge
