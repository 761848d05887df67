// SensorRecorder -> bag -> BagByteSource / BagCanBus / lidar_io::Rosbag2PacketSource:
// what is recorded comes back exactly (bytes, stamps, stream ids, sensor stamps,
// order), across split files and from three recording threads at once; bad
// input and a full disk are counted / reported, never crash.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "cooptraj/sensor_bag/bag_sources.hpp"
#include "cooptraj/sensor_bag/raw_messages.hpp"
#include "cooptraj/sensor_bag/sensor_recorder.hpp"

namespace cooptraj::sensor_bag {
namespace {

namespace fs = std::filesystem;

constexpr TimestampNs kStart = 1'700'000'000'000'000'000;

/// A fresh directory under /tmp named after the test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("cooptraj_sensor_bag_" + std::to_string(::getpid())) /
            (std::string(info->test_suite_name()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_.parent_path(), ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

SensorRecorderConfig config_for(const fs::path& dir, const std::string& prefix = "/cav1") {
  SensorRecorderConfig c;
  c.directory = dir;
  c.topic_prefix = prefix;
  return c;
}

lidar_io::RawPacket make_packet(std::mt19937& rng, TimestampNs stamp_ns, std::size_t size = kVelodynePacketBytes) {
  lidar_io::RawPacket p;
  p.stamp_ns = stamp_ns;
  p.bytes.resize(size);
  for (auto& b : p.bytes) b = static_cast<std::uint8_t>(rng());
  return p;
}

gnss_io::ByteChunk make_chunk(std::mt19937& rng, TimestampNs stamp_ns, std::uint32_t stream_id, bool has_time = true) {
  gnss_io::ByteChunk c;
  c.bytes.resize(1 + rng() % 200);
  for (auto& b : c.bytes) b = static_cast<std::uint8_t>(rng());
  c.has_receive_time = has_time;
  c.receive_stamp_ns = has_time ? stamp_ns : 0;
  c.stream_id = stream_id;
  return c;
}

can::CanFrame make_frame(std::mt19937& rng, TimestampNs stamp_ns, int i) {
  can::CanFrame f;
  f.extended = i % 3 == 0;
  f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? can::kMaxExtendedId : can::kMaxStandardId);
  f.len = static_cast<std::uint8_t>(i % 9);
  for (std::size_t k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
  f.interface = i % 2 == 0 ? "can0" : "can1";
  f.receive_stamp_ns = stamp_ns;
  if (i % 4 == 1) f.sensor_stamp_ns = 5'000'000'000 + i;  // device clock
  return f;
}

std::vector<gnss_io::ByteChunk> read_all(BagByteSource& source) {
  std::vector<gnss_io::ByteChunk> out;
  gnss_io::ByteChunk c;
  while (!source.at_end()) {
    if (!source.read(c, 0)) break;
    out.push_back(c);
  }
  EXPECT_EQ(source.read(c, 0).code(), StatusCode::kUnavailable);
  return out;
}

std::vector<can::CanFrame> read_all(BagCanBus& bus) {
  std::vector<can::CanFrame> out;
  while (!bus.at_end()) {
    Result<can::CanFrame> f = bus.receive(0);
    if (!f) break;
    out.push_back(*f);
  }
  EXPECT_EQ(bus.receive(0).status().code(), StatusCode::kUnavailable);
  return out;
}

std::vector<lidar_io::RawPacket> read_all(lidar_io::PacketSource& source) {
  std::vector<lidar_io::RawPacket> out;
  while (auto p = source.next()) out.push_back(std::move(*p));
  EXPECT_TRUE(source.finished());
  return out;
}

void expect_same_chunks(const std::vector<gnss_io::ByteChunk>& got, const std::vector<gnss_io::ByteChunk>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].bytes, want[i].bytes) << i;
    EXPECT_EQ(got[i].has_receive_time, want[i].has_receive_time) << i;
    EXPECT_EQ(got[i].receive_stamp_ns, want[i].receive_stamp_ns) << i;
    EXPECT_EQ(got[i].stream_id, want[i].stream_id) << i;
  }
}

std::size_t count_db3(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".db3";
  return n;
}

TEST(SensorRecorder, TopicsAreNamedUnderThePrefixWithTheirRosTypes) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "bag";
  std::mt19937 rng(1);
  {
    SensorRecorder recorder(config_for(dir, "cav1/"));
    EXPECT_EQ(recorder.lidar_topic(), "/cav1/velodyne_packets");
    EXPECT_EQ(recorder.gnss_topic(), "/cav1/gnss/raw");
    EXPECT_EQ(recorder.can_topic(), "/cav1/can/frames");
    ASSERT_TRUE(recorder.add_gnss_chunk(make_chunk(rng, kStart, 0), 0));
    ASSERT_TRUE(recorder.add_can_frame(make_frame(rng, kStart + 1, 0)));
    ASSERT_TRUE(recorder.add_lidar_packet(make_packet(rng, kStart + 2)));
    ASSERT_TRUE(recorder.end_scan(kStart + 2));
    ASSERT_TRUE(recorder.close());
  }
  bag::BagReader reader(dir);
  EXPECT_TRUE(reader.problems().empty()) << reader.problems().front();
  std::map<std::string, std::string> types;
  for (const auto& t : reader.metadata().topics_with_message_count) types[t.topic.name] = t.topic.type;
  EXPECT_EQ(types["/cav1/velodyne_packets"], "velodyne_msgs/msg/VelodyneScan");
  EXPECT_EQ(types["/cav1/gnss/raw"], "cooptraj_msgs/msg/RawBytes");
  EXPECT_EQ(types["/cav1/can/frames"], "can_msgs/msg/Frame");
  EXPECT_EQ(types.size(), 3u);
  EXPECT_THROW(SensorRecorder(config_for(tmp.path() / "bad", "/cav 1")), ConfigError);
  EXPECT_FALSE(fs::exists(tmp.path() / "bad")) << "a config error leaves no directory behind";
}

