#include "cooptraj/bag/player.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "cooptraj/common/saturating.hpp"

namespace cooptraj::bag {

TimestampNs SteadyTimer::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SteadyTimer::sleep_until_ns(TimestampNs deadline_ns) {
  const TimestampNs coarse = deadline_ns - spin_ns_;
  if (coarse > now_ns()) std::this_thread::sleep_for(std::chrono::nanoseconds(coarse - now_ns()));
  while (now_ns() < deadline_ns) {
  }
}

TimestampNs SteadyTimer::wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

DurationNs PlayStats::lateness_quantile_ns(double q) const {
  if (lateness_ns.empty()) return 0;
  std::vector<DurationNs> sorted(lateness_ns.size());
  std::transform(lateness_ns.begin(), lateness_ns.end(), sorted.begin(), [](DurationNs d) { return std::abs(d); });
  std::sort(sorted.begin(), sorted.end());
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  return sorted[static_cast<std::size_t>(std::llround(rank))];
}

Result<PlayStats> play(const BagReader& reader, const PlayOptions& options, PlaybackSink& sink, PlaybackTimer& timer,
                       PlaybackControl& control) {
  const BagMetadata& m = reader.metadata();
  if (m.message_count == 0) return Status{StatusCode::kOutOfRange, "the bag holds no messages"};
  Result<TimeWindow> window = resolve_window(m.starting_time_ns, saturating_add(m.starting_time_ns, m.duration_ns), options.window);
  if (!window) return window.status();

  ReadOptions read;
  read.begin_ns = window->begin_ns;
  read.end_ns = window->end_ns;
  for (const TopicStats& t : reader.topic_stats()) {
    if (topic_selected(options.filter, t.topic.name)) read.topics.push_back(t.topic.name);
  }
  if (read.topics.empty()) return Status{StatusCode::kNotFound, "no topic of the bag is selected"};

  PlayStats stats;
  if (options.start_paused) control.paused = true;
  std::uint32_t steps_left = options.start_paused ? options.step_count : 0;
  const bool stepping_only = options.start_paused && options.step_count > 0;
  const double rate = options.as_fast_as_possible ? 0.0 : options.rate;

  while (!control.stop) {
    BagReader::Cursor cursor = reader.messages(read);
    PlaybackClock clock(rate, window->begin_ns, timer.now_ns());
    bool first = true;
    bool rebase = false;
    StoredMessage message;
    std::uint64_t in_pass = 0;
    for (;;) {
      if (control.stop) break;
      Result<bool> got = cursor.next(message);
      if (!got) {
        ++stats.read_errors;
        stats.last_error = got.status().message();
        continue;
      }
      if (!got.value()) break;
      ++in_pass;
      bool stepped = false;
      // Paused: wait for a step, a resume or a stop.
      while (control.paused && !control.stop) {
        if (stepping_only) {
          if (steps_left == 0) {
            control.stop = true;
            break;
          }
          timer.sleep_until_ns(timer.now_ns() + options.step_interval_ns);
          --steps_left;
          stepped = true;
          break;
        }
        if (control.steps.load() > 0) {
          control.steps.fetch_sub(1);
          stepped = true;
          break;
        }
        timer.sleep_until_ns(timer.now_ns() + options.poll_interval_ns);
        rebase = true;
      }
      if (control.stop) break;
      if (first || rebase || stepped) {
        clock.rebase(message.receive_stamp_ns, timer.now_ns());
        first = false;
        rebase = stepped;  // the message after a step is timed from its own stamp again
      }
      if (!stepped) {
        const TimestampNs due = clock.due_ns(message.receive_stamp_ns);
        if (!clock.as_fast_as_possible()) timer.sleep_until_ns(due);
        if (!clock.as_fast_as_possible()) stats.lateness_ns.push_back(timer.now_ns() - due);
      }
      const TimestampNs source = options.rewrite_stamps ? timer.wall_now_ns() : message.source_stamp_ns;
      Status s = sink.publish(remapped_topic(options.filter, message.topic), message, source);
      if (s) {
        ++stats.published;
      } else {
        ++stats.publish_errors;
        stats.last_error = s.message();
      }
    }
    if (control.stop) break;
    ++stats.loops;
    if (!options.loop || in_pass == 0) break;
  }
  return stats;
}

}  // namespace cooptraj::bag
