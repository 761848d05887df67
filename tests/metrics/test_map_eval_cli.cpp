// `cooptraj-tools map eval` end to end: the test writes a tiny map build folder
// and a tiny cooptraj-sim folder, runs the real binary and reads its JSON.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/hdmap/trajectory_file.hpp"
#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using cooptraj::TimestampNs;

const std::string kTools = std::string(COOPTRAJ_BINARY_DIR) + "/bin/cooptraj-tools";
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;
constexpr double kClockOffsetS = 0.25;

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

class MapEvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            fmt::format("cooptraj_map_eval_{}_{}", ::getpid(), ::testing::UnitTest::GetInstance()->random_seed());
    fs::remove_all(root_);
    fs::create_directories(map_ = root_ / "map");
    fs::create_directories(sim_ = root_ / "sim");
    // The drive: cav1 (vehicle 5) along +x at 10 m/s on flat ground for 20 s; GNSS out from 5 s to 8 s.
    write(sim_ / "manifest.yaml", fmt::format("start_time_ns: {}\nagents:\n  - id: cav1\n    vehicle_id: 5\n"
                                              "    clock_offset_s: {}\n    gnss:\n      outages: [[5, 8]]\n",
                                              kT0, kClockOffsetS));
    std::string agents = "agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s\n";
    std::string vehicles = "id,time,x_m,y_m,z_m,heading_deg,speed,length,width,height,class,visible_by,agent\n";
    for (int k = 0; k <= 200; ++k) {
      const TimestampNs t = kT0 + k * 100'000'000LL;
      agents += fmt::format("cav1,{},{},0,0,0,0,0,10,{}\n", cooptraj::csv_time(t), k * 1.0, kClockOffsetS);
      vehicles += fmt::format("5,{},{},0,0.75,0,10,4,2,1.5,car,,cav1\n", cooptraj::csv_time(t), k * 1.0 + 1.5);
    }
    write(sim_ / "truth_agents.csv", agents);
    write(sim_ / "truth_vehicles.csv", vehicles);
    write(sim_ / "clutter.csv", "id,kind,x_m,y_m,z_m,heading_deg,length,width,height\n"
                                "1000000,building,100,20,2,0,10,4,4\n");
    std::string ground = "u_m,x_m,y_m,z_m\n";
    for (int u = 0; u <= 300; ++u) ground += fmt::format("{}.0,{},0,0\n", u, u);
    write(sim_ / "ground_profile.csv", ground);

    // The map build: fused 0.1 m to the left of the truth; GNSS missing in the outage.
    std::string trajectory = cooptraj::hdmap::trajectory_csv_header() + "\n";
    for (int k = 0; k < 190; ++k) {
      const TimestampNs true_ns = kT0 + k * 100'000'000LL;
      cooptraj::hdmap::TrajectoryRow r;
      r.time_ns = true_ns + static_cast<TimestampNs>(kClockOffsetS * 1e9);
      r.fused = {k * 1.0, 0.1, 0, 0, 0, 0};
      if (k < 50 || k >= 80) r.gnss = cooptraj::Pose3D{k * 1.0, 0, 0, 0, 0, 0};
      r.odometry = cooptraj::Pose3D{k * 1.0, 0, 0, 0, 0, 0};
      trajectory += cooptraj::hdmap::trajectory_csv_row(r) + "\n";
    }
    write(map_ / "trajectory.csv", trajectory);
    const std::vector<cooptraj::hdmap::MapPoint> points{
        {10, 3, 0, 1},      // on the ground
        {20, -3, 0.1f, 1},  // 10 cm above it
        {95, 20, 1, 1},     // on the building's -x face
        {30, 0, 1, 1},      // inside cav1's own box (centre 1.5 m ahead of its rear axle) from 2.65 s to 3.05 s
    };
    std::ofstream pcd(map_ / "pointcloud_map.pcd", std::ios::binary);
    ASSERT_TRUE(cooptraj::hdmap::write_pcd(pcd, points).ok());
    pcd.close();
    write(map_ / "report.json", R"({"agent": "cav1", "points": 4})");
  }
  void TearDown() override { fs::remove_all(root_); }

  /// Runs the tool; its exit code, the log in `log`.
  int run(const std::vector<std::string>& args, std::string& log) {
    const std::string log_path = (root_ / "log.txt").string();
    cooptraj::testing::Process p(kTools, args, log_path);
    const int rc = p.wait(std::chrono::seconds(30));
    std::ifstream in(log_path);
    log.assign(std::istreambuf_iterator<char>(in), {});
    return rc;
  }

  fs::path root_, map_, sim_;
};

