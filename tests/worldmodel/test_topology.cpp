// Topology: successors, neighbours (same and opposite direction), lane ids,
// lane chains and the routing graph on ASCII-art maps.

#include <gtest/gtest.h>

#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

using testing::index_of;
using testing::OsmText;

// Two lanes driving +x, two lanelets each, and one lane driving -x on top:
//
//  y=8    9 <------------- 8 <------------ 7     way 23 (drawn +x: 7,8,9 from x=0)  lanelet 130 drives -x
//  y=4    1 ------------- 2 ------------- 3      ways 20 (1-2), 21 (2-3)     top of lane 1, shared with 130
//  y=0    4 ------------- 5 ------------- 6      ways 24 (4-5), 25 (5-6)     dashed
//  y=-4  10 ------------ 11 ------------ 12      ways 26 (10-11), 27 (11-12) solid
//        x=0            x=20           x=40
//  lanelets: 110 (lane 1, x 0..20), 111 (lane 1, x 20..40), 120 (lane 2, x 0..20), 121 (lane 2, x 20..40)
std::string two_lane_road() {
  return OsmText()
      .node(1, 0, 4).node(2, 20, 4).node(3, 40, 4)
      .node(4, 0, 0).node(5, 20, 0).node(6, 40, 0)
      .node(10, 0, -4).node(11, 20, -4).node(12, 40, -4)
      .node(7, 0, 8).node(8, 20, 8).node(9, 40, 8)
      .way(20, {1, 2}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(21, {2, 3}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(24, {4, 5}).way(25, {5, 6})
      .way(26, {10, 11}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(27, {11, 12}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(22, {3, 2, 1}, {{"type", "line_thin"}, {"subtype", "solid"}})
      .way(23, {7, 8, 9}, {{"type", "road_border"}})
      .lanelet(110, 20, 24).lanelet(111, 21, 25)
      .lanelet(120, 24, 26).lanelet(121, 25, 27)
      .lanelet(130, 22, 23)  // left bound 3-2-1 (the +x lanes' top edge, reversed), right bound y=8
      .str();
}

TEST(Topology, SuccessorsMeetAtSharedBoundEndPoints) {
  const WorldModel m = testing::model_of(two_lane_road());
  ASSERT_EQ(m.successors(index_of(m, 110)).size(), 1U);
  EXPECT_EQ(m.successors(index_of(m, 110))[0], index_of(m, 111));
  EXPECT_EQ(m.predecessors(index_of(m, 121)).at(0), index_of(m, 120));
  EXPECT_TRUE(m.successors(index_of(m, 111)).empty());
  EXPECT_TRUE(m.predecessors(index_of(m, 110)).empty());
  EXPECT_TRUE(m.successors(index_of(m, 130)).empty());
}

TEST(Topology, SameDirectionNeighboursShareABound) {
  const WorldModel m = testing::model_of(two_lane_road());
  EXPECT_EQ(m.right_neighbour(index_of(m, 110)), index_of(m, 120));
  EXPECT_EQ(m.left_neighbour(index_of(m, 120)), index_of(m, 110));
  EXPECT_FALSE(m.left_neighbour(index_of(m, 110)).has_value());
  EXPECT_FALSE(m.right_neighbour(index_of(m, 121)).has_value());
}

TEST(Topology, OppositeDirectionNeighbourSharesTheLeftBoundReversed) {
  // Lanelet 130's left bound is way 22 (3-2-1), not ways 20/21: no shared line string with 110.
  // A lanelet sharing 110's own left way in the other direction is an opposite neighbour:
  const std::string text = OsmText()
                               .node(1, 0, 4).node(2, 20, 4).node(4, 0, 0).node(5, 20, 0).node(7, 0, 8).node(8, 20, 8)
                               .way(20, {1, 2}, {{"type", "line_thin"}, {"subtype", "solid"}})
                               .way(24, {4, 5}).way(23, {8, 7})
                               .lanelet(110, 20, 24)
                               .lanelet(140, 20, 23)  // left = 1-2 but drives -x (right bound 8-7 is at y=8)
                               .str();
  const WorldModel m = testing::model_of(text);
  const std::size_t l140 = index_of(m, 140);
  EXPECT_TRUE(m.map().lanelets[l140].left_inverted);
  EXPECT_EQ(m.opposite_left_neighbour(index_of(m, 110)), l140);
  EXPECT_EQ(m.opposite_left_neighbour(l140), index_of(m, 110));
  // Opposite lanes do not count as lanes of the road.
  EXPECT_EQ(m.total_lanes(index_of(m, 110)), 1);
  EXPECT_EQ(m.query(10, 6, std::numbers::pi).lanelet_id, 140);
}

TEST(Topology, LaneIdCountsFromTheLeftInTheDrivingDirection) {
  const WorldModel m = testing::model_of(two_lane_road());
  EXPECT_EQ(m.lane_id(index_of(m, 110)), 1);
  EXPECT_EQ(m.lane_id(index_of(m, 121)), 2);
  EXPECT_EQ(m.total_lanes(index_of(m, 111)), 2);
  EXPECT_EQ(m.lane_id(index_of(m, 130)), 1);
  EXPECT_EQ(m.total_lanes(index_of(m, 130)), 1);
  const LaneQuery q = m.query(30, -2);
  EXPECT_EQ(q.lanelet_id, 121);
  EXPECT_EQ(q.lane_id, 2);
  EXPECT_EQ(q.total_lanes, 2);
}

TEST(Topology, LaneChainsFollowUniqueSuccessors) {
  const WorldModel m = testing::model_of(two_lane_road());
  const auto& chain = m.lane_chains().at(m.query(5, 2).lane_chain);
  ASSERT_EQ(chain.size(), 2U);
  EXPECT_EQ(chain[0], index_of(m, 110));
  EXPECT_EQ(chain[1], index_of(m, 111));
  EXPECT_NE(m.query(5, 2).lane_chain, m.query(5, -2).lane_chain);
  EXPECT_EQ(m.query(5, 2).lane_chain, m.query(35, 2).lane_chain);
}

TEST(Topology, RoutingGraphChangesLanesOnlyOverDashedLines) {
  const WorldModel m = testing::model_of(two_lane_road());
  const auto path = m.shortest_path(index_of(m, 110), index_of(m, 121));
  ASSERT_TRUE(path.has_value());
  ASSERT_EQ(path->size(), 3U);  // 110 -> 111 -> 121 (20 m) or 110 -> 120 -> 121: equal cost, either is fine
  EXPECT_EQ(path->front(), index_of(m, 110));
  EXPECT_EQ(path->back(), index_of(m, 121));
  // Way 20 is solid: no lane change from 110 to the left; 130 is unreachable.
  EXPECT_FALSE(m.shortest_path(index_of(m, 110), index_of(m, 130)).has_value());
  bool right_change = false;
  for (const RoutingEdge& e : m.routing_edges(index_of(m, 110))) {
    if (e.kind == RoutingEdge::Kind::kRight && e.to == index_of(m, 120)) right_change = true;
  }
  EXPECT_TRUE(right_change);
}

TEST(Topology, NonRoadLaneletsAreNotRoad) {
  const std::string text = OsmText().node(1, 0, 3).node(2, 10, 3).node(3, 0, 0).node(4, 10, 0)
                               .way(10, {1, 2}).way(11, {3, 4}).lanelet(100, 10, 11, {{"subtype", "crosswalk"}}).str();
  const WorldModel m = testing::model_of(text);
  EXPECT_FALSE(m.is_road(0));
  const LaneQuery q = m.query(5, 1.5);
  EXPECT_FALSE(q.on_road);
  EXPECT_EQ(q.lanelet_id, kInvalidId);
}

}  // namespace
}  // namespace cooptraj::worldmodel
