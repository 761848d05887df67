// DDS Security over real DDS on loopback, per vendor: a PKI made by
// deploy/security/make-pki.sh at test time (server, one agent, one observer
// that may only subscribe); authenticated samples arrive field-equal, an
// unauthenticated participant and a writer without publish permission deliver
// nothing, and a raw capture of lo shows a box value in plaintext only without
// security. Mixed vendors with security on both ends do not match, and the Fast
// DDS side names the Cyclone DDS peer.

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

#include "cooptraj/common/error.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_security_support.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using dds::Vendor;
using testing::test_domain_id;
using testing::wait_until;

/// How long a participant that must not match is given to match anyway: well
/// past the moment the authorised one matched (discovery on loopback: < 1 s).
constexpr auto kMustNotMatchFor = std::chrono::milliseconds(1500);

/// The PKI of the suite, made once in a temporary folder; empty when openssl is missing.
class Pki {
 public:
  static const fs::path& dir() {
    static const fs::path made = make();
    return made;
  }
  /// Whether dir() made a folder (a failed suite keeps it, with the peers' logs).
  static bool made() { return made_; }

 private:
  static inline bool made_ = false;

  static fs::path make() {
    if (std::system("command -v openssl >/dev/null 2>&1") != 0) return {};
    const fs::path dir = fs::temp_directory_path() / ("cooptraj_dds_security_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const std::string command = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/security/make-pki.sh '" + dir.string() +
                                "' --agents agent --observers observer >/dev/null";
    if (std::system(command.c_str()) != 0) throw Error("make-pki.sh failed: " + command);
    made_ = true;
    return dir;
  }
};

/// Removes the PKI folder (and the peers' logs in it) after the last test.
class PkiCleanup final : public ::testing::Environment {
 public:
  void TearDown() override {
    if (Pki::made() && !::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(Pki::dir());
  }
};
[[maybe_unused]] ::testing::Environment* const kPkiCleanup = ::testing::AddGlobalTestEnvironment(new PkiCleanup);

/// A loopback participant of `vendor`; secure as `name` of the suite's PKI.
std::unique_ptr<dds::Participant> secure_participant(Vendor vendor, int domain, const std::string& name) {
  dds::ParticipantConfig config = testing::loopback_config(vendor, domain);
  config.security = testing::security_for(Pki::dir(), name);
  config.participant_name = name;
  return dds::Participant::create(config);
}

/// A dds_security_peer process publishing marked samples as PKI participant
/// `name` ("none": without security) for `seconds`; killed when destroyed.
class Peer {
 public:
  Peer(Vendor vendor, int domain, const std::string& name, const std::string& frame_id, double seconds = 8.0)
      : process_(DDS_SECURITY_PEER,
                 {dds::to_string(vendor), std::to_string(domain), Pki::dir().string(), name, frame_id,
                  std::to_string(seconds)},
                 (Pki::dir() / ("peer_" + std::to_string(domain) + "_" + name + ".log")).string()) {}
  testing::Process& process() { return process_; }