TEST(SensorRecorder, TopicsAreRegisteredAtTheirFirstMessageOnly) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "bag";
  std::mt19937 rng(2);
  {
    SensorRecorder recorder(config_for(dir, ""));
    EXPECT_EQ(recorder.can_topic(), "/can/frames");
    ASSERT_TRUE(recorder.add_can_frame(make_frame(rng, kStart, 0)));
  }
  bag::BagReader reader(dir);
  ASSERT_EQ(reader.metadata().topics_with_message_count.size(), 1u);
  EXPECT_EQ(reader.metadata().topics_with_message_count[0].topic.name, "/can/frames");
  EXPECT_THROW(BagByteSource(dir, ""), IoError);
}

TEST(SensorRecorder, ExistingNonEmptyDirectoryThrowsNamingIt) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "occupied";
  fs::create_directories(dir);
  { std::ofstream(dir / "something.txt") << "x"; }
  try {
    SensorRecorder recorder(config_for(dir));
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
}

TEST(SensorRecorder, GnssChunksComeBackExactlyThroughBagByteSource) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "gnss";
  std::mt19937 rng(3);
  std::vector<gnss_io::ByteChunk> chunks;
  std::vector<TimestampNs> bag_stamps;
  {
    SensorRecorder recorder(config_for(dir));
    for (int i = 0; i < 200; ++i) {
      const TimestampNs t = kStart + i * 5'000'000;
      const bool has_time = i % 10 != 3;
      chunks.push_back(make_chunk(rng, t, static_cast<std::uint32_t>(i % 3 == 0 ? 0 : 7 + i % 2), has_time));
      ASSERT_TRUE(recorder.add_gnss_chunk(chunks.back(), t + 1));
      bag_stamps.push_back(has_time ? t : t + 1);
    }
    gnss_io::ByteChunk empty;
    EXPECT_EQ(recorder.add_gnss_chunk(empty, kStart).code(), StatusCode::kInvalidArgument);
    const SensorRecorderStats s = recorder.stats();
    EXPECT_EQ(s.gnss_chunks, 200u);
    EXPECT_EQ(s.gnss_not_recordable, 1u);
    std::uint64_t bytes = 0;
    for (const auto& c : chunks) bytes += c.bytes.size();
    EXPECT_EQ(s.gnss_bytes, bytes);
    EXPECT_TRUE(s.first_error.is_ok());
  }
  BagByteSource source(dir);
  EXPECT_EQ(source.topic(), "/cav1/gnss/raw");
  expect_same_chunks(read_all(source), chunks);
  EXPECT_EQ(source.problems(), 0u);
  EXPECT_EQ(source.chunks(), 200u);
  EXPECT_TRUE(source.at_end());

  // The bag timestamp is the receive stamp, or the fallback when the chunk has none.
  bag::BagReader reader(dir);
  auto cursor = reader.messages();
  bag::StoredMessage m;
  std::size_t i = 0;
  while (cursor.next(m).value()) {
    ASSERT_LT(i, bag_stamps.size());
    EXPECT_EQ(m.receive_stamp_ns, bag_stamps[i]) << i;
    ++i;
  }
  EXPECT_EQ(i, chunks.size());
}

