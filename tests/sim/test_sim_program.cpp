// System tests of cooptraj-sim: the real program, its files, and the
// project's own decoders and evaluator reading them.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "../support/process.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/lidar_io/udp_packet_source.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include <nlohmann/json.hpp>

namespace cooptraj::sim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_sim_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Runs cooptraj-sim with `args`; returns its exit code, output in `log`.
int run_sim(const std::vector<std::string>& args, const fs::path& log, std::chrono::seconds timeout = 120s) {
  testing::Process p(kBin + "cooptraj-sim", args, log.string());
  const int rc = p.wait(timeout);
  if (rc != 0) std::cerr << p.output();
  return rc;
}

/// One 2 s run of the default scenario shared by the tests (the exact acceptance invocation).
const fs::path& default_run() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("default") / "out";
    const int rc = run_sim({"--scenario", "default", "--duration", "2", "--seed", "7", "--out", d.string()},
                           d.parent_path() / "log.txt");
    EXPECT_EQ(rc, 0);
    return d;
  }();
  return dir;
}

TEST(SimProgram, WritesEveryOutputTheManifestNames) {
  const fs::path& out = default_run();
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  EXPECT_EQ(m["scenario"].as<std::string>(), "default");
  EXPECT_EQ(m["seed"].as<int>(), 7);
  EXPECT_DOUBLE_EQ(m["map_frame"]["origin"]["latitude_deg"].as<double>(), 34.0689);
  ASSERT_TRUE(fs::exists(out / m["map"].as<std::string>()));
  ASSERT_EQ(m["agents"].size(), 3U);
  for (const YAML::Node& a : m["agents"]) {
    const std::string id = a["id"].as<std::string>();
    EXPECT_TRUE(fs::exists(out / a["lidar"]["pcap"].as<std::string>())) << id;
    EXPECT_TRUE(fs::exists(out / a["gnss"]["file"].as<std::string>())) << id;
    // 2 s of a 600 rpm VLP-32C: 12 firings of 55.296 us per packet.
    EXPECT_NEAR(a["lidar"]["packets"].as<double>(), 2.0 / (12 * 55.296e-6), 3) << id;
    if (a["kind"].as<std::string>() == "cav") {
      EXPECT_TRUE(fs::exists(out / a["can"]["log"].as<std::string>())) << id;
    }
  }
  const std::string truth = slurp(out / "truth_vehicles.csv");
  EXPECT_EQ(truth.substr(0, truth.find('\n')),
            "id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,s,d,"
            "visible_by,class,agent,ref_id,ref_x_m,ref_y_m");
  const std::string agents = slurp(out / "truth_agents.csv");
  EXPECT_EQ(agents.substr(0, agents.find('\n')),
            "agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s");
  EXPECT_EQ(std::count(agents.begin(), agents.end(), '\n'), 1 + 20 * 3);
}

TEST(SimProgram, TruthReadsWithTheEvaluatorAndVisibilityIsPlausible) {
  const fs::path& out = default_run();
  std::ifstream in(out / "truth_vehicles.csv");
  metrics::GroundTruthReadReport report;
  const auto rows = metrics::read_ground_truth_csv(in, "truth_vehicles.csv", report);
  ASSERT_TRUE(rows) << rows.status().message();
  EXPECT_EQ(report.skipped, 0U);
  ASSERT_GT(rows->size(), 20U * 40U);
  std::size_t visible = 0;
  for (const metrics::GroundTruthRow& r : *rows) visible += r.visible ? 1 : 0;
  EXPECT_GT(visible, rows->size() / 10);
  EXPECT_LT(visible, rows->size());  // traffic far behind or ahead is out of range
  // CAV2 follows CAV1: every tick, CAV1 (vehicle 1) is seen by CAV2.
  std::istringstream lines(slurp(out / "truth_vehicles.csv"));
  std::string line;
  int cav1_rows = 0, cav1_seen_by_cav2 = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("1,", 0) != 0) continue;
    ++cav1_rows;
    if (line.find("cav2:") != std::string::npos) ++cav1_seen_by_cav2;
  }
  EXPECT_EQ(cav1_rows, 20);
  EXPECT_EQ(cav1_seen_by_cav2, 20);
}

