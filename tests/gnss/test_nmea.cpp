#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>

#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/nmea.hpp"
#include "test_helpers.hpp"

namespace cooptraj::gnss {
namespace {

using test::nmea;

TEST(Nmea, GgaGivesPositionQualityAndNoTimeWithoutADate) {
  NmeaContext ctx;
  const auto r = parse_nmea(nmea("GNGGA,132819.60,4134.49795459,N,09345.03431408,W,4,10,0.9,278.161,M,-31.442,M,6.6,0133"), ctx);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->message, "GGA");
  EXPECT_NEAR(r->latitude_deg, 41.0 + 34.49795459 / 60.0, 1e-12);
  EXPECT_NEAR(r->longitude_deg, -(93.0 + 45.03431408 / 60.0), 1e-12);
  EXPECT_DOUBLE_EQ(r->altitude_msl_m, 278.161);
  EXPECT_NEAR(r->height_m, 278.161 - 31.442, 1e-9);
  EXPECT_EQ(r->fix_quality, FixQuality::kRtkFixed);
  EXPECT_EQ(r->satellites_used, 10);
  EXPECT_FALSE(r->has_sensor_time);
}

TEST(Nmea, RmcSetsTheDateForLaterGgaAndRollsOverAtMidnight) {
  NmeaContext ctx;
  const auto rmc = parse_nmea(nmea("GPRMC,235959.50,A,2926.6326482,N,09836.8840339,W,10.0,90.0,311216,0.0,E,A"), ctx);
  ASSERT_TRUE(rmc) << rmc.status().to_string();
  EXPECT_EQ(rmc->sensor_stamp_ns, unix_ns_from_utc(2016, 12, 31, 86399 * kNsPerSecond + 500 * kNsPerMs));
  EXPECT_NEAR(rmc->velocity_east_mps, 10.0 * 1852.0 / 3600.0, 1e-9);
  EXPECT_NEAR(rmc->velocity_north_mps, 0.0, 1e-9);
  const auto gga = parse_nmea(nmea("GPGGA,000000.50,2926.6326,N,09836.8840,W,1,08,1.2,255.75,M,-26.00,M,,"), ctx);
  ASSERT_TRUE(gga);
  EXPECT_EQ(gga->sensor_stamp_ns, unix_ns_from_utc(2017, 1, 1, 500 * kNsPerMs));
}

TEST(Nmea, RmcVoidStatusIsNoFix) {
  NmeaContext ctx;
  const auto r = parse_nmea("$GPRMC,095255.810,V,2712.6404,S,15303.1201,E,0.00,0.00,080407,,,A*6E", ctx);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->fix_quality, FixQuality::kNone);
  EXPECT_LT(r->latitude_deg, 0.0);
  EXPECT_EQ(r->sensor_stamp_ns, unix_ns_from_utc(2007, 4, 8, (9 * 3600 + 52 * 60 + 55) * kNsPerSecond + 810 * kNsPerMs));
}

TEST(Nmea, VtgHdtGstZda) {
  NmeaContext ctx;
  const auto vtg = parse_nmea(nmea("GPVTG,180.0,T,,M,1.0,N,1.852,K,D"), ctx);
  ASSERT_TRUE(vtg) << vtg.status().to_string();
  EXPECT_NEAR(vtg->velocity_north_mps, -1852.0 / 3600.0, 1e-9);
  EXPECT_EQ(vtg->fix_quality, FixQuality::kDgps);
  EXPECT_FALSE(parse_nmea(nmea("GPVTG,180.0,T,,M,1.0,N,1.852,K,N"), ctx)->has(content::kVelocity));

  const auto hdt = parse_nmea(nmea("GPHDT,90.0,T"), ctx);
  ASSERT_TRUE(hdt);
  EXPECT_NEAR(hdt->yaw_rad, 0.0, 1e-12);
  EXPECT_TRUE(hdt->has(content::kHeading));

  const auto zda = parse_nmea(nmea("GPZDA,120000.00,15,03,2021,00,00"), ctx);
  ASSERT_TRUE(zda);
  EXPECT_EQ(zda->sensor_stamp_ns, unix_ns_from_utc(2021, 3, 15, 12 * 3600 * kNsPerSecond));

  // Error ellipse 2 m x 1 m with the major axis to the north-east.
  const auto gst = parse_nmea(nmea("GPGST,120001.00,1.5,2.0,1.0,45.0,1.6,1.6,3.0"), ctx);
  ASSERT_TRUE(gst) << gst.status().to_string();
  const auto& c = gst->position_covariance_enu_m2;
  EXPECT_NEAR(c[0], 2.5, 1e-9);
  EXPECT_NEAR(c[4], 2.5, 1e-9);
  EXPECT_NEAR(c[1], 1.5, 1e-9);
  EXPECT_NEAR(c[8], 9.0, 1e-9);
  EXPECT_EQ(gst->sensor_stamp_ns, unix_ns_from_utc(2021, 3, 15, (12 * 3600 + 1) * kNsPerSecond));
}

