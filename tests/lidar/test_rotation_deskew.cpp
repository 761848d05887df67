// Rotation assembly with a cut angle, and motion deskew against hand-computed motion.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cooptraj/lidar/deskew.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "lidar_test_support.hpp"

namespace cooptraj::lidar {
namespace {

// A VLP-16 spinning at 600 rpm: 0.2 deg per 55.296 us firing, 0.4 deg per block.
std::vector<std::vector<std::uint8_t>> spin_packets(std::uint16_t start_cdeg, std::size_t n) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto az = static_cast<std::uint16_t>((start_cdeg + i * 12 * 40) % 36000);
    const auto us = static_cast<std::uint32_t>(1000 + i * 12 * 110.592);
    out.push_back(testing::make_packet(az, 40, 5000, 1, us, 0x37, 0x22));
  }
  return out;
}

TEST(RotationAssembler, CutsRotationsAtTheCutAngle) {
  DecoderConfig dc;
  dc.model = VelodyneModel::kVlp16;
  dc.time_source = PacketTimeSource::kSensorTopOfHour;
  VelodyneDecoder decoder(dc, default_calibration(VelodyneModel::kVlp16));
  AssemblerConfig ac;
  ac.cut_angle_deg = 90.0;
  RotationAssembler assembler(ac);
  // 75 packets = 360 deg per rotation; 200 packets from 0 deg = 2.67 turns.
  std::vector<Rotation> done;
  std::vector<LidarPoint> pts;
  const TimestampNs t0 = 1'796'976'000'000'000'000;
  for (const auto& pkt : spin_packets(0, 200)) {
    pts.clear();
    ASSERT_TRUE(decoder.decode(pkt, t0, pts).is_ok());
    assembler.add(pts, done);
  }
  ASSERT_EQ(done.size(), 3U);  // partial 0..90, full 90..90, full 90..90; the rest is in progress
  EXPECT_FALSE(done[0].complete);
  EXPECT_TRUE(done[1].complete);
  EXPECT_TRUE(done[2].complete);
  for (std::size_t r = 1; r < 3; ++r) {
    const auto& cloud = done[r].cloud;
    EXPECT_EQ(cloud.points.front().firing_azimuth_cdeg, 9000);
    EXPECT_EQ(cloud.points.back().firing_azimuth_cdeg, 8960);
    EXPECT_EQ(cloud.points.size(), 900U * 32U);  // 900 blocks x 32 channels
    EXPECT_EQ(cloud.stamp_ns, cloud.points.front().stamp_ns);
    // 900 blocks of 110.592 us; the last point is laser 15 of the 2nd sequence.
    EXPECT_NEAR(static_cast<double>(cloud.points.back().stamp_ns - cloud.stamp_ns),
                (899 * 110.592 + 55.296 + 15 * 2.304) * 1e3, 2e3);
  }
  auto rest = assembler.flush();
  ASSERT_TRUE(rest.has_value());
  EXPECT_FALSE(rest->complete);
  EXPECT_FALSE(assembler.flush().has_value());
}

TEST(RotationAssembler, PacketBoundaryModeKeepsWholePackets) {
  AssemblerConfig ac;
  ac.cut_angle_deg = 180.0;
  ac.cut_on_packet_boundary = true;
  RotationAssembler assembler(ac);
  std::vector<Rotation> done;
  auto point = [](std::uint16_t az, TimestampNs t) {
    LidarPoint p;
    p.firing_azimuth_cdeg = az;
    p.stamp_ns = t;
    return p;
  };
  // Packet A starts before the cut and runs past it; packet B starts after it.
  const std::vector<LidarPoint> a = {point(17900, 0), point(17990, 10), point(18010, 20)};
  const std::vector<LidarPoint> b = {point(18050, 30), point(18100, 40)};
  assembler.add(a, done);
  EXPECT_TRUE(done.empty());
  assembler.add(b, done);
  ASSERT_EQ(done.size(), 1U);
  // The whole of packet A, including its firing past the cut.
  ASSERT_EQ(done[0].cloud.points.size(), 3U);
  EXPECT_EQ(done[0].cloud.points.back().firing_azimuth_cdeg, 18010);
}

