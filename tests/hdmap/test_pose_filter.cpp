// The map builder's pose filter on synthetic drives: odometry drift bridged and
// pulled back by GNSS, an unreported GNSS jump rejected by the gate, an outage
// carried on odometry, and keyframe spacing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cooptraj/common/error.hpp"
#include "cooptraj/hdmap/pose_filter.hpp"

namespace cooptraj::hdmap {
namespace {

constexpr TimestampNs kStepNs = 100'000'000;  // 10 Hz scans

Matrix6d diag(double position_sigma_m, double angle_sigma_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(position_sigma_m * position_sigma_m), Eigen::Vector3d::Constant(angle_sigma_rad * angle_sigma_rad);
  return d.asDiagonal();
}

/// Truth: 25 m/s along a gentle left curve (yaw rate 0.02 rad/s) from the origin heading east.
Pose truth_at(int k) {
  const double t = 0.1 * k, v = 25, w = 0.02;
  const double yaw = w * t;
  return make_pose(v / w * std::sin(yaw), v / w * (1 - std::cos(yaw)), 0.01 * v * t, 0, -0.01, yaw);
}

/// The odometry between scans k-1 and k, biased like a scan matcher that slightly overestimates distance
/// and turns a little (0.2 %, 0.2 mrad per scan); its covariance (3 cm, 1 mrad per scan) covers the bias.
Pose odometry(int k) {
  Pose d = truth_at(k - 1).inverse() * truth_at(k);
  d.translation() *= 1.002;
  return d * make_pose(0, 0, 0, 0, 0, 0.0002);
}

struct Drive {
  double worst_fused_m = 0, worst_odometry_m = 0;
  double fused_at_end_m = 0, odometry_at_end_m = 0;
  int accepted = 0, rejected = 0;
};

/// 60 s; GNSS (2 cm noise) at 10 Hz except in [outage_from, outage_to) seconds; a 3 m unreported jump in
/// [jump_from, jump_to).
Drive drive(double outage_from, double outage_to, double jump_from = -1, double jump_to = -1) {
  PoseFilter filter(PoseFilterConfig{});
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0, 0.02);
  Pose dead_reckoning = truth_at(0);
  filter.initialise(truth_at(0), diag(0.02, 0.002));
  Drive d;
  for (int k = 1; k <= 600; ++k) {
    const double t = 0.1 * k;
    filter.predict(odometry(k), diag(0.03, 0.001));
    dead_reckoning = dead_reckoning * odometry(k);
    if (!(t >= outage_from && t < outage_to)) {
      Pose fix = truth_at(k);
      fix.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      if (t >= jump_from && t < jump_to) fix.translation().x() += 3.0;
      const GnssVerdict v = filter.update(fix, diag(0.02, 0.002), k * kStepNs);
      (v.accepted ? d.accepted : d.rejected) += 1;
    }
    const double e = (filter.pose().translation() - truth_at(k).translation()).norm();
    d.worst_fused_m = std::max(d.worst_fused_m, e);
    d.worst_odometry_m = std::max(d.worst_odometry_m, (dead_reckoning.translation() - truth_at(k).translation()).norm());
    d.fused_at_end_m = e;
    d.odometry_at_end_m = (dead_reckoning.translation() - truth_at(k).translation()).norm();
  }
  return d;
}

TEST(PoseFilter, GnssPullsADriftingOdometryBack) {
  const Drive d = drive(-1, -1);
  EXPECT_GT(d.worst_odometry_m, 10.0);  // 0.2 % of 1.5 km and the heading bias
  EXPECT_LT(d.worst_fused_m, 0.08);
  EXPECT_EQ(d.rejected, 0);
  EXPECT_EQ(d.accepted, 600);
}

TEST(PoseFilter, AnOutageIsBridgedOnOdometryAndTheFirstFixAfterItIsAccepted) {
  const Drive d = drive(20, 26);  // 6 s, 150 m without GNSS
  EXPECT_EQ(d.rejected, 0);
  EXPECT_EQ(d.accepted, 600 - 60);
  // The odometry's bias over 150 m (0.3 m along, 25 m/s * 0.002 rad/s * (6 s)^2 / 2 = 0.9 m across), not the
  // whole drive's drift; back at GNSS accuracy at the end.
  EXPECT_LT(d.worst_fused_m, 1.5);
  EXPECT_GT(d.worst_fused_m, 0.3);
  EXPECT_LT(d.fused_at_end_m, 0.08);
}

TEST(PoseFilter, AnUnreportedJumpIsRejectedByTheGate) {
  const Drive d = drive(-1, -1, 30, 31);  // 3 m east for 1 s, the receiver claiming 2 cm
  EXPECT_EQ(d.rejected, 10);
  EXPECT_LT(d.worst_fused_m, 0.1);
}

TEST(PoseFilter, AJumpThatNeverEndsIsTrustedAfterTheResetTime) {
  PoseFilter filter(PoseFilterConfig{.gate_false_alarm_rate = 1e-4, .reset_after_rejected_s = 2.0});
  filter.initialise(make_pose(0, 0, 0, 0, 0, 0), diag(0.02, 0.002));
  int rejected = 0;
  for (int k = 1; k <= 40; ++k) {
    filter.predict(make_pose(0, 0, 0, 0, 0, 0), diag(0.01, 0.001));
    const GnssVerdict v = filter.update(make_pose(5, 0, 0, 0, 0, 0), diag(0.02, 0.002), k * kStepNs);
    if (!v.accepted) ++rejected;
    if (v.reset) {
      EXPECT_EQ(k, 21);  // the first fix 2 s after the first rejected one
    }
  }
  EXPECT_EQ(rejected, 20);
  EXPECT_EQ(filter.resets(), 1U);
  EXPECT_NEAR(filter.pose().translation().x(), 5.0, 1e-3);
}

TEST(PoseFilter, YawIsFusedAcrossTheWrap) {
  PoseFilter filter(PoseFilterConfig{});
  filter.initialise(make_pose(0, 0, 0, 0, 0, std::numbers::pi - 0.001), diag(0.1, 0.01));
  const GnssVerdict v = filter.update(make_pose(0, 0, 0, 0, 0, -std::numbers::pi + 0.001), diag(0.1, 0.01), 0);
  EXPECT_TRUE(v.accepted);
  EXPECT_LT(v.mahalanobis_sq, 1.0);
  EXPECT_NEAR(std::abs(filter.state()[5]), std::numbers::pi, 1e-6);
}

TEST(PoseFilter, TheFirstFixStartsAnUninitialisedFilterAndPredictionWaitsForIt) {
  PoseFilter filter(PoseFilterConfig{});
  filter.predict(make_pose(1, 0, 0, 0, 0, 0), diag(0.01, 0.001));
  EXPECT_FALSE(filter.initialised());
  EXPECT_TRUE(filter.update(make_pose(3, 4, 0, 0, 0, 0.5), diag(0.02, 0.002), 0).accepted);
  EXPECT_TRUE(filter.initialised());
  EXPECT_NEAR(filter.pose().translation().y(), 4, 1e-12);
  EXPECT_NEAR(filter.gate(), 27.856, 1e-2);  // chi-square, 6 dof, 1e-4
}

TEST(PoseFilter, RejectsAnInvalidConfiguration) {
  EXPECT_THROW(PoseFilter(PoseFilterConfig{.gate_false_alarm_rate = 0}), ConfigError);
  EXPECT_THROW(PoseFilter(PoseFilterConfig{.reset_after_rejected_s = 0}), ConfigError);
  EXPECT_THROW(KeyframeSelector(0), ConfigError);
}

TEST(KeyframeSelector, PicksOneKeyframeEveryDistance) {
  KeyframeSelector keyframes(5.0);
  int picked = 0;
  for (int k = 0; k <= 100; ++k) {  // 0.7 m per scan over 70 m
    if (keyframes.offer(make_pose(0.7 * k, 0, 0, 0, 0, 0))) ++picked;
  }
  EXPECT_EQ(picked, 13);  // scans 0, 8, ..., 96: 5.6 m apart
  EXPECT_EQ(keyframes.count(), static_cast<std::uint64_t>(picked));
}

}  // namespace
}  // namespace cooptraj::hdmap