 private:
  testing::Process process_;
};

/// The samples of `sub` taken until `done(all taken so far)` holds or `timeout` passes.
std::vector<DetectionArray> collect(dds::Subscriber<DetectionArray>& sub,
                                    const std::function<bool(const std::vector<DetectionArray>&)>& done,
                                    std::chrono::milliseconds timeout) {
  std::vector<DetectionArray> got;
  (void)wait_until(
      [&] {
        for (auto& r : sub.take_all()) got.push_back(std::move(r.message));
        return done(got);
      },
      timeout);
  return got;
}

std::size_t count_frames(const std::vector<DetectionArray>& got, const std::string& frame_id) {
  return static_cast<std::size_t>(
      std::count_if(got.begin(), got.end(), [&](const DetectionArray& m) { return m.header.frame_id == frame_id; }));
}

/// Collects until an "agent" sample arrived and kMustNotMatchFor more passed
/// (or 10 s without one): long enough for a wrongly admitted writer to deliver.
std::vector<DetectionArray> collect_past_first_agent_sample(dds::Subscriber<DetectionArray>& sub) {
  std::optional<std::chrono::steady_clock::time_point> first;
  return collect(
      sub,
      [&](const std::vector<DetectionArray>& got) {
        if (!first && count_frames(got, "agent") > 0) first = std::chrono::steady_clock::now();
        return first && std::chrono::steady_clock::now() - *first >= kMustNotMatchFor;
      },
      std::chrono::milliseconds(10000) + kMustNotMatchFor);
}

/// Captures the UDP datagrams on `lo` to the RTPS ports of one domain (AF_PACKET,
/// needs CAP_NET_RAW) from construction to stop(): other tests running at the
/// same time on other domains do not count.
class LoopbackCapture {
 public:
  /// `domain_id` < 0: every frame.
  explicit LoopbackCapture(int domain_id = -1) : domain_id_(domain_id) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll address{};
    address.sll_family = AF_PACKET;
    address.sll_protocol = htons(ETH_P_ALL);
    address.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    timeval timeout{0, 50'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    if (address.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] { run(); });
  }
  ~LoopbackCapture() {
    stop();
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackCapture(const LoopbackCapture&) = delete;
  LoopbackCapture& operator=(const LoopbackCapture&) = delete;

  [[nodiscard]] bool ok() const { return fd_ >= 0; }
  /// Ends the capture; the bytes are complete after it.
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  /// True if `bytes` occur within one captured frame.
  [[nodiscard]] bool contains(const void* bytes, std::size_t size) const {
    const auto* needle = static_cast<const std::uint8_t*>(bytes);
    return std::any_of(frames_.begin(), frames_.end(), [&](const std::vector<std::uint8_t>& frame) {
      return std::search(frame.begin(), frame.end(), needle, needle + size) != frame.end();
    });
  }
  [[nodiscard]] std::size_t frames() const { return frames_.size(); }

 private:
  void run() {
    std::vector<std::uint8_t> buffer(65536 + 256);
    while (!stop_.load()) {
      const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
      if (n > 0 && to_domain(buffer.data(), static_cast<std::size_t>(n))) {
        frames_.emplace_back(buffer.begin(), buffer.begin() + n);
      }
    }
  }

  /// Whether an Ethernet frame on lo is a UDP datagram to one of the domain's
  /// ports: 7400 + 250 * domain + 0..249 (RTPS's default port mapping).
  [[nodiscard]] bool to_domain(const std::uint8_t* frame, std::size_t size) const {
    if (domain_id_ < 0) return true;
    constexpr std::size_t kEthernet = 14;
    if (size < kEthernet + 20 + 8 || frame[12] != 0x08 || frame[13] != 0x00) return false;  // IPv4
    const std::uint8_t* ip = frame + kEthernet;
    const std::size_t ip_header = static_cast<std::size_t>(ip[0] & 0x0f) * 4;
    if (ip[9] != 17 || size < kEthernet + ip_header + 8) return false;  // UDP
    const std::uint8_t* udp = ip + ip_header;
    const int port = (udp[2] << 8) | udp[3];
    const int base = 7400 + 250 * domain_id_;
    return port >= base && port < base + 250;
  }

  int domain_id_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::vector<std::vector<std::uint8_t>> frames_;  // written by thread_ until stop()
};

struct Case {
  Vendor vendor;
  int offset;
};

std::string case_name(const ::testing::TestParamInfo<Case>& p) { return dds::to_string(p.param.vendor); }

class DdsSecurity : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    if (Pki::dir().empty()) GTEST_SKIP() << "openssl not found: no PKI for the DDS Security tests";
  }
  /// A domain of its own for test `n` (0..5) and this vendor.
  [[nodiscard]] int domain(int n) const { return test_domain_id(100 + 2 * n + GetParam().offset); }
};

TEST_P(DdsSecurity, AuthenticatedAgentDetectionsArriveFieldEqual) {
  const Vendor v = GetParam().vendor;
  auto server = secure_participant(v, domain(0), "server");
  dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
  Peer agent(v, domain(0), "agent", "agent");
  const auto got = collect(
      sub, [](const auto& g) { return g.size() >= 3; }, std::chrono::milliseconds(10000));
  ASSERT_GE(got.size(), 3U) << "authenticated samples did not arrive; agent: " << agent.process().output();
  for (const DetectionArray& m : got) {
    EXPECT_TRUE(m == testing::marked_detections(m.header.sequence_number, "agent"))
        << "sample " << m.header.sequence_number << " differs";
  }
}

TEST_P(DdsSecurity, UnauthenticatedParticipantDeliversNothing) {
  const Vendor v = GetParam().vendor;
  auto server = secure_participant(v, domain(1), "server");
  dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
  Peer agent(v, domain(1), "agent", "agent");
  Peer intruder(v, domain(1), "none", "rogue");  // no security at all
  const auto got = collect_past_first_agent_sample(sub);
  ASSERT_GT(count_frames(got, "agent"), 0U) << "agent: " << agent.process().output();
  EXPECT_EQ(count_frames(got, "rogue"), 0U) << "samples of an unauthenticated participant arrived";
  EXPECT_EQ(sub.matched_writers(), 1) << "only the authenticated writer may match";
}

TEST_P(DdsSecurity, WriterWithoutPublishPermissionIsRefusedAndDeliversNothing) {
  const Vendor v = GetParam().vendor;
  auto server = secure_participant(v, domain(2), "server");
  dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
  Peer agent(v, domain(2), "agent", "agent");
  Peer observer(v, domain(2), "observer", "rogue");  // valid identity, may only subscribe
  // Both builtin access-control plugins check the local permissions when the writer is created.
  EXPECT_EQ(observer.process().wait(std::chrono::milliseconds(10000)), 3)
      << "the observer's writer was not refused: " << observer.process().output();
  EXPECT_NE(observer.process().output().find("writer refused"), std::string::npos) << observer.process().output();
  const auto got = collect_past_first_agent_sample(sub);
  ASSERT_GT(count_frames(got, "agent"), 0U) << "agent: " << agent.process().output();
  EXPECT_EQ(count_frames(got, "rogue"), 0U) << "samples of a writer without publish permission arrived";
}

/// Whether the marker's 8 bytes appeared on lo while an agent peer sent three
/// samples to a server reader in this process on `domain`.
bool marker_on_the_wire(Vendor v, int domain, bool secure) {
  LoopbackCapture capture(domain);
  {
    auto server = secure ? secure_participant(v, domain, "server")
                         : dds::Participant::create(testing::loopback_config(v, domain));
    dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
    Peer agent(v, domain, secure ? "agent" : "none", "agent");
    const auto got = collect(
        sub, [](const auto& g) { return g.size() >= 3; }, std::chrono::milliseconds(10000));
    EXPECT_GE(got.size(), 3U) << (secure ? "secure" : "plain") << " exchange failed: " << agent.process().output();
  }
  capture.stop();
  EXPECT_GT(capture.frames(), 0U);
  return capture.contains(&testing::kMarkerX, sizeof testing::kMarkerX);
}

TEST_P(DdsSecurity, EncryptedTrafficHidesBoxValues) {
  const Vendor v = GetParam().vendor;
  if (!LoopbackCapture().ok()) GTEST_SKIP() << "no AF_PACKET capture on lo (needs root or CAP_NET_RAW)";
  EXPECT_TRUE(marker_on_the_wire(v, domain(3), false)) << "without security the box value travels in plaintext";
  EXPECT_FALSE(marker_on_the_wire(v, domain(4), true)) << "a box value travelled in plaintext with security on";
}

constexpr Case kCases[] = {{Vendor::kFastDds, 0}, {Vendor::kCycloneDds, 1}};
INSTANTIATE_TEST_SUITE_P(BothVendors, DdsSecurity, ::testing::ValuesIn(kCases), case_name);

// Secure Fast DDS 2.9 and Cyclone DDS 0.10 participants fail the handshake
// that Fast DDS starts (Cyclone DDS cannot decode Fast DDS's Diffie-Hellman
// public key); the one Cyclone DDS starts succeeds. Who starts follows from
// the two participants' GUIDs, which DDS Security derives from the
// certificates' subjects, so for this PKI it is fixed: the Fast DDS agent
// starts with the Cyclone DDS server (fails), the Cyclone DDS agent with the
// Fast DDS server (succeeds). The Fast DDS side names a Cyclone DDS peer that
// has not authenticated after 3 s; the Cyclone DDS side reports the handshake
// that failed on the Fast DDS key.
TEST(DdsSecurityMixedVendors, BothEndsReportTheHandshakeAFastDdsAgentStartsWithACycloneDdsServer) {
  if (Pki::dir().empty()) GTEST_SKIP() << "openssl not found: no PKI for the DDS Security tests";
  const int domain = test_domain_id(113);
  auto server = secure_participant(Vendor::kCycloneDds, domain, "server");
  dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
  Peer agent(Vendor::kFastDds, domain, "agent", "agent");
  const auto got = collect(
      sub, [&](const auto&) { return agent.process().output().find("has not authenticated") != std::string::npos; },
      std::chrono::milliseconds(8000));
  const std::string output = agent.process().output();
  EXPECT_NE(output.find("DDS Security: Cyclone DDS participant"), std::string::npos)
      << "the Fast DDS agent did not name the Cyclone DDS server: " << output;
  EXPECT_EQ(got.size(), 0U) << "samples crossed a failed mixed-vendor handshake";
  EXPECT_EQ(sub.matched_writers(), 0);
  const std::vector<std::string> problems = server->security_problems();
  ASSERT_EQ(problems.size(), 1U) << "the Cyclone DDS server did not report the failed handshake";
  EXPECT_NE(problems.front().find("as it does with every Fast DDS peer"), std::string::npos) << problems.front();
}

TEST(DdsSecurityMixedVendors, CycloneDdsAgentAuthenticatesWithTheFastDdsServer) {
  if (Pki::dir().empty()) GTEST_SKIP() << "openssl not found: no PKI for the DDS Security tests";
  const int domain = test_domain_id(112);
  auto server = secure_participant(Vendor::kFastDds, domain, "server");
  dds::Subscriber<DetectionArray> sub(*server, topics::kDetections, dds::QosProfile::kReliable);
  Peer agent(Vendor::kCycloneDds, domain, "agent", "agent");
  const auto got = collect(
      sub, [](const auto& g) { return g.size() >= 3; }, std::chrono::milliseconds(10000));
  ASSERT_GE(got.size(), 3U) << "agent: " << agent.process().output();
  for (const DetectionArray& m : got) EXPECT_TRUE(m == testing::marked_detections(m.header.sequence_number, "agent"));
  EXPECT_TRUE(server->security_problems().empty()) << server->security_problems().front();
}

TEST(DdsSecurityConfig, MissingFileIsAConfigErrorNamingKeyAndPath) {
  dds::ParticipantConfig config = testing::loopback_config(Vendor::kFastDds, test_domain_id(114));
  config.security.enabled = true;
  config.security.identity_ca = "/nonexistent/identity_ca.pem";
  for (Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds}) {
    config.vendor = v;
    try {
      (void)dds::Participant::create(config);
      ADD_FAILURE() << dds::to_string(v) << " created a secure participant without its files";
    } catch (const ConfigError& e) {
      EXPECT_STREQ(e.what(), "DDS Security: identity_ca: file '/nonexistent/identity_ca.pem' does not exist");
    }
  }
}

