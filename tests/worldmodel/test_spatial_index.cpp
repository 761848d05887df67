// The world model's spatial index on lanelets whose bounding box is mostly
// empty (long diagonal, zig-zag, U-shaped): the grid lists a lanelet in the
// cells near its edges and inside it, and the indexed query answers as the
// linear scan over every lanelet does.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

using testing::OsmText;

//  A 3.5 m wide road running 2 km diagonally (one lanelet, two vertices a bound), a zig-zag road
//  of four 100 m legs beside it, and a U-turn (concave) lanelet whose opening faces +x:
//
//        /                 /\/\/ (zig-zag, y 300..400)       ____
//       /  (x = y)                                          |  ___   (U: outer x 1500..1600,
//      /                                                    | |___    inner x 1520..1600, y -100..0)
//     /                                                     |_____
std::string sparse_map() {
  OsmText osm;
  osm.node(1, 0, 0).node(2, 2000, 2000).node(3, 2.5, -2.5).node(4, 2002.5, 1997.5);
  osm.way(10, {1, 2}).way(11, {3, 4}).lanelet(100, 10, 11);
  // Zig-zag: left bound on top, right bound 4 m below.
  osm.node(20, 0, 400).node(21, 100, 300).node(22, 200, 400).node(23, 300, 300).node(24, 400, 400);
  osm.node(30, 0, 396).node(31, 100, 296).node(32, 200, 396).node(33, 300, 296).node(34, 400, 396);
  osm.way(25, {20, 21, 22, 23, 24}).way(35, {30, 31, 32, 33, 34}).lanelet(200, 25, 35);
  // U: the left bound is the inner one, the right bound the outer one, both from top to bottom.
  osm.node(40, 1600, -20).node(41, 1520, -20).node(42, 1520, -80).node(43, 1600, -80);
  osm.node(50, 1600, 0).node(51, 1500, 0).node(52, 1500, -100).node(53, 1600, -100);
  osm.way(45, {40, 41, 42, 43}).way(55, {50, 51, 52, 53}).lanelet(300, 45, 55);
  return osm.str();
}

void expect_indexed_equals_linear_scan(const WorldModel& model, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along(-20, 2020), across(-8, 8), box_x(-20, 2020), box_y(-120, 2020);
  for (int i = 0; i < 20000; ++i) {
    double x = 0, y = 0;
    if (i % 2 == 0) {  // near the diagonal road
      const double s = along(rng), d = across(rng);
      x = s + d / std::numbers::sqrt2;
      y = s - d / std::numbers::sqrt2;
    } else {
      x = box_x(rng);
      y = box_y(rng);
      if (i % 4 == 1) {  // in or near the zig-zag or the U
        x = std::fmod(x, 420.0) + (i % 8 == 1 ? 0.0 : 1180.0);
        y = i % 8 == 1 ? 280 + std::fmod(y + 120, 140.0) : -120 + std::fmod(y + 120, 140.0);
      }
    }
    const LaneQuery indexed = model.query(x, y);
    const LaneQuery scan = model.query_linear_scan(x, y);
    ASSERT_EQ(indexed.lanelet_id, scan.lanelet_id) << x << ", " << y;
    ASSERT_EQ(indexed.on_road, scan.on_road) << x << ", " << y;
    ASSERT_EQ(indexed.inside, scan.inside) << x << ", " << y;
  }
}

TEST(SpatialIndex, SparseLaneletsAnswerAsTheLinearScan) {
  const WorldModel model = testing::model_of(sparse_map());
  ASSERT_EQ(model.map().lanelets.size(), 3U);
  // Points known inside: on the diagonal's centre line, a zig-zag leg, the U's bottom arm;
  // and the U's empty middle, which is off the road.
  EXPECT_EQ(model.query(1000.6, 999.4).lanelet_id, 100);
  EXPECT_EQ(model.query(50, 348).lanelet_id, 200);
  EXPECT_EQ(model.query(1560, -90).lanelet_id, 300);
  EXPECT_FALSE(model.query(1570, -50).on_road);
  expect_indexed_equals_linear_scan(model, 11);
}

TEST(SpatialIndex, SparseLaneletsOnAFineCappedGridAnswerAsTheLinearScan) {
  // Cells of 0.25 m, capped at 2^22: the diagonal's bounding box alone holds about 4 million cells.
  WorldModelConfig config;
  config.grid_cell_m = 0.25;
  config.on_road_margin_m = 1.5;
  const WorldModel model = testing::model_of(sparse_map(), config);
  expect_indexed_equals_linear_scan(model, 12);
}

// One lanelet of 20,000 vertices a bound: a 400 m arc, 3.5 m wide (a long
// road at a fine chord tolerance; a fuzzed OpenDRIVE width polynomial made
// one). Building its index took minutes when every polygon vertex was tested
// against every centre segment; its answers are the linear scan's.
TEST(SpatialIndex, ALaneletOfTensOfThousandsOfVerticesAnswersAsTheLinearScan) {
  LaneletMap map;
  constexpr std::size_t kVertices = 20000;
  constexpr double kRadius = 300, kWidth = 3.5, kAngle = 400.0 / kRadius;
  LineString left, right;
  left.id = 10;
  right.id = 11;
  for (std::size_t i = 0; i < kVertices; ++i) {
    const double a = kAngle * static_cast<double>(i) / static_cast<double>(kVertices - 1);
    for (const double r : {kRadius - kWidth / 2, kRadius + kWidth / 2}) {
      MapPoint p;
      p.id = static_cast<Id>(map.points.size() + 1);
      p.x_m = r * std::sin(a);
      p.y_m = kRadius - r * std::cos(a);
      (r < kRadius ? left : right).points.push_back(map.points.size());
      map.points.push_back(p);
    }
  }
  map.line_strings = {left, right};
  Lanelet lanelet;
  lanelet.id = 100;
  lanelet.left = 0;
  lanelet.right = 1;
  map.lanelets.push_back(lanelet);
  const WorldModel model(std::move(map));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-0.05, kAngle + 0.05), offset(-6, 6);
  std::size_t inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const double a = angle(rng), r = kRadius + offset(rng);
    const double x = r * std::sin(a), y = kRadius - r * std::cos(a);
    const LaneQuery indexed = model.query(x, y);
    const LaneQuery scan = model.query_linear_scan(x, y);
    ASSERT_EQ(indexed.lanelet_id, scan.lanelet_id) << x << ", " << y;
    ASSERT_EQ(indexed.on_road, scan.on_road) << x << ", " << y;
    ASSERT_EQ(indexed.inside, scan.inside) << x << ", " << y;
    inside += indexed.inside ? 1 : 0;
  }
  EXPECT_GT(inside, 400U);  // about 3.5 / 12 of the points fall on the lanelet
}

}  // namespace
}  // namespace cooptraj::worldmodel