TEST(SimProgram, OutputsDecodeWithTheProjectsDecoders) {
  const fs::path& out = default_run();
  const fs::path work = fresh_dir("decode");
  {
    testing::Process p(kBin + "edge_agent",
                       {"decode-lidar", "--input", (out / "cav1/lidar.pcap").string(), "--model", "vlp32c",
                        "--manual-timing", "--time-source", "sensor", "--out", (work / "pcd").string()},
                       (work / "lidar.log").string());
    ASSERT_EQ(p.wait(60s), 0) << p.output();
    EXPECT_NE(p.output().find("0 bad timestamps"), std::string::npos) << p.output();
    EXPECT_NE(p.output().find("rejected: 0 packets, 0 invalid blocks"), std::string::npos) << p.output();
    std::size_t rotations = 0;
    for (const auto& e : fs::directory_iterator(work / "pcd")) rotations += e.path().extension() == ".pcd" ? 1 : 0;
    EXPECT_NEAR(static_cast<double>(rotations), 20, 1.5);
  }
  for (const std::string f : {"cav1/ins.csv", "cav2/novatel.log", "rsu/nmea.log"}) {
    testing::Process p(kBin + "edge_agent", {"decode-gnss", "--input", (out / f).string(), "--out", (work / "g.csv").string()},
                       (work / "gnss.log").string());
    ASSERT_EQ(p.wait(60s), 0) << p.output();
    const std::string csv = slurp(work / "g.csv");
    const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
    const double expected = f == "cav1/ins.csv" ? 200 : f == "cav2/novatel.log" ? 42 : 2;  // 100 Hz, 20 Hz + BESTPOS 1 Hz, 1 Hz
    EXPECT_GE(static_cast<double>(rows), expected) << f << "\n" << p.output();
  }
  {
    const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
    const YAML::Node cav1 = m["agents"][0];
    testing::Process p(kBin + "edge_agent",
                       {"decode-can", "--input", (out / "cav1/can.log").string(), "--dbc",
                        cav1["can"]["dbc"].as<std::string>(), "--out", (work / "c.csv").string()},
                       (work / "can.log").string());
    ASSERT_EQ(p.wait(60s), 0) << p.output();
    EXPECT_NE(p.output().find("not decoded: 0 frames"), std::string::npos) << p.output();
  }
}

TEST(SimProgram, DetectorMeetsItsAccuracyGoalsOnTheSimulatedDrive) {
  const fs::path& out = default_run();
  const fs::path work = fresh_dir("detect");
  for (const std::string agent : {"cav1", "rsu"}) {
    const fs::path csv = work / (agent + ".csv");
    testing::Process detect(kBin + "edge_agent",
                            {"detect", "--input", (out / agent / "lidar.pcap").string(), "--time-source", "sensor",
                             "--config", kSource + "/deploy/config/sim_" + agent + ".yaml", "--config-section",
                             "detection", "--out", csv.string()},
                            (work / "detect.log").string());
    ASSERT_EQ(detect.wait(120s), 0) << detect.output();
    const fs::path json = work / (agent + ".json");
    testing::Process eval(kBin + "edge_agent",
                          {"detect-eval", "--sim", out.string(), "--agent", agent, "--detections", csv.string(),
                           "--json", json.string()},
                          (work / "eval.log").string());
    ASSERT_EQ(eval.wait(60s), 0) << eval.output();
    std::ifstream in(json);
    const nlohmann::json m = nlohmann::json::parse(in);
    ASSERT_EQ(m["bins"].size(), 3U);
    // The goals: recall >= 0.95 within 40 m for vehicles with >= 20 points,
    // median centre error <= 0.3 m, heading error <= 5 deg.
    std::uint64_t truth = 0, found = 0;
    for (int b = 0; b < 2; ++b) {
      truth += m["bins"][b]["truth"].get<std::uint64_t>();
      found += m["bins"][b]["found"].get<std::uint64_t>();
    }
    ASSERT_GT(truth, 20U) << agent << "\n" << eval.output();
    EXPECT_GE(static_cast<double>(found) / static_cast<double>(truth), 0.95) << agent << "\n" << eval.output();
    EXPECT_LE(m["overall"]["median_centre_error_m"].get<double>(), 0.3) << agent << "\n" << eval.output();
    EXPECT_LE(m["overall"]["median_heading_error_deg"].get<double>(), 5.0) << agent << "\n" << eval.output();
  }
}

