// The engine's road model over the Lanelet2 world model, on the generated
// freeway with its analytic ground truth: lane ids, Frenet s/d, the offset of
// an SV from the reference CAV along the CAV's lane, and the output rows.

#include <gtest/gtest.h>

#include <cmath>

#include "cooptraj/engine/row_builder.hpp"
#include "cooptraj/engine/world_model_road.hpp"
#include "cooptraj/sim/freeway.hpp"

namespace cooptraj::engine {
namespace {

class WorldModelRoadTest : public ::testing::Test {
 protected:
  WorldModelRoadTest()
      : geometry_(spec()), model_(sim::make_freeway_map(spec()).map), road_(model_) {}

  static sim::FreewaySpec spec() {
    sim::FreewaySpec s;
    s.on_ramp = false;
    return s;
  }

  sim::FreewayGeometry geometry_;
  worldmodel::WorldModel model_;
  WorldModelRoad road_;
};

TEST_F(WorldModelRoadTest, LocatesLaneCentresWithTheirLaneIds) {
  for (int lane = 1; lane <= 3; ++lane) {
    const auto pose = geometry_.at(300.0, geometry_.lane_centre_offset_m(lane));
    const auto p = road_.locate(pose.x_m, pose.y_m, pose.heading_rad);
    ASSERT_TRUE(p.has_value()) << lane;
    EXPECT_EQ(p->lane_id, lane);
    EXPECT_EQ(p->total_lanes, 3);
    EXPECT_TRUE(p->on_road);
    EXPECT_NEAR(p->d_m, 0.0, 0.01);
    EXPECT_NEAR(p->road_heading_rad, pose.heading_rad, 1e-3);
  }
}

TEST_F(WorldModelRoadTest, DistanceOffsetsFollowTheCavsLaneOnTheCurve) {
  // CAV in lane 2 on the curve, SV 40 m ahead in lane 3 (to the right).
  const double off2 = geometry_.lane_centre_offset_m(2);
  const double off3 = geometry_.lane_centre_offset_m(3);
  const double u_cav = 900.0;  // inside the 800 m arc
  const auto cav = geometry_.at(u_cav, off2);
  // 40 m further along lane 2's centre line, then one lane to the right.
  double u_sv = u_cav;
  while (geometry_.offset_arc_length_m(u_sv, off2) - geometry_.offset_arc_length_m(u_cav, off2) < 40.0) u_sv += 0.01;
  const auto sv = geometry_.at(u_sv, off3);
  const auto ref = road_.locate(cav.x_m, cav.y_m, cav.heading_rad);
  const auto obj = road_.locate(sv.x_m, sv.y_m, sv.heading_rad);
  ASSERT_TRUE(ref && obj);
  const auto offset = road_.offset_from(*ref, cav.x_m, cav.y_m, *obj, sv.x_m, sv.y_m);
  ASSERT_TRUE(offset.has_value());
  EXPECT_NEAR(offset->longitudinal_m, 40.0, 0.05);
  EXPECT_NEAR(offset->lateral_m, off3 - off2, 0.02);  // one lane width to the right, positive
}

TEST_F(WorldModelRoadTest, OffRoadTracksAreDroppedFromTheRows) {
  const auto on = geometry_.at(200.0, geometry_.lane_centre_offset_m(1));
  const auto off = geometry_.at(200.0, -25.0);  // 25 m left of the road: a tree
  tracking::Track a;
  a.id = 1;
  a.status = TrackStatus::kConfirmed;
  a.x = on.x_m;
  a.y = on.y_m;
  a.heading = on.heading_rad;
  tracking::Track b = a;
  b.id = 2;
  b.x = off.x_m;
  b.y = off.y_m;
  RowStats stats;
  const auto rows = build_rows({a, b}, 0, {}, &road_, ReferencePose{on.x_m, on.y_m, on.heading_rad}, stats);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0].id, 1U);
  EXPECT_EQ(*rows[0].lane_id_sv, 1);
  EXPECT_EQ(stats.off_road_dropped, 1U);
  EXPECT_NEAR(*rows[0].closest_distance_longitudinal, 0.0, 1e-6);
}

}  // namespace
}  // namespace cooptraj::engine
