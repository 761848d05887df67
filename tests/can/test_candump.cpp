// candump -l log lines: both stamp precisions, id widths, FD, remote, error
// frames, case, garbage; the reader's counters.

#include <gtest/gtest.h>

#include <sstream>

#include "cooptraj/can/candump.hpp"

namespace cooptraj::can {
namespace {

TEST(CandumpLine, ParsesClassicStandardFrameWithMicrosecondStamp) {
  const auto f = parse_candump_line("(1436509052.249713) can0 080#00112233445566FF");
  ASSERT_TRUE(f) << f.status().to_string();
  EXPECT_EQ(f->receive_stamp_ns, 1436509052249713000);
  EXPECT_FALSE(f->sensor_stamp_ns.has_value());
  EXPECT_EQ(f->interface, "can0");
  EXPECT_EQ(f->id, 0x080U);
  EXPECT_FALSE(f->extended);
  EXPECT_FALSE(f->fd);
  ASSERT_EQ(f->len, 8);
  EXPECT_EQ(f->data[1], 0x11);
  EXPECT_EQ(f->data[7], 0xFF);
}

TEST(CandumpLine, ParsesNanosecondAndShortFractions) {
  const auto ns = parse_candump_line("(1436509052.249713123) can0 123#01");
  ASSERT_TRUE(ns);
  EXPECT_EQ(ns->receive_stamp_ns, 1436509052249713123);
  const auto ms = parse_candump_line("(12.5) can0 123#01");
  ASSERT_TRUE(ms);
  EXPECT_EQ(ms->receive_stamp_ns, 12500000000);
}

TEST(CandumpLine, AcceptsLowerAndUpperCaseHex) {
  const auto lower = parse_candump_line("(1.000000) can0 1ab#deadbeef");
  const auto upper = parse_candump_line("(1.000000) can0 1AB#DEADBEEF");
  ASSERT_TRUE(lower);
  ASSERT_TRUE(upper);
  EXPECT_EQ(lower->id, 0x1ABU);
  EXPECT_EQ(lower->payload().size(), 4U);
  EXPECT_EQ(*lower, *upper);
}

TEST(CandumpLine, EightDigitIdIsExtended) {
  const auto f = parse_candump_line("(1.0) can1 1F334455#0102");
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->extended);
  EXPECT_EQ(f->id, 0x1F334455U);
  EXPECT_EQ(f->len, 2);
  // A small id written with 8 digits is still extended.
  const auto small = parse_candump_line("(1.0) can1 00000123#");
  ASSERT_TRUE(small);
  EXPECT_TRUE(small->extended);
  EXPECT_EQ(small->id, 0x123U);
  EXPECT_EQ(small->len, 0);
}

TEST(CandumpLine, ParsesRemoteFramesWithAndWithoutDlc) {
  const auto r = parse_candump_line("(1.0) can0 1F334455#R");
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->remote);
  EXPECT_EQ(r->len, 0);
  const auto r3 = parse_candump_line("(1.0) can0 123#R3");
  ASSERT_TRUE(r3);
  EXPECT_TRUE(r3->remote);
  EXPECT_EQ(r3->len, 3);
  EXPECT_FALSE(parse_candump_line("(1.0) can0 123#R9"));
}

TEST(CandumpLine, ParsesCanFdWithFlagsNibble) {
  const auto f = parse_candump_line("(1.0) can0 123##1112233");
  ASSERT_TRUE(f) << f.status().to_string();
  EXPECT_TRUE(f->fd);
  EXPECT_EQ(f->fd_flags, kFdFlagBrs);
  ASSERT_EQ(f->len, 3);
  EXPECT_EQ(f->data[0], 0x11);
  std::string line = "(1.0) can0 12345678##3";
  for (int i = 0; i < 64; ++i) line += "A5";
  const auto big = parse_candump_line(line);
  ASSERT_TRUE(big);
  EXPECT_EQ(big->len, 64);
  EXPECT_EQ(big->fd_flags, kFdFlagBrs | kFdFlagEsi);
  // 9 bytes is not a CAN FD length.
  const auto bad = parse_candump_line("(1.0) can0 123##0112233445566778899");
  EXPECT_FALSE(bad);
}

TEST(CandumpLine, ParsesErrorFrames) {
  const auto f = parse_candump_line("(1.0) can0 20000080#0000000000000000");
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->error);
  EXPECT_FALSE(f->extended);
  EXPECT_EQ(f->id, 0x80U);
}

