// CDR of can_msgs/msg/Frame and cooptraj_msgs/msg/RawBytes: hand-computed byte
// layouts, round trips, big-endian input, truncated and garbage input, and the
// mapping from / to CanFrame and ByteChunk.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "cooptraj/sensor_bag/raw_messages.hpp"

namespace cooptraj::sensor_bag {
namespace {

using Bytes = std::vector<std::uint8_t>;

CanFrameMessage sample_can_message() {
  CanFrameMessage m;
  m.header.stamp_ns = 1'000'000'002;  // 1 s + 2 ns
  m.header.frame_id = "can0";
  m.id = 0x123;
  m.is_extended = true;
  m.dlc = 3;
  m.data = {0xAA, 0xBB, 0xCC, 0, 0, 0, 0, 0};
  return m;
}

// Offsets are relative to the byte after the encapsulation header: the string
// ends at body offset 17, so 3 padding bytes align `id` to body offset 20.
const Bytes kCanLittleEndian = {
    0x00, 0x01, 0x00, 0x00,                          // CDR_LE encapsulation
    0x01, 0x00, 0x00, 0x00,                          // stamp.sec = 1
    0x02, 0x00, 0x00, 0x00,                          // stamp.nanosec = 2
    0x05, 0x00, 0x00, 0x00,                          // frame_id length incl. NUL
    'c',  'a',  'n',  '0',  0x00,                    // "can0\0"
    0x00, 0x00, 0x00,                                // padding to 4
    0x23, 0x01, 0x00, 0x00,                          // id = 0x123
    0x00, 0x01, 0x00, 0x03,                          // is_rtr, is_extended, is_error, dlc
    0xAA, 0xBB, 0xCC, 0x00, 0x00, 0x00, 0x00, 0x00,  // data[8]
};

const Bytes kCanBigEndian = {
    0x00, 0x00, 0x00, 0x00,                          // CDR_BE encapsulation
    0x00, 0x00, 0x00, 0x01,                          // stamp.sec = 1
    0x00, 0x00, 0x00, 0x02,                          // stamp.nanosec = 2
    0x00, 0x00, 0x00, 0x05,                          // frame_id length
    'c',  'a',  'n',  '0',  0x00, 0x00, 0x00, 0x00,  // "can0\0" + padding
    0x00, 0x00, 0x01, 0x23,                          // id
    0x00, 0x01, 0x00, 0x03,                          // bools, dlc
    0xAA, 0xBB, 0xCC, 0x00, 0x00, 0x00, 0x00, 0x00,  // data[8]
};

RawBytesMessage sample_raw_message() {
  RawBytesMessage m;
  m.header.stamp_ns = 1'700'000'000LL * 1'000'000'000 + 500;
  m.header.frame_id = "7";
  m.data = {0x01, 0x02, 0x03};
  return m;
}

// frame_id "7\0" (body offsets 12..13) ends at 14: 2 padding bytes before the sequence length.
const Bytes kRawLittleEndian = {
    0x00, 0x01, 0x00, 0x00,  // CDR_LE
    0x00, 0xF1, 0x53, 0x65,  // sec = 1700000000 = 0x6553F100
    0xF4, 0x01, 0x00, 0x00,  // nanosec = 500
    0x02, 0x00, 0x00, 0x00,  // frame_id length
    '7',  0x00,              // "7\0"
    0x00, 0x00,              // padding
    0x03, 0x00, 0x00, 0x00,  // data length
    0x01, 0x02, 0x03,        // data
};

const Bytes kRawBigEndian = {
    0x00, 0x00, 0x00, 0x00, 0x65, 0x53, 0xF1, 0x00, 0x00, 0x00, 0x01, 0xF4, 0x00, 0x00,
    0x00, 0x02, '7',  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 0x01, 0x02, 0x03,
};

TEST(RawMessagesCdr, CanFrameEncodesToHandComputedLittleEndianBytes) {
  const Result<Bytes> cdr = encode_can_frame_cdr(sample_can_message());
  ASSERT_TRUE(cdr) << cdr.status().to_string();
  EXPECT_EQ(*cdr, kCanLittleEndian);
}

TEST(RawMessagesCdr, CanFrameIdIsAlignedAfterAFrameIdOfAnyLength) {
  // "vcan10\0" = 7 bytes from body offset 12 ends at 19 -> 1 padding byte, id at body 20.
  CanFrameMessage m = sample_can_message();
  m.header.frame_id = "vcan10";
  const Bytes cdr = encode_can_frame_cdr(m).value();
  ASSERT_EQ(cdr.size(), 4u + 20u + 4u + 4u + 8u);
  EXPECT_EQ(cdr[4 + 18], 0x00);  // NUL
  EXPECT_EQ(cdr[4 + 19], 0x00);  // padding
  EXPECT_EQ(cdr[4 + 20], 0x23);
  EXPECT_EQ(cdr[4 + 21], 0x01);
  // "abc\0" ends at body offset 16: no padding, id at body 16.
  m.header.frame_id = "abc";
  const Bytes aligned = encode_can_frame_cdr(m).value();
  ASSERT_EQ(aligned.size(), 4u + 16u + 4u + 4u + 8u);
  EXPECT_EQ(aligned[4 + 16], 0x23);
  EXPECT_EQ(parse_can_frame_cdr(aligned).value(), m);
}

TEST(RawMessagesCdr, CanFrameParsesHandComputedLittleAndBigEndianBytes) {
  const Result<CanFrameMessage> le = parse_can_frame_cdr(kCanLittleEndian);
  ASSERT_TRUE(le) << le.status().to_string();
  EXPECT_EQ(*le, sample_can_message());
  const Result<CanFrameMessage> be = parse_can_frame_cdr(kCanBigEndian);
  ASSERT_TRUE(be) << be.status().to_string();
  EXPECT_EQ(*be, sample_can_message());
}

TEST(RawMessagesCdr, RawBytesEncodesAndParsesHandComputedBytes) {
  EXPECT_EQ(encode_raw_bytes_cdr(sample_raw_message()).value(), kRawLittleEndian);
  const Result<RawBytesMessage> le = parse_raw_bytes_cdr(kRawLittleEndian);
  ASSERT_TRUE(le) << le.status().to_string();
  EXPECT_EQ(*le, sample_raw_message());
  const Result<RawBytesMessage> be = parse_raw_bytes_cdr(kRawBigEndian);
  ASSERT_TRUE(be) << be.status().to_string();
  EXPECT_EQ(*be, sample_raw_message());
}

TEST(RawMessagesCdr, RandomMessagesRoundTrip) {
  std::mt19937 rng(20261212);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::int64_t> stamp(-2'000'000'000LL * 1'000'000'000, 2'000'000'000LL * 1'000'000'000);
  for (int i = 0; i < 500; ++i) {
    CanFrameMessage c;
    c.header.stamp_ns = stamp(rng);
    c.header.frame_id = std::string(static_cast<std::size_t>(i % 13), static_cast<char>('a' + i % 26));
    c.id = static_cast<std::uint32_t>(rng());
    c.is_rtr = (i & 1) != 0;
    c.is_extended = (i & 2) != 0;
    c.is_error = (i & 4) != 0;
    c.dlc = static_cast<std::uint8_t>(i % 9);
    for (auto& d : c.data) d = static_cast<std::uint8_t>(byte(rng));
    const Result<CanFrameMessage> back = parse_can_frame_cdr(encode_can_frame_cdr(c).value());
    ASSERT_TRUE(back) << back.status().to_string();
    EXPECT_EQ(*back, c);

    RawBytesMessage r;
    r.header.stamp_ns = stamp(rng);
    r.header.frame_id = std::to_string(rng());
    r.data.resize(static_cast<std::size_t>(i * 7 % 300));
    for (auto& d : r.data) d = static_cast<std::uint8_t>(byte(rng));
    const Result<RawBytesMessage> raw_back = parse_raw_bytes_cdr(encode_raw_bytes_cdr(r).value());
    ASSERT_TRUE(raw_back) << raw_back.status().to_string();
    EXPECT_EQ(*raw_back, r);
  }
}

TEST(RawMessagesCdr, EveryTruncationIsReportedAsTruncated) {
  for (const Bytes* full : {&kCanLittleEndian, &kCanBigEndian}) {
    for (std::size_t n = 0; n < full->size(); ++n) {
      const Result<CanFrameMessage> r = parse_can_frame_cdr(std::span(full->data(), n));
      ASSERT_FALSE(r) << "length " << n;
      EXPECT_EQ(r.status().code(), StatusCode::kTruncated) << "length " << n << ": " << r.status().to_string();
    }
  }
  RawBytesMessage long_message;
  long_message.header.stamp_ns = 5;
  long_message.header.frame_id = "12";
  long_message.data.assign(100, 0x5A);
  const Bytes big = encode_raw_bytes_cdr(long_message).value();
  for (const Bytes* full : {&kRawLittleEndian, &kRawBigEndian, &big}) {
    for (std::size_t n = 0; n < full->size(); ++n) {
      const Result<RawBytesMessage> r = parse_raw_bytes_cdr(std::span(full->data(), n));
      ASSERT_FALSE(r) << "length " << n;
      EXPECT_EQ(r.status().code(), StatusCode::kTruncated) << "length " << n << ": " << r.status().to_string();
    }
  }
}

TEST(RawMessagesCdr, MalformedFieldsAreRejected) {
  Bytes bad = kCanLittleEndian;
  bad[1] = 0x05;  // unknown encapsulation
  EXPECT_EQ(parse_can_frame_cdr(bad).status().code(), StatusCode::kInvalidArgument);
  bad = kCanLittleEndian;
  bad[4 + 20 + 4] = 2;  // is_rtr = 2
  EXPECT_EQ(parse_can_frame_cdr(bad).status().code(), StatusCode::kInvalidArgument);
  bad = kCanLittleEndian;
  bad[4 + 16] = 'x';  // frame_id without its NUL
  EXPECT_EQ(parse_can_frame_cdr(bad).status().code(), StatusCode::kInvalidArgument);
  bad = kCanLittleEndian;
  bad[4 + 4 + 3] = 0x40;  // nanosec >= 1e9
  EXPECT_EQ(parse_can_frame_cdr(bad).status().code(), StatusCode::kInvalidArgument);
  bad = kCanLittleEndian;
  bad[4 + 8 + 3] = 0x7F;  // frame_id length far past the end
  EXPECT_EQ(parse_can_frame_cdr(bad).status().code(), StatusCode::kTruncated);
  bad = kRawLittleEndian;
  bad[4 + 16 + 3] = 0xFF;  // data length 0xFF000003
  EXPECT_EQ(parse_raw_bytes_cdr(bad).status().code(), StatusCode::kTruncated);
}

TEST(RawMessagesCdr, GarbageAndMutatedInputNeverCrashes) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < 20000; ++i) {
    Bytes buf;
    if (i % 2 == 0) {
      buf.resize(static_cast<std::size_t>(rng() % 80));
      for (auto& b : buf) b = static_cast<std::uint8_t>(byte(rng));
      if (buf.size() >= 2) {
        buf[0] = 0;
        buf[1] = static_cast<std::uint8_t>(rng() % 2);
      }
    } else {
      buf = (i % 4 == 1) ? kCanLittleEndian : kRawBigEndian;
      for (int k = 0; k < 3; ++k) buf[4 + rng() % (buf.size() - 4)] = static_cast<std::uint8_t>(byte(rng));
      buf.resize(buf.size() - rng() % 5);
    }
    const bool can_ok = parse_can_frame_cdr(buf).is_ok();
    const bool raw_ok = parse_raw_bytes_cdr(buf).is_ok();
    accepted += can_ok + raw_ok;
    rejected += !can_ok + !raw_ok;
  }
  EXPECT_GT(rejected, 10000);
  EXPECT_GT(accepted, 0);
}

