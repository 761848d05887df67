// Unit tests of the shared app layer (common/app): the dds / map_frame / log
// configuration sections, participant_config, resolve_path and run_main's exit
// codes; and the edge_agent program's configuration (EdgeAgentConfig), whose
// binding is compiled into this test from edge_agent/app. All YAML is in memory.

#include "cooptraj/app/app.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <vector>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "edge_agent_app.hpp"
#include "sensor_agent.hpp"

namespace {

namespace app = cooptraj::app;
namespace config = cooptraj::config;
namespace dds = cooptraj::dds;
namespace fs = std::filesystem;
using cooptraj::ConfigError;

/// The message of the ConfigError that loading `yaml` as `T` throws ("" if none).
template <typename T>
std::string load_error(const std::string& yaml, std::string_view root_key = {}) {
  try {
    (void)config::load_string<T>(yaml, "test.yaml", root_key);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// `haystack` contains `needle`, with both printed on failure.
::testing::AssertionResult contains(const std::string& haystack, const std::string& needle) {
  if (haystack.find(needle) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << haystack << "' does not contain '" << needle << "'";
}

/// A section under its own key, as in a program's file ("dds:\n  ...").
struct DdsFile {
  app::DdsSection dds;
};
void bind(config::Node& node, DdsFile& f) { node.optional("dds", f.dds); }

struct MapFrameFile {
  app::MapFrameSection map_frame;
};
void bind(config::Node& node, MapFrameFile& f) { node.optional("map_frame", f.map_frame); }

struct LogFile {
  cooptraj::log::LogConfig log;
};
void bind(config::Node& node, LogFile& f) { node.optional("log", f.log); }

// ---------------------------------------------------------------- dds --

TEST(DdsSection, EmptySectionKeepsTheDefaults) {
  const DdsFile f = config::load_string<DdsFile>("dds: {}\n", "test.yaml");
  EXPECT_EQ(f.dds.vendor, "fastdds");
  EXPECT_EQ(f.dds.domain_id, 0);
  EXPECT_TRUE(f.dds.config_file.empty());
  EXPECT_EQ(f.dds.fastdds_participant_profile, "cooptraj_participant");
  const DdsFile absent = config::load_string<DdsFile>("", "test.yaml");
  EXPECT_EQ(absent.dds.vendor, "fastdds");
}

TEST(DdsSection, ReadsEveryKey) {
  const DdsFile f = config::load_string<DdsFile>(
      "dds:\n"
      "  vendor: cyclonedds\n"
      "  domain_id: 232\n"
      "  config_file: dds/cyclone.xml\n"
      "  fastdds_participant_profile: lab\n",
      "test.yaml");
  EXPECT_EQ(f.dds.vendor, "cyclonedds");
  EXPECT_EQ(f.dds.domain_id, 232);
  EXPECT_EQ(f.dds.config_file, fs::path("dds/cyclone.xml"));
  EXPECT_EQ(f.dds.fastdds_participant_profile, "lab");
}

TEST(DdsSection, UnknownVendorNamesTheKey) {
  const std::string error = load_error<DdsFile>("dds:\n  vendor: rti\n");
  EXPECT_TRUE(contains(error, "test.yaml:2:"));
  EXPECT_TRUE(contains(error, "dds.vendor"));
  EXPECT_TRUE(contains(error, "rti"));
  EXPECT_TRUE(contains(error, "fastdds"));
  EXPECT_TRUE(contains(error, "cyclonedds"));
}

TEST(DdsSection, DomainIdOutsideZeroTo232IsAnError) {
  const std::string error = load_error<DdsFile>("dds:\n  domain_id: 300\n");
  EXPECT_TRUE(contains(error, "dds.domain_id"));
  EXPECT_TRUE(contains(error, "300"));
  EXPECT_TRUE(contains(error, "[0, 232]"));
  EXPECT_TRUE(contains(load_error<DdsFile>("dds:\n  domain_id: -1\n"), "dds.domain_id"));
  EXPECT_TRUE(contains(load_error<DdsFile>("dds:\n  domain_id: 3.5\n"), "dds.domain_id"));
  EXPECT_TRUE(contains(load_error<DdsFile>("dds:\n  domain_id: \"7\"\n"), "dds.domain_id"));
}

TEST(DdsSection, UnknownKeyIsAnError) {
  const std::string error = load_error<DdsFile>("dds:\n  vendor: fastdds\n  domian_id: 3\n");
  EXPECT_TRUE(contains(error, "test.yaml:3:"));
  EXPECT_TRUE(contains(error, "unknown key 'dds.domian_id'"));
}

TEST(DdsSection, LoadsAsARootKeySection) {
  const app::DdsSection s = config::load_string<app::DdsSection>("dds:\n  domain_id: 9\nother: 1\n", "test.yaml", "dds");
  EXPECT_EQ(s.domain_id, 9);
  EXPECT_TRUE(contains(load_error<app::DdsSection>("dds:\n  vendor: opendds\n", "dds"), "dds.vendor"));
}

// ------------------------------------------------------------ map_frame --

TEST(MapFrameSection, DefaultsGiveAUtmFrameThatConstructs) {
  const MapFrameFile f = config::load_string<MapFrameFile>("", "test.yaml");
  EXPECT_EQ(f.map_frame.kind, cooptraj::geodesy::MapFrameConfig::Kind::kUtm);
  EXPECT_EQ(f.map_frame.utm_zone, 0);
  const cooptraj::geodesy::MapFrameConfig c = app::map_frame_config(f.map_frame);
  EXPECT_EQ(c.kind, cooptraj::geodesy::MapFrameConfig::Kind::kUtm);
  EXPECT_DOUBLE_EQ(c.origin.latitude_deg, 34.0689);
  EXPECT_DOUBLE_EQ(c.origin.longitude_deg, -118.4452);
  EXPECT_EQ(cooptraj::geodesy::MapFrame(c).utm_zone(), 11);
}

TEST(MapFrameSection, ReadsLocalEnuWithOrigin) {
  const MapFrameFile f = config::load_string<MapFrameFile>(
      "map_frame:\n"
      "  kind: local_enu\n"
      "  origin: {latitude_deg: 48.1, longitude_deg: 11.5, altitude_m: 520}\n",
      "test.yaml");
  const cooptraj::geodesy::MapFrameConfig c = app::map_frame_config(f.map_frame);
  EXPECT_EQ(c.kind, cooptraj::geodesy::MapFrameConfig::Kind::kLocalEnu);
  EXPECT_DOUBLE_EQ(c.origin.latitude_deg, 48.1);
  EXPECT_DOUBLE_EQ(c.origin.longitude_deg, 11.5);
  EXPECT_DOUBLE_EQ(c.origin.altitude_m, 520.0);
}

TEST(MapFrameSection, BadValuesNameTheirKeys) {
  EXPECT_TRUE(contains(load_error<MapFrameFile>("map_frame:\n  kind: ecef\n"), "map_frame.kind"));
  EXPECT_TRUE(contains(load_error<MapFrameFile>("map_frame:\n  utm_zone: 61\n"), "map_frame.utm_zone"));
  EXPECT_TRUE(contains(load_error<MapFrameFile>("map_frame:\n  origin:\n    latitude_deg: 91\n"),
                       "map_frame.origin.latitude_deg"));
  EXPECT_TRUE(contains(load_error<MapFrameFile>("map_frame:\n  origin:\n    lat: 34\n"),
                       "unknown key 'map_frame.origin.lat'"));
}

// ------------------------------------------------------------------ log --

TEST(LogSection, ReadsLevelsAndRejectsUnknownOnes) {
  const LogFile f = config::load_string<LogFile>("log:\n  level: debug\n  console: false\n  file: a.log\n", "test.yaml");
  EXPECT_EQ(f.log.level, "debug");
  EXPECT_FALSE(f.log.console);
  EXPECT_EQ(f.log.file, "a.log");
  EXPECT_EQ(f.log.flush_level, "warn");
  EXPECT_TRUE(contains(load_error<LogFile>("log:\n  level: loud\n"), "log.level"));
  EXPECT_TRUE(contains(load_error<LogFile>("log:\n  flush_level: never\n"), "log.flush_level"));
  // The pattern is not a configurable key.
  EXPECT_TRUE(contains(load_error<LogFile>("log:\n  pattern: '%v'\n"), "unknown key 'log.pattern'"));
}

// ----------------------------------------------------- participant_config --

TEST(ParticipantConfig, TakesTheSectionAsLoaded) {
  app::DdsSection s;
  s.vendor = "cyclonedds";
  s.domain_id = 7;
  s.config_file = "/etc/cooptraj/dds/cyclone.xml";  // the loader resolved it against the config file
  s.fastdds_participant_profile = "lab";
  const dds::ParticipantConfig c = app::participant_config(s, "edge_agent/cav1");
  EXPECT_EQ(c.vendor, dds::Vendor::kCycloneDds);
  EXPECT_EQ(c.domain_id, 7);
  EXPECT_EQ(c.config_file, "/etc/cooptraj/dds/cyclone.xml");
  EXPECT_EQ(c.fastdds_participant_profile, "lab");
  EXPECT_EQ(c.participant_name, "edge_agent/cav1");
  s.config_file.clear();
  EXPECT_EQ(app::participant_config(s, "p").config_file, "");
}

TEST(ParticipantConfig, ConfigFileIsRelativeToTheConfigFileThatNamesIt) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_dds_cfg_" + std::to_string(::getpid()));
  fs::create_directories(dir / "agents");
  {
    std::ofstream f(dir / "agents" / "dds.yaml");
    f << "dds:\n  config_file: ../shared/profiles.xml\n";
  }
  const auto s = config::load_file<app::DdsSection>(dir / "agents" / "dds.yaml", "dds");
  EXPECT_EQ(app::participant_config(s, "p").config_file, (dir / "shared" / "profiles.xml").string());
  fs::remove_all(dir);
}

/// Writes `yaml` to <dir>/agents/dds.yaml and the empty files `files` (relative to <dir>).
fs::path write_config(const fs::path& dir, const std::string& yaml, const std::vector<std::string>& files) {
  fs::create_directories(dir / "agents");
  std::ofstream(dir / "agents" / "dds.yaml") << yaml;
  for (const std::string& file : files) {
    fs::create_directories((dir / file).parent_path());
    std::ofstream(dir / file) << "x";
  }
  return dir / "agents" / "dds.yaml";
}

constexpr const char* kSecureDds =
    "dds:\n"
    "  security:\n"
    "    enabled: true\n"
    "    identity_ca: ../pki/identity_ca.pem\n"
    "    identity_certificate: ../pki/cav1/cert.pem\n"
    "    private_key: ../pki/cav1/key.pem\n"
    "    permissions_ca: ../pki/permissions_ca.pem\n"
    "    governance: ../pki/governance.p7s\n"
    "    permissions: ../pki/cav1/permissions.p7s\n";
const std::vector<std::string> kSecureFiles = {"pki/identity_ca.pem",    "pki/cav1/cert.pem",
                                               "pki/cav1/key.pem",       "pki/permissions_ca.pem",
                                               "pki/governance.p7s",     "pki/cav1/permissions.p7s"};

TEST(ParticipantConfig, SecurityFilesAreRelativeToTheConfigFileAndReachTheParticipant) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_dds_sec_" + std::to_string(::getpid()));
  const auto s = config::load_file<app::DdsSection>(write_config(dir, kSecureDds, kSecureFiles), "dds");
  const dds::ParticipantConfig c = app::participant_config(s, "p");
  EXPECT_TRUE(c.security.enabled);
  EXPECT_EQ(c.security.identity_ca, dir / "pki" / "identity_ca.pem");
  EXPECT_EQ(c.security.identity_certificate, dir / "pki" / "cav1" / "cert.pem");
  EXPECT_EQ(c.security.private_key, dir / "pki" / "cav1" / "key.pem");
  EXPECT_EQ(c.security.permissions_ca, dir / "pki" / "permissions_ca.pem");
  EXPECT_EQ(c.security.governance, dir / "pki" / "governance.p7s");
  EXPECT_EQ(c.security.permissions, dir / "pki" / "cav1" / "permissions.p7s");
  fs::remove_all(dir);
}

TEST(ParticipantConfig, AMissingSecurityFileIsAnErrorNamingTheKeyAndTheResolvedPath) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_dds_sec_missing_" + std::to_string(::getpid()));
  std::vector<std::string> files = kSecureFiles;
  files.pop_back();  // no permissions.p7s
  const fs::path yaml = write_config(dir, kSecureDds, files);
  std::string message;
  try {
    (void)config::load_file<app::DdsSection>(yaml, "dds");
  } catch (const ConfigError& e) {
    message = e.what();
  }
  EXPECT_TRUE(contains(message, yaml.string() + ":9:18: dds.security.permissions: file '" +
                                    (dir / "pki" / "cav1" / "permissions.p7s").string() + "' does not exist"));
  fs::remove_all(dir);
}

TEST(DdsSection, SecurityIsOffByDefaultAndItsFilesAreCheckedOnlyWhenEnabled) {
  const DdsFile off = config::load_string<DdsFile>("dds:\n  security: {identity_ca: /nonexistent/ca.pem}\n",
                                                   "test.yaml");
  EXPECT_FALSE(off.dds.security.enabled);
  EXPECT_TRUE(contains(load_error<DdsFile>("dds:\n  security: {enabled: true}\n"),
                       "dds.security.identity_ca: must be set when security is enabled"));
  EXPECT_TRUE(contains(load_error<DdsFile>("dds:\n  security: {identity_kay: a}\n"),
                       "unknown key 'dds.security.identity_kay'"));
}

TEST(ParticipantConfig, UnknownVendorThrowsConfigError) {
  app::DdsSection s;
  s.vendor = "rti";  // bypassing the binding's check
  EXPECT_THROW((void)app::participant_config(s, "p"), ConfigError);
}

// --------------------------------------------------------- resolve_path --

TEST(ResolvePath, JoinsRelativePathsToTheBaseDir) {
  EXPECT_EQ(config::resolve_path("/etc/cooptraj", "drives/a.csv"), fs::path("/etc/cooptraj/drives/a.csv"));
  EXPECT_EQ(config::resolve_path("/etc/cooptraj", "./a.csv"), fs::path("/etc/cooptraj/a.csv"));
  EXPECT_EQ(config::resolve_path("/etc/cooptraj", "../a.csv"), fs::path("/etc/a.csv"));
  EXPECT_EQ(config::resolve_path("config", "a.csv"), fs::path("config/a.csv"));
  // A config file given as a bare name has an empty parent directory.
  EXPECT_EQ(config::resolve_path("", "a.csv"), fs::path("a.csv"));
}

TEST(ResolvePath, LeavesAbsoluteAndEmptyPathsAlone) {
  EXPECT_EQ(config::resolve_path("/etc/cooptraj", "/data/a.csv"), fs::path("/data/a.csv"));
  EXPECT_EQ(config::resolve_path("/etc/cooptraj", ""), fs::path());
}

// ------------------------------------------- paths relative to the config --

/// A copy of deploy/ (config/sim_cav1.yaml and the files it names) in a fresh temp folder.
struct CopiedDeploy {
  fs::path root = fs::temp_directory_path() / ("cooptraj_copied_deploy_" + std::to_string(::getpid()));
  CopiedDeploy() {
    const fs::path source = COOPTRAJ_SOURCE_DIR;
    fs::remove_all(root);
    for (const char* file : {"config/sim_cav1.yaml", "dds/fastdds_profiles.xml", "sim/dbc/cooptraj_sim_tesla.dbc",
                             "sim/can/cav1_tesla.yaml"}) {
      fs::create_directories((root / file).parent_path());
      fs::copy_file(source / "deploy" / file, root / file);
    }
  }
  ~CopiedDeploy() { fs::remove_all(root); }
  /// sim_cav1.yaml with `from` replaced by `to`, written as config/`name`.
  [[nodiscard]] fs::path variant(const std::string& name, const std::string& from, const std::string& to) const {
    std::ifstream in(root / "config/sim_cav1.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const auto at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) yaml.replace(at, from.size(), to);
    std::ofstream(root / "config" / name) << yaml;
    return root / "config" / name;
  }
};

TEST(ConfigPaths, ACopiedAgentConfigFindsTheFilesBesideItsCopy) {
  const CopiedDeploy copy;
  const auto c = config::load_file<cooptraj::edge::EdgeAgentConfig>(copy.root / "config/sim_cav1.yaml");
  EXPECT_EQ(c.dds.config_file, copy.root / "dds/fastdds_profiles.xml");
  EXPECT_EQ(c.sensors.can.dbc, copy.root / "sim/dbc/cooptraj_sim_tesla.dbc");
  EXPECT_EQ(c.sensors.can.mapping, copy.root / "sim/can/cav1_tesla.yaml");
  for (const fs::path& p : {c.dds.config_file, c.sensors.can.dbc, c.sensors.can.mapping}) {
    EXPECT_TRUE(fs::is_regular_file(p)) << p;
  }
  EXPECT_EQ(c.source.data_dir, (copy.root / "config/../../out/sim").lexically_normal());
  // Recordings are relative to source.data_dir, which the agent resolves.
  EXPECT_EQ(c.sensors.lidar.path, fs::path("cav1/lidar.pcap"));
  // Without data_dir the recordings are beside the config file.
  const auto beside = config::load_file<cooptraj::edge::EdgeAgentConfig>(
      copy.variant("no_data_dir.yaml", "  data_dir: ../../out/sim", ""));
  EXPECT_EQ(beside.source.data_dir, copy.root / "config");
}

TEST(ConfigPaths, AMissingFileIsReportedWithItsResolvedPath) {
  const CopiedDeploy copy;
  const auto missing_recording = [&] {
    const auto c = config::load_file<cooptraj::edge::EdgeAgentConfig>(
        copy.variant("data.yaml", "data_dir: ../../out/sim", "data_dir: recordings"));
    try {
      (void)cooptraj::edge::process_agent_offline(c);
    } catch (const cooptraj::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_TRUE(contains(missing_recording, "lidar.path: no such file '" +
                                              (copy.root / "config/recordings/cav1/lidar.pcap").string() + "'"))
      << missing_recording;
  const auto missing_calibration = [&] {
    const auto c = config::load_file<cooptraj::edge::EdgeAgentConfig>(
        copy.variant("calibration.yaml", "  model: vlp32c\n", "  model: vlp32c\n  calibration: ../calib/VLP32.yaml\n"));
    try {
      (void)cooptraj::edge::process_agent_offline(c);
    } catch (const cooptraj::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_TRUE(contains(missing_calibration, "'" + (copy.root / "calib/VLP32.yaml").string() + "'"))
      << missing_calibration;
}

// ------------------------------------------------------------- run_main --

TEST(RunMain, ReturnsTheBodysExitCode) {
  EXPECT_EQ(app::run_main("prog", [] { return cooptraj::exit_code::kOk; }), 0);
  EXPECT_EQ(app::run_main("prog", [] { return 3; }), 3);
}

TEST(RunMain, ConfigErrorExitsWithTwoAndOneLine) {
  ::testing::internal::CaptureStderr();
  const int code = app::run_main("edge_agent", []() -> int { throw ConfigError("a.yaml:1:1: bad key"); });
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 2);
  EXPECT_EQ(code, cooptraj::exit_code::kConfigError);
  EXPECT_EQ(err, "edge_agent: configuration error: a.yaml:1:1: bad key\n");
}

TEST(RunMain, OtherErrorsExitWithOne) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(app::run_main("prog", []() -> int { throw cooptraj::Error("boom"); }), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "prog: error: boom\n");

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(app::run_main("prog", []() -> int { throw cooptraj::IoError("no file"); }), 1);
  EXPECT_EQ(app::run_main("prog", []() -> int { throw cooptraj::DdsError("no participant"); }), 1);
  EXPECT_EQ(app::run_main("prog", []() -> int { throw std::runtime_error("std"); }), 1);
  const std::string more = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(contains(more, "prog: error: no file\n"));
  EXPECT_TRUE(contains(more, "prog: unexpected error: std\n"));
  EXPECT_EQ(cooptraj::exit_code::kFailure, 1);
}

TEST(RunMain, NonStandardExceptionExitsWithOne) {
  EXPECT_EXIT(std::exit(app::run_main("prog", []() -> int { throw 42; })), ::testing::ExitedWithCode(1), "prog");
}

// -------------------------------------------------------- EdgeAgentConfig --

constexpr const char* kMinimalEdgeYaml =
    "agent:\n"
    "  id: cav7\n"
    "dds: {}\n"
    "source:\n"
    "  path: drives/cav7.csv\n";

TEST(EdgeAgentConfig, MinimalFileTakesTheDefaults) {
  const auto c = config::load_string<cooptraj::edge::EdgeAgentConfig>(kMinimalEdgeYaml, "edge_agent.yaml");
  EXPECT_EQ(c.agent.id, "cav7");
  EXPECT_EQ(c.agent.kind, cooptraj::AgentKind::kCav);
  EXPECT_EQ(c.agent.lidar_frame_id, "lidar");
  EXPECT_EQ(c.agent.lidar_mount, cooptraj::Pose3D{});
  EXPECT_EQ(c.source.kind, cooptraj::edge::SourceSection::Kind::kScriptedCsv);
  EXPECT_EQ(c.source.path, fs::path("drives/cav7.csv"));
  EXPECT_DOUBLE_EQ(c.source.speed, 1.0);
  EXPECT_FALSE(c.source.loop);
  EXPECT_EQ(c.dds.vendor, "fastdds");
  EXPECT_EQ(c.map_frame.kind, cooptraj::geodesy::MapFrameConfig::Kind::kUtm);
  EXPECT_EQ(c.status_period_ns, cooptraj::kNsPerSecond);
  EXPECT_EQ(c.wait_for_subscribers_ns, 5 * cooptraj::kNsPerSecond);
  EXPECT_EQ(c.linger_ns, cooptraj::kNsPerSecond);
  EXPECT_EQ(c.log.level, "info");
}

TEST(EdgeAgentConfig, ReadsAFullFile) {
  const auto c = config::load_string<cooptraj::edge::EdgeAgentConfig>(
      "agent:\n"
      "  id: rsu1\n"
      "  kind: rsu\n"
      "  lidar_frame_id: lidar_pole\n"
      "  lidar_mount: {x: 0.5, z: 6.0, yaw: -1.2}\n"
      "map_frame:\n"
      "  kind: local_enu\n"
      "dds:\n"
      "  vendor: cyclonedds\n"
      "  domain_id: 42\n"
      "source:\n"
      "  path: /data/rsu1.csv\n"
      "  speed: 0\n"
      "  loop: true\n"
      "status_period: 250ms\n"
      "wait_for_subscribers: 1.5s\n"
      "linger: 0\n"
      "log:\n"
      "  level: warn\n",
      "edge_agent.yaml");
  EXPECT_EQ(c.agent.id, "rsu1");
  EXPECT_EQ(c.agent.kind, cooptraj::AgentKind::kRsu);
  EXPECT_EQ(c.agent.lidar_frame_id, "lidar_pole");
  EXPECT_EQ(c.agent.lidar_mount, (cooptraj::Pose3D{0.5, 0.0, 6.0, 0.0, 0.0, -1.2}));
  EXPECT_EQ(c.map_frame.kind, cooptraj::geodesy::MapFrameConfig::Kind::kLocalEnu);
  EXPECT_EQ(c.dds.vendor, "cyclonedds");
  EXPECT_EQ(c.dds.domain_id, 42);
  EXPECT_EQ(c.source.path, fs::path("/data/rsu1.csv"));
  EXPECT_DOUBLE_EQ(c.source.speed, 0.0);
  EXPECT_TRUE(c.source.loop);
  EXPECT_EQ(c.status_period_ns, 250'000'000);
  EXPECT_EQ(c.wait_for_subscribers_ns, 1'500'000'000);
  EXPECT_EQ(c.linger_ns, 0);
  EXPECT_EQ(c.log.level, "warn");
}

TEST(EdgeAgentConfig, MissingAgentIdNamesTheKey) {
  const std::string error = load_error<cooptraj::edge::EdgeAgentConfig>(
      "agent:\n  kind: cav\ndds: {}\nsource:\n  path: a.csv\n");
  EXPECT_TRUE(contains(error, "missing required key 'agent.id'"));
}

TEST(EdgeAgentConfig, MissingSourcePathNamesTheKey) {
  const std::string error =
      load_error<cooptraj::edge::EdgeAgentConfig>("agent:\n  id: cav1\ndds: {}\nsource:\n  loop: true\n");
  EXPECT_TRUE(contains(error, "missing required key 'source.path'"));
}

TEST(EdgeAgentConfig, ZeroOrNegativeDurationsAreErrorsAtTheirKeys) {
  const std::string base = "agent:\n  id: cav1\ndds: {}\nsource:\n  path: a.csv\n";
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>(base + "status_period: 0s\n"),
                       "status_period: must be positive"));
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>(base + "linger: -1s\n"),
                       "linger: must not be negative"));
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>(base + "wait_for_subscribers: -5s\n"),
                       "wait_for_subscribers: must not be negative"));
}

