// Loading Lanelet2 OSM text: primitives, bound orientation, projection, and
// malformed maps (strict errors name element, id and line; lenient lists them).

#include <gtest/gtest.h>

#include <sstream>

#include "test_fixtures.hpp"

namespace cooptraj::worldmodel {
namespace {

using testing::OsmText;

//  y=3   1 ------- 2        way 10 (left)
//  y=0   3 ------- 4        way 11 (right)
//        x=0       x=10     lanelet 100 drives +x; regulatory element 200 refers to way 12
std::string one_lanelet() {
  return OsmText()
      .node(1, 0, 3).node(2, 10, 3).node(3, 0, 0).node(4, 10, 0).node(5, 10, 0.5).node(6, 10, 2.5)
      .way(10, {1, 2}).way(11, {3, 4}).way(12, {5, 6}, {{"type", "stop_line"}})
      .raw("  <relation id=\"200\">\n    <member type=\"way\" role=\"ref_line\" ref=\"12\"/>\n"
           "    <tag k=\"type\" v=\"regulatory_element\"/>\n    <tag k=\"subtype\" v=\"traffic_sign\"/>\n"
           "  </relation>\n")
      .raw("  <relation id=\"100\">\n    <member type=\"way\" role=\"left\" ref=\"10\"/>\n"
           "    <member type=\"way\" role=\"right\" ref=\"11\"/>\n"
           "    <member type=\"relation\" role=\"regulatory_element\" ref=\"200\"/>\n"
           "    <tag k=\"type\" v=\"lanelet\"/>\n    <tag k=\"subtype\" v=\"road\"/>\n  </relation>\n")
      .raw("  <relation id=\"300\">\n    <member type=\"way\" role=\"outer\" ref=\"12\"/>\n"
           "    <tag k=\"type\" v=\"multipolygon\"/>\n    <tag k=\"subtype\" v=\"parking\"/>\n  </relation>\n")
      .str();
}

TEST(OsmLoading, ReadsPointsLineStringsLaneletsAreasAndRegulatoryElements) {
  const OsmLoadResult r = load_osm(std::string_view(one_lanelet()));
  EXPECT_EQ(r.nodes_in_file, 6U);
  EXPECT_EQ(r.ways_in_file, 3U);
  EXPECT_EQ(r.relations_in_file, 3U);
  EXPECT_EQ(r.lanelets_in_file, 1U);
  EXPECT_EQ(r.coordinates_used, OsmCoordinates::kLocalXY);
  ASSERT_EQ(r.map.lanelets.size(), 1U);
  ASSERT_EQ(r.map.areas.size(), 1U);
  ASSERT_EQ(r.map.regulatory_elements.size(), 1U);
  const Lanelet& l = r.map.lanelets[0];
  EXPECT_EQ(l.id, 100);
  EXPECT_EQ(r.map.line_strings[l.left].id, 10);
  EXPECT_EQ(r.map.line_strings[l.right].id, 11);
  EXPECT_FALSE(l.left_inverted);
  EXPECT_FALSE(l.right_inverted);
  ASSERT_EQ(l.regulatory_elements.size(), 1U);
  EXPECT_EQ(r.map.regulatory_elements[l.regulatory_elements[0]].id, 200);
  EXPECT_EQ(attribute_or(r.map.regulatory_elements[0].attributes, "subtype", ""), "traffic_sign");
  EXPECT_EQ(r.map.regulatory_elements[0].members.at(0).role, "ref_line");
  EXPECT_EQ(attribute_or(r.map.areas[0].attributes, "subtype", ""), "parking");
  const MapPoint& p2 = r.map.points[r.map.point_index(2).value()];
  EXPECT_DOUBLE_EQ(p2.x_m, 10.0);
  EXPECT_DOUBLE_EQ(p2.y_m, 3.0);
  EXPECT_FALSE(r.map.frame.has_value());  // local_x/local_y without mgrs_code and no frame
}

TEST(OsmLoading, AlignsABoundThatPointsAgainstTheDrivingDirection) {
  //  1 -> 2 (left, drawn +x)   4 <- 3 (right, drawn -x): Lanelet2 inverts the right one.
  const std::string text = OsmText().node(1, 0, 3).node(2, 10, 3).node(3, 10, 0).node(4, 0, 0)
                               .way(10, {1, 2}).way(11, {3, 4}).lanelet(100, 10, 11).str();
  const WorldModel model = testing::model_of(text);
  EXPECT_TRUE(model.map().lanelets[0].right_inverted);
  const LaneQuery q = model.query(2.0, 1.0);
  EXPECT_EQ(q.lanelet_id, 100);
  EXPECT_NEAR(q.s_m, 2.0, 1e-12);
  EXPECT_NEAR(q.d_m, 0.5, 1e-12);  // centre at y = 1.5, point 0.5 m to its right
}

TEST(OsmLoading, KeepsTheLeftBoundOnTheLeftWhenBothWaysDisagree) {
  // left way drawn -x at y=3, right way drawn +x at y=0: driving +x would put the
  // left bound on the left, so the left way is the one inverted.
  const std::string text = OsmText().node(1, 10, 3).node(2, 0, 3).node(3, 0, 0).node(4, 10, 0)
                               .way(10, {1, 2}).way(11, {3, 4}).lanelet(100, 10, 11).str();
  const WorldModel model = testing::model_of(text);
  EXPECT_TRUE(model.map().lanelets[0].left_inverted);
  EXPECT_FALSE(model.map().lanelets[0].right_inverted);
  EXPECT_NEAR(model.query(4.0, 1.5).s_m, 4.0, 1e-12);
}

TEST(OsmLoading, ProjectsLatLonWithTheConfiguredFrame) {
  geodesy::MapFrameConfig frame;
  frame.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  frame.origin = {49.0, 8.4, 100.0};
  const std::string text =
      "<osm><node id='1' lat='49.001' lon='8.401'><tag k='ele' v='101.5'/></node></osm>";
  OsmLoadOptions options;
  options.frame = frame;
  const OsmLoadResult r = load_osm(std::string_view(text), options);
  ASSERT_EQ(r.map.points.size(), 1U);
  const Eigen::Vector3d expected = geodesy::MapFrame(frame).to_map({49.001, 8.401, 101.5});
  EXPECT_DOUBLE_EQ(r.map.points[0].x_m, expected.x());
  EXPECT_DOUBLE_EQ(r.map.points[0].y_m, expected.y());
  EXPECT_DOUBLE_EQ(r.map.points[0].z_m, expected.z());
}

TEST(OsmLoading, DefaultFrameIsUtmAtTheFirstNode) {
  const std::string text =
      "<osm><node id='1' lat='49.0' lon='8.4'/><node id='2' lat='49.001' lon='8.4'/></osm>";
  const OsmLoadResult r = load_osm(std::string_view(text));
  ASSERT_TRUE(r.map.frame.has_value());
  EXPECT_EQ(r.map.frame->config().kind, geodesy::MapFrameConfig::Kind::kUtm);
  EXPECT_NEAR(r.map.points[0].x_m, 0.0, 1e-9);
  EXPECT_NEAR(r.map.points[0].y_m, 0.0, 1e-9);
  EXPECT_NEAR(r.map.points[1].y_m, 111.2, 0.2);  // 0.001 deg of latitude
}

TEST(OsmLoading, AnMgrsSquareFarOutsideItsZoneIsAMapProblemNamingTheNode) {
  // Zone 54 with the row letter of 84 deg north lands at 111 deg east: no
  // corner for the map frame (found by fuzz_osm: from_utm's own error escaped load_osm).
  const std::string text =
      "<osm><node id='1' lat='35.0' lon='139.0'><tag k='local_x' v='100.0'/><tag k='local_y' v='200.0'/>"
      "<tag k='mgrs_code' v='54XSU'/></node></osm>";
  try {
    (void)load_osm(std::string_view(text));
    ADD_FAILURE() << "strict loading accepted the square";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("node 1: mgrs_code '54XSU'"), std::string::npos) << e.what();
  }
  OsmLoadOptions lenient;
  lenient.lenient = true;
  const OsmLoadResult r = load_osm(std::string_view(text), lenient);
  ASSERT_EQ(r.problems.size(), 1U);
  EXPECT_NE(r.problems[0].to_string("<test>").find("54XSU"), std::string::npos);
}

struct Malformed {
  const char* name;
  std::string text;
  std::string expected;  // "<line>: <element> <id>: ..." fragment
};

std::vector<Malformed> malformed_maps() {
  const std::string nodes = "<osm>\n<node id='1' lat='49' lon='8.4'/>\n<node id='2' lat='49.0001' lon='8.4'/>\n"
                            "<node id='3' lat='49' lon='8.40005'/>\n<node id='4' lat='49.0001' lon='8.40005'/>\n";
  const std::string ways = "<way id='10'><nd ref='1'/><nd ref='2'/></way>\n<way id='11'><nd ref='3'/><nd ref='4'/></way>\n";
  return {
      {"MissingNode", nodes + "<way id='10'><nd ref='1'/><nd ref='99'/></way>\n</osm>",
       "<test>:6: way 10: references missing node 99"},
      {"DanglingBound", nodes + ways + "<relation id='100'>\n<member type='way' role='left' ref='10'/>\n"
       "<member type='way' role='right' ref='77'/><tag k='type' v='lanelet'/></relation>\n</osm>",
       "<test>:8: relation 100: member 'right' references missing way 77"},
      {"OneBound", nodes + ways + "<relation id='100'><member type='way' role='left' ref='10'/>"
       "<tag k='type' v='lanelet'/></relation>\n</osm>",
       "<test>:8: relation 100: lanelet has no right bound"},
      {"NonNumericLatitude", "<osm>\n\n<node id='5' lat='forty-nine' lon='8.4'/>\n</osm>",
       "<test>:3: node 5: lat 'forty-nine' / lon '8.4' missing or not numbers"},
      {"NonNumericLocalX", "<osm>\n<node id='5' lat='0' lon='0'><tag k='local_x' v='1,5'/>"
       "<tag k='local_y' v='2'/></node>\n</osm>",
       "<test>:2: node 5: local_x '1,5' / local_y '2' missing or not numbers"},
      {"DanglingRegulatoryElement", nodes + ways + "<relation id='100'><member type='way' role='left' ref='10'/>"
       "<member type='way' role='right' ref='11'/><member type='relation' role='regulatory_element' ref='555'/>"
       "<tag k='type' v='lanelet'/></relation>\n</osm>",
       "<test>:8: relation 100: references missing regulatory element 555"},
      {"RegulatoryElementMissingMember", nodes + "\n<relation id='200'><member type='node' role='refers' ref='42'/>"
       "<tag k='type' v='regulatory_element'/></relation>\n</osm>",
       "<test>:7: relation 200: regulatory element member (role 'refers') references missing node 42"},
      {"NonIntegerId", "<osm>\n<node id='x1' lat='0' lon='0'/>\n</osm>", "<test>:2: node: id 'x1' is not an integer"},
      {"DuplicateNode", nodes + "<node id='4' lat='49.0001' lon='8.40005'/>\n</osm>", "<test>:6: node 4: duplicate node id"},
  };
}

TEST(OsmLoading, StrictLoadingNamesElementIdAndLineForEachMalformedMap) {
  for (const Malformed& m : malformed_maps()) {
    SCOPED_TRACE(m.name);
    OsmLoadOptions options;
    options.source_name = "<test>";
    try {
      (void)load_osm(std::string_view(m.text), options);
      ADD_FAILURE() << "no error";
    } catch (const MapError& e) {
      EXPECT_EQ(std::string(e.what()), m.expected);
    }
  }
}

TEST(OsmLoading, LenientLoadingListsProblemsAndLoadsTheRest) {
  for (const Malformed& m : malformed_maps()) {
    SCOPED_TRACE(m.name);
    OsmLoadOptions options;
    options.source_name = "<test>";
    options.lenient = true;
    const OsmLoadResult r = load_osm(std::string_view(m.text), options);
    ASSERT_EQ(r.problems.size(), 1U);
    EXPECT_EQ(r.problems[0].to_string("<test>"), m.expected);
    EXPECT_LE(r.map.lanelets.size(), r.lanelets_in_file);
  }
  // The dangling regulatory element reference is dropped, the lanelet kept.
  OsmLoadOptions options;
  options.lenient = true;
  const OsmLoadResult r = load_osm(std::string_view(malformed_maps()[5].text), options);
  ASSERT_EQ(r.map.lanelets.size(), 1U);
  EXPECT_TRUE(r.map.lanelets[0].regulatory_elements.empty());
}

TEST(OsmLoading, UnreadableXmlIsAnErrorInBothModes) {
  for (const bool lenient : {false, true}) {
    OsmLoadOptions options;
    options.lenient = lenient;
    options.source_name = "bad.osm";
    try {
      (void)load_osm(std::string_view("<osm>\n<node id='1'\n"), options);
      ADD_FAILURE() << "no error";
    } catch (const MapError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.osm:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a readable XML document"), std::string::npos) << e.what();
    }
  }
}

TEST(OsmLoading, ReadsFromAStream) {
  std::istringstream in(one_lanelet());
  EXPECT_EQ(load_osm(in).map.lanelets.size(), 1U);
}

}  // namespace
}  // namespace cooptraj::worldmodel
