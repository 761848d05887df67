// System test of edge_agent on sensor recordings: cooptraj-sim writes a short
// scenario, the real edge_agent replays an agent's LiDAR pcap, GNSS/INS and CAN
// log with deploy/config/sim_*.yaml, and a real DDS reader on loopback checks
// what arrives against the simulator's truth.

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/sensor_bag/raw_messages.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::Process;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;
constexpr double kSimSeconds = 3.0;

/// One row of truth_agents.csv.
struct TruthRow {
  TimestampNs t_ns = 0;
  Pose3D body;  ///< T_map_body [m, rad]
  double speed_mps = 0;
};

/// Truth poses of one agent with linear interpolation (0.1 s ticks).
class Truth {
 public:
  Truth(const fs::path& csv, const std::string& agent) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::vector<std::string> c;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
      if (c.size() < 10 || c[0] != agent) continue;
      const double deg = M_PI / 180.0;
      TruthRow r;
      r.t_ns = static_cast<TimestampNs>(std::llround(std::stod(c[1]) * 1e6)) * 1000;
      r.body = Pose3D{std::stod(c[2]), std::stod(c[3]), std::stod(c[4]),
                      std::stod(c[5]) * deg, std::stod(c[6]) * deg, std::stod(c[7]) * deg};
      r.speed_mps = std::stod(c[8]);
      clock_offset_s_ = std::stod(c[9]);
      rows_.push_back(r);
    }
  }
  [[nodiscard]] bool empty() const { return rows_.size() < 2; }
  [[nodiscard]] double clock_offset_s() const { return clock_offset_s_; }
  [[nodiscard]] bool covers(TimestampNs t) const { return !empty() && t >= rows_.front().t_ns && t <= rows_.back().t_ns; }
  /// Body pose and speed at true time `t` (linear; yaw without wrap: the scenario turns little).
  [[nodiscard]] TruthRow at(TimestampNs t) const {
    auto it = std::lower_bound(rows_.begin(), rows_.end(), t, [](const TruthRow& r, TimestampNs v) { return r.t_ns < v; });
    if (it == rows_.begin()) return *it;
    if (it == rows_.end()) return rows_.back();
    const TruthRow& b = *it;
    const TruthRow& a = *(it - 1);
    const double f = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    auto lerp = [f](double x, double y) { return x + f * (y - x); };
    TruthRow r;
    r.t_ns = t;
    r.body = Pose3D{lerp(a.body.x, b.body.x),       lerp(a.body.y, b.body.y),         lerp(a.body.z, b.body.z),
                    lerp(a.body.roll, b.body.roll), lerp(a.body.pitch, b.body.pitch), lerp(a.body.yaw, b.body.yaw)};
    r.speed_mps = lerp(a.speed_mps, b.speed_mps);
    return r;
  }

 private:
  std::vector<TruthRow> rows_;
  double clock_offset_s_ = 0;
};

/// Everything an agent published.
struct Received {
  std::vector<DetectionArray> detections;
  std::vector<EgoState> ego;
  std::vector<VehicleState> vehicle;
  std::vector<AgentStatus> status;
};

