// cannelloni (version 2) datagrams: the byte layout, round trips of every frame
// kind, splitting at the size limit, sequence numbers, and every malformed
// datagram counted by its fault without losing the frames before it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "cooptraj/can/cannelloni.hpp"

namespace cooptraj::can::cannelloni {
namespace {

using Bytes = std::vector<std::uint8_t>;

CanFrame classic(std::uint32_t id, std::vector<std::uint8_t> payload, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<std::uint8_t>(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) f.data[i] = payload[i];
  return f;
}

CanFrame fd_frame(std::uint32_t id, std::uint8_t len, std::uint8_t flags) {
  CanFrame f;
  f.id = id;
  f.fd = true;
  f.fd_flags = flags;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  return f;
}

/// One frame of every kind the format carries.
std::vector<CanFrame> every_kind() {
  std::vector<CanFrame> frames;
  frames.push_back(classic(0x123, {0xAB, 0xCD}));
  frames.push_back(classic(0x7FF, {}));
  frames.push_back(classic(0x1F334455, {1, 2, 3, 4, 5, 6, 7, 8}, /*extended=*/true));
  CanFrame remote = classic(0x12345678, {}, /*extended=*/true);
  remote.remote = true;
  remote.len = 3;  // the requested DLC: no payload on the wire
  frames.push_back(remote);
  CanFrame remote_std = classic(0x010, {});
  remote_std.remote = true;
  frames.push_back(remote_std);
  CanFrame error = classic(0x00000004, {0, 0x08, 0, 0, 0, 0, 0, 0});  // CAN_ERR_CRTL, rx warning
  error.error = true;
  frames.push_back(error);
  frames.push_back(fd_frame(0x321, 12, kFdFlagBrs));
  frames.push_back(fd_frame(0x18DAF110, 64, kFdFlagBrs | kFdFlagEsi));
  frames.back().extended = true;
  frames.push_back(fd_frame(0x055, 0, 0));
  return frames;
}

Bytes header(std::uint8_t seq, std::uint16_t count) {
  return {kVersion, 0, seq, static_cast<std::uint8_t>(count >> 8), static_cast<std::uint8_t>(count)};
}

Bytes concat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(Cannelloni, EncodesTheDocumentedBigEndianLayout) {
  std::vector<CanFrame> frames{classic(0x123, {0xAB, 0xCD})};
  CanFrame remote = classic(0x1F334455, {}, true);
  remote.remote = true;
  remote.len = 3;
  frames.push_back(remote);
  frames.push_back(fd_frame(0x042, 12, kFdFlagBrs));
  std::uint8_t seq = 7;
  const auto d = encode_datagrams(frames, seq);
  ASSERT_TRUE(d) << d.status().to_string();
  ASSERT_EQ(d->size(), 1U);
  Bytes expected = header(7, 3);
  expected = concat(expected, {0x00, 0x00, 0x01, 0x23, 0x02, 0xAB, 0xCD});
  expected = concat(expected, {0xDF, 0x33, 0x44, 0x55, 0x03});        // EFF | RTR, no payload
  expected = concat(expected, {0x00, 0x00, 0x00, 0x42, 0x8C, 0x01});  // FD bit | 12, then the flags
  for (std::uint8_t i = 0; i < 12; ++i) expected.push_back(static_cast<std::uint8_t>(0xA0 + i));
  EXPECT_EQ(d->front(), expected);
  EXPECT_EQ(seq, 8);
}

TEST(Cannelloni, EncodesErrorFramesWithTheErrorFlag) {
  CanFrame error = classic(0x00000004, {0, 0x08, 0, 0, 0, 0, 0, 0});
  error.error = true;
  std::uint8_t seq = 0;
  const auto d = encode_datagrams(std::vector<CanFrame>{error}, seq);
  ASSERT_TRUE(d);
  EXPECT_EQ(Bytes(d->front().begin() + 5, d->front().begin() + 10), (Bytes{0x20, 0x00, 0x00, 0x04, 0x08}));
}

TEST(Cannelloni, RoundTripsEveryFrameKind) {
  const std::vector<CanFrame> frames = every_kind();
  std::uint8_t seq = 200;
  const auto d = encode_datagrams(frames, seq);
  ASSERT_TRUE(d) << d.status().to_string();
  ASSERT_EQ(d->size(), 1U);
  const DecodedDatagram back = decode_datagram(d->front());
  EXPECT_EQ(back.fault, Fault::kNone) << back.detail;
  EXPECT_TRUE(back.status());
  EXPECT_EQ(back.sequence, 200);
  EXPECT_EQ(back.count, frames.size());
  EXPECT_EQ(back.frames, frames);
}

TEST(Cannelloni, SplitsAtTheSizeLimitKeepingOrderAndNumbering) {
  std::vector<CanFrame> frames;
  for (std::uint32_t i = 0; i < 200; ++i) {
    frames.push_back(classic(i, {1, 2, 3, 4, 5, 6, 7, static_cast<std::uint8_t>(i)}));
  }
  std::uint8_t seq = 10;
  const auto d = encode_datagrams(frames, seq);
  ASSERT_TRUE(d);
  // 13 bytes a frame: (1472 - 5) / 13 = 112 in the first datagram, 88 in the second.
  ASSERT_EQ(d->size(), 2U);
  EXPECT_EQ((*d)[0].size(), 5U + 112 * 13);
  EXPECT_EQ((*d)[1].size(), 5U + 88 * 13);
  EXPECT_EQ(seq, 12);
  std::vector<CanFrame> back;
  for (std::size_t i = 0; i < d->size(); ++i) {
    const DecodedDatagram one = decode_datagram((*d)[i]);
    EXPECT_EQ(one.fault, Fault::kNone);
    EXPECT_EQ(one.sequence, 10 + i);
    back.insert(back.end(), one.frames.begin(), one.frames.end());
  }
  EXPECT_EQ(back, frames);
}

TEST(Cannelloni, FillsADatagramExactlyToTheLimit) {
  std::vector<CanFrame> frames(7, classic(0x100, {1, 2, 3, 4, 5, 6, 7, 8}));
  frames.push_back(fd_frame(0x200, 64, 0));  // 70 bytes
  std::uint8_t seq = 0;
  const auto d = encode_datagrams(frames, seq, 5 + 3 * 13);  // exactly three classic frames
  ASSERT_FALSE(d);                                           // the FD frame fits no datagram of that size
  EXPECT_EQ(d.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(seq, 0);
  frames.pop_back();
  const auto ok = encode_datagrams(frames, seq, 5 + 3 * 13);
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->size(), 3U);  // 3 + 3 + 1
  EXPECT_EQ((*ok)[0].size(), 5U + 3 * 13);
  EXPECT_EQ(decode_datagram((*ok)[2]).frames.size(), 1U);
}

TEST(Cannelloni, NoFramesNoDatagram) {
  std::uint8_t seq = 3;
  const auto d = encode_datagrams({}, seq);
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->empty());
  EXPECT_EQ(seq, 3);
}

TEST(Cannelloni, SequenceNumbersWrapAfter255WithoutAGap) {
  std::vector<CanFrame> frames(3 * 112, classic(0x100, {1, 2, 3, 4, 5, 6, 7, 8}));
  std::uint8_t seq = 254;
  const auto d = encode_datagrams(frames, seq);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->size(), 3U);
  EXPECT_EQ((*d)[0][2], 254);
  EXPECT_EQ((*d)[1][2], 255);
  EXPECT_EQ((*d)[2][2], 0);
  EXPECT_EQ(seq, 1);
  Receiver receiver;
  for (const Bytes& b : *d) (void)receiver.decode(b);
  EXPECT_EQ(receiver.counters().sequence_gaps, 0U);
  EXPECT_EQ(receiver.counters().out_of_order, 0U);
  EXPECT_EQ(receiver.counters().frames, frames.size());
}

