#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/ins_csv.hpp"

namespace cooptraj::gnss {
namespace {

TEST(InsCsv, DefaultMapReadsAnOxtsStyleExportWithUnitsInHeaders) {
  std::istringstream in(
      "Time (GPS s), Lat (deg), Long (deg), Alt (m), Roll (deg), Pitch (deg), Heading (deg), VelEast (m/s), "
      "VelNorth (m/s), VelUp (m/s)\n"
      "1300000000.5,34.068,-118.445,100.0,1.0,2.0,0.0,3.0,4.0,0.1\n");
  InsCsvReader reader(in, InsCsvConfig{});
  const auto r = reader.next();
  ASSERT_TRUE(r && *r) << (r ? r->status().to_string() : "end");
  const GnssSample& s = r->value();
  EXPECT_EQ(s.sensor_stamp_ns, unix_ns_from_gps_ns(1300000000LL * kNsPerSecond + 500 * kNsPerMs));
  EXPECT_DOUBLE_EQ(s.latitude_deg, 34.068);
  EXPECT_DOUBLE_EQ(s.height_m, 100.0);
  EXPECT_NEAR(s.yaw_rad, M_PI / 2, 1e-12);  // heading north
  EXPECT_NEAR(s.pitch_rad, -deg_to_rad(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.velocity_east_mps, 3.0);
  EXPECT_EQ(s.fix_quality, FixQuality::kRtkFixed);
  EXPECT_FALSE(reader.next().has_value());
  EXPECT_EQ(reader.stats().decoded, 1U);
}

TEST(InsCsv, CustomColumnMapRadiansEnuYawVelocityDownAndFixColumn) {
  InsCsvConfig c;
  c.delimiter = ';';
  c.time = "t_unix";
  c.time_format = InsCsvConfig::TimeFormat::kUnixSeconds;
  c.latitude = "lat";
  c.longitude = "lon";
  c.altitude = "h";
  c.heading = "yaw";
  c.roll = "";
  c.pitch = "";
  c.heading_convention = InsCsvConfig::HeadingConvention::kEnuYaw;
  c.angle_unit = InsCsvConfig::AngleUnit::kRadians;
  c.velocity_east = "ve";
  c.velocity_north = "vn";
  c.velocity_up = "";
  c.velocity_down = "vd";
  c.fix_quality = "q";
  std::istringstream in("t_unix;lat;lon;h;yaw;ve;vn;vd;q\n1700000000.25;48.1;11.5;520;0.5;1;2;0.3;3\n");
  InsCsvReader reader(in, c);
  const auto r = reader.next();
  ASSERT_TRUE(r && *r) << (r ? r->status().to_string() : "end");
  EXPECT_EQ(r->value().sensor_stamp_ns, 1700000000LL * kNsPerSecond + 250 * kNsPerMs);
  EXPECT_DOUBLE_EQ(r->value().yaw_rad, 0.5);
  EXPECT_TRUE(r->value().has(content::kHeading));
  EXPECT_FALSE(r->value().has(content::kAttitude));
  EXPECT_DOUBLE_EQ(r->value().velocity_up_mps, -0.3);
  EXPECT_EQ(r->value().fix_quality, FixQuality::kRtkFloat);
}

TEST(InsCsv, GpsWeekSecondsNeedsTheWeekColumn) {
  InsCsvConfig c;
  c.time = "GPSSeconds";
  c.time_format = InsCsvConfig::TimeFormat::kGpsWeekSeconds;
  std::istringstream missing("GPSSeconds,Lat,Long,Alt\n1,2,3,4\n");
  EXPECT_THROW(InsCsvReader(missing, c), ConfigError);
  c.week = "GPSWeek";
  std::istringstream in("GPSWeek,GPSSeconds,Lat,Long,Alt\n1957,339804.75,29.4,-98.6,200\n");
  InsCsvReader reader(in, c);
  const auto r = reader.next();
  ASSERT_TRUE(r && *r);
  EXPECT_EQ(r->value().sensor_stamp_ns, unix_ns_from_gps(1957, 339804.75));
}

TEST(InsCsv, MissingRequiredColumnNamesIt) {
  std::istringstream in("Time,Lat,Alt\n");
  try {
    InsCsvReader reader(in, InsCsvConfig{}, "drive.csv");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'Long'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("drive.csv"), std::string::npos);
  }
  std::istringstream empty("");
  EXPECT_THROW(InsCsvReader(empty, InsCsvConfig{}), IoError);
}

TEST(InsCsv, BadRowsAreCountedWithLineNumbersAndSkipped) {
  std::istringstream in("Time,Lat,Long,Alt\n1,2,3,4\nx,2,3,4\n1,2\n\n2,95,3,4\n3,2,3,4\n");
  InsCsvReader reader(in, InsCsvConfig{});
  int ok = 0, bad = 0;
  std::string first_error;
  while (auto r = reader.next()) {
    if (*r) {
      ++ok;
    } else {
      ++bad;
      if (first_error.empty()) first_error = r->status().message();
    }
  }
  EXPECT_EQ(ok, 2);
  EXPECT_EQ(bad, 3);
  EXPECT_EQ(reader.stats().malformed, 3U);
  EXPECT_NE(first_error.find(":3:"), std::string::npos) << first_error;
}

TEST(InsCsv, ConfiguredHeaderReadsATableWithoutOneAndAHeaderLineReplacesIt) {
  InsCsvConfig c;
  c.header = {"Time", "Lat", "Long", "Alt"};
  std::istringstream in("100,1,2,3\nTime,Alt,Long,Lat\n101,30,20,10\n");
  InsCsvReader reader(in, c, "ins.csv");
  auto r = reader.next();
  ASSERT_TRUE(r && *r) << (r ? r->status().to_string() : "end");
  EXPECT_DOUBLE_EQ(r->value().latitude_deg, 1.0);
  r = reader.next();  // behind the header line of other columns
  ASSERT_TRUE(r && *r) << (r ? r->status().to_string() : "end");
  EXPECT_DOUBLE_EQ(r->value().latitude_deg, 10.0);
  EXPECT_DOUBLE_EQ(r->value().height_m, 30.0);
  EXPECT_FALSE(reader.next().has_value());
  EXPECT_EQ(reader.stats().rows, 2U);

  c.header = {"Time", "Lat"};
  std::istringstream again("100,1\n");
  EXPECT_THROW(InsCsvReader(again, c, "ins.csv"), ConfigError);
}

std::vector<std::uint8_t> bytes(std::string_view s) { return {s.begin(), s.end()}; }

TEST(InsCsvLineDecoder, RowsSplitAcrossChunksAndCrLfDecodeAsFromAFile) {
  const std::string text =
      "Time,Lat,Long,Alt,Heading\r\n1300000000.5,34.068,-118.445,100.0,90\r\n1300000000.6,34.069,-118.446,101.0,90\r\n";
  InsCsvLineDecoder d(InsCsvConfig{});
  std::vector<Result<GnssSample>> out;
  for (char ch : text) d.push(bytes(std::string_view(&ch, 1)), out);  // one byte at a time
  ASSERT_EQ(out.size(), 2U);
  ASSERT_TRUE(out[0]) << out[0].status().to_string();
  EXPECT_EQ(out[0].value().sensor_stamp_ns, unix_ns_from_gps_ns(1300000000LL * kNsPerSecond + 500 * kNsPerMs));
  EXPECT_DOUBLE_EQ(out[1].value().height_m, 101.0);
  EXPECT_NEAR(out[0].value().yaw_rad, 0.0, 1e-12);  // azimuth 90 = east
  EXPECT_EQ(d.stats().headers, 1U);
  EXPECT_EQ(d.stats().decoded, 2U);
}

TEST(InsCsvLineDecoder, RowsBeforeAnyHeaderAreCountedUntilOneArrives) {
  InsCsvLineDecoder d(InsCsvConfig{});
  std::vector<Result<GnssSample>> out;
  d.push(bytes("1,2,3,4\n"), out);  // joined after the header went by
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].status().code(), StatusCode::kUnavailable);
  EXPECT_NE(out[0].status().message().find("ins_header"), std::string::npos) << out[0].status().message();
  d.push(bytes("Time,Lat,Long,Alt\n5,6,7,8\n"), out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_TRUE(out[1]);
  EXPECT_EQ(d.stats().before_header, 1U);

  InsCsvConfig configured;
  configured.header = {"Time", "Lat", "Long", "Alt"};
  InsCsvLineDecoder joined_late(configured);
  out.clear();
  joined_late.push(bytes("1,2,3,4\n"), out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_TRUE(out[0]) << out[0].status().to_string();
}

TEST(InsCsvLineDecoder, BadRowsHeadersAndLongLinesAreCountedNotFatal) {
  InsCsvLineDecoder d(InsCsvConfig{}, 64);
  std::vector<Result<GnssSample>> out;
  d.push(bytes("Time,Lat,Long,Alt\n1,2,3,4\nx,2,3,4\nTime,Alt\n" + std::string(200, '7') + "\n2,95,3,4\n3,2,3,4"), out);
  d.finish(out);  // the last line has no line end
  int ok = 0;
  for (const auto& r : out) ok += r.is_ok() ? 1 : 0;
  EXPECT_EQ(ok, 2);  // 1,2,3,4 and the last row, which has no line end
  EXPECT_EQ(d.stats().oversize, 1U);
  EXPECT_EQ(d.stats().malformed, 3U);  // x..., the header without Lat/Long, latitude 95
  EXPECT_EQ(d.stats().headers, 1U);

  std::mt19937 rng(5);
  std::vector<std::uint8_t> noise(20000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  d.push(noise, out);  // never throws
  d.finish(out);
}

TEST(InsCsv, HeaderNormalisation) {
  EXPECT_EQ(normalize_csv_header("  \"Lat (deg)\" "), "lat");
  EXPECT_EQ(normalize_csv_header("Vel North [m/s]"), "vel north");
  EXPECT_EQ(normalize_csv_header("(x)"), "(x)");
}

}  // namespace
}  // namespace cooptraj::gnss