TEST(SimProgram, SameSeedGivesByteIdenticalFilesAnotherSeedDoesNot) {
  const fs::path& a = default_run();
  const fs::path b = fresh_dir("again") / "out";
  ASSERT_EQ(run_sim({"--scenario", "default", "--duration", "2", "--seed", "7", "--out", b.string()},
                    b.parent_path() / "log.txt"),
            0);
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_TRUE(slurp(e.path()) == slurp(b / rel)) << rel << " differs";
    ++compared;
  }
  EXPECT_GE(compared, 12U);
  const fs::path c = fresh_dir("other") / "out";
  ASSERT_EQ(run_sim({"--scenario", "default", "--duration", "2", "--seed", "8", "--out", c.string()},
                    c.parent_path() / "log.txt"),
            0);
  EXPECT_NE(slurp(a / "truth_vehicles.csv"), slurp(c / "truth_vehicles.csv"));
  EXPECT_NE(slurp(a / "cav1/lidar.pcap"), slurp(c / "cav1/lidar.pcap"));
}

TEST(SimProgram, GnssDegradationDropsOutagesFlagsFloatAndShiftsJumps) {
  const fs::path dir = fresh_dir("degraded");
  std::string scenario = slurp(kSource + "/deploy/sim/scenarios/default.yaml");
  const std::string cav1_gnss = "    gnss: {format: ins_csv, rate_hz: 100, udp_port: 3001}\n";
  const auto at = scenario.find(cav1_gnss);
  ASSERT_NE(at, std::string::npos);
  scenario.replace(at, cav1_gnss.size(),
                   "    gnss: {format: ins_csv, rate_hz: 100, udp_port: 3001, degradation: {outages: [{start_s: 0.5, "
                   "end_s: 1.0}], rtk_float: [{start_s: 1.0, end_s: 1.5}], rtk_float_sigma_m: 0.2, "
                   "multipath: [{at_s: 1.5, duration_s: 0.2, east_m: 5}]}}\n");
  {
    // Beside the shipped file: its DBC paths are relative to the scenario folder.
    std::ofstream f(kSource + "/deploy/sim/scenarios/.test_degraded_" + std::to_string(::getpid()) + ".yaml");
    f << scenario;
  }
  const fs::path scenario_file = kSource + "/deploy/sim/scenarios/.test_degraded_" + std::to_string(::getpid()) + ".yaml";
  const fs::path out = dir / "out";
  const int rc = run_sim({"--scenario", scenario_file.string(), "--duration", "2", "--seed", "7", "--out", out.string()},
                         dir / "log.txt");
  fs::remove(scenario_file);
  ASSERT_EQ(rc, 0);
  // 100 Hz for 2 s less the 0.5 s outage; the float rows say so, the jump is 5 m east of the undegraded run.
  std::istringstream rows(slurp(out / "cav1/ins.csv"));
  std::string line;
  std::getline(rows, line);
  int n = 0, float_rows = 0;
  double t0 = -1;
  while (std::getline(rows, line)) {
    ++n;
    std::vector<std::string> cells;
    std::istringstream split(line);
    for (std::string c; std::getline(split, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 29U) << line;
    if (t0 < 0) t0 = std::stod(cells[0]);  // the drive starts with a sample
    const double t = std::stod(cells[0]) - t0;
    EXPECT_FALSE(t >= 0.5 - 1e-6 && t < 1.0 - 1e-6) << line;
    const bool is_float = cells[27] == "3";  // FixQuality: RTK float
    if (is_float) {
      EXPECT_EQ(cells[18], "0.2000") << line;  // PosEastStdev: the float sigma
    }
    float_rows += is_float ? 1 : 0;
  }
  EXPECT_EQ(n, 150);
  EXPECT_EQ(float_rows, 50);
  // Against the same drive undegraded: the same rows before the outage, 5 m east in the jump.
  std::map<std::string, std::vector<double>> plain;
  std::istringstream plain_rows(slurp(default_run() / "cav1/ins.csv"));
  std::getline(plain_rows, line);
  while (std::getline(plain_rows, line)) {
    std::vector<double> cells;
    std::istringstream split(line);
    for (std::string c; std::getline(split, c, ',');) cells.push_back(std::stod(c));
    plain[line.substr(0, line.find(','))] = cells;
  }
  std::istringstream again(slurp(out / "cav1/ins.csv"));
  std::getline(again, line);
  int same = 0, jumped = 0;
  while (std::getline(again, line)) {
    std::vector<double> cells;
    std::istringstream split(line);
    for (std::string c; std::getline(split, c, ',');) cells.push_back(std::stod(c));
    const auto& p = plain.at(line.substr(0, line.find(',')));
    const double t = cells[0] - t0;
    const double east_m = (cells[4] - p[4]) * std::cos(p[3] * std::numbers::pi / 180) * 111'319.5;  // WGS84 equator degree
    if (t < 0.5 - 1e-6) {
      EXPECT_EQ(cells, p) << line;
      ++same;
    } else if (t >= 1.5 - 1e-6 && t < 1.7 - 1e-6) {
      EXPECT_NEAR(east_m, 5.0, 0.5) << line;
      ++jumped;
    }
  }
  EXPECT_EQ(same, 50);
  EXPECT_EQ(jumped, 20);
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  const YAML::Node g = m["agents"][0]["gnss"];
  EXPECT_EQ(g["samples"].as<int>(), 150);
  ASSERT_EQ(g["outages"].size(), 1U);
  EXPECT_DOUBLE_EQ(g["outages"][0][1].as<double>(), 1.0);
  EXPECT_DOUBLE_EQ(g["multipath"][0]["offset_m"][0].as<double>(), 5.0);
  EXPECT_FALSE(m["agents"][1]["gnss"]["outages"]);  // the other agents are undegraded
}

TEST(SimProgram, GroundProfileIsTheGroundTheLidarSees) {
  const fs::path& out = default_run();
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  std::istringstream rows(slurp(out / m["truth"]["ground"].as<std::string>()));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "u_m,x_m,y_m,z_m");
  int n = 0;
  while (std::getline(rows, line)) {
    double u = 0, x = 0, y = 0, z = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &u, &x, &y, &z), 4) << line;
    EXPECT_NEAR(z, 0.01 * u, 1e-4) << line;  // the default scenario's 1 % grade from elevation 0
    ++n;
  }
  EXPECT_EQ(n, 3001);  // every metre of the 3 km road (2.6 km of straights and a 400 m curve)
}

