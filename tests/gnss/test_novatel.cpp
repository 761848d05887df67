#include <gtest/gtest.h>

#include <cmath>

#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/novatel.hpp"
#include "test_helpers.hpp"

namespace cooptraj::gnss {
namespace {

using test::put;

const std::string kBestposA =
    "#BESTPOSA,ICOM1,0,80.0,FINESTEERING,1957,339804.750,00000800,7145,6938;SOL_COMPUTED,SINGLE,29.44387747069,"
    "-98.61473389841,255.7484,-26.0000,WGS84,2.1423,2.2259,4.1807,\"\",0.000,0.000,8,8,8,0,0,02,00,01*b52aef0c";

TEST(NovatelAscii, DecodesARealBestposLog) {
  const auto r = parse_novatel_ascii(kBestposA + "\r\n");
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->message, "BESTPOS");
  EXPECT_EQ(r->protocol, Protocol::kNovatelAscii);
  EXPECT_DOUBLE_EQ(r->latitude_deg, 29.44387747069);
  EXPECT_DOUBLE_EQ(r->longitude_deg, -98.61473389841);
  EXPECT_DOUBLE_EQ(r->altitude_msl_m, 255.7484);
  EXPECT_NEAR(r->height_m, 229.7484, 1e-9);  // MSL + undulation
  EXPECT_EQ(r->fix_quality, FixQuality::kSingle);
  EXPECT_EQ(r->satellites_used, 8);
  EXPECT_NEAR(r->position_covariance_enu_m2[0], 2.2259 * 2.2259, 1e-9);  // east = longitude sigma
  EXPECT_NEAR(r->position_covariance_enu_m2[4], 2.1423 * 2.1423, 1e-9);
  EXPECT_NEAR(r->position_covariance_enu_m2[8], 4.1807 * 4.1807, 1e-9);
  ASSERT_TRUE(r->has_sensor_time);
  EXPECT_EQ(r->sensor_stamp_ns, unix_ns_from_gps(1957, 339804.750));
}

TEST(NovatelAscii, RejectsABadCrcAndAMalformedField) {
  std::string bad = kBestposA;
  bad[40] = '9';
  EXPECT_EQ(parse_novatel_ascii(bad).status().code(), StatusCode::kInvalidArgument);
  const auto m = parse_novatel_ascii(test::novatel_ascii(
      "BESTPOSA,COM1,0,80.0,FINESTEERING,1957,339804.750,0,0,0;SOL_COMPUTED,SINGLE,abc,-98.6,255.7,-26,WGS84,1,1,1,\"\",0,0,8,8,8,0,0,02,00,01"));
  EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
  const auto t = parse_novatel_ascii(test::novatel_ascii("BESTPOSA,COM1,0,80.0,FINESTEERING,1957,339804.750,0,0,0;SOL_COMPUTED,SINGLE,29.4"));
  EXPECT_EQ(t.status().code(), StatusCode::kTruncated);
}

TEST(NovatelAscii, ReportsUnsupportedLogsAsNotFound) {
  const auto r = parse_novatel_ascii(test::novatel_ascii("PSRDOP2A,COM1,0,80.0,FINESTEERING,1957,339804.750,0,0,0;1.5,1.2,0.9,0"));
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

TEST(NovatelAscii, UnknownTimeStatusGivesNoSensorTime) {
  const auto r = parse_novatel_ascii(test::novatel_ascii(
      "BESTPOSA,COM1,0,80.0,UNKNOWN,0,0.000,0,0,0;INSUFFICIENT_OBS,NONE,0,0,0,0,WGS84,0,0,0,\"\",0,0,0,0,0,0,0,00,00,00"));
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_FALSE(r->has_sensor_time);
  EXPECT_EQ(r->fix_quality, FixQuality::kNone);
}

TEST(NovatelAscii, DecodesInspvaxWithAttitudeConventions) {
  const auto r = parse_novatel_ascii(test::novatel_ascii(
      "INSPVAXA,COM1,0,0.0,FINESTEERING,2080,412623.000,0,0,0;INS_SOLUTION_GOOD,INS_RTKFIXED,51.1,-114.0,1000.0,-17.0,"
      "1.0,2.0,0.5,3.0,4.0,30.0,0.01,0.02,0.03,0.1,0.2,0.3,0.5,0.6,0.7,00000000,0"));
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->fix_quality, FixQuality::kRtkFixed);
  EXPECT_NEAR(r->height_m, 983.0, 1e-9);
  EXPECT_DOUBLE_EQ(r->velocity_north_mps, 1.0);
  EXPECT_DOUBLE_EQ(r->velocity_east_mps, 2.0);
  EXPECT_NEAR(r->roll_rad, deg_to_rad(3.0), 1e-12);
  EXPECT_NEAR(r->pitch_rad, -deg_to_rad(4.0), 1e-12);  // nose up 4 deg -> our pitch -4 deg
  EXPECT_NEAR(r->yaw_rad, deg_to_rad(60.0), 1e-12);    // azimuth 30 -> ENU 60
  EXPECT_NEAR(r->position_covariance_enu_m2[0], 0.02 * 0.02, 1e-12);
  EXPECT_NEAR(r->attitude_covariance_rad2[8], std::pow(deg_to_rad(0.7), 2), 1e-15);
  EXPECT_TRUE(r->has(content::kPosition | content::kVelocity | content::kAttitude));
}

TEST(NovatelAscii, DecodesShortHeaderInspvas) {
  const auto r = parse_novatel_ascii(test::novatel_ascii(
      "INSPVASA,2080,412623.500;2080,412623.500000000,51.1,-114.0,1000.0,1.0,2.0,0.5,3.0,4.0,30.0,INS_SOLUTION_GOOD", '%'));
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->message, "INSPVA");
  EXPECT_EQ(r->sensor_stamp_ns, unix_ns_from_gps(2080, 412623.5));
}

