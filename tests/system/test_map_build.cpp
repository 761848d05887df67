// System test of `fusion_server map build` and `map eval`: cooptraj-sim writes a short drive with a GNSS outage,
// the real cooptraj-tools builds cav1's point-cloud map from it and scores it against the simulator's truth.

#include <gtest/gtest.h>

#include <cstdlib>

#include <chrono>
#include <cmath>
#include <optional>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/hdmap/trajectory_file.hpp"
#include "process.hpp"
#include "text_file.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::Process;
using testing::read_text;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kConfig = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/config/";

class MapBuildTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("cooptraj_map_build_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 12 s; cav1's GNSS/INS is silent from 6 s to 8 s.
    Process sim(kBin + "cooptraj-sim",
                {"--scenario", "default", "--duration", "12", "--seed", "3", "--out", (dir_ / "sim").string(), "--quiet",
                 "--set", "agents[0].gnss.degradation={outages: [{start_s: 6, end_s: 8}]}"},
                (dir_ / "sim.log").string());
    sim_ok_ = sim.wait(milliseconds(60000)) == 0;
    if (!sim_ok_) return;
    Process build(kBin + "cooptraj-tools",
                  {"map", "build", "-c", kConfig + "sim_cav1.yaml", "--set", "source.data_dir=" + (dir_ / "sim").string(),
                   "--out", (dir_ / "map").string()},
                  (dir_ / "build.log").string());
    build_rc_ = build.wait(milliseconds(120000));
  }
  static void TearDownTestSuite() {
    if (!std::getenv("COOPTRAJ_KEEP_TEST_DIR")) fs::remove_all(dir_);
  }
  void SetUp() override {
    ASSERT_TRUE(sim_ok_) << read_text(dir_ / "sim.log");
    ASSERT_EQ(build_rc_, 0) << read_text(dir_ / "build.log");
  }

  static inline fs::path dir_;
  static inline bool sim_ok_ = false;
  static inline int build_rc_ = -1;
};

TEST_F(MapBuildTest, WritesTheMapTilesTrajectoryAndReport) {
  const fs::path map = dir_ / "map";
  const auto report = nlohmann::json::parse(read_text(map / "report.json"));
  EXPECT_EQ(report["agent"], "cav1");
  EXPECT_GE(report["rotations"].get<int>(), 115);
  // The path the simulator drove, and a keyframe each 5 m of it (the first scan past 5 m: ~5 m plus half a scan).
  std::ifstream truth(dir_ / "sim" / "truth_agents.csv");
  double path_m = 0;
  std::optional<std::pair<double, double>> last;
  for (std::string line; std::getline(truth, line);) {
    if (line.rfind("cav1,", 0) != 0) continue;
    std::stringstream cells(line);
    std::string agent, time, x, y;
    std::getline(cells, agent, ',');
    std::getline(cells, time, ',');
    std::getline(cells, x, ',');
    std::getline(cells, y, ',');
    const std::pair<double, double> p{std::stod(x), std::stod(y)};
    if (last) path_m += std::hypot(p.first - last->first, p.second - last->second);
    last = p;
  }
  ASSERT_GT(path_m, 100.0);
  EXPECT_NEAR(report["travelled_m"].get<double>(), path_m, 0.01 * path_m);
  const double step_m = path_m / report["rows"].get<double>();
  EXPECT_GE(report["keyframes"].get<double>(), path_m / (5.0 + step_m));
  EXPECT_LE(report["keyframes"].get<double>(), path_m / 5.0 + 1);
  EXPECT_GT(report["points"]["in_detected_boxes"].get<std::uint64_t>(), 0U);
  // The outage: about 20 rows without a fix, bridged on odometry, in one run.
  ASSERT_EQ(report["rows_without_gnss"].size(), 1U) << report.dump(2);
  EXPECT_NEAR(report["rows_without_gnss"][0][0].get<double>(), 6.0, 0.3);
  EXPECT_NEAR(report["rows_without_gnss"][0][1].get<double>(), 8.0, 0.3);
  EXPECT_NEAR(report["sources"]["odometry_only"].get<double>(), 20, 3);

  // The tiles, the metadata and the whole map agree.
  std::uint64_t tile_points = 0;
  std::size_t tiles = 0;
  for (const auto& e : fs::directory_iterator(map / "pointcloud_map")) {
    if (e.path().extension() != ".pcd") continue;
    std::ifstream in(e.path(), std::ios::binary);
    const auto points = hdmap::read_pcd(in);
    ASSERT_TRUE(points) << e.path();
    tile_points += points->size();
    ++tiles;
    EXPECT_NE(read_text(map / "pointcloud_map" / "pointcloud_map_metadata.yaml").find(e.path().filename().string()),
              std::string::npos);
  }
  EXPECT_EQ(tiles, report["tiles"].get<std::size_t>());
  std::ifstream whole(map / "pointcloud_map.pcd", std::ios::binary);
  const auto all = hdmap::read_pcd(whole);
  ASSERT_TRUE(all);
  EXPECT_EQ(all->size(), tile_points);
  EXPECT_EQ(all->size(), report["points"]["map"].get<std::uint64_t>());
  EXPECT_NE(read_text(map / "map_projector_info.yaml").find("projector_type: LocalCartesian"), std::string::npos);

  std::ifstream trajectory(map / "trajectory.csv");
  const auto rows = hdmap::read_trajectory_csv(trajectory, "trajectory.csv");
  ASSERT_TRUE(rows) << rows.status().to_string();
  EXPECT_EQ(rows->size(), report["rows"].get<std::size_t>());
  EXPECT_TRUE(fs::exists(map / "map_bev.png"));
  EXPECT_NE(read_text(map / "report.html").find("<svg"), std::string::npos);
}

