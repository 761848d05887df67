// Physical plausibility figures (postprocess/plausibility.hpp) on hand-made tracks.

#include "cooptraj/postprocess/plausibility.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace cooptraj::postprocess {
namespace {

using output::OutputRow;

/// A track along +x at 10 Hz: position integrated from `speeds` [m/s].
std::vector<OutputRow> track(std::uint64_t id, const std::vector<double>& speeds, double y_m = 0.0) {
  std::vector<OutputRow> rows;
  double x = 0;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    OutputRow r;
    r.id = id;
    r.time_ns = static_cast<TimestampNs>(k) * 100 * kNsPerMs;
    r.pos_x_sv_m = x;
    r.pos_y_sv_m = y_m;
    r.dim_x_sv = 4.5;
    r.dim_y_sv = 1.8;
    r.dim_z_sv = 1.5;
    r.speed_sv = speeds[k];
    rows.push_back(r);
    if (k + 1 < speeds.size()) x += 0.05 * (speeds[k] + speeds[k + 1]);
  }
  return rows;
}

TEST(Plausibility, SteadyDrivingIsPlausible) {
  const auto rows = track(1, std::vector<double>(50, 20.0));
  const Plausibility p = measure_plausibility(rows);
  EXPECT_EQ(p.accel_samples, 48U);
  EXPECT_EQ(p.jerk_samples, 47U);
  EXPECT_EQ(p.accel_out_of_range, 0U);
  EXPECT_EQ(p.jerk_beyond, 0U);
  EXPECT_EQ(p.jerk_sign_inversions, 0U);
  EXPECT_NEAR(p.speed_consistency_rms_mps, 0.0, 1e-9);
  EXPECT_NEAR(p.duration_s, 4.9, 1e-9);
}

TEST(Plausibility, ASpeedStepIsHardAccelerationAndJerk) {
  std::vector<double> speeds(30, 20.0);
  for (std::size_t k = 15; k < speeds.size(); ++k) speeds[k] = 21.5;  // +1.5 m/s in one step: 7.5 m/s^2
  const Plausibility p = measure_plausibility(track(1, speeds));
  EXPECT_EQ(p.accel_out_of_range, 2U);    // the two central differences spanning the step
  EXPECT_GE(p.jerk_beyond, 2U);           // onto and off the step
  EXPECT_EQ(p.jerk_sign_inversions, 1U);  // up, then down
  EXPECT_GT(p.jerk_beyond_share(), 0.0);
}

TEST(Plausibility, SpeedThatDisagreesWithThePositionsIsMeasured) {
  auto rows = track(1, std::vector<double>(20, 20.0));
  for (auto& r : rows) r.speed_sv = 22.0;  // positions move at 20 m/s
  EXPECT_NEAR(measure_plausibility(rows).speed_consistency_rms_mps, 2.0, 1e-9);
}

TEST(Plausibility, OverlappingVehiclesAtOneInstantAreCountedAndNeighboursAreNot) {
  auto rows = track(1, std::vector<double>(5, 10.0));
  const auto beside = track(2, std::vector<double>(5, 10.0), 3.7);  // the next lane: no overlap
  const auto inside = track(3, std::vector<double>(5, 10.0), 0.4);  // 0.4 m off the first: overlaps
  rows.insert(rows.end(), beside.begin(), beside.end());
  rows.insert(rows.end(), inside.begin(), inside.end());
  const Plausibility p = measure_plausibility(rows);
  EXPECT_EQ(p.instants, 5U);
  EXPECT_EQ(p.overlapping_pairs, 5U);
  EXPECT_EQ(p.rows_in_overlaps, 10U);
}

TEST(Plausibility, AGapSplitsATrackSoNoDerivativeSpansIt) {
  auto rows = track(1, std::vector<double>(10, 20.0));
  auto later = track(1, std::vector<double>(10, 5.0));
  for (auto& r : later) r.time_ns += 5 * kNsPerSecond;  // back 5 s later at another speed
  rows.insert(rows.end(), later.begin(), later.end());
  const Plausibility p = measure_plausibility(rows);
  EXPECT_EQ(p.accel_samples, 16U);
  EXPECT_EQ(p.accel_out_of_range, 0U);
}

}  // namespace
}  // namespace cooptraj::postprocess
