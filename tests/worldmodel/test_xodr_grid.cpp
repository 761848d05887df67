// Self-checks of the synthetic OpenDRIVE grid generator (tests/support/xodr_grid.hpp)
// against the independent reference reader (xodr_reference.hpp): every declared
// lane link joins lanes whose borders meet, headings are tangent across links,
// reference lines are continuous, and the counts match xodr_grid_counts.
#include "xodr_grid.hpp"
#include "xodr_reference.hpp"

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cooptraj::test::xodr {
namespace {

using cooptraj::testing::make_xodr_grid;
using cooptraj::testing::xodr_grid_counts;
using cooptraj::testing::XodrGridCounts;
using cooptraj::testing::XodrGridOptions;

constexpr double kPi = std::numbers::pi;
constexpr double kBorderTol = 1e-6;  // [m]
constexpr double kGeomTol = 1e-9;    // [m] and [rad]

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

/// s at the end of a link endpoint's lane section.
double link_s(const RefRoad& r, std::size_t section, bool at_end) {
  return at_end ? r.sections[section].s1 : r.sections[section].s0;
}

/// Inner and outer border points of a lane at s.
std::pair<Eigen::Vector3d, Eigen::Vector3d> borders(const RefMap& map, const std::string& road, std::size_t section,
                                                    int lane, double s) {
  const int inner = lane > 0 ? lane - 1 : lane + 1;
  return {map.surface(road, s, map.border_t(road, section, inner, s)),
          map.surface(road, s, map.border_t(road, section, lane, s))};
}

struct GridCase {
  std::string name;
  XodrGridOptions options;
};

/// Lets GoogleTest name a failing case instead of dumping its bytes.
void PrintTo(const GridCase& c, std::ostream* os) { *os << c.name; }

std::vector<GridCase> grid_cases() {
  std::vector<GridCase> cases;
  for (const bool curved : {true, false}) {
    for (const bool lht : {false, true}) {
      const std::string suffix = std::string(curved ? "Curved" : "Straight") + (lht ? "Lht" : "Rht");
      XodrGridOptions a;
      a.rows = 3;
      a.cols = 3;
      a.curved = curved;
      a.lht = lht;
      cases.push_back({"Grid3x3" + suffix, a});
      XodrGridOptions b;
      b.rows = 2;
      b.cols = 5;
      b.block_m = 90;
      b.lanes_per_direction = 3;
      b.lane_width_m = 3.25;
      b.sidewalk_m = lht ? 0.0 : 1.5;
      b.junction_half_m = 14;
      b.curved = curved;
      b.lht = lht;
      cases.push_back({"Grid2x5" + suffix, b});
    }
  }
  XodrGridOptions line;  // a single row: the end intersections have one arm and no junction
  line.rows = 1;
  line.cols = 4;
  line.lanes_per_direction = 1;
  cases.push_back({"Row1x4CurvedRht", line});
  return cases;
}

class XodrGridTest : public ::testing::TestWithParam<GridCase> {};

TEST_P(XodrGridTest, MatchesReferenceReader) {
  const XodrGridOptions& o = GetParam().options;
  const XodrGridCounts counts = xodr_grid_counts(o);
  const std::string xml = make_xodr_grid(o);
  const RefMap map = RefMap::load_text(xml);
  const int n = o.lanes_per_direction;
  const int along_sign = o.lht ? 1 : -1;  // lanes that drive along s

  // Road counts, rule and lane layout.
  int ordinary = 0, connecting = 0;
  for (const RefRoad& r : map.roads()) {
    SCOPED_TRACE("road " + r.id);
    EXPECT_EQ(r.lht, o.lht);
    ASSERT_EQ(r.sections.size(), 1u);
    if (r.junction == "-1") {
      ++ordinary;
      const std::size_t per_side = static_cast<std::size_t>(n + (o.sidewalk_m > 0 ? 1 : 0));
      ASSERT_EQ(r.sections[0].lanes.size(), 2 * per_side);
      for (const RefLane& l : r.sections[0].lanes) {
        EXPECT_EQ(l.type, std::abs(l.id) <= n ? "driving" : "sidewalk") << l.id;
      }
      for (const double s : {0.0, 0.5 * r.length, r.length}) {
        EXPECT_NEAR(map.border_t(r.id, 0, n, s), n * o.lane_width_m, 1e-12);
        EXPECT_NEAR(map.border_t(r.id, 0, -n, s), -n * o.lane_width_m, 1e-12);
      }
      bool has_curve = false;
      for (const auto& g : r.geometry) has_curve |= g.kind != detail::Geometry::Kind::Line;
      EXPECT_EQ(has_curve, o.curved);
    } else {
      ++connecting;
      ASSERT_EQ(r.sections[0].lanes.size(), 1u);
      EXPECT_EQ(r.sections[0].lanes[0].id, along_sign);
      EXPECT_EQ(r.sections[0].lanes[0].type, "driving");
      EXPECT_NEAR(map.border_t(r.id, 0, along_sign, 0.5 * r.length), along_sign * o.lane_width_m, 1e-12);
      EXPECT_EQ(r.predecessor.type, "road");
      EXPECT_EQ(r.successor.type, "road");
    }
  }
  EXPECT_EQ(ordinary, counts.roads);
  EXPECT_EQ(connecting, counts.connecting_roads);

  // Curved grids use both arcs and arcLength paramPoly3 records.
  if (o.curved) {
    bool arc = false, poly = false;
    for (const RefRoad& r : map.roads()) {
      for (const auto& g : r.geometry) {
        arc |= r.junction == "-1" && g.kind == detail::Geometry::Kind::Arc;
        poly |= g.kind == detail::Geometry::Kind::ParamPoly3 && !g.normalized;
      }
    }
    EXPECT_TRUE(arc);
    EXPECT_EQ(poly, o.rows > 1);
  }

  // Reference lines are continuous between geometry records and span the road length.
  for (const RefRoad& r : map.roads()) {
    SCOPED_TRACE("road " + r.id);
    ASSERT_FALSE(r.geometry.empty());
    EXPECT_EQ(r.geometry.front().s, 0.0);
    for (std::size_t i = 0; i + 1 < r.geometry.size(); ++i) {
      const auto& g = r.geometry[i];
      const auto& next = r.geometry[i + 1];
      const Eigen::Vector3d end = detail::eval_geometry(g, g.length);
      EXPECT_NEAR(g.s + g.length, next.s, kGeomTol) << "record " << i;
      EXPECT_NEAR(end.x(), next.x, kGeomTol) << "record " << i;
      EXPECT_NEAR(end.y(), next.y, kGeomTol) << "record " << i;
      EXPECT_LT(angle_diff(end.z(), next.hdg), kGeomTol) << "record " << i;
    }
    EXPECT_NEAR(r.geometry.back().s + r.geometry.back().length, r.length, kGeomTol);
  }

  // Every declared link joins lane ends whose borders meet, with tangent headings.
  // Links: a connecting road's lane predecessor (the same endpoints as its junction
  // laneLink, so counted once) and its lane successor.
  EXPECT_EQ(map.links().size(), static_cast<std::size_t>(counts.junction_lane_links + counts.connecting_roads));
  for (const RefLink& l : map.links()) {
    SCOPED_TRACE("link " + l.road_a + ":" + std::to_string(l.lane_a) + " - " + l.road_b + ":" +
                 std::to_string(l.lane_b));
    const RefRoad& a = map.road(l.road_a);
    const RefRoad& b = map.road(l.road_b);
    EXPECT_NE(a.junction == "-1", b.junction == "-1");  // always ordinary road <-> connecting road
    const double sa = link_s(a, l.section_a, l.at_end_a);
    const double sb = link_s(b, l.section_b, l.at_end_b);
    const auto [ia, oa] = borders(map, l.road_a, l.section_a, l.lane_a, sa);
    const auto [ib, ob] = borders(map, l.road_b, l.section_b, l.lane_b, sb);
    const double same = std::max((ia - ib).norm(), (oa - ob).norm());
    const double crossed = std::max((ia - ob).norm(), (oa - ib).norm());
    EXPECT_LT(std::min(same, crossed), kBorderTol) << "same " << same << " crossed " << crossed;
    // Tangency: reference headings agree when an end meets a start, are opposite otherwise.
    const double ha = map.reference(l.road_a, sa).z();
    const double hb = map.reference(l.road_b, sb).z() + (l.at_end_a == l.at_end_b ? kPi : 0.0);
    EXPECT_LT(angle_diff(ha, hb), kGeomTol);
  }

  // Junction structure, and lane directions: incoming lanes drive into the
  // junction, outgoing lanes away from it.
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml.c_str()));
  const pugi::xml_node root = doc.child("OpenDRIVE");
  int junctions = 0, connections = 0, lane_links = 0;
  for (const pugi::xml_node j : root.children("junction")) {
    ++junctions;
    const std::string jid = j.attribute("id").as_string();
    for (const pugi::xml_node c : j.children("connection")) {
      ++connections;
      const RefRoad& in = map.road(c.attribute("incomingRoad").as_string());
      const RefRoad& conn = map.road(c.attribute("connectingRoad").as_string());
      SCOPED_TRACE("connecting road " + conn.id);
      EXPECT_EQ(conn.junction, jid);
      EXPECT_EQ(std::string(c.attribute("contactPoint").as_string()), "start");
      EXPECT_EQ(conn.predecessor.id, in.id);
      const bool in_end = in.successor.type == "junction" && in.successor.id == jid;
      EXPECT_TRUE(in_end || (in.predecessor.type == "junction" && in.predecessor.id == jid));
      EXPECT_EQ(conn.predecessor.contact, in_end ? "end" : "start");
      for (const pugi::xml_node ll : c.children("laneLink")) {
        ++lane_links;
        const int from = ll.attribute("from").as_int();
        EXPECT_EQ(ll.attribute("to").as_int(), along_sign);
        EXPECT_EQ(from * along_sign > 0, in_end) << "incoming lane " << from << " drives away from the junction";
        ASSERT_EQ(conn.lane_data[0][0].predecessors.size(), 1u);
        EXPECT_EQ(conn.lane_data[0][0].predecessors[0], from);
      }
      const RefRoad& out = map.road(conn.successor.id);
      const bool out_end = conn.successor.contact == "end";
      EXPECT_EQ(out_end ? out.successor.id : out.predecessor.id, jid);
      ASSERT_EQ(conn.lane_data[0][0].successors.size(), 1u);
      const int to = conn.lane_data[0][0].successors[0];
      EXPECT_EQ(to * along_sign > 0, !out_end) << "outgoing lane " << to << " drives into the junction";
      EXPECT_LE(std::abs(to), n);
    }
  }
  EXPECT_EQ(junctions, counts.junctions);
  EXPECT_EQ(connections, counts.connecting_roads);
  EXPECT_EQ(lane_links, counts.junction_lane_links);
  EXPECT_EQ(make_xodr_grid(o), xml);  // deterministic
}

