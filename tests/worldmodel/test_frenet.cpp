// Frenet coordinates (x_f forward, y_f positive to the right), on-road margin,
// heading disambiguation, routes with continuous s, relative SV/CAV positions.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

using testing::index_of;
using testing::OsmText;

//  y=4   1 --------- 2 --------- 3     lanelets 110 (x 0..20) and 111 (x 20..40), driving +x
//  y=0   4 --------- 5 --------- 6
std::string straight_lane() {
  return OsmText().node(1, 0, 4).node(2, 20, 4).node(3, 40, 4).node(4, 0, 0).node(5, 20, 0).node(6, 40, 0)
      .way(20, {1, 2}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(21, {2, 3}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(24, {4, 5}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(25, {5, 6}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .lanelet(110, 20, 24).lanelet(111, 21, 25).str();
}

TEST(Frenet, StraightLaneHandComputed) {
  const WorldModel m = testing::model_of(straight_lane());
  const LaneQuery q = m.query(7.0, 1.25);
  EXPECT_TRUE(q.on_road);
  EXPECT_TRUE(q.inside);
  EXPECT_EQ(q.lanelet_id, 110);
  EXPECT_NEAR(q.s_m, 7.0, 1e-12);
  EXPECT_NEAR(q.d_m, 0.75, 1e-12);  // centre y = 2, the point is 0.75 m to the right
  const LaneQuery left = m.query(27.0, 3.5);
  EXPECT_EQ(left.lanelet_id, 111);
  EXPECT_NEAR(left.s_lanelet_m, 7.0, 1e-12);
  EXPECT_NEAR(left.s_m, 27.0, 1e-12);  // lane-chain s continues across the lanelet boundary
  EXPECT_NEAR(left.d_m, -1.5, 1e-12);
  EXPECT_NEAR(left.lanelet_heading_rad, 0.0, 1e-12);
}

TEST(Frenet, ExplicitCenterlineWithACornerFollowsCarmaTrackPos) {
  // Centerline (0,0) -> (10,0) -> (10,10): a right-angle left turn.
  const std::string text =
      OsmText().node(1, 0, 1).node(2, 9, 1).node(3, 9, 10).node(4, 0, -1).node(5, 11, -1).node(6, 11, 10)
          .node(7, 0, 0).node(8, 10, 0).node(9, 10, 10)
          .way(20, {1, 2, 3}).way(21, {4, 5, 6}).way(22, {7, 8, 9}, {{"type", "centerline"}})
          .raw("  <relation id='100'><member type='way' role='left' ref='20'/><member type='way' role='right' ref='21'/>"
               "<member type='way' role='centerline' ref='22'/><tag k='type' v='lanelet'/></relation>\n")
          .str();
  const WorldModel m = testing::model_of(text);
  FrenetPoint f = m.frenet_in_lanelet(0, 5, -0.5);
  EXPECT_NEAR(f.s_m, 5.0, 1e-12);
  EXPECT_NEAR(f.d_m, 0.5, 1e-12);
  f = m.frenet_in_lanelet(0, 10.5, 5);  // second segment drives +y: +x is its right
  EXPECT_NEAR(f.s_m, 15.0, 1e-12);
  EXPECT_NEAR(f.d_m, 0.5, 1e-12);
  EXPECT_NEAR(f.heading_rad, std::numbers::pi / 2, 1e-12);
  f = m.frenet_in_lanelet(0, 11, -1);  // outside the corner: the vertex is closest
  EXPECT_NEAR(f.s_m, 10.0, 1e-12);
  EXPECT_NEAR(f.d_m, std::sqrt(2.0), 1e-12);
  f = m.frenet_in_lanelet(0, 9.5, 0.5);  // inside the corner: the closest segment wins
  EXPECT_NEAR(f.s_m, 9.5, 1e-12);
  EXPECT_NEAR(f.d_m, -0.5, 1e-12);
  f = m.frenet_in_lanelet(0, -2, 0.25);  // before the start: the first segment is extended
  EXPECT_NEAR(f.s_m, -2.0, 1e-12);
  EXPECT_NEAR(f.d_m, -0.25, 1e-12);
}

TEST(Frenet, CurvedLaneFromBoundsHandComputed) {
  // Concentric arcs, radii 50 (left) and 54 (right), centre (0, 0), driving clockwise
  // from angle 90 deg to 0 deg in 1 deg steps: a right-hand curve.
  OsmText osm;
  std::vector<Id> left, right;
  for (int k = 0; k <= 90; ++k) {
    const double a = (90 - k) * std::numbers::pi / 180;
    osm.node(1000 + k, 50 * std::cos(a), 50 * std::sin(a)).node(2000 + k, 54 * std::cos(a), 54 * std::sin(a));
  }
  std::string ways = "  <way id='1'>";
  for (int k = 0; k <= 90; ++k) ways += "<nd ref='" + std::to_string(1000 + k) + "'/>";
  ways += "</way>\n  <way id='2'>";
  for (int k = 0; k <= 90; ++k) ways += "<nd ref='" + std::to_string(2000 + k) + "'/>";
  ways += "</way>\n";
  // Driving clockwise the centre of the circle is on the right: left bound = radius 54.
  osm.raw(ways).lanelet(100, 2, 1);
  const WorldModel m = testing::model_of(osm.str());
  const double chord = 2 * 52 * std::sin(0.5 * std::numbers::pi / 180);
  for (const int k : {10, 45, 80}) {
    const double a = (90 - k) * std::numbers::pi / 180;
    // 1 m outwards from the centre vertex = 1 m LEFT of the clockwise direction; outside
    // the bend the vertex itself is the closest centerline point (CARMA: segment before it).
    const LaneQuery q = m.query(53 * std::cos(a), 53 * std::sin(a));
    ASSERT_EQ(q.lanelet_id, 100);
    EXPECT_NEAR(q.s_m, k * chord, 1e-9) << k;
    EXPECT_NEAR(q.d_m, -1.0, 1e-9) << k;
    EXPECT_NEAR(q.lanelet_heading_rad, a + 0.5 * std::numbers::pi / 180 - std::numbers::pi / 2, 1e-9);
    // 1 m inwards (right): the chords lie cos(0.5 deg) * 1 m away.
    const LaneQuery in = m.query(51 * std::cos(a), 51 * std::sin(a));
    EXPECT_NEAR(in.d_m, std::cos(0.5 * std::numbers::pi / 180), 1e-9) << k;
    // Both chords next to the vertex are equally close; the foot lies sin(0.5 deg) before or after it.
    EXPECT_NEAR(std::abs(in.s_m - k * chord), std::sin(0.5 * std::numbers::pi / 180), 1e-9) << k;
  }
}

TEST(Frenet, RouteDowntrackIsContinuousAcrossLaneletBoundaries) {
  const WorldModel m = testing::model_of(straight_lane());
  const std::vector<Id> ids{110, 111};
  const Result<FrenetRoute> route = m.make_route(ids);
  ASSERT_TRUE(route.is_ok()) << route.status().to_string();
  EXPECT_NEAR(route->length_m, 40.0, 1e-12);
  double last = -1e9;
  for (double x = -1; x <= 41; x += 0.25) {
    const FrenetPoint f = m.to_frenet(*route, x, 1.0);
    EXPECT_NEAR(f.s_m, x, 1e-12);
    EXPECT_NEAR(f.d_m, 1.0, 1e-12);
    EXPECT_GT(f.s_m, last);
    last = f.s_m;
  }
  const std::vector<Id> backwards{111, 110};
  EXPECT_EQ(m.make_route(backwards).status().code(), StatusCode::kInvalidArgument);
  const std::vector<Id> unknown{110, 999};
  EXPECT_EQ(m.make_route(unknown).status().code(), StatusCode::kNotFound);
}

TEST(Frenet, OnRoadMarginKeepsNearbyPointsAndDropsFarOnes) {
  WorldModelConfig config;
  config.on_road_margin_m = 0.5;
  const WorldModel m = testing::model_of(straight_lane(), config);
  LaneQuery q = m.query(10, 4.3);
  EXPECT_TRUE(q.on_road);
  EXPECT_FALSE(q.inside);
  EXPECT_NEAR(q.distance_to_road_m, 0.3, 1e-12);
  EXPECT_EQ(q.lanelet_id, 110);
  q = m.query(10, 4.7);
  EXPECT_FALSE(q.on_road);
  EXPECT_EQ(q.lanelet_id, kInvalidId);
  EXPECT_TRUE(std::isnan(q.s_m));
  config.on_road_margin_m = 0.0;
  EXPECT_FALSE(testing::model_of(straight_lane(), config).query(10, 4.3).on_road);
  EXPECT_FALSE(m.query(std::nan(""), 1).on_road);
  EXPECT_FALSE(m.query(1e12, 1).on_road);
}

TEST(Frenet, BoxFootprintTouchingTheRoadIsOnRoad) {
  const WorldModel m = testing::model_of(straight_lane());
  OrientedBox2D box{10, 6.0, 4.5, 1.8, 0.0};  // centre 2 m beyond the edge, box reaches y = 5.1
  EXPECT_FALSE(m.query_box(box).on_road);
  box.width = 3.4;  // reaches y = 4.3: within the 0.5 m margin
  const LaneQuery q = m.query_box(box);
  EXPECT_TRUE(q.on_road);
  EXPECT_EQ(q.lanelet_id, kInvalidId);  // the centre itself is off road
  box.width = 1.8;
  EXPECT_FALSE(m.query_box(box).on_road);
}

TEST(Frenet, HeadingPicksAmongOverlappingLanelets) {
  //            7   8                 lanelet 200 drives +y (x 8..12), crossing 100 (+x, y -2..2)
  //  1 --------+---+-------- 2
  //  3 --------+---+-------- 4
  //            5   6
  const std::string text = OsmText()
                               .node(1, 0, 2).node(2, 20, 2).node(3, 0, -2).node(4, 20, -2)
                               .node(5, 12, -10).node(6, 12, 10).node(7, 8, -10).node(8, 8, 10)
                               .way(10, {1, 2}).way(11, {3, 4}).way(12, {7, 8}).way(13, {5, 6})
                               .lanelet(100, 10, 11).lanelet(200, 12, 13).str();
  const WorldModel m = testing::model_of(text);
  EXPECT_EQ(m.query(10.5, 0.2, 0.0).lanelet_id, 100);
  EXPECT_EQ(m.query(10.5, 0.2, std::numbers::pi / 2).lanelet_id, 200);
  EXPECT_EQ(m.query(10.5, 0.2, 0.1).lanelet_id, 100);
  // Without a heading the closer centerline wins: |d| = 0.2 for 100, 0.5 for 200.
  EXPECT_EQ(m.query(10.5, 0.2).lanelet_id, 100);
  EXPECT_EQ(m.query(10.1, 1.5).lanelet_id, 200);
}

TEST(Frenet, RelativePositionOfSvAndCavAlongTheCavLane) {
  const WorldModel m = testing::model_of(straight_lane());
  const FrenetRoute route = m.lane_route(index_of(m, 110));
  ASSERT_EQ(route.lanelets.size(), 2U);
  const RelativeFrenet r = m.relative_frenet(route, 31, 0.5, 5, 2.5);
  EXPECT_NEAR(r.longitudinal_m, 26.0, 1e-12);
  EXPECT_NEAR(r.lateral_m, 2.0, 1e-12);  // the SV is 2 m further right
  EXPECT_NEAR(distance_sv(5, 2.5, 31, 0.5), std::hypot(26.0, 2.0), 1e-12);
}

TEST(Frenet, RejectsAnInvalidConfig) {
  WorldModelConfig config;
  config.on_road_margin_m = -1;
  EXPECT_THROW(testing::model_of(straight_lane(), config), ConfigError);
  config = {};
  config.grid_cell_m = 0;
  EXPECT_THROW(testing::model_of(straight_lane(), config), ConfigError);
}

}  // namespace
}  // namespace cooptraj::worldmodel