class EdgeAgentSensors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cooptraj_sensors_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  /// Simulates the default scenario for kSimSeconds into dir_/sim.
  void simulate() {
    Process sim(kBin + "cooptraj-sim",
                {"--scenario", "default", "--duration", std::to_string(kSimSeconds), "--seed", "1", "--out",
                 (dir_ / "sim").string()},
                (dir_ / "sim.log").string());
    ASSERT_EQ(sim.wait(milliseconds(40000)), 0) << sim.output();
    manifest_ = YAML::LoadFile((dir_ / "sim" / "manifest.yaml").string());
  }

  /// T_base_lidar of `agent` from the manifest.
  Pose3D mount_of(const std::string& agent) const {
    for (const auto& a : manifest_["agents"]) {
      if (a["id"].as<std::string>() != agent) continue;
      const auto m = a["lidar"]["mount"];
      auto get = [&](const char* k) { return m[k] ? m[k].as<double>() : 0.0; };
      return Pose3D{get("x"), get("y"), get("z"), get("roll"), get("pitch"), get("yaw")};
    }
    ADD_FAILURE() << "agent " << agent << " not in the manifest";
    return {};
  }

  /// Runs edge_agent with deploy/config/`config` on the simulated folder and
  /// collects what it publishes on `domain`.
  Received run_agent(const std::string& config, int domain, double speed, const std::vector<std::string>& extra = {}) {
    auto participant = testing::loopback_participant(dds::Vendor::kFastDds, domain);
    dds::SubscriberOptions big{.queue_capacity = 100000};
    dds::Subscriber<DetectionArray> det(*participant, topics::kDetections, dds::QosProfile::kReliable, big);
    dds::Subscriber<EgoState> ego(*participant, topics::kEgoState, dds::QosProfile::kReliable, big);
    dds::Subscriber<VehicleState> veh(*participant, topics::kVehicleState, dds::QosProfile::kReliable, big);
    dds::Subscriber<AgentStatus> status(*participant, topics::kAgentStatus, dds::QosProfile::kReliable, big);
    std::vector<std::string> args = {"run",
                                     "-c",
                                     kSource + "/deploy/config/" + config,
                                     "--set",
                                     "source.data_dir=" + (dir_ / "sim").string(),
                                     "--set",
                                     "source.speed=" + std::to_string(speed),
                                     "--set",
                                     "dds.domain_id=" + std::to_string(domain),
                                     "--set",
                                     "dds.config_file=" + kSource + "/tests/dds/profiles/fastdds_loopback.xml",
                                     "--set",
                                     "dds.fastdds_participant_profile=cooptraj_test_loopback",
                                     "--set",
                                     "linger=1s"};
    args.insert(args.end(), extra.begin(), extra.end());
    Process agent(kBin + "edge_agent", args, (dir_ / (config + ".log")).string());
    const int rc = agent.wait(milliseconds(40000));
    output_ = agent.output();
    EXPECT_EQ(rc, 0) << output_;
    Received r;
    // Reliable: everything is in the queues once the writer lingered.
    std::this_thread::sleep_for(milliseconds(300));
    for (auto& m : det.take_all()) r.detections.push_back(std::move(m.message));
    for (auto& m : ego.take_all()) r.ego.push_back(std::move(m.message));
    for (auto& m : veh.take_all()) r.vehicle.push_back(std::move(m.message));
    for (auto& m : status.take_all()) r.status.push_back(std::move(m.message));
    return r;
  }

  /// Largest distance between sensor_pose and the true LiDAR position at the
  /// true time of each detection array's stamp.
  double worst_pose_error_m(const Received& r, const Truth& truth, const Pose3D& mount) const {
    const Pose T_base_lidar = make_pose(mount);
    double worst = 0;
    std::size_t checked = 0;
    const auto offset_ns = static_cast<DurationNs>(std::llround(truth.clock_offset_s() * 1e9));
    for (const auto& d : r.detections) {
      const TimestampNs true_ns = d.header.sensor_stamp_ns - offset_ns;
      if (!truth.covers(true_ns)) continue;
      const Pose T_map_lidar = make_pose(truth.at(true_ns).body) * T_base_lidar;
      const Eigen::Vector3d got(d.sensor_pose.x, d.sensor_pose.y, d.sensor_pose.z);
      worst = std::max(worst, (got - T_map_lidar.translation()).norm());
      ++checked;
    }
    EXPECT_GE(checked, r.detections.size() * 8 / 10) << "truth does not cover the stamps";
    return worst;
  }

  fs::path dir_;
  YAML::Node manifest_;
  std::string output_;
};

