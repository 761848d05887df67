#include "cooptraj/common/geometry.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace cooptraj {

namespace {

using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

/// Below this cos(pitch) the ZYX decomposition is treated as gimbal-locked.
constexpr double kGimbalLockCos = 1e-10;
/// Below this horizontal length a rotated length axis counts as vertical [-].
constexpr double kVerticalAxisXy = 1e-9;

}  // namespace

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  // eqn:rotation matrix, written out (typos of the printed version corrected,
  // see the header) rather than as a product of three matrices.
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d R;
  R << cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr,  //
      sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Rpy rpy_from_rotation(const Eigen::Matrix3d& R) {
  Rpy out;
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  // atan2 instead of asin(-R(2,0)): well conditioned near +-pi/2 and immune
  // to |R(2,0)| slightly above 1 from rounding.
  out.pitch = std::atan2(-R(2, 0), cos_pitch);
  if (cos_pitch < kGimbalLockCos) {
    // Only yaw -/+ roll is observable; report it all as yaw (roll = 0).
    // With roll = 0 the second column is (-sin yaw, cos yaw, 0) at both locks.
    out.roll = 0.0;
    out.yaw = std::atan2(-R(0, 1), R(1, 1));
  } else {
    out.roll = std::atan2(R(2, 1), R(2, 2));
    out.yaw = std::atan2(R(1, 0), R(0, 0));
  }
  out.roll = wrap_angle(out.roll);
  out.yaw = wrap_angle(out.yaw);
  return out;
}

Pose make_pose(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = rotation_from_rpy(roll, pitch, yaw);
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Pose make_pose(const Pose3D& pose) {
  return make_pose(pose.x, pose.y, pose.z, pose.roll, pose.pitch, pose.yaw);
}

Pose3D to_pose3d(const Pose& pose) {
  const Rpy rpy = rpy_from_rotation(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  return Pose3D{t.x(), t.y(), t.z(), rpy.roll, rpy.pitch, rpy.yaw};
}

Pose relative_pose(const Pose& T_map_src, const Pose& T_map_dst) {
  // eqn:projection method: T_CAV1^CAV2 = (T_CAV2^m)^-1 T_CAV1^m.
  return T_map_dst.inverse(Eigen::Isometry) * T_map_src;
}

Eigen::Vector3d transform_point(const Pose& T_dst_src, const Eigen::Vector3d& p_src) {
  return T_dst_src * p_src;
}

double yaw_in_frame(const Pose& T_dst_src, double yaw_src) {
  const Eigen::Matrix3d R = T_dst_src.linear();
  const Eigen::Vector3d axis_dst = R * Eigen::Vector3d(std::cos(yaw_src), std::sin(yaw_src), 0.0);
  if (std::hypot(axis_dst.x(), axis_dst.y()) < kVerticalAxisXy) {
    return wrap_angle(yaw_src + rpy_from_rotation(R).yaw);
  }
  return std::atan2(axis_dst.y(), axis_dst.x());
}

DetectedBox transform_box(const Pose& T_dst_src, const DetectedBox& box_in_src) {
  DetectedBox out = box_in_src;
  const Eigen::Vector3d c_dst =
      T_dst_src * Eigen::Vector3d(box_in_src.center_x, box_in_src.center_y, box_in_src.center_z);
  out.center_x = c_dst.x();
  out.center_y = c_dst.y();
  out.center_z = c_dst.z();
  out.yaw = yaw_in_frame(T_dst_src, box_in_src.yaw);

  const Eigen::Matrix3d R = T_dst_src.linear();
  const Eigen::Map<const RowMajor3> C_src(box_in_src.position_covariance.data());
  const RowMajor3 C_rotated = R * C_src * R.transpose();
  // Symmetrise: rounding in the triple product breaks C = C^T by ~1 ulp.
  Eigen::Map<RowMajor3> C_dst(out.position_covariance.data());
  C_dst = 0.5 * (C_rotated + C_rotated.transpose());
  return out;
}

}  // namespace cooptraj