TEST(SimProgram, BadScenarioFileGetsOneClearError) {
  const fs::path dir = fresh_dir("bad");
  {
    std::ofstream f(dir / "bad.yaml");
    f << "name: broken\ntraffic:\n  vehicles: 10\n  idm_speed: 3\n";
  }
  testing::Process p(kBin + "cooptraj-sim", {"--scenario", (dir / "bad.yaml").string(), "--out", (dir / "out").string()},
                     (dir / "log.txt").string());
  const int rc = p.wait(30s);
  EXPECT_NE(rc, 0);
  const std::string text = p.output();
  EXPECT_NE(text.find("bad.yaml"), std::string::npos) << text;
  EXPECT_NE(text.find("traffic.idm_speed"), std::string::npos) << text;
  testing::Process missing(kBin + "cooptraj-sim", {"--scenario", "no_such_scenario", "--out", (dir / "out").string()},
                           (dir / "log2.txt").string());
  EXPECT_NE(missing.wait(30s), 0);
  EXPECT_NE(missing.output().find("no_such_scenario.yaml"), std::string::npos) << missing.output();
}

TEST(SimProgram, UrbanScenarioDrivesTheRealNetworkAndCountsTurnMovements) {
  const fs::path map = fs::path(COOPTRAJ_SHARED_DATA_DIR) / "maps/lanelet2/mapping_example.osm";
  if (!fs::exists(map)) GTEST_SKIP() << "shared data missing: " << map;
  const fs::path dir = fresh_dir("urban");
  const fs::path out = dir / "out";
  ASSERT_EQ(run_sim({"--scenario", "urban", "--duration", "20", "--seed", "3", "--out", out.string()}, dir / "log.txt"), 0);
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  EXPECT_EQ(m["scenario"].as<std::string>(), "urban");
  EXPECT_EQ(fs::path(m["road"]["network"].as<std::string>()).filename(), "mapping_example.osm");
  EXPECT_EQ(m["truth"]["turn_movements"].as<std::string>(), "turn_movements.csv");
  EXPECT_FALSE(m["truth"]["ground"]) << "no freeway ground profile on a network";
  ASSERT_EQ(m["agents"].size(), 3U);
  for (const YAML::Node& a : m["agents"]) {
    EXPECT_TRUE(fs::exists(out / a["lidar"]["pcap"].as<std::string>())) << a["id"];
    EXPECT_NEAR(a["lidar"]["packets"].as<double>(), 20.0 / (12 * 55.296e-6), 3) << a["id"];
  }
  // Every vehicle on a lanelet of the network, the pedestrians beside them; the CAVs among them; the RSU sees
  // the junction's traffic.
  std::ifstream in(out / "truth_vehicles.csv");
  metrics::GroundTruthReadReport report;
  ASSERT_TRUE(metrics::read_ground_truth_csv(in, "truth_vehicles.csv", report).is_ok());
  const std::string truth = slurp(out / "truth_vehicles.csv");
  std::size_t rows = 0, off_map = 0, seen_by_rsu = 0, pedestrian_rows = 0, pedestrians_on_lanelets = 0,
              cyclist_rows = 0;
  std::set<std::string> agents;
  std::istringstream lines(truth);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    ASSERT_GE(f.size(), 19U) << line;
    if (f[17] == "pedestrian") {
      ++pedestrian_rows;
      pedestrians_on_lanelets += f[11] != "0" ? 1 : 0;
      continue;
    }
    cyclist_rows += f[17] == "cyclist" ? 1 : 0;
    off_map += f[11] == "0" ? 1 : 0;
    seen_by_rsu += f[16].find("rsu:") != std::string::npos ? 1 : 0;
    if (!f[18].empty()) agents.insert(f[18]);
  }
  EXPECT_EQ(report.skipped, 0U);
  EXPECT_GT(rows, 200U * 20);
  EXPECT_EQ(off_map, 0U) << "a vehicle off the map";
  EXPECT_EQ(m["stats"]["pedestrians"].as<int>(), 24);
  EXPECT_GT(m["stats"]["sidewalk_m"].as<double>(), 500.0);
  EXPECT_EQ(pedestrian_rows, 24U * 200);
  EXPECT_EQ(pedestrians_on_lanelets, 0U) << "people on the sidewalks, not on the road";
  EXPECT_EQ(cyclist_rows, 6U * 200) << "six cyclists kept on the network";
  EXPECT_EQ(agents, (std::set<std::string>{"cav1", "cav2"}));
  EXPECT_GT(seen_by_rsu, 200U);
  // Turn movements: one row per junction passage.
  const std::string turns = slurp(out / "turn_movements.csv");
  EXPECT_EQ(turns.substr(0, turns.find('\n')), "vehicle_id,entered_s,left_s,approach_lanelet,exit_lanelet,turn");
  EXPECT_GE(std::count(turns.begin(), turns.end(), '\n'), 10);
  EXPECT_EQ(m["stats"]["junction_passages"].as<long>() + 1, std::count(turns.begin(), turns.end(), '\n'));
  // Signals: the six heads of the busiest junction, each shown from the start, changing along its plan
  // (20 s: at least one change of some head).
  EXPECT_EQ(m["truth"]["signals"].as<std::string>(), "signals.csv");
  EXPECT_EQ(m["stats"]["signal_heads"].as<int>(), 6);
  const std::string lights = slurp(out / "signals.csv");
  EXPECT_EQ(lights.substr(0, lights.find('\n')), "time,signal_id,plan,phase,approach_lanelets,state");
  std::set<std::string> heads, states;
  std::istringstream light_lines(lights);
  std::getline(light_lines, line);
  std::size_t changes = 0;
  while (std::getline(light_lines, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    ASSERT_EQ(f.size(), 6U) << line;
    if (!heads.insert(f[1]).second) ++changes;
    states.insert(f[5]);
  }
  EXPECT_EQ(heads.size(), 6U);
  EXPECT_GT(changes, 0U);
  EXPECT_TRUE(states.count("red") && states.count("green")) << lights;

  // A network that is no map is one clear error naming it.
  testing::Process bad(kBin + "cooptraj-sim",
                       {"--scenario", "urban", "--out", (dir / "bad").string(), "--set", "road.network=" + (dir / "none.osm").string()},
                       (dir / "bad_log.txt").string());
  EXPECT_NE(bad.wait(30s), 0);
  EXPECT_NE(bad.output().find((dir / "none.osm").string()), std::string::npos) << bad.output();
}

