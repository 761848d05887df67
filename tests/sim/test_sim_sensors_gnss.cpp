// The simulator's GNSS/INS encoders, round-tripped through edge_agent's own
// parsers (cooptraj/gnss): NovAtel INSPVAX / BESTPOS / CORRIMUDATA in ASCII and
// binary (CRC32 checked by the parser and the framer), NMEA GGA / RMC / HDT,
// the OXTS-style INS CSV with the reader's default column map, and a mixed
// serial-style stream through the StreamDecoder.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/nmea.hpp"
#include "cooptraj/gnss/novatel.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/sim/gnss_encoders.hpp"

namespace cooptraj::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// 2023-11-14T22:13:20Z.
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;

/// A random but plausible INS solution (seeded).
InsSample random_sample(std::mt19937_64& rng, TimestampNs time_ns) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  InsSample s;
  s.time_ns = time_ns;
  s.latitude_deg = 89.0 * u(rng);
  s.longitude_deg = 179.9 * u(rng);
  s.height_m = 200.0 + 150.0 * u(rng);
  s.geoid_separation_m = -33.0 + 5.0 * u(rng);
  s.roll_deg = 5.0 * u(rng);
  s.pitch_deg = 5.0 * u(rng);
  s.heading_deg = 180.0 + 179.99 * u(rng);
  s.velocity_east_mps = 30.0 * u(rng);
  s.velocity_north_mps = 30.0 * u(rng);
  s.velocity_up_mps = 0.5 * u(rng);
  for (int i = 0; i < 3; ++i) {
    s.acceleration_mps2[i] = 3.0 * u(rng);
    s.angular_rate_dps[i] = 20.0 * u(rng);
  }
  s.std_east_m = 0.02 + 0.01 * u(rng);
  s.std_north_m = 0.03 + 0.01 * u(rng);
  s.std_up_m = 0.05 + 0.01 * u(rng);
  s.std_velocity_east_mps = 0.011;
  s.std_velocity_north_mps = 0.012;
  s.std_velocity_up_mps = 0.013;
  s.std_roll_deg = 0.021;
  s.std_pitch_deg = 0.022;
  s.std_heading_deg = 0.1;
  return s;
}

/// Smallest difference of two angles [rad].
double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * 3.14159265358979323846)); }

std::span<const std::uint8_t> bytes_of(const std::vector<std::uint8_t>& v) { return {v.data(), v.size()}; }

/// Checks the INSPVAX fields of a decoded sample against the input.
void expect_inspvax(const gnss::GnssSample& g, const InsSample& s, double pos_tol_deg, double h_tol) {
  EXPECT_EQ(g.message, "INSPVAX");
  EXPECT_NEAR(g.latitude_deg, s.latitude_deg, pos_tol_deg);
  EXPECT_NEAR(g.longitude_deg, s.longitude_deg, pos_tol_deg);
  EXPECT_NEAR(g.height_m, s.height_m, h_tol);
  EXPECT_NEAR(g.velocity_east_mps, s.velocity_east_mps, 6e-5);
  EXPECT_NEAR(g.velocity_north_mps, s.velocity_north_mps, 6e-5);
  EXPECT_NEAR(g.velocity_up_mps, s.velocity_up_mps, 6e-5);
  EXPECT_NEAR(g.roll_rad, s.roll_deg * kDeg, 1e-9);
  EXPECT_NEAR(g.pitch_rad, -s.pitch_deg * kDeg, 1e-9);  // ours: nose down positive
  EXPECT_LT(angle_diff(g.yaw_rad, gnss::enu_yaw_from_azimuth_deg(s.heading_deg)), 1e-9);
  EXPECT_NEAR(std::sqrt(g.position_covariance_enu_m2[0]), s.std_east_m, 6e-5);
  EXPECT_NEAR(std::sqrt(g.position_covariance_enu_m2[4]), s.std_north_m, 6e-5);
  EXPECT_NEAR(std::sqrt(g.position_covariance_enu_m2[8]), s.std_up_m, 6e-5);
  EXPECT_NEAR(std::sqrt(g.velocity_covariance_enu[0]), s.std_velocity_east_mps, 6e-5);
  EXPECT_NEAR(std::sqrt(g.attitude_covariance_rad2[8]), s.std_heading_deg * kDeg, 1e-6);
  ASSERT_TRUE(g.has_sensor_time);
  EXPECT_LE(std::llabs(g.sensor_stamp_ns - s.time_ns), kNsPerMs / 2);  // 1 ms header resolution
}

