// Real receiver captures from ../shared/data (see its README for provenance).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/gnss_io/pcap_source.hpp"
#include "cooptraj/gnss_io/rosbag_reader.hpp"

namespace cooptraj::gnss_io {
namespace {

std::filesystem::path shared(const char* rel) { return std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / rel; }

struct Decoded {
  gnss::DecodeStats stats;
  std::vector<gnss::GnssSample> samples;
  TcpReassemblyStats tcp;
  std::size_t streams = 0;
};

Decoded decode_capture(const std::filesystem::path& path) {
  PcapByteSource source(path);
  std::map<std::uint32_t, gnss::StreamDecoder> decoders;
  Decoded d;
  ByteChunk chunk;
  while (!source.at_end()) {
    if (!source.read(chunk, 0)) continue;
    decoders[chunk.stream_id].push(chunk.bytes, chunk.has_receive_time, chunk.receive_stamp_ns, d.samples);
  }
  for (auto& [id, dec] : decoders) {
    dec.finish(&d.samples);
    d.stats.merge(dec.stats());
  }
  d.tcp = source.tcp_stats();
  d.streams = decoders.size();
  EXPECT_TRUE(source.capture_status().is_ok()) << source.capture_status().to_string();
  return d;
}

#define SKIP_IF_MISSING(p) \
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data missing: " << (p)

TEST(NovatelCaptures, UdpAsciiBestposGgaRmcTime) {
  const auto path = shared("gnss/gpgga-gprmc-bestpos.pcap");
  SKIP_IF_MISSING(path);
  const Decoded d = decode_capture(path);
  EXPECT_EQ(d.stats.by_message.at("BESTPOS"), 40U);
  EXPECT_EQ(d.stats.by_message.at("GGA"), 40U);
  EXPECT_EQ(d.stats.by_message.at("RMC"), 40U);
  EXPECT_EQ(d.stats.by_message.at("TIME"), 2U);
  EXPECT_EQ(d.stats.bad_checksum, 0U);
  EXPECT_EQ(d.stats.malformed, 0U);
  EXPECT_EQ(d.stats.clock_jumps, 0U);
  // GPS time converted with 18 leap seconds lands within 50 ms of the capture clock.
  int compared = 0;
  for (const auto& s : d.samples) {
    if (s.message != "BESTPOS") continue;
    ASSERT_TRUE(s.has_sensor_time);
    EXPECT_LT(std::llabs(s.sensor_stamp_ns - s.receive_stamp_ns), 50 * kNsPerMs);
    EXPECT_NEAR(s.latitude_deg, 29.4439, 1e-3);
    ++compared;
  }
  EXPECT_EQ(compared, 40);
  // BESTPOS and the GGA of the same epoch agree (GGA rounds to 1e-4 minute = 0.2 m).
  const auto& bestpos = d.samples[0];
  for (const auto& s : d.samples) {
    if (s.message == "GGA" && s.has_sensor_time && s.sensor_stamp_ns == bestpos.sensor_stamp_ns) {
      EXPECT_NEAR(s.latitude_deg, bestpos.latitude_deg, 2e-6);
      EXPECT_NEAR(s.altitude_msl_m, bestpos.altitude_msl_m, 0.01);
    }
  }
}

TEST(NovatelCaptures, TcpBinaryBestposBestvelWithRetransmissions) {
  const auto path = shared("gnss/bestpos-bestvel-psrdop2-sync.pcap");
  SKIP_IF_MISSING(path);
  const Decoded d = decode_capture(path);
  EXPECT_EQ(d.stats.by_message.at("BESTPOS"), 33U);
  EXPECT_EQ(d.stats.by_message.at("BESTVEL"), 33U);
  EXPECT_EQ(d.stats.unsupported_by_message.at("PSRDOP2"), 33U);
  EXPECT_EQ(d.stats.bad_checksum, 0U);
  EXPECT_EQ(d.stats.truncated, 0U);
  EXPECT_EQ(d.tcp.duplicate_bytes, 600U);  // ten retransmitted 60-byte PSRDOP2 logs dropped
  EXPECT_EQ(d.tcp.gaps, 0U);
  EXPECT_EQ(d.stats.clock_jumps, 0U);
  for (const auto& s : d.samples) {
    if (s.message != "BESTVEL") continue;
    EXPECT_LT(std::hypot(s.velocity_east_mps, s.velocity_north_mps), 0.5);  // a parked receiver
    EXPECT_EQ(s.fix_quality, FixQuality::kSingle);
  }
}

TEST(NovatelCaptures, PcapngTcpInsLogs) {
  const auto path = shared("gnss/corrimudata.pcap");
  SKIP_IF_MISSING(path);
  const Decoded d = decode_capture(path);
  EXPECT_EQ(d.stats.by_message.at("INSPVAX"), 28U);
  EXPECT_EQ(d.stats.by_message.at("BESTPOS"), 28U);
  EXPECT_EQ(d.stats.by_message.at("CORRIMUDATA"), 29U);
  EXPECT_EQ(d.stats.by_message.at("INSCOV"), 2U);
  EXPECT_EQ(d.stats.by_message.at("TIME"), 2U);
  EXPECT_EQ(d.stats.bad_checksum, 0U);
  EXPECT_EQ(d.stats.malformed + d.stats.truncated, 0U);
  // INSPVAX and BESTPOS of the same epoch describe the same place (< 1 m apart).
  const gnss::GnssSample* ins = nullptr;
  for (const auto& s : d.samples) {
    if (s.message == "INSPVAX") ins = &s;
    if (s.message == "BESTPOS" && ins) {
      EXPECT_NEAR((s.latitude_deg - ins->latitude_deg) * 111e3, 0.0, 1.0);
      EXPECT_NEAR(s.height_m, ins->height_m, 1.0);
      break;
    }
  }
  ASSERT_NE(ins, nullptr);
  EXPECT_TRUE(ins->has(gnss::content::kAttitude));
  EXPECT_LT(std::abs(ins->roll_rad), 0.1);  // a level vehicle
}

TEST(Rosbag1, RobotLocalizationBagHas989NavSatFix) {
  const auto path = shared("rosbag1/robot_localization_test1.bag");
  SKIP_IF_MISSING(path);
  RosbagGnssReader reader(path);
  std::size_t fixes = 0, imu = 0;
  TimestampNs last = 0;
  while (auto s = reader.next()) {
    if (s->message == "NavSatFix") {
      ++fixes;
      EXPECT_NEAR(s->latitude_deg, 42.37, 0.1);  // Cambridge, MA
      EXPECT_NEAR(s->longitude_deg, -71.15, 0.1);
      EXPECT_TRUE(s->has_sensor_time);
      EXPECT_GE(s->receive_stamp_ns, last);
      last = s->receive_stamp_ns;
    } else {
      ++imu;
    }
  }
  EXPECT_EQ(fixes, 989U);
  EXPECT_EQ(reader.stats().navsatfix, 989U);
  EXPECT_GT(imu, 0U);
  EXPECT_EQ(reader.stats().malformed, 0U);
}

TEST(Rosbag1, NotABagIsAnIoError) {
  const auto path = shared("gnss/corrimudata.pcap");
  SKIP_IF_MISSING(path);
  EXPECT_FALSE(is_rosbag1(path));
  EXPECT_THROW(RosbagGnssReader{path}, IoError);
}

TEST(PcapByteSource, NotACaptureIsAnIoError) {
  const auto path = shared("gnss/nmea/nmea-rtk.log");
  SKIP_IF_MISSING(path);
  EXPECT_THROW(PcapByteSource{path}, IoError);
}

}  // namespace
}  // namespace cooptraj::gnss_io