// CAV1: VLP-32C pcap + INS CSV (100 Hz) + Tesla candump log, in real time.
TEST_F(EdgeAgentSensors, Cav1PublishesDetectionsAtItsTruePoseWithEgoAndVehicleState) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  const Truth truth(dir_ / "sim" / "truth_agents.csv", "cav1");
  ASSERT_FALSE(truth.empty());
  const Received r = run_agent("sim_cav1.yaml", testing::test_domain_id(80), 1.0);

  // ~10 Hz rotations over the 3 s recording, each a whole rotation with boxes.
  EXPECT_GE(r.detections.size(), 27U) << output_;
  EXPECT_LE(r.detections.size(), 32U) << output_;
  std::size_t with_boxes = 0;
  for (const auto& d : r.detections) {
    with_boxes += d.boxes.empty() ? 0 : 1;
    EXPECT_EQ(d.header.agent_id, "cav1");
    EXPECT_EQ(d.header.frame_id, "lidar");
  }
  EXPECT_GE(with_boxes, r.detections.size() * 9 / 10) << "the simulated freeway has traffic around CAV1";
  for (std::size_t i = 1; i < r.detections.size(); ++i) {
    const DurationNs gap = r.detections[i].header.sensor_stamp_ns - r.detections[i - 1].header.sensor_stamp_ns;
    EXPECT_NEAR(static_cast<double>(gap) * 1e-6, 100.0, 5.0) << "rotation " << i;
    EXPECT_EQ(r.detections[i].header.sequence_number, r.detections[i - 1].header.sequence_number + 1);
  }
  const double pose_error_m = worst_pose_error_m(r, truth, mount_of("cav1"));
  EXPECT_LT(pose_error_m, 0.15);
  std::printf("cav1: %zu detection arrays (%zu with boxes), worst sensor_pose error %.3f m, %zu ego states, %zu "
              "vehicle states\n",
              r.detections.size(), with_boxes, pose_error_m, r.ego.size(), r.vehicle.size());

  // Ego states at the INS rate (100 Hz), ENU yaw.
  EXPECT_GE(r.ego.size(), 280U);
  std::vector<DurationNs> ego_gaps;
  for (std::size_t i = 1; i < r.ego.size(); ++i) {
    ego_gaps.push_back(r.ego[i].header.sensor_stamp_ns - r.ego[i - 1].header.sensor_stamp_ns);
  }
  ASSERT_FALSE(ego_gaps.empty());
  std::nth_element(ego_gaps.begin(), ego_gaps.begin() + static_cast<long>(ego_gaps.size() / 2), ego_gaps.end());
  EXPECT_NEAR(static_cast<double>(ego_gaps[ego_gaps.size() / 2]) * 1e-6, 10.0, 0.5);
  for (const auto& e : r.ego) {
    const TruthRow t = truth.at(e.header.sensor_stamp_ns);
    // The map frame is local ENU at the scenario origin: map yaw ~ ENU yaw.
    EXPECT_NEAR(std::remainder(e.yaw - t.body.yaw, 2 * M_PI), 0.0, 0.02);
  }

  // Vehicle states from CAN: speed close to the truth.
  ASSERT_GE(r.vehicle.size(), 50U) << output_;
  const auto offset_ns = static_cast<DurationNs>(std::llround(truth.clock_offset_s() * 1e9));
  double worst_speed = 0;
  for (const auto& v : r.vehicle) {
    const TimestampNs true_ns = v.header.sensor_stamp_ns - offset_ns;
    if (!truth.covers(true_ns)) continue;
    worst_speed = std::max(worst_speed, std::abs(v.speed_mps - truth.at(true_ns).speed_mps));
  }
  EXPECT_LT(worst_speed, 0.5);
  std::printf("cav1: worst CAN speed error %.3f m/s\n", worst_speed);

  ASSERT_FALSE(r.status.empty());
  EXPECT_EQ(r.status.back().agent_kind, AgentKind::kCav);
  EXPECT_EQ(r.status.back().clock_offset_ns, 3'000'000);  // an INS table has no arrival times: the configured offset
  EXPECT_EQ(r.status.back().clock_offset_source, ClockOffsetSource::kConfigured);
  EXPECT_EQ(r.status.back().frames_dropped, 0U) << r.status.back().message;
}

