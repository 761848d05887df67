// Real DBCs and Ford Fusion candump logs from ../shared/data/can. Skipped,
// visibly, when the shared data is absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <regex>
#include <sstream>

#include "cooptraj/can/candump.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can/vehicle_state.hpp"

namespace cooptraj::can {
namespace {

namespace fs = std::filesystem;

fs::path can_data_dir() { return fs::path(COOPTRAJ_SHARED_DATA_DIR) / "can"; }

#define SKIP_WITHOUT(path)                                                   \
  do {                                                                       \
    if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << (path); \
  } while (false)

DbcDatabase load_dbc(const fs::path& path) {
  std::ifstream in(path);
  return parse_dbc(in, path.string());
}

/// An independent count: lines that start a BO_ statement and indented SG_ lines.
std::pair<std::size_t, std::size_t> grep_counts(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t messages = 0;
  std::size_t signals = 0;
  const std::regex bo(R"(^BO_ )");
  const std::regex sg(R"(^\s+SG_ )");
  while (std::getline(in, line)) {
    if (std::regex_search(line, bo)) ++messages;
    if (std::regex_search(line, sg)) ++signals;
  }
  return {messages, signals};
}

TEST(RealDbc, EveryFileParsesWithCountsMatchingAnIndependentCount) {
  const fs::path dir = can_data_dir() / "dbc";
  SKIP_WITHOUT(dir);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".dbc") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    DbcDatabase db;
    ASSERT_NO_THROW(db = load_dbc(f));
    const auto [messages, signals] = grep_counts(f);
    std::size_t multiplexed = 0;
    for (const DbcMessage& m : db.messages) {
      for (const DbcSignal& s : m.signals) multiplexed += s.mux_role != MuxRole::kNone ? 1 : 0;
    }
    std::cout << "[dbc] " << f.filename().string() << ": " << db.messages.size() << " messages, " << db.signal_count()
              << " signals (" << multiplexed << " multiplexing), " << db.dangling_references
              << " dangling references\n";
    EXPECT_EQ(db.messages.size(), messages);
    EXPECT_EQ(db.signal_count(), signals);
    EXPECT_GT(db.messages.size(), 0U);
  }
}

TEST(RealDbc, ExtendedIdsAndMultiplexingAreRecognised) {
  const fs::path base = can_data_dir() / "dbc" / "ford_lincoln_base_pt.dbc";
  const fs::path tesla = can_data_dir() / "dbc" / "tesla_model3_party.dbc";
  SKIP_WITHOUT(base);
  SKIP_WITHOUT(tesla);
  const DbcDatabase ford = load_dbc(base);
  const DbcMessage* ext = ford.find_message("PARSEDPushPCMtoGWM_ECG");
  ASSERT_NE(ext, nullptr);
  EXPECT_TRUE(ext->extended);
  EXPECT_EQ(ext->id, 2612224016U & 0x1FFFFFFFU);
  const DbcDatabase t = load_dbc(tesla);
  std::size_t muxed_messages = 0;
  for (const DbcMessage& m : t.messages) muxed_messages += m.multiplexor() != nullptr ? 1 : 0;
  EXPECT_GT(muxed_messages, 0U);
}

struct SpeedStats {
  std::size_t samples = 0;
  double mean_kmh = 0;
  double median_kmh = 0;
};

/// Mean wheel speed of WheelSpeed_CG1 through the VehicleStateMapper.
SpeedStats fusion_speed(const fs::path& log, const DbcDatabase& db) {
  VehicleStateConfig config;
  for (const char* wheel : {"WhlFl_W_Meas", "WhlFr_W_Meas", "WhlRl_W_Meas", "WhlRr_W_Meas"}) {
    config.wheel_speeds.push_back({"WheelSpeed_CG1", wheel});
  }
  // Ford Fusion 2017 tyre 235/45R18: (18 in * 25.4 / 2 + 0.45 * 235) mm = 0.334 m.
  config.wheel_radius_m = 0.334;
  VehicleStateMapper mapper(config, db);
  const DbcDecoder decoder(db);
  const DbcMessage* wheel_message = db.find_message("WheelSpeed_CG1");
  std::ifstream in(log);
  CandumpReader reader(in);
  std::vector<double> kmh;
  for (auto item = reader.next(); item.kind != CandumpReader::Item::Kind::kEnd; item = reader.next()) {
    if (item.kind != CandumpReader::Item::Kind::kFrame) continue;
    const auto decoded = decoder.decode(item.frame);
    if (!decoded || decoded->message != wheel_message) continue;
    if (mapper.update(*decoded, item.frame.sensor_stamp_ns, item.frame.receive_stamp_ns) && mapper.has_speed()) {
      kmh.push_back(mapper.state().speed_mps * 3.6);
    }
  }
  EXPECT_EQ(reader.counters().rejected, 0U);
  SpeedStats s;
  s.samples = kmh.size();
  if (kmh.empty()) return s;
  s.mean_kmh = std::accumulate(kmh.begin(), kmh.end(), 0.0) / static_cast<double>(kmh.size());
  std::nth_element(kmh.begin(), kmh.begin() + static_cast<std::ptrdiff_t>(kmh.size() / 2), kmh.end());
  s.median_kmh = kmh[kmh.size() / 2];
  return s;
}

TEST(FordFusionLogs, WheelSpeedsDecodeToTheAccSetSpeeds) {
  const fs::path dbc = can_data_dir() / "dbc" / "ford_fusion_2018_pt.dbc";
  const fs::path log50 = can_data_dir() / "logs" / "fusion2017_acc_50kmh.candump";
  const fs::path log60 = can_data_dir() / "logs" / "fusion2017_acc_60kmh.candump";
  SKIP_WITHOUT(dbc);
  SKIP_WITHOUT(log50);
  SKIP_WITHOUT(log60);
  const DbcDatabase db = load_dbc(dbc);
  const SpeedStats s50 = fusion_speed(log50, db);
  const SpeedStats s60 = fusion_speed(log60, db);
  std::cout << "[ford] acc_50kmh: " << s50.samples << " samples, mean " << s50.mean_kmh << " km/h, median "
            << s50.median_kmh << " km/h\n"
            << "[ford] acc_60kmh: " << s60.samples << " samples, mean " << s60.mean_kmh << " km/h, median "
            << s60.median_kmh << " km/h\n";
  ASSERT_GT(s50.samples, 100U);
  ASSERT_GT(s60.samples, 100U);
  EXPECT_NEAR(s50.median_kmh, 48.0, 2.0);
  EXPECT_NEAR(s60.median_kmh, 60.0, 2.0);
  EXPECT_NEAR(s50.mean_kmh, 48.0, 2.0);
  EXPECT_NEAR(s60.mean_kmh, 60.0, 2.0);
}

TEST(FordFusionLogs, EveryLogParsesWithoutRejections) {
  const fs::path dir = can_data_dir() / "logs";
  SKIP_WITHOUT(dir);
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".candump") continue;
    SCOPED_TRACE(e.path().string());
    std::ifstream in(e.path());
    CandumpReader reader(in);
    while (reader.next().kind != CandumpReader::Item::Kind::kEnd) {
    }
    EXPECT_GT(reader.counters().frames, 1000U);
    EXPECT_EQ(reader.counters().rejected, 0U);
    EXPECT_EQ(reader.counters().clock_jumps_backward, 0U);
  }
}

}  // namespace
}  // namespace cooptraj::can
