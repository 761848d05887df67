#include <gtest/gtest.h>

#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {
namespace {

TEST(GpsTime, GpsEpochIsJanuarySixth1980) {
  EXPECT_EQ(unix_ns_from_utc(1980, 1, 6, 0), kGpsEpochUnixSeconds * kNsPerSecond);
  EXPECT_EQ(unix_ns_from_gps(0, 0.0), kGpsEpochUnixSeconds * kNsPerSecond);  // no leap seconds yet
}

TEST(GpsTime, RealNovatelLogMatchesItsOwnRmcUtcTime) {
  // gpgga-gprmc-bestpos.pcap: #BESTPOSA week 1957, 339804.750 s and $GPRMC 222306.75 on 12 Jul 2017.
  EXPECT_EQ(unix_ns_from_gps(1957, 339804.750), unix_ns_from_utc(2017, 7, 12, (22 * 3600 + 23 * 60 + 6) * kNsPerSecond + 750 * kNsPerMs));
}

TEST(GpsTime, LeapSecondTableGivesEighteenSince2017AndThirteenIn2005) {
  EXPECT_EQ(gps_minus_utc_at_utc(unix_ns_from_utc(2017, 1, 1, 0)), 18);
  EXPECT_EQ(gps_minus_utc_at_utc(unix_ns_from_utc(2016, 12, 31, 86399 * kNsPerSecond)), 17);
  EXPECT_EQ(gps_minus_utc_at_utc(unix_ns_from_utc(2005, 6, 1, 0)), 13);
  EXPECT_EQ(gps_minus_utc_at_utc(unix_ns_from_utc(1981, 6, 30, 0)), 0);
  EXPECT_EQ(gps_minus_utc_at_utc(unix_ns_from_utc(2026, 1, 1, 0)), 18);
  EXPECT_EQ(leap_second_table().size(), 18U);
}

TEST(GpsTime, ConversionIsExactAcrossTheEnd2016LeapSecond) {
  // 2017-01-01T00:00:00Z is GPS 2017-01-01T00:00:18; one second earlier in GPS is 23:59:60 (UTC
  // repeats in Unix time), two seconds earlier is 23:59:59 with the old offset of 17 s.
  const TimestampNs midnight = unix_ns_from_utc(2017, 1, 1, 0);
  const std::int64_t gps_midnight = gps_ns_from_unix_ns(midnight);
  EXPECT_EQ(unix_ns_from_gps_ns(gps_midnight), midnight);
  EXPECT_EQ(unix_ns_from_gps_ns(gps_midnight - 2 * kNsPerSecond), midnight - kNsPerSecond);
  EXPECT_EQ(gps_minus_utc_at_gps(gps_midnight), 18);
  EXPECT_EQ(gps_minus_utc_at_gps(gps_midnight - 2 * kNsPerSecond), 17);
}

TEST(GpsTime, OldCaptureUsesTheOffsetOfItsDate) {
  // Week 1356 (2006-01-01 .. 07) lies after the 2006 leap second: 14 s.
  const TimestampNs t = unix_ns_from_gps(1356, 86400.0);  // Monday 00:00:00 GPS
  EXPECT_EQ(t, unix_ns_from_utc(2006, 1, 2, 0) - 14 * kNsPerSecond);
  // A receiver-reported offset overrides the table.
  EXPECT_EQ(unix_ns_from_gps(1356, 86400.0, 13), t + kNsPerSecond);
}

TEST(GpsTime, RoundTripsUnixToGpsAtMillisecondResolution) {
  for (TimestampNs t : {unix_ns_from_utc(1999, 3, 4, 123'456'789), unix_ns_from_utc(2024, 2, 29, 86'399'999'000'000)}) {
    EXPECT_EQ(unix_ns_from_gps_ns(gps_ns_from_unix_ns(t)), t);
  }
}

TEST(GpsTime, ValidatesWeekAndSeconds) {
  EXPECT_TRUE(valid_gps_week_seconds(2080, 0.0));
  EXPECT_FALSE(valid_gps_week_seconds(-1, 0.0));
  EXPECT_FALSE(valid_gps_week_seconds(2080, 604800.0));
  EXPECT_FALSE(valid_gps_week_seconds(2080, std::numeric_limits<double>::quiet_NaN()));
}

TEST(Heading, AzimuthToEnuYawAndBack) {
  EXPECT_NEAR(enu_yaw_from_azimuth_deg(0.0), M_PI / 2, 1e-12);     // north
  EXPECT_NEAR(enu_yaw_from_azimuth_deg(90.0), 0.0, 1e-12);         // east
  EXPECT_NEAR(enu_yaw_from_azimuth_deg(180.0), -M_PI / 2, 1e-12);  // south
  EXPECT_NEAR(enu_yaw_from_azimuth_deg(270.0), M_PI, 1e-12);       // west, in (-pi, pi]
  EXPECT_NEAR(enu_yaw_from_azimuth_deg(-90.0), M_PI, 1e-12);
  EXPECT_NEAR(azimuth_deg_from_enu_yaw(enu_yaw_from_azimuth_deg(123.4)), 123.4, 1e-9);
}

}  // namespace
}  // namespace cooptraj::gnss
