// System test of the vertical slice: real edge_agent and fusion_server
// processes over real DDS on loopback (Fast DDS and Cyclone DDS together),
// counting what arrives.

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "dds_test_support.hpp"
#include "process.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::Process;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;
constexpr std::size_t kBoxesPerDrive = 600;  // deploy/demo/slice/cav{1,2}.csv
constexpr std::size_t kFramesPerDrive = 100;

class VerticalSlice : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cooptraj_slice_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string dds_yaml(const std::string& vendor, int domain) const {
    const std::string profiles = kSource + "/tests/dds/profiles/";
    if (vendor == "fastdds") {
      return "dds: {vendor: fastdds, domain_id: " + std::to_string(domain) + ", config_file: " + profiles +
             "fastdds_loopback.xml, fastdds_participant_profile: cooptraj_test_loopback}\n";
    }
    return "dds: {vendor: cyclonedds, domain_id: " + std::to_string(domain) + ", config_file: " + profiles +
           "cyclonedds_loopback.xml}\n";
  }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  std::string agent_config(const std::string& id, const std::string& vendor, int domain, double speed,
                           const std::string& extra = {}) const {
    return write(id + ".yaml", "agent: {id: " + id + ", lidar_mount: {x: 1.0, z: 1.8}}\n" + dds_yaml(vendor, domain) +
                                   "source: {path: " + kSource + "/deploy/demo/slice/" + id +
                                   ".csv, speed: " + std::to_string(speed) + "}\n" + "linger: 500ms\n" + extra);
  }

  std::string server_config(int domain, const std::string& run) const {
    return write("server.yaml", dds_yaml("fastdds", domain) + "output: {directory: " + (dir_ / "out").string() +
                                    "}\nagents: {stale_after: 1s}\nrun: " + run + "\n");
  }

  std::size_t csv_rows() const {
    std::ifstream in(dir_ / "out" / "detections.csv");
    std::string line;
    std::size_t rows = 0;
    bool header = true;
    while (std::getline(in, line)) {
      if (header) {
        header = false;
        continue;
      }
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), 13) << "incomplete row: " << line;
      ++rows;
    }
    return rows;
  }

  /// Rows per track id of tracks.csv, and the set of observed_by values seen.
  std::map<std::uint64_t, std::size_t> track_rows(std::set<std::string>* observed = nullptr) const {
    std::ifstream in(dir_ / "out" / "tracks.csv");
    std::string line;
    std::getline(in, line);  // header
    std::map<std::uint64_t, std::size_t> rows;
    while (std::getline(in, line)) {
      ++rows[std::stoull(line.substr(0, line.find(',')))];
      if (observed != nullptr) observed->insert(line.substr(line.rfind(',') + 1));
    }
    return rows;
  }

  nlohmann::json summary() const {
    std::ifstream in(dir_ / "out" / "summary.json");
    return nlohmann::json::parse(in);
  }

  fs::path dir_;
};

// Real time, live clock: what a deployment does.
TEST_F(VerticalSlice, TwoAgentsOnDifferentVendorsReachTheServer) {
  const int domain = testing::test_domain_id(70);
  Process server(kBin + "fusion_server", {"-c", server_config(domain, "{exit_when_idle: 1500ms, duration: 60s}")},
                 (dir_ / "server.log").string());
  // The scripted drives are one scenario: both agents start them at the same
  // instant, as GNSS-timed sensors share true time (without it, one object is
  // at different places in the two drives at the same stamp).
  const auto start_at = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch() + std::chrono::seconds(3))
                            .count();
  Process cav1(kBin + "edge_agent", {"-c", agent_config("cav1", "fastdds", domain, 1.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)},
               (dir_ / "cav1.log").string());
  Process cav2(kBin + "edge_agent", {"-c", agent_config("cav2", "cyclonedds", domain, 1.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)},
               (dir_ / "cav2.log").string());

  EXPECT_EQ(cav1.wait(milliseconds(30000)), 0) << cav1.output();
  EXPECT_EQ(cav2.wait(milliseconds(30000)), 0) << cav2.output();
  ASSERT_EQ(server.wait(milliseconds(30000)), 0) << server.output();

  EXPECT_EQ(csv_rows(), 2 * kBoxesPerDrive) << server.output();
  const auto s = summary();
  for (const char* id : {"cav1", "cav2"}) {
    ASSERT_TRUE(s["agents"].contains(id)) << s.dump(2);
    EXPECT_EQ(s["agents"][id]["streams"]["detections"]["accepted"], kFramesPerDrive) << s.dump(2);
    EXPECT_EQ(s["agents"][id]["streams"]["ego_state"]["accepted"], kFramesPerDrive) << s.dump(2);
    EXPECT_GE(s["agents"][id]["streams"]["status"]["accepted"], 1) << s.dump(2);
    EXPECT_EQ(s["agents"][id]["stale"], true) << "agent should have gone away: " << s.dump(2);
  }
  EXPECT_EQ(s["queue_drops"], 0);
  EXPECT_EQ(s["conversion_errors"], 0);

  // Every object of the scenario is one track, fused where both agents see it.
  std::set<std::string> observed;
  const auto tracks = track_rows(&observed);
  EXPECT_EQ(tracks.size(), 8U) << server.output();
  for (const auto& [id, rows] : tracks) EXPECT_GE(rows, 80U) << "track " << id << " is fragmented";
}

