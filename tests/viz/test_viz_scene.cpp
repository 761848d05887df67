// The live view's Foxglove messages: tracks as cubes with their ids, agents as
// arrows, the map as line strips, and the channel list.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "viz_scene.hpp"

namespace cooptraj::fusion::viz {
namespace {

TEST(VizScene, TracksAreCubesWithTheirIdsReplacingThePreviousTick) {
  output::OutputRow r;
  r.id = 42;
  r.pos_x_sv_m = 10;
  r.pos_y_sv_m = -3;
  r.heading_sv_m_deg = 90;
  r.dim_x_sv = 4.5;
  r.dim_y_sv = 1.9;
  r.dim_z_sv = 1.5;
  const auto j = nlohmann::json::parse(tracks_scene({r}, 1'500'000'000));
  EXPECT_EQ(j["deletions"][0]["type"], 1) << "ALL: the previous tick's boxes go";
  ASSERT_EQ(j["entities"].size(), 1u);
  const auto& e = j["entities"][0];
  EXPECT_EQ(e["id"], "track/42");
  EXPECT_EQ(e["frame_id"], "map");
  EXPECT_EQ(e["timestamp"]["sec"], 1);
  EXPECT_EQ(e["timestamp"]["nsec"], 500'000'000);
  const auto& c = e["cubes"][0];
  EXPECT_DOUBLE_EQ(c["pose"]["position"]["x"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(c["size"]["x"].get<double>(), 4.5);
  EXPECT_NEAR(c["pose"]["orientation"]["z"].get<double>(), std::sin(M_PI / 4), 1e-12);  // yaw 90 deg
  EXPECT_EQ(e["texts"][0]["text"], "42");
}

TEST(VizScene, AgentsAreArrowsAndTheMapIsLineStrips) {
  const auto a = nlohmann::json::parse(agents_scene({{"cav1", {1, 2, 0, 0.5}}}, 7));
  ASSERT_EQ(a["entities"].size(), 1u);
  EXPECT_EQ(a["entities"][0]["id"], "agent/cav1");
  EXPECT_NEAR(a["entities"][0]["arrows"][0]["pose"]["orientation"]["w"].get<double>(), std::cos(0.25), 1e-12);

  worldmodel::LaneletMap map;
  map.points = {{1, 0, 0, 0, {}}, {2, 10, 0, 0, {}}, {3, 20, 1, 0, {}}};
  map.line_strings = {{10, {0, 1, 2}, {{"type", "road_border"}}}, {11, {0, 1}, {{"type", "line_thin"}}}};
  const auto m = nlohmann::json::parse(map_scene(map, 7));
  const auto& lines = m["entities"][0]["lines"];
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["type"], 0) << "LINE_STRIP";
  EXPECT_EQ(lines[0]["points"].size(), 3u);
  EXPECT_DOUBLE_EQ(lines[0]["points"][2]["y"].get<double>(), 1.0);
  EXPECT_GT(lines[0]["thickness"].get<double>(), lines[1]["thickness"].get<double>()) << "borders drawn bolder";
}

TEST(VizScene, ChannelsAreUniqueAndTheMapIsLatched) {
  std::set<std::uint32_t> ids;
  for (const VizChannel& c : channels()) {
    EXPECT_TRUE(ids.insert(c.id).second) << c.topic;
    EXPECT_FALSE(nlohmann::json::parse(c.schema).empty()) << c.topic;
    EXPECT_EQ(c.latched, c.id == kMapChannel || c.id == kStatusChannel) << c.topic;
  }
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_NE(page_html().find("foxglove.websocket.v1"), std::string::npos);
}

}  // namespace
}  // namespace cooptraj::fusion::viz
