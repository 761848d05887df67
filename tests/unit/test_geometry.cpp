// Rigid transforms: the paper's eqn:rotation matrix and eqn:projection method,
// checked against values worked out by hand in the comments.

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cooptraj/common/geometry.hpp"

namespace cooptraj {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;

void expect_matrix_near(const Eigen::Matrix3d& actual, const Eigen::Matrix3d& expected, double tol = kTol) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(actual(r, c), expected(r, c), tol) << "entry (" << r + 1 << "," << c + 1 << ")";
    }
  }
}

void expect_vector_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol = kTol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
  EXPECT_NEAR(actual.z(), expected.z(), tol);
}

TEST(Geometry, RotationYaw90MapsXToY) {
  const Eigen::Matrix3d R = rotation_from_rpy(0.0, 0.0, kPi / 2);
  expect_vector_near(R * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  expect_vector_near(R * Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX());
  expect_vector_near(R * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ());
}

TEST(Geometry, RotationPitch60Yaw30MatchesHandComputedZyx) {
  // pitch theta = 30 deg, yaw psi = 60 deg, roll 0: R = Rz(60) Ry(30).
  // c60 = 1/2, s60 = sqrt3/2, c30 = sqrt3/2, s30 = 1/2
  //   row 1: [c60 c30, -s60, c60 s30] = [sqrt3/4, -sqrt3/2, 1/4]
  //   row 2: [s60 c30,  c60, s60 s30] = [3/4, 1/2, sqrt3/4]
  //   row 3: [-s30, 0, c30]           = [-1/2, 0, sqrt3/2]
  const double r3 = std::sqrt(3.0);
  Eigen::Matrix3d expected;
  expected << r3 / 4, -r3 / 2, 0.25,  //
      0.75, 0.5, r3 / 4,              //
      -0.5, 0.0, r3 / 2;
  expect_matrix_near(rotation_from_rpy(0.0, kPi / 6, kPi / 3), expected);
}

TEST(Geometry, RotationRoll90Yaw90MatchesHandComputedZyx) {
  // Rx(90) = [1 0 0; 0 0 -1; 0 1 0], Rz(90) = [0 -1 0; 1 0 0; 0 0 1]
  // Rz(90) Rx(90) = [0 0 1; 1 0 0; 0 1 0]: body x -> map y, body y -> map z, body z -> map x.
  Eigen::Matrix3d expected;
  expected << 0, 0, 1,  //
      1, 0, 0,          //
      0, 1, 0;
  expect_matrix_near(rotation_from_rpy(kPi / 2, 0.0, kPi / 2), expected);
}

TEST(Geometry, RotationEqualsZyxProductOfElementaryRotations) {
  const double roll = 0.1, pitch = -0.2, yaw = 0.3;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  expect_matrix_near(rotation_from_rpy(roll, pitch, yaw), expected);
}

TEST(Geometry, RotationCorrectsThePrintedEquationTypos) {
  // eqn:rotation matrix as printed: entry (1,2) = -s(psi)c(phi) + c(psi)c(theta)s(phi) and
  // entry (2,3) = -c(phi)s(phi) + s(psi)s(theta)c(phi). The orthonormal ZYX
  // matrix has c(psi)s(theta)s(phi) and -c(psi)s(phi) there; all other
  // entries are as printed.
  const double phi = 0.1, theta = -0.2, psi = 0.3;  // roll, pitch, heading
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  const Eigen::Matrix3d R = rotation_from_rpy(phi, theta, psi);

  EXPECT_NEAR(R(0, 1), -sp * cf + cp * st * sf, kTol);
  EXPECT_NEAR(R(1, 2), -cp * sf + sp * st * cf, kTol);
  EXPECT_GT(std::abs(R(0, 1) - (-sp * cf + cp * ct * sf)), 1e-3);  // printed (1,2) is wrong
  EXPECT_GT(std::abs(R(1, 2) - (-cf * sf + sp * st * cf)), 1e-3);  // printed (2,3) is wrong
  EXPECT_NEAR(R(0, 0), cp * ct, kTol);
  EXPECT_NEAR(R(0, 2), sp * sf + cp * st * cf, kTol);
  EXPECT_NEAR(R(1, 0), sp * ct, kTol);
  EXPECT_NEAR(R(1, 1), cp * cf + sp * st * sf, kTol);
  EXPECT_NEAR(R(2, 0), -st, kTol);
  EXPECT_NEAR(R(2, 1), ct * sf, kTol);
  EXPECT_NEAR(R(2, 2), ct * cf, kTol);
  expect_matrix_near(R * R.transpose(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(R.determinant(), 1.0, kTol);
}

TEST(Geometry, RpyRoundTripsForRandomAngles) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-kPi + 1e-6, kPi);
  std::uniform_real_distribution<double> pitch(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const double r = angle(rng), p = pitch(rng), y = angle(rng);
    const Rpy rpy = rpy_from_rotation(rotation_from_rpy(r, p, y));
    EXPECT_NEAR(rpy.roll, r, 1e-9);
    EXPECT_NEAR(rpy.pitch, p, 1e-9);
    EXPECT_NEAR(rpy.yaw, y, 1e-9);
  }
}

TEST(Geometry, RpyAtGimbalLockPutsRotationIntoYawAndReproducesMatrix) {
  for (const double pitch : {kPi / 2, -kPi / 2}) {
    const Eigen::Matrix3d R = rotation_from_rpy(0.4, pitch, -1.1);
    const Rpy rpy = rpy_from_rotation(R);
    EXPECT_NEAR(rpy.pitch, pitch, 1e-9);
    EXPECT_EQ(rpy.roll, 0.0);
    expect_matrix_near(rotation_from_rpy(rpy.roll, rpy.pitch, rpy.yaw), R, 1e-9);
  }
  // pitch +90: only yaw - roll is observable -> yaw = -1.1 - 0.4
  EXPECT_NEAR(rpy_from_rotation(rotation_from_rpy(0.4, kPi / 2, -1.1)).yaw, -1.5, 1e-9);
  // pitch -90: only yaw + roll is observable -> yaw = -1.1 + 0.4
  EXPECT_NEAR(rpy_from_rotation(rotation_from_rpy(0.4, -kPi / 2, -1.1)).yaw, -0.7, 1e-9);
}

TEST(Geometry, PoseRoundTripsThroughPose3D) {
  const Pose3D in{1.5, -2.0, 0.25, 0.05, -0.1, 2.5};
  const Pose3D out = to_pose3d(make_pose(in));
  EXPECT_NEAR(out.x, in.x, kTol);
  EXPECT_NEAR(out.y, in.y, kTol);
  EXPECT_NEAR(out.z, in.z, kTol);
  EXPECT_NEAR(out.roll, in.roll, kTol);
  EXPECT_NEAR(out.pitch, in.pitch, kTol);
  EXPECT_NEAR(out.yaw, in.yaw, kTol);
}

TEST(Geometry, ProjectionEquationMapsCav1PointIntoCav2Frame) {
  // CAV1 at map (10, 0, 0) heading east (yaw 0); CAV2 at map (0, 5, 0)
  // heading north (yaw 90 deg). A point 2 m ahead, 1 m left and 0.5 m up of
  // CAV1 is at map (12, 1, 0.5). Relative to CAV2 it is (12, -4, 0.5) in map
  // axes; CAV2's x axis is map +y and its y axis is map -x, so in CAV2
  // coordinates x = -4, y = -12, z = 0.5.
  const Pose T_map_cav1 = make_pose(10.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  const Pose T_map_cav2 = make_pose(0.0, 5.0, 0.0, 0.0, 0.0, kPi / 2);
  const Pose T_cav2_cav1 = relative_pose(T_map_cav1, T_map_cav2);

  expect_vector_near(transform_point(T_cav2_cav1, {2.0, 1.0, 0.5}), {-4.0, -12.0, 0.5});
  // CAV1's origin (map (10, 0)) is (10, -5) from CAV2 -> CAV2 coords (-5, -10, 0);
  // CAV1 is rotated by -90 deg relative to CAV2.
  expect_vector_near(T_cav2_cav1.translation(), {-5.0, -10.0, 0.0});
  EXPECT_NEAR(to_pose3d(T_cav2_cav1).yaw, -kPi / 2, kTol);
  // Same as the literal equation (T_CAV2^m)^-1 T_CAV1^m.
  expect_matrix_near(T_cav2_cav1.linear(), (T_map_cav2.inverse() * T_map_cav1).linear());
}

TEST(Geometry, ProjectionEquationWithTiltedPosesAgreesWithGoingThroughTheMap) {
  const Pose T_map_cav1 = make_pose(105.2, -40.7, 1.9, 0.02, -0.03, 2.1);
  const Pose T_map_cav2 = make_pose(88.0, -12.5, 2.2, -0.01, 0.04, -0.6);
  const Pose T_cav2_cav1 = relative_pose(T_map_cav1, T_map_cav2);
  const Eigen::Vector3d p_cav1(12.0, -3.5, -1.2);
  const Eigen::Vector3d p_map = transform_point(T_map_cav1, p_cav1);
  expect_vector_near(transform_point(T_cav2_cav1, p_cav1), T_map_cav2.inverse() * p_map, 1e-9);
  // T_cav1_cav2 * T_cav2_cav1 = identity
  const Pose identity = relative_pose(T_map_cav2, T_map_cav1) * T_cav2_cav1;
  EXPECT_TRUE(identity.isApprox(Pose::Identity(), 1e-12));
}

TEST(Geometry, WrapAngleMapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, kTol);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, kTol);
  EXPECT_NEAR(wrap_angle(7 * kPi), kPi, 1e-9);
  EXPECT_NEAR(wrap_angle(-3 * kPi), kPi, 1e-9);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.25), 0.25, kTol);
  EXPECT_TRUE(std::isnan(wrap_angle(std::nan(""))));
  EXPECT_TRUE(std::isnan(wrap_angle(INFINITY)));
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(Geometry, YawInFrameAddsFrameYawForPureRotationAboutZ) {
  const Pose T = make_pose(3.0, 4.0, 0.0, 0.0, 0.0, 1.0);
  EXPECT_NEAR(yaw_in_frame(T, 0.5), 1.5, kTol);
  EXPECT_NEAR(yaw_in_frame(T, 3.0), wrap_angle(4.0), kTol);
}

