// Real Lanelet2 maps from ../shared/data/maps/lanelet2 (skipped visibly when absent):
// Karlsruhe's mapping_example.osm (371 lanelets, intersections, areas), its
// routing-graph debug export, and Autoware's local_x/local_y test map.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <sstream>
#include <map>
#include <random>
#include <set>

#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

/// Independent count: <relation> blocks with a type=lanelet tag, by plain text search.
std::size_t count_lanelet_relations(const std::string& text) {
  std::size_t count = 0;
  for (std::size_t at = text.find("<relation"); at != std::string::npos; at = text.find("<relation", at + 1)) {
    const std::size_t end = text.find("</relation>", at);
    const std::string block = text.substr(at, end - at);
    if (block.find("k='type' v='lanelet'") != std::string::npos ||
        block.find("k=\"type\" v=\"lanelet\"") != std::string::npos) {
      ++count;
    }
  }
  return count;
}

#define SKIP_IF_EMPTY(text, name) \
  if ((text).empty()) GTEST_SKIP() << "shared data absent: " << COOPTRAJ_SHARED_DATA_DIR << "/" << (name)

TEST(RealMaps, MappingExampleLoadsEveryLanelet) {
  const std::string name = "maps/lanelet2/mapping_example.osm";
  const std::string text = testing::read_shared(name);
  SKIP_IF_EMPTY(text, name);
  OsmLoadOptions options;
  options.source_name = name;
  const OsmLoadResult r = load_osm(std::string_view(text), options);  // strict: no problem tolerated
  const std::size_t expected = count_lanelet_relations(text);
  EXPECT_EQ(expected, 371U);
  EXPECT_EQ(r.lanelets_in_file, expected);
  EXPECT_EQ(r.map.lanelets.size(), expected);
  EXPECT_EQ(r.map.regulatory_elements.size(), 9U);
  EXPECT_EQ(r.map.areas.size(), 76U);
  EXPECT_EQ(r.map.points.size(), r.nodes_in_file);
  EXPECT_EQ(r.map.line_strings.size(), r.ways_in_file);
  std::size_t lanelets_with_regelems = 0;
  for (const Lanelet& l : r.map.lanelets) lanelets_with_regelems += l.regulatory_elements.empty() ? 0 : 1;
  EXPECT_GT(lanelets_with_regelems, 0U);
}

TEST(RealMaps, MappingExampleCenterlinePointsHaveZeroCrosstrackAndIncreasingDowntrack) {
  const std::string name = "maps/lanelet2/mapping_example.osm";
  const std::string text = testing::read_shared(name);
  SKIP_IF_EMPTY(text, name);
  const WorldModel model(load_osm(std::string_view(text)).map);
  double worst_d = 0;
  std::size_t points = 0, decreasing = 0, query_same = 0, query_road_points = 0, query_inside = 0;
  for (std::size_t i = 0; i < model.map().lanelets.size(); ++i) {
    const LaneletGeometry& g = model.geometry(i);
    double last_s = -1;
    for (std::size_t k = 0; k + 1 < g.centre.size(); ++k) {
      for (const double f : {0.0, 0.25, 0.5, 0.75}) {
        const Eigen::Vector2d p = g.centre[k] + f * (g.centre[k + 1] - g.centre[k]);
        const FrenetPoint fp = model.frenet_in_lanelet(i, p.x(), p.y());
        worst_d = std::max(worst_d, std::abs(fp.d_m));
        if (!(fp.s_m > last_s)) ++decreasing;
        last_s = fp.s_m;
        ++points;
        if (model.is_road(i)) {
          const LaneQuery q = model.query(p.x(), p.y(), fp.heading_rad);
          ++query_road_points;
          query_same += q.lanelet_id == model.map().lanelets[i].id ? 1 : 0;
          query_inside += q.on_road ? 1 : 0;
        }
      }
    }
  }
  std::cout << "[mapping_example] " << points << " centerline points: max |d| " << worst_d * 1e3
            << " mm, non-increasing s " << decreasing << "; point query on road lanelets: " << query_same << " / "
            << query_road_points << " give the same lanelet (others: overlapping lanelets), " << query_inside
            << " on road\n";
  EXPECT_LT(worst_d, 1e-3);
  EXPECT_EQ(decreasing, 0U);
  EXPECT_EQ(query_inside, query_road_points);
}

