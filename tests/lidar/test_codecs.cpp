// PCD (ascii / binary, reading the nebula reference) and KITTI .bin codecs, VelodyneScan CDR.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "cooptraj/lidar/kitti.hpp"
#include "cooptraj/lidar/pcd.hpp"
#include "cooptraj/lidar/velodyne_scan_cdr.hpp"
#include "lidar_test_support.hpp"

namespace cooptraj::lidar {
namespace {

PointCloud sample_cloud() {
  PointCloud c;
  c.stamp_ns = 1'713'492'677'327'771'785;
  for (int i = 0; i < 50; ++i) {
    LidarPoint p;
    p.x_m = 0.125F * static_cast<float>(i) - 3.0F;
    p.y_m = -1.5F + 0.01F * static_cast<float>(i * i);
    p.z_m = 0.3F * static_cast<float>(i % 7);
    p.intensity = static_cast<float>(i * 5 % 256);
    p.ring = static_cast<std::uint16_t>(i % 32);
    p.stamp_ns = c.stamp_ns + i * 55'296;
    c.points.push_back(p);
  }
  return c;
}

void expect_same(const PointCloud& a, const PointCloud& b, double time_tol_ns) {
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_FLOAT_EQ(a.points[i].x_m, b.points[i].x_m);
    EXPECT_FLOAT_EQ(a.points[i].y_m, b.points[i].y_m);
    EXPECT_FLOAT_EQ(a.points[i].z_m, b.points[i].z_m);
    EXPECT_FLOAT_EQ(a.points[i].intensity, b.points[i].intensity);
    EXPECT_EQ(a.points[i].ring, b.points[i].ring);
    EXPECT_NEAR(static_cast<double>(a.points[i].stamp_ns - b.points[i].stamp_ns), 0.0, time_tol_ns);
  }
}

TEST(Pcd, BinaryRoundTripKeepsEveryField) {
  const PointCloud c = sample_cloud();
  std::stringstream ss;
  ASSERT_TRUE(write_pcd(ss, c, PcdEncoding::kBinary).is_ok());
  auto back = read_pcd(ss);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  expect_same(c, *back, 1.0);  // float seconds of a few ms: sub-ns
}

TEST(Pcd, AsciiRoundTripKeepsEveryField) {
  const PointCloud c = sample_cloud();
  std::stringstream ss;
  ASSERT_TRUE(write_pcd(ss, c, PcdEncoding::kAscii).is_ok());
  EXPECT_NE(ss.str().find("FIELDS x y z intensity ring time"), std::string::npos);
  auto back = read_pcd(ss);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  expect_same(c, *back, 1.0);
}

TEST(Pcd, ReportsTruncatedAndMalformedFiles) {
  std::stringstream ss;
  ASSERT_TRUE(write_pcd(ss, sample_cloud(), PcdEncoding::kBinary).is_ok());
  const std::string full = ss.str();
  std::istringstream cut(full.substr(0, full.size() - 100));
  EXPECT_EQ(read_pcd(cut).status().code(), StatusCode::kTruncated);
  std::istringstream no_xyz("VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_EQ(read_pcd(no_xyz).status().code(), StatusCode::kInvalidArgument);
  std::istringstream garbage("\x01\x02 garbage\n");
  EXPECT_FALSE(read_pcd(garbage).is_ok());
  std::istringstream bad_number("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 zz 3\n");
  PcdReadStats stats;
  const auto none = read_pcd(bad_number, &stats);
  ASSERT_TRUE(none.is_ok()) << none.status().to_string();
  EXPECT_TRUE(none->points.empty());
  ASSERT_EQ(stats.skipped_lines, 1U);
  EXPECT_EQ(stats.problems.at(0).line, 7U);
}

TEST(Pcd, MalformedAsciiLinesAreSkippedAndTheRestStayAligned) {
  std::stringstream ss;
  const PointCloud c = sample_cloud();
  ASSERT_TRUE(write_pcd(ss, c, PcdEncoding::kAscii).is_ok());
  std::vector<std::string> lines;
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  const std::size_t header = lines.size() - c.points.size();
  lines[header + 10] = "1.0 2.0";                   // too few values
  lines[header + 20] += " 7";                       // too many
  lines[header + 30].replace(0, 1, "x");            // not a number
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  std::istringstream in(text);
  PcdReadStats stats;
  const auto back = read_pcd(in, &stats);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(stats.skipped_lines, 3U);
  ASSERT_EQ(stats.problems.size(), 3U);
  EXPECT_EQ(stats.problems[0].line, header + 11);  // 1-based
  ASSERT_EQ(back->points.size(), c.points.size() - 3);
  // The last point is still the last point: nothing shifted.
  EXPECT_FLOAT_EQ(back->points.back().x_m, c.points.back().x_m);
  EXPECT_FLOAT_EQ(back->points.back().y_m, c.points.back().y_m);
  EXPECT_FLOAT_EQ(back->points[10].x_m, c.points[11].x_m);

  // An extra malformed line is skipped and every point still read.
  lines = std::vector<std::string>();
  std::stringstream again;
  ASSERT_TRUE(write_pcd(again, c, PcdEncoding::kAscii).is_ok());
  for (std::string l; std::getline(again, l);) lines.push_back(l);
  lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(header + 5), "garbage line");
  text.clear();
  for (const auto& l : lines) text += l + "\n";
  std::istringstream extra(text);
  const auto all = read_pcd(extra, &stats);
  ASSERT_TRUE(all.is_ok()) << all.status().to_string();
  EXPECT_EQ(stats.skipped_lines, 1U);
  EXPECT_EQ(all->points.size(), c.points.size());
}

TEST(Pcd, DataOfTheOtherEncodingIsRefused) {
  const PointCloud c = sample_cloud();
  std::stringstream ascii, binary;
  ASSERT_TRUE(write_pcd(ascii, c, PcdEncoding::kAscii).is_ok());
  ASSERT_TRUE(write_pcd(binary, c, PcdEncoding::kBinary).is_ok());
  std::string a = ascii.str(), b = binary.str();
  const std::string binary_header = b.substr(0, b.find("DATA binary\n") + 12);
  const std::string ascii_header = a.substr(0, a.find("DATA ascii\n") + 11);
  std::istringstream text_as_binary(binary_header + a.substr(ascii_header.size()));
  const auto r1 = read_pcd(text_as_binary);
  ASSERT_FALSE(r1.is_ok());
  EXPECT_NE(r1.status().message().find("data is text"), std::string::npos) << r1.status().to_string();
  std::istringstream binary_as_text(ascii_header + b.substr(binary_header.size()));
  const auto r2 = read_pcd(binary_as_text);
  ASSERT_FALSE(r2.is_ok());
  EXPECT_NE(r2.status().message().find("binary bytes"), std::string::npos) << r2.status().to_string();
  std::istringstream longer(b + std::string(64, '\x01'));
  EXPECT_FALSE(read_pcd(longer).is_ok());
}

TEST(Pcd, LeadingByteOrderMarkIsIgnored) {
  std::stringstream ss;
  ASSERT_TRUE(write_pcd(ss, sample_cloud(), PcdEncoding::kAscii).is_ok());
  std::istringstream in("\xEF\xBB\xBF" + ss.str());
  const auto back = read_pcd(in);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->points.size(), 50U);
}

