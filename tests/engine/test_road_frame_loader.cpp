// `postprocess --map`: a Lanelet2 file through the world model into the
// post-processing road frame, in the table's map frame.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/osm.hpp"
#include "road_frame_loader.hpp"

namespace cooptraj::fusion {
namespace {

TEST(RoadFrameLoader, GeneratedFreewayFileGivesLanesAndFrenetInTheTablesFrame) {
  sim::FreewaySpec spec;
  spec.on_ramp = false;
  const sim::FreewayMap freeway = sim::make_freeway_map(spec);
  geodesy::MapFrameConfig frame_config;
  frame_config.origin = {34.0689, -118.4452, 0.0};
  const geodesy::MapFrame frame(frame_config);
  const auto path = std::filesystem::temp_directory_path() / "cooptraj_road_frame_loader.osm";
  {
    std::ofstream out(path);
    worldmodel::write_osm(freeway.map, out, frame);
  }
  const auto road = load_road_frame(path, frame_config);
  const sim::FreewayGeometry geometry(spec);
  const auto p = geometry.at(250.0, geometry.lane_centre_offset_m(2));
  const auto f = road->to_frenet(p.x_m, p.y_m, p.heading_rad);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->lane_id, 2);
  EXPECT_EQ(f->total_lanes, 3);
  EXPECT_NEAR(f->d_m, 0.0, 0.01);
  EXPECT_NEAR(f->s_m, geometry.offset_arc_length_m(250.0, geometry.lane_centre_offset_m(2)), 0.05);
  EXPECT_FALSE(road->to_frenet(p.x_m + 500.0, p.y_m + 500.0, 0.0).has_value());
  std::filesystem::remove(path);
}

TEST(RoadFrameLoader, MissingFileIsOneErrorNamingIt) {
  try {
    (void)load_road_frame("/nonexistent/map.osm");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/map.osm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cooptraj::fusion