TEST(Cannelloni, RefusesFramesTheFormatCannotCarry) {
  CanFrame bad_std = classic(0x800, {});
  CanFrame bad_ext = classic(0x20000000, {}, true);
  CanFrame long_classic = classic(0x100, {});
  long_classic.len = 9;
  CanFrame bad_fd_len = fd_frame(0x100, 9, 0);
  CanFrame fd_remote = fd_frame(0x100, 8, 0);
  fd_remote.remote = true;
  CanFrame fd_error = fd_frame(0x100, 8, 0);
  fd_error.error = true;
  CanFrame ext_error = classic(0x4, {}, true);
  ext_error.error = true;
  for (const CanFrame& f : {bad_std, bad_ext, long_classic, bad_fd_len, fd_remote, fd_error, ext_error}) {
    std::uint8_t seq = 9;
    const auto d = encode_datagrams(std::vector<CanFrame>{classic(0x1, {1}), f}, seq);
    ASSERT_FALSE(d);
    EXPECT_NE(d.status().message().find("frame 1"), std::string::npos) << d.status().message();
    EXPECT_EQ(seq, 9);
  }
}

/// A good datagram of three classic frames (13 bytes each).
Bytes three_frames() {
  std::uint8_t seq = 0;
  return encode_datagrams(std::vector<CanFrame>(3, classic(0x100, {1, 2, 3, 4, 5, 6, 7, 8})), seq)->front();
}

