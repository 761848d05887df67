#pragma once
/// @file clock_offset.hpp
/// Per-agent clock-offset estimate for the time synchronisation of the late
/// fusion (paper sec. "Late fusion of object detection": frames are matched by
/// the timestamps of their LiDAR frames, which assumes the agents' clocks are
/// synchronised). The estimate is the median, over a sliding window, of
/// `server receive time - LiDAR capture time`: transport and processing
/// latency plus the agent's clock offset. A median that is too large, or a
/// sudden jump of the samples, means the agent's clock is not trustworthy and
/// is flagged in status. Pure; no clock is read.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::pipeline {

/// Settings of the clock-offset estimator.
struct ClockOffsetConfig {
  std::size_t window = 31;                        ///< samples in the median window [-], >= 1
  std::size_t min_samples = 3;                    ///< samples before any sample is judged [-]
  DurationNs max_abs_offset_ns = 150 * kNsPerMs;  ///< |median| above this is flagged "suspicious" [ns]
  DurationNs jump_threshold_ns = 100 * kNsPerMs;  ///< a sample this far from the median is off [ns]
  std::size_t jump_confirm_samples = 5;           ///< consecutive, mutually consistent off samples confirming a jump [-]
};

/// Reads a `ClockOffsetConfig` (keys: window, min_samples, max_abs_offset,
/// jump_threshold, jump_confirm_samples; durations with a unit, "150ms").
void bind(config::Node& node, ClockOffsetConfig& config);
/// The unusable values of `config` by YAML key (see config::Problem); the binding
/// reports them at the file's key, the estimator's constructor throws the first.
[[nodiscard]] config::Problems problems(const ClockOffsetConfig& config);

/// How one sample compares with the current estimate.
enum class OffsetVerdict : std::uint8_t {
  kConsistent = 0,  ///< within `jump_threshold_ns` of the median (or still warming up)
  kLate,            ///< larger than the median by more than the threshold: the frame came late (or the clock went back)
  kEarly,           ///< smaller than the median by more than the threshold: the capture stamp is ahead of the agent's usual
  kJumpConfirmed,   ///< this sample confirmed a clock jump: the window restarted at the new offset
};

/// Robust running estimate of one agent's `receive - capture` offset.
class ClockOffsetEstimator {
 public:
  /// @throws cooptraj::ConfigError when window, min_samples or jump_confirm_samples is 0
  ///   or a threshold is not > 0.
  explicit ClockOffsetEstimator(const ClockOffsetConfig& config);

  /// Adds `sample_ns` = server receive time - LiDAR capture time [ns].
  OffsetVerdict add(DurationNs sample_ns);

  /// Median of the window [ns]; empty before the first sample.
  [[nodiscard]] std::optional<DurationNs> offset_ns() const;
  /// True when the median is larger in magnitude than `max_abs_offset_ns`.
  [[nodiscard]] bool offset_suspicious() const;
  /// True while samples disagree with the median (an unconfirmed jump is in progress).
  [[nodiscard]] bool unsettled() const noexcept { return !pending_.empty(); }
  /// Clock jumps confirmed so far [-].
  [[nodiscard]] std::uint64_t jumps() const noexcept { return jumps_; }
  /// Samples added so far [-].
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }

 private:
  void push(DurationNs sample_ns);

  ClockOffsetConfig config_;
  std::vector<DurationNs> window_;   ///< ring buffer of accepted samples
  std::size_t next_ = 0;             ///< ring position of the next write
  std::vector<DurationNs> pending_;  ///< consecutive off samples (a jump candidate)
  std::optional<DurationNs> median_;
  std::uint64_t jumps_ = 0;
  std::uint64_t samples_ = 0;
};

}  // namespace cooptraj::pipeline