TEST(SensorRecorder, CanFramesComeBackExactlyThroughBagCanBus) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "can";
  std::mt19937 rng(4);
  std::vector<can::CanFrame> frames;
  {
    SensorRecorder recorder(config_for(dir));
    for (int i = 0; i < 300; ++i) {
      frames.push_back(make_frame(rng, kStart + i * 1'000'000, i));
      ASSERT_TRUE(recorder.add_can_frame(frames.back())) << i;
    }
    can::CanFrame remote;
    remote.id = 0x321;
    remote.remote = true;
    remote.len = 2;
    remote.interface = "can0";
    remote.receive_stamp_ns = kStart + 400'000'000;
    can::CanFrame error;
    error.id = 0x10;
    error.error = true;
    error.len = 8;
    error.data[3] = 0x80;
    error.interface = "can1";
    error.receive_stamp_ns = kStart + 401'000'000;
    ASSERT_TRUE(recorder.add_can_frame(remote));
    ASSERT_TRUE(recorder.add_can_frame(error));
    frames.push_back(remote);
    frames.push_back(error);
    can::CanFrame fd = make_frame(rng, kStart + 402'000'000, 8);
    fd.fd = true;
    fd.len = 64;
    EXPECT_EQ(recorder.add_can_frame(fd).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(recorder.stats().can_frames, 302u);
    EXPECT_EQ(recorder.stats().can_not_recordable, 1u);
  }
  BagCanBus bus(dir);
  EXPECT_EQ(bus.topic(), "/cav1/can/frames");
  const std::vector<can::CanFrame> got = read_all(bus);
  ASSERT_EQ(got.size(), frames.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], frames[i]) << i;
  EXPECT_EQ(bus.counters().frames, frames.size());
  EXPECT_EQ(bus.counters().error_frames, 1u);
  EXPECT_EQ(bus.counters().rejected, 0u);
  EXPECT_EQ(bus.send(frames[0]).code(), StatusCode::kUnavailable);
  EXPECT_NE(bus.name().find(dir.string()), std::string::npos);

  // The sensor stamp is in the bag's source-timestamp side table.
  bag::BagReader reader(dir);
  auto cursor = reader.messages();
  bag::StoredMessage m;
  ASSERT_TRUE(cursor.next(m).value());
  ASSERT_TRUE(cursor.next(m).value());
  EXPECT_EQ(m.source_stamp_ns, *frames[1].sensor_stamp_ns);
  EXPECT_EQ(m.receive_stamp_ns, frames[1].receive_stamp_ns);
  EXPECT_EQ(parse_can_frame_cdr(m.cdr).value().header.stamp_ns, *frames[1].sensor_stamp_ns);
}