TEST(Cannelloni, CountsEveryMalformedDatagramByFaultKeepingTheFramesBeforeIt) {
  struct Case {
    const char* what;
    Bytes bytes;
    Fault fault;
    std::size_t frames_kept;
  };
  const Bytes good = three_frames();
  Bytes bad_version = good;
  bad_version[0] = 1;
  Bytes ack = good;
  ack[1] = static_cast<std::uint8_t>(OpCode::kAck);
  Bytes nack = good;
  nack[1] = static_cast<std::uint8_t>(OpCode::kNack);
  Bytes unknown_op = good;
  unknown_op[1] = 9;
  Bytes more_count = good;
  more_count[4] = 4;  // announces 4 frames, carries 3
  Bytes long_classic = good;
  long_classic[5 + 13 + 4] = 9;  // second frame: classic length 9
  Bytes bad_fd = concat(header(0, 2), {0, 0, 1, 0, 1, 0xEE});
  bad_fd = concat(bad_fd, {0, 0, 1, 0, 0x89, 0});                   // CAN FD length 9
  Bytes too_long_fd = concat(header(0, 1), {0, 0, 1, 0, 0xC1, 0});  // CAN FD length 65
  Bytes bad_id = concat(header(0, 1), {0, 0, 0x08, 0, 0});          // standard id 0x800
  Bytes fd_remote = concat(header(0, 1), {0x40, 0, 1, 0, 0x80, 0});
  Bytes fd_error = concat(header(0, 1), {0x20, 0, 0, 4, 0x88, 0});
  Bytes trailing = concat(good, {0x00});
  Bytes empty_trailing = concat(header(0, 0), {0xFF, 0xFF});
  const std::vector<Case> cases{
      {"nothing", {}, Fault::kTruncatedHeader, 0},
      {"4 bytes", {2, 0, 0, 0}, Fault::kTruncatedHeader, 0},
      {"version 1", bad_version, Fault::kBadVersion, 0},
      {"ACK", ack, Fault::kNotData, 0},
      {"NACK", nack, Fault::kNotData, 0},
      {"op 9", unknown_op, Fault::kNotData, 0},
      {"count above the frames", more_count, Fault::kTruncatedFrame, 3},
      {"classic length 9", long_classic, Fault::kBadLength, 1},
      {"FD length 9", bad_fd, Fault::kBadLength, 1},
      {"FD length 65", too_long_fd, Fault::kBadLength, 0},
      {"standard id 0x800", bad_id, Fault::kBadId, 0},
      {"remote FD", fd_remote, Fault::kBadId, 0},
      {"error FD", fd_error, Fault::kBadId, 0},
      {"trailing byte", trailing, Fault::kTrailingBytes, 3},
      {"empty with trailing bytes", empty_trailing, Fault::kTrailingBytes, 0},
  };
  Receiver receiver;
  std::map<Fault, std::uint64_t> expected;
  for (const Case& c : cases) {
    const DecodedDatagram d = receiver.decode(c.bytes);
    EXPECT_EQ(d.fault, c.fault) << c.what << ": " << d.detail;
    EXPECT_EQ(d.frames.size(), c.frames_kept) << c.what;
    EXPECT_FALSE(d.detail.empty()) << c.what;
    EXPECT_EQ(d.status().code(), status_code(c.fault)) << c.what;
    ++expected[c.fault];
  }
  EXPECT_EQ(receiver.counters().datagrams, cases.size());
  EXPECT_EQ(receiver.counters().rejected, cases.size());
  EXPECT_EQ(receiver.counters().by_fault, expected);
  EXPECT_EQ(status_code(Fault::kTruncatedFrame), StatusCode::kTruncated);
  EXPECT_EQ(status_code(Fault::kBadLength), StatusCode::kOutOfRange);
  EXPECT_EQ(status_code(Fault::kBadVersion), StatusCode::kInvalidArgument);
  EXPECT_STREQ(to_string(Fault::kTrailingBytes), "trailing_bytes");
}

