// Packet sources and readers: UDP over loopback, pcap replay pacing, rosbag2
// VelodyneScan, ROS 1 PointCloud2 bags, file helpers.

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "cooptraj/lidar_io/rosbag1_pointcloud.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "cooptraj/lidar_io/udp_packet_source.hpp"
#include "lidar_test_support.hpp"
#include "ros1_bag_writer.hpp"

namespace cooptraj::lidar_io {
namespace {

using lidar::testing::shared_data;

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(COOPTRAJ_BINARY_DIR) / "test_scratch" / "lidar" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(UdpPacketSource, ReceivesDatagramsOverLoopback) {
  UdpSourceConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;  // any free port
  config.receive_buffer_bytes = 1 << 20;
  config.poll_timeout_ms = 500;
  config.max_datagram_bytes = 1500;
  UdpPacketSource source(config);
  ASSERT_NE(source.bound_port(), 0);
  EXPECT_GT(source.receive_buffer_bytes(), 0);

  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(tx, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(source.bound_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto packet = lidar::testing::make_packet(0, 20, 2500, 9, 0, 0x37, 0x28);
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(::sendto(tx, packet.data(), packet.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)),
              static_cast<ssize_t>(packet.size()));
  }
  const std::vector<std::uint8_t> oversized(1800, 0xAB);
  ASSERT_GT(::sendto(tx, oversized.data(), oversized.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)), 0);
  ::close(tx);

  std::size_t received = 0;
  for (int attempt = 0; attempt < 20 && received < 5; ++attempt) {
    if (auto p = source.next()) {
      EXPECT_EQ(p->bytes, packet);
      EXPECT_GT(p->stamp_ns, 0);
      ++received;
    }
  }
  EXPECT_EQ(received, 5U);
  for (int attempt = 0; attempt < 5 && source.stats().truncated == 0; ++attempt) (void)source.next();
  EXPECT_EQ(source.stats().truncated, 1U);
  EXPECT_EQ(source.stats().packets, 5U);
  EXPECT_EQ(source.stats().dropped, 0U);
  EXPECT_FALSE(source.next().has_value());  // nothing more: times out
}

TEST(UdpPacketSource, ThrowsNamingTheAddressWhenBindFails) {
  UdpSourceConfig config;
  config.bind_address = "not-an-address";
  try {
    UdpPacketSource source(config);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not-an-address"), std::string::npos);
  }
}

TEST(PcapPacketSource, ReplaysAsFastAsPossibleOrPaced) {
  const auto path = shared_data("lidar/velodyne_example.pcap");
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data missing: " << path;
  }
  PcapPacketSource fast(path, {});
  TimestampNs first = 0, last = 0;
  std::size_t n = 0;
  while (auto p = fast.next()) {
    if (n == 0) first = p->stamp_ns;
    last = p->stamp_ns;
    EXPECT_EQ(p->bytes.size(), 1206U);
    ++n;
  }
  EXPECT_TRUE(fast.finished());
  EXPECT_EQ(n, 84U);
  const double recorded_s = static_cast<double>(last - first) * 1e-9;
  ASSERT_GT(recorded_s, 0.05);

  PcapSourceConfig paced_config;
  paced_config.real_time = true;
  paced_config.speed = 2.0;
  PcapPacketSource paced(path, paced_config);
  const auto t0 = std::chrono::steady_clock::now();
  while (paced.next()) {
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(elapsed_s, 0.95 * recorded_s / 2.0);
  EXPECT_LT(elapsed_s, recorded_s / 2.0 + 1.0);
}

TEST(PcapPacketSource, ReadsOnPastACorruptRecordAndCountsIt) {
  const auto path = shared_data("lidar/velodyne_example.pcap");
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data missing: " << path;
  }
  PcapPacketSource whole(path, {});
  while (whole.next()) {
  }
  EXPECT_EQ(whole.end_reason(), "");  // the file ended normally
  EXPECT_EQ(whole.stats().damaged_records, 0U);

