// PcapReader on the real captures in ../shared/data, and parse_frame on
// hand-built and broken frames.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstring>
#include <random>

#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::capture {
namespace {

const std::filesystem::path kData = COOPTRAJ_SHARED_DATA_DIR;

#define REQUIRE_DATA(path)                                                                \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared test data absent: " << (path)

TEST(PcapReader, ReadsEveryUdpPacketOfTheVlp16Capture) {
  const auto path = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(path);
  PcapReader reader(path);
  std::size_t data_packets = 0, position_packets = 0;
  TimestampNs last = 0;
  while (auto p = reader.next()) {
    EXPECT_EQ(p->transport, Transport::kUdp);
    EXPECT_GE(p->stamp_ns, last);
    last = p->stamp_ns;
    if (p->destination_port == 2368) {
      EXPECT_EQ(p->payload.size(), 1206U);
      ++data_packets;
    } else if (p->destination_port == 8308) {
      EXPECT_EQ(p->payload.size(), 512U);
      ++position_packets;
    }
  }
  EXPECT_TRUE(reader.status().is_ok()) << reader.status().to_string();
  EXPECT_EQ(data_packets, 84U);  // ../shared/data/README.md: 84 data + 16 position packets
  EXPECT_EQ(position_packets, 16U);
  EXPECT_GT(last, 1'000'000'000LL * kNsPerSecond / kNsPerSecond);
}

TEST(PcapReader, PortFilterKeepsOnlyThatPort) {
  const auto path = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(path);
  CaptureFilter filter;
  filter.port = 8308;
  PcapReader reader(path, filter);
  std::size_t n = 0;
  while (auto p = reader.next()) {
    EXPECT_EQ(p->destination_port, 8308);
    ++n;
  }
  EXPECT_EQ(n, 16U);
}

TEST(PcapReader, ReadsTcpSegmentsAndPcapng) {
  for (const char* name : {"gnss/bestpos-bestvel-psrdop2-sync.pcap", "gnss/corrimudata.pcap"}) {
    const auto path = kData / name;
    REQUIRE_DATA(path);
    PcapReader reader(path);
    std::size_t payload_bytes = 0;
    while (auto p = reader.next()) payload_bytes += p->payload.size();
    EXPECT_TRUE(reader.status().is_ok()) << name << ": " << reader.status().to_string();
    EXPECT_GT(payload_bytes, 1000U) << name;
    EXPECT_GT(reader.stats().tcp + reader.stats().udp, 0U) << name;
  }
}

TEST(PcapReader, MissingOrNonCaptureFileIsOneErrorNamingIt) {
  EXPECT_THROW(PcapReader("/nonexistent/x.pcap"), IoError);
  const auto path = std::filesystem::temp_directory_path() / "cooptraj_not_a_capture.pcap";
  std::ofstream(path) << "hello, this is not a capture file at all";
  try {
    PcapReader reader(path);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(PcapReader, TruncatedFileStopsWithAStatusAndKeepsWhatWasRead) {
  const auto path = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(path);
  const auto cut = std::filesystem::temp_directory_path() / "cooptraj_cut.pcap";
  {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    bytes.resize(bytes.size() / 2 + 7);  // mid-record
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  PcapReader reader(cut);
  std::size_t n = 0;
  while (reader.next()) ++n;
  EXPECT_GT(n, 10U);
  EXPECT_LT(n, 100U);
  EXPECT_FALSE(reader.status().is_ok());
  EXPECT_EQ(reader.stats().damaged_records, 0U);  // a cut file, not damage
  std::filesystem::remove(cut);
}

std::vector<char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {(std::istreambuf_iterator<char>(in)), {}};
}

void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

struct ReadResult {
  std::size_t packets = 0;
  CaptureStats stats;
  Status status;
};

ReadResult read_all(const std::filesystem::path& path) {
  PcapReader reader(path);
  ReadResult r;
  while (reader.next()) ++r.packets;
  r.stats = reader.stats();
  r.status = reader.status();
  return r;
}

TEST(PcapReader, ReadsOnPastAnyFlippedBitInARecordHeader) {
  // Every bit of three record headers flipped in turn (records of 16 + 1248 or 16 + 554 bytes):
  // at most the damaged record is lost, the skip is counted, reading never stops early.
  const auto path = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(path);
  const std::vector<char> original = read_bytes(path);
  const std::size_t total = read_all(path).packets;
  ASSERT_EQ(total, 100U);
  std::vector<std::size_t> header_offsets;
  for (std::size_t at = 24; at + 16 <= original.size();) {
    header_offsets.push_back(at);
    std::uint32_t captured = 0;
    std::memcpy(&captured, original.data() + at + 8, 4);
    at += 16 + captured;
  }
  ASSERT_EQ(header_offsets.size(), 100U);
  const auto damaged = std::filesystem::temp_directory_path() / "cooptraj_bitflip.pcap";
  for (const std::size_t record : {1U, 40U, 98U}) {
    for (int bit = 0; bit < 128; ++bit) {
      std::vector<char> bytes = original;
      bytes[header_offsets[record] + bit / 8] = static_cast<char>(bytes[header_offsets[record] + bit / 8] ^ (1 << (bit % 8)));
      write_bytes(damaged, bytes);
      const ReadResult r = read_all(damaged);
      SCOPED_TRACE("record " + std::to_string(record) + " bit " + std::to_string(bit));
      EXPECT_TRUE(r.status.is_ok()) << r.status.to_string();
      EXPECT_GE(r.packets, total - 1);
      if (r.packets < total) {
        EXPECT_EQ(r.stats.resyncs, 1U);
        EXPECT_EQ(r.stats.damaged_records, 1U);
        EXPECT_GT(r.stats.skipped_bytes, 0U);
      }
    }
  }
  std::filesystem::remove(damaged);
}

TEST(PcapReader, ReadsOnPastADamagedPcapngBlock) {
  const auto path = kData / "gnss/corrimudata.pcap";
  REQUIRE_DATA(path);
  const std::vector<char> original = read_bytes(path);
  const ReadResult whole = read_all(path);
  ASSERT_GT(whole.packets, 10U);
  // Walk the blocks; damage the leading length of a packet block in the middle.
  std::vector<std::size_t> blocks;
  for (std::size_t at = 0; at + 12 <= original.size();) {
    blocks.push_back(at);
    std::uint32_t length = 0;
    std::memcpy(&length, original.data() + at + 4, 4);
    ASSERT_GE(length, 12U);
    at += length;
  }
  ASSERT_GT(blocks.size(), 10U);
  const auto damaged = std::filesystem::temp_directory_path() / "cooptraj_damaged.pcapng";
  for (const std::uint8_t flip : {0x01, 0x04, 0x40, 0x80}) {
    std::vector<char> bytes = original;
    bytes[blocks[blocks.size() / 2] + 4 + 1] = static_cast<char>(bytes[blocks[blocks.size() / 2] + 4 + 1] ^ flip);
    write_bytes(damaged, bytes);
    const ReadResult r = read_all(damaged);
    SCOPED_TRACE("flip " + std::to_string(flip));
    EXPECT_TRUE(r.status.is_ok()) << r.status.to_string();
    EXPECT_GE(r.packets, whole.packets - 1);
    EXPECT_EQ(r.stats.resyncs, 1U);
    EXPECT_EQ(r.stats.damaged_records, 1U);
    EXPECT_GT(r.stats.skipped_bytes, 0U);
  }
  std::filesystem::remove(damaged);
}

TEST(PcapReader, PcapngStampBeyondInt64NanosecondsIsClampedInsteadOfOverflowing) {
  const auto path = kData / "gnss/corrimudata.pcap";
  REQUIRE_DATA(path);
  std::vector<char> bytes = read_bytes(path);
  const ReadResult whole = read_all(path);
  // The first enhanced packet block (type 6): its 64-bit tick count set to 2^64 - 1 (at microseconds: 1.8e22 ns).
  std::size_t epb = 0;
  for (std::size_t at = 0; at + 12 <= bytes.size();) {
    std::uint32_t type = 0, length = 0;
    std::memcpy(&type, bytes.data() + at, 4);
    std::memcpy(&length, bytes.data() + at + 4, 4);
    if (type == 6) {
      epb = at;
      break;
    }
    at += length;
  }
  ASSERT_GT(epb, 0U);
  for (std::size_t k = 12; k < 20; ++k) bytes[epb + k] = static_cast<char>(0xFF);
  const auto damaged = std::filesystem::temp_directory_path() / "cooptraj_huge_stamp.pcapng";
  write_bytes(damaged, bytes);
  PcapReader reader(damaged);
  std::size_t packets = 0, clamped = 0;
  while (auto p = reader.next()) {
    ++packets;
    if (p->stamp_ns == (std::int64_t{1} << 62)) ++clamped;
  }
  EXPECT_TRUE(reader.status().is_ok()) << reader.status().to_string();
  EXPECT_EQ(packets, whole.packets);
  EXPECT_EQ(clamped, 1U);
  std::filesystem::remove(damaged);
}

TEST(PcapReader, GarbageBetweenRecordsIsSkippedAndCounted) {
  const auto path = kData / "lidar/velodyne_vlp16.pcap";
  REQUIRE_DATA(path);
  std::vector<char> bytes = read_bytes(path);
  // 3000 random bytes inserted after the 50th record.
  std::size_t at = 24;
  for (int k = 0; k < 50; ++k) {
    std::uint32_t captured = 0;
    std::memcpy(&captured, bytes.data() + at + 8, 4);
    at += 16 + captured;
  }
  std::mt19937 rng(7);
  std::vector<char> junk(3000);
  for (char& c : junk) c = static_cast<char>(rng());
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), junk.begin(), junk.end());
  const auto damaged = std::filesystem::temp_directory_path() / "cooptraj_junk.pcap";
  write_bytes(damaged, bytes);
  const ReadResult r = read_all(damaged);
  EXPECT_TRUE(r.status.is_ok()) << r.status.to_string();
  EXPECT_EQ(r.packets, 100U);
  EXPECT_EQ(r.stats.resyncs, 1U);
  EXPECT_EQ(r.stats.skipped_bytes, 3000U);
  std::filesystem::remove(damaged);
}

std::vector<std::uint8_t> ethernet_udp(std::size_t payload_size) {
  std::vector<std::uint8_t> f(14 + 20 + 8 + payload_size, 0);
  f[12] = 0x08;  // IPv4
  std::uint8_t* ip = f.data() + 14;
  ip[0] = 0x45;
  const auto total = static_cast<std::uint16_t>(20 + 8 + payload_size);
  ip[2] = static_cast<std::uint8_t>(total >> 8);
  ip[3] = static_cast<std::uint8_t>(total);
  ip[9] = 17;
  std::uint8_t* udp = ip + 20;
  udp[2] = 0x09;  // port 2368
  udp[3] = 0x40;
  const auto len = static_cast<std::uint16_t>(8 + payload_size);
  udp[4] = static_cast<std::uint8_t>(len >> 8);
  udp[5] = static_cast<std::uint8_t>(len);
  for (std::size_t i = 0; i < payload_size; ++i) udp[8 + i] = static_cast<std::uint8_t>(i);
  return f;
}

TEST(ParseFrame, HandBuiltUdpFrame) {
  const auto f = ethernet_udp(10);
  CaptureStats stats;
  const auto p = parse_frame(1, f.data(), f.size(), 5, stats);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->destination_port, 2368);
  EXPECT_EQ(p->payload.size(), 10U);
  EXPECT_EQ(p->payload[9], 9);
}

TEST(ParseFrame, EveryTruncationAndRandomBytesAreCountedNeverACrash) {
  const auto f = ethernet_udp(40);
  CaptureStats stats;
  for (std::size_t n = 0; n < f.size(); ++n) EXPECT_FALSE(parse_frame(1, f.data(), n, 0, stats).has_value()) << n;
  EXPECT_EQ(stats.udp, 0U);
  std::mt19937 rng(3);
  std::vector<std::uint8_t> junk(200);
  for (int i = 0; i < 2000; ++i) {
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    for (const int link : {1, 101, 113, 276, 999}) (void)parse_frame(link, junk.data(), rng() % junk.size(), 0, stats);
  }
  SUCCEED();
}

TEST(ParseFrame, FragmentsAndOtherProtocolsAreSkippedAndCounted) {
  auto f = ethernet_udp(10);
  f[14 + 6] = 0x20;  // more fragments
  CaptureStats stats;
  EXPECT_FALSE(parse_frame(1, f.data(), f.size(), 0, stats).has_value());
  EXPECT_EQ(stats.skipped_fragment, 1U);
  f = ethernet_udp(10);
  f[14 + 9] = 1;  // ICMP
  EXPECT_FALSE(parse_frame(1, f.data(), f.size(), 0, stats).has_value());
  EXPECT_EQ(stats.skipped_other_protocol, 1U);
  f[12] = 0x86;  // IPv6 ether type
  f[13] = 0xDD;
  EXPECT_FALSE(parse_frame(1, f.data(), f.size(), 0, stats).has_value());
  EXPECT_EQ(stats.skipped_non_ip, 1U);
}

}  // namespace
}  // namespace cooptraj::capture
