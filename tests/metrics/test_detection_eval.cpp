#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "cooptraj/metrics/detection_eval.hpp"

namespace cooptraj::metrics {
namespace {

constexpr TimestampNs kT0 = 1'780'333'200'000'000'000;

// An agent driving east at 10 m/s from the origin, LiDAR 1 m ahead of and
// 2 m above the rear axle; three vehicles ahead of it in its frame.
struct Scene {
  std::vector<TruthAgentSample> agents;
  std::vector<TruthVehicleSample> vehicles;
  DetectionEvalConfig config;
};

Scene make_scene(double clock_offset_s = 0.003) {
  Scene s;
  s.config.agent = "cav1";
  s.config.lidar_mount = {1, 0, 2, 0, 0, 0};
  for (int k = 0; k <= 20; ++k) {
    const TimestampNs t = kT0 + k * 100'000'000;
    const double tt = k * 0.1;
    s.agents.push_back({"cav1", t, 10 * tt, 0, 0, 0, 0, 0, clock_offset_s});
    // Vehicle 10: 15 m ahead in the same lane, same speed (range bin 0-20 m).
    s.vehicles.push_back({10, t, 10 * tt + 16, 0, 0.75, 0, 4.5, 1.8, 1.5, {{"cav1", 300}}, ""});
    // Vehicle 11: 30 m ahead, one lane left, slower (bin 20-40 m).
    s.vehicles.push_back({11, t, 8 * tt + 31, 3.7, 0.75, 0, 4.5, 1.8, 1.5, {{"cav1", 120}}, ""});
    // Vehicle 12: 50 m ahead, only 5 points (don't care).
    s.vehicles.push_back({12, t, 10 * tt + 51, -3.7, 0.75, 0, 4.5, 1.8, 1.5, {{"cav1", 5}}, ""});
    // The agent itself: never a target.
    s.vehicles.push_back({1, t, 10 * tt + 1.3, 0, 0.75, 0, 4.7, 1.9, 1.5, {}, "cav1"});
  }
  return s;
}

/// Perfect detections of vehicles `ids` in the LiDAR frame for frame k
/// (stamped on the agent clock), computed independently of the evaluator.
std::vector<DetectionSample> perfect(int k, double clock_offset_s, double centre_error_m = 0) {
  std::vector<DetectionSample> out;
  const double tt = k * 0.1;
  const TimestampNs stamp = kT0 + k * 100'000'000 + static_cast<TimestampNs>(std::llround(clock_offset_s * 1e9));
  // Vehicles ahead (azimuth ~0) are swept at the rotation start; vehicle 11 at
  // azimuth ~353 deg (left) is swept ~98 ms later.
  const double lidar_x = 10 * tt + 1;
  out.push_back({static_cast<std::uint64_t>(k), stamp, 16 + 10 * tt - lidar_x + centre_error_m, 0, -1.25, 4.4, 1.8, 1.5, 0.02, 0.9, "car", 300});
  const double sweep = (360.0 - std::atan2(3.7, 31 - 1) * 180 / std::numbers::pi) / 360.0 * 0.1;
  const double t11 = tt + sweep;
  out.push_back({static_cast<std::uint64_t>(k), stamp, 8 * t11 + 31 - (10 * t11 + 1), 3.7, -1.25, 4.5, 1.8, 1.5, std::numbers::pi, 0.8, "car", 120});
  return out;
}

TEST(DetectionEval, PerfectDetectionsScoreFullRecallAndPrecision) {
  Scene s = make_scene();
  std::vector<DetectionSample> detections;
  for (int k = 0; k < 15; ++k) {
    for (const auto& d : perfect(k, 0.003)) detections.push_back(d);
  }
  const auto r = evaluate_detections(s.vehicles, s.agents, {}, detections, s.config);
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->frames, 15U);
  ASSERT_EQ(r->bins.size(), 3U);
  EXPECT_EQ(r->bins[0].truth, 15U);
  EXPECT_EQ(r->bins[1].truth, 15U);
  EXPECT_EQ(r->bins[2].truth, 0U);  // vehicle 12 is don't care
  EXPECT_DOUBLE_EQ(r->overall.recall, 1.0);
  EXPECT_DOUBLE_EQ(r->overall.precision, 1.0);
  EXPECT_LT(r->bins[1].median_centre_error_m, 0.01);  // the sweep time is accounted for
  EXPECT_NEAR(r->bins[0].median_heading_error_deg, 0.02 * 180 / std::numbers::pi, 1e-6);
  EXPECT_NEAR(r->bins[1].median_heading_error_deg, 0.0, 1e-6);  // 180 deg flip is no error
  EXPECT_NEAR(r->bins[0].median_length_error_m, 0.1, 1e-9);
}

TEST(DetectionEval, MissesFalsePositivesAndClutterAreCounted) {
  Scene s = make_scene();
  std::vector<DetectionSample> detections;
  for (int k = 0; k < 10; ++k) {
    auto d = perfect(k, 0.003, 0.5);
    if (k % 2 == 0) d.pop_back();  // miss vehicle 11 every other frame
    // A false detection 25 m to the right, on a clutter object.
    d.push_back({static_cast<std::uint64_t>(k), d.front().time_ns, 5, -25, 0, 1, 1, 2, 0, 0.3, "unknown", 40});
    for (const auto& x : d) detections.push_back(x);
  }
  const double lidar_x_at_k0 = 1;
  const std::vector<ClutterSample> clutter{{1'000'000, "tree", lidar_x_at_k0 + 5, -25}};
  const auto r = evaluate_detections(s.vehicles, s.agents, clutter, detections, s.config);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->bins[0].recall, 1.0);
  EXPECT_DOUBLE_EQ(r->bins[1].recall, 0.5);
  EXPECT_EQ(r->bins[1].false_positives, 10U);  // range 25.5 m
  EXPECT_GE(r->bins[1].clutter_detections, 1U);
  EXPECT_NEAR(r->bins[0].median_centre_error_m, 0.5, 1e-6);
  EXPECT_NEAR(r->overall.precision, 15.0 / 25.0, 1e-9);
}