INSTANTIATE_TEST_SUITE_P(Grids, XodrGridTest, ::testing::ValuesIn(grid_cases()),
                         [](const ::testing::TestParamInfo<GridCase>& param_info) { return param_info.param.name; });

TEST(XodrGrid, CountsByHand) {
  // 3x3, 2 lanes: 6 + 6 roads; corners 2 turns, edges 2 * (2 + 1) + 2, centre 4 * (2 + 2).
  XodrGridOptions a;
  a.rows = 3;
  a.cols = 3;
  const XodrGridCounts ca = xodr_grid_counts(a);
  EXPECT_EQ(ca.roads, 12);
  EXPECT_EQ(ca.junctions, 9);
  EXPECT_EQ(ca.connecting_roads, 4 * 2 + 4 * 8 + 16);
  EXPECT_EQ(ca.junction_lane_links, ca.connecting_roads);
  // 2x5, 3 lanes: 8 + 5 roads; 4 corners (2 each) and 6 T junctions (2 * 4 + 2 each).
  XodrGridOptions b;
  b.rows = 2;
  b.cols = 5;
  b.lanes_per_direction = 3;
  const XodrGridCounts cb = xodr_grid_counts(b);
  EXPECT_EQ(cb.roads, 13);
  EXPECT_EQ(cb.junctions, 10);
  EXPECT_EQ(cb.connecting_roads, 4 * 2 + 6 * 10);
  // 1x4: the two end intersections have one arm and get no junction.
  XodrGridOptions c;
  c.rows = 1;
  c.cols = 4;
  const XodrGridCounts cc = xodr_grid_counts(c);
  EXPECT_EQ(cc.roads, 3);
  EXPECT_EQ(cc.junctions, 2);
  EXPECT_EQ(cc.connecting_roads, 2 * 2 * 2);
}

