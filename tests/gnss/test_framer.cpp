#include <gtest/gtest.h>

#include <random>

#include "cooptraj/gnss/framer.hpp"
#include "test_helpers.hpp"

namespace cooptraj::gnss {
namespace {

using test::bytes_of;

std::vector<std::uint8_t> sample_stream() {
  std::vector<std::uint8_t> s;
  auto add = [&](const std::vector<std::uint8_t>& b) { s.insert(s.end(), b.begin(), b.end()); };
  add(bytes_of(test::nmea("GPGGA,222306.75,2926.6326,N,09836.8840,W,1,08,1.2,255.75,M,-26.00,M,,") + "\r\n"));
  add(test::novatel_binary(507, 2080, 412623400, test::inspva_body(2080, 412623.4, 29.4, -98.6, 230, 1, 2, 0.1, 1, 2, 45)));
  add(bytes_of(test::novatel_ascii("TIMEA,COM1,0,50.0,FINESTEERING,1957,339804.000,00000000,0,0;VALID,0,0,-18,2017,7,12,22,23,6000,VALID") + "\r\n"));
  add(test::novatel_binary_short(508, 2080, 412623500, test::inspva_body(2080, 412623.5, 29.4, -98.6, 230, 1, 2, 0.1, 1, 2, 45)));
  add(bytes_of(test::nmea("GPHDT,123.4,T") + "\n"));
  return s;
}

std::vector<FrameKind> frame_kinds(Framer& f) {
  std::vector<FrameKind> kinds;
  while (auto fr = f.next()) kinds.push_back(fr->kind);
  return kinds;
}

const std::vector<FrameKind> kExpected = {FrameKind::kNmea, FrameKind::kNovatelBinary, FrameKind::kNovatelAscii,
                                          FrameKind::kNovatelBinaryShort, FrameKind::kNmea};

TEST(Framer, FindsEveryKindOfMessageInOneBuffer) {
  Framer f;
  f.push(sample_stream());
  EXPECT_EQ(frame_kinds(f), kExpected);
  EXPECT_EQ(f.stats().bad_checksum, 0U);
  EXPECT_EQ(f.stats().garbage_bytes, 5U);  // the line ends after the text frames: CRLF, CRLF, LF
}

TEST(Framer, ReassemblesMessagesSplitAtEveryByteBoundary) {
  const auto s = sample_stream();
  for (std::size_t cut = 1; cut < s.size(); ++cut) {
    Framer f;
    f.push(std::span(s).first(cut));
    auto kinds = frame_kinds(f);
    f.push(std::span(s).subspan(cut));
    for (auto k : frame_kinds(f)) kinds.push_back(k);
    ASSERT_EQ(kinds, kExpected) << "cut at " << cut;
  }
}

TEST(Framer, ReassemblesByteByByteFeeding) {
  const auto s = sample_stream();
  Framer f;
  std::vector<FrameKind> kinds;
  for (std::uint8_t b : s) {
    f.push(std::span(&b, 1));
    for (auto k : frame_kinds(f)) kinds.push_back(k);
  }
  EXPECT_EQ(kinds, kExpected);
}

TEST(Framer, SkipsRandomGarbageAndFalseSyncBytesBetweenMessages) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  const auto s = sample_stream();
  // Garbage laced with sync starts: 0xAA 0x44 0x12 with a huge length, '#', '$'.
  std::vector<std::uint8_t> noisy;
  const std::vector<std::uint8_t> tricks[] = {{0xAA, 0x44, 0x12, 28, 1, 0, 0, 0, 0xFF, 0x3F}, bytes_of("#BESTPOSA,"), bytes_of("$GP"), {0xAA}};
  for (int i = 0; i < 4; ++i) {
    for (int n = len(rng); n > 0; --n) noisy.push_back(static_cast<std::uint8_t>(byte(rng)));
    const auto& t = tricks[i % 4];
    noisy.insert(noisy.end(), t.begin(), t.end());
    noisy.push_back('\n');
  }
  noisy.insert(noisy.end(), s.begin(), s.end());
  Framer f;
  f.push(noisy);
  EXPECT_EQ(frame_kinds(f), kExpected);
  EXPECT_GT(f.stats().garbage_bytes, 20U);
}

TEST(Framer, RejectsACorruptedMessageAndKeepsTheNextOne) {
  auto s = sample_stream();
  s[30] ^= 0x01;  // a digit inside the first NMEA sentence
  Framer f;
  f.push(s);
  const auto kinds = frame_kinds(f);
  EXPECT_EQ(kinds.size(), kExpected.size() - 1);
  EXPECT_EQ(f.stats().bad_checksum, 1U);
}

TEST(Framer, CountsATruncatedMessageAtTheEndOfTheStream) {
  auto s = sample_stream();
  const auto cut = test::novatel_binary(42, 2080, 1, std::vector<std::uint8_t>(72, 0));
  s.insert(s.end(), cut.begin(), cut.begin() + 40);
  Framer f;
  f.push(s);
  EXPECT_EQ(frame_kinds(f), kExpected);
  EXPECT_GT(f.buffered(), 0U);
  f.finish();
  EXPECT_TRUE(frame_kinds(f).empty());
  EXPECT_GE(f.stats().truncated, 1U);
  EXPECT_EQ(f.buffered(), 0U);
}

TEST(Framer, RejectsAnOversizeBinaryLengthWithoutWaitingForIt) {
  FramerConfig c;
  c.max_binary_bytes = 1000;
  Framer f(c);
  std::vector<std::uint8_t> s = {0xAA, 0x44, 0x12, 28, 42, 0, 0, 0, 0x00, 0x10};  // body 4096 bytes
  const auto ok = bytes_of(test::nmea("GPHDT,1.0,T"));
  s.insert(s.end(), ok.begin(), ok.end());
  f.push(s);
  EXPECT_EQ(frame_kinds(f), std::vector<FrameKind>{FrameKind::kNmea});
  EXPECT_EQ(f.stats().oversize, 1U);
}

TEST(Framer, NmeaWithoutChecksumOnlyWhenAllowed) {
  const auto s = bytes_of("$GPHDT,123.4,T\r\n");
  Framer strict;
  strict.push(s);
  EXPECT_TRUE(frame_kinds(strict).empty());
  FramerConfig lax;
  lax.nmea_require_checksum = false;
  Framer f(lax);
  f.push(s);
  EXPECT_EQ(frame_kinds(f), std::vector<FrameKind>{FrameKind::kNmea});
}

}  // namespace
}  // namespace cooptraj::gnss

namespace cooptraj::gnss {
namespace {

TEST(Framer, CommentLinesAreGarbageNotChecksumFailures) {
  Framer f;
  f.push(test::bytes_of("# Name: Trimble NMEA log\n# Date: 2020-03-18\n" + test::nmea("GPHDT,1.0,T") + "\n"));
  EXPECT_EQ(frame_kinds(f), std::vector<FrameKind>{FrameKind::kNmea});
  EXPECT_EQ(f.stats().bad_checksum, 0U);
  // A log-shaped line whose CRC is missing still counts as a checksum failure.
  Framer g;
  g.push(test::bytes_of("#BESTPOSA,COM1,0;SOL_COMPUTED\n"));
  EXPECT_TRUE(frame_kinds(g).empty());
  EXPECT_EQ(g.stats().bad_checksum, 1U);
}

}  // namespace
}  // namespace cooptraj::gnss
