// PoseBuffer: time-ordered GNSS/INS poses, interpolation and bounded extrapolation.

#include "cooptraj/edge/pose_buffer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace cooptraj::edge {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr TimestampNs kT0 = 1'780'333'200'000'000'000;  // any epoch stamp

Pose3D pose(double x, double y, double yaw, double roll = 0, double pitch = 0, double z = 0) {
  return Pose3D{x, y, z, roll, pitch, yaw};
}

TEST(PoseBuffer, InterpolatesPositionAndAttitudeLinearly) {
  PoseBuffer b;
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0.1, 0.01, -0.02, 1.0)));
  ASSERT_TRUE(b.add(kT0 + 100 * kNsPerMs, pose(10, -2, 0.3, 0.03, 0.02, 2.0)));
  const auto p = b.at(kT0 + 25 * kNsPerMs);
  ASSERT_TRUE(p) << p.status().to_string();
  EXPECT_NEAR(p->x, 2.5, 1e-12);
  EXPECT_NEAR(p->y, -0.5, 1e-12);
  EXPECT_NEAR(p->z, 1.25, 1e-12);
  EXPECT_NEAR(p->roll, 0.015, 1e-12);
  EXPECT_NEAR(p->pitch, -0.01, 1e-12);
  EXPECT_NEAR(p->yaw, 0.15, 1e-12);
  EXPECT_EQ(b.stats().interpolated, 1U);
}

TEST(PoseBuffer, ExactStampReturnsTheSample) {
  PoseBuffer b;
  ASSERT_TRUE(b.add(kT0, pose(1, 2, 0.5)));
  ASSERT_TRUE(b.add(kT0 + 10 * kNsPerMs, pose(3, 4, 0.6)));
  const auto p = b.at(kT0 + 10 * kNsPerMs);
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, pose(3, 4, 0.6));
}

TEST(PoseBuffer, YawTakesTheShorterArcAcrossPi) {
  PoseBuffer b;
  ASSERT_TRUE(b.add(kT0, pose(0, 0, kPi - 0.1)));
  ASSERT_TRUE(b.add(kT0 + 100 * kNsPerMs, pose(0, 0, -kPi + 0.1)));
  const auto mid = b.at(kT0 + 50 * kNsPerMs);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(std::abs(mid->yaw), kPi, 1e-9);  // through pi, not through 0
  const auto quarter = b.at(kT0 + 25 * kNsPerMs);
  ASSERT_TRUE(quarter);
  EXPECT_NEAR(quarter->yaw, kPi - 0.05, 1e-9);
  const auto three_quarters = b.at(kT0 + 75 * kNsPerMs);
  ASSERT_TRUE(three_quarters);
  EXPECT_NEAR(three_quarters->yaw, -kPi + 0.05, 1e-9);  // wrapped into (-pi, pi]
}

TEST(PoseBuffer, ExtrapolatesUpToTheBoundThenFails) {
  PoseBufferConfig c;
  c.max_extrapolation_ns = 100 * kNsPerMs;
  PoseBuffer b(c);
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0)));
  ASSERT_TRUE(b.add(kT0 + 10 * kNsPerMs, pose(0.2, 0, 0.01)));  // 20 m/s, 1 rad/s
  const auto ahead = b.at(kT0 + 60 * kNsPerMs);
  ASSERT_TRUE(ahead) << ahead.status().to_string();
  EXPECT_NEAR(ahead->x, 1.2, 1e-9);
  EXPECT_NEAR(ahead->yaw, 0.06, 1e-9);
  const auto behind = b.at(kT0 - 50 * kNsPerMs);
  ASSERT_TRUE(behind);
  EXPECT_NEAR(behind->x, -1.0, 1e-9);
  EXPECT_EQ(b.stats().extrapolated, 2U);

  const auto too_new = b.at(kT0 + 10 * kNsPerMs + 101 * kNsPerMs);
  EXPECT_EQ(too_new.status().code(), StatusCode::kOutOfRange);
  const auto too_old = b.at(kT0 - 101 * kNsPerMs);
  EXPECT_EQ(too_old.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(b.stats().too_new, 1U);
  EXPECT_EQ(b.stats().too_old, 1U);
}

TEST(PoseBuffer, ZeroExtrapolationOnlyServesCoveredStamps) {
  PoseBufferConfig c;
  c.max_extrapolation_ns = 0;
  PoseBuffer b(c);
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0)));
  ASSERT_TRUE(b.add(kT0 + 10 * kNsPerMs, pose(1, 0, 0)));
  EXPECT_TRUE(b.at(kT0 + 10 * kNsPerMs));
  EXPECT_FALSE(b.at(kT0 + 10 * kNsPerMs + 1));
}

