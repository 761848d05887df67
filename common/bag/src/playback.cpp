#include "cooptraj/bag/playback.hpp"

#include "cooptraj/bag/format.hpp"
#include "cooptraj/common/saturating.hpp"

#include <algorithm>
#include <cmath>

namespace cooptraj::bag {

Result<std::pair<std::string, std::string>> parse_remap(std::string_view text) {
  const std::size_t sep = text.find(":=");
  if (sep == std::string_view::npos || sep == 0 || sep + 2 >= text.size()) {
    return Status{StatusCode::kInvalidArgument, "remap '" + std::string(text) + "': expected OLD:=NEW"};
  }
  return std::pair{std::string(text.substr(0, sep)), std::string(text.substr(sep + 2))};
}

namespace {
/// A topic given with or without its leading '/' (ROS or DDS name) is the same topic.
bool same_topic(std::string_view a, std::string_view b) { return dds_topic_name(a) == dds_topic_name(b); }
}  // namespace

bool topic_selected(const TopicFilter& filter, std::string_view topic) {
  auto listed = [&](const std::vector<std::string>& names) {
    return std::any_of(names.begin(), names.end(), [&](const std::string& n) { return same_topic(n, topic); });
  };
  if (listed(filter.deny)) return false;
  return filter.allow.empty() || listed(filter.allow);
}

std::string remapped_topic(const TopicFilter& filter, std::string_view topic) {
  for (const auto& [from, to] : filter.remap) {
    if (same_topic(from, topic)) return to;
  }
  return std::string(topic);
}

Result<TimeWindow> resolve_window(TimestampNs bag_start_ns, TimestampNs bag_end_ns, const WindowRequest& request) {
  if (request.start_offset_ns < 0 || (request.duration_ns && *request.duration_ns < 0)) {
    return Status{StatusCode::kOutOfRange, "start offset and duration must not be negative"};
  }
  TimeWindow w{saturating_add(bag_start_ns, request.start_offset_ns), bag_end_ns};
  if (request.duration_ns) w.end_ns = std::min(w.end_ns, saturating_add(w.begin_ns, *request.duration_ns));
  if (request.begin_ns) w.begin_ns = std::max(w.begin_ns, *request.begin_ns);
  if (request.end_ns) w.end_ns = std::min(w.end_ns, *request.end_ns);
  if (w.begin_ns > w.end_ns) {
    return Status{StatusCode::kOutOfRange, "the requested time window holds no part of the bag"};
  }
  return w;
}

TimestampNs PlaybackClock::due_ns(TimestampNs bag_stamp_ns) const noexcept {
  if (rate_ <= 0.0) return wall_origin_ns_;
  const double offset = static_cast<double>(bag_stamp_ns - bag_origin_ns_) / rate_;
  return wall_origin_ns_ + static_cast<TimestampNs>(std::llround(offset));
}

}  // namespace cooptraj::bag
