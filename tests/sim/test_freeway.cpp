// The generated freeway (3 lanes, straight + 800 m arc + straight, on-ramp):
// OSM round trip, and the world model against the analytic geometry
// (the simulator's ground truth): lanelet and lane ids exact, s and d within 1 cm.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <sstream>

#include "cooptraj/sim/freeway.hpp"
#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

using sim::FreewayGeometry;
using sim::FreewayLanelet;
using sim::FreewayMap;
using sim::FreewayPose;
using sim::FreewaySpec;
using sim::make_freeway_map;

geodesy::MapFrameConfig ucla_frame() {
  geodesy::MapFrameConfig frame;
  frame.kind = geodesy::MapFrameConfig::Kind::kUtm;
  frame.origin = {34.0689, -118.4452, 0.0};
  return frame;
}

FreewaySpec spec_with(bool centerlines) {
  FreewaySpec spec;  // defaults: 3 x 3.7 m lanes, 700 m + 800 m radius x 0.5 rad + 500 m, on-ramp at 200 m
  spec.start_x_m = -250;
  spec.start_y_m = 120;
  spec.start_heading_rad = 0.3;
  spec.write_centerlines = centerlines;
  return spec;
}

/// Writes the generated map as OSM and loads it back, as the simulator and the server would.
OsmLoadResult round_trip(const FreewayMap& generated) {
  std::ostringstream out;
  write_osm(generated.map, out, geodesy::MapFrame(ucla_frame()));
  OsmLoadOptions options;
  options.frame = ucla_frame();
  return load_osm(std::string_view(out.str()), options);
}

const FreewayLanelet* truth_lanelet(const FreewayMap& fm, FreewayLanelet::Part part, int lane, double u) {
  for (const FreewayLanelet& l : fm.lanelets) {
    if (l.part == part && l.lane == lane && u >= l.u_start_m && u < l.u_end_m) return &l;
  }
  return nullptr;
}

class FreewayGroundTruth : public ::testing::TestWithParam<bool> {};

TEST_P(FreewayGroundTruth, OsmRoundTripKeepsEveryPrimitiveToTheMicrometre) {
  const FreewayMap fm = make_freeway_map(spec_with(GetParam()));
  const OsmLoadResult loaded = round_trip(fm);
  ASSERT_EQ(loaded.map.points.size(), fm.map.points.size());
  ASSERT_EQ(loaded.map.line_strings.size(), fm.map.line_strings.size());
  ASSERT_EQ(loaded.map.lanelets.size(), fm.map.lanelets.size());
  EXPECT_EQ(loaded.lanelets_in_file, fm.map.lanelets.size());
  double worst = 0;
  for (const MapPoint& p : fm.map.points) {
    const MapPoint& q = loaded.map.points.at(loaded.map.point_index(p.id).value());
    worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m - q.y_m), std::abs(p.z_m - q.z_m)});
  }
  std::cout << "[freeway round trip] max point error " << worst * 1e6 << " um over " << fm.map.points.size()
            << " points\n";
  EXPECT_LT(worst, 1e-5);
  for (std::size_t i = 0; i < fm.map.lanelets.size(); ++i) {
    const Lanelet& a = fm.map.lanelets[i];
    const Lanelet& b = loaded.map.lanelets.at(loaded.map.lanelet_index(a.id).value());
    EXPECT_EQ(loaded.map.line_strings[b.left].id, fm.map.line_strings[a.left].id);
    EXPECT_EQ(loaded.map.line_strings[b.right].id, fm.map.line_strings[a.right].id);
    EXPECT_EQ(b.left_inverted || b.right_inverted, false) << a.id;
    EXPECT_EQ(b.centerline.has_value(), GetParam());
  }
}

TEST_P(FreewayGroundTruth, MainLanesMatchTheAnalyticGeometry) {
  const FreewaySpec spec = spec_with(GetParam());
  const FreewayGeometry geo(spec);
  const FreewayMap fm = make_freeway_map(spec);
  const WorldModel model(round_trip(fm).map);
  const double a0 = spec.ramp_merge_start_m;
  const double a2 = a0 + spec.acceleration_length_m + spec.taper_length_m;
  double worst_s = 0, worst_d = 0;
  int samples = 0;
  for (int lane = 1; lane <= spec.lanes; ++lane) {
    const double oc = geo.lane_centre_offset_m(lane);
    for (double u = 0.31; u < geo.length_m() - 0.3; u += 1.37) {
      for (const double offset : {-1.2, 0.0, 1.2}) {
        const FreewayPose p = geo.at(u, oc + offset);
        const LaneQuery q = model.query(p.x_m, p.y_m, p.heading_rad);
        const FreewayLanelet* truth = truth_lanelet(fm, FreewayLanelet::Part::kMain, lane, u);
        ASSERT_NE(truth, nullptr);
        ASSERT_TRUE(q.inside) << "lane " << lane << " u " << u;
        ASSERT_EQ(q.lanelet_id, truth->id) << "lane " << lane << " u " << u << " offset " << offset;
        ASSERT_EQ(q.lane_id, lane);
        ASSERT_EQ(q.total_lanes, (u >= a0 && u < a2) ? spec.lanes + 1 : spec.lanes) << "u " << u;
        // s along the lane centre from the road start; d = the offset (positive right).
        worst_s = std::max(worst_s, std::abs(q.s_m - geo.offset_arc_length_m(u, oc)));
        worst_d = std::max(worst_d, std::abs(q.d_m - offset));
        ++samples;
      }
    }
  }
  std::cout << "[freeway main lanes, centerlines " << GetParam() << "] " << samples << " points: max |s err| "
            << worst_s * 1e3 << " mm, max |d err| " << worst_d * 1e3 << " mm\n";
  EXPECT_LT(worst_s, 0.01);
  EXPECT_LT(worst_d, 0.01);
}

