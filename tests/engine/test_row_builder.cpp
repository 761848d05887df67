#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cooptraj/engine/row_builder.hpp"

namespace cooptraj::engine {
namespace {

/// A straight road along +x: lanes 3.5 m wide, lane 1 leftmost (y in [3.5, 7)),
/// lane 2 (y in [0, 3.5)); lanelet id = 100 + lane; s = x; d positive right
/// of the lane centre; off the road outside y in [0, 7).
class StraightRoad final : public RoadModel {
 public:
  std::optional<RoadPosition> locate(double x, double y, double /*heading*/) const override {
    if (y < -3.0 || y > 10.0) return std::nullopt;
    RoadPosition p;
    p.lane_id = y >= 3.5 ? 1 : 2;
    p.total_lanes = 2;
    p.lanelet_id = 100 + p.lane_id;
    const double centre = p.lane_id == 1 ? 5.25 : 1.75;
    p.s_m = x;
    p.d_m = centre - y;  // right of the centre line is negative y
    p.road_heading_rad = 0.0;
    p.on_road = y >= 0.0 && y < 7.0;
    return p;
  }
};

tracking::Track track(std::uint64_t id, double x, double y) {
  tracking::Track t;
  t.id = id;
  t.status = TrackStatus::kConfirmed;
  t.x = x;
  t.y = y;
  t.heading = std::numbers::pi / 2;  // 90 deg
  t.speed = 25;
  t.acceleration_x = 0.5;
  t.acceleration_y = 2.0;
  t.length = 4.5;
  t.width = 1.8;
  t.height = 1.5;
  t.observed_by = {"cav1"};
  return t;
}

TEST(RowBuilder, FillsFrenetLaneAndClosestDistancesFromTheRoadModel) {
  StraightRoad road;
  RowStats stats;
  const ReferencePose ref{10.0, 1.75, 0.0};  // reference CAV in lane 2, s = 10
  const auto rows = build_rows({track(7, 50.0, 5.0)}, 123, {}, &road, ref, stats);
  ASSERT_EQ(rows.size(), 1U);
  const auto& r = rows[0];
  EXPECT_EQ(r.id, 7U);
  EXPECT_EQ(r.time_ns, 123);
  EXPECT_DOUBLE_EQ(*r.pos_x_sv_f, 50.0);
  EXPECT_DOUBLE_EQ(*r.pos_y_sv_f, 0.25);
  EXPECT_EQ(*r.lane_id_sv, 1);
  EXPECT_EQ(*r.lanelet_id_sv, 101);
  EXPECT_EQ(*r.total_lanes, 2);
  EXPECT_DOUBLE_EQ(*r.closest_distance_longitudinal, 40.0);
  EXPECT_DOUBLE_EQ(*r.closest_distance_lateral, 0.25 - 0.0);
  EXPECT_DOUBLE_EQ(*r.distance_sv, std::hypot(40.0, 3.25));
  EXPECT_DOUBLE_EQ(*r.acc_sv, 0.5);  // along the road (+x), not along the heading
  EXPECT_DOUBLE_EQ(r.heading_sv_m_deg, 90.0);
  EXPECT_EQ(r.observed_by, std::vector<std::string>{"cav1"});
}

TEST(RowBuilder, ASlowTrackPointingAgainstItsLaneIsWrittenAlongIt) {
  // A stopped vehicle's box axis is ambiguous by 180 deg, the tracker resolves it only when it moves.
  StraightRoad road;
  const auto heading_of = [&](double heading_deg, double speed, const RowBuilderConfig& config, RowStats& stats) {
    tracking::Track t = track(1, 20.0, 1.0);
    t.heading = heading_deg * std::numbers::pi / 180.0;
    t.speed = speed;
    const auto rows = build_rows({t}, 0, config, &road, std::nullopt, stats);
    EXPECT_EQ(rows.size(), 1U);
    return rows.empty() ? 0.0 : rows[0].heading_sv_m_deg;
  };
  RowStats stats;
  EXPECT_DOUBLE_EQ(heading_of(178.0, 0.5, {}, stats), -2.0) << "queued, pointing backwards: turned";
  EXPECT_EQ(stats.headings_from_lane, 1U);
  EXPECT_DOUBLE_EQ(heading_of(178.0, 5.0, {}, stats), 178.0) << "moving: the tracker's velocity decides";
  EXPECT_DOUBLE_EQ(heading_of(60.0, 0.5, {}, stats), 60.0) << "not against the lane";
  EXPECT_EQ(stats.headings_from_lane, 1U);
  RowBuilderConfig off;
  off.heading_from_lane_below_mps = 0;
  EXPECT_DOUBLE_EQ(heading_of(178.0, 0.5, off, stats), 178.0);
  EXPECT_EQ(stats.headings_from_lane, 1U);
}

TEST(RowBuilder, DropsOrFlagsOffRoadTracksByConfig) {
  StraightRoad road;
  RowStats stats;
  const std::vector<tracking::Track> tracks = {track(1, 0.0, 1.0), track(2, 0.0, 8.0), track(3, 0.0, 50.0)};
  EXPECT_EQ(build_rows(tracks, 0, {}, &road, std::nullopt, stats).size(), 1U);
  EXPECT_EQ(stats.off_road_dropped, 2U);
  RowBuilderConfig keep;
  keep.drop_off_road = false;
  RowStats flagged;
  const auto rows = build_rows(tracks, 0, keep, &road, std::nullopt, flagged);
  ASSERT_EQ(rows.size(), 3U);
  EXPECT_EQ(flagged.off_road_flagged, 2U);
  EXPECT_EQ(rows[1].extra.at("off_road"), "1");
  EXPECT_FALSE(rows[2].pos_x_sv_f.has_value());  // nowhere near a lanelet
  EXPECT_FALSE(rows[0].distance_sv.has_value()); // no reference CAV
}

// People beside the road are kept (flagged off_road): a pedestrian 3 m beyond the edge, not one 10 m
// away, and never a car there.
TEST(RowBuilder, PeopleOnTheSidewalkAreKeptCarsThereAreNot) {
  StraightRoad road;
  std::vector<tracking::Track> tracks = {track(1, 0.0, 10.0), track(2, 0.0, 17.0), track(3, 0.0, 10.0),
                                         track(4, 0.0, -2.5)};
  tracks[0].object_class = ObjectClass::kPedestrian;
  tracks[1].object_class = ObjectClass::kPedestrian;
  tracks[2].object_class = ObjectClass::kCar;
  tracks[3].object_class = ObjectClass::kCyclist;
  RowStats stats;
  const auto rows = build_rows(tracks, 0, {}, &road, std::nullopt, stats);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].id, 1U);
  EXPECT_EQ(rows[1].id, 4U);
  EXPECT_EQ(rows[0].extra.at("off_road"), "1");
  EXPECT_EQ(stats.persons_beside_road, 2U);
  EXPECT_EQ(stats.off_road_dropped, 2U);
  RowBuilderConfig like_vehicles;
  like_vehicles.person_road_margin_m = 0;
  RowStats none;
  EXPECT_TRUE(build_rows({tracks[0]}, 0, like_vehicles, &road, std::nullopt, none).empty());
}

TEST(RowBuilder, WithoutARoadModelTheWorldColumnsStayEmpty) {
  RowStats stats;
  auto t = track(4, 1.0, 2.0);
  t.acceleration = -1.25;
  const auto rows = build_rows({t}, 0, {}, nullptr, std::nullopt, stats);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_FALSE(rows[0].pos_x_sv_f.has_value());
  EXPECT_FALSE(rows[0].lanelet_id_sv.has_value());
  EXPECT_DOUBLE_EQ(*rows[0].acc_sv, -1.25);
}

TEST(RowBuilder, SkipsTentativeTracksAndWrapsHeading) {
  RowStats stats;
  auto tentative = track(5, 0, 0);
  tentative.status = TrackStatus::kTentative;
  auto back = track(6, 0, 0);
  back.heading = -std::numbers::pi;  // prints as +180, never -180
  const auto rows = build_rows({tentative, back}, 0, {}, nullptr, std::nullopt, stats);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(stats.tentative_skipped, 1U);
  EXPECT_DOUBLE_EQ(rows[0].heading_sv_m_deg, 180.0);
}

}  // namespace
}  // namespace cooptraj::engine