TEST(SensorRecorder, LidarPacketsComeBackInOrderThroughRosbag2PacketSource) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "lidar";
  std::mt19937 rng(5);
  std::vector<lidar_io::RawPacket> packets;
  std::vector<TimestampNs> scan_stamps;
  SensorRecorderConfig config = config_for(dir);
  config.max_packets_per_scan = 100;
  {
    SensorRecorder recorder(config);
    TimestampNs t = kStart;
    for (int scan = 0; scan < 6; ++scan) {
      const int n = scan == 5 ? 250 : 60 + scan;  // the last one overflows: written in parts of 100
      for (int i = 0; i < n; ++i) {
        t += 553'000;  // ~1808 packets/s
        packets.push_back(make_packet(rng, t));
        ASSERT_TRUE(recorder.add_lidar_packet(packets.back()));
        if (i % 50 == 7) {  // a non-data datagram (e.g. 512-byte position packet) is not recordable
          EXPECT_EQ(recorder.add_lidar_packet(make_packet(rng, t, 512)).code(), StatusCode::kInvalidArgument);
        }
      }
      if (scan < 5) {
        ASSERT_TRUE(recorder.end_scan(t - 1000));
        scan_stamps.push_back(t - 1000);
      }
    }
    // 250 packets: two automatic scans of 100 and 50 left for close().
    const SensorRecorderStats s = recorder.stats();
    EXPECT_EQ(s.lidar_scans, 7u);
    EXPECT_EQ(s.lidar_packets, packets.size() - 50);
    ASSERT_TRUE(recorder.close());
    EXPECT_EQ(recorder.stats().lidar_scans, 8u);
    EXPECT_EQ(recorder.stats().lidar_packets, packets.size());
    EXPECT_EQ(recorder.stats().lidar_not_recordable, 2u * 5 + 5);
    EXPECT_EQ(recorder.add_lidar_packet(packets[0]).code(), StatusCode::kUnavailable) << "closed";
  }
  lidar_io::Rosbag2PacketSource source(dir);
  const std::vector<lidar_io::RawPacket> got = read_all(source);
  ASSERT_EQ(got.size(), packets.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].stamp_ns, packets[i].stamp_ns) << i;
    EXPECT_EQ(got[i].bytes, packets[i].bytes) << i;
  }
  EXPECT_EQ(source.bag_stats().messages, 8u);
  EXPECT_EQ(source.bag_stats().bad_messages, 0u);
  EXPECT_EQ(source.stats().clock_jumps, 0u);

  // Scan headers: end_scan's stamp; the automatic ones carry their first packet's stamp.
  lidar_io::Rosbag2VelodyneReader reader(dir, "/cav1/velodyne_packets");
  for (std::size_t k = 0; k < scan_stamps.size(); ++k) {
    auto scan = reader.next();
    ASSERT_TRUE(scan);
    EXPECT_EQ(scan->header_stamp_ns, scan_stamps[k]);
    EXPECT_EQ(scan->frame_id, "velodyne");
  }
  const std::size_t first_auto = packets.size() - 250;
  for (std::size_t k = 0; k < 3; ++k) {
    auto scan = reader.next();
    ASSERT_TRUE(scan);
    EXPECT_EQ(scan->header_stamp_ns, packets[first_auto + 100 * k].stamp_ns);
    EXPECT_EQ(scan->packets.size(), k < 2 ? 100u : 50u);
  }
  EXPECT_FALSE(reader.next());
}

