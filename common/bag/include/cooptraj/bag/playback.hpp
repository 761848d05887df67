#pragma once
/// @file playback.hpp
/// The pure part of replay: which topics play under which name, which time
/// window, and when each message is due on the wall clock. Time is a
/// parameter; the player's threads and DDS live in the app.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::bag {

/// Topic selection and renaming.
struct TopicFilter {
  std::vector<std::string> allow;                             ///< empty = every topic
  std::vector<std::string> deny;                              ///< wins over `allow`
  std::vector<std::pair<std::string, std::string>> remap;     ///< old -> new name
};

/// Parses "old:=new"; kInvalidArgument otherwise.
[[nodiscard]] Result<std::pair<std::string, std::string>> parse_remap(std::string_view text);

/// Whether `topic` plays under `filter`.
[[nodiscard]] bool topic_selected(const TopicFilter& filter, std::string_view topic);

/// The name `topic` is published under.
[[nodiscard]] std::string remapped_topic(const TopicFilter& filter, std::string_view topic);

/// The part of a bag to play, from the command line. Relative and absolute
/// limits combine: the window is their intersection.
struct WindowRequest {
  DurationNs start_offset_ns = 0;              ///< [ns] after the bag's first message
  std::optional<DurationNs> duration_ns;       ///< [ns] from the start of the window
  std::optional<TimestampNs> begin_ns;         ///< absolute [ns since epoch]
  std::optional<TimestampNs> end_ns;           ///< absolute [ns since epoch], inclusive
};

/// An inclusive receive-time window [ns since epoch].
struct TimeWindow {
  TimestampNs begin_ns = 0;
  TimestampNs end_ns = 0;
  [[nodiscard]] bool contains(TimestampNs stamp_ns) const noexcept { return stamp_ns >= begin_ns && stamp_ns <= end_ns; }
};

/// The window of a bag spanning [bag_start_ns, bag_end_ns]; kOutOfRange when
/// the request leaves nothing to play or a value is negative.
[[nodiscard]] Result<TimeWindow> resolve_window(TimestampNs bag_start_ns, TimestampNs bag_end_ns,
                                                const WindowRequest& request);

/// Maps bag time to wall time: a message recorded `d` after the window's start
/// is due `d / rate` after play started, plus the time spent paused.
/// rate <= 0 means as fast as possible (every message is due at once).
class PlaybackClock {
 public:
  /// `bag_origin_ns`: bag stamp played at `wall_origin_ns` (any monotonic clock [ns]).
  PlaybackClock(double rate, TimestampNs bag_origin_ns, TimestampNs wall_origin_ns) noexcept
      : rate_(rate), bag_origin_ns_(bag_origin_ns), wall_origin_ns_(wall_origin_ns) {}

  /// Wall time [ns] at which the message recorded at `bag_stamp_ns` is due.
  [[nodiscard]] TimestampNs due_ns(TimestampNs bag_stamp_ns) const noexcept;
  /// Restarts the mapping so that `bag_stamp_ns` is due at `wall_now_ns`
  /// (after a pause, a step, or at the start of another loop).
  void rebase(TimestampNs bag_stamp_ns, TimestampNs wall_now_ns) noexcept {
    bag_origin_ns_ = bag_stamp_ns;
    wall_origin_ns_ = wall_now_ns;
  }
  [[nodiscard]] bool as_fast_as_possible() const noexcept { return rate_ <= 0.0; }

 private:
  double rate_;
  TimestampNs bag_origin_ns_;
  TimestampNs wall_origin_ns_;
};

}  // namespace cooptraj::bag