TEST(SimNovatelEncoder, InspvaxAsciiAndBinaryRoundTripThroughTheParser) {
  std::mt19937_64 rng(42);
  for (int i = 0; i < 200; ++i) {
    const InsSample s = random_sample(rng, kT0 + TimestampNs{i} * 10'000'123);
    const auto ascii = encode_inspvax_ascii(s);
    ASSERT_TRUE(ascii) << ascii.status().to_string();
    ASSERT_EQ(ascii->substr(0, 10), "#INSPVAXA,");
    ASSERT_EQ(ascii->substr(ascii->size() - 2), "\r\n");
    const auto a = gnss::parse_novatel_ascii(*ascii);
    ASSERT_TRUE(a) << a.status().to_string() << "\n" << *ascii;
    EXPECT_EQ(a->protocol, gnss::Protocol::kNovatelAscii);
    expect_inspvax(*a, s, 1e-11, 1e-4);

    const auto binary = encode_inspvax_binary(s);
    ASSERT_TRUE(binary);
    ASSERT_EQ(binary->size(), 28U + 126U + 4U);
    const auto header = gnss::parse_novatel_binary_header(bytes_of(*binary));
    ASSERT_TRUE(header) << header.status().to_string();
    EXPECT_EQ(header->message_id, 1465);
    EXPECT_EQ(header->time_status, 180);
    const auto b = gnss::parse_novatel_binary(bytes_of(*binary));
    ASSERT_TRUE(b) << b.status().to_string();
    expect_inspvax(*b, s, 1e-12, 1e-9);
    EXPECT_EQ(b->fix_quality, FixQuality::kRtkFixed);
  }
}

TEST(SimNovatelEncoder, HeaderCarriesGpsWeekAndMilliseconds) {
  // 1700000000 s UTC = GPS 1384035218 s (18 leap seconds) = week 2288, 252818 s.
  const GpsWeekMs t = gps_week_ms(kT0 + 123'456'789);
  EXPECT_EQ(t.week, 2288);
  EXPECT_EQ(t.ms, 252'818'123U);
  InsSample s;
  s.time_ns = kT0;
  const auto ascii = encode_inspvax_ascii(s);
  ASSERT_TRUE(ascii);
  EXPECT_NE(ascii->find(",FINESTEERING,2288,252818.000,"), std::string::npos) << *ascii;
  // An explicit GPS-UTC offset moves the header by the difference.
  NovatelEncoderConfig c;
  c.gps_minus_utc_s = 17;
  EXPECT_EQ(gps_week_ms(kT0, 17).ms, 252'817'000U);
  gnss::NovatelConfig parse;
  parse.gps_minus_utc_s = 17;
  const auto b = encode_inspvax_binary(s, c);
  ASSERT_TRUE(b);
  const auto g = gnss::parse_novatel_binary(bytes_of(*b), parse);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->sensor_stamp_ns, kT0);
}

TEST(SimNovatelEncoder, SolutionStatusMapsToTheParsersFixQuality) {
  const std::pair<FixQuality, FixQuality> cases[] = {
      {FixQuality::kRtkFixed, FixQuality::kRtkFixed}, {FixQuality::kRtkFloat, FixQuality::kRtkFloat},
      {FixQuality::kDgps, FixQuality::kDgps},         {FixQuality::kSingle, FixQuality::kSingle},
      {FixQuality::kDeadReckoning, FixQuality::kDeadReckoning}, {FixQuality::kNone, FixQuality::kNone}};
  for (const auto& [in, expected] : cases) {
    InsSample s;
    s.time_ns = kT0;
    s.fix_quality = in;
    const auto ins = gnss::parse_novatel_binary(bytes_of(*encode_inspvax_binary(s)));
    ASSERT_TRUE(ins);
    EXPECT_EQ(ins->fix_quality, expected) << static_cast<int>(in);
    const auto pos = gnss::parse_novatel_ascii(*encode_bestpos_ascii(s));
    ASSERT_TRUE(pos) << pos.status().to_string();
    EXPECT_EQ(pos->fix_quality, expected) << static_cast<int>(in);
  }
  InsSample aligning;
  aligning.time_ns = kT0;
  aligning.ins_aligned = false;
  EXPECT_EQ(gnss::parse_novatel_ascii(*encode_inspvax_ascii(aligning))->fix_quality, FixQuality::kNone);
}

