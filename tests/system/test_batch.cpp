// System test of `fusion_server batch`: cooptraj-sim writes a short drive; the
// real programs run it live over loopback DDS (three edge agents, the fusion
// server on the data clock, cooptraj-bag recording the traffic); then the
// batch mode processes (a) the DDS recording and (b) the agents' raw sensor
// recordings, and `fusion_server compare` measures how far the tables agree.

#include <gtest/gtest.h>

#include <cstdlib>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dds_test_support.hpp"
#include "process.hpp"
#include "text_file.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::Process;
using testing::read_text;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;
const std::string kConfig = kSource + "/deploy/config/";
constexpr int kSimSeconds = 10;

std::size_t line_count(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class BatchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("cooptraj_batch_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Process sim(kBin + "cooptraj-sim",
                {"--scenario", "default", "--duration", std::to_string(kSimSeconds), "--seed", "5", "--out",
                 (dir_ / "sim").string(), "--quiet"},
                (dir_ / "sim.log").string());
    sim_ok_ = sim.wait(milliseconds(60000)) == 0;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("COOPTRAJ_KEEP_TEST_DIR")) fs::remove_all(dir_);
  }
  void SetUp() override { ASSERT_TRUE(sim_ok_) << read_text(dir_ / "sim.log"); }

  /// `fusion_server batch` into dir_/`out`; returns the exit code (its log in dir_/`out`.log).
  static int batch(const std::string& out, const std::vector<std::string>& inputs) {
    std::vector<std::string> args = {"batch",
                                     "-c",
                                     kConfig + "sim_server.yaml",
                                     "--set",
                                     "output.directory=" + (dir_ / out).string(),
                                     "--set",
                                     "world.map=" + (dir_ / "sim" / "map.osm").string()};
    args.insert(args.end(), inputs.begin(), inputs.end());
    Process p(kBin + "fusion_server", args, (dir_ / (out + ".log")).string());
    return p.wait(milliseconds(120000));
  }
  static std::vector<std::string> raw_agents() {
    return {"--agent", kConfig + "sim_cav1.yaml", "--agent", kConfig + "sim_cav2.yaml", "--agent",
            kConfig + "sim_rsu.yaml", "--agent-set", "source.data_dir=" + (dir_ / "sim").string()};
  }
  /// `fusion_server compare` of two tables, as JSON.
  static nlohmann::json compare(const std::string& a, const std::string& b) {
    const fs::path json = dir_ / (a + "_vs_" + b + ".json");
    Process p(kBin + "fusion_server",
              {"compare", (dir_ / a / "tracks.csv").string(), (dir_ / b / "tracks.csv").string(), "--json",
               json.string()},
              (dir_ / (a + "_vs_" + b + ".log")).string());
    EXPECT_EQ(p.wait(milliseconds(60000)), 0) << p.output();
    return nlohmann::json::parse(read_text(json));
  }

  static inline fs::path dir_;
  static inline bool sim_ok_ = false;
};

TEST_F(BatchTest, RawSensorBatchIsDeterministicAndIndependentOfThreadCount) {
  std::vector<std::string> one = raw_agents();
  one.insert(one.end(), {"--agent-threads", "1"});
  ASSERT_EQ(batch("raw_serial", one), 0) << read_text(dir_ / "raw_serial.log");
  ASSERT_EQ(batch("raw_parallel", raw_agents()), 0) << read_text(dir_ / "raw_parallel.log");
  const std::string a = read_text(dir_ / "raw_serial" / "tracks.csv");
  EXPECT_GT(line_count(dir_ / "raw_serial" / "tracks.csv"), 200u);  // 10 s of a busy freeway
  EXPECT_EQ(a, read_text(dir_ / "raw_parallel" / "tracks.csv")) << "agents in parallel changed the table";
  const auto summary = nlohmann::json::parse(read_text(dir_ / "raw_parallel" / "summary.json"));
  EXPECT_EQ(summary["agents"].size(), 3u);
  EXPECT_NEAR(summary["batch"]["data_seconds"].get<double>(), kSimSeconds, 1.0);
  EXPECT_EQ(summary["frames_rejected"].get<int>(), 0);
}