// CAV2 (NovAtel INSPVAX at 20 Hz + Ford CAN) as fast as possible with deskew,
// and the RSU with its fixed surveyed pose.
TEST_F(EdgeAgentSensors, Cav2NovatelAndRsuFixedPoseGiveTruePoses) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  {
    const Truth truth(dir_ / "sim" / "truth_agents.csv", "cav2");
    ASSERT_FALSE(truth.empty());
    // With motion deskew (sensor_pose is unchanged by it: the cloud moves to the stamp's frame).
    const Received r = run_agent("sim_cav2.yaml", testing::test_domain_id(81), 0.0, {"--set", "lidar.deskew=true"});
    EXPECT_GE(r.detections.size(), 27U) << output_;
    std::size_t with_boxes = 0;
    for (const auto& d : r.detections) with_boxes += d.boxes.empty() ? 0 : 1;
    EXPECT_GE(with_boxes, r.detections.size() * 9 / 10);
    const double pose_error_m = worst_pose_error_m(r, truth, mount_of("cav2"));
    EXPECT_LT(pose_error_m, 0.15);
    std::printf("cav2: %zu detection arrays, worst sensor_pose error %.3f m, %zu ego states\n", r.detections.size(),
                pose_error_m, r.ego.size());
    EXPECT_GE(r.ego.size(), 55U);  // 20 Hz
  }
  {
    const Truth truth(dir_ / "sim" / "truth_agents.csv", "rsu");
    ASSERT_FALSE(truth.empty());
    const Received r = run_agent("sim_rsu.yaml", testing::test_domain_id(81), 0.0);
    EXPECT_GE(r.detections.size(), 27U) << output_;
    const double pose_error_m = worst_pose_error_m(r, truth, mount_of("rsu"));
    EXPECT_LT(pose_error_m, 0.15);
    std::size_t with_boxes = 0;
    for (const auto& d : r.detections) with_boxes += d.boxes.empty() ? 0 : 1;
    EXPECT_GE(with_boxes, r.detections.size() / 2);
    std::printf("rsu: %zu detection arrays (%zu with boxes), worst sensor_pose error %.3f m\n", r.detections.size(),
                with_boxes, pose_error_m);
    ASSERT_FALSE(r.status.empty());
    EXPECT_EQ(r.status.back().agent_kind, AgentKind::kRsu);
  }
}

// Replayed 1000 times faster than real time into a one-rotation queue: the
// detection thread falls behind and whole rotations are dropped and counted;
// what is published is complete and consistently numbered.
TEST_F(EdgeAgentSensors, FallingBehindDropsWholeRotationsAndCountsThem) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  const Truth truth(dir_ / "sim" / "truth_agents.csv", "cav1");
  const Received r = run_agent("sim_cav1.yaml", testing::test_domain_id(83), 1000.0,
                               {"--set", "lidar.queue_rotations=1"});
  ASSERT_FALSE(r.status.empty());
  const AgentStatus& last = r.status.back();
  EXPECT_EQ(r.detections.size() + last.frames_dropped, 30U) << last.message;
  for (std::size_t i = 0; i < r.detections.size(); ++i) {
    EXPECT_EQ(r.detections[i].header.sequence_number, i);
    if (i > 0) {
      const DurationNs gap = r.detections[i].header.sensor_stamp_ns - r.detections[i - 1].header.sensor_stamp_ns;
      const double gap_ms = static_cast<double>(gap) * 1e-6;
      EXPECT_GE(gap_ms, 95.0);
      EXPECT_NEAR(gap_ms - 100.0 * std::round(gap_ms / 100.0), 0.0, 5.0) << "whole rotations only";
    }
  }
  EXPECT_LT(worst_pose_error_m(r, truth, mount_of("cav1")), 0.15);
  std::printf("speed 1000, queue 1: %zu published, %llu dropped (%s)\n", r.detections.size(),
              static_cast<unsigned long long>(last.frames_dropped), last.message.c_str());
}

/// Reads a whole file.
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes; }

