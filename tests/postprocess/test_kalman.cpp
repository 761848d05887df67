// Kalman filtering, chi-square outlier test, RTS smoothing, noise estimation.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/postprocess/kalman.hpp"

namespace cooptraj::postprocess {
namespace {

constexpr TimestampNs kT0 = 1'700'000'000LL * kNsPerSecond;

/// A clean constant turn rate trajectory (exact CTRA with a = 0).
std::vector<MapMeasurement> constant_turn(std::size_t n, double v, double omega) {
  std::vector<MapMeasurement> out;
  double x = 10, y = -5, h = 0.3;
  const double dt = 0.1;
  for (std::size_t k = 0; k < n; ++k) {
    out.push_back({kT0 + static_cast<TimestampNs>(k) * 100 * kNsPerMs, x, y, wrap_angle(h), v});
    const double h1 = h + omega * dt;
    x += v / omega * (std::sin(h1) - std::sin(h));
    y += v / omega * (-std::cos(h1) + std::cos(h));
    h = h1;
  }
  return out;
}

std::vector<MapMeasurement> add_noise(std::vector<MapMeasurement> m, double pos, double head, double speed,
                                      std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (auto& s : m) {
    s.x_m += pos * g(rng);
    s.y_m += pos * g(rng);
    s.heading_rad = wrap_angle(s.heading_rad + head * g(rng));
    s.speed_mps += speed * g(rng);
  }
  return m;
}

double position_rmse(const std::vector<MapState>& est, const std::vector<MapMeasurement>& truth) {
  double sum = 0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    sum += std::pow(est[k].x_m - truth[k].x_m, 2) + std::pow(est[k].y_m - truth[k].y_m, 2);
  }
  return std::sqrt(sum / static_cast<double>(est.size()));
}

TEST(ChiSquare, ThresholdMatchesKnownQuantiles) {
  EXPECT_NEAR(chi_square_threshold(2, 0.01), 9.2103, 1e-4);
  EXPECT_NEAR(chi_square_threshold(4, 0.01), 13.2767, 1e-4);
  EXPECT_NEAR(chi_square_threshold(1, 0.05), 3.8415, 1e-4);
  EXPECT_NEAR(chi_square_threshold(4, 0.001), 18.4668, 1e-4);
  EXPECT_NEAR(chi_square_threshold(2, 0.001), 13.8155, 1e-4);
}

TEST(ChiSquare, RejectsInvalidArguments) {
  EXPECT_THROW((void)chi_square_threshold(0, 0.01), ConfigError);
  EXPECT_THROW((void)chi_square_threshold(2, 0.0), ConfigError);
  EXPECT_THROW((void)chi_square_threshold(2, 1.0), ConfigError);
}

TEST(KalmanMap, CleanConstantTurnHasNoFalseOutliers) {
  const auto truth = constant_turn(400, 22.0, 0.08);
  FilterConfig cfg;
  const MapNoise floor{cfg.position_sigma_m, cfg.heading_sigma_deg * std::numbers::pi / 180, cfg.speed_sigma_mps};
  const auto r = smooth_map_track(truth, floor, cfg);
  ASSERT_EQ(r.states.size(), truth.size());
  EXPECT_EQ(std::count(r.outlier.begin(), r.outlier.end(), true), 0);
  EXPECT_EQ(r.restarts, 0U);
  EXPECT_LT(position_rmse(r.states, truth), 0.02);
  EXPECT_NEAR(r.states.back().yaw_rate_radps, 0.08, 0.005);
}

TEST(KalmanMap, NoisyConstantTurnKeepsFalseAlarmsNearTheRate) {
  const auto truth = constant_turn(2000, 25.0, 0.03);
  const auto noisy = add_noise(truth, 0.3, 0.035, 0.3, 11);
  FilterConfig cfg;
  cfg.false_alarm_rate = 0.01;
  const auto r = smooth_map_track(noisy, MapNoise{0.3, 0.035, 0.3}, cfg);
  const auto flagged = std::count(r.outlier.begin(), r.outlier.end(), true);
  EXPECT_LE(flagged, 50) << "expected ~1 % of 2000";
  const double nis = r.nis_sum / static_cast<double>(r.nis_count);
  EXPECT_NEAR(nis, 4.0, 0.8) << "normalised innovation should be chi-square(4)";
}

TEST(KalmanMap, InjectedSpikesAreDetectedAndReplaced) {
  const auto truth = constant_turn(600, 28.0, 0.02);
  auto noisy = add_noise(truth, 0.3, 0.035, 0.3, 3);
  std::vector<std::size_t> spikes;
  for (std::size_t k = 20; k < noisy.size(); k += 37) {
    const double ang = 0.7 * static_cast<double>(k);
    const double mag = 2.0 + 3.0 * static_cast<double>(k % 5) / 4.0;
    noisy[k].x_m += mag * std::cos(ang);
    noisy[k].y_m += mag * std::sin(ang);
    spikes.push_back(k);
  }
  const auto r = smooth_map_track(noisy, MapNoise{0.3, 0.035, 0.3}, FilterConfig{});
  for (std::size_t k : spikes) {
    EXPECT_TRUE(r.outlier[k]) << "spike at " << k;
    EXPECT_LT(std::hypot(r.states[k].x_m - truth[k].x_m, r.states[k].y_m - truth[k].y_m), 0.5) << k;
  }
  std::size_t false_alarms = 0;
  for (std::size_t k = 0; k < r.outlier.size(); ++k) {
    if (r.outlier[k] && std::find(spikes.begin(), spikes.end(), k) == spikes.end()) ++false_alarms;
  }
  EXPECT_LE(false_alarms, 3U);
}

TEST(KalmanMap, OutlierAtTheFirstSampleIsCaughtByTheRobustStart) {
  const auto truth = constant_turn(100, 25.0, 0.02);
  auto noisy = add_noise(truth, 0.3, 0.035, 0.3, 5);
  noisy[0].x_m += 4.0;
  const auto r = smooth_map_track(noisy, MapNoise{0.3, 0.035, 0.3}, FilterConfig{});
  EXPECT_TRUE(r.outlier[0]);
  EXPECT_FALSE(r.outlier[1]);
  EXPECT_LT(std::abs(r.states[0].x_m - truth[0].x_m), 0.6);
}

TEST(KalmanMap, RtsSmoothingLowersTheError) {
  const auto truth = constant_turn(600, 25.0, 0.04);
  const auto noisy = add_noise(truth, 0.3, 0.035, 0.3, 8);
  FilterConfig forward_only;
  forward_only.smooth = false;
  const auto filtered = smooth_map_track(noisy, MapNoise{0.3, 0.035, 0.3}, forward_only);
  const auto smoothed = smooth_map_track(noisy, MapNoise{0.3, 0.035, 0.3}, FilterConfig{});
  const double e_filtered = position_rmse(filtered.states, truth);
  const double e_smoothed = position_rmse(smoothed.states, truth);
  EXPECT_LT(e_filtered, 0.3 * std::sqrt(2.0));
  EXPECT_LT(e_smoothed, 0.75 * e_filtered);
}

TEST(KalmanMap, RestartsWhenTheObjectJumps) {
  auto m = constant_turn(200, 20.0, 0.01);
  for (std::size_t k = 100; k < m.size(); ++k) m[k].y_m += 15.0;  // a new object under the same id
  const auto r = smooth_map_track(m, MapNoise{0.1, 0.02, 0.1}, FilterConfig{});
  EXPECT_GE(r.restarts, 1U);
  EXPECT_LT(std::abs(r.states.back().y_m - m.back().y_m), 0.2);
  EXPECT_LT(std::abs(r.states[50].y_m - m[50].y_m), 0.2);
}

TEST(KalmanMap, HeadingStaysContinuousAcrossPlusMinusPi) {
  // Driving west: measured headings flip between +pi and -pi.
  std::vector<MapMeasurement> m;
  for (int k = 0; k < 100; ++k) {
    const double h = std::numbers::pi + (k % 2 == 0 ? -0.01 : 0.01);
    m.push_back({kT0 + k * 100 * kNsPerMs, -2.0 * k, 0.0, wrap_angle(h), 20.0});
  }
  const auto r = smooth_map_track(m, MapNoise{0.05, 0.02, 0.05}, FilterConfig{});
  EXPECT_EQ(std::count(r.outlier.begin(), r.outlier.end(), true), 0);
  for (std::size_t k = 1; k < r.states.size(); ++k) {
    EXPECT_LT(std::abs(r.states[k].heading_rad - r.states[k - 1].heading_rad), 0.05);
  }
}

TEST(Angles, UnwrapMakesSequencesContinuous) {
  const std::vector<double> a{3.0, -3.1, 3.1, -3.0, -2.0};
  const auto u = unwrap_angles(a);
  for (std::size_t k = 1; k < u.size(); ++k) EXPECT_LE(std::abs(u[k] - u[k - 1]), std::numbers::pi);
  EXPECT_NEAR(u[1], -3.1 + 2 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
}

TEST(NoiseEstimate, RecoversSigmaDespiteOutliersAndCurvature) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 0.3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TimestampNs> t;
  std::vector<double> z;
  for (int k = 0; k < 3000; ++k) {
    const double ts = 0.1 * k;
    double v = 25.0 * ts + 0.5 * 1.5 * ts * ts + g(rng);
    if (u(rng) < 0.03) v += 4.0;
    t.push_back(kT0 + k * 100 * kNsPerMs);
    z.push_back(v);
  }
  std::vector<double> d;
  append_second_differences(t, z, d);
  const auto sigma = robust_sigma_from_second_differences(d);
  ASSERT_TRUE(sigma);
  EXPECT_NEAR(*sigma, 0.3, 0.045);
  EXPECT_FALSE(robust_sigma_from_second_differences({1.0, 2.0}));
}

TEST(NoiseEstimate, SkipsUnequallySpacedTriples) {
  const std::vector<TimestampNs> t{0, 100, 300, 400, 500};
  const std::vector<double> z{0, 1, 2, 3, 4};
  std::vector<double> d;
  append_second_differences(t, z, d);
  EXPECT_EQ(d.size(), 1U);  // only (300, 400, 500)
}

TEST(NoiseEstimate, MotionResidualsSeeASlowlyDriftingSpeedAndHeading) {
  // Smooth positions at 25 m/s along x; the speed column reads 0.5 m/s high
  // or low and the heading 1 deg left or right, each for 3 s at a time:
  // invisible to second differences, not to the positions' motion.
  std::vector<TimestampNs> t;
  std::vector<double> x, y, h, v;
  for (int k = 0; k < 600; ++k) {
    const double sign = (k / 30) % 2 == 0 ? 1.0 : -1.0;
    t.push_back(kT0 + k * 100 * kNsPerMs);
    x.push_back(2.5 * k);
    y.push_back(0.0);
    h.push_back(sign * std::numbers::pi / 180.0);
    v.push_back(25.0 + 0.5 * sign);
  }
  std::vector<double> d;
  append_second_differences(t, v, d);
  EXPECT_LT(*robust_sigma_from_second_differences(d), 0.05);
  MotionResiduals m;
  append_motion_residuals(t, x, y, h, v, 5, 0.6, 5.0, m);
  ASSERT_EQ(m.speed_mps.size(), 590U);
  ASSERT_EQ(m.heading_rad.size(), 590U);
  EXPECT_NEAR(m.span_s.front(), 1.0, 1e-9);
  EXPECT_NEAR(m.chord_m.front(), 25.0, 1e-9);
  EXPECT_NEAR(*robust_sigma(m.speed_mps), 0.5, 0.01);
  EXPECT_NEAR(*robust_sigma(m.heading_rad), std::numbers::pi / 180.0, 5e-4);
  // Standing still: no heading residuals (no chord), spans too short: nothing.
  MotionResiduals still;
  append_motion_residuals(t, std::vector<double>(600, 0.0), std::vector<double>(600, 0.0), h, v, 5, 0.6, 5.0, still);
  EXPECT_EQ(still.speed_mps.size(), 590U);
  EXPECT_TRUE(still.heading_rad.empty());
  MotionResiduals short_span;
  append_motion_residuals(t, x, y, h, v, 2, 0.6, 5.0, short_span);
  EXPECT_TRUE(short_span.speed_mps.empty());
  EXPECT_FALSE(robust_sigma({1.0, 2.0}));
}

TEST(NoiseEstimate, The95thPercentileScaleSeesAHeavyTail) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> narrow(0, 0.1), wide(0, 0.6);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> normal, tailed;
  for (int k = 0; k < 20000; ++k) {
    normal.push_back(narrow(rng));
    tailed.push_back(u(rng) < 0.15 ? wide(rng) : narrow(rng));  // 15 % drawn six times wider
  }
  EXPECT_NEAR(*sigma_from_95th_percentile(normal), 0.1, 0.005);
  EXPECT_NEAR(*robust_sigma(normal), 0.1, 0.005);
  // The MAD-based scale stays near the core; the 95th percentile sees the tail.
  EXPECT_LT(*robust_sigma(tailed), 0.13);
  EXPECT_GT(*sigma_from_95th_percentile(tailed), 0.2);
  EXPECT_FALSE(sigma_from_95th_percentile({1.0, 2.0}));
}

TEST(KalmanFrenet, DetectsSpikesInDowntrackAndCrosstrack) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  std::vector<FrenetMeasurement> m;
  for (int k = 0; k < 500; ++k) {
    const double ts = 0.1 * k;
    m.push_back({kT0 + k * 100 * kNsPerMs, 100 + 27 * ts + 0.3 * g(rng), 27 + 0.3 * g(rng), 5.5 + 0.3 * g(rng)});
  }
  m[100].s_m += 3.0;
  m[300].d_m = *m[300].d_m + 2.5;
  const auto r = smooth_frenet_track(m, FrenetNoise{0.3, 0.3, 0.3}, FilterConfig{});
  EXPECT_TRUE(r.outlier[100]);
  EXPECT_TRUE(r.outlier[300]);
  EXPECT_LE(std::count(r.outlier.begin(), r.outlier.end(), true), 5);
  EXPECT_NEAR(r.states[100].s_m, 100 + 27 * 10.0, 0.4);
  ASSERT_TRUE(r.states[300].d_m);
  EXPECT_NEAR(*r.states[300].d_m, 5.5, 0.3);
  EXPECT_NEAR(r.states[250].speed_mps, 27.0, 0.3);
}

}  // namespace
}  // namespace cooptraj::postprocess