TEST(Cannelloni, EveryCutOfAGoodDatagramIsATruncationKeepingTheWholeFrames) {
  std::vector<CanFrame> frames = every_kind();
  std::uint8_t seq = 0;
  const Bytes good = encode_datagrams(frames, seq)->front();
  std::vector<std::size_t> frame_ends;  // byte offset after each frame
  std::size_t at = kHeaderBytes;
  for (const CanFrame& f : frames) frame_ends.push_back(at += encoded_size(f));
  ASSERT_EQ(frame_ends.back(), good.size());
  for (std::size_t n = 0; n < good.size(); ++n) {
    const DecodedDatagram d = decode_datagram(std::span(good.data(), n));
    EXPECT_EQ(d.fault, n < kHeaderBytes ? Fault::kTruncatedHeader : Fault::kTruncatedFrame) << n;
    std::size_t whole = 0;
    while (whole < frame_ends.size() && frame_ends[whole] <= n) ++whole;
    ASSERT_EQ(d.frames.size(), whole) << n;
    EXPECT_TRUE(std::equal(d.frames.begin(), d.frames.end(), frames.begin())) << n;
  }
}

TEST(Cannelloni, AnEmptyDatagramIsIgnoredNotRejected) {
  Receiver receiver;
  const DecodedDatagram d = receiver.decode(header(5, 0));
  EXPECT_EQ(d.fault, Fault::kNone);
  EXPECT_TRUE(d.frames.empty());
  EXPECT_EQ(receiver.counters().empty_datagrams, 1U);
  EXPECT_EQ(receiver.counters().rejected, 0U);
}

TEST(Cannelloni, ReadsAnErrorFramesIdLikeLinuxIgnoringItsOtherFlags) {
  // EFF | RTR | ERR: an error frame (class bits 0x4), neither extended nor remote.
  const DecodedDatagram d = decode_datagram(concat(header(0, 1), {0xE0, 0, 0, 4, 8, 0, 1, 2, 3, 4, 5, 6, 7}));
  ASSERT_EQ(d.fault, Fault::kNone) << d.detail;
  ASSERT_EQ(d.frames.size(), 1U);
  EXPECT_TRUE(d.frames[0].error);
  EXPECT_FALSE(d.frames[0].extended);
  EXPECT_FALSE(d.frames[0].remote);
  EXPECT_EQ(d.frames[0].id, 4U);
  EXPECT_EQ(d.frames[0].len, 8);
}

TEST(CannelloniReceiver, CountsSequenceGapsAndOutOfOrderDatagrams) {
  Receiver receiver;
  const auto at = [&](std::uint8_t seq) { (void)receiver.decode(header(seq, 0)); };
  at(0);
  at(1);
  at(3);  // 2 lost
  EXPECT_EQ(receiver.counters().sequence_gaps, 1U);
  EXPECT_EQ(receiver.counters().lost_datagrams, 1U);
  at(3);  // duplicate
  at(2);  // late
  EXPECT_EQ(receiver.counters().out_of_order, 2U);
  EXPECT_EQ(receiver.counters().sequence_gaps, 1U);
  at(4);  // goes on from 3
  EXPECT_EQ(receiver.counters().sequence_gaps, 1U);
  at(10);  // 5..9 lost
  EXPECT_EQ(receiver.counters().sequence_gaps, 2U);
  EXPECT_EQ(receiver.counters().lost_datagrams, 6U);
  // A datagram whose header was not read leaves the sequence alone.
  Bytes bad_version = header(200, 0);
  bad_version[0] = 3;
  (void)receiver.decode(bad_version);
  at(11);
  EXPECT_EQ(receiver.counters().sequence_gaps, 2U);
  // A faulty DATA datagram still carries the sender's sequence.
  (void)receiver.decode(concat(header(13, 1), {0, 0}));  // 12 lost, truncated
  EXPECT_EQ(receiver.counters().lost_datagrams, 7U);
  EXPECT_EQ(receiver.counters().datagrams, 10U);
}

}  // namespace
}  // namespace cooptraj::can::cannelloni
