// The documented configurations deploy/config/fusion_server.yaml,
// deploy/config/edge_agent.yaml and deploy/config/map_build.yaml list every key the bindings read,
// each at its built-in default (config::audit_file): a key added to a binding,
// a changed default or a key the binding dropped fails here, naming the file
// and key.

#include <gtest/gtest.h>

#include "cooptraj/hdmap/map_builder.hpp"
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "edge_agent_app.hpp"
#include "fusion_server_app.hpp"

namespace {

namespace config = cooptraj::config;
namespace fs = std::filesystem;

const fs::path kConfigDir = fs::path(COOPTRAJ_SOURCE_DIR) / "deploy/config";

/// Values the files set on purpose to other than the default (each file says so beside the key): the
/// shipped DDS profiles, and a roof-mounted LiDAR in the agent's example.
const std::map<std::string, std::string> kServerChoices = {{"dds.config_file", "../dds/fastdds_profiles.xml"}};
const std::map<std::string, std::string> kAgentChoices = {{"dds.config_file", "../dds/fastdds_profiles.xml"},
                                                          {"agent.lidar_mount.x", "1.0"},
                                                          {"agent.lidar_mount.z", "1.8"}};

/// The audit problems of `T` loaded from `root` (the file `file`); a load error is one problem.
template <typename T>
std::vector<std::string> problems(const YAML::Node& root, const fs::path& file,
                                  const std::map<std::string, std::string>& chosen) {
  try {
    return config::audit_yaml<T>(root, file.string(), {}, config::folder_of(file)).problems(chosen);
  } catch (const cooptraj::ConfigError& e) {
    return {e.what()};
  }
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// `text` with the prefix `marker` taken off every line that starts with it.
std::string uncomment(const std::string& text, const std::string& marker) {
  std::istringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    out += (line.starts_with(marker) ? line.substr(marker.size()) : line) + '\n';
  }
  return out;
}

TEST(DeployConfig, FusionServerYamlListsEveryKeyAtItsDefault) {
  const fs::path file = kConfigDir / "fusion_server.yaml";
  EXPECT_EQ(problems<cooptraj::fusion::FusionServerConfig>(config::parse_file(file), file, kServerChoices),
            std::vector<std::string>{});
}

TEST(DeployConfig, MapBuildYamlListsEveryKeyAtItsDefault) {
  const fs::path file = kConfigDir / "map_build.yaml";
  std::vector<std::string> found;
  try {
    found = config::audit_yaml<cooptraj::hdmap::MapBuildConfig>(config::parse_file(file), file.string(), "map_build",
                                                                 config::folder_of(file))
                .problems({});
  } catch (const cooptraj::ConfigError& e) {
    found = {e.what()};
  }
  EXPECT_EQ(found, std::vector<std::string>{});
}

TEST(DeployConfig, EdgeAgentYamlListsEveryKeyOfTheScriptedDriveAtItsDefault) {
  const fs::path file = kConfigDir / "edge_agent.yaml";
  EXPECT_EQ(problems<cooptraj::edge::EdgeAgentConfig>(config::parse_file(file), file, kAgentChoices), std::vector<std::string>{});
}

TEST(DeployConfig, EdgeAgentYamlListsEveryKeyOfTheSensorAgentAtItsDefault) {
  // The file runs the scripted drive; its `#| ` lines hold what source.kind: sensors adds and `#+ ` lines
  // the sections that are on when present (fixed_pose, camera, detection.cnn_seg). Both uncommented, with
  // source.kind: sensors and without the scripted drive's source.path, it is the sensor agent's every key.
  const fs::path file = kConfigDir / "edge_agent.yaml";
  const std::string text = read_text(file);
  ASSERT_NE(text.find("\n#| lidar:"), std::string::npos) << file << " has no '#| ' sensor lines";
  ASSERT_NE(text.find("\n#+ fixed_pose:"), std::string::npos) << file << " has no '#+ ' optional sections";
  YAML::Node root = config::parse_string(uncomment(uncomment(text, "#| "), "#+ "), file.string());
  root["source"]["kind"] = "sensors";
  ASSERT_TRUE(root["source"].remove("path"));
  auto chosen = kAgentChoices;
  chosen.emplace("source.kind", "sensors");
  EXPECT_EQ(problems<cooptraj::edge::EdgeAgentConfig>(root, file, chosen), std::vector<std::string>{});
}

/// The error of loading `yaml` as the server's file `fusion_server.yaml` in a fresh folder, and its absolute path.
std::pair<std::string, std::string> server_file_error(const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_server_config_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "fusion_server.yaml";
  std::ofstream(file) << yaml;
  std::string what = "no error";
  try {
    (void)config::load_file<cooptraj::fusion::FusionServerConfig>(file);
  } catch (const cooptraj::ConfigError& e) {
    what = e.what();
  }
  fs::remove_all(dir);
  return {what, file.string()};
}

TEST(ServerConfigErrors, AnUnknownModeSpellingNamesTheFileTheKeyAndTheChoices) {
  const auto [what, file] = server_file_error("dds: {}\nrun:\n  clock: dta\n");
  EXPECT_EQ(what, file + ":3:10: run.clock: 'dta' is not one of: live, data (did you mean 'data'?)");
  const auto [frame, frame_file] = server_file_error("dds: {}\nmap_frame: {kind: enu}\n");
  EXPECT_NE(frame.find(frame_file + ":2:19: map_frame.kind: 'enu' is not one of: utm, local_enu"), std::string::npos)
      << frame;
}

TEST(ServerConfigErrors, ZeroOrNegativeDurationsAreErrorsAtTheirKeys) {
  const auto [period, file] = server_file_error("dds: {}\nrun:\n  status_period: 0s\n");
  EXPECT_EQ(period, file + ":3:18: run.status_period: must be positive");
  EXPECT_NE(server_file_error("dds: {}\nrun:\n  duration: -1s\n").first.find("run.duration: must not be negative"),
            std::string::npos);
  EXPECT_NE(server_file_error("dds: {}\nrun:\n  exit_when_idle: -1s\n").first.find("run.exit_when_idle: must not"),
            std::string::npos);
  EXPECT_NE(server_file_error("dds: {}\nagents:\n  stale_after: 0s\n").first.find("agents.stale_after: must be positive"),
            std::string::npos);
  EXPECT_NE(server_file_error("dds: {}\noutput:\n  rotate_age: -1h\n").first.find("output.rotate_age: must not be"),
            std::string::npos);
}

TEST(ServerConfigErrors, TheEndpointsQosIsAProfileName) {
  const auto [what, file] = server_file_error("dds: {}\nqos:\n  detections: best_effort\n");
  EXPECT_NE(what.find(file + ":3:15: qos.detections: 'best_effort' is not one of"), std::string::npos) << what;
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_server_qos_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "s.yaml") << "dds: {}\nqos: {detections: sensor_stream, tracks: reliable_keep_all}\n";
  const auto c = config::load_file<cooptraj::fusion::FusionServerConfig>(dir / "s.yaml");
  fs::remove_all(dir);
  EXPECT_EQ(c.qos.detections, "sensor_stream");
  EXPECT_EQ(c.qos.ego_state, "reliable");
  EXPECT_EQ(c.qos.tracks, "reliable_keep_all");
}

