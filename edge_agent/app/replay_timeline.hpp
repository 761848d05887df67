#pragma once
/// @file replay_timeline.hpp
/// The sensor agent's pacing: one timeline for every replayed source, and the
/// one loop every source (LiDAR packets, GNSS samples, CAN frames) runs on it.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::edge {

/// One timeline for every replayed source: each reports its first stamp, the
/// earliest maps to the start instant, and stamps are due at
/// start + (stamp - first) / speed. Wall time comes from `clock`; every wait
/// ends early when `stop` is raised.
class ReplayTimeline {
 public:
  /// `speed` 0 = as fast as possible; `start_at_ns` > 0: start at that wall instant [ns since epoch].
  ReplayTimeline(double speed, int participants, TimestampNs start_at_ns, const Clock& clock,
                 const app::StopToken& stop)
      : speed_(speed), waiting_for_(participants), start_at_ns_(start_at_ns), clock_(clock), stop_(stop) {}

  /// Reports this source's first stamp (nullopt: it has none) and blocks until
  /// every source has; false when a stop was requested meanwhile.
  bool arrive(std::optional<TimestampNs> first_stamp_ns);

  /// Sleeps until `stamp_ns` is due (at once with speed 0); false on a stop request.
  bool wait_until_due(TimestampNs stamp_ns);

  /// True for data before the replay's start (source.skip into the recording).
  [[nodiscard]] bool before_start(TimestampNs stamp_ns) const {
    return skip_ns_ > 0 && first_ns_ && stamp_ns < *first_ns_ + skip_ns_;
  }
  void set_skip(DurationNs skip_ns) { skip_ns_ = skip_ns; }

  /// Sets how many sources will arrive (before any does).
  void set_participants(int participants);

 private:
  double speed_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int waiting_for_;
  TimestampNs start_at_ns_;
  const Clock& clock_;
  const app::StopToken& stop_;
  std::optional<TimestampNs> first_ns_;
  DurationNs skip_ns_ = 0;
  TimestampNs start_wall_ns_ = 0;
  bool released_ = false;
};

/// A source as the pacing loop sees it.
template <typename Item>
struct PacedSource {
  /// The next item, or nullopt when none is ready (or one was unreadable: the source counts it).
  std::function<std::optional<Item>()> next;
  /// True once no item will come any more.
  std::function<bool()> ended;
  /// The item's stamp on the recording's timeline; nullopt: the item is not paced.
  std::function<std::optional<TimestampNs>(const Item&)> stamp;
  /// Items up to this long before the replay's start are kept (GNSS: the poses the first rotations need).
  DurationNs lead_ns = 0;
};

/// The loop of every sensor source. Replayed (`timeline` given): reads the first
/// item and arrives on the timeline with its stamp, then drops items before the
/// replay's start and holds each until it is due. Live (`timeline` null): every
/// item as it comes. Each item goes to `process`; the loop ends when the source
/// ended or `stop` was raised.
template <typename Item, typename Process>
void run_paced(const PacedSource<Item>& source, ReplayTimeline* timeline, const app::StopToken& stop,
               Process&& process) {
  std::optional<Item> pending;
  if (timeline != nullptr) {
    while (!pending && !source.ended()) pending = source.next();
    if (!timeline->arrive(pending ? source.stamp(*pending) : std::nullopt)) pending.reset();
  }
  while (!stop.requested()) {
    std::optional<Item> item = std::move(pending);
    pending.reset();
    if (!item) {
      if (source.ended()) break;
      item = source.next();
      if (!item) continue;
    }
    if (const auto t = timeline != nullptr ? source.stamp(*item) : std::nullopt) {
      if (timeline->before_start(*t + source.lead_ns)) continue;
      if (!timeline->wait_until_due(*t)) break;
    }
    process(*item);
  }
}

}  // namespace cooptraj::edge
