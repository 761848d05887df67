#include "cooptraj/pipeline/clock_offset.hpp"

#include <algorithm>
#include <cstdlib>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::pipeline {
namespace {

/// |a - b| without overflow, for any two int64 values.
std::uint64_t abs_diff(DurationNs a, DurationNs b) {
  const auto ua = static_cast<std::uint64_t>(a);
  const auto ub = static_cast<std::uint64_t>(b);
  return a > b ? ua - ub : ub - ua;
}

DurationNs median_of(std::vector<DurationNs> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (values.size() % 2 == 1) return *mid;
  const DurationNs upper = *mid;
  const DurationNs lower = *std::max_element(values.begin(), mid);
  return lower + static_cast<DurationNs>(abs_diff(upper, lower) / 2);  // no overflow for any stamps
}

}  // namespace

config::Problems problems(const ClockOffsetConfig& c) {
  config::Problems out;
  config::require_in(out, "window", c.window, config::at_least<std::size_t>(1));
  config::require_in(out, "min_samples", c.min_samples, config::at_least<std::size_t>(1));
  config::require_duration_in(out, "max_abs_offset", c.max_abs_offset_ns, config::greater_than<DurationNs>(0));
  config::require_duration_in(out, "jump_threshold", c.jump_threshold_ns, config::greater_than<DurationNs>(0));
  config::require_in(out, "jump_confirm_samples", c.jump_confirm_samples, config::at_least<std::size_t>(1));
  return out;
}

ClockOffsetEstimator::ClockOffsetEstimator(const ClockOffsetConfig& config) : config_(config) {
  config::throw_if_problems("clock offset", problems(config_));
  window_.reserve(config_.window);
}

void ClockOffsetEstimator::push(DurationNs sample_ns) {
  if (window_.size() < config_.window) {
    window_.push_back(sample_ns);  // the oldest sample stays at index 0
    next_ = window_.size() % config_.window;
  } else {
    window_[next_] = sample_ns;
    next_ = (next_ + 1) % config_.window;
  }
  median_ = median_of(window_);
}

OffsetVerdict ClockOffsetEstimator::add(DurationNs sample_ns) {
  ++samples_;
  if (!median_ || window_.size() < config_.min_samples) {
    push(sample_ns);
    return OffsetVerdict::kConsistent;
  }
  if (abs_diff(sample_ns, *median_) <= static_cast<std::uint64_t>(config_.jump_threshold_ns)) {
    pending_.clear();  // an isolated outlier (e.g. one delayed frame) is forgotten
    push(sample_ns);
    return OffsetVerdict::kConsistent;
  }
  // Off sample: a jump candidate only while the candidates agree with each other.
  if (!pending_.empty() &&
      abs_diff(sample_ns, median_of(pending_)) > static_cast<std::uint64_t>(config_.jump_threshold_ns)) {
    pending_.clear();
  }
  pending_.push_back(sample_ns);
  if (pending_.size() >= config_.jump_confirm_samples) {
    window_.assign(pending_.begin(), pending_.end());
    if (window_.size() > config_.window) window_.erase(window_.begin(), window_.end() - static_cast<std::ptrdiff_t>(config_.window));
    next_ = window_.size() % config_.window;
    median_ = median_of(window_);
    pending_.clear();
    ++jumps_;
    return OffsetVerdict::kJumpConfirmed;
  }
  return sample_ns > *median_ ? OffsetVerdict::kLate : OffsetVerdict::kEarly;
}

std::optional<DurationNs> ClockOffsetEstimator::offset_ns() const { return median_; }

bool ClockOffsetEstimator::offset_suspicious() const {
  return median_ && (*median_ > config_.max_abs_offset_ns || *median_ < -config_.max_abs_offset_ns);
}

}  // namespace cooptraj::pipeline
