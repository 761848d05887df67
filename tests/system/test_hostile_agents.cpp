// System test: the real fusion_server against hostile agents over real DDS on
// loopback, beside one honest agent: a 10x publishing flood of full frames, a
// clock that jumps back, a raw writer of malformed CDR on the detections topic,
// two vehicles claiming one agent id, and an agent that leaves and comes back.
// The server must keep ticking with bounded memory, count each of them, and
// give the honest agent's vehicles the tracks it would give them alone. Then a
// `kill -9` mid-drive: every row it had finished stays readable.

#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"
#include "scripted_boxes.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

const std::string kBin = std::string(COOPTRAJ_BINARY_DIR) + "/bin/";
const std::string kProfiles = std::string(COOPTRAJ_SOURCE_DIR) + "/tests/dds/profiles/";
constexpr TimestampNs kFrameNs = 100'000'000;  // 10 Hz


/// Resident memory of a process [MiB], from /proc.
double resident_mib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kib = 0;
      in >> kib;
      return kib / 1024.0;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

DetectedBox car(double x_m, double y_m) { return testing::scripted_car(x_m, y_m); }
TimestampNs now_ns() { return testing::wall_now_ns(); }

/// A scripted agent on a participant of its own, like a separate vehicle.
class ScriptedAgent {
 public:
  ScriptedAgent(int domain, std::string id) : domain_(domain), id_(std::move(id)) { join(); }

  void join() {
    participant_ = testing::loopback_participant(dds::Vendor::kFastDds, domain_);
    writer_ = std::make_unique<dds::Publisher<DetectionArray>>(*participant_, topics::kDetections,
                                                               dds::QosProfile::kReliable);
  }
  void leave() {
    writer_.reset();
    participant_.reset();
  }
  [[nodiscard]] bool matched() const { return writer_ && writer_->matched_readers() > 0; }

  /// A frame at sensor time `stamp_ns` from a sensor at (x, y) with `boxes` in its frame.
  void publish(TimestampNs stamp_ns, double x_m, double y_m, std::vector<DetectedBox> boxes) {
    DetectionArray f;
    f.header.agent_id = id_;
    f.header.frame_id = "lidar";
    f.header.sensor_stamp_ns = stamp_ns;
    f.header.receive_stamp_ns = stamp_ns + 20'000'000;
    f.header.sequence_number = sequence_++;
    f.sensor_pose = {x_m, y_m, 1.8, 0, 0, 0};
    f.boxes = std::move(boxes);
    ASSERT_TRUE(writer_->publish(f, stamp_ns));
  }

 private:
  int domain_;
  std::string id_;
  std::uint32_t sequence_ = 0;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Publisher<DetectionArray>> writer_;
};

/// A topic type named like DetectionArray whose samples are whatever bytes it is
/// given: a raw DDS writer of malformed CDR, which CoopTraj's own publishers refuse to send.
class GarbageType final : public fdds::TopicDataType {
 public:
  GarbageType() {
    setName(dds::dds_type_name(dds::MessageType::kDetectionArray));
    m_typeSize = 8192;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<std::vector<std::uint8_t>*>(data);
    if (payload->max_size < bytes.size()) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* /*payload*/, void* /*data*/) override {
    return false;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto size = static_cast<std::uint32_t>(static_cast<std::vector<std::uint8_t>*>(data)->size());
    return [size] { return size; };
  }
  void* createData() override { return new std::vector<std::uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<std::uint8_t>*>(data); }
  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/, bool /*md5*/) override {
    return false;
  }
};

/// A Fast DDS participant with one writer of GarbageType on the detections topic.
class GarbageWriter {
 public:
  explicit GarbageWriter(int domain) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    factory->load_XML_profiles_file(kProfiles + "fastdds_loopback.xml");
    participant_ = factory->create_participant_with_profile(domain, "cooptraj_test_loopback");
    if (participant_ == nullptr) throw std::runtime_error("no garbage participant");
    type_ = fdds::TypeSupport(new GarbageType());
    type_.register_type(participant_);
    topic_ = participant_->create_topic(topics::kDetections, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.liveliness().lease_duration = {1, 0};  // no longer than the server's readers ask for
    qos.liveliness().announcement_period = {0, 300'000'000};
    writer_ = publisher_->create_datawriter(topic_, qos);
    if (topic_ == nullptr || publisher_ == nullptr || writer_ == nullptr) throw std::runtime_error("no garbage writer");
  }
  ~GarbageWriter() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  GarbageWriter(const GarbageWriter&) = delete;
  GarbageWriter& operator=(const GarbageWriter&) = delete;

