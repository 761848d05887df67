#pragma once
/// @file metrics_text.hpp
/// Prometheus' text exposition format (version 0.0.4) for the daemons'
/// /metrics endpoints, and a lock-free histogram for durations.
///
///     MetricsText m;
///     m.family("cooptraj_frames_received_total", "counter", "Frames received by agent");
///     m.sample({{"agent", "cav1"}}, 600);
///     m.histogram("cooptraj_tick_duration_seconds", "Engine tick duration", ticks.snapshot());
///     std::string body = m.text();

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cooptraj::service {

/// Label name and value of one sample.
using Labels = std::vector<std::pair<std::string, std::string>>;

/// Counts of a histogram at one instant: cumulative per upper bound, plus +Inf.
struct HistogramSnapshot {
  std::vector<double> upper_bounds;        ///< ascending, without +Inf
  std::vector<std::uint64_t> cumulative;   ///< per bound, then one for +Inf (= count)
  double sum = 0;
  std::uint64_t count = 0;
};

/// Builds one exposition text. Names must match [a-zA-Z_:][a-zA-Z0-9_:]*
/// (checked: an invalid name is replaced by a comment, never malformed text);
/// label values are escaped.
class MetricsText {
 public:
  /// Starts a metric family: its # HELP and # TYPE lines (type: counter, gauge, histogram, untyped).
  void family(std::string_view name, std::string_view type, std::string_view help);
  /// One sample of the current family (non-finite values as NaN / +Inf / -Inf, as the format has them).
  void sample(const Labels& labels, double value);
  /// A whole histogram family: _bucket{le=...}, _sum and _count samples.
  void histogram(std::string_view name, std::string_view help, const HistogramSnapshot& h, const Labels& labels = {});

  [[nodiscard]] const std::string& text() const noexcept { return text_; }

  /// True for a valid metric or label name.
  [[nodiscard]] static bool valid_name(std::string_view name);

 private:
  void line(std::string_view name, const Labels& labels, double value);
  std::string text_;
  std::string family_;
};

/// A histogram of durations [s] with fixed bounds, updated from any thread
/// without locks (each bucket and the sum are atomics; a snapshot taken while
/// another thread observes may be one observation behind in some fields).
class DurationHistogram {
 public:
  /// Bounds 0.5 ms .. 2 s, roughly x2 apart: a fusion tick takes milliseconds.
  DurationHistogram();
  void observe(double seconds);
  [[nodiscard]] HistogramSnapshot snapshot() const;

 private:
  static constexpr std::size_t kBuckets = 13;
  std::array<double, kBuckets> bounds_{};
  std::array<std::atomic<std::uint64_t>, kBuckets + 1> counts_{};  // last: above every bound
  std::atomic<std::uint64_t> sum_ns_{0};
};

}  // namespace cooptraj::service