// Damaged recordings: LiDAR packets without a valid block and a capture cut
// mid-record, INS rows with NaN / garbage / out-of-order stamps and a 1.5 s
// GNSS outage, garbage CAN lines. Everything is counted; nothing crashes;
// rotations in the outage are dropped whole, the others keep their true pose.
TEST_F(EdgeAgentSensors, DamagedRecordingsAreCountedAndSkipped) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  const fs::path cav1 = dir_ / "sim" / "cav1";
  {
    std::string pcap = slurp(cav1 / "lidar.pcap");
    // 24-byte global header, then records of 16 + 42 (Ethernet/IP/UDP) + 1206 bytes.
    constexpr std::size_t kRecord = 16 + 42 + 1206;
    for (std::size_t i = 500; i < 4000; i += 700) {
      const std::size_t payload = 24 + i * kRecord + 16 + 42;
      ASSERT_LT(payload + 1200, pcap.size());
      std::fill(pcap.begin() + static_cast<long>(payload), pcap.begin() + static_cast<long>(payload + 1200), '\0');
    }
    pcap.resize(pcap.size() - 600);  // the last record is cut short
    spit(cav1 / "lidar.pcap", pcap);
  }
  {
    std::stringstream in(slurp(cav1 / "ins.csv"));
    std::string out;
    std::string line;
    std::string previous;
    for (int row = -1; std::getline(in, line); ++row) {
      if (row >= 100 && row < 250) continue;  // GNSS outage from 1.0 s to 2.5 s
      if (row == 20) line.replace(line.find(',', line.find(',', line.find(',') + 1) + 1), 1, ",nan,");
      if (row == 30) out += "garbage,row\n";
      if (row == 40) out += previous + "\n";  // a repeated (out-of-order) row
      out += line + "\n";
      previous = line;
    }
    spit(cav1 / "ins.csv", out);
  }
  {
    std::string can = slurp(cav1 / "can.log");
    can.insert(can.size() / 2, "this is no candump line\n(1780333201.0) can0 12X#zz\n");
    spit(cav1 / "can.log", can);
  }
  const Truth truth(dir_ / "sim" / "truth_agents.csv", "cav1");
  const Received r = run_agent("sim_cav1.yaml", testing::test_domain_id(82), 0.0, {"--set", "gnss.wait_for_pose=50ms"});
  // 30 rotations, minus those in the outage (beyond the 100 ms extrapolation).
  EXPECT_GE(r.detections.size(), 12U) << output_;
  EXPECT_LE(r.detections.size(), 20U) << output_;
  EXPECT_LT(worst_pose_error_m(r, truth, mount_of("cav1")), 0.15);
  EXPECT_GE(r.vehicle.size(), 50U);
  ASSERT_FALSE(r.status.empty());
  const AgentStatus& last = r.status.back();
  EXPECT_GE(last.frames_dropped, 10U) << last.message;
  EXPECT_GE(last.decode_errors, 5U + 3U + 2U) << "5 bad packets, NaN + garbage + out-of-order INS rows, 2 bad CAN lines";
  std::printf("damaged cav1: %zu detection arrays, status: %llu frames dropped, %llu decode errors (%s)\n",
              r.detections.size(), static_cast<unsigned long long>(last.frames_dropped),
              static_cast<unsigned long long>(last.decode_errors), last.message.c_str());
}

// A missing recording is one clear error naming the key and the file.
/// "N ego states" and "N vehicle states" of an agent's summary log lines.
std::string published_counts(const std::string& log) {
  std::string out;
  static const std::regex kCount(R"((\d+ ego states|\d+ vehicle states))");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), kCount); it != std::sregex_iterator(); ++it) {
    out += it->str() + "; ";
  }
  return out;
}

/// Whether two detection arrays carry the same boxes from the same sensor pose.
bool same_boxes(const DetectionArray& a, const DetectionArray& b) {
  return a.boxes == b.boxes && a.sensor_pose == b.sensor_pose;
}

// The agent records its raw sensor streams (record.directory) while it runs in
// real time; replaying that bag into the agent (lidar/gnss/can input rosbag2)
// reproduces its detections, for the INS CSV CAV1 and the NovAtel CAV2.
TEST_F(EdgeAgentSensors, RawSensorRecordingReplaysIntoTheSameDetections) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  for (const std::string agent : {"cav1", "cav2"}) {
    SCOPED_TRACE(agent);
    const fs::path bag = dir_ / ("raw_" + agent);
    const Received live = run_agent("sim_" + agent + ".yaml", testing::test_domain_id(84), 1.0,
                                    {"--set", "record.directory=" + bag.string()});
    const std::string live_log = output_;
    EXPECT_NE(live_log.find("recorded " + bag.string()), std::string::npos) << live_log;
    ASSERT_TRUE(fs::exists(bag / "metadata.yaml"));
    const Received replay = run_agent("sim_" + agent + ".yaml", testing::test_domain_id(84), 0.0,
                                      {"--set", "lidar.input=rosbag2", "--set", "lidar.path=" + bag.string(), "--set",
                                       "gnss.input=rosbag2", "--set", "gnss.path=" + bag.string(), "--set",
                                       "can.input=rosbag2", "--set", "can.path=" + bag.string()});
    const std::string replay_log = output_;
    ASSERT_GE(live.detections.size(), 27U) << live_log;
    // Live in real time a rotation may be dropped when detection falls behind; the replay is lossless.
    EXPECT_GE(replay.detections.size(), live.detections.size());
    std::map<TimestampNs, const DetectionArray*> replayed;
    for (const auto& d : replay.detections) replayed[d.header.sensor_stamp_ns] = &d;
    std::size_t same = 0;
    for (const auto& d : live.detections) {
      const auto it = replayed.find(d.header.sensor_stamp_ns);
      if (it != replayed.end() && same_boxes(d, *it->second) &&
          it->second->header.receive_stamp_ns == d.header.receive_stamp_ns) {
        ++same;
      }
    }
    EXPECT_EQ(same, live.detections.size()) << "detection arrays of the live run reproduced by the replay";
    // Ego and vehicle states as the agent counted them (a reliable keep-last-100
    // reader may lose some of a replay as fast as possible).
    EXPECT_EQ(published_counts(replay_log), published_counts(live_log));
    EXPECT_FALSE(published_counts(live_log).empty()) << live_log;
    std::printf("%s: %zu live detection arrays, %zu replayed from the raw bag, %zu identical\n", agent.c_str(),
                live.detections.size(), replay.detections.size(), same);
  }
}