  [[nodiscard]] bool matched() {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count > 0;
  }
  /// A CDR little-endian encapsulation header, then random bytes (huge sequence lengths among them).
  void publish(std::mt19937& rng) {
    std::vector<std::uint8_t> bytes{0x00, 0x01, 0x00, 0x00};
    std::uniform_int_distribution<int> length(0, 600), byte(0, 255);
    const int n = length(rng);
    for (int i = 0; i < n; ++i) bytes.push_back(static_cast<std::uint8_t>(byte(rng)));
    writer_->write(&bytes);
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::TypeSupport type_;
  fdds::Topic* topic_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
};

class HostileAgents : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cooptraj_hostile_agents_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string server_config(int domain) {
    std::ofstream cfg(dir_ / "server.yaml");
    cfg << "dds: {vendor: fastdds, domain_id: " << domain << ", config_file: " << kProfiles
        << "fastdds_loopback.xml, fastdds_participant_profile: cooptraj_test_loopback}\n"
        << "output: {directory: " << (dir_ / "out").string() << "}\n"
        << "agents: {stale_after: 1s}\n";
    return (dir_ / "server.yaml").string();
  }
  fs::path dir_;
};

/// The rows of tracks.csv: every line must have the header's column count.
struct Table {
  std::size_t columns = 0;
  std::vector<std::vector<std::string>> rows;
  std::size_t ragged = 0;  ///< lines with another number of cells
  bool ends_in_newline = true;
};

Table read_tracks(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Table t;
  t.ends_in_newline = text.empty() || text.back() == '\n';
  std::istringstream lines(text);
  std::string line;
  bool header = true;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i == line.size() || line[i] == ',') {
        cells.push_back(line.substr(start, i - start));
        start = i + 1;
      }
    }
    if (header) {
      t.columns = cells.size();
      header = false;
    } else if (cells.size() != t.columns) {
      ++t.ragged;
    } else {
      t.rows.push_back(std::move(cells));
    }
  }
  return t;
}

/// Rows per track id whose position lies within `radius_m` of the line y = `y_m`.
std::map<std::string, int> rows_near(const Table& t, double y_m, double radius_m) {
  std::map<std::string, int> out;
  for (const auto& r : t.rows) {
    if (std::abs(std::stod(r[6]) - y_m) < radius_m) ++out[r[0]];  // r[6]: pos_y_sv_m
  }
  return out;
}