TEST(EdgeAgentConfig, EmptyAgentIdIsAnError) {
  const std::string error = load_error<cooptraj::edge::EdgeAgentConfig>(
      "agent:\n  id: ''\ndds: {}\nsource:\n  path: a.csv\n");
  EXPECT_TRUE(contains(error, "agent.id"));
}

TEST(EdgeAgentConfig, MissingSectionsNameTheirKeys) {
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>("dds: {}\nsource:\n  path: a.csv\n"),
                       "missing required key 'agent'"));
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>("agent:\n  id: a\nsource:\n  path: a.csv\n"),
                       "missing required key 'dds'"));
  EXPECT_TRUE(contains(load_error<cooptraj::edge::EdgeAgentConfig>("agent:\n  id: a\ndds: {}\n"),
                       "missing required key 'source'"));
}

TEST(EdgeAgentConfig, BadValuesNameTheirKeys) {
  const std::string base = kMinimalEdgeYaml;
  using Config = cooptraj::edge::EdgeAgentConfig;
  EXPECT_TRUE(contains(load_error<Config>(base + "status_period: 250\n"), "status_period"));
  EXPECT_TRUE(contains(load_error<Config>(base + "linger: soon\n"), "linger"));
  EXPECT_TRUE(contains(load_error<Config>(base + "status_perod: 1s\n"), "unknown key 'status_perod'"));
  EXPECT_TRUE(contains(load_error<Config>("agent:\n  id: a\n  kind: bus\ndds: {}\nsource:\n  path: a.csv\n"),
                       "agent.kind"));
  EXPECT_TRUE(contains(load_error<Config>("agent:\n  id: a\ndds: {}\nsource:\n  path: a.csv\n  speed: 2000\n"),
                       "source.speed"));
  EXPECT_TRUE(contains(load_error<Config>("agent:\n  id: a\ndds: {}\nsource:\n  path: a.csv\n  kind: pcap\n"),
                       "source.kind"));
  EXPECT_TRUE(contains(
      load_error<Config>("agent:\n  id: a\n  lidar_mount: {x: 1, yaww: 0}\ndds: {}\nsource:\n  path: a.csv\n"),
      "unknown key 'agent.lidar_mount.yaww'"));
  EXPECT_TRUE(contains(load_error<Config>("agent:\n  id: a\ndds:\n  domain_id: 300\nsource:\n  path: a.csv\n"),
                       "dds.domain_id"));
}

