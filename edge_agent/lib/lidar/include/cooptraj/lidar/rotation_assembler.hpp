#pragma once
/// @file rotation_assembler.hpp
/// Groups decoded points into one cloud per sensor rotation, cut where the
/// firing (block) azimuth crosses a configurable cut angle (nebula's
/// `scan_phase`): a step back of the azimuth phase by more than 5 deg. This
/// also works when the sensor sends only a sector (FOV setting) and the cut
/// lies outside it. Time gaps and clock jumps end the current rotation early
/// (a gap longer than a full turn must be caught by `max_gap_ns`).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

/// Assembler settings.
struct AssemblerConfig {
  double cut_angle_deg = 0.0;               ///< a rotation ends when the firing azimuth crosses this [deg]
  DurationNs max_gap_ns = 250'000'000;      ///< a larger forward step between points ends the rotation [ns] (> one turn at 300 rpm)
  DurationNs max_backward_ns = 1'000'000;   ///< a larger backward step is a clock jump [ns]
  std::size_t max_points = 1'000'000;       ///< a rotation reaching this many points is cut (runaway guard)
  /// Cut only between `add` calls (whole packets), judged by the first point
  /// of each call, as tier4/nebula does; false cuts exactly between firings.
  bool cut_on_packet_boundary = false;
};

/// A finished rotation.
struct Rotation {
  PointCloud cloud;        ///< stamp_ns = first point's firing time
  bool complete = false;   ///< started and ended at the cut angle
};

/// Counters of the assembler.
struct AssemblerStats {
  std::uint64_t rotations = 0;       ///< rotations emitted (complete or not)
  std::uint64_t complete = 0;
  std::uint64_t time_gaps = 0;       ///< forward gaps larger than max_gap_ns
  std::uint64_t clock_jumps = 0;     ///< backward steps larger than max_backward_ns
  std::uint64_t overflows = 0;       ///< rotations cut at max_points
};

/// Builds rotations from points in firing order.
class RotationAssembler {
 public:
  explicit RotationAssembler(const AssemblerConfig& config);

  /// Adds the points of one packet (firing order); every rotation they
  /// complete is appended to `done`.
  void add(std::span<const LidarPoint> points, std::vector<Rotation>& done);

  /// Hands out the rotation in progress (end of input); nullopt when empty.
  std::optional<Rotation> flush();

  [[nodiscard]] const AssemblerStats& stats() const noexcept { return stats_; }

 private:
  void emit(bool complete_at_end, std::vector<Rotation>& done);

  AssemblerConfig config_;
  AssemblerStats stats_;
  std::uint16_t cut_cdeg_ = 0;
  PointCloud current_;
  bool current_started_at_cut_ = false;
  bool have_previous_ = false;
  std::int32_t previous_phase_cdeg_ = 0;
  TimestampNs previous_stamp_ns_ = 0;
};

}  // namespace cooptraj::lidar
