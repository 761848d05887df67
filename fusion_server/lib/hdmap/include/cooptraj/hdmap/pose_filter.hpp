#pragma once
/// @file pose_filter.hpp
/// The map builder's pose filter (paper section "HD map": scan-matching
/// odometry fused with the GNSS/INS solution in a Kalman filter). The state is
/// the body pose in the map frame, s = (x, y, z, roll, pitch, yaw) [m, rad],
/// with its 6x6 covariance:
///  - prediction: an odometry increment T_prev_curr (the body's motion between
///    two scans, in the previous body frame) with its covariance in the
///    increment's own (dx, dy, dz, droll, dpitch, dyaw);
///    s' = state(T_map_prev * T_prev_curr), P' = F P F^T + G Q G^T with the
///    composition's Jacobians F, G (central differences);
///  - update: a GNSS/INS absolute pose z with its covariance R (H = I);
///    innovation nu = z - s (angles wrapped), S = P + R; rejected when the
///    squared Mahalanobis distance nu^T S^-1 nu exceeds the chi-square quantile
///    of 6 degrees of freedom at `gate_false_alarm_rate` (a multipath jump);
///    accepted: K = P S^-1, s += K nu, Joseph form for P.
/// An outage needs nothing: predictions alone carry the pose (and grow P, so
/// the first fix after it passes the gate when the odometry is honest). When
/// every fix for `reset_after_rejected_s` is rejected, the filter trusts the
/// GNSS again: it restarts at the next fix (counted as a reset).
///
/// Pure: time is a parameter, no clock, no files.

#include <cstdint>

#include <Eigen/Core>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::hdmap {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Pose filter settings.
struct PoseFilterConfig {
  double gate_false_alarm_rate = 1e-4;  ///< chance that a good fix fails the chi-square gate (6 dof), (0, 1)
  double reset_after_rejected_s = 5.0;  ///< restart at the GNSS after rejecting every fix this long [s]
};

/// What became of one GNSS/INS fix.
struct GnssVerdict {
  bool accepted = false;
  bool reset = false;                ///< accepted by restarting the filter at it
  double mahalanobis_sq = 0;         ///< nu^T S^-1 nu
};

/// Fuses odometry increments (prediction) with absolute poses (update).
class PoseFilter {
 public:
  /// Throws cooptraj::ConfigError on an invalid configuration.
  explicit PoseFilter(const PoseFilterConfig& config);

  /// Starts (or restarts) at `T_map_body` with covariance `covariance` (state order x y z roll pitch yaw).
  void initialise(const Pose& T_map_body, const Matrix6d& covariance);
  [[nodiscard]] bool initialised() const noexcept { return initialised_; }

  /// Moves the state by the odometry increment `T_prev_curr` (body frame of the previous pose) with
  /// covariance `covariance` of (dx, dy, dz, droll, dpitch, dyaw). Ignored before initialise().
  void predict(const Pose& T_prev_curr, const Matrix6d& covariance);

  /// Fuses the absolute pose `T_map_body` with covariance `covariance`, stamped `stamp_ns`; the first fix
  /// before any initialise() starts the filter.
  GnssVerdict update(const Pose& T_map_body, const Matrix6d& covariance, TimestampNs stamp_ns);

  /// The fused body pose in the map frame.
  [[nodiscard]] Pose pose() const;
  /// The state (x, y, z, roll, pitch, yaw) [m, rad].
  [[nodiscard]] const Vector6d& state() const noexcept { return state_; }
  [[nodiscard]] const Matrix6d& covariance() const noexcept { return covariance_; }
  /// Chi-square gate on the squared Mahalanobis distance.
  [[nodiscard]] double gate() const noexcept { return gate_; }
  /// Fixes accepted by restarting the filter so far.
  [[nodiscard]] std::uint64_t resets() const noexcept { return resets_; }

 private:
  PoseFilterConfig config_;
  double gate_ = 0;
  bool initialised_ = false;
  Vector6d state_ = Vector6d::Zero();
  Matrix6d covariance_ = Matrix6d::Identity();
  TimestampNs first_rejected_ns_ = -1;  // start of the current run of rejected fixes, -1 = none
  std::uint64_t resets_ = 0;
};

/// State (x, y, z, roll, pitch, yaw) of a pose.
[[nodiscard]] Vector6d state_of(const Pose& pose);
/// Pose of a state.
[[nodiscard]] Pose pose_of(const Vector6d& state);

/// Picks a keyframe every `distance_m` of travel.
class KeyframeSelector {
 public:
  /// Throws cooptraj::ConfigError unless distance_m > 0.
  explicit KeyframeSelector(double distance_m);
  /// True for the first pose and for a pose at least distance_m from the last keyframe (which it becomes).
  bool offer(const Pose& T_map_body);
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }

 private:
  double distance_m_;
  bool any_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  std::uint64_t count_ = 0;
};

}  // namespace cooptraj::hdmap
