// cooptraj::ros1::BagReader: selection by type and by topic, the plain structs
// it hands out, and bad input (a message that does not deserialise, a file that
// is not a bag). This file is C++20 and includes no ROS header.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/ros1/bag.hpp"
#include "ros1_bag_writer.hpp"

namespace cooptraj::ros1 {
namespace {

namespace fs = std::filesystem;

fs::path shared_data(const fs::path& relative) { return fs::path(COOPTRAJ_SHARED_DATA_DIR) / relative; }

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::path(COOPTRAJ_BINARY_DIR) / "test_scratch" / "ros1" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Opening `bag` must be one IoError that says `why`.
void expect_refused(const fs::path& bag, const std::string& why) {
  try {
    BagReader reader(bag, BagQuery{{}, {MessageType::kNavSatFix}});
    ADD_FAILURE() << bag << ": no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

/// Every message of `reader`; fails the test on a message that does not deserialise.
std::vector<BagMessage> read_all(BagReader& reader) {
  std::vector<BagMessage> out;
  BagMessage m;
  for (;;) {
    const Result<bool> more = reader.next(m);
    EXPECT_TRUE(more.is_ok()) << more.status().to_string();
    if (!more.is_ok() || !*more) return out;
    out.push_back(std::move(m));
  }
}

TEST(Ros1Bag, ReadsNavSatFixAndImuOfTheRobotLocalizationBagByType) {
  const fs::path bag = shared_data("rosbag1/robot_localization_test1.bag");
  if (!fs::exists(bag)) GTEST_SKIP() << "shared data missing: " << bag;
  BagReader reader(bag, BagQuery{{}, {MessageType::kNavSatFix, MessageType::kImu}});
  EXPECT_EQ(reader.size(), 989U + 11865U);
  const std::vector<BagMessage> messages = read_all(reader);
  std::size_t fixes = 0, imus = 0;
  TimestampNs last_record_ns = 0;
  for (const BagMessage& m : messages) {
    EXPECT_GE(m.record_ns, last_record_ns) << "record time order";
    last_record_ns = m.record_ns;
    if (const auto* fix = std::get_if<NavSatFix>(&m.message)) {
      ++fixes;
      EXPECT_EQ(m.topic, "/fix");
      EXPECT_EQ(m.datatype, "sensor_msgs/NavSatFix");
      EXPECT_NEAR(fix->latitude_deg, 42.37, 0.1);  // Cambridge, MA
      EXPECT_NEAR(fix->longitude_deg, -71.15, 0.1);
      EXPECT_GT(fix->stamp_ns, 1'000'000'000'000'000'000LL);
      EXPECT_NEAR(static_cast<double>(fix->stamp_ns - m.record_ns) * 1e-9, 0.0, 1.0) << "stamp near record time";
    } else if (const auto* imu = std::get_if<Imu>(&m.message)) {
      ++imus;
      EXPECT_EQ(m.topic, "/imu/data");
      const Quaternion& q = imu->orientation;
      EXPECT_NEAR(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w), 1.0, 1e-3);
    } else {
      ADD_FAILURE() << "unexpected " << m.datatype << " on " << m.topic;
    }
  }
  EXPECT_EQ(fixes, 989U);
  EXPECT_EQ(imus, 11865U);

  // The first of each, field by field, as python3-rosbag deserialises them.
  const auto first = [&](auto type_tag) {
    using T = decltype(type_tag);
    for (const BagMessage& m : messages) {
      if (std::holds_alternative<T>(m.message)) return std::pair(m.record_ns, std::get<T>(m.message));
    }
    return std::pair(TimestampNs{0}, T{});
  };
  const auto [fix_record_ns, fix] = first(NavSatFix{});
  EXPECT_EQ(fix_record_ns, 1'432'235'498'039'331'631LL);
  EXPECT_EQ(fix.stamp_ns, 1'432'235'498'039'089'918LL);
  EXPECT_EQ(fix.frame_id, "/gps");
  EXPECT_EQ(fix.status, 1);
  EXPECT_EQ(fix.service, 1U);
  EXPECT_EQ(fix.latitude_deg, 42.375812);
  EXPECT_EQ(fix.longitude_deg, -71.14739466666667);
  EXPECT_EQ(fix.altitude_m, 7.299999999999997);
  EXPECT_EQ(fix.position_covariance_m2, (std::array<double, 9>{0.81, 0, 0, 0, 0.81, 0, 0, 0, 3.24}));
  EXPECT_EQ(fix.position_covariance_type, 1U);
  const auto [imu_record_ns, imu] = first(Imu{});
  EXPECT_EQ(imu_record_ns, 1'432'235'498'025'043'042LL);
  EXPECT_EQ(imu.stamp_ns, 1'432'235'497'988'949'113LL);
  EXPECT_EQ(imu.frame_id, "imu_link");
  EXPECT_EQ(imu.orientation.x, 0.4441650138815254);
  EXPECT_EQ(imu.orientation.w, 0.45001884929497193);
  EXPECT_EQ(imu.orientation_covariance[0], 0.0012250000000000002);
  EXPECT_EQ(imu.angular_velocity_rps.z, -0.015053699724376202);
  EXPECT_EQ(imu.angular_velocity_covariance[0], 0.0004);
  EXPECT_EQ(imu.linear_acceleration_mps2.x, 0.5427615635281429);
  EXPECT_EQ(imu.linear_acceleration_mps2.y, 9.608219431498647);  // gravity along y in this bag
  EXPECT_EQ(imu.linear_acceleration_mps2.z, 0.20593104379195717);
  EXPECT_EQ(imu.linear_acceleration_covariance[0], 0.009604000000000001);
}

TEST(Ros1Bag, TopicSelectionReadsEveryTypeAndConvertsOnlyTheQueriedOnes) {
  const fs::path bag = shared_data("rosbag1/robot_localization_test1.bag");
  if (!fs::exists(bag)) GTEST_SKIP() << "shared data missing: " << bag;
  BagReader reader(bag, BagQuery{{"/husky_velocity_controller/odom", "/fix"}, {MessageType::kImu}});
  EXPECT_EQ(reader.size(), 3952U + 989U);
  std::size_t odometry = 0, fixes = 0;
  for (const BagMessage& m : read_all(reader)) {
    EXPECT_TRUE(std::holds_alternative<std::monostate>(m.message)) << "only Imu is converted: " << m.datatype;
    if (m.datatype == "nav_msgs/Odometry") ++odometry;
    if (m.datatype == "sensor_msgs/NavSatFix") ++fixes;
  }
  EXPECT_EQ(odometry, 3952U);
  EXPECT_EQ(fixes, 989U);

  BagReader clouds(bag, BagQuery{{}, {MessageType::kPointCloud2}});
  EXPECT_EQ(clouds.size(), 0U);
  BagMessage m;
  EXPECT_FALSE(clouds.next(m).value());
}

TEST(Ros1Bag, NotABagIsAnIoErrorNamingTheFile) {
  const fs::path dir = scratch_dir("not_a_bag");
  std::ofstream(dir / "x.bag") << "#ROSBAG V2.0\nthis is not a bag";
  for (const fs::path& path : {dir / "x.bag", dir / "missing.bag"}) {
    expect_refused(path, path.string() + ": not a readable ROS 1 bag: ");
  }
}

TEST(Ros1Bag, RecordLongerThanTheFileIsAnIoErrorBeforeRosbagAllocatesIt) {
  // Found by fuzz_ros1_bag: rosbag_storage sized its buffer by a record's claimed header length
  // (here 4 GiB - 256) before reading it.
  const fs::path dir = scratch_dir("long_record");
  std::string bytes = "#ROSBAG V2.0\n";
  const std::uint32_t claimed = 0xFFFFFF00U;
  bytes.append(reinterpret_cast<const char*>(&claimed), 4);
  bytes += std::string(64, 'x');
  std::ofstream(dir / "long.bag", std::ios::binary) << bytes;
  expect_refused(dir / "long.bag", "record header at byte 13 claims 4294967040 bytes, 64 are left");
}

TEST(Ros1Bag, HeaderFieldLongerThanItsHeaderIsAnIoError) {
  // Found by fuzz_ros1_bag: ros::Header::parse read a field of its claimed length past the
  // end of the record header (heap-buffer-overflow inside rosbag_storage).
  const fs::path dir = scratch_dir("long_field");
  std::string bytes = "#ROSBAG V2.0\n";
  auto u32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  u32(8);    // header length
  u32(200);  // its one field claims 200 bytes
  bytes += "op=\x03";
  u32(0);    // data length
  std::ofstream(dir / "field.bag", std::ios::binary) << bytes;
  expect_refused(dir / "field.bag", "record header at byte 13 has a field of 200 bytes past its end");
}

TEST(Ros1Bag, VersionLineIsReadAsRosbagReadsIt) {
  // Found by fuzz_ros1_bag: rosbag_storage takes "#ROSbAG V2.0" for a v2.0 bag as well, so the
  // record checks must not depend on the exact spelling (a header field past its end was parsed).
  const fs::path dir = scratch_dir("version_line");
  std::string bytes = "#ROSbAG V2.0\n";
  auto u32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  u32(8);    // header length
  u32(200);  // its one field claims 200 bytes
  bytes += "op=\x03";
  u32(0);    // data length
  std::ofstream(dir / "spelling.bag", std::ios::binary) << bytes;
  // A version word longer than rosbag_storage's 100-byte sscanf buffer.
  std::ofstream(dir / "long.bag", std::ios::binary) << "#ROS" + std::string(120, 'A') + " V2.0\n";
  // 42949673 * 100 + 196 wraps to 200 in rosbag_storage's int (the overflow found by fuzz_ros1_bag).
  std::ofstream(dir / "wrapped.bag", std::ios::binary) << "#ROSBAG V42949673.196\n" + bytes.substr(13);
  // No newline: rosbag_storage's line ends after 1023 bytes (fgets), where four spaces read as a
  // 539 MB header length (found by fuzz_ros1_bag: 0.4 s per input in its allocation); and a NUL ends
  // it early (strlen).
  std::ofstream(dir / "no_newline.bag", std::ios::binary) << "#ROSBAG V2.0" + std::string(2000, ' ');
  std::ofstream(dir / "nul.bag", std::ios::binary) << std::string("#ROSBAG V2.0 \0", 14) + bytes.substr(13);
  for (const auto& [file, why] : {std::pair{"spelling.bag", "record header at byte 13 has a field of 200 bytes past its end"},
                                  std::pair{"long.bag", "longer than rosbag_storage's 100-byte buffer"},
                                  std::pair{"wrapped.bag", "record header at byte 22 has a field of 200 bytes past its end"},
                                  std::pair{"no_newline.bag", "record header at byte 1023 claims 538976288 bytes, 985 are left"},
                                  std::pair{"nul.bag", "record header at byte 13 claims"}}) {
    expect_refused(dir / file, why);
  }
}

TEST(Ros1Bag, IndexPositionAndConnectionHeaderAreCheckedBeforeRosbagReadsThem) {
  // Found by fuzz_ros1_bag: rosbag_storage seeks to the file header's index_pos and parses a
  // connection record's data as a header, and ros::Header::parse read past either when damaged.
  const fs::path dir = scratch_dir("index_pos");
  auto bag = [](std::uint64_t index_pos, std::uint32_t connection_field) {
    std::string bytes = "#ROSBAG V2.0\n";
    auto u32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
    auto field = [&](const std::string& name, const std::string& value) {
      u32(static_cast<std::uint32_t>(name.size() + 1 + value.size()));
      bytes += name + "=" + value;
    };
    // File header (op 3) with index_pos, then a connection record (op 7) at byte 13 + 4 + 30 + 4.
    u32(8 + 22);
    field("op", "\x03");
    field("index_pos", std::string(reinterpret_cast<const char*>(&index_pos), 8));
    u32(0);
    u32(8 + 13);
    field("op", "\x07");
    field("conn", std::string(4, '\0'));
    u32(8);                 // connection header: one field
    u32(connection_field);  // claiming this many bytes
    bytes += "type";
    return bytes;
  };
  std::ofstream(dir / "index.bag", std::ios::binary) << bag(20, 4);    // index_pos inside the file header
  std::ofstream(dir / "connection.bag", std::ios::binary) << bag(51, 300);
  for (const auto& [file, why] : {std::pair{"index.bag", "index_pos of the record at byte 13 (20) is not the start of a record"},
                                  std::pair{"connection.bag", "connection header at byte 51 has a field of 300 bytes past its end"}}) {
    expect_refused(dir / file, why);
  }
}

// python3-rosbag without sensor_msgs: hand-serialised messages with the real type md5s.
TEST(Ros1Bag, AChunkInfoNamingByteZeroIsAnIoError) {
  // Found by fuzz_ros1_bag: rosbag_storage seeks to a chunk info's chunk_pos even when it is 0 and
  // read the version line as a chunk header of 1.4 GB (2.8 s per input in its allocation).
  const fs::path dir = scratch_dir("chunk_pos_zero");
  std::string bytes = "#ROSBAG V2.0\n";
  auto u32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  auto field = [&](const std::string& name, const std::string& value) {
    u32(static_cast<std::uint32_t>(name.size() + 1 + value.size()));
    bytes += name + "=" + value;
  };
  const std::uint64_t zero = 0;
  u32(8 + 22);  // a chunk info record (op 6) whose chunk_pos is 0
  field("op", "\x06");
  field("chunk_pos", std::string(reinterpret_cast<const char*>(&zero), 8));
  u32(0);
  std::ofstream(dir / "zero.bag", std::ios::binary) << bytes;
  expect_refused(dir / "zero.bag", "chunk_pos of the record at byte 13 (0) is not the start of a record");
}

TEST(Ros1Bag, HandsOutPointCloud2BytesAndSkipsAMessageThatDoesNotDeserialise) {
  const fs::path dir = scratch_dir("written");
  const fs::path bag = dir / "mixed.bag";
  const bool written = cooptraj::testing::write_ros1_bag_with_python(dir, bag, R"(fix = nav_sat_fix
fields = [('x', 0, 7), ('y', 4, 7), ('z', 8, 7), ('ring', 12, 4)]
data = b''.join(struct.pack('>fffH', 1.0 + i, 2.0, 3.0, i) for i in range(4))
cloud = struct.pack('<III', 7, 1700000001, 500) + s('lidar') + struct.pack('<II', 2, 2)
cloud += struct.pack('<I', len(fields)) + b''.join(s(n) + struct.pack('<IBI', o, t, 1) for n, o, t in fields)
cloud += struct.pack('<BII', 1, 14, 28) + struct.pack('<I', len(data)) + data + struct.pack('<B', 1)
bag = rosbag.Bag(sys.argv[1], 'w', compression='lz4')
bag.write('/fix', fix(0), genpy.Time(1700000000, 0))
bad = fix(1); bad._body = bad._body[:30]
bag.write('/fix', bad, genpy.Time(1700000000, 100))
bag.write('/points', Raw('sensor_msgs/PointCloud2', '1158d486dd51d683ce2f1be655c3c181', cloud), genpy.Time(1700000001, 0))
bag.write('/fix', fix(2), genpy.Time(1700000002, 0))
bag.close()
)");
  if (!written) {
    GTEST_SKIP() << "python3-rosbag could not write a test bag (see " << (dir / "log.txt") << ")";
  }
  BagReader reader(bag, BagQuery{{}, {MessageType::kNavSatFix, MessageType::kPointCloud2}});
  EXPECT_EQ(reader.size(), 4U);
  BagMessage m;

  ASSERT_TRUE(reader.next(m).value());
  const auto* fix = std::get_if<NavSatFix>(&m.message);
  ASSERT_NE(fix, nullptr);
  EXPECT_EQ(m.record_ns, 1'700'000'000'000'000'000LL);
  EXPECT_EQ(fix->stamp_ns, 1'700'000'000'000'000'250LL);
  EXPECT_EQ(fix->frame_id, "gps");
  EXPECT_EQ(fix->status, 2);
  EXPECT_EQ(fix->service, 1U);
  EXPECT_EQ(fix->latitude_deg, 42.5);
  EXPECT_EQ(fix->longitude_deg, -71.25);
  EXPECT_EQ(fix->altitude_m, 12.0);
  EXPECT_EQ(fix->position_covariance_m2[8], 8.0);
  EXPECT_EQ(fix->position_covariance_type, 2U);

  const Result<bool> bad = reader.next(m);
  ASSERT_FALSE(bad.is_ok()) << "a truncated NavSatFix";
  EXPECT_EQ(m.topic, "/fix");
  EXPECT_EQ(m.record_ns, 1'700'000'000'000'000'100LL);
  EXPECT_NE(bad.status().message().find("/fix"), std::string::npos) << bad.status().to_string();

  ASSERT_TRUE(reader.next(m).value()) << "goes on after the bad message";
  const auto* cloud = std::get_if<PointCloud2>(&m.message);
  ASSERT_NE(cloud, nullptr);
  EXPECT_EQ(m.topic, "/points");
  EXPECT_EQ(cloud->stamp_ns, 1'700'000'001'000'000'500LL);
  EXPECT_EQ(cloud->frame_id, "lidar");
  EXPECT_EQ(cloud->height, 2U);
  EXPECT_EQ(cloud->width, 2U);
  ASSERT_EQ(cloud->fields.size(), 4U);
  EXPECT_EQ(cloud->fields[3].name, "ring");
  EXPECT_EQ(cloud->fields[3].offset, 12U);
  EXPECT_EQ(cloud->fields[3].datatype, point_field::kUint16);
  EXPECT_EQ(cloud->fields[3].count, 1U);
  EXPECT_TRUE(cloud->is_bigendian);
  EXPECT_EQ(cloud->point_step, 14U);
  EXPECT_EQ(cloud->row_step, 28U);
  EXPECT_TRUE(cloud->is_dense);
  ASSERT_EQ(cloud->data.size(), 56U);
  const std::vector<std::uint8_t> first_x = {0x3F, 0x80, 0x00, 0x00};  // 1.0f big-endian
  EXPECT_EQ(std::vector<std::uint8_t>(cloud->data.begin(), cloud->data.begin() + 4), first_x);
  EXPECT_EQ(cloud->data[55], 3U) << "the last point's ring, low byte";

  ASSERT_TRUE(reader.next(m).value());
  EXPECT_TRUE(std::holds_alternative<NavSatFix>(m.message));
  EXPECT_FALSE(reader.next(m).value());
  EXPECT_FALSE(reader.next(m).value()) << "stays at the end";
}

// Found by fuzz_ros1_bag: rosbag_storage reads a message at whatever offset of its decompressed
// chunk an index entry names, and a damaged one made it read outside the buffer (SEGV). Each
// message is in a chunk of its own; the one a damage touches is skipped, the others are read.
TEST(Ros1Bag, DamagedChunksAndIndexEntriesSkipOnlyTheirMessages) {
  for (const std::string compression : {"none", "bz2", "lz4"}) {
    const fs::path dir = scratch_dir("chunks_" + compression);
    const fs::path bag = dir / "damaged.bag";
    const bool written = cooptraj::testing::write_ros1_bag_with_python(dir, bag, R"(
bag = rosbag.Bag(sys.argv[1], 'w', compression=')" + compression + R"(', chunk_threshold=1)
for k in range(5):
    bag.write('/fix', nav_sat_fix(k), genpy.Time(1700000000 + k, 0))
bag.close()
data = bytearray(open(sys.argv[1], 'rb').read())
chunks = [r for r in records(data) if r[0] == 5]
indexes = [r for r in records(data) if r[0] == 4]
assert len(chunks) == 5 and len(indexes) == 5
struct.pack_into('<I', data, indexes[1][2] + 8, 3)  # message 1: an offset inside its record's header
struct.pack_into('<I', data, indexes[2][2] + 8, 1 << 30)  # message 2: an offset far past its chunk
pos, length = chunks[3][2], chunks[3][3]  # message 3: its chunk's bytes damaged
data[pos + 4:pos + length] = bytes(length - 4)
open(sys.argv[1], 'wb').write(data)
)");
    if (!written) {
      GTEST_SKIP() << "python3-rosbag could not write a test bag (see " << (dir / "log.txt") << ")";
    }
    BagReader reader(bag, BagQuery{{}, {MessageType::kNavSatFix}});
    ASSERT_EQ(reader.size(), 5U) << compression;
    std::vector<std::string> problems;
    std::vector<std::uint32_t> read;
    BagMessage m;
    for (;;) {
      const Result<bool> more = reader.next(m);
      if (more.is_ok() && !*more) break;
      if (more.is_ok()) {
        read.push_back(static_cast<std::uint32_t>(m.record_ns / 1'000'000'000LL - 1'700'000'000LL));
      } else {
        problems.push_back(more.status().message());
      }
    }
    EXPECT_EQ(read, (std::vector<std::uint32_t>{0, 4})) << compression;
    ASSERT_EQ(problems.size(), 3U) << compression;
    for (const std::string& p : problems) {
      EXPECT_NE(p.find("/fix: sensor_msgs/NavSatFix: index entry names offset"), std::string::npos) << p;
    }
    EXPECT_NE(problems[0].find("offset 3 of the chunk"), std::string::npos) << problems[0];
    EXPECT_NE(problems[1].find("offset 1073741824 of the chunk"), std::string::npos) << problems[1];
    if (compression != "none") {
      EXPECT_NE(problems[2].find("does not decompress to the"), std::string::npos) << problems[2];
    }
  }
}

// Found by fuzz_ros1_bag: ros::serialization resizes a vector to its claimed length before it checks
// the bytes left, so a point cloud claiming 2^30 fields allocated hundreds of gigabytes; and it reads an
// empty message through a null pointer.
TEST(Ros1Bag, APointCloudClaimingMoreThanItHoldsIsSkippedBeforeItIsRead) {
  const fs::path dir = scratch_dir("cloud_lengths");
  const fs::path bag = dir / "clouds.bag";
  const bool written = cooptraj::testing::write_ros1_bag_with_python(dir, bag, R"(
def cloud(fields, data_length, data):
    body = struct.pack('<III', 1, 1700000000, 0) + s('lidar') + struct.pack('<II', 1, 1)
    body += struct.pack('<I', fields) + (s('x') + struct.pack('<IBI', 0, 7, 1) if fields == 1 else b'')
    body += struct.pack('<BII', 0, 4, 4) + struct.pack('<I', data_length) + data + struct.pack('<B', 1)
    return Raw('sensor_msgs/PointCloud2', '1158d486dd51d683ce2f1be655c3c181', body)
bag = rosbag.Bag(sys.argv[1], 'w')
bag.write('/points', cloud(1 << 30, 4, b'\0\0\x80?'), genpy.Time(1700000000, 0))
bag.write('/points', cloud(1, 0xFFFFFFF0, b'\0\0\x80?'), genpy.Time(1700000001, 0))
bag.write('/points', Raw('sensor_msgs/PointCloud2', '1158d486dd51d683ce2f1be655c3c181', b''), genpy.Time(1700000001, 500))
bag.write('/points', cloud(1, 4, b'\0\0\x80?'), genpy.Time(1700000002, 0))
bag.close()
)");
  if (!written) {
    GTEST_SKIP() << "python3-rosbag could not write a test bag (see " << (dir / "log.txt") << ")";
  }
  BagReader reader(bag, BagQuery{{}, {MessageType::kPointCloud2}});
  BagMessage m;
  const Result<bool> fields = reader.next(m);
  ASSERT_FALSE(fields.is_ok());
  EXPECT_NE(fields.status().message().find("1073741824 fields claimed"), std::string::npos) << fields.status().to_string();
  const Result<bool> data = reader.next(m);
  ASSERT_FALSE(data.is_ok());
  EXPECT_NE(data.status().message().find("4294967280 data bytes claimed"), std::string::npos) << data.status().to_string();
  const Result<bool> empty = reader.next(m);
  ASSERT_FALSE(empty.is_ok());
  EXPECT_NE(empty.status().message().find("the message has no bytes"), std::string::npos) << empty.status().to_string();
  ASSERT_TRUE(reader.next(m).value()) << "the sound cloud after them";
  const auto* cloud = std::get_if<PointCloud2>(&m.message);
  ASSERT_NE(cloud, nullptr);
  EXPECT_EQ(cloud->fields.size(), 1U);
  EXPECT_EQ(cloud->data.size(), 4U);
}

TEST(Ros1Bag, TypeNamesAreTheRosNames) {
  EXPECT_EQ(type_name(MessageType::kPointCloud2), "sensor_msgs/PointCloud2");
  EXPECT_EQ(type_name(MessageType::kNavSatFix), "sensor_msgs/NavSatFix");
  EXPECT_EQ(type_name(MessageType::kImu), "sensor_msgs/Imu");
}

}  // namespace
}  // namespace cooptraj::ros1