TEST(RawMessagesCdr, StampsOutsideRosTimeAreRefused) {
  CanFrameMessage m = sample_can_message();
  m.header.stamp_ns = (1LL << 31) * 1'000'000'000;  // 2^31 s
  EXPECT_EQ(encode_can_frame_cdr(m).status().code(), StatusCode::kOutOfRange);
  m.header.stamp_ns = -1;  // -1 s + 999999999 ns: representable
  const Bytes cdr = encode_can_frame_cdr(m).value();
  EXPECT_EQ(parse_can_frame_cdr(cdr).value().header.stamp_ns, -1);
}

// ---------------------------------------------------------------- mapping

can::CanFrame classic_frame() {
  can::CanFrame f;
  f.id = 0x18FEF100;
  f.extended = true;
  f.len = 8;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  f.interface = "can1";
  f.receive_stamp_ns = 1'700'000'000'123'456'789;
  return f;
}

TEST(RawMessagesMapping, CanFrameHeaderCarriesSensorStampWhenPresentElseReceiveStamp) {
  can::CanFrame f = classic_frame();
  CanFrameMessage m = to_can_frame_message(f).value();
  EXPECT_EQ(m.header.stamp_ns, f.receive_stamp_ns);
  EXPECT_EQ(m.header.frame_id, "can1");
  EXPECT_EQ(m.id, 0x18FEF100u);
  EXPECT_TRUE(m.is_extended);
  EXPECT_EQ(m.dlc, 8);
  EXPECT_EQ(m.data[7], 0x17);
  f.sensor_stamp_ns = 42'000'000'000;
  m = to_can_frame_message(f).value();
  EXPECT_EQ(m.header.stamp_ns, 42'000'000'000);
  const can::CanFrame back = from_can_frame_message(m, f.receive_stamp_ns, 42'000'000'000).value();
  EXPECT_EQ(back, f);
}

TEST(RawMessagesMapping, RemoteAndErrorFramesRoundTrip) {
  can::CanFrame remote;
  remote.id = 0x7FF;
  remote.remote = true;
  remote.len = 4;  // requested DLC
  remote.interface = "vcan0";
  remote.receive_stamp_ns = 5;
  EXPECT_EQ(from_can_frame_message(to_can_frame_message(remote).value(), 5, 0).value(), remote);
  can::CanFrame error;
  error.id = 0x00000004;  // CAN_ERR_CRTL class bit
  error.error = true;
  error.len = 8;
  error.data[1] = 0x04;
  error.interface = "can0";
  error.receive_stamp_ns = 6;
  EXPECT_EQ(from_can_frame_message(to_can_frame_message(error).value(), 6, 0).value(), error);
}

TEST(RawMessagesMapping, FdFramesAndBadMessagesAreRefused) {
  can::CanFrame fd = classic_frame();
  fd.fd = true;
  fd.len = 12;
  EXPECT_EQ(to_can_frame_message(fd).status().code(), StatusCode::kInvalidArgument);
  CanFrameMessage m = sample_can_message();
  m.dlc = 9;
  EXPECT_EQ(from_can_frame_message(m, 0, 0).status().code(), StatusCode::kOutOfRange);
  m = sample_can_message();
  m.is_extended = false;
  m.id = 0x800;  // does not fit 11 bits
  EXPECT_EQ(from_can_frame_message(m, 0, 0).status().code(), StatusCode::kOutOfRange);
}

TEST(RawMessagesMapping, ByteChunkRoundTripsWithStreamIdAndReceiveTime) {
  gnss_io::ByteChunk c;
  c.bytes = {'$', 'G', 'P'};
  c.has_receive_time = true;
  c.receive_stamp_ns = 1'700'000'000'000'000'001;
  c.stream_id = 4000000000u;
  const RawBytesMessage m = to_raw_bytes_message(c).value();
  EXPECT_EQ(m.header.frame_id, "4000000000");
  EXPECT_EQ(m.header.stamp_ns, c.receive_stamp_ns);
  const gnss_io::ByteChunk back = from_raw_bytes_message(m).value();
  EXPECT_EQ(back.bytes, c.bytes);
  EXPECT_TRUE(back.has_receive_time);
  EXPECT_EQ(back.receive_stamp_ns, c.receive_stamp_ns);
  EXPECT_EQ(back.stream_id, c.stream_id);

  c.has_receive_time = false;
  c.receive_stamp_ns = 99;  // ignored without has_receive_time
  const RawBytesMessage none = to_raw_bytes_message(c).value();
  EXPECT_EQ(none.header.stamp_ns, 0);
  EXPECT_FALSE(from_raw_bytes_message(none).value().has_receive_time);
}

TEST(RawMessagesMapping, NonDecimalFrameIdIsRefused) {
  RawBytesMessage m = sample_raw_message();
  for (const char* id : {"gnss", "12a", "-1", "4294967296", " 1"}) {
    m.header.frame_id = id;
    EXPECT_EQ(from_raw_bytes_message(m).status().code(), StatusCode::kInvalidArgument) << id;
  }
  m.header.frame_id = "";
  EXPECT_EQ(from_raw_bytes_message(m).value().stream_id, 0u);
}

}  // namespace
}  // namespace cooptraj::sensor_bag