TEST(SensorRecorder, SplitBySizeCreatesSeveralFilesAndSourcesReadAcrossThem) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "split";
  std::mt19937 rng(6);
  SensorRecorderConfig config = config_for(dir);
  config.split.max_bag_size_bytes = 200 * 1024;
  std::vector<lidar_io::RawPacket> packets;
  std::vector<gnss_io::ByteChunk> chunks;
  std::vector<can::CanFrame> frames;
  {
    SensorRecorder recorder(config);
    TimestampNs t = kStart;
    for (int scan = 0; scan < 20; ++scan) {
      for (int i = 0; i < 30; ++i) {
        t += 500'000;
        packets.push_back(make_packet(rng, t));
        ASSERT_TRUE(recorder.add_lidar_packet(packets.back()));
        frames.push_back(make_frame(rng, t + 1, i));
        ASSERT_TRUE(recorder.add_can_frame(frames.back()));
        if (i % 5 == 0) {
          chunks.push_back(make_chunk(rng, t + 2, 1));
          ASSERT_TRUE(recorder.add_gnss_chunk(chunks.back(), 0));
        }
      }
      ASSERT_TRUE(recorder.end_scan(t));
      ASSERT_TRUE(recorder.commit());
    }
    ASSERT_TRUE(recorder.close());
  }
  EXPECT_GE(count_db3(dir), 3u) << "20 scans of ~36 KB in files of 200 KiB";
  BagByteSource gnss(dir);
  expect_same_chunks(read_all(gnss), chunks);
  BagCanBus can_bus(dir);
  const std::vector<can::CanFrame> got_frames = read_all(can_bus);
  ASSERT_EQ(got_frames.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(got_frames[i], frames[i]) << i;
  lidar_io::Rosbag2PacketSource lidar(dir);
  const std::vector<lidar_io::RawPacket> got_packets = read_all(lidar);
  ASSERT_EQ(got_packets.size(), packets.size());
  for (std::size_t i = 0; i < packets.size(); ++i) {
    EXPECT_EQ(got_packets[i].stamp_ns, packets[i].stamp_ns) << i;
    EXPECT_EQ(got_packets[i].bytes, packets[i].bytes) << i;
  }
}

