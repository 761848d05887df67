// Simulated VLP-32C packets through the adapters: a pcap file written by
// PcapWriter and read back by PcapReader (and decoded), and live streaming
// with UdpPacketSink into UdpPacketSource on loopback.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>

#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/capture/pcap_writer.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar_io/udp_packet_sink.hpp"
#include "cooptraj/lidar_io/udp_packet_source.hpp"
#include "lidar_sim_test_support.hpp"

namespace cooptraj::sim {
namespace {

using testing::kRotationNs;
using testing::kT0;

SceneSnapshot small_scene() {
  SceneSnapshot s;
  s.time_ns = kT0;
  s.boxes.push_back(testing::standing_box(2, 12.0, 2.0, 0.2, 4.5, 1.8, 1.5));
  s.boxes.push_back(testing::standing_box(3, -25.0, -3.0, 0.0, 12.0, 2.5, 3.8, Surface::kMetal));
  return s;
}

TEST(LidarSimPcap, SimulatedRotationRoundTripsThroughPcapReader) {
  auto sim = testing::make_simulator();
  const auto out = sim.simulate(small_scene(), testing::roof_lidar(kT0), kT0, kT0 + kRotationNs, 1'500'000, 0);
  ASSERT_GT(out.packets.size(), 100U);
  const auto path =
      std::filesystem::temp_directory_path() / ("cooptraj_sim_lidar_" + std::to_string(::getpid()) + ".pcap");
  {
    capture::PcapWriter writer(path);
    for (const auto& p : out.packets) ASSERT_TRUE(writer.write_udp(p.true_send_ns + 50'000, p.bytes).is_ok());
    EXPECT_EQ(writer.stats().records, out.packets.size());
  }
  capture::PcapReader reader(path);
  lidar::DecoderConfig config;
  config.time_source = lidar::PacketTimeSource::kSensorTopOfHour;
  lidar::VelodyneDecoder decoder(config, lidar::default_calibration(lidar::VelodyneModel::kVlp32c));
  std::vector<lidar::LidarPoint> points;
  std::size_t i = 0;
  while (auto packet = reader.next()) {
    ASSERT_LT(i, out.packets.size());
    const SimulatedPacket& expected = out.packets[i];
    EXPECT_EQ(packet->stamp_ns, expected.true_send_ns + 50'000);  // nanosecond pcap keeps the stamp exactly
    EXPECT_EQ(packet->source_ip, (std::array<std::uint8_t, 4>{192, 168, 1, 201}));
    EXPECT_EQ(packet->destination_ip, (std::array<std::uint8_t, 4>{255, 255, 255, 255}));
    EXPECT_EQ(packet->source_port, 2368);
    EXPECT_EQ(packet->destination_port, 2368);
    ASSERT_EQ(packet->payload.size(), 1206U);
    EXPECT_TRUE(std::equal(packet->payload.begin(), packet->payload.end(), expected.bytes.begin()));
    ASSERT_TRUE(decoder.decode(packet->payload, packet->stamp_ns, points).is_ok());
    ++i;
  }
  EXPECT_TRUE(reader.status().is_ok()) << reader.status().to_string();
  EXPECT_EQ(i, out.packets.size());
  EXPECT_EQ(reader.stats().truncated + reader.stats().ip_length_mismatch, 0U);
  EXPECT_EQ(points.size(), out.stats.returns);
  // Sensor clock 1.5 ms ahead of true time: the decoded stamps say so.
  ASSERT_FALSE(points.empty());
  EXPECT_NEAR(static_cast<double>(points.front().stamp_ns - kT0), 1.5e6, 1000.0);
  std::filesystem::remove(path);
}

TEST(LidarSimUdp, StreamsSimulatedPacketsOverLoopback) {
  lidar_io::UdpSourceConfig source_config;
  source_config.bind_address = "127.0.0.1";
  source_config.port = 0;
  source_config.receive_buffer_bytes = 4 << 20;
  source_config.poll_timeout_ms = 500;
  lidar_io::UdpPacketSource source(source_config);
  ASSERT_NE(source.bound_port(), 0);

  lidar_io::UdpSinkConfig sink_config;
  sink_config.destination_address = "127.0.0.1";
  sink_config.destination_port = source.bound_port();
  sink_config.bind_address = "127.0.0.1";
  lidar_io::UdpPacketSink sink(sink_config);
  EXPECT_NE(sink.bound_port(), 0);
  EXPECT_NE(sink.describe().find(std::to_string(source.bound_port())), std::string::npos);

  auto sim = testing::make_simulator();
  const auto out = sim.simulate(small_scene(), testing::roof_lidar(kT0), kT0, kT0 + 20'000'000, 0, 0);
  ASSERT_GE(out.packets.size(), 30U);
  for (const auto& p : out.packets) ASSERT_TRUE(sink.send(p.bytes).is_ok());
  EXPECT_EQ(sink.stats().datagrams, out.packets.size());
  EXPECT_EQ(sink.stats().bytes, out.packets.size() * 1206U);

  std::size_t received = 0;
  for (int attempt = 0; attempt < 200 && received < out.packets.size(); ++attempt) {
    if (auto p = source.next()) {
      ASSERT_EQ(p->bytes.size(), 1206U);
      EXPECT_TRUE(std::equal(p->bytes.begin(), p->bytes.end(), out.packets[received].bytes.begin())) << received;
      ++received;
    }
  }
  EXPECT_EQ(received, out.packets.size());
  EXPECT_EQ(source.stats().dropped, 0U);
}

TEST(LidarSimUdp, SinkKeepsSendingWhenNobodyListensAndNamesBadAddresses) {
  lidar_io::UdpSinkConfig config;
  config.destination_address = "127.0.0.1";
  config.destination_port = 9;  // discard; nothing bound here in the test
  lidar_io::UdpPacketSink sink(config);
  const std::vector<std::uint8_t> payload(1206, 0x55);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(sink.send(payload).is_ok());
  EXPECT_EQ(sink.stats().errors, 0U);

  config.destination_address = "not-an-address";
  try {
    lidar_io::UdpPacketSink bad(config);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not-an-address"), std::string::npos) << e.what();
  }
  // Oversized datagram: refused, counted, not thrown.
  lidar_io::UdpSinkConfig ok_config;
  lidar_io::UdpPacketSink sink2(ok_config);
  const std::vector<std::uint8_t> huge(70'000, 1);
  EXPECT_FALSE(sink2.send(huge).is_ok());
  EXPECT_EQ(sink2.stats().errors, 1U);
}

}  // namespace
}  // namespace cooptraj::sim