TEST_P(FreewayGroundTruth, OnRampChainMatchesTheAnalyticGeometry) {
  const FreewaySpec spec = spec_with(GetParam());
  const FreewayGeometry geo(spec);
  const FreewayMap fm = make_freeway_map(spec);
  const WorldModel model(round_trip(fm).map);
  double worst_s = 0, worst_d = 0;
  const double entry = geo.ramp_entry_length_m();
  const double accel_end = entry + spec.acceleration_length_m;
  // Stop 10 m before the taper closes (there the lanelet is under 0.5 m wide).
  for (double s = 0.23; s < geo.ramp_length_m() - 10; s += 1.13) {
    const FreewayPose p = geo.ramp_centre(s);
    const LaneQuery q = model.query(p.x_m, p.y_m, p.heading_rad);
    ASSERT_TRUE(q.inside) << s;
    const Lanelet& l = model.map().lanelets[q.lanelet_index];
    const auto info = std::find_if(fm.lanelets.begin(), fm.lanelets.end(),
                                   [&](const FreewayLanelet& f) { return f.id == l.id; });
    ASSERT_NE(info, fm.lanelets.end());
    const FreewayLanelet::Part expected = s < entry       ? FreewayLanelet::Part::kRampEntry
                                          : s < accel_end ? FreewayLanelet::Part::kAcceleration
                                                          : FreewayLanelet::Part::kTaper;
    ASSERT_EQ(info->part, expected) << s;
    if (expected == FreewayLanelet::Part::kRampEntry) {
      EXPECT_EQ(q.lane_id, 1);
      EXPECT_EQ(q.total_lanes, 1);
    } else {
      const double u = spec.ramp_merge_start_m + (expected == FreewayLanelet::Part::kAcceleration ? s - entry : 0);
      if (expected == FreewayLanelet::Part::kAcceleration) {
        ASSERT_EQ(truth_lanelet(fm, expected, spec.lanes + 1, u)->id, l.id);
      }
      EXPECT_EQ(q.lane_id, spec.lanes + 1);
      EXPECT_EQ(q.total_lanes, spec.lanes + 1);
    }
    worst_s = std::max(worst_s, std::abs(q.s_m - s));
    worst_d = std::max(worst_d, std::abs(q.d_m));
  }
  std::cout << "[freeway on-ramp, centerlines " << GetParam() << "] max |s err| " << worst_s * 1e3
            << " mm, max |d| " << worst_d * 1e3 << " mm\n";
  EXPECT_LT(worst_s, 0.01);
  EXPECT_LT(worst_d, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Centerlines, FreewayGroundTruth, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? std::string("Explicit") : std::string("FromBounds");
                         });

TEST(Freeway, IndexedQueryEqualsLinearScan) {
  const FreewayMap fm = make_freeway_map(spec_with(false));
  const WorldModel model(fm.map);
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<double> x(-400, 1600), y(-200, 900), h(-3.2, 3.2);
  int on_road = 0;
  for (int i = 0; i < 20000; ++i) {
    const double px = x(rng), py = y(rng);
    const double heading = i % 3 == 0 ? std::nan("") : h(rng);
    const LaneQuery a = model.query(px, py, heading);
    const LaneQuery b = model.query_linear_scan(px, py, heading);
    ASSERT_EQ(a.on_road, b.on_road) << px << ", " << py;
    ASSERT_EQ(a.lanelet_id, b.lanelet_id) << px << ", " << py;
    if (a.on_road) {
      ASSERT_EQ(a.s_m, b.s_m);
      ASSERT_EQ(a.d_m, b.d_m);
      ++on_road;
    }
  }
  EXPECT_GT(on_road, 100);  // the sample covers the road too
}

TEST(Freeway, ChainsRunAlongEachLane) {
  const FreewaySpec spec = spec_with(false);
  const FreewayMap fm = make_freeway_map(spec);
  const WorldModel model(fm.map);
  // 3 main lanes + the ramp chain.
  EXPECT_EQ(model.lane_chains().size(), 4U);
  const FreewayGeometry geo(spec);
  const FreewayPose p = geo.at(10, geo.lane_centre_offset_m(2));
  const FrenetRoute route = model.lane_route(model.query(p.x_m, p.y_m).lanelet_index);
  EXPECT_NEAR(route.length_m, geo.offset_arc_length_m(geo.length_m(), geo.lane_centre_offset_m(2)), 1e-3);
}

TEST(Freeway, RejectsARampOffTheFirstStraight) {
  FreewaySpec spec;
  spec.ramp_merge_start_m = 600;
  EXPECT_THROW((void)make_freeway_map(spec), ConfigError);
  spec = {};
  spec.lanes = 0;
  EXPECT_THROW((void)make_freeway_map(spec), ConfigError);
}

}  // namespace
}  // namespace cooptraj::worldmodel
