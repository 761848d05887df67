// System test: the real fusion_server against scripted agents over real DDS
// on loopback. One agent behaves; the others send NaN and absurd boxes,
// duplicate and out-of-order frames, a jumping clock and a pose in the wrong
// frame convention. The server must keep running, count and flag each of
// them, and track the good agent's vehicles as if the others were not there.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"
#include "scripted_boxes.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;


/// One scripted agent: its own writers, like a separate vehicle.
struct ScriptedAgent {
  std::string id;
  std::unique_ptr<dds::Publisher<DetectionArray>> detections;
  std::unique_ptr<dds::Publisher<AgentStatus>> status;
  std::uint32_t sequence = 0;

  ScriptedAgent(dds::Participant& p, std::string agent_id) : id(std::move(agent_id)) {
    detections = std::make_unique<dds::Publisher<DetectionArray>>(p, topics::kDetections, dds::QosProfile::kReliable);
    status = std::make_unique<dds::Publisher<AgentStatus>>(p, topics::kAgentStatus, dds::QosProfile::kReliable);
  }

  DetectionArray frame(TimestampNs stamp_ns, double pose_x_m, double pose_y_m) {
    DetectionArray f;
    f.header.agent_id = id;
    f.header.frame_id = "lidar";
    f.header.sensor_stamp_ns = stamp_ns;
    f.header.receive_stamp_ns = stamp_ns + 20'000'000;
    f.header.sequence_number = sequence++;
    f.sensor_pose = {pose_x_m, pose_y_m, 1.8, 0, 0, 0};
    return f;
  }

  void publish(const DetectionArray& f) { ASSERT_TRUE(detections->publish(f, f.header.sensor_stamp_ns)); }
};

DetectedBox car(double x_m, double y_m) { return testing::scripted_car(x_m, y_m); }
TimestampNs now_ns() { return testing::wall_now_ns(); }

class BadAgents : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cooptraj_bad_agents_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(BadAgents, ServerCountsAndFlagsThemAndTracksTheGoodAgentUndisturbed) {
  const int domain = testing::test_domain_id(86);
  const std::string profiles = kSource + "/tests/dds/profiles/";
  {
    std::ofstream cfg(dir_ / "server.yaml");
    cfg << "dds: {vendor: fastdds, domain_id: " << domain << ", config_file: " << profiles
        << "fastdds_loopback.xml, fastdds_participant_profile: cooptraj_test_loopback}\n"
        << "output: {directory: " << (dir_ / "out").string() << "}\n"
        << "agents: {stale_after: 1s}\n";
  }
  testing::Process server(kBin + "fusion_server", {"run", "-c", (dir_ / "server.yaml").string()},
                          (dir_ / "server.log").string());

  auto participant = testing::loopback_participant(dds::Vendor::kFastDds, domain);
  ScriptedAgent good(*participant, "good"), nan(*participant, "nan"), dupe(*participant, "dupe"),
      jumpy(*participant, "jumpy"), wrong(*participant, "wrongframe");
  ASSERT_TRUE(testing::wait_until([&] {
    for (ScriptedAgent* a : {&good, &nan, &dupe, &jumpy, &wrong}) {
      if (a->detections->matched_readers() == 0) return false;
    }
    return true;
  })) << server.output();

