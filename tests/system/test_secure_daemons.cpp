// System test: the real fusion_server with DDS Security (dds.security.*, the
// files relative to its config file, a PKI from deploy/security/make-pki.sh)
// takes an authenticated agent's detections and none of an unauthenticated
// participant's, and refuses to start when a security file is missing.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_security_support.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kSource = COOPTRAJ_SOURCE_DIR;

class SecureDaemons : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v openssl >/dev/null 2>&1") != 0) GTEST_SKIP() << "openssl not found: no PKI";
    dir_ = fs::temp_directory_path() / ("cooptraj_secure_daemons_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "config");
    const std::string make =
        kSource + "/deploy/security/make-pki.sh '" + (dir_ / "pki").string() + "' --agents cav1 >/dev/null";
    ASSERT_EQ(std::system(make.c_str()), 0) << make;
  }
  void TearDown() override {
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }

  /// Writes config/server.yaml: a secure Fast DDS loopback server on `domain`; security paths relative to it.
  fs::path write_server_config(int domain, const std::string& permissions = "../pki/server/permissions.p7s") {
    const fs::path path = dir_ / "config" / "server.yaml";
    std::ofstream cfg(path);
    cfg << "dds:\n"
        << "  vendor: fastdds\n  domain_id: " << domain << "\n"
        << "  config_file: " << kSource << "/tests/dds/profiles/fastdds_loopback.xml\n"
        << "  fastdds_participant_profile: cooptraj_test_loopback\n"
        << "  security:\n    enabled: true\n"
        << "    identity_ca: ../pki/identity_ca.pem\n"
        << "    identity_certificate: ../pki/server/cert.pem\n"
        << "    private_key: ../pki/server/key.pem\n"
        << "    permissions_ca: ../pki/permissions_ca.pem\n"
        << "    governance: ../pki/governance.p7s\n"
        << "    permissions: " << permissions << "\n"
        << "output: {directory: " << (dir_ / "out").string() << "}\n";
    return path;
  }

  fs::path dir_;
};

/// Rows of detections.csv per agent_id (its second column).
std::map<std::string, int> rows_per_agent(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::map<std::string, int> rows;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string stamp, agent;
    std::getline(fields, stamp, ',');
    std::getline(fields, agent, ',');
    ++rows[agent];
  }
  return rows;
}

TEST_F(SecureDaemons, ServerTakesTheAuthenticatedAgentsDetectionsAndNoneOfAnIntruders) {
  const int domain = testing::test_domain_id(116);
  testing::Process server(kBin + "fusion_server", {"run", "-c", write_server_config(domain).string()},
                          (dir_ / "server.log").string());
  dds::ParticipantConfig agent_config = testing::loopback_config(dds::Vendor::kFastDds, domain);
  agent_config.security = testing::security_for(dir_ / "pki", "cav1");
  auto agent = dds::Participant::create(agent_config);
  auto intruder = testing::loopback_participant(dds::Vendor::kFastDds, domain);  // no security
  dds::Publisher<DetectionArray> good(*agent, topics::kDetections, dds::QosProfile::kReliable);
  dds::Publisher<DetectionArray> rogue(*intruder, topics::kDetections, dds::QosProfile::kReliable);
  ASSERT_TRUE(testing::wait_until([&] { return good.matched_readers() > 0; }, 10000ms)) << server.output();
  for (std::uint32_t k = 0; k < 10; ++k) {
    DetectionArray frame = testing::marked_detections(k, "lidar");
    frame.header.sensor_stamp_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    frame.header.agent_id = "cav1";
    ASSERT_TRUE(good.publish(frame, frame.header.sensor_stamp_ns).is_ok());
    frame.header.agent_id = "intruder";
    (void)rogue.publish(frame, frame.header.sensor_stamp_ns);
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(rogue.matched_readers(), 0) << "the unauthenticated writer matched the secure server";
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30000ms), 0) << server.output();
  const auto rows = rows_per_agent(dir_ / "out" / "detections.csv");
  EXPECT_GT(rows.count("cav1") ? rows.at("cav1") : 0, 0) << server.output();
  EXPECT_EQ(rows.count("intruder"), 0U) << "the intruder's boxes reached the server";
}

TEST_F(SecureDaemons, ServerWithAMissingSecurityFileExitsNamingTheKeyAndTheResolvedPath) {
  const fs::path config = write_server_config(testing::test_domain_id(117), "../pki/server/missing.p7s");
  testing::Process server(kBin + "fusion_server", {"run", "-c", config.string()}, (dir_ / "server.log").string());
  EXPECT_EQ(server.wait(10000ms), 2) << server.output();
  const std::string expected = "dds.security.permissions: file '" +
                               (dir_ / "config" / ".." / "pki" / "server" / "missing.p7s").lexically_normal().string() +
                               "' does not exist";
  EXPECT_NE(server.output().find(expected), std::string::npos) << server.output() << "\nexpected: " << expected;
}

}  // namespace
}  // namespace cooptraj
