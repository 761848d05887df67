#include "cooptraj/hdmap/pose_filter.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/postprocess/kalman.hpp"

namespace cooptraj::hdmap {

namespace {

constexpr double kJacobianStep = 1e-6;  // central differences of the pose composition

/// a - b with the angles (elements 3..5) wrapped.
Vector6d difference(const Vector6d& a, const Vector6d& b) {
  Vector6d d = a - b;
  for (int i = 3; i < 6; ++i) d[i] = wrap_angle(d[i]);
  return d;
}

Vector6d compose(const Vector6d& s, const Vector6d& u) { return state_of(pose_of(s) * pose_of(u)); }

}  // namespace

Vector6d state_of(const Pose& pose) {
  const Rpy rpy = rpy_from_rotation(pose.linear());
  Vector6d s;
  s << pose.translation(), rpy.roll, rpy.pitch, rpy.yaw;
  return s;
}

Pose pose_of(const Vector6d& s) { return make_pose(s[0], s[1], s[2], s[3], s[4], s[5]); }

PoseFilter::PoseFilter(const PoseFilterConfig& config) : config_(config) {
  if (!(config.gate_false_alarm_rate > 0 && config.gate_false_alarm_rate < 1)) {
    throw ConfigError("pose filter: gate_false_alarm_rate must be in (0, 1)");
  }
  if (!(config.reset_after_rejected_s > 0)) throw ConfigError("pose filter: reset_after_rejected_s must be > 0");
  gate_ = postprocess::chi_square_threshold(6, config.gate_false_alarm_rate);
}

void PoseFilter::initialise(const Pose& T_map_body, const Matrix6d& covariance) {
  state_ = state_of(T_map_body);
  covariance_ = covariance;
  initialised_ = true;
  first_rejected_ns_ = -1;
}

void PoseFilter::predict(const Pose& T_prev_curr, const Matrix6d& covariance) {
  if (!initialised_) return;
  const Vector6d u = state_of(T_prev_curr);
  const Vector6d next = compose(state_, u);
  Matrix6d F, G;
  for (int i = 0; i < 6; ++i) {
    Vector6d e = Vector6d::Zero();
    e[i] = kJacobianStep;
    F.col(i) = difference(compose(state_ + e, u), compose(state_ - e, u)) / (2 * kJacobianStep);
    G.col(i) = difference(compose(state_, u + e), compose(state_, u - e)) / (2 * kJacobianStep);
  }
  covariance_ = F * covariance_ * F.transpose() + G * covariance * G.transpose();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());
  state_ = next;
}

GnssVerdict PoseFilter::update(const Pose& T_map_body, const Matrix6d& covariance, TimestampNs stamp_ns) {
  GnssVerdict v;
  if (!initialised_) {
    initialise(T_map_body, covariance);
    v.accepted = true;
    return v;
  }
  const Vector6d z = state_of(T_map_body);
  const Vector6d nu = difference(z, state_);
  const Matrix6d S = covariance_ + covariance;
  const Eigen::LDLT<Matrix6d> S_ldlt(S);
  v.mahalanobis_sq = nu.dot(S_ldlt.solve(nu));
  if (!(v.mahalanobis_sq <= gate_)) {
    if (first_rejected_ns_ < 0) first_rejected_ns_ = stamp_ns;
    if (static_cast<double>(stamp_ns - first_rejected_ns_) * 1e-9 < config_.reset_after_rejected_s) return v;
    initialise(T_map_body, covariance);  // the odometry lost the GNSS for good: trust the fixes again
    ++resets_;
    v.accepted = v.reset = true;
    return v;
  }
  first_rejected_ns_ = -1;
  const Matrix6d K = S_ldlt.solve(covariance_).transpose();  // P S^-1 (P and S symmetric)
  state_ += K * nu;
  for (int i = 3; i < 6; ++i) state_[i] = wrap_angle(state_[i]);
  const Matrix6d I_KH = Matrix6d::Identity() - K;
  covariance_ = I_KH * covariance_ * I_KH.transpose() + K * covariance * K.transpose();
  v.accepted = true;
  return v;
}

Pose PoseFilter::pose() const { return pose_of(state_); }

KeyframeSelector::KeyframeSelector(double distance_m) : distance_m_(distance_m) {
  if (!(distance_m > 0)) throw ConfigError("keyframe_distance must be > 0");
}

bool KeyframeSelector::offer(const Pose& T_map_body) {
  const Eigen::Vector3d p = T_map_body.translation();
  if (any_ && (p - last_).norm() < distance_m_) return false;
  any_ = true;
  last_ = p;
  ++count_;
  return true;
}

}  // namespace cooptraj::hdmap