/// The Velodyne packet's own stamp minus its arrival, from the microseconds past the hour it carries [ns].
DurationNs stamp_minus_arrival_ns(const std::vector<std::uint8_t>& packet, TimestampNs arrival_ns) {
  constexpr std::int64_t kHourNs = 3'600'000'000'000;
  const std::uint32_t us = static_cast<std::uint32_t>(packet[1200]) | (static_cast<std::uint32_t>(packet[1201]) << 8U) |
                           (static_cast<std::uint32_t>(packet[1202]) << 16U) |
                           (static_cast<std::uint32_t>(packet[1203]) << 24U);
  std::int64_t d = static_cast<std::int64_t>(us) * 1000 - arrival_ns % kHourNs;
  if (d > kHourNs / 2) d -= kHourNs;
  if (d < -kHourNs / 2) d += kHourNs;
  return d;
}

TEST(SimProgram, LiveModeStreamsLidarPacketsAtRealTimeStampedWhenTheyAreSent) {
  const fs::path dir = fresh_dir("live");
  // Ports of this test process only, so parallel runs do not collide.
  const int port = 21000 + static_cast<int>(::getpid() % 4000) * 2;
  {
    std::ofstream f(dir / "live.yaml");
    f << "agents:\n"
      << "  - {id: cav1, lane: 2, start_u_m: 240, lidar: {udp_port: " << port << "}, gnss: {udp_port: " << port + 1
      << "}}\n";
  }
  lidar_io::UdpSourceConfig config;
  config.bind_address = "127.0.0.1";
  config.port = static_cast<std::uint16_t>(port);
  lidar_io::UdpPacketSource source(config);
  const fs::path out = dir / "out";
  testing::Process p(kBin + "cooptraj-sim",
                     {"--scenario", (dir / "live.yaml").string(), "--duration", "1", "--live", "--out", out.string()},
                     (dir / "log.txt").string());
  std::atomic<bool> stop{false};
  std::size_t packets = 0;
  bool manifest_before_data = false, map_before_data = false;
  TimestampNs first = 0, last = 0;
  std::vector<DurationNs> leads_ns;  // packet stamp - arrival
  std::thread receiver([&] {
    while (!stop) {
      if (auto packet = source.next()) {
        if (packet->bytes.size() != 1206) continue;
        if (packets++ == 0) {
          manifest_before_data = fs::exists(out / "manifest.yaml");
          map_before_data = fs::exists(out / "map.osm");
        }
        if (first == 0) first = packet->stamp_ns;
        last = packet->stamp_ns;
        leads_ns.push_back(stamp_minus_arrival_ns(packet->bytes, packet->stamp_ns));
      }
    }
  });
  const int rc = p.wait(30s);
  std::this_thread::sleep_for(300ms);
  stop = true;
  receiver.join();
  EXPECT_EQ(rc, 0) << p.output();
  EXPECT_GT(packets, 1400U);  // 1 s: ~1507 packets
  // Paced at real time: the packets of 1 s arrive over about 1 s.
  EXPECT_GT(static_cast<double>(last - first) * 1e-9, 0.8);
  // The agents and the server need the ports and the map before the first datagram.
  EXPECT_TRUE(manifest_before_data);
  EXPECT_TRUE(map_before_data);
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  EXPECT_TRUE(m["live"].as<bool>());
  EXPECT_EQ(m["agents"][0]["lidar"]["udp_port"].as<int>(), port);
  EXPECT_GT(m["agents"][0]["lidar"]["packets"].as<int>(), 1400);  // rewritten with the counts after the drive
  // The drive starts on the clock's 100 ms tick grid (a live-clock server's), and what was sent is recorded.
  EXPECT_EQ(m["start_time_ns"].as<std::int64_t>() % 100'000'000, 0);
  EXPECT_EQ(m["agents"][0]["lidar"]["pcap"].as<std::string>(), "cav1/lidar.pcap");
  EXPECT_GT(fs::file_size(out / "cav1" / "lidar.pcap"), 1400U * 1206U);
  // Stamps never lead their arrival (a packet is stamped at its first firing and sent after its last,
  // 1.3 ms later): a server with sync.max_future 50 ms accepts every frame, at any launch instant.
  // A loaded machine can only make packets late, so only a lead fails this test.
  ASSERT_FALSE(leads_ns.empty());
  std::sort(leads_ns.begin(), leads_ns.end());
  EXPECT_LE(leads_ns.back(), 1'000'000) << "the most a stamp led its arrival [ns]";
  EXPECT_GT(leads_ns[leads_ns.size() / 2], -100'000'000) << "median packet more than 100 ms late";
}