  // Record 40's captured length overwritten with garbage (each record: 16-byte header + 1248-byte frame).
  const auto dir = scratch_dir("pcap_corrupt");
  std::filesystem::copy_file(path, dir / "corrupt.pcap", std::filesystem::copy_options::overwrite_existing);
  {
    std::fstream f(dir / "corrupt.pcap", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(24 + 40 * (16 + 1248) + 8);
    const char garbage[4] = {'\xff', '\xff', '\xff', '\x7f'};
    f.write(garbage, 4);
  }
  PcapPacketSource corrupt(dir / "corrupt.pcap", {});
  std::size_t n = 0;
  while (corrupt.next()) ++n;
  EXPECT_EQ(n, 83U);  // all but the damaged one
  EXPECT_TRUE(corrupt.finished());
  EXPECT_EQ(corrupt.end_reason(), "");
  EXPECT_EQ(corrupt.stats().errors, 0U);
  EXPECT_EQ(corrupt.stats().damaged_records, 1U);
  EXPECT_EQ(corrupt.stats().skipped_bytes, 16U + 1248U);

  // Cut inside the last record: the end of the data, said by end_reason().
  std::filesystem::resize_file(dir / "corrupt.pcap", std::filesystem::file_size(dir / "corrupt.pcap") - 100);
  PcapPacketSource cut(dir / "corrupt.pcap", {});
  while (cut.next()) {
  }
  EXPECT_NE(cut.end_reason(), "");
  EXPECT_EQ(cut.stats().errors, 1U);
}

TEST(PcapPacketSource, ThrowsNamingANonCaptureFile) {
  const auto dir = scratch_dir("pcap_bad");
  std::ofstream(dir / "x.pcap") << "this is not a capture";
  EXPECT_THROW(PcapPacketSource(dir / "x.pcap", {}), IoError);
}

TEST(Rosbag2VelodyneReader, ReadsEveryScanOfTheNebulaBag) {
  const auto bag = shared_data("lidar/vlp32c_nebula");
  if (!std::filesystem::exists(bag)) {
    GTEST_SKIP() << "shared data missing: " << bag;
  }
  ASSERT_TRUE(is_rosbag2(bag));
  Rosbag2VelodyneReader reader(bag);
  std::size_t scans = 0, packets = 0;
  while (auto scan = reader.next()) {
    ++scans;
    packets += scan->packets.size();
    EXPECT_EQ(scan->frame_id, "velodyne_front");
    for (const auto& p : scan->packets) {
      ASSERT_EQ(p.data.size(), 1206U);
      EXPECT_EQ(p.data[1205], 0x28);  // VLP-32C
    }
  }
  EXPECT_EQ(scans, 5U);
  EXPECT_EQ(packets, 379U);
  EXPECT_EQ(reader.stats().bad_messages, 0U);
  ASSERT_EQ(reader.topics().size(), 1U);
  EXPECT_EQ(reader.topics()[0], "/sensing/lidar/front/velodyne_packets");
  // Also one .db3 directly, and a topic filter that matches nothing.
  Rosbag2PacketSource source(bag / "1713492677464078412_0.db3");
  std::size_t n = 0;
  while (source.next()) ++n;
  EXPECT_EQ(n, 379U);
  EXPECT_THROW(Rosbag2VelodyneReader(bag, "/no/such/topic"), IoError);
}

TEST(Rosbag2VelodyneReader, ThrowsNamingACorruptDatabase) {
  const auto dir = scratch_dir("rosbag2_bad");
  std::ofstream(dir / "bad_0.db3") << "garbage garbage garbage";
  try {
    Rosbag2VelodyneReader reader(dir);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_0.db3"), std::string::npos);
  }
}

TEST(Rosbag1PointCloudReader, ReadsPointCloud2WrittenByPythonRosbag) {
  const auto dir = scratch_dir("rosbag1");
  const auto bag = dir / "clouds.bag";
  // python3-rosbag without sensor_msgs: a hand-serialised PointCloud2 with the real type md5.
  const bool written = cooptraj::testing::write_ros1_bag_with_python(dir, bag, R"(def cloud(k):
    fields = [('x', 0, 7), ('y', 4, 7), ('z', 8, 7), ('intensity', 12, 7), ('ring', 16, 4), ('time', 18, 7)]
    data = b''.join(struct.pack('<ffffHf', i + k, -i, 0.5 * i, 10.0 * i, i, 0.001 * i) for i in range(4))
    body = struct.pack('<III', k, 1700000000 + k, 500000000) + s('lidar') + struct.pack('<II', 1, 4)
    body += struct.pack('<I', len(fields)) + b''.join(s(n) + struct.pack('<IBI', o, t, 1) for n, o, t in fields)
    body += struct.pack('<BII', 0, 22, 88) + struct.pack('<I', len(data)) + data + struct.pack('<B', 1)
    return Raw('sensor_msgs/PointCloud2', '1158d486dd51d683ce2f1be655c3c181', body)
bag = rosbag.Bag(sys.argv[1], 'w', compression='bz2')
for k in range(3):
    bag.write('/points', cloud(k), genpy.Time(1700000000 + k, 500000000))
bag.write('/other', Raw('std_msgs/String', '992ce8a1687cec8c8bd883ec73ca41d1', s('hello')), genpy.Time(1700000000))
bag.close()
)");
  if (!written) {
    GTEST_SKIP() << "python3-rosbag could not write a test bag (see " << (dir / "log.txt") << ")";
  }
  ASSERT_TRUE(is_rosbag1(bag));
  Rosbag1PointCloudReader reader(bag);
  EXPECT_EQ(reader.size(), 3U);
  std::size_t k = 0;
  while (auto c = reader.next()) {
    EXPECT_EQ(c->topic, "/points");
    ASSERT_EQ(c->cloud.points.size(), 4U);
    EXPECT_EQ(c->cloud.stamp_ns, (1'700'000'000LL + static_cast<long long>(k)) * 1'000'000'000LL + 500'000'000LL);
    const auto& p = c->cloud.points[3];
    EXPECT_FLOAT_EQ(p.x_m, 3.0F + static_cast<float>(k));
    EXPECT_FLOAT_EQ(p.y_m, -3.0F);
    EXPECT_FLOAT_EQ(p.z_m, 1.5F);
    EXPECT_FLOAT_EQ(p.intensity, 30.0F);
    EXPECT_EQ(p.ring, 3);
    EXPECT_NEAR(static_cast<double>(p.stamp_ns - c->cloud.stamp_ns), 3e6, 1e3);
    ++k;
  }
  EXPECT_EQ(k, 3U);
  EXPECT_EQ(reader.stats().bad_messages, 0U);
}

TEST(Rosbag1PointCloudReader, OpensSharedBz2BagWithoutClouds) {
  const auto bag = shared_data("rosbag1/robot_localization_test1.bag");
  if (!std::filesystem::exists(bag)) {
    GTEST_SKIP() << "shared data missing: " << bag;
  }
  ASSERT_TRUE(is_rosbag1(bag));
  Rosbag1PointCloudReader reader(bag);
  EXPECT_EQ(reader.size(), 0U);
  EXPECT_FALSE(reader.next().has_value());
  EXPECT_FALSE(is_rosbag1(shared_data("lidar/velodyne_example.pcap")));
}

TEST(CloudFiles, WritesAndReadsPcdAndKittiFiles) {
  const auto dir = scratch_dir("files");
  lidar::PointCloud c;
  c.stamp_ns = 42;
  lidar::LidarPoint p;
  p.x_m = 1.5F;
  p.y_m = -2.0F;
  p.z_m = 0.25F;
  p.intensity = 51.0F;
  p.stamp_ns = 42;
  c.points.push_back(p);
  write_pcd_file(dir / "a.pcd", c, lidar::PcdEncoding::kBinary);
  EXPECT_EQ(read_pcd_file(dir / "a.pcd").points.at(0).x_m, 1.5F);
  write_kitti_bin_file(dir / "a.bin", c);
  EXPECT_EQ(std::filesystem::file_size(dir / "a.bin"), 16U);
  EXPECT_NEAR(read_kitti_bin_file(dir / "a.bin").points.at(0).intensity, 51.0F, 1e-3);
  EXPECT_THROW(read_pcd_file(dir / "missing.pcd"), IoError);
  std::ofstream(dir / "short.bin") << "12345";
  EXPECT_THROW(read_kitti_bin_file(dir / "short.bin"), IoError);
}

TEST(MemoryPacketSource, HandsOutPacketsInOrder) {
  MemoryPacketSource source({RawPacket{1, {1, 2}}, RawPacket{2, {3}}});
  EXPECT_EQ(source.next()->stamp_ns, 1);
  EXPECT_EQ(source.next()->bytes, std::vector<std::uint8_t>{3});
  EXPECT_TRUE(source.finished());
  EXPECT_FALSE(source.next().has_value());
  EXPECT_EQ(source.stats().bytes, 3U);
}

TEST(ClockJumpDetector, FlagsBackwardAndLargeForwardSteps) {
  ClockJumpDetector d(1'000'000'000);
  EXPECT_FALSE(d.check(10));
  EXPECT_FALSE(d.check(20));
  EXPECT_TRUE(d.check(5));
  EXPECT_TRUE(d.check(5 + 2'000'000'000));
}

}  // namespace
}  // namespace cooptraj::lidar_io