TEST(Pcd, HeaderLineOfBlanksIsAnEmptyLine) {
  // Found by fuzz_pcd: a header line of spaces only was read past its (empty) word list.
  std::istringstream blanks("  ");
  EXPECT_EQ(read_pcd(blanks).status().code(), StatusCode::kInvalidArgument);
  std::istringstream cloud("FIELDS x y z\n \t \nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  auto read = read_pcd(cloud);
  ASSERT_TRUE(read.is_ok()) << read.status().to_string();
  ASSERT_EQ(read->points.size(), 1U);
  EXPECT_EQ(read->points[0].z_m, 3.0F);
}

TEST(Pcd, PointCountOfTheHeaderIsNotAllocatedBeforeTheData) {
  // Found by fuzz_pcd: POINTS (up to 2^28) and the compressed sizes were allocated before any data
  // was read, so a few hundred bytes asked for gigabytes (ASan's out-of-memory, bad_alloc elsewhere).
  const std::string header = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 268435455\nDATA ";
  std::istringstream binary(header + "binary\n" + std::string(24, '\0'));
  EXPECT_EQ(read_pcd(binary).status().code(), StatusCode::kTruncated);
  std::istringstream ascii(header + "ascii\n1 2 3\n4 5 6\n");
  EXPECT_EQ(read_pcd(ascii).status().code(), StatusCode::kTruncated);
  // Compressed: 1 GiB of packed data and 3 GiB unpacked promised by 8 bytes.
  const std::uint32_t sizes[2] = {1U << 30, 3U * 4U * 268435455U};
  std::string compressed = header + "binary_compressed\n";
  compressed.append(reinterpret_cast<const char*>(sizes), 8);
  compressed += std::string(32, '\x1f');
  std::istringstream packed(compressed);
  EXPECT_EQ(read_pcd(packed).status().code(), StatusCode::kTruncated);
  // Packed data too short to unpack to the promised size.
  const std::uint32_t small[2] = {4, 3U * 4U * 1000U};
  std::string too_short = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1000\nDATA binary_compressed\n";
  too_short.append(reinterpret_cast<const char*>(small), 8);
  too_short += std::string(4, '\0');
  std::istringstream short_in(too_short);
  EXPECT_EQ(read_pcd(short_in).status().code(), StatusCode::kInvalidArgument);
}

TEST(Pcd, ReadsNebulaReferenceCloud) {
  std::ifstream in(testing::shared_data("lidar/vlp32c_nebula/1713492677464078412_decoded_ground_truth.pcd"), std::ios::binary);
  if (!in) {
    GTEST_SKIP() << "shared data missing: lidar/vlp32c_nebula reference PCD";
  }
  auto cloud = read_pcd(in);
  ASSERT_TRUE(cloud.is_ok()) << cloud.status().to_string();
  EXPECT_EQ(cloud->points.size(), 26216U);
  for (const auto& p : cloud->points) {
    ASSERT_GT(p.distance_m, 0.39F);
    ASSERT_LT(p.distance_m, 50.01F);
  }
}

TEST(Pcd, ReadsOrganisedAsciiCloud) {
  std::ifstream in(testing::shared_data("pointclouds/autoware_ground_segmentation_test.pcd"));
  if (!in) {
    GTEST_SKIP() << "shared data missing: pointclouds/autoware_ground_segmentation_test.pcd";
  }
  auto cloud = read_pcd(in);
  ASSERT_TRUE(cloud.is_ok()) << cloud.status().to_string();
  EXPECT_EQ(cloud->points.size(), 1024U * 64U);
}

TEST(KittiBin, ReadsSharedScanAndRoundTrips) {
  std::ifstream in(testing::shared_data("pointclouds/kitti_object/velodyne/000000.bin"), std::ios::binary);
  if (!in) {
    GTEST_SKIP() << "shared data missing: KITTI velodyne 000000.bin";
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto cloud = parse_kitti_bin(bytes);
  ASSERT_TRUE(cloud.is_ok());
  EXPECT_EQ(cloud->points.size(), bytes.size() / 16);
  EXPECT_GT(cloud->points.size(), 100'000U);
  // HDL-64E on a car: most returns within 120 m, reflectance in [0, 1].
  std::size_t far = 0;
  for (const auto& p : cloud->points) {
    ASSERT_GE(p.intensity, 0.0F);
    ASSERT_LE(p.intensity, 255.0F);
    if (p.distance_m > 120.0F) ++far;
  }
  EXPECT_LT(far, cloud->points.size() / 100);
  auto back = parse_kitti_bin(encode_kitti_bin(*cloud));
  ASSERT_TRUE(back.is_ok());
  ASSERT_EQ(back->points.size(), cloud->points.size());
  for (std::size_t i = 0; i < cloud->points.size(); i += 97) {
    EXPECT_EQ(back->points[i].x_m, cloud->points[i].x_m);
    EXPECT_EQ(back->points[i].z_m, cloud->points[i].z_m);
    EXPECT_NEAR(back->points[i].intensity, cloud->points[i].intensity, 1e-3);
  }
}

TEST(KittiBin, RejectsPartialRecord) {
  const std::vector<std::uint8_t> bytes(16 * 3 + 5, 0);
  EXPECT_EQ(parse_kitti_bin(bytes).status().code(), StatusCode::kTruncated);
}

TEST(VelodyneScanCdr, RoundTripsAndRejectsTruncation) {
  VelodyneScanMessage m;
  m.header_stamp_ns = 1'713'492'677'464'078'412;
  m.frame_id = "velodyne_front";
  for (int i = 0; i < 3; ++i) {
    VelodyneScanPacket p;
    p.stamp_ns = m.header_stamp_ns + i * 1'327'104;
    p.data = testing::make_packet(static_cast<std::uint16_t>(i * 240), 20, 100, 7, 5, 0x37, 0x28);
    m.packets.push_back(p);
  }
  const auto bytes = encode_velodyne_scan_cdr(m);
  auto back = parse_velodyne_scan_cdr(bytes);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->header_stamp_ns, m.header_stamp_ns);
  EXPECT_EQ(back->frame_id, m.frame_id);
  ASSERT_EQ(back->packets.size(), 3U);
  EXPECT_EQ(back->packets[2].stamp_ns, m.packets[2].stamp_ns);
  EXPECT_EQ(back->packets[2].data, m.packets[2].data);
  for (std::size_t cut : {std::size_t{2}, std::size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_FALSE(parse_velodyne_scan_cdr(std::span(bytes).first(cut)).is_ok()) << cut;
  }
  auto huge = bytes;
  // Packet count far beyond the buffer: rejected before allocating.
  const std::size_t count_at = 4 + 8 + 4 + 16;
  huge[count_at + 3] = 0x7F;
  EXPECT_EQ(parse_velodyne_scan_cdr(huge).status().code(), StatusCode::kTruncated);
  auto unknown = bytes;
  unknown[1] = 0x09;
  EXPECT_EQ(parse_velodyne_scan_cdr(unknown).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cooptraj::lidar