/// The error of loading `yaml` as a file `name` in a fresh folder, and that file's absolute path.
std::pair<std::string, std::string> file_error(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_app_config_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  std::ofstream(file) << yaml;
  std::string what = "no error";
  try {
    (void)config::load_file<cooptraj::edge::EdgeAgentConfig>(file);
  } catch (const cooptraj::ConfigError& e) {
    what = e.what();
  }
  fs::remove_all(dir);
  return {what, file.string()};
}

constexpr const char* kSensorAgentYaml =
    "agent: {id: cav1}\n"
    "dds: {}\n"
    "source: {kind: sensors}\n"
    "lidar: {path: lidar.pcap}\n";

TEST(EdgeAgentConfig, AnUnknownModeSpellingNamesTheFileTheKeyAndTheChoices) {
  const auto [what, file] = file_error("agent.yaml", std::string(kSensorAgentYaml) + "gnss:\n  path: ins.csv\n  input: files\n");
  EXPECT_EQ(what, file + ":7:10: gnss.input: 'files' is not one of: file, pcap, rosbag2, udp, tcp, serial, none "
                         "(did you mean 'file'?)");
  const auto [kind, kind_file] = file_error("agent.yaml", "agent: {id: a}\ndds: {}\nsource: {kind: sensor}\n");
  EXPECT_TRUE(contains(kind, kind_file + ":3:16: source.kind: 'sensor' is not one of: scripted_csv, sensors")) << kind;
  const auto [mode, mode_file] = file_error(
      "agent.yaml", "agent: {id: a}\ndds: {}\nsource: {kind: sensors}\nlidar: {path: l.pcap, return_mode: first}\n");
  EXPECT_EQ(mode, mode_file + ":4:36: lidar.return_mode: 'first' is not one of: strongest, last, dual");
}

