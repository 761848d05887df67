// Gap filling: fusion weights and the forward / backward predictions.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cooptraj/postprocess/reconstruction.hpp"

namespace cooptraj::postprocess {
namespace {

constexpr TimestampNs kT0 = 1'700'000'000LL * kNsPerSecond;

TEST(FusionWeights, AreOneAndZeroAtTheGapEnds) {
  EXPECT_DOUBLE_EQ(fusion_weights(0.0, 2.0).forward, 1.0);
  EXPECT_DOUBLE_EQ(fusion_weights(0.0, 2.0).backward, 0.0);
  EXPECT_DOUBLE_EQ(fusion_weights(2.0, 2.0).forward, 0.0);
  EXPECT_DOUBLE_EQ(fusion_weights(2.0, 2.0).backward, 1.0);
  EXPECT_DOUBLE_EQ(fusion_weights(0.5, 2.0).forward, 0.75);
  EXPECT_DOUBLE_EQ(fusion_weights(0.5, 2.0).backward, 0.25);
}

TEST(ReconstructGap, FillsAtTheSamplePeriodStrictlyInsideTheGap) {
  const GapEnd a{kT0, 0, 0, 0, 20, {}, {}};
  const GapEnd b{kT0 + kNsPerSecond, 20, 0, 0, 20, {}, {}};
  const auto g = reconstruct_gap(a, b, 100 * kNsPerMs);
  ASSERT_EQ(g.size(), 9U);
  EXPECT_EQ(g.front().time_ns, kT0 + 100 * kNsPerMs);
  EXPECT_EQ(g.back().time_ns, kT0 + 900 * kNsPerMs);
  EXPECT_NEAR(g.front().weight_forward, 0.9, 1e-12);
  EXPECT_NEAR(g.back().weight_forward, 0.1, 1e-12);
  for (const auto& s : g) EXPECT_NEAR(s.x_m, 20.0 * to_seconds(s.time_ns - kT0), 1e-9);
  EXPECT_TRUE(reconstruct_gap(b, a, 100 * kNsPerMs).empty());
}

TEST(ReconstructGap, FusesForwardAndBackwardPredictions) {
  // The new piece starts 1 m to the left of the old one's prediction: the
  // fused path moves from the forward to the backward prediction linearly.
  const GapEnd a{kT0, 0, 0, 0, 10, {}, {}};
  const GapEnd b{kT0 + 2 * kNsPerSecond, 20, 1.0, 0, 10, {}, {}};
  const auto g = reconstruct_gap(a, b, 100 * kNsPerMs);
  ASSERT_EQ(g.size(), 19U);
  for (const auto& s : g) {
    const double dt = to_seconds(s.time_ns - kT0);
    EXPECT_NEAR(s.y_m, dt / 2.0 * 1.0, 1e-9);
    EXPECT_NEAR(s.x_m, 10 * dt, 1e-9);
    // The two predictions it fused: straight on from each end.
    EXPECT_NEAR(s.forward_x_m, 10 * dt, 1e-9);
    EXPECT_NEAR(s.forward_y_m, 0.0, 1e-9);
    EXPECT_NEAR(s.backward_x_m, 10 * dt, 1e-9);
    EXPECT_NEAR(s.backward_y_m, 1.0, 1e-9);
    EXPECT_NEAR(s.y_m, s.weight_forward * s.forward_y_m + (1 - s.weight_forward) * s.backward_y_m, 1e-12);
  }
}

TEST(ReconstructGap, InterpolatesHeadingAlongTheShorterArcAndSpeed) {
  const GapEnd a{kT0, 0, 0, std::numbers::pi - 0.1, 10, {}, {}};
  const GapEnd b{kT0 + kNsPerSecond, -10, 0, -std::numbers::pi + 0.1, 20, {}, {}};
  const auto g = reconstruct_gap(a, b, 100 * kNsPerMs);
  ASSERT_FALSE(g.empty());
  const auto& mid = g[4];  // 0.5 s
  EXPECT_NEAR(std::abs(mid.heading_rad), std::numbers::pi, 1e-9);
  EXPECT_NEAR(mid.speed_mps, 15.0, 1e-9);
}

TEST(ReconstructGap, FusesDowntrackWhenBothEndsHaveIt) {
  GapEnd a{kT0, 0, 0, 0, 10, 100.0, 2.0};
  GapEnd b{kT0 + kNsPerSecond, 10, 0, 0, 10, 110.0, 4.0};
  const auto g = reconstruct_gap(a, b, 100 * kNsPerMs);
  ASSERT_TRUE(g[4].s_m && g[4].d_m);
  EXPECT_NEAR(*g[4].s_m, 105.0, 1e-9);
  EXPECT_NEAR(*g[4].d_m, 3.0, 1e-9);
  b.s_m.reset();
  EXPECT_FALSE(reconstruct_gap(a, b, 100 * kNsPerMs)[4].s_m);
}

TEST(GapMeanSpeed, IsTheArcBetweenTheEndsOverTheGap) {
  // Straight: the chord.
  const GapEnd a{kT0, 0, 0, 0, 30, {}, {}};
  const GapEnd b{kT0 + 2 * kNsPerSecond, 40, 0, 0, 18, {}, {}};
  EXPECT_NEAR(gap_mean_speed(a, b), 20.0, 1e-12);
  EXPECT_EQ(gap_mean_speed(b, a), 0.0);
  // A quarter circle of radius 50 m from heading 0 to heading pi/2: arc 25 pi.
  const double r = 50;
  const GapEnd c{kT0, 0, 0, 0, 0, {}, {}};
  const GapEnd d{kT0 + 5 * kNsPerSecond, r, r, std::numbers::pi / 2, 0, {}, {}};
  EXPECT_NEAR(gap_mean_speed(c, d), r * std::numbers::pi / 2 / 5.0, 1e-9);
  // With downtrack at both ends: its change.
  GapEnd e = a, f = b;
  e.s_m = 100.0;
  f.s_m = 142.0;
  EXPECT_NEAR(gap_mean_speed(e, f), 21.0, 1e-12);
}

TEST(ReconstructGap, AtTheGapMeanSpeedThePredictionsMeetTheEnds) {
  // End speeds 30 and 18 m/s although the car covered 40 m in 2 s: at those
  // speeds the predictions miss each other's end by up to 10 m; at the mean
  // speed both run along the chord.
  GapEnd a{kT0, 0, 0, 0, 30, {}, {}};
  GapEnd b{kT0 + 2 * kNsPerSecond, 40, 0, 0, 18, {}, {}};
  double worst_ends = 0;
  for (const auto& s : reconstruct_gap(a, b, 100 * kNsPerMs)) {
    worst_ends = std::max(worst_ends, std::abs(s.x_m - 20.0 * to_seconds(s.time_ns - kT0)));
  }
  EXPECT_GT(worst_ends, 1.0);
  a.speed_mps = b.speed_mps = gap_mean_speed(a, b);
  for (const auto& s : reconstruct_gap(a, b, 100 * kNsPerMs)) {
    EXPECT_NEAR(s.x_m, 20.0 * to_seconds(s.time_ns - kT0), 1e-9);
  }
}

}  // namespace
}  // namespace cooptraj::postprocess