TEST(RotationAssembler, EndsRotationOnClockJumpAndGap) {
  RotationAssembler assembler(AssemblerConfig{});
  std::vector<Rotation> done;
  LidarPoint p;
  p.firing_azimuth_cdeg = 1000;
  p.stamp_ns = 1'000'000'000;
  assembler.add(std::span(&p, 1), done);
  p.stamp_ns = 500'000'000;  // backwards
  assembler.add(std::span(&p, 1), done);
  p.stamp_ns = 5'000'000'000;  // forward gap
  assembler.add(std::span(&p, 1), done);
  EXPECT_EQ(done.size(), 2U);
  EXPECT_EQ(assembler.stats().clock_jumps, 1U);
  EXPECT_EQ(assembler.stats().time_gaps, 1U);
  EXPECT_EQ(assembler.stats().complete, 0U);
}

LidarPoint at(float x, float y, float z, TimestampNs t) {
  LidarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  p.stamp_ns = t;
  return p;
}

TEST(Deskew, StraightMotionShiftsByDistanceTravelled) {
  PointCloud cloud;
  // A point seen 50 ms after the reference while driving 10 m/s forward lies 0.5 m further ahead.
  cloud.points = {at(10.0F, 2.0F, 1.0F, 1'050'000'000), at(-3.0F, 0.0F, 0.0F, 950'000'000)};
  deskew(cloud, EgoMotion{10.0, 0.0, 0.2, 0.0}, 1'000'000'000);
  EXPECT_NEAR(cloud.points[0].x_m, 10.5, 1e-5);
  EXPECT_NEAR(cloud.points[0].y_m, 2.0, 1e-5);
  EXPECT_NEAR(cloud.points[0].z_m, 1.01, 1e-5);
  EXPECT_NEAR(cloud.points[1].x_m, -3.5, 1e-5);
  EXPECT_EQ(cloud.points[0].stamp_ns, 1'050'000'000);
}

TEST(Deskew, PureYawRotatesPoints) {
  PointCloud cloud;
  cloud.points = {at(1.0F, 0.0F, 0.0F, 100'000'000)};
  deskew(cloud, EgoMotion{0.0, 0.0, 0.0, 1.0}, 0);  // 1 rad/s for 0.1 s
  EXPECT_NEAR(cloud.points[0].x_m, std::cos(0.1), 1e-6);
  EXPECT_NEAR(cloud.points[0].y_m, std::sin(0.1), 1e-6);
}

TEST(Deskew, TurningMotionFollowsTheArc) {
  // Driving 10 m/s on a circle with yaw rate 0.5 rad/s (radius 20 m); after
  // dt = 0.1 s the sensor sits at (R sin(w dt), R (1 - cos(w dt))) facing w dt.
  const double v = 10.0, w = 0.5, dt = 0.1, R = v / w;
  PointCloud cloud;
  cloud.points = {at(5.0F, 1.0F, 0.0F, 100'000'000)};
  deskew(cloud, EgoMotion{v, 0.0, 0.0, w}, 0);
  const double yaw = w * dt;
  const double sx = R * std::sin(yaw), sy = R * (1.0 - std::cos(yaw));
  EXPECT_NEAR(cloud.points[0].x_m, sx + std::cos(yaw) * 5.0 - std::sin(yaw) * 1.0, 1e-5);
  EXPECT_NEAR(cloud.points[0].y_m, sy + std::sin(yaw) * 5.0 + std::cos(yaw) * 1.0, 1e-5);
  // The static world point recovered from two sightings at different times agrees.
  PointCloud later;
  later.points = {at(5.0F, 1.0F, 0.0F, 0)};
  deskew(later, EgoMotion{v, 0.0, 0.0, w}, 0);
  EXPECT_NEAR(later.points[0].x_m, 5.0, 1e-6);
}

}  // namespace
}  // namespace cooptraj::lidar