TEST(RealMaps, MappingExampleIndexedQueryEqualsLinearScan) {
  const std::string name = "maps/lanelet2/mapping_example.osm";
  const std::string text = testing::read_shared(name);
  SKIP_IF_EMPTY(text, name);
  const WorldModel model(load_osm(std::string_view(text)).map);
  Eigen::Vector2d lo = model.geometry(0).min, hi = model.geometry(0).max;
  for (std::size_t i = 0; i < model.map().lanelets.size(); ++i) {
    lo = lo.cwiseMin(model.geometry(i).min);
    hi = hi.cwiseMax(model.geometry(i).max);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(lo.x(), hi.x()), y(lo.y(), hi.y()), h(-3.2, 3.2);
  for (int i = 0; i < 20000; ++i) {
    const double px = x(rng), py = y(rng), heading = h(rng);
    const LaneQuery a = model.query(px, py, heading);
    const LaneQuery b = model.query_linear_scan(px, py, heading);
    ASSERT_EQ(a.lanelet_id, b.lanelet_id) << px << ", " << py;
    ASSERT_EQ(a.on_road, b.on_road);
  }
}

TEST(RealMaps, SuccessorsAgreeWithLanelet2RoutingGraphExport) {
  const std::string map_name = "maps/lanelet2/mapping_example.osm";
  const std::string debug_name = "maps/lanelet2/mapping_example-debug.osm";
  const std::string text = testing::read_shared(map_name);
  const std::string debug = testing::read_shared(debug_name);
  SKIP_IF_EMPTY(text, map_name);
  SKIP_IF_EMPTY(debug, debug_name);
  const WorldModel model(load_osm(std::string_view(text)).map);
  // The debug export (Lanelet2's routing graph as OSM): one node per vertex (id = lanelet
  // id), one two-node way per edge tagged relation=Successor|Left|Right|Merging|Diverging.
  // Its node order does not give the edge direction reliably (some Successor edges of
  // one-way lanelets point against their bounds), so edges are compared undirected.
  const OsmLoadResult graph = load_osm(std::string_view(debug));
  std::set<std::pair<Id, Id>> edges, successor_edges, lane_change_edges;
  std::set<Id> vertices;
  for (const MapPoint& p : graph.map.points) vertices.insert(p.id);
  for (const LineString& edge : graph.map.line_strings) {
    if (edge.points.size() != 2) continue;
    const Id a = graph.map.points[edge.points[0]].id, b = graph.map.points[edge.points[1]].id;
    const auto key = std::minmax(a, b);
    edges.insert(key);
    const std::string relation = attribute_or(edge.attributes, "relation", "");
    if (relation == "Successor") successor_edges.insert(key);
    if (relation == "Left" || relation == "Right") lane_change_edges.insert(key);
  }
  // Precision: every successor / lane-change neighbour we find is an edge of Lanelet2's graph.
  std::size_t ours = 0, ours_in_graph = 0, changes = 0, changes_in_graph = 0;
  std::set<std::pair<Id, Id>> our_successors;
  for (std::size_t i = 0; i < model.map().lanelets.size(); ++i) {
    const Id a = model.map().lanelets[i].id;
    if (vertices.count(a) == 0) continue;
    for (const std::uint32_t j : model.successors(i)) {
      const Id b = model.map().lanelets[j].id;
      if (vertices.count(b) == 0) continue;
      ++ours;
      ours_in_graph += edges.count(std::minmax(a, b));
      our_successors.insert(std::minmax(a, b));
    }
    for (const RoutingEdge& e : model.routing_edges(i)) {
      if (e.kind == RoutingEdge::Kind::kSuccessor) continue;
      ++changes;
      changes_in_graph += lane_change_edges.count(std::minmax(a, model.map().lanelets[e.to].id));
    }
  }
  // Recall: Successor edges of the export that we also find (undirected).
  std::size_t recalled = 0;
  for (const auto& e : successor_edges) recalled += our_successors.count(e);
  std::cout << "[mapping_example vs Lanelet2 routing graph export] our successors in the graph " << ours_in_graph
            << " / " << ours << ", our lane changes in the graph " << changes_in_graph << " / " << changes
            << ", export Successor edges we find " << recalled << " / " << successor_edges.size() << "\n";
  // Measured: 282 / 291 and 215 / 242. The rest involve bidirectional (one_way=no) lanelets,
  // which Lanelet2 routes in both directions and we only in their bounds' direction, and
  // edges the export labels Successor between lanelets that only share their start points.
  // Lane changes (106 / 152) differ by rule: we allow them over any dashed or virtual line.
  EXPECT_GT(ours, 250U);
  EXPECT_GE(static_cast<double>(ours_in_graph), 0.95 * static_cast<double>(ours));
  EXPECT_GE(static_cast<double>(recalled), 0.85 * static_cast<double>(successor_edges.size()));
}

TEST(RealMaps, AutowareLocalCoordinatesAgreeWithLatLon) {
  const std::string name = "maps/lanelet2/autoware_map_loader_test_map.osm";
  const std::string text = testing::read_shared(name);
  SKIP_IF_EMPTY(text, name);
  const OsmLoadResult local = load_osm(std::string_view(text));
  ASSERT_EQ(local.coordinates_used, OsmCoordinates::kLocalXY);
  ASSERT_TRUE(local.map.frame.has_value());  // UTM 54 with the grid square's corner subtracted
  EXPECT_EQ(local.map.frame->utm_zone(), 54);
  OsmLoadOptions latlon;
  latlon.coordinates = OsmCoordinates::kLatLon;
  latlon.frame = local.map.frame->config();
  const OsmLoadResult geo = load_osm(std::string_view(text), latlon);
  ASSERT_EQ(geo.map.points.size(), local.map.points.size());
  double worst = 0;
  for (std::size_t i = 0; i < local.map.points.size(); ++i) {
    // Own frame: map x/y are local_x/local_y (corner subtracted again to ~1e-9 m).
    worst = std::max({worst, std::abs(local.map.points[i].x_m - geo.map.points[i].x_m),
                      std::abs(local.map.points[i].y_m - geo.map.points[i].y_m)});
  }
  EXPECT_NEAR(local.map.points[0].x_m, 89747.3792, 1e-6);
  EXPECT_NEAR(local.map.points[0].y_m, 43100.1597, 1e-6);
  EXPECT_NEAR(local.map.points[0].z_m, 12.149, 1e-9);
  std::cout << "[autoware test map] local_x/local_y vs projected lat/lon: max difference " << worst * 1e3 << " mm\n";
  EXPECT_LT(worst, 0.01);
  const WorldModel model(local.map);
  ASSERT_EQ(model.map().lanelets.size(), 4U);
  const std::size_t l16 = testing::index_of(model, 16), l25 = testing::index_of(model, 25);
  const std::size_t l215 = testing::index_of(model, 215), l216 = testing::index_of(model, 216);
  EXPECT_EQ(model.successors(l16), std::vector<std::uint32_t>{static_cast<std::uint32_t>(l25)});
  EXPECT_EQ(model.successors(l215), std::vector<std::uint32_t>{static_cast<std::uint32_t>(l216)});
  EXPECT_EQ(model.right_neighbour(l16), l215);
  EXPECT_EQ(model.lane_id(l16), 1);
  EXPECT_EQ(model.lane_id(l216), 2);
  EXPECT_EQ(model.total_lanes(l25), 2);
}

}  // namespace
}  // namespace cooptraj::worldmodel