namespace cooptraj::sensor_bag {
namespace {

// sensor_msgs/CompressedImage, hand-computed: stamp 1 s + 2 ns, frame_id "cam"
// (length 4 incl. NUL), format "jpeg" (length 5), then the data length aligned to 4.
TEST(RawMessagesCdr, CompressedImageEncodesToHandComputedBytes) {
  CompressedImageMessage m;
  m.header.stamp_ns = kNsPerSecond + 2;
  m.header.frame_id = "cam";
  m.format = "jpeg";
  m.data = {0xFF, 0xD8, 0xFF};
  const std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // encapsulation: CDR little endian
      0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,  // sec, nanosec
      0x04, 0x00, 0x00, 0x00, 'c',  'a',  'm',  0x00,  // frame_id
      0x05, 0x00, 0x00, 0x00, 'j',  'p',  'e',  'g',  0x00,  // format
      0x00, 0x00, 0x00,                                // padding to 4
      0x03, 0x00, 0x00, 0x00, 0xFF, 0xD8, 0xFF};       // data
  const auto cdr = encode_compressed_image_cdr(m);
  ASSERT_TRUE(cdr) << cdr.status().to_string();
  EXPECT_EQ(*cdr, expected);
  const auto back = parse_compressed_image_cdr(*cdr);
  ASSERT_TRUE(back) << back.status().to_string();
  EXPECT_EQ(*back, m);
  for (std::size_t n = 0; n < cdr->size(); ++n) {
    EXPECT_FALSE(parse_compressed_image_cdr(std::span(cdr->data(), n))) << n << " bytes";
  }
}

}  // namespace
}  // namespace cooptraj::sensor_bag
