// Rotation assembly with a cut angle.

#include "cooptraj/lidar/rotation_assembler.hpp"

#include <cmath>
#include <utility>

namespace cooptraj::lidar {
namespace {
constexpr std::int32_t kWrapThresholdCdeg = 500;  // 5 deg
}  // namespace

RotationAssembler::RotationAssembler(const AssemblerConfig& config) : config_(config) {
  double cut = std::fmod(config_.cut_angle_deg, 360.0);
  if (!std::isfinite(cut)) cut = 0.0;
  if (cut < 0.0) cut += 360.0;
  cut_cdeg_ = static_cast<std::uint16_t>(std::lround(cut * 100.0) % 36000);
}

void RotationAssembler::emit(bool complete_at_end, std::vector<Rotation>& done) {
  if (!current_.points.empty()) {
    Rotation r;
    r.complete = complete_at_end && current_started_at_cut_;
    r.cloud = std::move(current_);
    r.cloud.stamp_ns = r.cloud.points.front().stamp_ns;
    ++stats_.rotations;
    if (r.complete) ++stats_.complete;
    done.push_back(std::move(r));
  }
  current_ = PointCloud{};
}

void RotationAssembler::add(std::span<const LidarPoint> points, std::vector<Rotation>& done) {
  bool first_of_packet = true;
  for (const LidarPoint& p : points) {
    const bool may_cut = !config_.cut_on_packet_boundary || first_of_packet;
    first_of_packet = false;
    const std::int32_t phase = (static_cast<std::int32_t>(p.firing_azimuth_cdeg) - cut_cdeg_ + 36000) % 36000;
    if (have_previous_) {
      const DurationNs dt = p.stamp_ns - previous_stamp_ns_;
      if (dt > config_.max_gap_ns || dt < -config_.max_backward_ns) {
        if (dt > 0) ++stats_.time_gaps;
        else ++stats_.clock_jumps;
        emit(false, done);
        current_started_at_cut_ = false;
      } else if (may_cut && phase < previous_phase_cdeg_ - kWrapThresholdCdeg) {
        // The phase went back: the firing azimuth passed the cut angle (a
        // sensor never turns backwards; smaller steps back are encoder jitter).
        emit(true, done);
        current_started_at_cut_ = true;
      } else if (current_.points.size() >= config_.max_points) {
        ++stats_.overflows;
        emit(false, done);
        current_started_at_cut_ = false;
      }
    }
    current_.points.push_back(p);
    have_previous_ = true;
    // In packet mode only packet starts are compared with each other.
    if (may_cut) previous_phase_cdeg_ = phase;
    previous_stamp_ns_ = p.stamp_ns;
  }
}

std::optional<Rotation> RotationAssembler::flush() {
  std::vector<Rotation> done;
  emit(false, done);
  have_previous_ = false;
  current_started_at_cut_ = false;
  if (done.empty()) return std::nullopt;
  return std::move(done.front());
}

}  // namespace cooptraj::lidar