TEST(SensorRecorder, ThreeThreadsRecordingAtOnceLoseNothing) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "threads";
  constexpr int kScans = 40;
  constexpr int kPacketsPerScan = 25;
  constexpr int kChunks = 1500;
  constexpr int kFrames = 3000;
  {
    SensorRecorder recorder(config_for(dir));
    std::thread lidar([&] {
      std::mt19937 rng(10);
      for (int s = 0; s < kScans; ++s) {
        for (int i = 0; i < kPacketsPerScan; ++i) {
          EXPECT_TRUE(recorder.add_lidar_packet(make_packet(rng, kStart + (s * kPacketsPerScan + i) * 400'000)));
        }
        EXPECT_TRUE(recorder.end_scan(kStart + s * kPacketsPerScan * 400'000));
      }
    });
    std::thread gnss([&] {
      std::mt19937 rng(11);
      for (int i = 0; i < kChunks; ++i) EXPECT_TRUE(recorder.add_gnss_chunk(make_chunk(rng, kStart + i * 10'000, 2), 0));
    });
    std::thread can_thread([&] {
      std::mt19937 rng(12);
      for (int i = 0; i < kFrames; ++i) EXPECT_TRUE(recorder.add_can_frame(make_frame(rng, kStart + i * 5'000, i)));
    });
    std::thread timer([&] {
      for (int i = 0; i < 20; ++i) {
        EXPECT_TRUE(recorder.commit());
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    lidar.join();
    gnss.join();
    can_thread.join();
    timer.join();
    const SensorRecorderStats s = recorder.stats();
    EXPECT_EQ(s.lidar_scans, static_cast<std::uint64_t>(kScans));
    EXPECT_EQ(s.lidar_packets, static_cast<std::uint64_t>(kScans * kPacketsPerScan));
    EXPECT_EQ(s.gnss_chunks, static_cast<std::uint64_t>(kChunks));
    EXPECT_EQ(s.can_frames, static_cast<std::uint64_t>(kFrames));
    EXPECT_TRUE(recorder.close());
  }
  // Each stream comes back whole and in its own order.
  BagByteSource gnss(dir);
  std::mt19937 gnss_rng(11);
  const std::vector<gnss_io::ByteChunk> chunks = read_all(gnss);
  ASSERT_EQ(chunks.size(), static_cast<std::size_t>(kChunks));
  for (int i = 0; i < kChunks; ++i) EXPECT_EQ(chunks[i].bytes, make_chunk(gnss_rng, 0, 2).bytes) << i;
  BagCanBus bus(dir);
  EXPECT_EQ(read_all(bus).size(), static_cast<std::size_t>(kFrames));
  lidar_io::Rosbag2PacketSource lidar(dir);
  const std::vector<lidar_io::RawPacket> packets = read_all(lidar);
  ASSERT_EQ(packets.size(), static_cast<std::size_t>(kScans * kPacketsPerScan));
  for (std::size_t i = 1; i < packets.size(); ++i) ASSERT_LT(packets[i - 1].stamp_ns, packets[i].stamp_ns) << i;
}

TEST(SensorRecorder, StampStepsBackDoNotReorderTheGnssOrLidarStream) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "clock";
  std::mt19937 rng(13);
  std::vector<gnss_io::ByteChunk> chunks;
  std::vector<lidar_io::RawPacket> packets;
  {
    SensorRecorder recorder(config_for(dir));
    for (int i = 0; i < 20; ++i) {
      // The host clock steps back by 1 s at chunk / scan 10.
      const TimestampNs t = kStart + i * 1'000'000 - (i >= 10 ? 1'000'000'000 : 0);
      chunks.push_back(make_chunk(rng, t, 0));
      ASSERT_TRUE(recorder.add_gnss_chunk(chunks.back(), 0));
      for (int k = 0; k < 3; ++k) {
        packets.push_back(make_packet(rng, t + k * 1000));
        ASSERT_TRUE(recorder.add_lidar_packet(packets.back()));
      }
      ASSERT_TRUE(recorder.end_scan(t));
    }
    EXPECT_EQ(recorder.stats().stamps_held_back, 20u);
  }
  BagByteSource source(dir);
  expect_same_chunks(read_all(source), chunks);  // stream order and the original header stamps
  lidar_io::Rosbag2PacketSource lidar(dir);
  const std::vector<lidar_io::RawPacket> got = read_all(lidar);
  ASSERT_EQ(got.size(), packets.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].stamp_ns, packets[i].stamp_ns) << i;
    EXPECT_EQ(got[i].bytes, packets[i].bytes) << i;
  }
  EXPECT_EQ(lidar.stats().clock_jumps, 1u) << "the packet stamps keep the step back";
}

// ---------------------------------------------------------------- sources on foreign bags

/// A bag written directly: two RawBytes topics, one CAN topic, with bad messages in between.
void write_foreign_bag(const fs::path& dir) {
  bag::BagWriter writer(dir);
  const std::size_t a = writer.add_topic({"/a/gnss", std::string(kRawBytesType), "cdr", ""}).value();
  const std::size_t b = writer.add_topic({"/b/gnss", std::string(kRawBytesType), "cdr", ""}).value();
  const std::size_t c = writer.add_topic({"/can", std::string(kCanFrameType), "cdr", ""}).value();
  RawBytesMessage raw;
  raw.header.frame_id = "3";
  raw.data = {1, 2, 3};
  const std::vector<std::uint8_t> good_raw = encode_raw_bytes_cdr(raw).value();
  raw.header.frame_id = "not-a-number";
  const std::vector<std::uint8_t> bad_id = encode_raw_bytes_cdr(raw).value();
  const std::vector<std::uint8_t> garbage = {0x00, 0x01, 0x00, 0x00, 0xFF};
  CanFrameMessage frame;
  frame.header.frame_id = "can9";
  frame.id = 0x100;
  frame.dlc = 1;
  frame.data[0] = 0x42;
  const std::vector<std::uint8_t> good_can = encode_can_frame_cdr(frame).value();
  frame.dlc = 12;
  const std::vector<std::uint8_t> bad_dlc = encode_can_frame_cdr(frame).value();
  TimestampNs t = kStart;
  ASSERT_TRUE(writer.write(a, ++t, 0, "", good_raw));
  ASSERT_TRUE(writer.write(a, ++t, 0, "", garbage));
  ASSERT_TRUE(writer.write(a, ++t, 0, "", bad_id));
  ASSERT_TRUE(writer.write(a, ++t, 0, "", good_raw));
  ASSERT_TRUE(writer.write(b, ++t, 0, "", good_raw));
  ASSERT_TRUE(writer.write(c, ++t, 0, "", good_can));
  ASSERT_TRUE(writer.write(c, ++t, 0, "", garbage));
  ASSERT_TRUE(writer.write(c, ++t, 0, "", bad_dlc));
  ASSERT_TRUE(writer.write(c, ++t, 0, "", good_can));
  ASSERT_TRUE(writer.close());
}

TEST(BagSources, TopicMustBeNamedWhenSeveralHaveTheType) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "foreign";
  write_foreign_bag(dir);
  try {
    BagByteSource source(dir);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("several"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BagByteSource(dir, "/c/gnss"), IoError);
  EXPECT_THROW(BagByteSource(dir, "/can"), IoError) << "a topic of another type";
  BagByteSource b(dir, "/b/gnss");
  EXPECT_EQ(read_all(b).size(), 1u);
  EXPECT_THROW(BagCanBus(tmp.path() / "missing"), IoError);
}

TEST(BagSources, BadMessagesAreCountedAndSkipped) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "foreign";
  write_foreign_bag(dir);
  BagByteSource a(dir, "/a/gnss");
  const std::vector<gnss_io::ByteChunk> chunks = read_all(a);
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_EQ(chunks[0].stream_id, 3u);
  EXPECT_FALSE(chunks[0].has_receive_time);
  EXPECT_EQ(a.problems(), 2u);
  EXPECT_FALSE(a.last_problem().empty());

  BagCanBus bus(dir);
  const std::vector<can::CanFrame> frames = read_all(bus);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].interface, "can9");
  EXPECT_EQ(frames[0].receive_stamp_ns, kStart + 6);
  EXPECT_FALSE(frames[0].sensor_stamp_ns.has_value());
  EXPECT_EQ(bus.counters().rejected, 2u);
  EXPECT_EQ(bus.counters().rejected_by_reason.at(StatusCode::kTruncated), 1u);
  EXPECT_EQ(bus.counters().rejected_by_reason.at(StatusCode::kOutOfRange), 1u);
}

// A full disk (here a file size limit, in a child process) stops recording
// with one clear error; later calls write nothing; what was committed replays.
TEST(SensorRecorder, FullDiskStopsRecordingWithOneErrorAndKeepsWhatWasCommitted) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "full";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{1024 * 1024, 1024 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::string report = "no error";
    int written = 0;
    {
      SensorRecorderConfig config = config_for(dir);
      config.commit_max_messages = 10;
      SensorRecorder recorder(config);
      std::mt19937 rng(20);
      for (int i = 0; i < 2000; ++i) {
        gnss_io::ByteChunk c = make_chunk(rng, kStart + i, 0);
        c.bytes.assign(4096, static_cast<std::uint8_t>(i));
        Status s = recorder.add_gnss_chunk(c, 0);
        if (!s) {
          report = s.message();
          break;
        }
        ++written;
      }
      const Status later = recorder.add_can_frame(make_frame(rng, kStart, 0));
      const Status first = recorder.stats().first_error;
      report = std::to_string(written) + (later.code() == StatusCode::kUnavailable ? " refuses " : " accepts ") +
               (first.message() == report ? "same " : "different ") + report;
      (void)recorder.close();
    }
    (void)!::write(fds[1], report.data(), report.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string report;
  char buffer[1024];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) > 0;) report.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_NE(report.find(" refuses same "), std::string::npos) << report;
  EXPECT_NE(report.find("disk full writing"), std::string::npos) << report;
  const int written = std::stoi(report);
  EXPECT_GT(written, 50) << report;
  EXPECT_LT(written, 2000) << report;

  BagByteSource source(dir);
  const std::vector<gnss_io::ByteChunk> chunks = read_all(source);
  EXPECT_GE(chunks.size(), static_cast<std::size_t>(written / 10 * 10 - 10));
  EXPECT_LE(chunks.size(), static_cast<std::size_t>(written));
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    ASSERT_EQ(chunks[i].bytes, std::vector<std::uint8_t>(4096, static_cast<std::uint8_t>(i))) << i;
  }
  EXPECT_EQ(source.problems(), 0u);
}

}  // namespace
}  // namespace cooptraj::sensor_bag