TEST(SimProgram, LiveModeSendsEachCavsCanFramesAsCannelloniDatagramsOnItsPort) {
  const fs::path dir = fresh_dir("live_can");
  // Every port bound here first (any free one), so no other test's listener gets this run's datagrams.
  const SystemClock clock;
  can_io::UdpCanConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;
  can_io::UdpCanBus bus(config, clock);
  lidar_io::UdpSourceConfig sink;  // LiDAR and GNSS datagrams end here, unread
  sink.bind_address = "127.0.0.1";
  sink.port = 0;
  const lidar_io::UdpPacketSource lidar_sink(sink), gnss_sink(sink);
  const fs::path dbc = kSource + "/deploy/sim/dbc/cooptraj_sim_tesla.dbc";
  {
    std::ofstream f(dir / "can.yaml");
    f << "agents:\n"
      << "  - {id: cav1, lane: 2, start_u_m: 240, lidar: {udp_port: " << lidar_sink.bound_port()
      << "}, gnss: {udp_port: " << gnss_sink.bound_port() << "},\n"
      << "     can: {dbc: " << dbc.string() << ", mapping: " << kSource
      << "/deploy/sim/can/cav1_tesla.yaml, udp_port: " << bus.bound_port() << "}}\n";
  }
  const fs::path out = dir / "out";
  testing::Process p(kBin + "cooptraj-sim",
                     {"--scenario", (dir / "can.yaml").string(), "--duration", "1", "--live", "--out", out.string()},
                     (dir / "log.txt").string());
  std::atomic<bool> stop{false};
  std::vector<can::CanFrame> frames;
  std::thread receiver([&] {
    while (!stop) {
      if (auto f = bus.receive(50 * kNsPerMs)) frames.push_back(std::move(f.value()));
    }
  });
  const int rc = p.wait(30s);
  std::this_thread::sleep_for(300ms);
  stop = true;
  receiver.join();
  ASSERT_EQ(rc, 0) << p.output();

  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  const YAML::Node can = m["agents"][0]["can"];
  EXPECT_EQ(can["udp_port"].as<int>(), bus.bound_port());
  // Every frame of the drive arrived, decodable, none lost or rejected, the frames of an instant together.
  ASSERT_GT(can["frames"].as<std::size_t>(), 100U);
  EXPECT_EQ(frames.size(), can["frames"].as<std::size_t>());
  const can_io::CanBusCounters c = bus.counters();
  EXPECT_EQ(c.rejected, 0U);
  EXPECT_EQ(c.lost_datagrams, 0U);
  EXPECT_EQ(bus.datagram_counters().out_of_order, 0U);
  EXPECT_LT(bus.datagram_counters().datagrams, frames.size());
  std::ifstream dbc_in(dbc);
  const can::DbcDatabase database = can::parse_dbc(dbc_in, dbc.string());
  const can::DbcDecoder decoder(database);
  for (const can::CanFrame& f : frames) EXPECT_TRUE(decoder.decode(f)) << std::hex << f.id;
  // Paced at real time: the frames of 1 s arrive over about 1 s.
  ASSERT_FALSE(frames.empty());
  EXPECT_GT(static_cast<double>(frames.back().receive_stamp_ns - frames.front().receive_stamp_ns) * 1e-9, 0.8);
}

}  // namespace
}  // namespace cooptraj::sim