  constexpr int kFrames = 50;  // 5 s at 10 Hz
  constexpr double kSpeed = 20.0;
  const double nan_value = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t nan_boxes = 0;
  const TimestampNs start = now_ns();
  DetectionArray previous_dupe;
  for (int k = 0; k < kFrames; ++k) {
    std::this_thread::sleep_until(std::chrono::system_clock::time_point(std::chrono::nanoseconds(start + k * 100'000'000LL)));
    const TimestampNs t = start + k * 100'000'000LL;
    const double x = kSpeed * k * 0.1;
    // The good agent drives east with two vehicles keeping pace ahead of it.
    DetectionArray g = good.frame(t, x, 0);
    g.boxes = {car(15, 0), car(30, 3.7)};
    good.publish(g);
    // NaN and absurd boxes (and now and then a NaN pose) beside a valid one 300 m away.
    DetectionArray n = nan.frame(t, x, 300);
    DetectedBox b1 = car(nan_value, 2), b2 = car(10, 0), b3 = car(12, 0), b4 = car(20, 0);
    b2.length = 1e6;
    b3.width = -2;
    b4.center_z = std::numeric_limits<double>::infinity();
    n.boxes = {b1, b2, b3, b4, car(25, 0)};
    nan_boxes += 4;
    if (k % 10 == 5) n.sensor_pose.x = nan_value;
    nan.publish(n);
    // Every frame twice, and now and then an old one again.
    DetectionArray d = dupe.frame(t, x, 600);
    d.boxes = {car(20, 0)};
    dupe.publish(d);
    dupe.publish(d);
    if (k % 7 == 6) dupe.publish(previous_dupe);
    previous_dupe = d;
    // A clock that jumps 200 s ahead half way through.
    DetectionArray j = jumpy.frame(k < kFrames / 2 ? t : t + 200'000'000'000LL, x, 900);
    j.boxes = {car(20, 0)};
    jumpy.publish(j);
    // Absolute UTM coordinates where the map frame is relative: huge offsets.
    DetectionArray w = wrong.frame(t, 3'774'000.0 + x, 370'000.0);
    w.boxes = {car(15, 0)};
    wrong.publish(w);
  }
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(server.running()) << "the server died:\n" << server.output();
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30000ms), 0) << server.output();

  std::ifstream summary_in(dir_ / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(summary_in);
  const auto& agents = s["agents"];
  std::cout << "server summary: boxes_rejected " << s["boxes_rejected"] << ", frames_rejected " << s["frames_rejected"]
            << ", frames_too_late " << s["frames_too_late"] << ", tracker rejections "
            << s["detections_rejected_by_tracker"] << ", dupe " << agents["dupe"]["streams"]["detections"] << "\n";
  for (const char* id : {"good", "nan", "dupe", "jumpy", "wrongframe"}) ASSERT_TRUE(agents.contains(id)) << id;
  EXPECT_GE(s["boxes_rejected"].get<std::uint64_t>() + s["detections_rejected_by_tracker"].get<std::uint64_t>(),
            nan_boxes / 2)
      << s.dump(2);
  EXPECT_GT(agents["dupe"]["streams"]["detections"]["duplicates"].get<std::uint64_t>(), 0U) << s.dump(2);
  EXPECT_GT(agents["dupe"]["streams"]["detections"]["out_of_order"].get<std::uint64_t>(), 0U) << s.dump(2);
  EXPECT_TRUE(agents["jumpy"]["clock_flagged"].get<bool>()) << s.dump(2);
  EXPECT_TRUE(agents["wrongframe"]["frame_convention_flagged"].get<bool>()) << s.dump(2);
  EXPECT_FALSE(agents["good"]["clock_flagged"].get<bool>()) << s.dump(2);
  EXPECT_FALSE(agents["good"]["frame_convention_flagged"].get<bool>()) << s.dump(2);
  EXPECT_GT(s["frames_rejected"].get<std::uint64_t>() + s["frames_too_late"].get<std::uint64_t>(), 0U) << s.dump(2);

  // The good agent's two vehicles: two long tracks where they were, nothing near the wrong frame's pose.
  std::ifstream tracks(dir_ / "out" / "tracks.csv");
  std::string line;
  std::getline(tracks, line);
  std::map<std::uint64_t, int> good_rows;
  while (std::getline(tracks, line)) {
    std::vector<std::string> cells;
    std::size_t start_cell = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i == line.size() || line[i] == ',') {
        cells.push_back(line.substr(start_cell, i - start_cell));
        start_cell = i + 1;
      }
    }
    ASSERT_GE(cells.size(), 8U) << line;
    const double x_m = std::stod(cells[5]), y_m = std::stod(cells[6]);  // pos_x_sv_m, pos_y_sv_m
    EXPECT_LT(std::abs(x_m), 10'000.0) << "a track in the wrong frame: " << line;
    if (std::abs(y_m) < 10) ++good_rows[std::stoull(cells[0])];
  }
  int long_tracks = 0;
  for (const auto& [id, rows] : good_rows) long_tracks += rows >= 20 ? 1 : 0;
  EXPECT_EQ(long_tracks, 2) << "tracks near the good agent: " << good_rows.size() << "\n" << server.output();
}

}  // namespace
}  // namespace cooptraj