// Replayed ten times faster than real time: the server's data clock follows
// the agents' own stamps, so the tracks come out the same as live.
TEST_F(VerticalSlice, DataClockTracksAFastReplay) {
  const int domain = testing::test_domain_id(74);
  Process server(kBin + "fusion_server",
                 {"-c", server_config(domain, "{exit_when_idle: 1500ms, duration: 60s, clock: data}")},
                 (dir_ / "server.log").string());
  // Both agents replay on one timeline: same start instant, 2 s from now.
  const auto start_at = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch() + std::chrono::seconds(2))
                            .count();
  Process cav1(kBin + "edge_agent", {"-c", agent_config("cav1", "fastdds", domain, 10.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)},
               (dir_ / "cav1.log").string());
  Process cav2(kBin + "edge_agent", {"-c", agent_config("cav2", "cyclonedds", domain, 10.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)},
               (dir_ / "cav2.log").string());
  EXPECT_EQ(cav1.wait(milliseconds(30000)), 0) << cav1.output();
  EXPECT_EQ(cav2.wait(milliseconds(30000)), 0) << cav2.output();
  ASSERT_EQ(server.wait(milliseconds(30000)), 0) << server.output();
  const auto tracks = track_rows();
  EXPECT_EQ(tracks.size(), 8U) << server.output();
  for (const auto& [id, rows] : tracks) EXPECT_GE(rows, 80U) << "track " << id << " is fragmented";
  EXPECT_EQ(summary()["frames_too_late"], 0);
}

// ROS 2 naming on the wire for every participant: agents on both vendors, the
// server and a recorder on Cyclone DDS still find each other, and the bag holds
// the agents' detections under the ROS 2 message type.
TEST_F(VerticalSlice, Ros2NamingConnectsAgentsServerAndRecorderOnBothVendors) {
  const int domain = testing::test_domain_id(76);
  const std::vector<std::string> ros2 = {"--set", "dds.ros2_naming=true"};
  std::vector<std::string> server_args = {"-c", server_config(domain, "{exit_when_idle: 1500ms, duration: 60s, clock: data}")};
  server_args.insert(server_args.end(), ros2.begin(), ros2.end());
  Process server(kBin + "fusion_server", server_args, (dir_ / "server.log").string());
  Process recorder(kBin + "cooptraj-bag",
                   {"record", "-o", (dir_ / "bag").string(), "--vendor", "cyclonedds", "--domain",
                    std::to_string(domain), "--profile-file", kSource + "/tests/dds/profiles/cyclonedds_loopback.xml",
                    "--ros2-naming", "--topics", "cooptraj/detections"},
                   (dir_ / "record.log").string());
  const auto start_at = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch() + std::chrono::seconds(3))
                            .count();
  std::vector<std::unique_ptr<Process>> agents;
  for (const auto& [id, vendor] : {std::pair("cav1", "fastdds"), std::pair("cav2", "cyclonedds")}) {
    std::vector<std::string> args = {"-c", agent_config(id, vendor, domain, 10.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)};
    args.insert(args.end(), ros2.begin(), ros2.end());
    agents.push_back(std::make_unique<Process>(kBin + "edge_agent", args, (dir_ / (std::string(id) + ".log")).string()));
  }
  for (auto& a : agents) EXPECT_EQ(a->wait(milliseconds(30000)), 0) << a->output();
  ASSERT_EQ(server.wait(milliseconds(30000)), 0) << server.output();
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(milliseconds(20000)), 0) << recorder.output();

  EXPECT_EQ(csv_rows(), 2 * kBoxesPerDrive) << server.output();
  EXPECT_EQ(track_rows().size(), 8U) << server.output();
  Process info(kBin + "cooptraj-bag", {"info", (dir_ / "bag").string()}, (dir_ / "info.log").string());
  ASSERT_EQ(info.wait(milliseconds(20000)), 0) << info.output();
  const std::string text = info.output();
  // "/cooptraj/detections  cooptraj_msgs/msg/DetectionArray  count 200 ...": every frame of both agents.
  const std::regex line(R"(/cooptraj/detections\s+cooptraj_msgs/msg/DetectionArray\s+count\s+(\d+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, line)) << text;
  EXPECT_EQ(std::stoul(m[1].str()), 2 * kFramesPerDrive) << text;
}