TEST(NovatelBinary, DecodesInspvaAndConvertsAzimuthAndPitch) {
  const auto m = test::novatel_binary(507, 2080, 412623400,
                                      test::inspva_body(2080, 412623.4, 51.0, -114.0, 1048.5, 10.0, -5.0, 0.25, 1.5, 2.5, 270.0));
  const auto r = parse_novatel_binary(m);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->message, "INSPVA");
  EXPECT_EQ(r->protocol, Protocol::kNovatelBinary);
  EXPECT_DOUBLE_EQ(r->height_m, 1048.5);  // INSPVA height is ellipsoidal
  EXPECT_DOUBLE_EQ(r->velocity_north_mps, 10.0);
  EXPECT_DOUBLE_EQ(r->velocity_east_mps, -5.0);
  EXPECT_DOUBLE_EQ(r->velocity_up_mps, 0.25);
  EXPECT_NEAR(r->yaw_rad, M_PI, 1e-12);  // azimuth 270 = west
  EXPECT_NEAR(r->pitch_rad, -deg_to_rad(2.5), 1e-12);
  EXPECT_EQ(r->fix_quality, FixQuality::kDeadReckoning);
  EXPECT_EQ(r->sensor_stamp_ns, unix_ns_from_gps(2080, 412623.4));
}

TEST(NovatelBinary, DecodesShortHeaderAndCorrimudataRates) {
  std::vector<std::uint8_t> b;
  put<std::uint32_t>(b, 2080);
  for (double v : {412623.01, 0.001, 0.002, 0.003, 0.04, 0.05, 0.098}) put(b, v);
  NovatelConfig config;
  config.imu_rate_hz = 200.0;
  const auto r = parse_novatel_binary(test::novatel_binary_short(813, 2080, 412623010, b), config);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->message, "CORRIMUDATA");
  EXPECT_NEAR(r->angular_rate_rps[0], 0.002 * 200, 1e-12);   // roll rate (about forward)
  EXPECT_NEAR(r->angular_rate_rps[1], -0.001 * 200, 1e-12);  // pitch rate about right -> about left
  EXPECT_NEAR(r->angular_rate_rps[2], 0.003 * 200, 1e-12);
  EXPECT_NEAR(r->acceleration_mps2[0], 0.05 * 200, 1e-12);
  EXPECT_NEAR(r->acceleration_mps2[1], -0.04 * 200, 1e-12);
  EXPECT_NEAR(r->acceleration_mps2[2], 0.098 * 200, 1e-12);
}