// A camera (here a video file) runs beside the sensors: its frames are JPEG
// compressed, published and recorded with the raw streams as
// sensor_msgs/CompressedImage.
TEST_F(EdgeAgentSensors, CameraFramesAreRecordedWithTheRawSensorStreams) {
  ASSERT_NO_FATAL_FAILURE(simulate());
  constexpr int kFrames = 12;
  {
    cv::VideoWriter writer((dir_ / "sim" / "front.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                           cv::Size(160, 120));
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write MJPG .avi";
    for (int i = 0; i < kFrames; ++i) writer.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 20, 100, 200)));
  }
  const fs::path bag = dir_ / "raw_camera";
  run_agent("sim_cav2.yaml", testing::test_domain_id(85), 0.0,
            {"--set", "record.directory=" + bag.string(), "--set", "camera.source=front.avi", "--set",
             "camera.frame_id=camera_front"});
  EXPECT_NE(output_.find("camera: 12 frames, 12 images published"), std::string::npos) << output_;
  const bag::BagReader reader(bag);
  std::size_t images = 0;
  for (const auto& t : reader.topic_stats()) {
    if (t.topic.name != "/cav2/camera_front/image_raw/compressed") continue;
    EXPECT_EQ(t.topic.type, "sensor_msgs/msg/CompressedImage");
    images = t.message_count;
  }
  EXPECT_EQ(images, static_cast<std::size_t>(kFrames));
  bag::ReadOptions only;
  only.topics = {"/cav2/camera_front/image_raw/compressed"};
  auto cursor = reader.messages(only);
  bag::StoredMessage m;
  std::size_t jpegs = 0;
  for (;;) {
    const Result<bool> more = cursor.next(m);
    ASSERT_TRUE(more) << more.status().to_string();
    if (!*more) break;
    const auto image = sensor_bag::parse_compressed_image_cdr(m.cdr);
    ASSERT_TRUE(image) << image.status().to_string();
    EXPECT_EQ(image->format, "jpeg");
    EXPECT_EQ(image->header.frame_id, "camera_front");
    jpegs += image->data.size() > 2 && image->data[0] == 0xFF && image->data[1] == 0xD8 ? 1 : 0;
  }
  EXPECT_EQ(jpegs, static_cast<std::size_t>(kFrames));
}

TEST_F(EdgeAgentSensors, MissingRecordingFailsWithOneLineNamingIt) {
  Process agent(kBin + "edge_agent",
                {"run", "-c", kSource + "/deploy/config/sim_cav1.yaml", "--set",
                 "source.data_dir=" + (dir_ / "nowhere").string(), "--set", "wait_for_subscribers=0s"},
                (dir_ / "missing.log").string());
  EXPECT_EQ(agent.wait(milliseconds(20000)), 1);
  EXPECT_NE(agent.output().find("lidar.path: no such file"), std::string::npos) << agent.output();
  EXPECT_NE(agent.output().find("nowhere/cav1/lidar.pcap"), std::string::npos) << agent.output();
}

}  // namespace
}  // namespace cooptraj
