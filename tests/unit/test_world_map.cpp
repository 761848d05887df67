// The server's world section: world.map takes a Lanelet2 .osm or an OpenDRIVE
// .xodr (map_placement, chord_tolerance), and load_world builds the model or
// fails with one clear error. Town01 from ../shared/data (skipped visibly when absent).

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "fusion_server_app.hpp"

namespace cooptraj::fusion {
namespace {

struct WorldFile {
  WorldSection world;
};
void bind(config::Node& node, WorldFile& f) { node.optional("world", f.world); }

const std::filesystem::path kTown01 = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "maps/opendrive/carla_Town01.xodr";

geodesy::MapFrameConfig los_angeles() {
  geodesy::MapFrameConfig frame;
  frame.kind = geodesy::MapFrameConfig::Kind::kUtm;
  frame.origin = {34.0689, -118.4452, 0.0};
  return frame;
}

TEST(WorldMap, PlacementAndToleranceAreReadFromTheWorldSection) {
  const WorldFile f = config::load_string<WorldFile>(
      "world:\n  map: town.xodr\n  map_placement: origin\n  chord_tolerance: 0.01\n", "test.yaml");
  EXPECT_EQ(f.world.placement, worldmodel::opendrive::Placement::kOrigin);
  EXPECT_DOUBLE_EQ(f.world.chord_tolerance_m, 0.01);
  EXPECT_THROW((void)config::load_string<WorldFile>("world:\n  map_placement: sideways\n", "test.yaml"), ConfigError);
  EXPECT_THROW((void)config::load_string<WorldFile>("world:\n  chord_tolerance: 0\n", "test.yaml"), ConfigError);
}

TEST(WorldMap, AnOpenDriveMapIsPlacedAtTheMapOriginOrByItsGeoReference) {
  if (!std::filesystem::exists(kTown01)) GTEST_SKIP() << "shared data absent: " << kTown01;
  std::ostringstream log;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log);
  spdlog::logger logger("test", sink);
  WorldSection section;
  section.map = kTown01;
  section.placement = worldmodel::opendrive::Placement::kOrigin;
  const World world = load_world(section, los_angeles(), logger);
  ASSERT_TRUE(world.model);
  EXPECT_EQ(world.model->map().lanelets.size(), 300u);
  EXPECT_NE(log.str().find("OpenDRIVE, 122 roads, 12 junctions; 300 lanelets"), std::string::npos) << log.str();
  // The file's x/y are the map's: a point in Town01's road 0 (x 348-385, heading west, lane -1 at y 0-4) is on it.
  const worldmodel::LaneQuery q = world.model->query(370.0, 1.8);
  EXPECT_TRUE(q.inside);

  // By its geoReference Town01 lies at 0 N 0 E, which a Los Angeles UTM frame cannot hold.
  section.placement = worldmodel::opendrive::Placement::kAuto;
  try {
    (void)load_world(section, los_angeles(), logger);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("carla_Town01.xodr"), std::string::npos) << what;
    EXPECT_NE(what.find("placement by origin"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace cooptraj::fusion