TEST(SimNovatelEncoder, BestposRoundTripsInBothEncodings) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 100; ++i) {
    InsSample s = random_sample(rng, kT0 + TimestampNs{i} * 50'000'000);
    s.satellites_used = 5 + i % 20;
    s.fix_quality = i % 2 == 0 ? FixQuality::kRtkFloat : FixQuality::kSingle;
    const auto ascii = encode_bestpos_ascii(s);
    ASSERT_TRUE(ascii);
    const auto binary = encode_bestpos_binary(s);
    ASSERT_TRUE(binary);
    ASSERT_EQ(binary->size(), 28U + 72U + 4U);
    for (const auto& g : {gnss::parse_novatel_ascii(*ascii), gnss::parse_novatel_binary(bytes_of(*binary))}) {
      ASSERT_TRUE(g) << g.status().to_string() << "\n" << *ascii;
      EXPECT_EQ(g->message, "BESTPOS");
      EXPECT_NEAR(g->latitude_deg, s.latitude_deg, 1e-11);
      EXPECT_NEAR(g->longitude_deg, s.longitude_deg, 1e-11);
      EXPECT_NEAR(g->height_m, s.height_m, 1e-4);
      EXPECT_NEAR(g->geoid_separation_m, s.geoid_separation_m, 1e-4);
      EXPECT_NEAR(std::sqrt(g->position_covariance_enu_m2[4]), s.std_north_m, 6e-5);
      EXPECT_EQ(g->satellites_used, s.satellites_used);
      EXPECT_EQ(g->fix_quality, s.fix_quality);
      EXPECT_LE(std::llabs(g->sensor_stamp_ns - s.time_ns), kNsPerMs / 2);
    }
  }
}

TEST(SimNovatelEncoder, CorrimudataCarriesBodyRatesAndAccelerations) {
  std::mt19937_64 rng(9);
  NovatelEncoderConfig c;
  c.imu_rate_hz = 200.0;
  gnss::NovatelConfig parse;
  parse.imu_rate_hz = 200.0;
  for (int i = 0; i < 50; ++i) {
    const InsSample s = random_sample(rng, kT0 + TimestampNs{i} * 5'000'000 + 1234);
    const auto ascii = encode_corrimudata_ascii(s, c);
    const auto binary = encode_corrimudata_binary(s, c);
    ASSERT_TRUE(ascii && binary);
    const auto a = gnss::parse_novatel_ascii(*ascii, parse);
    const auto b = gnss::parse_novatel_binary(bytes_of(*binary), parse);
    ASSERT_TRUE(a) << a.status().to_string() << "\n" << *ascii;
    ASSERT_TRUE(b) << b.status().to_string();
    for (const gnss::GnssSample* g : {&*a, &*b}) {
      EXPECT_EQ(g->message, "CORRIMUDATA");
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(g->angular_rate_rps[k], s.angular_rate_dps[k] * kDeg, 1e-9) << k;
        EXPECT_NEAR(g->acceleration_mps2[k], s.acceleration_mps2[k], 1e-9) << k;
      }
      // The body time is not quantised to the header's milliseconds.
      EXPECT_LE(std::llabs(g->sensor_stamp_ns - s.time_ns), 1);
    }
  }
}

TEST(SimNovatelEncoder, TheParserRejectsACorruptedLog) {
  InsSample s;
  s.time_ns = kT0;
  std::vector<std::uint8_t> binary = *encode_inspvax_binary(s);
  binary[40] ^= 0x01;
  EXPECT_EQ(gnss::parse_novatel_binary(bytes_of(binary)).status().code(), StatusCode::kInvalidArgument);
  std::string ascii = *encode_inspvax_ascii(s);
  ascii[ascii.find(";") + 3] = 'X';
  EXPECT_EQ(gnss::parse_novatel_ascii(ascii).status().code(), StatusCode::kInvalidArgument);
}