TEST(CandumpLine, RejectsGarbageWithReason) {
  EXPECT_EQ(parse_candump_line("").status().code(), StatusCode::kTruncated);
  EXPECT_EQ(parse_candump_line("(1.0) can0").status().code(), StatusCode::kTruncated);
  EXPECT_EQ(parse_candump_line("1.0 can0 123#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#0").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(1.0) can0 12#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(1.0) can0 800#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#0G").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#001122334455667788").status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(parse_candump_line("(1.0123456789) can0 123#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(99999999999.0) can0 123#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_candump_line("(9999999999.0) can0 123#00").status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(parse_candump_line("(1.0) can0 E0000000#00").status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(parse_candump_line("(1.0) can0 123#00 junk"));
  EXPECT_FALSE(parse_candump_line("\x01\x02\xff garbage"));
}

TEST(CandumpLine, AcceptsTrailingCarriageReturnAndDirectionFlag) {
  EXPECT_TRUE(parse_candump_line("(1.0) can0 123#00\r"));
  EXPECT_TRUE(parse_candump_line("(1.0) can0 123#00 R"));
  EXPECT_TRUE(parse_candump_line("(1.0) can0 123#00 T"));
}

TEST(CandumpLine, FormatRoundTrips) {
  for (const char* line : {"(1436509052.249713) can0 080#0000000000000000", "(1436509052.249713123) vcan1 1F334455#R",
                           "(1.000000) can0 123#R3", "(1.000000) can0 123##1112233", "(1.000000) can0 20000080#0102",
                           "(1.000000) can0 12345678#"}) {
    const auto f = parse_candump_line(line);
    ASSERT_TRUE(f) << line;
    EXPECT_EQ(format_candump_line(*f), line);
  }
}

TEST(CandumpReader, CountsFramesRejectionsBlankLinesAndInterfaces) {
  std::istringstream in(
      "(1.000000) can0 123#00\n"
      "\n"
      "(1.001000) can1 456#0102\n"
      "not a frame\n"
      "(1.002000) can0 123#0\n"
      "(1.003000) can1 12345678#AA\n");
  CandumpReader reader(in);
  std::vector<CanFrame> frames;
  std::vector<std::uint64_t> rejected_lines;
  for (auto item = reader.next(); item.kind != CandumpReader::Item::Kind::kEnd; item = reader.next()) {
    if (item.kind == CandumpReader::Item::Kind::kFrame) frames.push_back(item.frame);
    if (item.kind == CandumpReader::Item::Kind::kRejected) rejected_lines.push_back(item.rejection.line_number);
  }
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[1].interface, "can1");
  EXPECT_EQ(frames[2].interface, "can1");
  EXPECT_EQ(rejected_lines, (std::vector<std::uint64_t>{4, 5}));
  const CandumpCounters& c = reader.counters();
  EXPECT_EQ(c.lines, 6U);
  EXPECT_EQ(c.blank_lines, 1U);
  EXPECT_EQ(c.frames, 3U);
  EXPECT_EQ(c.rejected, 2U);
  EXPECT_EQ(c.by_reason.at(StatusCode::kInvalidArgument), 2U);
}

TEST(CandumpReader, CountsClockJumpsButKeepsFrames) {
  std::istringstream in(
      "(100.000000) can0 123#00\n"
      "(100.050000) can0 123#00\n"
      "(100.040000) can0 123#00\n"    // 10 ms back: normal reordering
      "(200.000000) can0 123#00\n"    // 100 s forward
      "(150.000000) can0 123#00\n");  // 50 s back
  CandumpReader reader(in);
  int frames = 0;
  while (reader.next().kind == CandumpReader::Item::Kind::kFrame) ++frames;
  EXPECT_EQ(frames, 5);
  EXPECT_EQ(reader.counters().clock_jumps_forward, 1U);
  EXPECT_EQ(reader.counters().clock_jumps_backward, 1U);
}

TEST(CandumpReader, SurvivesBinaryGarbage) {
  std::string junk;
  std::uint32_t x = 12345;  // fixed LCG seed
  for (int i = 0; i < 20000; ++i) {
    x = x * 1664525U + 1013904223U;
    junk += static_cast<char>(x >> 24U);
  }
  std::istringstream in(junk + "\n(1.0) can0 123#00\n");
  CandumpReader reader(in);
  int frames = 0;
  for (auto item = reader.next(); item.kind != CandumpReader::Item::Kind::kEnd; item = reader.next()) {
    if (item.kind == CandumpReader::Item::Kind::kFrame) ++frames;
  }
  EXPECT_EQ(frames, 1);
  EXPECT_GT(reader.counters().rejected, 0U);
}

TEST(StampPolicy, SelectsConfiguredStamp) {
  EXPECT_EQ(select_stamp(StampSource::kReceive, 5, 9), 9);
  EXPECT_EQ(select_stamp(StampSource::kSensor, 5, 9), 5);
  EXPECT_EQ(select_stamp(StampSource::kSensor, std::nullopt, 9), std::nullopt);
  EXPECT_EQ(select_stamp(StampSource::kSensorElseReceive, std::nullopt, 9), 9);
  EXPECT_EQ(select_stamp(StampSource::kSensorElseReceive, 5, 9), 5);
  StampSource s = StampSource::kReceive;
  EXPECT_TRUE(parse_stamp_source("sensor_else_receive", s));
  EXPECT_EQ(s, StampSource::kSensorElseReceive);
  EXPECT_FALSE(parse_stamp_source("hardware", s));
}

}  // namespace
}  // namespace cooptraj::can