// Cyclone DDS 0.10 applies the first participant's security set-up to every
// participant of the domain in the process: another identity is a clear error.
TEST(DdsSecurityConfig, CycloneDdsRefusesASecondSecuritySetUpOnADomainOfTheProcess) {
  if (Pki::dir().empty()) GTEST_SKIP() << "openssl not found: no PKI for the DDS Security tests";
  const int domain = test_domain_id(118);
  auto server = secure_participant(Vendor::kCycloneDds, domain, "server");
  auto same = secure_participant(Vendor::kCycloneDds, domain, "server");  // the same files: fine
  for (const std::string& other : {std::string("agent"), std::string()}) {
    dds::ParticipantConfig config = testing::loopback_config(Vendor::kCycloneDds, domain);
    if (!other.empty()) config.security = testing::security_for(Pki::dir(), other);
    try {
      (void)dds::Participant::create(config);
      ADD_FAILURE() << "a participant " << (other.empty() ? "without security" : "as " + other)
                    << " joined a domain this process opened securely as server";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("one security set-up per domain and process"), std::string::npos)
          << e.what();
    }
  }
}

TEST(DdsSecurityConfig, UnusableFileIsADdsErrorNamingTheFiles) {
  if (Pki::dir().empty()) GTEST_SKIP() << "openssl not found: no PKI for the DDS Security tests";
  for (Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds}) {
    dds::ParticipantConfig config = testing::loopback_config(v, test_domain_id(115));
    config.security = testing::security_for(Pki::dir(), "agent");
    config.security.permissions = Pki::dir() / "governance.xml";  // exists, but is not a signed document
    try {
      (void)dds::Participant::create(config);
      ADD_FAILURE() << dds::to_string(v) << " accepted unsigned permissions";
    } catch (const DdsError& e) {
      EXPECT_NE(std::string(e.what()).find("permissions '" + config.security.permissions.string() + "'"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace cooptraj
