#pragma once
/// @file geometry.hpp
/// Rigid transforms of CoopTraj: the paper's rotation matrix (eqn:rotation
/// matrix), its pose matrix T = [R t; 0 1] and the projection of one CAV's
/// objects into another CAV's frame (eqn:projection method).
///
/// Frame convention: a pose named `T_a_b` maps coordinates expressed in frame
/// `b` into frame `a` (p_a = T_a_b * p_b); the paper writes it T_b^a. Angles
/// are in radians; yaw is counter-clockwise about +z, 0 along +x.
/// Everything here is pure and never throws.

#include <Eigen/Geometry>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/messages.hpp"

namespace cooptraj {

/// Rigid transform in 3D (rotation + translation [m]).
using Pose = Eigen::Isometry3d;

/// Roll, pitch, yaw (ZYX Tait-Bryan angles) [rad].
struct Rpy {
  double roll = 0;   ///< about x [rad], in (-pi, pi]
  double pitch = 0;  ///< about y [rad], in [-pi/2, pi/2]
  double yaw = 0;    ///< about z [rad], in (-pi, pi]
};

/// The paper's eqn:rotation matrix: R = Rz(yaw) * Ry(pitch) * Rx(roll), so
/// p_parent = R * p_child, for roll phi, pitch theta and heading (yaw) psi:
///
///     [ cψ cθ   -sψ cφ + cψ sθ sφ    sψ sφ + cψ sθ cφ ]
///     [ sψ cθ    cψ cφ + sψ sθ sφ   -cψ sφ + sψ sθ cφ ]
///     [ -sθ      cθ sφ               cθ cφ            ]
///
/// The printed equation has two transcription typos, corrected here: entry
/// (1,2) prints `c(psi) c(theta) s(phi)` where `c(psi) s(theta) s(phi)` is
/// meant, and entry (2,3) prints `-c(phi) s(phi)` where `-c(psi) s(phi)` is
/// meant (with the typos the matrix is not orthonormal).
/// @param roll  rotation about x [rad]
/// @param pitch rotation about y [rad]
/// @param yaw   rotation about z (heading) [rad]
[[nodiscard]] Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

/// Inverse of `rotation_from_rpy` for a proper rotation matrix.
/// Pitch is returned in [-pi/2, pi/2], roll and yaw in (-pi, pi]. At gimbal
/// lock (|pitch| = pi/2, where only yaw -/+ roll is observable) roll is set
/// to 0 and the whole rotation about z is reported as yaw, so
/// `rotation_from_rpy(rpy_from_rotation(R))` still reproduces R.
[[nodiscard]] Rpy rpy_from_rotation(const Eigen::Matrix3d& R);

/// Pose from a translation [m] and roll/pitch/yaw [rad] (eqn:rotation matrix,
/// eqn:translation vector).
[[nodiscard]] Pose make_pose(double x, double y, double z, double roll, double pitch, double yaw);

/// Pose from the wire pose type.
[[nodiscard]] Pose make_pose(const Pose3D& pose);

/// Wire pose type from a pose; angles as in `rpy_from_rotation`.
[[nodiscard]] Pose3D to_pose3d(const Pose& pose);

/// The paper's eqn:projection method, T_CAV1^CAV2 = (T_CAV2^m)^-1 T_CAV1^m:
/// given the poses of a source frame and a destination frame in the map,
/// returns T_dst_src = (T_map_dst)^-1 * T_map_src, which maps points from the
/// source frame into the destination frame.
/// Example: `relative_pose(T_map_cav1, T_map_cav2)` is T_cav2_cav1.
/// @param T_map_src pose of the source frame (e.g. CAV1 LiDAR) in the map
/// @param T_map_dst pose of the destination frame (e.g. CAV2 LiDAR) in the map
[[nodiscard]] Pose relative_pose(const Pose& T_map_src, const Pose& T_map_dst);

/// p_dst = T_dst_src * p_src [m].
[[nodiscard]] Eigen::Vector3d transform_point(const Pose& T_dst_src, const Eigen::Vector3d& p_src);

/// Heading of a ground-plane object after a change of frame [rad].
/// The object's length axis (cos yaw, sin yaw, 0) is rotated by the frame
/// rotation and projected onto the destination xy plane; the result is the
/// angle of that projection, wrapped to (-pi, pi]. For a pure rotation about
/// z this is `yaw_src + yaw(T_dst_src)`. If the rotated axis is (nearly)
/// vertical the projection is undefined and the yaw of the frame rotation is
/// added instead.
/// @param T_dst_src transform from the frame the yaw is given in to the new frame
/// @param yaw_src heading in the source frame [rad]
[[nodiscard]] double yaw_in_frame(const Pose& T_dst_src, double yaw_src);

/// A detected box expressed in another frame: the centre is transformed, the
/// heading is carried over by `yaw_in_frame`, the 3x3 position covariance is
/// rotated (C_dst = R * C_src * R^T) and every other field (size, score,
/// class, point count) is copied. Boxes stay upright (yaw-only) boxes, which
/// is the paper's box model.
/// @param T_dst_src transform from the box's frame to the destination frame
/// @param box_in_src the box in the source frame
[[nodiscard]] DetectedBox transform_box(const Pose& T_dst_src, const DetectedBox& box_in_src);

}  // namespace cooptraj
