#pragma once
/// @file clock.hpp
/// The `Clock` seam. Algorithms never read the time: they take stamps as
/// parameters. The app layer owns a `Clock`, the system one in production and
/// the manual one in tests and replays.

#include <atomic>

#include "cooptraj/common/time.hpp"

namespace cooptraj {

/// Source of "now" for the app layer.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time [ns since the Unix epoch].
  [[nodiscard]] virtual TimestampNs now_ns() const = 0;
};

/// Wall-clock time (CLOCK_REALTIME), the clock DDS source timestamps use.
class SystemClock final : public Clock {
 public:
  [[nodiscard]] TimestampNs now_ns() const override;
};

/// A clock that only moves when told to; thread-safe.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimestampNs start_ns = 0) : now_ns_(start_ns) {}
  [[nodiscard]] TimestampNs now_ns() const override { return now_ns_.load(); }
  void set_ns(TimestampNs t_ns) { now_ns_.store(t_ns); }
  void advance_ns(DurationNs dt_ns) { now_ns_.fetch_add(dt_ns); }

 private:
  std::atomic<TimestampNs> now_ns_;
};

}  // namespace cooptraj
