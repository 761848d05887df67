#pragma once
/// @file player.hpp
/// Replays a bag into a PlaybackSink on the recorded schedule (scaled by a
/// rate), as fast as possible, paused or step by step. The transport (DDS in
/// cooptraj-bag, an in-memory sink in tests and the benchmark) and the timer
/// are seams, so the scheduling is testable without sockets or real time.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "cooptraj/bag/playback.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::bag {

/// Where played messages go.
class PlaybackSink {
 public:
  virtual ~PlaybackSink() = default;
  /// Publishes `message` under `topic` (already remapped) with `source_stamp_ns`
  /// (the recorded source time, or now when stamps are rewritten). An error is counted.
  virtual Status publish(const std::string& topic, const StoredMessage& message, TimestampNs source_stamp_ns) = 0;
};

/// The player's notion of time: a monotonic clock it can sleep on.
class PlaybackTimer {
 public:
  virtual ~PlaybackTimer() = default;
  /// Monotonic time [ns].
  [[nodiscard]] virtual TimestampNs now_ns() = 0;
  /// Sleeps until `deadline_ns` (monotonic) or shortly after.
  virtual void sleep_until_ns(TimestampNs deadline_ns) = 0;
  /// Wall-clock time [ns since epoch], for rewritten stamps.
  [[nodiscard]] virtual TimestampNs wall_now_ns() = 0;
};

/// std::chrono::steady_clock; sleeps, then spins the last `spin_ns` for accuracy.
class SteadyTimer final : public PlaybackTimer {
 public:
  explicit SteadyTimer(DurationNs spin_ns = 100'000) : spin_ns_(spin_ns) {}
  [[nodiscard]] TimestampNs now_ns() override;
  void sleep_until_ns(TimestampNs deadline_ns) override;
  [[nodiscard]] TimestampNs wall_now_ns() override;

 private:
  DurationNs spin_ns_;
};

/// Run-time control of a running player, e.g. from a key reader thread. Thread-safe.
struct PlaybackControl {
  std::atomic<bool> paused{false};
  std::atomic<bool> stop{false};
  std::atomic<std::uint32_t> steps{0};  ///< messages to publish one by one while paused
};

/// How to play.
struct PlayOptions {
  double rate = 1.0;                   ///< time scale; 2 = twice as fast
  bool as_fast_as_possible = false;    ///< ignore the recorded timing
  bool loop = false;                   ///< start again at the end (until stopped)
  WindowRequest window;                ///< which part of the bag
  TopicFilter filter;                  ///< which topics, under which names
  bool rewrite_stamps = false;         ///< source time = now instead of the recorded source time
  bool start_paused = false;           ///< wait for resume / steps before the first message
  /// With start_paused: publish this many messages, one every `step_interval_ns`, then stop. 0 = off.
  std::uint32_t step_count = 0;
  DurationNs step_interval_ns = 50 * kNsPerMs;  ///< [ns]
  DurationNs poll_interval_ns = 10 * kNsPerMs;  ///< [ns] while paused
};

/// What a play run did.
struct PlayStats {
  std::uint64_t published = 0;
  std::uint64_t publish_errors = 0;
  std::uint64_t read_errors = 0;      ///< damaged parts of files skipped
  std::uint64_t loops = 0;            ///< completed passes over the window
  /// Publish time minus due time of each message played on schedule [ns].
  std::vector<DurationNs> lateness_ns;
  std::string last_error;             ///< the last read or publish error
  /// The `q` quantile (0..1) of |lateness| [ns]; 0 when none.
  [[nodiscard]] DurationNs lateness_quantile_ns(double q) const;
};

/// Plays `reader` into `sink`. Returns kOutOfRange when the window is empty;
/// otherwise the stats (read and publish errors are counted, not fatal).
[[nodiscard]] Result<PlayStats> play(const BagReader& reader, const PlayOptions& options, PlaybackSink& sink,
                                     PlaybackTimer& timer, PlaybackControl& control);

}  // namespace cooptraj::bag