TEST_F(HostileAgents, ServerKeepsTickingWithBoundedMemoryAndTracksTheHonestAgent) {
  const int domain = testing::test_domain_id(87);
  testing::Process server(kBin + "fusion_server", {"run", "-c", server_config(domain)},
                          (dir_ / "server.log").string());

  ScriptedAgent good(domain, "good"), flood(domain, "flood"), back(domain, "backjump"), twin_a(domain, "twin"),
      twin_b(domain, "twin"), leaver(domain, "leaver");
  GarbageWriter garbage(domain);
  ASSERT_TRUE(testing::wait_until([&] {
    for (const ScriptedAgent* a : {&good, &flood, &back, &twin_a, &twin_b, &leaver}) {
      if (!a->matched()) return false;
    }
    return garbage.matched();
  })) << server.output();

  constexpr int kFrames = 80;  // 8 s at 10 Hz
  constexpr double kSpeed = 20.0;
  std::mt19937 rng(7);
  const TimestampNs start = now_ns();
  double rss_after_warmup = 0;
  for (int k = 0; k < kFrames; ++k) {
    const TimestampNs t = start + k * kFrameNs;
    const double x = kSpeed * k * 0.1;
    // Honest: two vehicles keeping pace ahead of it.
    good.publish(t, x, 0, {car(15, 0), car(30, 3.7)});
    // Ten full frames of 50 boxes per frame period, 600 m aside.
    for (int j = 0; j < 10; ++j) {
      std::vector<DetectedBox> boxes;
      for (int b = 0; b < 50; ++b) boxes.push_back(car(8.0 + 5.0 * (b % 10), -8.0 + 4.0 * (b / 10)));
      flood.publish(t + j * (kFrameNs / 10), x, 600, std::move(boxes));
    }
    // A clock that jumps 200 s back half way through, 900 m aside.
    back.publish(k < kFrames / 2 ? t : t - 200'000'000'000LL, x, 900, {car(20, 0)});
    // Two vehicles both configured as "twin": the first at 1200 m, the second (from 1 s on) at 1500 m.
    twin_a.publish(t, x, 1200, {car(20, 0)});
    if (k >= 10) twin_b.publish(t + 5'000'000, x, 1500, {car(20, 0)});
    // Leaves after 2 s (its participant gone), returns with new writers at 4.5 s, 1800 m aside.
    if (k == 20) leaver.leave();
    if (k == 45) leaver.join();
    if (k < 20 || (k >= 45 && leaver.matched())) leaver.publish(t, x, 1800, {car(20, 0)});
    // Malformed CDR samples on the detections topic.
    for (int j = 0; j < 5; ++j) garbage.publish(rng);
    if (k == 30) rss_after_warmup = resident_mib(server.pid());
    std::this_thread::sleep_until(
        std::chrono::system_clock::time_point(std::chrono::nanoseconds(start + (k + 1) * kFrameNs)));
  }
  std::this_thread::sleep_for(1500ms);
  const double rss_end = resident_mib(server.pid());
  ASSERT_TRUE(server.running()) << "the server died:\n" << server.output();
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30000ms), 0) << server.output();

  std::ifstream summary_in(dir_ / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(summary_in);
  const auto& agents = s["agents"];
  std::cout << "server resident memory " << rss_after_warmup << " MiB after 3 s, " << rss_end << " MiB at the end; "
            << s["ticks"] << " ticks, " << s["ticks_skipped"] << " skipped\n";
  // Ticking all along: ~95 ticks of 10 Hz in 9.5 s.
  EXPECT_GE(s["ticks"].get<std::uint64_t>(), 80U) << s.dump(2);
  EXPECT_LT(rss_end - rss_after_warmup, 40.0) << "resident memory grew under the flood";

  // Two vehicles under one id: the second writer is refused while the first lives, and flagged.
  EXPECT_TRUE(agents["twin"]["id_conflict_flagged"].get<bool>()) << s.dump(2);
  EXPECT_GE(agents["twin"]["streams"]["detections"]["other_writer"].get<std::uint64_t>(), 60U) << s.dump(2);
  EXPECT_FALSE(agents["good"]["id_conflict_flagged"].get<bool>()) << s.dump(2);
  // The jump back: every frame after it is out of order.
  EXPECT_GE(agents["backjump"]["streams"]["detections"]["out_of_order"].get<std::uint64_t>(), 35U) << s.dump(2);
  // The leaver went stale, came back, and its new writer took the stream over.
  EXPECT_GE(agents["leaver"]["stale_transitions"].get<std::uint32_t>(), 1U) << s.dump(2);
  EXPECT_GE(agents["leaver"]["returns"].get<std::uint32_t>(), 1U) << s.dump(2);
  EXPECT_EQ(agents["leaver"]["streams"]["detections"]["owner_changes"].get<std::uint32_t>(), 1U) << s.dump(2);
  EXPECT_GE(agents["flood"]["streams"]["detections"]["accepted"].get<std::uint64_t>(), 100U) << s.dump(2);
  // The malformed samples: counted and logged, never delivered.
  EXPECT_GE(s["malformed_samples"].get<std::uint64_t>(), 100U) << s.dump(2);
  EXPECT_NE(server.output().find("malformed DDS samples"), std::string::npos) << server.output();

  const Table t = read_tracks(dir_ / "out" / "tracks.csv");
  EXPECT_EQ(t.ragged, 0U);
  // The honest agent's two vehicles: two long tracks, as alone.
  int long_tracks = 0;
  for (const auto& [id, rows] : rows_near(t, 0, 10)) long_tracks += rows >= 50 ? 1 : 0;
  EXPECT_EQ(long_tracks, 2) << server.output();
  // The first "twin" is tracked, the second never.
  EXPECT_FALSE(rows_near(t, 1200, 10).empty());
  EXPECT_TRUE(rows_near(t, 1500, 10).empty()) << "the second writer of one agent id reached the table";
  // The leaver's vehicle after its return.
  EXPECT_FALSE(rows_near(t, 1800, 10).empty());
}

TEST_F(HostileAgents, KillNineMidDriveLeavesEveryFinishedRowReadable) {
  const int domain = testing::test_domain_id(89);
  testing::Process server(kBin + "fusion_server", {"run", "-c", server_config(domain)},
                          (dir_ / "server.log").string());
  ScriptedAgent good(domain, "good");
  ASSERT_TRUE(testing::wait_until([&] { return good.matched(); })) << server.output();
  const TimestampNs start = now_ns();
  for (int k = 0; k < 40; ++k) {
    std::vector<DetectedBox> boxes;
    for (int b = 0; b < 20; ++b) boxes.push_back(car(10.0 + 8.0 * (b % 5), -8.0 + 4.0 * (b / 5)));
    good.publish(start + k * kFrameNs, 2.0 * k, 0, std::move(boxes));
    std::this_thread::sleep_until(
        std::chrono::system_clock::time_point(std::chrono::nanoseconds(start + (k + 1) * kFrameNs)));
  }
  server.signal(SIGKILL);
  server.wait(10000ms);
  const Table t = read_tracks(dir_ / "out" / "tracks.csv");
  EXPECT_TRUE(t.ends_in_newline) << "a row was cut in half";
  EXPECT_EQ(t.ragged, 0U);
  EXPECT_GE(t.rows.size(), 20U * 20U) << "rows finished before the kill are missing";
}

}  // namespace
}  // namespace cooptraj