TEST(SimNmeaEncoder, GgaRmcHdtRoundTripWithChecksums) {
  std::mt19937_64 rng(3);
  gnss::NmeaContext context;
  for (int i = 0; i < 200; ++i) {
    InsSample s = random_sample(rng, kT0 + TimestampNs{i} * 100'000'000 + 3'000'000);
    s.fix_quality = i % 3 == 0 ? FixQuality::kRtkFixed : FixQuality::kRtkFloat;
    const auto rmc = encode_rmc(s);
    const auto gga = encode_gga(s);
    const auto hdt = encode_hdt(s);
    ASSERT_TRUE(rmc && gga && hdt);
    EXPECT_EQ(gga->substr(0, 7), "$GPGGA,");
    const auto r = gnss::parse_nmea(*rmc, context);
    ASSERT_TRUE(r) << r.status().to_string() << "\n" << *rmc;
    const auto g = gnss::parse_nmea(*gga, context);
    ASSERT_TRUE(g) << g.status().to_string() << "\n" << *gga;
    const auto h = gnss::parse_nmea(*hdt, context);
    ASSERT_TRUE(h) << h.status().to_string();
    // Minutes with 7 decimals: 1e-7 / 60 deg.
    for (const gnss::GnssSample* p : {&*r, &*g}) {
      EXPECT_NEAR(p->latitude_deg, s.latitude_deg, 1e-9);
      EXPECT_NEAR(p->longitude_deg, s.longitude_deg, 1e-9);
      ASSERT_TRUE(p->has_sensor_time);
      EXPECT_LE(std::llabs(p->sensor_stamp_ns - s.time_ns), 5 * kNsPerMs);  // hundredths of a second
      EXPECT_EQ(p->fix_quality, s.fix_quality);
    }
    EXPECT_NEAR(g->height_m, s.height_m, 1e-4);
    EXPECT_EQ(g->satellites_used, s.satellites_used);
    // Knots with 3 decimals, track with 3 decimals: a few mm/s at 40 m/s.
    EXPECT_NEAR(r->velocity_east_mps, s.velocity_east_mps, 5e-3);
    EXPECT_NEAR(r->velocity_north_mps, s.velocity_north_mps, 5e-3);
    EXPECT_LT(angle_diff(h->yaw_rad, gnss::enu_yaw_from_azimuth_deg(s.heading_deg)), 1e-5);
  }
}

TEST(SimNmeaEncoder, RoundsTheTimeAcrossMidnightIntoTheNextDay) {
  InsSample s;
  s.latitude_deg = -33.5;
  s.longitude_deg = -70.25;
  // 2023-11-14T23:59:59.996Z rounds to 2023-11-15T00:00:00.00Z.
  s.time_ns = gnss::unix_ns_from_utc(2023, 11, 14, 86'399'996'000'000);
  const std::string rmc = *encode_rmc(s);
  EXPECT_NE(rmc.find(",000000.00,A,"), std::string::npos) << rmc;
  EXPECT_NE(rmc.find(",151123,"), std::string::npos) << rmc;
  EXPECT_NE(rmc.find(",S,"), std::string::npos);
  EXPECT_NE(rmc.find(",W,"), std::string::npos);
  gnss::NmeaContext context;
  const auto r = gnss::parse_nmea(rmc, context);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensor_stamp_ns, gnss::unix_ns_from_utc(2023, 11, 15, 0));
  EXPECT_NEAR(r->latitude_deg, -33.5, 1e-12);
  EXPECT_NEAR(r->longitude_deg, -70.25, 1e-12);
}

TEST(SimInsCsvEncoder, TheDefaultColumnMapReadsTheExport) {
  std::mt19937_64 rng(17);
  std::vector<InsSample> samples;
  std::string csv = ins_csv_header();
  for (int i = 0; i < 300; ++i) {
    samples.push_back(random_sample(rng, kT0 + TimestampNs{i} * 10'000'000 + 777));
    const auto row = encode_ins_csv_row(samples.back());
    ASSERT_TRUE(row) << row.status().to_string();
    csv += *row;
  }
  std::istringstream in(csv);
  gnss::InsCsvReader reader(in, gnss::InsCsvConfig{}, "sim.csv");
  std::size_t n = 0;
  while (auto next = reader.next()) {
    ASSERT_TRUE(*next) << next->status().to_string();
    const gnss::GnssSample& g = next->value();
    const InsSample& s = samples[n++];
    EXPECT_NEAR(g.latitude_deg, s.latitude_deg, 1e-9);
    EXPECT_NEAR(g.longitude_deg, s.longitude_deg, 1e-9);
    EXPECT_NEAR(g.height_m, s.height_m, 6e-5);
    EXPECT_NEAR(g.roll_rad, s.roll_deg * kDeg, 1e-8);
    EXPECT_NEAR(g.pitch_rad, -s.pitch_deg * kDeg, 1e-8);
    EXPECT_LT(angle_diff(g.yaw_rad, gnss::enu_yaw_from_azimuth_deg(s.heading_deg)), 1e-8);
    EXPECT_NEAR(g.velocity_east_mps, s.velocity_east_mps, 6e-5);
    EXPECT_NEAR(g.velocity_up_mps, s.velocity_up_mps, 6e-5);
    EXPECT_NEAR(std::sqrt(g.position_covariance_enu_m2[8]), s.std_up_m, 6e-5);
    EXPECT_TRUE(g.has(gnss::content::kAttitude | gnss::content::kVelocity | gnss::content::kPositionCovariance));
    EXPECT_LE(std::llabs(g.sensor_stamp_ns - s.time_ns), 500);  // 6 decimals: 0.5 µs
  }
  EXPECT_EQ(n, samples.size());
  EXPECT_EQ(reader.stats().malformed, 0U);

  // With the FixQuality column mapped the status round-trips too.
  InsSample floaty = samples[0];
  floaty.fix_quality = FixQuality::kRtkFloat;
  std::istringstream in2(ins_csv_header() + *encode_ins_csv_row(floaty));
  gnss::InsCsvConfig mapped;
  mapped.fix_quality = "FixQuality";
  gnss::InsCsvReader reader2(in2, mapped, "sim.csv");
  const auto row = reader2.next();
  ASSERT_TRUE(row && *row);
  EXPECT_EQ(row->value().fix_quality, FixQuality::kRtkFloat);
}