TEST(EdgeAgentConfig, AnOutOfRangeValueNamesTheFileAndTheFullKey) {
  // A per-key range, checked by the ground segmentation's own check (the one its constructor runs).
  const auto [range, file] = file_error("agent.yaml", std::string(kSensorAgentYaml) +
                                                          "gnss: {path: a}\ndetection:\n  ground:\n    sector_count: 2\n");
  EXPECT_EQ(range, file + ":8:19: detection.ground.sector_count: must be in [4, 7200]");
  // A rule across keys, checked by the detector's own check (the one its constructor runs).
  const auto [cross, cross_file] = file_error(
      "agent.yaml", std::string(kSensorAgentYaml) + "gnss: {path: a}\ndetection:\n  cluster:\n    min_points: 50\n    max_points: 10\n");
  EXPECT_EQ(cross, cross_file + ":9:17: detection.cluster.max_points: need 1 <= min_points <= max_points");
  // The CNN backend's grid: the rule BevGrid's constructor runs, at the key in the file.
  const auto [grid, grid_file] = file_error(
      "agent.yaml", std::string(kSensorAgentYaml) + "gnss: {path: a}\ndetection:\n  cnn_seg:\n    model_path: m.onnx\n"
                                                    "    rows: 0\n");
  EXPECT_EQ(grid, grid_file + ":9:11: detection.cnn_seg.rows: must be in [1, 4096] (got 0)");
}

}  // namespace
