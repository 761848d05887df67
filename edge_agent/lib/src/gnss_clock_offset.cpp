#include "cooptraj/edge/gnss_clock_offset.hpp"

#include <algorithm>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj::edge {

GnssClockOffset::GnssClockOffset(DurationNs window_ns) : window_ns_(window_ns) {
  if (window_ns_ <= 0) throw ConfigError("GNSS clock-offset window must be > 0");
}

void GnssClockOffset::add(TimestampNs receive_ns, TimestampNs gnss_ns) {
  ++samples_;
  window_.emplace_back(receive_ns, receive_ns - gnss_ns);
  // By arrival: a receive stamp that steps back (the clock was set) starts the window afresh.
  while (window_.size() > 1 && (window_.front().first < receive_ns - window_ns_ || window_.front().first > receive_ns)) {
    window_.pop_front();
  }
}

std::optional<DurationNs> GnssClockOffset::offset_ns() const {
  if (window_.empty()) return std::nullopt;
  DurationNs lowest = window_.front().second;
  for (const auto& [receive_ns, delay_ns] : window_) lowest = std::min(lowest, delay_ns);
  return lowest;
}

std::optional<DurationNs> GnssClockOffset::latency_ns() const {
  const std::optional<DurationNs> lowest = offset_ns();
  if (!lowest) return std::nullopt;
  std::vector<DurationNs> delays;
  delays.reserve(window_.size());
  for (const auto& [receive_ns, delay_ns] : window_) delays.push_back(delay_ns);
  const auto middle = delays.begin() + static_cast<std::ptrdiff_t>(delays.size() / 2);
  std::nth_element(delays.begin(), middle, delays.end());
  return *middle - *lowest;
}

}  // namespace cooptraj::edge