TEST(DetectionEval, ClockOffsetIsRemovedBeforeMatching) {
  // Detections stamped on an agent clock 50 ms ahead: with the offset known,
  // they still match; the vehicle 11 sweep time matters at 2 m/s closing speed.
  Scene s = make_scene(0.05);
  std::vector<DetectionSample> detections;
  for (int k = 0; k < 10; ++k) {
    for (const auto& d : perfect(k, 0.05)) detections.push_back(d);
  }
  const auto r = evaluate_detections(s.vehicles, s.agents, {}, detections, s.config);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->overall.recall, 1.0);
  EXPECT_LT(r->overall.median_centre_error_m, 0.01);
}

TEST(DetectionEval, ReadersParseTheSimulatorAndDetectorFiles) {
  std::istringstream truth(
      "id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,s,d,visible_by,class,agent\n"
      "4,1780333200.100000,240.690,72.517,4.395,17.189,10.873,0.000,8.439,2.585,3.762,1678,1,3,251.370,0.000,cav1:4534;cav2:204,truck,\n"
      "5,bad,1,2,3,4,5,6,7,8,9,1,1,3,1,0,,car,\n");
  std::size_t skipped = 0;
  const auto v = read_truth_vehicles(truth, "truth.csv", skipped);
  ASSERT_TRUE(v);
  ASSERT_EQ(v->size(), 1U);
  EXPECT_EQ(skipped, 1U);
  EXPECT_EQ((*v)[0].time_ns, 1'780'333'200'100'000'000);
  EXPECT_EQ((*v)[0].points_by_agent.at("cav2"), 204U);
  std::istringstream det("frame,time,x,y,z,length,width,height,yaw\n");
  const auto d = read_detections(det, "det.csv", skipped);
  ASSERT_FALSE(d);
  EXPECT_NE(d.status().message().find("missing column 'score'"), std::string::npos);
}

TEST(DetectionEval, UnknownAgentIsAnError) {
  Scene s = make_scene();
  s.config.agent = "cav9";
  EXPECT_FALSE(evaluate_detections(s.vehicles, s.agents, {}, {}, s.config));
}

}  // namespace
}  // namespace cooptraj::metrics
