#include <gtest/gtest.h>

#include <random>

#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "test_helpers.hpp"

namespace cooptraj::gnss {
namespace {

using test::bytes_of;
using test::nmea;

std::vector<std::uint8_t> inspva_at(double seconds) {
  return test::novatel_binary(507, 2080, static_cast<std::uint32_t>(seconds * 1000),
                              test::inspva_body(2080, seconds, 51.0, -114.0, 1000, 0, 0, 0, 0, 0, 0));
}

TEST(StreamDecoder, CountsClockJumpsBackAndForwardPerMessage) {
  StreamDecoder d;
  std::vector<GnssSample> out;
  std::vector<DecodeProblem> problems;
  for (double t : {100.0, 100.1, 99.0, 99.1, 500.0}) d.push(inspva_at(t), true, 7, out, &problems);
  EXPECT_EQ(out.size(), 5U);  // samples are still delivered
  EXPECT_EQ(d.stats().clock_jumps, 2U);
  ASSERT_EQ(problems.size(), 2U);
  EXPECT_EQ(problems[0].status.code(), StatusCode::kOutOfOrder);
  EXPECT_EQ(problems[0].receive_stamp_ns, 7);
}

TEST(StreamDecoder, CountsEveryKindOfBadInputAndNeverThrows) {
  StreamDecoder d;
  std::vector<GnssSample> out;
  std::vector<DecodeProblem> problems;
  std::vector<std::uint8_t> s = bytes_of("<OK\r\n[COM1]garbage");
  auto add = [&](const std::vector<std::uint8_t>& b) { s.insert(s.end(), b.begin(), b.end()); };
  add(bytes_of(nmea("GPGSV,3,1,12,2,15,123,,5,45,347,45") + "\r\n"));              // unsupported
  add(bytes_of(nmea("GPGGA,1,2") + "\r\n"));                                       // truncated fields
  add(bytes_of("$GPHDT,90.0,T*00\r\n"));                                           // bad checksum
  add(bytes_of(nmea("GPGGA,123519,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") + "\r\n"));  // malformed
  add(test::novatel_binary(1163, 2080, 1, std::vector<std::uint8_t>(20, 0)));      // unsupported PSRDOP2
  add(inspva_at(10.0));                                                            // good
  auto cut = inspva_at(11.0);
  cut.resize(50);
  add(cut);                                                                        // cut off at the end
  d.push(s, true, 1, out, &problems);
  d.finish(&out, &problems);
  const DecodeStats st = d.stats();
  EXPECT_EQ(out.size(), 1U);
  EXPECT_EQ(st.decoded, 1U);
  EXPECT_EQ(st.unsupported, 2U);
  EXPECT_EQ(st.unsupported_by_message.at("GPGSV"), 1U);
  EXPECT_EQ(st.unsupported_by_message.at("PSRDOP2"), 1U);
  EXPECT_EQ(st.bad_checksum, 1U);
  EXPECT_EQ(st.malformed, 1U);
  EXPECT_GE(st.truncated, 2U);  // the GGA with too few fields + the cut-off INSPVA
  EXPECT_GT(st.garbage_bytes, 15U);
  EXPECT_GE(problems.size(), 4U);
}

TEST(StreamDecoder, RandomBytesNeverCrashAndAreCountedAsGarbage) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  StreamDecoder d;
  std::vector<GnssSample> out;
  std::vector<std::uint8_t> chunk(1000);
  for (int i = 0; i < 200; ++i) {
    for (auto& b : chunk) b = static_cast<std::uint8_t>(byte(rng));
    d.push(chunk, false, 0, out);
  }
  d.finish();
  EXPECT_EQ(d.stats().bytes, 200000U);
  EXPECT_GT(d.stats().garbage_bytes, 199000U);
}

TEST(StreamDecoder, UsesTheReceiverUtcOffsetFromATimeLog) {
  StreamDecoderConfig c;
  StreamDecoder d(c);
  std::vector<GnssSample> out;
  // TIME says GPS - UTC = 17 (as before 2017); the next log converts with it, not the table's 18.
  d.push(bytes_of(test::novatel_ascii("TIMEA,COM1,0,50.0,FINESTEERING,2080,1.000,0,0,0;VALID,0,0,-17,2019,11,17,0,0,0,VALID") + "\r\n"),
         false, 0, out);
  d.push(inspva_at(10.0), false, 0, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[1].sensor_stamp_ns, unix_ns_from_gps(2080, 10.0, 17));
  EXPECT_EQ(out[1].sensor_stamp_ns - unix_ns_from_gps(2080, 10.0), kNsPerSecond);
}

TEST(StreamDecoder, FormatRestrictsTheProtocols) {
  StreamDecoderConfig c;
  c.format = StreamFormat::kNmea;
  StreamDecoder d(c);
  std::vector<GnssSample> out;
  auto s = inspva_at(1.0);
  const auto g = bytes_of(nmea("GPHDT,10.0,T"));
  s.insert(s.end(), g.begin(), g.end());
  d.push(s, false, 0, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].message, "HDT");
}

}  // namespace
}  // namespace cooptraj::gnss

namespace cooptraj::gnss {
namespace {

TEST(StreamDecoder, InsCsvRowsOverAStreamGetTheirArrivalTimesAndClockChecks) {
  StreamDecoderConfig c;
  c.format = StreamFormat::kInsCsv;
  c.ins_csv.header = {"Time", "Lat", "Long", "Alt"};  // joined after the header line went by
  StreamDecoder d(c);
  std::vector<GnssSample> out;
  std::vector<DecodeProblem> problems;
  d.push(bytes_of("1300000000.0,1,2,3\n1300000000.1,1,2,"), true, 11, out, &problems);
  d.push(bytes_of("3\n1200000000.0,1,2,3\n$GPHDT,90.0,T*00\n"), true, 12, out, &problems);
  ASSERT_EQ(out.size(), 3U);
  EXPECT_EQ(out[0].receive_stamp_ns, 11);
  EXPECT_EQ(out[1].receive_stamp_ns, 12);  // completed by the second datagram
  EXPECT_TRUE(out[1].has_receive_time);
  EXPECT_EQ(d.stats().clock_jumps, 1U);  // back by 1e8 s
  EXPECT_EQ(d.stats().malformed, 1U);    // an NMEA sentence is no row
  EXPECT_EQ(d.stats().decoded, 3U);
  EXPECT_EQ(problems.size(), 2U);
  EXPECT_EQ(parse_stream_format("ins_csv"), StreamFormat::kInsCsv);
}

TEST(StreamDecoder, FinishDecodesMessagesHiddenBehindAFalseSync) {
  // A false binary sync announcing 2000 bytes swallows the sentence behind it until the stream ends.
  std::vector<std::uint8_t> s = {0xAA, 0x44, 0x12, 28, 42, 0, 0, 0, 0xD0, 0x07};
  const auto hdt = bytes_of(nmea("GPHDT,45.0,T") + "\r\n");
  s.insert(s.end(), hdt.begin(), hdt.end());
  StreamDecoder d;
  std::vector<GnssSample> out;
  d.push(s, false, 0, out);
  EXPECT_TRUE(out.empty());
  d.finish(&out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].message, "HDT");
  EXPECT_EQ(d.stats().truncated, 1U);
}

}  // namespace
}  // namespace cooptraj::gnss