TEST_F(BatchTest, LiveRunAndBatchOfItsRecordingsGiveTheSameTable) {
  const int domain = testing::test_domain_id(88);
  const std::string profile = kSource + "/tests/dds/profiles/fastdds_loopback.xml";
  const std::vector<std::string> dds = {"--set", "dds.domain_id=" + std::to_string(domain), "--set",
                                        "dds.config_file=" + profile, "--set",
                                        "dds.fastdds_participant_profile=cooptraj_test_loopback"};
  std::vector<std::string> server_args = {"run", "-c", kConfig + "sim_server.yaml", "--set",
                                          "output.directory=" + (dir_ / "live").string(), "--set",
                                          "world.map=" + (dir_ / "sim" / "map.osm").string()};
  server_args.insert(server_args.end(), dds.begin(), dds.end());
  Process server(kBin + "fusion_server", server_args, (dir_ / "live_server.log").string());
  Process recorder(kBin + "cooptraj-bag",
                   {"record", "-o", (dir_ / "bag").string(), "--domain", std::to_string(domain), "--profile-file",
                    profile, "--fastdds-profile", "cooptraj_test_loopback"},
                   (dir_ / "record.log").string());
  // Agents start together on one timeline (as the demo does).
  const auto start_at = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch() + std::chrono::seconds(3))
                            .count();
  std::vector<std::unique_ptr<Process>> agents;
  for (const std::string agent : {"cav1", "cav2", "rsu"}) {
    std::vector<std::string> args = {"run", "-c", kConfig + "sim_" + agent + ".yaml", "--set",
                                     "source.data_dir=" + (dir_ / "sim").string(), "--set", "source.speed=1",
                                     "--set", "source.start_at_ns=" + std::to_string(start_at)};
    args.insert(args.end(), dds.begin(), dds.end());
    agents.push_back(std::make_unique<Process>(kBin + "edge_agent", args, (dir_ / ("live_" + agent + ".log")).string()));
  }
  for (auto& a : agents) ASSERT_EQ(a->wait(milliseconds(60000)), 0) << a->output();
  ASSERT_EQ(server.wait(milliseconds(30000)), 0) << server.output();
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(milliseconds(20000)), 0) << recorder.output();

  ASSERT_EQ(batch("from_bag", {"--bag", (dir_ / "bag").string()}), 0) << read_text(dir_ / "from_bag.log");
  ASSERT_EQ(batch("from_raw", raw_agents()), 0) << read_text(dir_ / "from_raw.log");

  // The DDS recording holds exactly what the agents computed from their sensors:
  // the two batch inputs give the same table (CDR keeps the boxes' float32 fields).
  const auto raw_vs_bag = compare("from_raw", "from_bag");
  EXPECT_GE(raw_vs_bag["fraction_a_paired"].get<double>(), 0.999) << raw_vs_bag.dump();
  EXPECT_GE(raw_vs_bag["fraction_b_paired"].get<double>(), 0.999) << raw_vs_bag.dump();
  EXPECT_LE(raw_vs_bag["position_diff_max_m"].get<double>(), 0.01) << raw_vs_bag.dump();

  // Live and batch differ only where frames reached the live server in a
  // different order or too late for their tick (or a live agent dropped a
  // rotation): the stated tolerance is >= 85 % of the rows of each paired
  // within 1 m, the median pair within 5 cm.
  const auto live_vs_bag = compare("live", "from_bag");
  EXPECT_GE(live_vs_bag["fraction_a_paired"].get<double>(), 0.85) << live_vs_bag.dump();
  EXPECT_GE(live_vs_bag["fraction_b_paired"].get<double>(), 0.85) << live_vs_bag.dump();
  EXPECT_LE(live_vs_bag["position_diff_p50_m"].get<double>(), 0.05) << live_vs_bag.dump();
}

TEST_F(BatchTest, BadInputsFailWithOneClearErrorNamingThem) {
  // A live input cannot be processed offline.
  EXPECT_EQ(batch("live_input", {"--agent", kConfig + "sim_cav1.yaml", "--agent-set",
                                 "source.data_dir=" + (dir_ / "sim").string(), "--agent-set", "cav1:lidar.input=udp"}),
            2);
  EXPECT_NE(read_text(dir_ / "live_input.log").find("offline processing needs recorded inputs"), std::string::npos)
      << read_text(dir_ / "live_input.log");
  // A recording that is not a bag.
  fs::create_directories(dir_ / "garbage_bag");
  std::ofstream(dir_ / "garbage_bag" / "garbage_bag_0.db3") << "this is not sqlite";
  EXPECT_EQ(batch("garbage", {"--bag", (dir_ / "garbage_bag").string()}), 1);
  EXPECT_NE(read_text(dir_ / "garbage.log").find("garbage_bag"), std::string::npos) << read_text(dir_ / "garbage.log");
  // A missing recording of one agent names the agent's config and the file.
  EXPECT_EQ(batch("missing", {"--agent", kConfig + "sim_cav1.yaml", "--agent-set",
                              "source.data_dir=" + (dir_ / "nowhere").string()}),
            1);
  EXPECT_NE(read_text(dir_ / "missing.log").find("sim_cav1.yaml"), std::string::npos) << read_text(dir_ / "missing.log");
  // One agent given twice, and an override for an agent that is not there: configuration errors.
  const std::string sim = "source.data_dir=" + (dir_ / "sim").string();
  EXPECT_EQ(batch("twice", {"--agent", kConfig + "sim_cav1.yaml", "--agent", kConfig + "sim_cav1.yaml", "--agent-set", sim}),
            2);
  EXPECT_NE(read_text(dir_ / "twice.log").find("agent.id 'cav1' is also the id of"), std::string::npos)
      << read_text(dir_ / "twice.log");
  EXPECT_EQ(batch("nosuch", {"--agent", kConfig + "sim_cav1.yaml", "--agent-set", sim, "--agent-set", "cav9:lidar.port=1"}),
            2);
  EXPECT_NE(read_text(dir_ / "nosuch.log").find("no --agent has agent.id 'cav9' (agents: cav1)"), std::string::npos)
      << read_text(dir_ / "nosuch.log");
  // Nothing to do: a configuration error (exit 2).
  EXPECT_EQ(batch("nothing", {}), 2);
  EXPECT_NE(read_text(dir_ / "nothing.log").find("nothing to process"), std::string::npos) << read_text(dir_ / "nothing.log");
}

}  // namespace
}  // namespace cooptraj