// The live view: while an agent drives, headless Chromium opens the server's
// page, which connects back over the Foxglove protocol and draws the tracks
// (red boxes; this server has no map) on its canvas.
TEST_F(VerticalSlice, LiveViewPageShowsTheTracksInHeadlessChromium) {
  if (!fs::exists("/usr/bin/chromium") || !fs::exists("/usr/bin/chromedriver")) {
    GTEST_SKIP() << "chromium or chromedriver is not installed (deploy/install-deps.sh installs both)";
  }
  const int domain = testing::test_domain_id(78);
  const int port = 18000 + domain;
  Process server(kBin + "fusion_server",
                 {"-c", server_config(domain, "{exit_when_idle: 1500ms, duration: 60s}"), "--set",
                  "viz.port=" + std::to_string(port)},
                 (dir_ / "server.log").string());
  const auto start_at = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch() + std::chrono::seconds(2))
                            .count();
  Process cav1(kBin + "edge_agent", {"-c", agent_config("cav1", "fastdds", domain, 1.0), "--set",
                                     "source.start_at_ns=" + std::to_string(start_at)},
               (dir_ / "cav1.log").string());
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the drive is under way
  // WebDriver: real-time waiting until the page counts tracks, then the screenshot.
  const fs::path png = dir_ / "live.png";
  Process chromium("/usr/bin/python3",
                   {kSource + "/deploy/demo/live_view_screenshot.py", "http://127.0.0.1:" + std::to_string(port) + "/",
                    png.string(), "--timeout", "20", "--size", "800,600"},
                   (dir_ / "chromium.log").string());
  EXPECT_EQ(chromium.wait(milliseconds(60000)), 0) << chromium.output();
  EXPECT_EQ(cav1.wait(milliseconds(30000)), 0) << cav1.output();
  ASSERT_EQ(server.wait(milliseconds(30000)), 0) << server.output();
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "no screenshot: " << chromium.output();
  // The page draws tracks in rgb(230, 40, 40) on #111.
  std::size_t red = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);  // BGR
      red += (p[2] > 200 && p[1] < 80 && p[0] < 80) ? 1 : 0;
    }
  }
  EXPECT_GT(red, 50u) << "no track drawn; screenshot " << png << "; server: " << server.output();
  EXPECT_NE(server.output().find("live view on http://127.0.0.1:" + std::to_string(port)), std::string::npos);
}

// An agent killed mid-run is detected as lost; what arrived before stays in
// the table, and the server carries on and stops cleanly.
TEST_F(VerticalSlice, KilledAgentGoesStaleAndFinishedRowsStayReadable) {
  const int domain = testing::test_domain_id(71);
  Process server(kBin + "fusion_server", {"-c", server_config(domain, "{exit_when_idle: 1500ms, duration: 60s}")},
                 (dir_ / "server.log").string());
  Process cav1(kBin + "edge_agent", {"-c", agent_config("cav1", "cyclonedds", domain, 1.0)},
               (dir_ / "cav1.log").string());
  // Let it publish for ~2 s of its 10 s drive, then kill it without warning.
  ASSERT_TRUE(testing::wait_until([&] { return std::filesystem::exists(dir_ / "out" / "detections.csv") && csv_rows() > 60; },
                                  milliseconds(20000)))
      << server.output();
  cav1.signal(SIGKILL);
  EXPECT_EQ(cav1.wait(milliseconds(5000)), 128 + SIGKILL);

  ASSERT_EQ(server.wait(milliseconds(20000)), 0) << server.output();
  const std::size_t rows = csv_rows();
  EXPECT_GT(rows, 60U);
  EXPECT_LT(rows, kBoxesPerDrive);
  EXPECT_EQ(rows % 6, 0U) << "each frame carries 6 boxes; a partial frame means a torn write";
  const auto s = summary();
  EXPECT_EQ(s["agents"]["cav1"]["stale"], true);
  EXPECT_EQ(s["agents"]["cav1"]["streams"]["detections"]["accepted"], rows / 6);
}

TEST_F(VerticalSlice, ServerStopsCleanlyOnSigterm) {
  const int domain = testing::test_domain_id(72);
  Process server(kBin + "fusion_server", {"-c", server_config(domain, "{}")}, (dir_ / "server.log").string());
  ASSERT_TRUE(testing::wait_until([&] { return server.output().find("listening") != std::string::npos; }));
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(milliseconds(10000)), 0) << server.output();
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
}

TEST_F(VerticalSlice, BadConfigExitsWithCodeTwoNamingFileAndKey) {
  const std::string path = write("bad.yaml", "agent: {id: cav1}\ndds: {vendor: fastdds, domian_id: 3}\nsource: {path: x.csv}\n");
  Process agent(kBin + "edge_agent", {"-c", path}, (dir_ / "bad.log").string());
  EXPECT_EQ(agent.wait(milliseconds(10000)), 2);
  const std::string out = agent.output();
  EXPECT_NE(out.find("bad.yaml:2"), std::string::npos) << out;
  EXPECT_NE(out.find("dds.domian_id"), std::string::npos) << out;
}

TEST_F(VerticalSlice, MissingDriveFileIsOneClearError) {
  const int domain = testing::test_domain_id(73);
  const std::string path = write("missing.yaml", "agent: {id: cav9}\n" + dds_yaml("fastdds", domain) +
                                                      "source: {path: /nonexistent/drive.csv}\n");
  Process agent(kBin + "edge_agent", {"-c", path}, (dir_ / "missing.log").string());
  EXPECT_EQ(agent.wait(milliseconds(10000)), 1);
  EXPECT_NE(agent.output().find("/nonexistent/drive.csv"), std::string::npos) << agent.output();
}

}  // namespace
}  // namespace cooptraj
