// Fuzzy ID-switch score, gates and the one-to-one assignment.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "cooptraj/postprocess/linking.hpp"

namespace cooptraj::postprocess {
namespace {

constexpr TimestampNs kT0 = 1'700'000'000LL * kNsPerSecond;

PieceEnd end_at(std::uint64_t id, double t_s, double x, double y, double v, double length = 4.5,
                double width = 1.8) {
  PieceEnd e;
  e.id = id;
  e.time_ns = kT0 + from_seconds(t_s);
  e.x_m = x;
  e.y_m = y;
  e.heading_rad = 0;
  e.speed_mps = v;
  e.length_m = length;
  e.width_m = width;
  return e;
}

TEST(Membership, IsOneBelowThresholdAndFallsAboveIt) {
  EXPECT_DOUBLE_EQ(membership(0.0, 0.5, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(membership(0.49, 0.5, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(membership(0.5, 0.5, 0.2), 1.0);  // continuous at the threshold
  EXPECT_LT(membership(0.6, 0.5, 0.2), 1.0);
  EXPECT_LT(membership(0.9, 0.5, 0.2), membership(0.6, 0.5, 0.2));
  EXPECT_DOUBLE_EQ(membership(-0.9, 0.5, 0.2), membership(0.9, 0.5, 0.2));
  EXPECT_NEAR(membership(0.7, 0.5, 0.2), std::exp(-0.5), 1e-12);
  EXPECT_GT(membership(100.0, 0.5, 0.2), -1e-300);
}

TEST(LinkScore, IdenticalContinuationScoresOne) {
  const LinkConfig cfg;
  const auto a = end_at(1, 10.0, 0, 0, 25);
  const auto b = end_at(2, 11.5, 25 * 1.5, 0, 25);
  const auto s = score_link(a, b, cfg);
  EXPECT_EQ(s.gate, LinkGate::kPassed);
  EXPECT_DOUBLE_EQ(s.alpha_downtrack, 0.0);
  EXPECT_DOUBLE_EQ(s.alpha_speed, 0.0);
  EXPECT_DOUBLE_EQ(s.alpha_box, 0.0);
  EXPECT_DOUBLE_EQ(s.theta, 1.0);
  EXPECT_NEAR(s.implied_speed_mps, 25.0, 1e-9);
}

TEST(LinkScore, EachDifferenceLowersTheScore) {
  LinkConfig cfg;
  cfg.score_threshold = 0.0;       // look at the scores only
  cfg.reanchor_min_speed_mps = 0;  // the paper's downtrack channel
  const auto a = end_at(1, 10.0, 0, 0, 25);
  const double base = score_link(a, end_at(2, 12.0, 50, 0, 25), cfg).theta;
  ASSERT_DOUBLE_EQ(base, 1.0);
  // Downtrack: 5 m further than predicted (alpha = 5 / (25 * 2 * 0.1) = 1 -> past the threshold).
  const auto down = score_link(a, end_at(2, 12.0, 56, 0, 25), cfg);
  EXPECT_LT(down.theta_downtrack, 1.0);
  EXPECT_LT(down.theta, base);
  // Speed: 20 % slower.
  const auto speed = score_link(a, end_at(2, 12.0, 45, 0, 20), cfg);
  EXPECT_LT(speed.theta_speed, 1.0);
  EXPECT_LT(speed.theta, base);
  // Box: a truck after a car.
  const auto box = score_link(a, end_at(2, 12.0, 50, 0, 25, 12.0, 2.5), cfg);
  EXPECT_LT(box.theta_box, 1.0);
  EXPECT_LT(box.theta, base);
  // Larger differences, lower scores.
  EXPECT_LT(score_link(a, end_at(2, 12.0, 50, 0, 25, 16.0, 2.5), cfg).theta, box.theta);
  EXPECT_LT(score_link(a, end_at(2, 12.0, 58, 0, 25), cfg).theta, down.theta);
}

TEST(LinkScore, ThresholdDecidesSameObject) {
  LinkConfig cfg;
  const auto a = end_at(1, 10.0, 0, 0, 25);
  cfg.score_threshold = 0.99;
  EXPECT_EQ(score_link(a, end_at(2, 12.0, 50, 0, 25, 12.0, 2.5), cfg).gate, LinkGate::kBelowThreshold);
  cfg.score_threshold = 0.5;
  EXPECT_EQ(score_link(a, end_at(2, 12.0, 50, 0, 25, 12.0, 2.5), cfg).gate, LinkGate::kPassed);
}

TEST(LinkGates, ImpliedSpeedRejectsAnImpossibleLink) {
  const LinkConfig cfg;
  const auto a = end_at(1, 10.0, 0, 0, 30);
  const auto b = end_at(2, 11.0, 300, 0, 30);  // 300 m in 1 s
  EXPECT_EQ(score_link(a, b, cfg).gate, LinkGate::kImpliedSpeed);
  const auto back = end_at(3, 11.0, -30, 0, 30);  // moved backwards
  EXPECT_EQ(score_link(a, back, cfg).gate, LinkGate::kImpliedSpeed);
  const std::vector<PieceEnd> ends{a}, starts{b};
  EXPECT_TRUE(decide_links(ends, starts, cfg).empty());
}

// Over a short gap the ends' position error (partial views) dominates the
// displacement: 1.2 m off after 0.2 s is 6 m/s as a speed, but no evidence.
TEST(LinkGates, ShortGapsAllowTheEndsPositionError) {
  LinkConfig cfg;
  cfg.reanchor_min_speed_mps = 0;  // the ends' tolerance alone
  const auto a = end_at(1, 10.0, 0, 0, 25);
  EXPECT_EQ(score_link(a, end_at(2, 10.2, 5.0 + 1.2, 0, 25), cfg).gate, LinkGate::kPassed);
  EXPECT_EQ(score_link(a, end_at(2, 10.2, 5.0 + 3.0, 0, 25), cfg).gate, LinkGate::kImpliedSpeed);
  LinkConfig no_tolerance = cfg;
  no_tolerance.displacement_tolerance_m = 0;
  EXPECT_EQ(score_link(a, end_at(2, 10.2, 5.0 + 1.2, 0, 25), no_tolerance).gate, LinkGate::kImpliedSpeed);
}

TEST(LinkScore, AShortPiecesPoorSpeedCountsByItsError) {
  // The old piece drove 17.6 m/s (a second of rows, good speed); the new one,
  // 0.5 s later and 9 m on, has four rows whose displacement says 7.8 m/s.
  // (Its downtrack residual is less than a box length: tested with the
  // paper's downtrack channel, reanchor off.)
  LinkConfig cfg;
  cfg.reanchor_min_speed_mps = 0;
  PieceEnd old_end = end_at(1, 0.0, 0, 0, 17.6);
  PieceEnd new_start = end_at(2, 0.5, 9.0, 0, 7.8);
  // Errors unknown: the speeds' difference (and the plain mean's miss of the
  // displacement) reject it.
  EXPECT_NE(score_link(old_end, new_start, cfg).gate, LinkGate::kPassed);
  // With their errors (sqrt(2) 0.3 m over 0.9 s and over 0.3 s) the gap's
  // speed leans on the old piece's and the link holds.
  old_end.speed_sigma_mps = std::sqrt(2.0) * 0.3 / 0.9;
  new_start.speed_sigma_mps = std::sqrt(2.0) * 0.3 / 0.3;
  const LinkScore linked = score_link(old_end, new_start, cfg);
  EXPECT_EQ(linked.gate, LinkGate::kPassed);
  EXPECT_GT(linked.theta_downtrack, 0.9);
  // A good speed that disagrees still counts against the link.
  new_start.speed_sigma_mps = old_end.speed_sigma_mps;
  EXPECT_NE(score_link(old_end, new_start, cfg).gate, LinkGate::kPassed);
}

TEST(LinkScore, ALostTracksEndMayBeABoxLengthBehind) {
  // The new track starts 0.1 s before the old one's last row, a car length
  // ahead of it: at 22 m/s no other car follows that close.
  const PieceEnd old_end = end_at(1, 0.0, 0, 0, 22.0);
  const PieceEnd new_start = end_at(2, -0.1, 4.7 - 22.0 * 0.1, 0, 22.0);
  EXPECT_EQ(score_link(old_end, new_start, LinkConfig{}).gate, LinkGate::kPassed);
  LinkConfig off;
  off.reanchor_min_speed_mps = 0;
  EXPECT_NE(score_link(old_end, new_start, off).gate, LinkGate::kPassed);
  // In a slow queue the box ahead may be the next car: no allowance.
  const PieceEnd slow_end = end_at(1, 0.0, 0, 0, 4.0);
  const PieceEnd slow_start = end_at(2, -0.1, 4.7 - 4.0 * 0.1, 0, 4.0);
  EXPECT_NE(score_link(slow_end, slow_start, LinkConfig{}).gate, LinkGate::kPassed);
  // Beyond a box length it is another vehicle.
  const PieceEnd far_start = end_at(2, -0.1, 7.5 - 22.0 * 0.1, 0, 22.0);
  EXPECT_NE(score_link(old_end, far_start, LinkConfig{}).gate, LinkGate::kPassed);
}

TEST(LinkGates, LaneAndCrosstrackMustBeConsistent) {
  const LinkConfig cfg;
  auto a = end_at(1, 10.0, 0, 0, 25);
  auto b = end_at(2, 11.0, 25, 0, 25);
  a.lane_id = 1;
  b.lane_id = 3;
  EXPECT_EQ(score_link(a, b, cfg).gate, LinkGate::kLane);
  b.lane_id = 2;
  EXPECT_EQ(score_link(a, b, cfg).gate, LinkGate::kPassed);
  const auto lateral = end_at(3, 11.0, 25, -6.0, 25);  // 6 m to the right in 1 s
  EXPECT_EQ(score_link(end_at(1, 10.0, 0, 0, 25), lateral, cfg).gate, LinkGate::kLane);
}

TEST(LinkGates, OrderAndHorizon) {
  const LinkConfig cfg;
  const auto a = end_at(1, 10.0, 0, 0, 25);
  // The new piece may begin up to max_overlap_s before the old one ends (it
  // was coasting), no earlier.
  EXPECT_EQ(score_link(a, end_at(2, 10.0, 0, 0, 25), cfg).gate, LinkGate::kPassed);
  EXPECT_EQ(score_link(a, end_at(2, 9.8, -5.0, 0, 25), cfg).gate, LinkGate::kPassed);
  EXPECT_EQ(score_link(a, end_at(2, 10.0 - cfg.max_overlap_s - 0.1, 0, 0, 25), cfg).gate, LinkGate::kNotAfter);
  LinkConfig strict = cfg;
  strict.max_overlap_s = 0;
  EXPECT_EQ(score_link(a, end_at(2, 10.0, 0, 0, 25), strict).gate, LinkGate::kNotAfter);
  EXPECT_EQ(score_link(a, end_at(2, 10.0 + cfg.horizon_s + 0.1, 25 * (cfg.horizon_s + 0.1), 0, 25), cfg).gate,
            LinkGate::kBeyondHorizon);
}

TEST(DecideLinks, OneToOneAssignmentBeatsGreedy) {
  // A1 fits B1 perfectly and B2 nearly as well; A2 fits only B1 (B2 is too far
  // to its right). Greedy takes A1-B1 and strands A2; the assignment links both.
  const double dt = 0.5;
  const auto a1 = end_at(1, 10.0, 0, 0.0, 25);
  const auto a2 = end_at(2, 10.0, 0, -1.2, 25, 6.0, 1.8);
  const auto b1 = end_at(11, 10.0 + dt, 25 * dt, -0.6, 25);
  const auto b2 = end_at(12, 10.0 + dt, 25 * dt, 0.6, 25, 5.5, 1.8);
  const std::vector<PieceEnd> ends{a1, a2}, starts{b1, b2};
  LinkConfig cfg;
  // Scores, for the greedy contrast.
  const auto s11 = score_link(a1, b1, cfg), s12 = score_link(a1, b2, cfg);
  const auto s21 = score_link(a2, b1, cfg), s22 = score_link(a2, b2, cfg);
  ASSERT_EQ(s11.gate, LinkGate::kPassed);
  ASSERT_EQ(s12.gate, LinkGate::kPassed);
  ASSERT_EQ(s21.gate, LinkGate::kPassed);
  ASSERT_NE(s22.gate, LinkGate::kPassed);
  ASSERT_GT(s11.theta, s12.theta);
  // Greedy: best pair first.
  const std::size_t greedy_links = 1;  // A1-B1, then A2 has only B1 left, which is taken
  const auto links = decide_links(ends, starts, cfg);
  ASSERT_EQ(links.size(), 2U);
  EXPECT_GT(links.size(), greedy_links);
  EXPECT_EQ(links[0].old_index, 0U);
  EXPECT_EQ(links[0].new_index, 1U);
  EXPECT_EQ(links[1].old_index, 1U);
  EXPECT_EQ(links[1].new_index, 0U);
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto [rows, cols] : std::vector<std::pair<std::size_t, std::size_t>>{{4, 4}, {3, 5}, {5, 3}, {1, 4}, {6, 6}}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> c(rows * cols);
      for (double& v : c) v = u(rng);
      const auto a = min_cost_assignment(c, rows, cols);
      double got = 0;
      std::size_t assigned = 0;
      for (std::size_t i = 0; i < rows; ++i) {
        if (a[i] >= 0) {
          got += c[i * cols + static_cast<std::size_t>(a[i])];
          ++assigned;
        }
      }
      EXPECT_EQ(assigned, std::min(rows, cols));
      // Brute force over permutations of the larger side.
      const std::size_t n = std::max(rows, cols);
      std::vector<std::size_t> perm(n);
      std::iota(perm.begin(), perm.end(), 0);
      double best = 1e300;
      do {
        double s = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const std::size_t r = rows <= cols ? i : perm[i];
          const std::size_t col = rows <= cols ? perm[i] : i;
          if (r < rows && col < cols) s += c[r * cols + col];
        }
        best = std::min(best, s);
      } while (std::next_permutation(perm.begin(), perm.end()));
      EXPECT_NEAR(got, best, 1e-9);
    }
  }
}

TEST(LinkGates, FrenetOnlyOnOneReferenceLine) {
  // The old end's downtrack is on a ramp's reference line (s restarts there):
  // its s says 300 m back, the map says 25 m ahead. The map frame decides.
  const LinkConfig cfg;
  auto a = end_at(1, 10.0, 0, 0, 25);
  auto b = end_at(2, 11.0, 25, 0, 25);
  a.s_m = 100.0;
  a.d_m = -2.0;
  b.s_m = 400.0;
  b.d_m = 0.0;
  const LinkScore s = score_link(a, b, cfg);
  EXPECT_EQ(s.gate, LinkGate::kPassed);
  EXPECT_NEAR(s.implied_speed_mps, 25.0, 1e-9);
  // On one reference line the Frenet offsets are used (crosstrack 5 m in 1 s: a jump).
  b.s_m = 125.0;
  b.d_m = 3.0;
  EXPECT_EQ(score_link(a, b, cfg).gate, LinkGate::kLane);
}

TEST(DecideLinks, OfTwoAlikeCandidatesTheOneInTheLaneWins) {
  // Two cars side by side in lanes 1 and 2 end together; one piece starts in
  // lane 2. Theta cannot tell them apart (same speed, size, downtrack).
  auto a1 = end_at(1, 10.0, 0, 0.0, 25);
  auto a2 = end_at(2, 10.0, 0, -0.8, 25);
  auto b = end_at(11, 11.0, 25, -0.4, 25);
  a1.lane_id = 1;
  a2.lane_id = 2;
  b.lane_id = 2;
  const LinkConfig cfg;
  ASSERT_EQ(score_link(a1, b, cfg).gate, LinkGate::kPassed);
  ASSERT_NEAR(score_link(a1, b, cfg).theta, score_link(a2, b, cfg).theta, 1e-9);
  const std::vector<PieceEnd> ends{a1, a2}, starts{b};
  const auto links = decide_links(ends, starts, cfg);
  ASSERT_EQ(links.size(), 1U);
  EXPECT_EQ(links[0].old_index, 1U);
  EXPECT_EQ(links[0].score.lane_change, 0);
  // Swap the lanes: the other one wins.
  std::vector<PieceEnd> swapped{a1, a2};
  swapped[0].lane_id = 2;
  swapped[1].lane_id = 1;
  EXPECT_EQ(decide_links(swapped, starts, cfg).at(0).old_index, 0U);
}

PieceEnd reentry_end(std::uint64_t id, double t_s, double s, double v, double length = 4.5, int lane = 2) {
  PieceEnd e = end_at(id, t_s, s, 0, v, length);
  e.s_m = s;
  e.d_m = 0.0;
  e.lane_id = lane;
  e.piece_length_m = length;
  return e;
}

TEST(ReentryScore, AConsistentReturnCostsLittleAndEachGateHolds) {
  const ReentryConfig cfg;
  const auto a = reentry_end(1, 10.0, 0, 25);
  // Back after 12 s, accelerated evenly from 25 to 27 m/s: 312 m further.
  const ReentryScore ok = score_reentry(a, reentry_end(2, 22.0, 312, 27), cfg);
  ASSERT_EQ(ok.gate, ReentryGate::kPassed);
  EXPECT_NEAR(ok.gap_s, 12.0, 1e-9);
  EXPECT_NEAR(ok.accel_mps2, 2.0 / 12.0, 1e-9);
  EXPECT_NEAR(ok.displacement_residual_m, 0.0, 1e-9);
  EXPECT_NEAR(ok.cost, (ok.accel_mps2 / cfg.accel_sigma_mps2) * (ok.accel_mps2 / cfg.accel_sigma_mps2), 1e-9);
  EXPECT_LT(ok.cost, cfg.max_cost);
  // Each difference costs: 10 m further, one lane over, 1 m longer.
  EXPECT_GT(score_reentry(a, reentry_end(2, 22.0, 322, 27), cfg).cost, ok.cost);
  EXPECT_NEAR(score_reentry(a, reentry_end(2, 22.0, 312, 27, 4.5, 3), cfg).cost, ok.cost + cfg.lane_change_cost, 1e-9);
  EXPECT_NEAR(score_reentry(a, reentry_end(2, 22.0, 312, 27, 5.5), cfg).cost, ok.cost + 1.0, 1e-9);
  // Gates.
  EXPECT_EQ(score_reentry(a, reentry_end(2, 9.0, -25, 25), cfg).gate, ReentryGate::kNotAfter);
  EXPECT_EQ(score_reentry(a, reentry_end(2, 10.0 + cfg.horizon_s + 1, 25 * (cfg.horizon_s + 1), 25), cfg).gate,
            ReentryGate::kBeyondHorizon);
  EXPECT_EQ(score_reentry(a, reentry_end(2, 22.0, 300, 25, 4.5, 4), cfg).gate, ReentryGate::kLane);
  EXPECT_EQ(score_reentry(a, reentry_end(2, 15.0, 175, 40), cfg).gate, ReentryGate::kAcceleration);
  EXPECT_EQ(score_reentry(a, reentry_end(2, 22.0, 400, 25), cfg).gate, ReentryGate::kDisplacement);
}

// On a road network the two ends may lie on reference lines that do not join:
// the downtrack then runs along the old end's heading, and an end 600 m aside
// would look like 36 m ahead. The straight line between them gates first.
TEST(ReentryScore, EndsFartherApartThanTheTravelAreTwoVehicles) {
  const ReentryConfig cfg;
  PieceEnd a = reentry_end(1, 10.0, 0, 8);
  a.s_m = 33.0;  // its own lanelet's station
  PieceEnd far = reentry_end(2, 13.2, 0, 7);
  far.s_m = 3.0;  // another lanelet's station: no common reference line
  far.x_m = 25.0;
  far.y_m = -590.0;
  EXPECT_EQ(score_reentry(a, far, cfg).gate, ReentryGate::kDisplacement);
  // The same return where the travel puts it (24 m ahead) passes.
  PieceEnd near = far;
  near.x_m = 24.0;
  near.y_m = 0.5;
  EXPECT_EQ(score_reentry(a, near, cfg).gate, ReentryGate::kPassed);
}

TEST(DecideReentry, LinksOnlyMutualUnambiguousPairs) {
  const ReentryConfig cfg;
  const auto a = reentry_end(1, 10.0, 0, 25);
  const auto good = reentry_end(11, 20.0, 250, 25);
  const auto also_good = reentry_end(12, 20.2, 255, 25);  // as likely: ambiguous
  const auto worse = reentry_end(13, 20.0, 270, 25);      // 20 m off: clearly worse
  const std::vector<PieceEnd> ends{a};
  const std::vector<bool> one{true}, two{true, true};
  {
    const std::vector<PieceEnd> starts{good, worse};
    const auto links = decide_reentry_links(ends, starts, one, two, cfg);
    ASSERT_EQ(links.size(), 1U);
    EXPECT_EQ(links[0].new_index, 0U);
    EXPECT_GE(links[0].margin, cfg.min_margin);
  }
  {
    const std::vector<PieceEnd> starts{good, also_good};
    EXPECT_TRUE(decide_reentry_links(ends, starts, one, two, cfg).empty()) << "two alike candidates: no link";
  }
  {
    // A start taken by the first stage is no candidate.
    const std::vector<PieceEnd> starts{good, also_good};
    const auto links = decide_reentry_links(ends, starts, one, {true, false}, cfg);
    ASSERT_EQ(links.size(), 1U);
    EXPECT_EQ(links[0].new_index, 0U);
    EXPECT_TRUE(std::isinf(links[0].margin));
  }
  {
    // Two ends want one start: it is the cheaper one's, if the other is clearly worse.
    const auto b = reentry_end(2, 10.0, -20, 25);
    const std::vector<PieceEnd> two_ends{a, b}, starts{good};
    const auto links = decide_reentry_links(two_ends, starts, two, one, cfg);
    ASSERT_EQ(links.size(), 1U);
    EXPECT_EQ(links[0].old_index, 0U);
  }
  ReentryConfig off = cfg;
  off.enabled = false;
  const std::vector<PieceEnd> starts{good};
  EXPECT_TRUE(decide_reentry_links(ends, starts, one, one, off).empty());
}

}  // namespace
}  // namespace cooptraj::postprocess
