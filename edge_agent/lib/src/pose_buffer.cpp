#include "cooptraj/edge/pose_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/angles.hpp"

namespace cooptraj::edge {
namespace {

bool finite(const Pose3D& p) noexcept {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch) && std::isfinite(p.yaw);
}

}  // namespace

Pose3D interpolate_pose(const Pose3D& a, const Pose3D& b, double f) noexcept {
  Pose3D p;
  p.x = a.x + f * (b.x - a.x);
  p.y = a.y + f * (b.y - a.y);
  p.z = a.z + f * (b.z - a.z);
  p.roll = a.roll + f * (b.roll - a.roll);
  p.pitch = a.pitch + f * (b.pitch - a.pitch);
  p.yaw = wrap_angle(a.yaw + f * wrap_angle(b.yaw - a.yaw));
  return p;
}

PoseBuffer::PoseBuffer(PoseBufferConfig config) : config_(config) {
  if (config_.capacity < 2) config_.capacity = 2;
  if (config_.max_extrapolation_ns < 0) config_.max_extrapolation_ns = 0;
}

Status PoseBuffer::add(TimestampNs stamp_ns, const Pose3D& T_map_body) {
  if (!finite(T_map_body)) {
    ++stats_.non_finite;
    return {StatusCode::kInvalidArgument, "pose at " + std::to_string(stamp_ns) + " ns is not finite"};
  }
  if (!samples_.empty() && stamp_ns <= samples_.back().stamp_ns) {
    const bool duplicate = stamp_ns == samples_.back().stamp_ns;
    ++(duplicate ? stats_.duplicates : stats_.out_of_order);
    return {StatusCode::kOutOfOrder, std::string(duplicate ? "duplicate" : "out-of-order") + " pose at " +
                                         std::to_string(stamp_ns) + " ns (newest " +
                                         std::to_string(samples_.back().stamp_ns) + " ns)"};
  }
  if (samples_.size() >= config_.capacity) {
    samples_.pop_front();
    ++stats_.evicted;
  }
  samples_.push_back({stamp_ns, T_map_body});
  ++stats_.added;
  return {};
}

PoseCoverage PoseBuffer::coverage(TimestampNs stamp_ns) const noexcept {
  if (samples_.empty()) return PoseCoverage::kEmpty;
  if (stamp_ns > samples_.back().stamp_ns) return PoseCoverage::kAfterNewest;
  if (stamp_ns < samples_.front().stamp_ns) return PoseCoverage::kBeforeOldest;
  return PoseCoverage::kCovered;
}

Result<Pose3D> PoseBuffer::at(TimestampNs stamp_ns) {
  if (samples_.empty()) {
    ++stats_.empty;
    return Status{StatusCode::kUnavailable, "no pose yet"};
  }
  const auto fraction = [](const PoseSample& a, const PoseSample& b, TimestampNs t) {
    return static_cast<double>(t - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  };
  const PoseSample& first = samples_.front();
  const PoseSample& last = samples_.back();
  if (stamp_ns > last.stamp_ns || stamp_ns < first.stamp_ns) {
    const bool after = stamp_ns > last.stamp_ns;
    const DurationNs distance_ns = after ? stamp_ns - last.stamp_ns : first.stamp_ns - stamp_ns;
    if (distance_ns > config_.max_extrapolation_ns) {
      ++(after ? stats_.too_new : stats_.too_old);
      return Status{StatusCode::kOutOfRange, std::string("pose at ") + std::to_string(stamp_ns) + " ns is " +
                                                 std::to_string(distance_ns / kNsPerMs) + " ms " +
                                                 (after ? "after the newest" : "before the oldest") + " sample"};
    }
    ++stats_.extrapolated;
    if (samples_.size() == 1) return first.pose;
    const PoseSample& a = after ? samples_[samples_.size() - 2] : first;
    const PoseSample& b = after ? last : samples_[1];
    if (b.stamp_ns - a.stamp_ns > config_.max_gap_ns) return after ? last.pose : first.pose;
    return interpolate_pose(a.pose, b.pose, fraction(a, b, stamp_ns));
  }
  // First sample at or after the stamp.
  auto it = std::lower_bound(samples_.begin(), samples_.end(), stamp_ns,
                             [](const PoseSample& s, TimestampNs t) { return s.stamp_ns < t; });
  if (it->stamp_ns == stamp_ns) {
    ++stats_.interpolated;
    return it->pose;
  }
  const PoseSample& b = *it;
  const PoseSample& a = *(it - 1);
  if (b.stamp_ns - a.stamp_ns > config_.max_gap_ns) {
    ++stats_.gaps;
    return Status{StatusCode::kOutOfRange, "pose at " + std::to_string(stamp_ns) + " ns falls in a " +
                                               std::to_string((b.stamp_ns - a.stamp_ns) / kNsPerMs) +
                                               " ms gap between samples"};
  }
  ++stats_.interpolated;
  return interpolate_pose(a.pose, b.pose, fraction(a, b, stamp_ns));
}

void PoseBuffer::trim_before(TimestampNs stamp_ns) {
  while (samples_.size() > 1 && samples_[1].stamp_ns <= stamp_ns) samples_.pop_front();
}

std::optional<TimestampNs> PoseBuffer::oldest_ns() const noexcept {
  if (samples_.empty()) return std::nullopt;
  return samples_.front().stamp_ns;
}

std::optional<TimestampNs> PoseBuffer::newest_ns() const noexcept {
  if (samples_.empty()) return std::nullopt;
  return samples_.back().stamp_ns;
}

}  // namespace cooptraj::edge
