#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "cooptraj/sim/traffic.hpp"

namespace cooptraj::sim {
namespace {

struct TrafficRun {
  ScenarioSpec spec;
  std::unique_ptr<sim::FreewayGeometry> road;
  std::unique_ptr<TrafficModel> traffic;
};

TrafficRun make_run(const std::string& yaml = "") {
  TrafficRun r;
  r.spec = parse_scenario(yaml, "test.yaml");
  r.road = std::make_unique<sim::FreewayGeometry>(r.spec.road.freeway);
  r.traffic = std::make_unique<TrafficModel>(r.spec, *r.road);
  return r;
}

void advance(TrafficRun& r, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / r.spec.step_s));
  for (int i = 0; i < steps; ++i) r.traffic->step(r.spec.step_s);
}

TEST(Traffic, DefaultScenarioHasRealisticTrafficWithoutCollisions) {
  TrafficRun r = make_run();
  const std::size_t initial = r.traffic->vehicles().size();
  EXPECT_GE(initial, 40U + 2U);
  EXPECT_LE(initial, 80U + 2U);
  double min_speed = 1e9, max_speed = 0;
  for (int second = 0; second < 60; ++second) {
    advance(r, 1.0);
    for (const Vehicle& v : r.traffic->vehicles()) {
      if (v.on_ramp_entry) continue;
      min_speed = std::min(min_speed, v.speed_mps);
      max_speed = std::max(max_speed, v.speed_mps);
      ASSERT_TRUE(std::isfinite(v.x_m) && std::isfinite(v.y_m) && std::isfinite(v.yaw_rad));
    }
    const std::size_t n = r.traffic->vehicles().size();
    EXPECT_GE(n, 40U) << "at " << second << " s";
    EXPECT_LE(n, 90U) << "at " << second << " s";
  }
  const TrafficStats& s = r.traffic->stats();
  EXPECT_EQ(s.min_gap_violations, 0U);
  EXPECT_GT(s.lane_changes, 5U);
  EXPECT_GT(s.merges, 2U);
  EXPECT_LE(max_speed, 34.0);
  EXPECT_GT(max_speed, 25.0);
}

TEST(Traffic, Cav2FollowsCav1FortyMetresBehindInItsLane) {
  TrafficRun r = make_run();
  advance(r, 15);
  for (int i = 0; i < 20; ++i) {
    advance(r, 1.0);
    const Vehicle* cav1 = r.traffic->agent("cav1");
    const Vehicle* cav2 = r.traffic->agent("cav2");
    ASSERT_NE(cav1, nullptr);
    ASSERT_NE(cav2, nullptr);
    EXPECT_EQ(cav1->lane, cav2->lane);
    const double distance = std::hypot(cav1->x_m - cav2->x_m, cav1->y_m - cav2->y_m);
    EXPECT_NEAR(distance, 40, 4) << "at " << r.traffic->time_s() << " s";
  }
}

TEST(Traffic, SameSeedSameTrafficDifferentSeedDifferent) {
  TrafficRun a = make_run("seed: 3"), b = make_run("seed: 3"), c = make_run("seed: 4");
  advance(a, 10);
  advance(b, 10);
  advance(c, 10);
  ASSERT_EQ(a.traffic->vehicles().size(), b.traffic->vehicles().size());
  for (std::size_t i = 0; i < a.traffic->vehicles().size(); ++i) {
    EXPECT_EQ(a.traffic->vehicles()[i].x_m, b.traffic->vehicles()[i].x_m);
  }
  bool differs = a.traffic->vehicles().size() != c.traffic->vehicles().size();
  for (std::size_t i = 0; !differs && i < a.traffic->vehicles().size(); ++i) {
    differs = a.traffic->vehicles()[i].x_m != c.traffic->vehicles()[i].x_m;
  }
  EXPECT_TRUE(differs);
}

TEST(Traffic, SlowdownBrakesTheChosenVehicle) {
  TrafficRun r = make_run("traffic: {slowdowns: [{at_s: 2, duration_s: 10, target_speed_mps: 12, lane: 2, ahead_m: 30}]}");
  advance(r, 11);
  double slowest = 1e9;
  for (const Vehicle& v : r.traffic->vehicles()) {
    if (v.agent_id.empty() && !v.on_ramp_entry) slowest = std::min(slowest, v.speed_mps);
  }
  EXPECT_LT(slowest, 14.0);
  EXPECT_EQ(r.traffic->stats().min_gap_violations, 0U);
}

TEST(Traffic, VehiclesStayOnTheRoadAndHeadingFollowsIt) {
  TrafficRun r = make_run();
  advance(r, 30);
  for (const Vehicle& v : r.traffic->vehicles()) {
    if (v.on_ramp_entry) continue;
    const sim::FreewayPose road = r.road->at(v.u_m, v.offset_m);
    EXPECT_NEAR(road.x_m, v.x_m, 1e-6);
    double dh = std::remainder(v.yaw_rad - road.heading_rad, 2 * M_PI);
    EXPECT_LT(std::abs(dh), 0.15) << v.id;
    EXPECT_GE(v.offset_m, 0.0);
    EXPECT_LE(v.offset_m, 4 * r.spec.road.freeway.lane_width_m);
  }
}

TEST(Traffic, StartsAtSpeedsTheGapsAllowWithoutHardBraking) {
  for (const char* yaml : {"", "seed: 2", "seed: 3"}) {
    TrafficRun r = make_run(yaml);
    r.traffic->step(r.spec.step_s);
    std::size_t moving = 0;
    for (const Vehicle& v : r.traffic->vehicles()) {
      if (v.on_ramp_entry) continue;
      EXPECT_GE(v.accel_mps2, -1.0) << "vehicle " << v.id << " at " << v.speed_mps << " m/s (" << yaml << ")";
      moving += v.speed_mps > 10.0 ? 1 : 0;
    }
    EXPECT_GT(moving, r.traffic->vehicles().size() / 2) << yaml;
  }
}

}  // namespace
}  // namespace cooptraj::sim
