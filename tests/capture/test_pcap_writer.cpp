// PcapWriter: header and framing bytes in memory, checksums, refusals, and
// a round trip through PcapReader (microsecond and nanosecond files).

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <sstream>

#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/capture/pcap_writer.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::capture {
namespace {

std::uint32_t le32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("cooptraj_" + std::to_string(::getpid()) + "_" + name);
}

std::vector<std::uint8_t> payload_of(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(seed + 7 * i);
  return p;
}

TEST(PcapWriter, WritesClassicHeaderAndRecordHeaders) {
  for (const auto resolution : {PcapTimeResolution::kMicrosecond, PcapTimeResolution::kNanosecond}) {
    std::ostringstream out;
    PcapWriterConfig config;
    config.resolution = resolution;
    PcapWriter writer(out, config);
    const auto payload = payload_of(1206, 3);
    ASSERT_TRUE(writer.write_udp(1'700'000'000'123'456'789, payload).is_ok());
    const std::string s = out.str();
    ASSERT_EQ(s.size(), 24U + 16U + 14U + 20U + 8U + 1206U);
    const bool nano = resolution == PcapTimeResolution::kNanosecond;
    EXPECT_EQ(le32(s, 0), nano ? 0xA1B23C4DU : 0xA1B2C3D4U);
    EXPECT_EQ(le32(s, 4), 0x00040002U);  // version 2.4
    EXPECT_EQ(le32(s, 16), 65535U);
    EXPECT_EQ(le32(s, 20), 1U);  // LINKTYPE_ETHERNET
    EXPECT_EQ(le32(s, 24), 1'700'000'000U);
    EXPECT_EQ(le32(s, 28), nano ? 123'456'789U : 123'456U);
    EXPECT_EQ(le32(s, 32), 1248U);
    EXPECT_EQ(le32(s, 36), 1248U);
    EXPECT_EQ(writer.stats().records, 1U);
    EXPECT_EQ(writer.stats().bytes, s.size());
  }
}

TEST(PcapWriter, FramesCarryValidEthernetIpv4AndUdpHeaders) {
  UdpFlow flow;
  const auto payload = payload_of(1206, 11);
  std::vector<std::uint8_t> frame;
  build_udp_frame(flow, payload, 0x1234, true, frame);
  ASSERT_EQ(frame.size(), 14U + 20U + 8U + 1206U);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(frame[i], 0xFF);  // broadcast MAC
  EXPECT_EQ(frame[6], 0x60);                                      // Velodyne OUI
  EXPECT_EQ(frame[12], 0x08);
  EXPECT_EQ(frame[13], 0x00);
  const std::span<const std::uint8_t> ip(frame.data() + 14, 20);
  EXPECT_EQ(ip[0], 0x45);
  EXPECT_EQ((ip[2] << 8) | ip[3], 1234);
  EXPECT_EQ((ip[4] << 8) | ip[5], 0x1234);
  EXPECT_EQ(ip[9], 17);
  EXPECT_EQ(internet_checksum(ip), 0U);  // a correct header sums to 0xFFFF
  EXPECT_NE((ip[10] << 8) | ip[11], 0);
  EXPECT_EQ(ip[12], 192);
  EXPECT_EQ(ip[15], 201);
  EXPECT_EQ(ip[16], 255);
  // UDP checksum over the pseudo header and the datagram.
  const std::uint8_t* udp = frame.data() + 34;
  EXPECT_EQ((udp[0] << 8) | udp[1], 2368);
  EXPECT_EQ((udp[2] << 8) | udp[3], 2368);
  EXPECT_EQ((udp[4] << 8) | udp[5], 1214);
  std::vector<std::uint8_t> pseudo(ip.begin() + 12, ip.begin() + 20);
  pseudo.insert(pseudo.end(), {0, 17, udp[4], udp[5]});
  pseudo.insert(pseudo.end(), udp, udp + 1214);
  EXPECT_EQ(internet_checksum(pseudo), 0U);
  // The parser of the reader accepts it unchanged.
  CaptureStats stats;
  const auto parsed = parse_frame(1, frame.data(), frame.size(), 5, stats);
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->payload, payload);
  EXPECT_EQ(stats.ip_length_mismatch, 0U);
  // Known RFC 1071 example: 0001 f203 f4f5 f6f7 -> checksum 0x220d.
  const std::array<std::uint8_t, 8> rfc{0x00, 0x01, 0xf2, 0x03, 0xf4, 0xf5, 0xf6, 0xf7};
  EXPECT_EQ(internet_checksum(rfc), 0x220D);
}

TEST(PcapWriter, RoundTripsThroughPcapReaderWithAddressesAndStamps) {
  for (const auto resolution : {PcapTimeResolution::kMicrosecond, PcapTimeResolution::kNanosecond}) {
    const auto path = temp_file(resolution == PcapTimeResolution::kNanosecond ? "ns.pcap" : "us.pcap");
    PcapWriterConfig config;
    config.resolution = resolution;
    UdpFlow second;
    second.source.ip = {192, 168, 1, 202};
    second.destination.ip = {10, 0, 0, 7};
    second.destination.port = 2369;
    const TimestampNs t0 = 1'700'000'000'000'000'123;
    {
      PcapWriter writer(path, config);
      for (int i = 0; i < 20; ++i) {
        const auto payload = payload_of(1206, static_cast<std::uint8_t>(i));
        const Status s = (i % 2 == 0) ? writer.write_udp(t0 + i * 663'552, payload)
                                      : writer.write_udp(t0 + i * 663'552, payload, second);
        ASSERT_TRUE(s.is_ok()) << s.to_string();
      }
      ASSERT_TRUE(writer.write_udp(t0, payload_of(7, 1)).is_ok());  // odd length: checksum padding
    }
    PcapReader reader(path);
    int i = 0;
    while (auto p = reader.next()) {
      if (i == 20) {
        EXPECT_EQ(p->payload, payload_of(7, 1));
        ++i;
        continue;
      }
      const TimestampNs stamp = t0 + i * 663'552;
      const TimestampNs expected = resolution == PcapTimeResolution::kNanosecond ? stamp : stamp / 1000 * 1000;
      EXPECT_EQ(p->stamp_ns, expected) << i;
      EXPECT_EQ(p->payload, payload_of(1206, static_cast<std::uint8_t>(i)));
      if (i % 2 == 0) {
        EXPECT_EQ(p->source_ip, (std::array<std::uint8_t, 4>{192, 168, 1, 201}));
        EXPECT_EQ(p->destination_port, 2368);
      } else {
        EXPECT_EQ(p->source_ip, (std::array<std::uint8_t, 4>{192, 168, 1, 202}));
        EXPECT_EQ(p->destination_ip, (std::array<std::uint8_t, 4>{10, 0, 0, 7}));
        EXPECT_EQ(p->destination_port, 2369);
      }
      ++i;
    }
    EXPECT_EQ(i, 21);
    EXPECT_TRUE(reader.status().is_ok()) << reader.status().to_string();
    std::filesystem::remove(path);
  }
}

TEST(PcapWriter, FinishedRecordsAreReadableWhileTheWriterIsStillOpen) {
  const auto path = temp_file("open.pcap");
  PcapWriter writer(path);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(writer.write_udp(1'000'000'000 + i, payload_of(100, 1)).is_ok());
  // As after a crash: nothing closed, every record flushed.
  PcapReader reader(path);
  int n = 0;
  while (reader.next()) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_TRUE(reader.status().is_ok());
  std::filesystem::remove(path);
}

TEST(PcapWriter, RefusesWhatItCannotWriteAndReportsStreamFailures) {
  std::ostringstream out;
  PcapWriter writer(out);
  const std::size_t header = out.str().size();
  EXPECT_EQ(writer.write_udp(-1, payload_of(10, 0)).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(writer.write_udp(0, std::vector<std::uint8_t>(kMaxUdpPayloadBytes + 1)).code(),
            StatusCode::kInvalidArgument);
  PcapWriterConfig small;
  small.snap_length = 200;
  std::ostringstream out2;
  PcapWriter writer2(out2, small);
  EXPECT_EQ(writer2.write_udp(0, payload_of(1206, 0)).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(out.str().size(), header);  // nothing written
  EXPECT_EQ(writer.stats().refused, 2U);

  EXPECT_THROW(PcapWriter(std::filesystem::path("/nonexistent-dir/x.pcap")), IoError);
  std::ostringstream broken;
  broken.setstate(std::ios::badbit);
  EXPECT_THROW(PcapWriter{broken}, IoError);
  std::ostringstream later;
  PcapWriter writer3(later);
  later.setstate(std::ios::badbit);
  EXPECT_EQ(writer3.write_udp(0, payload_of(10, 0)).code(), StatusCode::kIoError);
  EXPECT_EQ(writer3.stats().errors, 1U);
}

}  // namespace
}  // namespace cooptraj::capture
