// Velodyne decoder on synthetic packets: geometry, per-point timing, return
// modes, range / sector limits, malformed input; calibration tables and YAML.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "lidar_test_support.hpp"

namespace cooptraj::lidar {
namespace {

using testing::make_packet;
using testing::set_azimuth;
using testing::set_channel;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr TimestampNs kHour = 3'600'000'000'000;
// 2026-12-12 08:00:00 UTC, a top of the hour.
constexpr TimestampNs kTopOfHour = 1'796'976'000'000'000'000 / kHour * kHour;

VelodyneDecoder make_decoder(VelodyneModel model, ReturnSelection sel = ReturnSelection::kStrongest) {
  DecoderConfig c;
  c.model = model;
  c.return_selection = sel;
  c.time_source = PacketTimeSource::kSensorTopOfHour;
  c.min_range_m = 0.1;
  c.max_range_m = 300.0;
  return VelodyneDecoder(c, default_calibration(model));
}

TEST(VelodyneDecoder, PlacesPointAtRangeAlongCalibratedBeam) {
  // VLP-16 laser 1 has elevation +1 deg, no azimuth correction.
  VelodyneDecoder d = make_decoder(VelodyneModel::kVlp16);
  auto pkt = make_packet(9000, 40, 0, 0, 1000, 0x37, 0x22);  // all channels empty
  set_channel(pkt, 0, 1, 5000, 77);                           // 10 m at 2 mm units
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(d.decode(pkt, kTopOfHour + 1'000'000, pts).is_ok());
  ASSERT_EQ(pts.size(), 1U);
  const LidarPoint& p = pts[0];
  // Azimuth 90 deg (+ 2.304 us of a 40 cdeg / 110.592 us block): clockwise, so -y.
  const double az = (9000.0 + 40.0 * 2.304 / 110.592) / 100.0 * kDeg;
  const double az_q = std::round(az / kDeg * 100.0) / 100.0 * kDeg;  // table resolution 0.01 deg
  EXPECT_NEAR(p.x_m, 10.0 * std::cos(kDeg) * std::cos(az_q), 1e-4);
  EXPECT_NEAR(p.y_m, -10.0 * std::cos(kDeg) * std::sin(az_q), 1e-4);
  EXPECT_NEAR(p.z_m, 10.0 * std::sin(kDeg), 1e-4);
  EXPECT_FLOAT_EQ(p.intensity, 77.0F);
  EXPECT_EQ(p.laser_id, 1);
  EXPECT_EQ(p.ring, 8);  // elevations -15..15 step 2: +1 deg is the 9th lowest
  EXPECT_EQ(p.return_type, ReturnType::kStrongest);
}

TEST(VelodyneDecoder, Vlp32cDistanceUnitIsFourMillimetres) {
  VelodyneDecoder d = make_decoder(VelodyneModel::kVlp32c);
  auto pkt = make_packet(0, 20, 0, 0, 0, 0x37, 0x28);
  set_channel(pkt, 0, 5, 2500, 10);  // channel 5: elevation 0
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(d.decode(pkt, kTopOfHour, pts).is_ok());
  ASSERT_EQ(pts.size(), 1U);
  EXPECT_NEAR(pts[0].distance_m, 10.0, 1e-5);
  EXPECT_NEAR(std::hypot(pts[0].x_m, pts[0].y_m), 10.0, 1e-4);
  EXPECT_NEAR(pts[0].z_m, 0.0, 1e-5);
}

TEST(VelodyneDecoder, PerPointTimesFollowFiringTables) {
  const std::uint32_t us = 1'234'567;
  const TimestampNs packet_ns = kTopOfHour + static_cast<TimestampNs>(us) * 1000;
  struct Case {
    VelodyneModel model;
    std::uint8_t product;
    std::size_t block, channel;
    double offset_us;
  };
  const Case cases[] = {
      {VelodyneModel::kVlp16, 0x22, 3, 17, 3 * 110.592 + 55.296 + 2.304},  // 2nd sequence, laser 1
      {VelodyneModel::kVlp32c, 0x28, 2, 5, 2 * 55.296 + 2 * 2.304},        // lasers fire in pairs
      {VelodyneModel::kHdl32e, 0x21, 11, 7, 11 * 46.080 + 7 * 1.152},
  };
  for (const Case& c : cases) {
    VelodyneDecoder d = make_decoder(c.model);
    auto pkt = make_packet(100, 20, 0, 0, us, 0x37, c.product);
    set_channel(pkt, c.block, c.channel, 3000, 1);
    std::vector<LidarPoint> pts;
    ASSERT_TRUE(d.decode(pkt, packet_ns + 3'000'000, pts).is_ok());
    ASSERT_EQ(pts.size(), 1U) << to_string(c.model);
    EXPECT_NEAR(static_cast<double>(pts[0].stamp_ns - packet_ns), c.offset_us * 1000.0, 1.0) << to_string(c.model);
  }
}

TEST(VelodyneDecoder, ResolvesTopOfHourAcrossRollover) {
  VelodyneDecoder d = make_decoder(VelodyneModel::kVlp16);
  // Sensor says 59:59.9 but the host received it at 00:00.2 of the next hour.
  auto pkt = make_packet(0, 40, 1000, 1, 3'599'900'000U, 0x37, 0x22);
  EXPECT_EQ(d.packet_time(pkt, kTopOfHour + 200'000'000), kTopOfHour - 100'000'000);
  // And the other way round.
  auto early = make_packet(0, 40, 1000, 1, 100'000U, 0x37, 0x22);
  EXPECT_EQ(d.packet_time(early, kTopOfHour - 50'000'000), kTopOfHour + 100'000'000);
  // An impossible us-past-hour falls back to the receipt time and is counted.
  auto bad = make_packet(0, 40, 1000, 1, 3'700'000'000U, 0x37, 0x22);
  EXPECT_EQ(d.packet_time(bad, kTopOfHour + 5), kTopOfHour + 5);
  EXPECT_EQ(d.stats().bad_timestamp, 1U);
}

TEST(VelodyneDecoder, InterpolatesAzimuthBetweenBlocks) {
  DecoderConfig c;
  c.model = VelodyneModel::kHdl32e;
  VelodyneDecoder d(c, default_calibration(VelodyneModel::kHdl32e));
  auto pkt = make_packet(1000, 16, 0, 0, 0, 0x37, 0x21);
  set_channel(pkt, 4, 20, 5000, 1);
  set_channel(pkt, 11, 20, 5000, 1);  // last block: extrapolated with the previous step
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(d.decode(pkt, kTopOfHour, pts).is_ok());
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_NEAR(pts[0].azimuth_deg, (1000 + 4 * 16 + 16 * 20 * 1.152 / 46.08) / 100.0, 0.006);
  EXPECT_NEAR(pts[1].azimuth_deg, (1000 + 11 * 16 + 16 * 20 * 1.152 / 46.08) / 100.0, 0.006);
}

TEST(VelodyneDecoder, DualReturnSelectsEchoes) {
  // Block pair (0,1): block 0 = last echo at 20 m (refl 10), block 1 = strongest at 8 m (refl 200).
  auto pkt = make_packet(0, 20, 0, 0, 0, 0x39, 0x28);
  for (std::size_t b = 0; b < 12; b += 2) {
    set_azimuth(pkt, b + 1, static_cast<std::uint16_t>(b / 2 * 20));
    set_azimuth(pkt, b, static_cast<std::uint16_t>(b / 2 * 20));
  }
  set_channel(pkt, 0, 5, 5000, 10);
  set_channel(pkt, 1, 5, 2000, 200);
  // Channel 7: a single echo, reported identically in both blocks.
  set_channel(pkt, 0, 7, 2500, 50);
  set_channel(pkt, 1, 7, 2500, 50);
  auto decode = [&](ReturnSelection sel) {
    VelodyneDecoder d = make_decoder(VelodyneModel::kVlp32c, sel);
    std::vector<LidarPoint> pts;
    EXPECT_TRUE(d.decode(pkt, kTopOfHour, pts).is_ok());
    return pts;
  };
  const auto strongest = decode(ReturnSelection::kStrongest);
  ASSERT_EQ(strongest.size(), 2U);
  EXPECT_NEAR(strongest[0].distance_m, 10.0, 1e-4);  // channel 7's single echo (block 0 first)
  EXPECT_NEAR(strongest[1].distance_m, 8.0, 1e-4);
  const auto last = decode(ReturnSelection::kLast);
  ASSERT_EQ(last.size(), 2U);
  EXPECT_NEAR(last[0].distance_m, 20.0, 1e-4);
  EXPECT_NEAR(last[1].distance_m, 10.0, 1e-4);
  const auto dual = decode(ReturnSelection::kDual);
  ASSERT_EQ(dual.size(), 3U);  // the duplicate of channel 7 is dropped
  EXPECT_EQ(dual[0].return_type, ReturnType::kLast);
  EXPECT_EQ(dual[1].return_type, ReturnType::kStrongestAndLast);
  EXPECT_EQ(dual[2].return_type, ReturnType::kStrongest);
  // Both echoes of a pair were fired together.
  EXPECT_EQ(dual[0].stamp_ns, dual[2].stamp_ns);
}

TEST(VelodyneDecoder, Vlp16AzimuthsFollowTheManualInEveryBlockAndReturnMode) {
  // VLP-16 manual, precision azimuth: a point fired t after its block's first
  // firing lies at azimuth(block) + gap * t / 110.592 us, where gap is the step
  // to the next block with a new azimuth: one block ahead in single return
  // modes, two in dual return mode (a block pair shares its azimuth); the
  // packet's last block (pair) takes the gap before it. Every channel of
  // every block is checked, so an error in either firing sequence shows.
  constexpr double kBlockUs = 110.592, kSequenceUs = 55.296, kSlotUs = 2.304;
  for (const bool dual : {false, true}) {
    const std::uint16_t gap = 40;  // 600 rpm
    auto pkt = make_packet(0, 0, 0, 0, 0, dual ? 0x39 : 0x37, 0x22);
    for (std::size_t b = 0; b < 12; ++b) {
      set_azimuth(pkt, b, static_cast<std::uint16_t>(35900 + (dual ? b / 2 : b) * gap) % 36000);  // crosses 0
      for (std::size_t j = 0; j < 32; ++j) set_channel(pkt, b, j, static_cast<std::uint16_t>(2500 + 40 * b + j), 10);
    }
    VelodyneDecoder d = make_decoder(VelodyneModel::kVlp16, dual ? ReturnSelection::kDual : ReturnSelection::kStrongest);
    std::vector<LidarPoint> pts;
    ASSERT_TRUE(d.decode(pkt, kTopOfHour, pts).is_ok());
    ASSERT_EQ(pts.size(), 12U * 32U) << "dual " << dual;
    const Calibration cal = default_calibration(VelodyneModel::kVlp16);
    for (const LidarPoint& p : pts) {
      // The block and channel from the distance written above.
      const long code = std::lround(p.distance_m / 0.002) - 2500;
      const std::size_t block = static_cast<std::size_t>(code / 40), channel = static_cast<std::size_t>(code % 40);
      ASSERT_LT(block, 12U);
      ASSERT_LT(channel, 32U);
      const double t_us = static_cast<double>(channel / 16) * kSequenceUs + static_cast<double>(channel % 16) * kSlotUs;
      const double expected_cdeg = 35900.0 + static_cast<double>(dual ? block / 2 : block) * gap + gap * t_us / kBlockUs -
                                   cal.lasers[channel % 16].rot_correction_rad / kDeg * 100.0;
      const double expected = std::fmod(expected_cdeg / 100.0 + 360.0, 360.0);
      double diff = std::fmod(p.azimuth_deg - expected + 540.0, 360.0) - 180.0;
      EXPECT_NEAR(diff, 0.0, 0.006) << (dual ? "dual" : "strongest") << " block " << block << " channel " << channel;
    }
  }
}

TEST(VelodyneDecoder, AppliesRangeLimitsAndCloudSector) {
  DecoderConfig c;
  c.model = VelodyneModel::kVlp16;
  c.min_range_m = 1.0;
  c.max_range_m = 50.0;
  c.cloud_min_angle_deg = 350.0;  // wraps through 0
  c.cloud_max_angle_deg = 10.0;
  VelodyneDecoder d(c, default_calibration(VelodyneModel::kVlp16));
  std::vector<LidarPoint> pts;
  auto near = make_packet(35000, 40, 400, 1, 0, 0x37, 0x22);    // 0.8 m: too close
  auto far = make_packet(35000, 40, 30000, 1, 0, 0x37, 0x22);   // 60 m: too far
  auto inside = make_packet(35900, 40, 5000, 1, 0, 0x37, 0x22); // 359 .. 3.4 deg, 10 m
  auto outside = make_packet(9000, 40, 5000, 1, 0, 0x37, 0x22);
  for (const auto* p : {&near, &far, &inside, &outside}) ASSERT_TRUE(d.decode(*p, kTopOfHour, pts).is_ok());
  EXPECT_EQ(pts.size(), 12U * 32U);
  EXPECT_EQ(d.stats().out_of_range, 2U * 12U * 32U);
  EXPECT_EQ(d.stats().outside_sector, 12U * 32U);
}

TEST(VelodyneDecoder, CountsMalformedPacketsWithoutEmittingPoints) {
  VelodyneDecoder d = make_decoder(VelodyneModel::kVlp32c);
  std::vector<LidarPoint> pts;
  const auto good = make_packet(0, 20, 2500, 1, 0, 0x37, 0x28);
  // Truncated.
  EXPECT_EQ(d.decode(std::span(good).first(700), 0, pts).code(), StatusCode::kTruncated);
  // Too long.
  std::vector<std::uint8_t> longer(good);
  longer.resize(1300, 0);
  EXPECT_EQ(d.decode(longer, 0, pts).code(), StatusCode::kInvalidArgument);
  // Garbage of the right size.
  std::mt19937 rng(42);
  std::vector<std::uint8_t> garbage(1206);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(d.decode(garbage, 0, pts).code(), StatusCode::kInvalidArgument);
  // Position packet: recognised, not an error.
  EXPECT_TRUE(d.decode(std::vector<std::uint8_t>(512, 0), 0, pts).is_ok());
  // One corrupted block: the rest is decoded.
  auto damaged = good;
  damaged[300] = 0x00;  // flag of block 3
  EXPECT_TRUE(d.decode(damaged, 0, pts).is_ok());
  EXPECT_TRUE(pts.size() == 11U * 32U);
  EXPECT_EQ(d.stats().rejected_packets, 3U);
  EXPECT_EQ(d.stats().position_packets, 1U);
  EXPECT_EQ(d.stats().invalid_blocks, 12U + 1U);
  EXPECT_EQ(d.stats().data_packets, 1U);
}

TEST(VelodyneDecoder, CountsProductAndReturnModeMismatch) {
  VelodyneDecoder d = make_decoder(VelodyneModel::kVlp32c);
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(d.decode(make_packet(0, 20, 2500, 1, 0, 0x38, 0x22), 0, pts).is_ok());
  EXPECT_EQ(d.stats().product_id_mismatch, 1U);
  EXPECT_EQ(d.stats().return_mode_mismatch, 1U);
  EXPECT_EQ(pts.front().return_type, ReturnType::kLast);
}

TEST(VelodyneDecoder, RejectsCalibrationOfAnotherModel) {
  DecoderConfig c;
  c.model = VelodyneModel::kVlp16;
  EXPECT_THROW(VelodyneDecoder(c, default_calibration(VelodyneModel::kVlp32c)), ConfigError);
  c.min_range_m = 5.0;
  c.max_range_m = 1.0;
  EXPECT_THROW(VelodyneDecoder(c, default_calibration(VelodyneModel::kVlp16)), ConfigError);
}

TEST(Calibration, BuiltInTablesMatchPublishedYaml) {
  const std::pair<VelodyneModel, const char*> models[] = {
      {VelodyneModel::kVlp16, "VLP16.yaml"}, {VelodyneModel::kVlp32c, "VLP32.yaml"}, {VelodyneModel::kHdl32e, "HDL32.yaml"}};
  for (const auto& [model, file] : models) {
    std::ifstream in(testing::shared_data(std::filesystem::path("lidar/calibration") / file));
    if (!in) {
      GTEST_SKIP() << "shared data missing: lidar/calibration/" << file;
    }
    const Calibration yaml = parse_calibration_yaml(in, file, laser_count(model));
    const Calibration builtin = default_calibration(model);
    ASSERT_EQ(yaml.lasers.size(), builtin.lasers.size());
    EXPECT_DOUBLE_EQ(yaml.distance_resolution_m, builtin.distance_resolution_m) << file;
    for (std::size_t i = 0; i < yaml.lasers.size(); ++i) {
      EXPECT_NEAR(yaml.lasers[i].vert_correction_rad, builtin.lasers[i].vert_correction_rad, 0.001 * kDeg) << file << " " << i;
      EXPECT_NEAR(yaml.lasers[i].rot_correction_rad, builtin.lasers[i].rot_correction_rad, 0.001 * kDeg) << file << " " << i;
      EXPECT_EQ(yaml.lasers[i].ring, builtin.lasers[i].ring);
    }
  }
}

TEST(Calibration, YamlErrorsNameTheKey) {
  std::istringstream unknown("lasers:\n  - {laser_id: 0, vert_corection: 0.1}\n");
  try {
    (void)parse_calibration_yaml(unknown, "x.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("vert_corection"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("x.yaml"), std::string::npos);
  }
  std::istringstream count("num_lasers: 2\nlasers:\n  - {laser_id: 0, vert_correction: 0.1}\n");
  EXPECT_THROW((void)parse_calibration_yaml(count, "c.yaml"), ConfigError);
  std::istringstream wrong_model("lasers:\n  - {laser_id: 0, vert_correction: 0.1}\n");
  EXPECT_THROW((void)parse_calibration_yaml(wrong_model, "m.yaml", 16), ConfigError);
  std::istringstream mistyped("lasers:\n  - {laser_id: 0, vert_correction: abc}\n");
  EXPECT_THROW((void)parse_calibration_yaml(mistyped, "t.yaml"), ConfigError);
}

TEST(Calibration, NonFiniteOrAbsurdValuesAreOneErrorNamingLaserAndKey) {
  for (const std::string& bad : {std::string("vert_correction: .nan"), std::string("rot_correction: 1e308"),
                                 std::string("dist_correction: -.inf"), std::string("vert_correction: 2.0"),
                                 std::string("horiz_offset_correction: 5"), std::string("max_intensity: 300")}) {
    std::istringstream in("lasers:\n  - {laser_id: 0, vert_correction: 0.1}\n  - {laser_id: 1, " + bad + "}\n");
    try {
      (void)parse_calibration_yaml(in, "bad.yaml");
      FAIL() << "no error for " << bad;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("laser_id 1"), std::string::npos) << what;
      EXPECT_NE(what.find(bad.substr(0, bad.find(':'))), std::string::npos) << what;
    }
  }
  std::istringstream resolution("distance_resolution: .nan\nlasers:\n  - {laser_id: 0}\n");
  EXPECT_THROW((void)parse_calibration_yaml(resolution, "r.yaml"), ConfigError);
}

TEST(Calibration, ParsesModelNames) {
  EXPECT_EQ(parse_model("VLP32"), VelodyneModel::kVlp32c);
  EXPECT_EQ(parse_model("hdl-32e"), VelodyneModel::kHdl32e);
  EXPECT_EQ(parse_model("vlp16"), VelodyneModel::kVlp16);
  EXPECT_FALSE(parse_model("vls128").has_value());
}

}  // namespace
}  // namespace cooptraj::lidar