TEST(XodrGrid, RejectsBadOptions) {
  auto bad = [](auto change) {
    XodrGridOptions o;
    change(o);
    return o;
  };
  EXPECT_THROW(make_xodr_grid(bad([](XodrGridOptions& o) { o.rows = o.cols = 1; })), std::invalid_argument);
  EXPECT_THROW(make_xodr_grid(bad([](XodrGridOptions& o) { o.lanes_per_direction = 0; })), std::invalid_argument);
  EXPECT_THROW(make_xodr_grid(bad([](XodrGridOptions& o) { o.junction_half_m = 8; })), std::invalid_argument);
  EXPECT_THROW(make_xodr_grid(bad([](XodrGridOptions& o) { o.block_m = 30; })), std::invalid_argument);
  EXPECT_THROW(xodr_grid_counts(bad([](XodrGridOptions& o) { o.lane_width_m = 0; })), std::invalid_argument);
}

TEST(XodrGrid, TownSizedGrids) {
  // Town10HD-like: 6 x 6 intersections, 90 m blocks, 2 lanes each way.
  struct Size {
    int rows, cols;
    double block;
  };
  for (const Size& size : {Size{6, 6, 90.0}, Size{10, 10, 120.0}, Size{20, 20, 120.0}}) {
    XodrGridOptions o;
    o.rows = size.rows;
    o.cols = size.cols;
    o.block_m = size.block;
    o.lanes_per_direction = 2;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string xml = make_xodr_grid(o);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const XodrGridCounts c = xodr_grid_counts(o);
    std::cout << "[ grid     ] " << o.rows << "x" << o.cols << " block " << o.block_m << " m: " << c.roads << " roads, "
              << c.junctions << " junctions, " << c.connecting_roads << " connecting roads, " << xml.size()
              << " bytes, generated in " << ms << " ms\n";
    EXPECT_GT(xml.size(), 0u);
    if (size.rows == 6) {
      const RefMap map = RefMap::load_text(xml);
      EXPECT_EQ(map.roads().size(), static_cast<std::size_t>(c.roads + c.connecting_roads));
      EXPECT_EQ(map.links().size(), static_cast<std::size_t>(c.junction_lane_links + c.connecting_roads));
    }
  }
}

}  // namespace
}  // namespace cooptraj::test::xodr