TEST(Nmea, RejectsBadChecksumTruncatedAndMalformed) {
  NmeaContext ctx;
  EXPECT_EQ(parse_nmea("$GPHDT,90.0,T*00", ctx).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_nmea("$GPHDT,90.0,T", ctx).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(parse_nmea("$GPHDT,90.0,T", ctx, NmeaConfig{.require_checksum = false}));
  EXPECT_EQ(parse_nmea(nmea("GPGGA,1,2"), ctx).status().code(), StatusCode::kTruncated);
  EXPECT_EQ(parse_nmea(nmea("GPGGA,132819.60,41x4.4,N,09345.0,W,1,10,0.9,278.1,M,-31.4,M,,"), ctx).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_nmea(nmea("GPGSV,3,1,12,2,15,123,,5,45,347,45"), ctx).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(parse_nmea(nmea("PUBX,00,1"), ctx).status().code(), StatusCode::kNotFound);
}

// --- gpsd regression logs: compare what we decode with gpsd's expected TPV output ---

std::optional<double> json_number(const std::string& line, const std::string& key) {
  const std::regex re("\"" + key + "\":(-?[0-9.]+)");
  std::smatch m;
  if (!std::regex_search(line, m, re)) return std::nullopt;
  return std::stod(m[1]);
}

std::optional<TimestampNs> json_time(const std::string& line) {
  const std::regex re("\"time\":\"([0-9]{4})-([0-9]{2})-([0-9]{2})T([0-9]{2}):([0-9]{2}):([0-9.]+)Z\"");
  std::smatch m;
  if (!std::regex_search(line, m, re)) return std::nullopt;
  const auto tod = (std::stoll(m[4]) * 3600 + std::stoll(m[5]) * 60) * kNsPerSecond + from_seconds(std::stod(m[6]));
  return unix_ns_from_utc(std::stoi(m[1]), static_cast<unsigned>(std::stoi(m[2])), static_cast<unsigned>(std::stoi(m[3])), tod);
}

struct ChkComparison {
  int sentences = 0, compared_position = 0, compared_altitude = 0, compared_time = 0, compared_mode = 0;
  int position_mismatch = 0, altitude_mismatch = 0, time_mismatch = 0, mode_mismatch = 0;
  std::string first_mismatch;
};

// Each echoed sentence in a .chk is followed by the JSON reports gpsd produced
// for it; the first TPV after a GGA / RMC is compared with our decoding of it.
ChkComparison compare_with_chk(const std::filesystem::path& chk) {
  ChkComparison out;
  std::ifstream in(chk);
  std::string line;
  NmeaContext ctx;
  std::optional<GnssSample> current;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind('$', 0) == 0) {
      ++out.sentences;
      auto r = parse_nmea(line, ctx);
      current.reset();
      if (r && (r->message == "GGA" || r->message == "RMC")) current = *r;
      continue;
    }
    if (!current || line.find("\"class\":\"TPV\"") == std::string::npos) continue;
    const GnssSample s = *current;
    current.reset();
    auto mismatch = [&](int& counter, const std::string& what) {
      ++counter;
      if (out.first_mismatch.empty()) out.first_mismatch = what + " after " + s.message + ": " + line;
    };
    const double mode = json_number(line, "mode").value_or(0);
    ++out.compared_mode;
    if ((mode >= 2) != (s.fix_quality != FixQuality::kNone)) mismatch(out.mode_mismatch, "mode");
    const auto lat = json_number(line, "lat"), lon = json_number(line, "lon");
    if (lat && lon && s.has(content::kPosition)) {
      ++out.compared_position;
      if (std::abs(*lat - s.latitude_deg) > 1e-8 || std::abs(*lon - s.longitude_deg) > 1e-8) mismatch(out.position_mismatch, "lat/lon");
    }
    const auto alt = json_number(line, "altMSL");
    if (alt && s.message == "GGA" && std::isfinite(s.altitude_msl_m)) {
      ++out.compared_altitude;
      if (std::abs(*alt - s.altitude_msl_m) > 1e-3) mismatch(out.altitude_mismatch, "altMSL");
    }
    const auto t = json_time(line);
    if (t && s.has_sensor_time) {
      ++out.compared_time;
      if (std::llabs(*t - s.sensor_stamp_ns) > kNsPerMs) mismatch(out.time_mismatch, "time");
    }
  }
  return out;
}

class GpsdCheck : public ::testing::TestWithParam<const char*> {};

TEST_P(GpsdCheck, DecodedFixesMatchGpsdExpectedOutput) {
  const std::filesystem::path chk = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "gnss/nmea" / GetParam();
  if (!std::filesystem::exists(chk)) GTEST_SKIP() << "shared data missing: " << chk;
  const ChkComparison c = compare_with_chk(chk);
  std::cout << "[ gpsd .chk ] " << GetParam() << ": sentences " << c.sentences << ", compared lat/lon " << c.compared_position
            << " (mismatch " << c.position_mismatch << "), altMSL " << c.compared_altitude << " (" << c.altitude_mismatch
            << "), time " << c.compared_time << " (" << c.time_mismatch << "), mode " << c.compared_mode << " ("
            << c.mode_mismatch << ")\n";
  EXPECT_GE(c.compared_mode, 9);  // every log has at least 9 GGA/RMC with a TPV after them
  EXPECT_EQ(c.position_mismatch, 0) << c.first_mismatch;
  EXPECT_EQ(c.altitude_mismatch, 0) << c.first_mismatch;
  EXPECT_EQ(c.time_mismatch, 0) << c.first_mismatch;
  EXPECT_EQ(c.mode_mismatch, 0) << c.first_mismatch;
}

INSTANTIATE_TEST_SUITE_P(RealReceivers, GpsdCheck,
                         ::testing::Values("nmea-rtk.log.chk", "ublox-f9p-hpnmea.log.chk", "haicom-305N.log.chk"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string n = param_info.param;
                           for (char& ch : n) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace cooptraj::gnss