TEST_F(MapBuildTest, MapEvalScoresTheBuildAgainstTheTruth) {
  Process eval(kBin + "cooptraj-tools",
               {"map", "eval", "--map", (dir_ / "map").string(), "--sim", (dir_ / "sim").string()},
               (dir_ / "eval.log").string());
  ASSERT_EQ(eval.wait(milliseconds(60000)), 0) << read_text(dir_ / "eval.log");
  const auto j = nlohmann::json::parse(read_text(dir_ / "map" / "eval.json"));
  // Outside the outage RTK fixes (2 cm) carry the fused pose; through the 2 s outage the odometry (NDT with the
  // CAN speed and yaw rate) does.
  const auto& fused = j["trajectory"]["fused"];
  EXPECT_LT(fused["clear_horizontal_rmse_m"].get<double>(), 0.10) << j.dump(2);
  EXPECT_GT(fused["outage_rows"].get<int>(), 15);
  EXPECT_LT(fused["outage_horizontal_rmse_m"].get<double>(), 0.30) << j.dump(2);
  EXPECT_LT(fused["yaw_rmse_deg"].get<double>(), 0.2) << j.dump(2);
  EXPECT_GT(j["map"]["points"].get<std::uint64_t>(), 100000U);
}

TEST_F(MapBuildTest, ARoadsideUnitWithoutGnssMapsFromItsSurveyedPoseAndSaysItDidNotMove) {
  Process build(kBin + "cooptraj-tools",
                {"map", "build", "-c", kConfig + "sim_rsu.yaml", "--set", "source.data_dir=" + (dir_ / "sim").string(),
                 "--out", (dir_ / "rsu_map").string()},
                (dir_ / "rsu.log").string());
  ASSERT_EQ(build.wait(milliseconds(120000)), 0) << read_text(dir_ / "rsu.log");
  const auto report = nlohmann::json::parse(read_text(dir_ / "rsu_map" / "report.json"));
  EXPECT_FALSE(report["gnss"]["available"].get<bool>());
  EXPECT_EQ(report["sources"]["odometry_only"], report["rows"]);
  EXPECT_EQ(report["keyframes"], 1);
  EXPECT_LT(report["reach_m"].get<double>(), 1.0);
  const std::string warnings = report["warnings"].dump();
  EXPECT_NE(warnings.find("no GNSS"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("no motion"), std::string::npos) << warnings;
  EXPECT_NE(read_text(dir_ / "rsu.log").find("warning: no motion"), std::string::npos);
  // Placed at its surveyed pose: its map is where the simulator's is (eval against the truth's static world).
  Process eval(kBin + "cooptraj-tools",
               {"map", "eval", "--map", (dir_ / "rsu_map").string(), "--sim", (dir_ / "sim").string()},
               (dir_ / "rsu_eval.log").string());
  ASSERT_EQ(eval.wait(milliseconds(60000)), 0) << read_text(dir_ / "rsu_eval.log");
  const auto j = nlohmann::json::parse(read_text(dir_ / "rsu_map" / "eval.json"));
  // A pole does not move, but scan matching against passing traffic jitters by centimetres.
  EXPECT_LT(j["trajectory"]["fused"]["horizontal_rmse_m"].get<double>(), 0.15) << j.dump(2);
  EXPECT_GT(j["map"]["within_tolerance_share"].get<double>(), 0.3) << j.dump(2);
}

TEST_F(MapBuildTest, ADamagedLidarRecordIsPassedOverAndACutFileIsReported) {
  // The drive's LiDAR capture with one record header overwritten a third of the way in (the reader
  // passes over it) and the file cut inside its last record (the end of the data: reported).
  const fs::path corrupt = dir_ / "corrupt.pcap";
  fs::copy_file(dir_ / "sim" / "cav1" / "lidar.pcap", corrupt, fs::copy_options::overwrite_existing);
  const auto records = static_cast<std::int64_t>((fs::file_size(corrupt) - 24) / (16 + 1248));
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(24 + records / 3 * (16 + 1248) + 8);
    const char garbage[4] = {'\xff', '\xff', '\xff', '\x7f'};
    f.write(garbage, 4);
  }
  fs::resize_file(corrupt, fs::file_size(corrupt) - 100);
  Process build(kBin + "cooptraj-tools",
                {"map", "build", "-c", kConfig + "sim_cav1.yaml", "--set", "source.data_dir=" + (dir_ / "sim").string(),
                 "--set", "lidar.path=" + corrupt.string(), "--out", (dir_ / "corrupt_map").string()},
                (dir_ / "corrupt.log").string());
  ASSERT_EQ(build.wait(milliseconds(120000)), 0) << read_text(dir_ / "corrupt.log");
  EXPECT_NE(read_text(dir_ / "corrupt.log").find("lidar: 1 damaged records in pcap"), std::string::npos)
      << read_text(dir_ / "corrupt.log");
  const auto report = nlohmann::json::parse(read_text(dir_ / "corrupt_map" / "report.json"));
  EXPECT_NE(report["warnings"].dump().find("reading stopped after"), std::string::npos) << report["warnings"].dump();
  const auto whole = nlohmann::json::parse(read_text(dir_ / "map" / "report.json"));
  EXPECT_NEAR(report["rotations"].get<double>(), whole["rotations"].get<double>(), 1.0);
  EXPECT_GT(report["points"]["map"].get<std::uint64_t>(), 0U);
}

// Needs no drive: ctest runs each test in a process of its own, where the
// fixture above would simulate and map one first.
TEST(MapBuildCli, AMissingAgentConfigIsOneErrorNamingIt) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_map_build_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Process build(kBin + "cooptraj-tools", {"map", "build", "-c", (dir / "nope.yaml").string(), "--out", (dir / "x").string()},
                (dir / "nope.log").string());
  EXPECT_NE(build.wait(milliseconds(30000)), 0);
  EXPECT_NE(read_text(dir / "nope.log").find("nope.yaml"), std::string::npos) << read_text(dir / "nope.log");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cooptraj
