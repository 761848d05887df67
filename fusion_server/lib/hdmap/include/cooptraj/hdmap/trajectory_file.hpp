#pragma once
/// @file trajectory_file.hpp
/// A map build's trajectory.csv: one row per LiDAR rotation, the body pose
/// (the frame the agent's GNSS/INS reports: a CAV's rear axle on the ground)
/// in the map frame at the rotation's stamp (agent clock), as the map used it,
/// next to the two estimates it was fused from, so that an evaluation can
/// compare all three on the same instants:
///
/// | column | unit | meaning |
/// |---|---|---|
/// | time | s | the rotation's stamp, agent clock (9 decimals) |
/// | x_m, y_m, z_m | m | fused body position, map frame |
/// | roll_deg, pitch_deg, yaw_deg | deg | fused attitude (yaw ENU, CCW from east) |
/// | source | | fused, odometry_only (no GNSS fix), gnss_rejected (fixes gated out), gnss_only (scan matching failed) |
/// | gnss_x_m ... gnss_yaw_deg | m, deg | the GNSS/INS pose interpolated at the stamp; empty when none covers it (an outage) |
/// | odom_x_m ... odom_yaw_deg | m, deg | scan-matching odometry alone, chained from the first fused pose |
///
/// Reading needs the header, `time`, `x_m`, `y_m`, `z_m` and `yaw_deg`; other
/// columns are optional (absent attitude reads as 0, absent estimates as none).

#include <array>
#include <istream>
#include <optional>
#include <ostream>
#include <span>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::hdmap {

/// Where a row's fused pose came from.
enum class PoseSource {
  kFused,         ///< odometry and an accepted GNSS/INS fix
  kOdometryOnly,  ///< no GNSS/INS fix since the last row (outage, or a drive without GNSS)
  kGnssRejected,  ///< fixes came, every one failed the chi-square gate
  kGnssOnly,      ///< scan matching failed: the fix (or the motion model) alone
};

/// Every source, in the order above (for tables and legends).
inline constexpr std::array<PoseSource, 4> kPoseSources{PoseSource::kFused, PoseSource::kOdometryOnly,
                                                       PoseSource::kGnssRejected, PoseSource::kGnssOnly};

/// The CSV name of a source ("fused", "odometry_only", "gnss_rejected", "gnss_only").
[[nodiscard]] std::string_view pose_source_name(PoseSource source) noexcept;

/// One trajectory row.
struct TrajectoryRow {
  TimestampNs time_ns = 0;
  Pose3D fused;                     ///< map frame [m, rad]
  PoseSource source = PoseSource::kFused;
  std::optional<Pose3D> gnss;       ///< GNSS/INS alone at the stamp (none in an outage)
  std::optional<Pose3D> odometry;   ///< scan-matching odometry alone
  bool operator==(const TrajectoryRow&) const = default;
};

/// The header line (no newline).
[[nodiscard]] std::string trajectory_csv_header();
/// One row (no newline): metres with 4 decimals, degrees with 5.
[[nodiscard]] std::string trajectory_csv_row(const TrajectoryRow& row);

/// Reads a trajectory.csv; `name` (the file's path) prefixes errors. A missing
/// required column, a malformed number or an unknown source is kInvalidArgument
/// naming the line.
[[nodiscard]] Result<std::vector<TrajectoryRow>> read_trajectory_csv(std::istream& in, std::string_view name);

}  // namespace cooptraj::hdmap