TEST(SimGnssStream, TheStreamDecoderFindsEveryMessageOfAMixedLog) {
  std::mt19937_64 rng(23);
  std::vector<std::uint8_t> stream;
  auto append = [&](const auto& bytes) { stream.insert(stream.end(), bytes.begin(), bytes.end()); };
  const std::string response = "<OK\r\n[COM1]";
  append(response);
  int expected = 0;
  for (int i = 0; i < 100; ++i) {
    const InsSample s = random_sample(rng, kT0 + TimestampNs{i} * 10'000'000);
    append(*encode_inspvax_binary(s));
    append(*encode_corrimudata_binary(s));
    if (i % 10 == 0) {
      append(*encode_bestpos_ascii(s));
      append(*encode_inspvax_ascii(s));
      append(*encode_gga(s));
      expected += 3;
    }
    expected += 2;
  }
  gnss::StreamDecoder decoder;
  std::vector<gnss::GnssSample> samples;
  // Serial-style reads of random size.
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + rng() % 700);
    decoder.push({stream.data() + at, n}, false, 0, samples);
    at += n;
  }
  decoder.finish(&samples);
  const gnss::DecodeStats st = decoder.stats();
  EXPECT_EQ(static_cast<int>(samples.size()), expected);
  EXPECT_EQ(st.bad_checksum, 0U);
  EXPECT_EQ(st.malformed, 0U);
  EXPECT_EQ(st.truncated, 0U);
  EXPECT_EQ(st.clock_jumps, 0U);
  EXPECT_EQ(st.by_message.at("INSPVAX"), 110U);
  EXPECT_EQ(st.by_message.at("CORRIMUDATA"), 100U);
  EXPECT_EQ(st.by_message.at("BESTPOS"), 10U);
  EXPECT_EQ(st.by_message.at("GGA"), 10U);
}

TEST(SimGnssEncoders, InvalidSamplesReturnAStatusAndWriteNothing) {
  InsSample s;
  s.time_ns = kT0;
  InsSample nan = s;
  nan.latitude_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode_inspvax_ascii(nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_bestpos_binary(nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_gga(nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_ins_csv_row(nan).status().code(), StatusCode::kInvalidArgument);
  InsSample far = s;
  far.latitude_deg = 91.0;
  EXPECT_EQ(encode_inspvax_binary(far).status().code(), StatusCode::kOutOfRange);
  InsSample early = s;
  early.time_ns = 0;  // 1970: before the GPS epoch
  EXPECT_EQ(encode_inspvax_binary(early).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(encode_ins_csv_row(early).status().code(), StatusCode::kOutOfRange);
  InsSample bad_imu = s;
  bad_imu.angular_rate_dps[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(encode_corrimudata_binary(bad_imu).status().code(), StatusCode::kInvalidArgument);
  NovatelEncoderConfig zero_rate;
  zero_rate.imu_rate_hz = 0.0;
  EXPECT_FALSE(encode_corrimudata_ascii(s, zero_rate));
  NmeaEncoderConfig talker;
  talker.talker = "GPS";
  EXPECT_FALSE(encode_hdt(s, talker));
}

TEST(SimGnssEncoders, OutputIsDeterministic) {
  std::mt19937_64 a(99), b(99);
  for (int i = 0; i < 20; ++i) {
    const InsSample x = random_sample(a, kT0 + i), y = random_sample(b, kT0 + i);
    EXPECT_EQ(*encode_inspvax_binary(x), *encode_inspvax_binary(y));
    EXPECT_EQ(*encode_inspvax_ascii(x), *encode_inspvax_ascii(y));
    EXPECT_EQ(*encode_rmc(x), *encode_rmc(y));
    EXPECT_EQ(*encode_ins_csv_row(x), *encode_ins_csv_row(y));
  }
}

}  // namespace
}  // namespace cooptraj::sim