TEST(Geometry, YawInFrameProjectsTiltedLengthAxisOntoGround) {
  // Roll tilt 0.2: a box along x stays along x; a box along y is tilted to
  // (0, cos 0.2, sin 0.2), which still projects onto +y.
  const Pose T_roll = make_pose(0, 0, 0, 0.2, 0.0, 0.0);
  EXPECT_NEAR(yaw_in_frame(T_roll, 0.0), 0.0, kTol);
  EXPECT_NEAR(yaw_in_frame(T_roll, kPi / 2), kPi / 2, kTol);
  // Yaw 0.5 and pitch 0.1: the x axis maps to the first column
  // (c0.5 c0.1, s0.5 c0.1, -s0.1), whose ground heading is exactly 0.5.
  EXPECT_NEAR(yaw_in_frame(make_pose(0, 0, 0, 0.0, 0.1, 0.5), 0.0), 0.5, kTol);
  // Pitch 90 deg turns the x axis vertical: fall back to the frame yaw.
  EXPECT_NEAR(yaw_in_frame(make_pose(0, 0, 0, 0.0, kPi / 2, 0.3), 0.0), 0.3, 1e-9);
}

TEST(Geometry, TransformBoxMovesCentreRotatesHeadingAndCovariance) {
  // Same scenario as ProjectionEquationMapsCav1PointIntoCav2Frame.
  const Pose T_cav2_cav1 = relative_pose(make_pose(10, 0, 0, 0, 0, 0), make_pose(0, 5, 0, 0, 0, kPi / 2));
  DetectedBox box;
  box.center_x = 2.0;
  box.center_y = 1.0;
  box.center_z = 0.5;
  box.length = 4.5;
  box.width = 1.8;
  box.height = 1.5;
  box.yaw = 0.3;
  box.score = 0.8f;
  box.class_label = ObjectClass::kCar;
  box.point_count = 120;
  box.position_covariance = {1, 0, 0, 0, 4, 0, 0, 0, 9};

  const DetectedBox out = transform_box(T_cav2_cav1, box);
  EXPECT_NEAR(out.center_x, -4.0, kTol);
  EXPECT_NEAR(out.center_y, -12.0, kTol);
  EXPECT_NEAR(out.center_z, 0.5, kTol);
  EXPECT_NEAR(out.yaw, 0.3 - kPi / 2, kTol);
  // Rotation by -90 deg about z swaps the x and y variances.
  const Covariance3 expected_cov = {4, 0, 0, 0, 1, 0, 0, 0, 9};
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(out.position_covariance[i], expected_cov[i], kTol) << i;
  EXPECT_EQ(out.length, box.length);
  EXPECT_EQ(out.width, box.width);
  EXPECT_EQ(out.height, box.height);
  EXPECT_EQ(out.score, box.score);
  EXPECT_EQ(out.class_label, box.class_label);
  EXPECT_EQ(out.point_count, box.point_count);
}

TEST(Geometry, TransformBoxRotatesOffDiagonalCovariance) {
  // Yaw 45 deg on diag(1, 0, 0): R C R^T = [1/2 1/2 0; 1/2 1/2 0; 0 0 0].
  DetectedBox box;
  box.length = box.width = box.height = 1.0;
  box.position_covariance = {1, 0, 0, 0, 0, 0, 0, 0, 0};
  const DetectedBox out = transform_box(make_pose(0, 0, 0, 0, 0, kPi / 4), box);
  const Covariance3 expected = {0.5, 0.5, 0, 0.5, 0.5, 0, 0, 0, 0};
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(out.position_covariance[i], expected[i], kTol) << i;
}

}  // namespace
}  // namespace cooptraj