TEST(ServerConfigErrors, AnOutOfRangeValueNamesTheFileAndTheFullKey) {
  // A per-key range, checked by the tracker's own check (the one its constructor runs).
  const auto [range, file] = server_file_error("dds: {}\nengine:\n  tracker:\n    max_distance_m: -1\n");
  EXPECT_EQ(range, file + ":4:21: engine.tracker.max_distance_m: must be > 0 (got -1)");
  // The libraries' own checks (the ones their constructors run), at the key in the file.
  const auto [sync, sync_file] = server_file_error("dds: {}\nengine:\n  pipeline:\n    sync:\n      period: 0ms\n");
  EXPECT_EQ(sync, sync_file + ":5:15: engine.pipeline.sync.period: must be > 0s (got 0s)");
  const auto [coast, coast_file] = server_file_error("dds: {}\nengine:\n  tracker:\n    max_tentative_coast: -2s\n");
  EXPECT_EQ(coast, coast_file + ":4:26: engine.tracker.max_tentative_coast: must be >= 0s (got -2s)");
  const auto [box, box_file] = server_file_error(
      "dds: {}\nengine:\n  pipeline:\n    projection: {min_box_size: 3, max_box_height: 2}\n");
  EXPECT_EQ(box, box_file + ":4:32: engine.pipeline.projection.min_box_size: must not exceed max_box_length, "
                            "max_box_width or max_box_height");
}

}  // namespace