TEST(NovatelBinary, InscovReordersAttitudeCovarianceToRollPitchYaw) {
  std::vector<std::uint8_t> b;
  put<std::uint32_t>(b, 2080);
  put(b, 412623.0);
  for (int i = 0; i < 9; ++i) put(b, static_cast<double>(i));             // position
  const double att[9] = {1, 0.1, 0.2, 0.1, 4, 0.3, 0.2, 0.3, 9};            // about x right, y fwd, z up [deg^2]
  for (double v : att) put(b, v);
  for (int i = 0; i < 9; ++i) put(b, static_cast<double>(10 + i));        // velocity
  const auto r = parse_novatel_binary(test::novatel_binary(264, 2080, 412623000, b));
  ASSERT_TRUE(r) << r.status().to_string();
  const double k = deg_to_rad(1) * deg_to_rad(1);
  EXPECT_NEAR(r->attitude_covariance_rad2[0], 4 * k, 1e-15);     // roll = about y forward
  EXPECT_NEAR(r->attitude_covariance_rad2[4], 1 * k, 1e-15);     // pitch = about -x
  EXPECT_NEAR(r->attitude_covariance_rad2[1], -0.1 * k, 1e-15);  // cov(y, -x)
  EXPECT_NEAR(r->attitude_covariance_rad2[8], 9 * k, 1e-15);
  EXPECT_DOUBLE_EQ(r->position_covariance_enu_m2[5], 5.0);
  EXPECT_DOUBLE_EQ(r->velocity_covariance_enu[0], 10.0);
}

TEST(NovatelBinary, TimeLogReportsTheLeapSeconds) {
  std::vector<std::uint8_t> b;
  put<std::uint32_t>(b, 0);
  put(b, 1e-9);
  put(b, 1e-10);
  put(b, -18.0);
  put<std::uint32_t>(b, 2017);
  for (std::uint8_t v : {7, 12, 22, 23}) b.push_back(v);
  put<std::uint32_t>(b, 6000);
  put<std::uint32_t>(b, 1);  // VALID
  const auto r = parse_novatel_binary(test::novatel_binary(101, 1957, 339804000, b));
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_TRUE(r->has(content::kUtcOffset));
  EXPECT_DOUBLE_EQ(r->gps_minus_utc_s, 18.0);
}

TEST(NovatelBinary, TruncatedBadCrcUnsupportedAndResponseAreDistinguished) {
  auto m = test::novatel_binary(507, 2080, 1, test::inspva_body(2080, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1));
  EXPECT_EQ(parse_novatel_binary(std::span(m).first(60)).status().code(), StatusCode::kTruncated);
  auto bad = m;
  bad[40] ^= 0xFF;
  EXPECT_EQ(parse_novatel_binary(bad).status().code(), StatusCode::kInvalidArgument);
  const auto short_body = test::novatel_binary(507, 2080, 1, std::vector<std::uint8_t>(40, 0));
  EXPECT_EQ(parse_novatel_binary(short_body).status().code(), StatusCode::kTruncated);
  EXPECT_EQ(parse_novatel_binary(test::novatel_binary(1163, 2080, 1, std::vector<std::uint8_t>(20, 0))).status().code(),
            StatusCode::kNotFound);
  auto response = test::novatel_binary(1, 2080, 1, std::vector<std::uint8_t>(8, 0));
  response[6] = 0x80;
  response.resize(response.size() - 4);
  put<std::uint32_t>(response, novatel_crc32(response.data(), response.size()));
  EXPECT_EQ(parse_novatel_binary(response).status().code(), StatusCode::kNotFound);
}

TEST(NovatelBinary, NonFiniteValuesAreRejected) {
  const auto m = test::novatel_binary(507, 2080, 1, test::inspva_body(2080, 1, std::nan(""), 1, 1, 1, 1, 1, 1, 1, 1));
  EXPECT_EQ(parse_novatel_binary(m).status().code(), StatusCode::kInvalidArgument);
}

TEST(NovatelBinary, StatusBeyondIntRangeIsAnUnknownStatus) {
  // Found by fuzz_novatel: a uint32 status above INT_MAX was converted to int (undefined behaviour).
  const auto m = test::novatel_binary(
      507, 2080, 1, test::inspva_body(2080, 1, 51.0, -114.0, 1, 1, 1, 1, 1, 1, 1, 3'000'000'000U));
  const auto r = parse_novatel_binary(m);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->fix_quality, FixQuality::kNone);
}

TEST(NovatelFixQuality, MapsPositionTypes) {
  EXPECT_EQ(novatel_fix_quality(0), FixQuality::kNone);
  EXPECT_EQ(novatel_fix_quality(16), FixQuality::kSingle);
  EXPECT_EQ(novatel_fix_quality(17), FixQuality::kDgps);
  EXPECT_EQ(novatel_fix_quality(34), FixQuality::kRtkFloat);
  EXPECT_EQ(novatel_fix_quality(50), FixQuality::kRtkFixed);
  EXPECT_EQ(novatel_fix_quality(56), FixQuality::kRtkFixed);
  EXPECT_EQ(novatel_fix_quality(19), FixQuality::kDeadReckoning);
}

}  // namespace
}  // namespace cooptraj::gnss
