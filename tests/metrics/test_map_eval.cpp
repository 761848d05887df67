// map_eval: the static world's distances, trajectory errors against the truth,
// dynamic remnants, the readers' errors and the JSON.

#include "cooptraj/metrics/map_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace cooptraj::metrics {
namespace {

constexpr double kGrade = 0.02;  // the road rises 2 cm per metre along +x
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;

/// A straight road along +x from 0 to 200 m, stations every 10 m (so that
/// heights between them are interpolated), and one 4 x 2 x 2 m box at x = 50,
/// y = 20 standing on the ground.
StaticWorld make_world() {
  std::vector<GroundStation> ground;
  for (double u = 0; u <= 200; u += 10) ground.push_back({u, u, 0, kGrade * u});
  ClutterSample box;
  box.x_m = 50, box.y_m = 20, box.z_m = kGrade * 50 + 1.0;
  box.length_m = 4, box.width_m = 2, box.height_m = 2;
  const std::vector<ClutterSample> clutter{box};
  return StaticWorld(ground, StaticWorld::boxes_of(clutter));
}

TEST(MapEvalStaticWorld, GroundHeightInterpolatesBetweenStationsAndIsLevelAcross) {
  const StaticWorld w = make_world();
  EXPECT_NEAR(w.ground_z_m(15, 0), 0.30, 1e-9);
  EXPECT_NEAR(w.ground_z_m(15, -12), 0.30, 1e-9);
  EXPECT_NEAR(w.ground_z_m(-5, 0), 0.0, 1e-9);  // before the first station: its height
}

TEST(MapEvalStaticWorld, DistanceIsToTheNearestGroundOrBoxSurface) {
  const StaticWorld w = make_world();
  EXPECT_NEAR(w.distance_m({30, 5, 0.6}), 0.0, 1e-9);          // on the ground
  EXPECT_NEAR(w.distance_m({30, 5, 0.7}), 0.1, 1e-9);          // 10 cm above it
  EXPECT_NEAR(w.distance_m({30, 5, 0.5}), 0.1, 1e-9);          // 10 cm below it
  const double box_mid_z = kGrade * 50 + 1.0;
  EXPECT_NEAR(w.distance_m({52.0, 20, box_mid_z}), 0.0, 1e-9);  // on the +x face
  EXPECT_NEAR(w.distance_m({52.1, 20, box_mid_z}), 0.1, 1e-9);  // 10 cm off it
  EXPECT_NEAR(w.distance_m({50, 20, box_mid_z + 1.1}), 0.1, 1e-9);  // 10 cm above the roof
  EXPECT_NEAR(w.distance_m({50, 20.5, box_mid_z}), 0.5, 1e-9);  // inside: to the nearest face (y = 21)
  // Far from the road and the box: still the ground's vertical distance.
  EXPECT_NEAR(w.distance_m({100, 150, kGrade * 100 + 3.0}), 3.0, 1e-9);
}

TEST(MapEvalStaticWorld, MapAccuracyCountsPointsWithinTheTolerance) {
  const StaticWorld w = make_world();
  const double box_mid_z = kGrade * 50 + 1.0;
  const std::vector<hdmap::MapPoint> points{{30, 5, 0.6f, 0},
                                            {52, 20, static_cast<float>(box_mid_z), 0},
                                            {40, -3, 0.8f, 0},
                                            {40, -3, 1.2f, 0}};  // 0, 0, 0 and 0.4 m
  const MapAccuracy m = evaluate_map_accuracy(points, w);
  EXPECT_EQ(m.points, 4U);
  EXPECT_EQ(m.within_tolerance, 3U);
  EXPECT_DOUBLE_EQ(m.within_tolerance_share, 0.75);
  EXPECT_NEAR(m.mean_m, 0.1, 1e-6);
  EXPECT_NEAR(m.median_m, 0.0, 1e-6);
  EXPECT_NEAR(m.p95_m, 0.4, 1e-6);
}

TEST(MapEvalStaticWorld, AMillionPointsEvaluateQuickly) {
  const StaticWorld w = make_world();
  std::vector<hdmap::MapPoint> points;
  for (int i = 0; i < 1'000'000; ++i) {
    const float x = static_cast<float>(i % 2000) * 0.1f, y = static_cast<float>((i / 2000) % 60) - 30.f;
    points.push_back({x, y, static_cast<float>(kGrade * x + 0.01 * (i % 7)), 0});
  }
  const MapAccuracy m = evaluate_map_accuracy(points, w);  // the test's timeout guards the speed
  EXPECT_EQ(m.points, points.size());
  EXPECT_GT(m.within_tolerance_share, 0.5);
}

// ------------------------------------------------------------------------------------------------ trajectory

/// The truth: the agent drives along +x at 10 m/s from x = 0 for 30 s, samples at 10 Hz, clock 0.5 s ahead.
std::vector<TruthAgentSample> straight_truth() {
  std::vector<TruthAgentSample> t;
  for (int k = 0; k <= 300; ++k) {
    TruthAgentSample s;
    s.agent = "cav1";
    s.time_ns = kT0 + k * 100'000'000LL;
    s.x_m = 1.0 * k;
    s.z_m = kGrade * s.x_m;
    s.clock_offset_s = 0.5;
    t.push_back(s);
  }
  return t;
}

/// Rows at the agent's clock every 0.1 s (true time 0.05 s past the truth samples), estimates at the
/// truth plus fixed offsets; GNSS missing and fused 0.3 m off in the outage [10 s, 15 s) of true time.
std::vector<hdmap::TrajectoryRow> rows_for(const std::vector<TimeInterval>& outages) {
  std::vector<hdmap::TrajectoryRow> rows;
  for (int k = 0; k < 290; ++k) {
    const TimestampNs true_ns = kT0 + k * 100'000'000LL + 50'000'000LL;
    const double x = 10.0 * static_cast<double>(true_ns - kT0) * 1e-9;
    const bool outage = std::any_of(outages.begin(), outages.end(), [&](const auto& i) { return i.contains(true_ns); });
    hdmap::TrajectoryRow r;
    r.time_ns = true_ns + 500'000'000LL;  // agent clock
    r.fused = {x, outage ? 0.3 : 0.1, kGrade * x, 0, 0, 2.0 * std::numbers::pi / 180.0};
    if (!outage) r.gnss = Pose3D{x + 0.2, 0, kGrade * x, 0, 0, 0};
    r.odometry = Pose3D{1.01 * x, 0, kGrade * x, 0, 0, 0};  // 1 % scale drift
    rows.push_back(r);
  }
  return rows;
}

TEST(MapEvalTrajectory, ConstantOffsetGivesItsRmseAfterTheClockOffset) {
  const auto truth = straight_truth();
  const auto rows = rows_for({});
  const auto e = evaluate_trajectory(rows, TrajectoryEstimate::kFused, truth, {});
  ASSERT_TRUE(e.is_ok()) << e.status().message();
  EXPECT_EQ(e->rows, 290U);
  EXPECT_EQ(e->missing, 0U);
  EXPECT_DOUBLE_EQ(e->coverage, 1.0);
  EXPECT_NEAR(e->horizontal_rmse_m, 0.1, 1e-6);  // 5 m if the 0.5 s clock offset were not applied
  EXPECT_NEAR(e->horizontal_max_m, 0.1, 1e-6);
  EXPECT_NEAR(e->rmse_3d_m, 0.1, 1e-6);
  EXPECT_NEAR(e->yaw_rmse_deg, 2.0, 1e-6);
  EXPECT_NEAR(e->yaw_max_deg, 2.0, 1e-6);
  EXPECT_GT(e->relative_pairs, 100U);
  // A constant translation moves start and end alike; the 2 degree yaw offset turns the 100 m chord.
  EXPECT_NEAR(e->relative_mean_pct, 100.0 * 2 * std::sin(1.0 * std::numbers::pi / 180.0), 1e-3);
}

TEST(MapEvalTrajectory, OdometryScaleDriftIsItsRelativeError) {
  const auto e = evaluate_trajectory(rows_for({}), TrajectoryEstimate::kOdometry, straight_truth(), {});
  ASSERT_TRUE(e.is_ok());
  // 1 % of the horizontal distance; the path also climbs the 2 % grade.
  EXPECT_NEAR(e->relative_mean_pct, 1.0 / std::hypot(1.0, kGrade), 1e-6);
  EXPECT_NEAR(e->relative_max_pct, 1.0 / std::hypot(1.0, kGrade), 1e-6);
}

TEST(MapEvalTrajectory, OutageRowsAreSplitOutAndGnssGapsCountAsMissing) {
  const std::vector<TimeInterval> outages{{kT0 + 10'000'000'000LL, kT0 + 15'000'000'000LL}};
  const auto rows = rows_for(outages);
  const auto fused = evaluate_trajectory(rows, TrajectoryEstimate::kFused, straight_truth(), outages);
  ASSERT_TRUE(fused.is_ok());
  EXPECT_EQ(fused->outage_rows, 50U);
  EXPECT_EQ(fused->clear_rows, 240U);
  EXPECT_NEAR(fused->outage_horizontal_rmse_m, 0.3, 1e-6);
  EXPECT_NEAR(fused->clear_horizontal_rmse_m, 0.1, 1e-6);
  const auto gnss = evaluate_trajectory(rows, TrajectoryEstimate::kGnss, straight_truth(), outages);
  ASSERT_TRUE(gnss.is_ok());
  EXPECT_EQ(gnss->rows, 240U);
  EXPECT_EQ(gnss->missing, 50U);
  EXPECT_NEAR(gnss->coverage, 240.0 / 290.0, 1e-12);
  EXPECT_NEAR(gnss->horizontal_rmse_m, 0.2, 1e-6);
  EXPECT_EQ(gnss->outage_rows, 0U);
  EXPECT_TRUE(std::isnan(gnss->outage_horizontal_rmse_m));
}

TEST(MapEvalTrajectory, RowsOutsideTheTruthAreCountedNotCompared) {
  auto rows = rows_for({});
  hdmap::TrajectoryRow late = rows.back();
  late.time_ns += 60'000'000'000LL;
  rows.push_back(late);
  const auto e = evaluate_trajectory(rows, TrajectoryEstimate::kFused, straight_truth(), {});
  ASSERT_TRUE(e.is_ok());
  EXPECT_EQ(e->rows, 290U);
  EXPECT_EQ(e->outside_truth, 1U);
}

// ------------------------------------------------------------------------------------------------ remnants

GroundTruthRow vehicle(std::uint64_t id, double x, double speed) {
  GroundTruthRow v;
  v.id = id;
  v.time_ns = kT0;
  v.x_m = x, v.y_m = 0, v.z_m = kGrade * x + 0.75;
  v.length_m = 4, v.width_m = 2, v.height_m = 1.5;
  v.speed_mps = speed;
  return v;
}

TEST(MapEvalRemnants, PointsInAMovingBoxCountButNotTheRoadUnderItNorParkedCars) {
  const StaticWorld w = make_world();
  const auto z = [](double x, double above) { return static_cast<float>(kGrade * x + above); };
  const std::vector<hdmap::MapPoint> points{
      {20, 0, z(20, 1.0), 0},    // inside the moving car at x = 20
      {20.5, 0, z(20.5, 0.05), 0},  // the road surface under it
      {60, 0, z(60, 1.0), 0},    // inside the parked car
      {100, 0, z(100, 1.0), 0},  // inside the agent's own car
      {140, 0, z(140, 1.0), 0},  // in no box
  };
  GroundTruthRow earlier = vehicle(1, 19, 12.0);  // the same car a tick earlier, still over the point: counted once
  earlier.time_ns -= 100'000'000;
  const std::vector<GroundTruthRow> vehicles{earlier, vehicle(1, 20, 12.0), vehicle(2, 60, 0.0), vehicle(7, 100, 20.0)};
  const DynamicRemnants r = evaluate_dynamic_remnants(points, vehicles, w, 7);
  EXPECT_EQ(r.points, 2U);
  EXPECT_EQ(r.self_points, 1U);
  EXPECT_DOUBLE_EQ(r.share, 2.0 / 5.0);
  EXPECT_EQ(r.moving_boxes, 3U);
}

// ------------------------------------------------------------------------------------------------ readers

TEST(MapEvalReaders, GroundProfileReadsByHeaderAndNamesTheBadLine) {
  std::istringstream good("x_m,u_m,y_m,z_m\n0,0,0,1.5\n1,1,0,1.52\n");
  const auto g = read_ground_profile(good, "sim/ground_profile.csv");
  ASSERT_TRUE(g.is_ok());
  ASSERT_EQ(g->size(), 2U);
  EXPECT_DOUBLE_EQ((*g)[1].z_m, 1.52);
  std::istringstream bad("u_m,x_m,y_m,z_m\n0,0,0,1.5\n1,1,zero,1.52\n");
  const auto b = read_ground_profile(bad, "sim/ground_profile.csv");
  ASSERT_FALSE(b.is_ok());
  EXPECT_NE(b.status().message().find("sim/ground_profile.csv:3: bad y_m 'zero'"), std::string::npos)
      << b.status().message();
  std::istringstream missing("u_m,x_m,y_m\n0,0,0\n");
  const auto m = read_ground_profile(missing, "g.csv");
  ASSERT_FALSE(m.is_ok());
  EXPECT_NE(m.status().message().find("g.csv: missing column 'z_m'"), std::string::npos);
}

TEST(MapEvalReaders, StrictClutterAndTruthReadersNameFileAndLine) {
  std::istringstream clutter("id,kind,x_m,y_m,z_m,heading_deg,length,width,height\n"
                             "1000000,tree,5,6,2,0,1,1,4\n"
                             "1000001,sign,5,6,2,0,1,1\n");
  const auto c = read_clutter_strict(clutter, "clutter.csv");
  ASSERT_FALSE(c.is_ok());
  EXPECT_NE(c.status().message().find("clutter.csv:3: expected 9 cells, found 8"), std::string::npos)
      << c.status().message();
  std::istringstream clutter_no_box("id,kind,x_m,y_m\n1,tree,5,6\n");
  EXPECT_FALSE(read_clutter_strict(clutter_no_box, "clutter.csv").is_ok());
  std::istringstream agents("agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s\n"
                            "cav1,1700000000.0,1,2,3,0,0,90,10,0.5\n"
                            "cav1,1700000000.1,1,2,3,0,0,ninety,10,0.5\n");
  const auto a = read_truth_agents_strict(agents, "truth_agents.csv");
  ASSERT_FALSE(a.is_ok());
  EXPECT_NE(a.status().message().find("truth_agents.csv:3: bad heading_deg 'ninety'"), std::string::npos)
      << a.status().message();
}

TEST(MapEvalReaders, StrictClutterReadsTheWholeBox) {
  std::istringstream clutter("id,kind,x_m,y_m,z_m,heading_deg,length,width,height\n1000000,tree,5,6,2,30,1,1.5,4\n");
  const auto c = read_clutter_strict(clutter, "clutter.csv");
  ASSERT_TRUE(c.is_ok());
  ASSERT_EQ(c->size(), 1U);
  EXPECT_DOUBLE_EQ((*c)[0].z_m, 2);
  EXPECT_DOUBLE_EQ((*c)[0].heading_deg, 30);
  EXPECT_DOUBLE_EQ((*c)[0].width_m, 1.5);
  EXPECT_DOUBLE_EQ((*c)[0].height_m, 4);
}

// ------------------------------------------------------------------------------------------------ whole + JSON

TEST(MapEvalJson, WritesEverySectionAndUndefinedMetricsAsNull) {
  const StaticWorld w = make_world();
  const auto truth = straight_truth();
  const std::vector<TimeInterval> outages{{kT0 + 10'000'000'000LL, kT0 + 15'000'000'000LL}};
  const auto rows = rows_for(outages);
  const std::vector<hdmap::MapPoint> points{{30, 5, 0.6f, 0}};
  MapEvalInputs in;
  in.agent = "cav1";
  in.points = points;
  in.trajectory = rows;
  in.truth_agents = truth;
  in.outages = outages;
  const auto r = evaluate_map_build(in, w);
  ASSERT_TRUE(r.is_ok()) << r.status().message();
  const auto j = nlohmann::json::parse(map_eval_json(*r));
  EXPECT_EQ(j["agent"], "cav1");
  EXPECT_EQ(j["trajectory"]["gnss_outages"], 1);
  EXPECT_NEAR(j["trajectory"]["fused"]["clear_horizontal_rmse_m"].get<double>(), 0.1, 1e-6);
  EXPECT_EQ(j["trajectory"]["gnss"]["missing"], 50);
  EXPECT_TRUE(j["trajectory"]["gnss"]["outage_rmse_3d_m"].is_null());
  EXPECT_EQ(j["map"]["points"], 1);
  EXPECT_EQ(j["dynamic_remnants"]["points"], 0);
  MapEvalInputs other = in;
  other.agent = "cav9";
  EXPECT_FALSE(evaluate_map_build(other, w).is_ok());
}

}  // namespace
}  // namespace cooptraj::metrics