TEST(PoseBuffer, RejectsAndCountsDuplicateOutOfOrderAndNonFiniteSamples) {
  PoseBuffer b;
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0)));
  ASSERT_TRUE(b.add(kT0 + 10, pose(1, 0, 0)));
  EXPECT_EQ(b.add(kT0 + 10, pose(5, 5, 0)).code(), StatusCode::kOutOfOrder);
  EXPECT_EQ(b.add(kT0 + 5, pose(5, 5, 0)).code(), StatusCode::kOutOfOrder);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(b.add(kT0 + 20, pose(nan, 0, 0)).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(b.add(kT0 + 20, pose(0, 0, std::numeric_limits<double>::infinity())).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(b.size(), 2U);
  EXPECT_EQ(b.stats().added, 2U);
  EXPECT_EQ(b.stats().duplicates, 1U);
  EXPECT_EQ(b.stats().out_of_order, 1U);
  EXPECT_EQ(b.stats().non_finite, 2U);
  // The rejected samples changed nothing.
  const auto p = b.at(kT0 + 10);
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, pose(1, 0, 0));
  // A NaN sample after good ones is accepted again once finite.
  EXPECT_TRUE(b.add(kT0 + 20, pose(2, 0, 0)));
}

TEST(PoseBuffer, EmptyBufferAndGapsFailWithACount) {
  PoseBufferConfig c;
  c.max_gap_ns = 500 * kNsPerMs;
  PoseBuffer b(c);
  EXPECT_EQ(b.at(kT0).status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(b.coverage(kT0), PoseCoverage::kEmpty);
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0)));
  ASSERT_TRUE(b.add(kT0 + 2 * kNsPerSecond, pose(40, 0, 0)));  // GNSS outage of 2 s
  EXPECT_EQ(b.at(kT0 + kNsPerSecond).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(b.stats().empty, 1U);
  EXPECT_EQ(b.stats().gaps, 1U);
}

TEST(PoseBuffer, CoverageTellsWhetherToWaitForMoreData) {
  PoseBuffer b;
  ASSERT_TRUE(b.add(kT0, pose(0, 0, 0)));
  ASSERT_TRUE(b.add(kT0 + 10, pose(1, 0, 0)));
  EXPECT_EQ(b.coverage(kT0 + 5), PoseCoverage::kCovered);
  EXPECT_EQ(b.coverage(kT0 + 11), PoseCoverage::kAfterNewest);
  EXPECT_EQ(b.coverage(kT0 - 1), PoseCoverage::kBeforeOldest);
}

TEST(PoseBuffer, EvictsTheOldestAtCapacity) {
  PoseBufferConfig c;
  c.capacity = 3;
  PoseBuffer b(c);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(b.add(kT0 + i * 10, pose(i, 0, 0)));
  EXPECT_EQ(b.size(), 3U);
  EXPECT_TRUE(b.full());
  EXPECT_EQ(b.stats().evicted, 2U);
  EXPECT_EQ(b.oldest_ns(), kT0 + 20);
  EXPECT_EQ(b.newest_ns(), kT0 + 40);
}

TEST(PoseBuffer, TrimKeepsTheSampleBeforeTheStamp) {
  PoseBuffer b;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(b.add(kT0 + i * 10, pose(i, 0, 0)));
  b.trim_before(kT0 + 55);
  EXPECT_EQ(b.oldest_ns(), kT0 + 50);
  const auto p = b.at(kT0 + 55);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 5.5, 1e-12);
}

// Random straight-line motion sampled at 100 Hz with random jitter: every
// lookup between samples reproduces the line (seeded).
TEST(PoseBuffer, ReproducesConstantVelocityMotionAtRandomStamps) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<DurationNs> jitter(-2 * kNsPerMs, 2 * kNsPerMs);
  PoseBuffer b;
  const double vx = 27.0, vy = -3.0, yaw_rate = 0.05;
  auto truth = [&](TimestampNs t) {
    const double s = static_cast<double>(t - kT0) * 1e-9;
    return pose(vx * s, vy * s, std::remainder(3.0 + yaw_rate * s, 2 * kPi));
  };
  for (int i = 0; i < 500; ++i) {
    const TimestampNs t = kT0 + i * 10 * kNsPerMs + jitter(rng);
    ASSERT_TRUE(b.add(t, truth(t)));
  }
  std::uniform_int_distribution<DurationNs> when(kT0 + 20 * kNsPerMs, kT0 + 4900 * kNsPerMs);
  for (int i = 0; i < 200; ++i) {
    const TimestampNs t = when(rng);
    const auto p = b.at(t);
    ASSERT_TRUE(p);
    const Pose3D expected = truth(t);
    EXPECT_NEAR(p->x, expected.x, 1e-6);
    EXPECT_NEAR(p->y, expected.y, 1e-6);
    EXPECT_NEAR(std::remainder(p->yaw - expected.yaw, 2 * kPi), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace cooptraj::edge