TEST_F(MapEvalCli, WritesTheMetricsOfATinyBuildAsJson) {
  std::string log;
  ASSERT_EQ(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string()}, log), 0) << log;
  EXPECT_NE(log.find("map eval: agent cav1"), std::string::npos) << log;
  std::ifstream in(map_ / "eval.json");
  ASSERT_TRUE(in) << "no eval.json";
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["agent"], "cav1");
  const auto& fused = j["trajectory"]["fused"];
  EXPECT_EQ(fused["rows"], 190);
  EXPECT_NEAR(fused["horizontal_rmse_m"].get<double>(), 0.1, 1e-4);
  EXPECT_EQ(fused["outage_rows"], 30);
  EXPECT_EQ(j["trajectory"]["gnss"]["missing"], 30);
  EXPECT_TRUE(j["trajectory"]["gnss"]["outage_horizontal_rmse_m"].is_null());
  EXPECT_NEAR(j["trajectory"]["odometry"]["horizontal_rmse_m"].get<double>(), 0.0, 1e-4);
  EXPECT_EQ(j["map"]["points"], 4);
  EXPECT_EQ(j["map"]["within_tolerance"], 2);  // the ground point and the face point
  EXPECT_EQ(j["dynamic_remnants"]["points"], 1);
  EXPECT_EQ(j["dynamic_remnants"]["self_points"], 1);
  EXPECT_FALSE(fs::exists(map_ / "eval.json.partial"));
}

TEST_F(MapEvalCli, AMissingInputIsOneErrorNamingItsPath) {
  fs::remove(sim_ / "ground_profile.csv");
  std::string log;
  const fs::path out = root_ / "out.json";
  EXPECT_NE(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string(), "--json", out.string()}, log), 0);
  EXPECT_NE(log.find((sim_ / "ground_profile.csv").string()), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(MapEvalCli, ABadRowNamesFileAndLine) {
  write(sim_ / "clutter.csv", "id,kind,x_m,y_m,z_m,heading_deg,length,width,height\n1000000,building,100,20,2,0,ten,4,4\n");
  std::string log;
  EXPECT_NE(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string(), "--agent", "cav1"}, log), 0);
  EXPECT_NE(log.find((sim_ / "clutter.csv").string() + ":2: bad length 'ten'"), std::string::npos) << log;
}

TEST_F(MapEvalCli, AnUnknownAgentAndABadNumberAreConfigurationErrors) {
  std::string log;
  EXPECT_EQ(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string(), "--agent", "cav9"}, log), 2) << log;
  EXPECT_NE(log.find("no agent 'cav9'"), std::string::npos) << log;
  EXPECT_NE(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string(), "--tolerance", "nan"}, log), 0);
}

TEST_F(MapEvalCli, WithoutAnAgentInReportJsonAskForOneAndAJsonPathIsHonoured) {
  write(map_ / "report.json", R"({"points": 4})");
  std::string log;
  EXPECT_NE(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string()}, log), 0);
  EXPECT_NE(log.find((map_ / "report.json").string() + ": agent: missing"), std::string::npos) << log;
  const fs::path out = root_ / "elsewhere.json";
  ASSERT_EQ(run({"map", "eval", "--map", map_.string(), "--sim", sim_.string(), "--agent", "cav1", "--json", out.string()},
                log),
            0)
      << log;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(map_ / "eval.json"));
}

}  // namespace
