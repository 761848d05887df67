// The VLP-32C simulator: packet format, geometry of the decoded points
// (the project's own VelodyneDecoder), firing timing, returns of known
// objects, occlusion, rolling shutter, fading, noise, determinism, the index.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "lidar_sim_test_support.hpp"

namespace cooptraj::sim {
namespace {

using testing::box_surface_distance;
using testing::decode;
using testing::kRotationNs;
using testing::kT0;
using testing::make_simulator;
using testing::roof_lidar;
using testing::standing_box;
using testing::to_map;

constexpr double kDeg = std::numbers::pi / 180.0;

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

/// A street: flat ground, a few parked and moving cars, a turning car, clutter.
SceneSnapshot street_scene(TimestampNs t_ns) {
  SceneSnapshot s;
  s.time_ns = t_ns;
  s.boxes.push_back(standing_box(1, 0.0, 0.0, 0.0, 4.5, 1.8, 1.5));  // the agent itself
  s.boxes.push_back(standing_box(2, 15.0, 3.5, 0.0, 4.5, 1.8, 1.5));
  SceneBox moving = standing_box(3, -20.0, -3.5, 0.0, 4.6, 1.9, 1.6);
  moving.velocity_mps = Eigen::Vector3d(25.0, 0.0, 0.0);
  s.boxes.push_back(moving);
  SceneBox turning = standing_box(4, 8.0, -12.0, 0.7, 4.4, 1.8, 1.5);
  turning.velocity_mps = Eigen::Vector3d(6.0, 5.0, 0.0);
  turning.yaw_rate_radps = 0.4;
  s.boxes.push_back(turning);
  s.boxes.push_back(standing_box(5, -35.0, 4.0, 0.3, 12.0, 2.5, 3.8, Surface::kMetal));
  s.boxes.push_back(standing_box(kClutterIdBase + 1, 30.0, -8.0, 0.0, 0.3, 0.3, 3.0, Surface::kMetal));
  s.boxes.push_back(standing_box(kClutterIdBase + 2, 0.0, 14.0, 0.0, 60.0, 0.5, 1.0, Surface::kConcrete));
  s.boxes.push_back(standing_box(kClutterIdBase + 3, -10.0, -16.0, 0.0, 3.0, 3.0, 5.0, Surface::kVegetation));
  s.boxes.push_back(standing_box(kClutterIdBase + 4, 22.0, 6.0, 0.0, 0.05, 0.5, 0.12, Surface::kPlate));
  return s;
}

TEST(LidarSimulator, PacketsAreValidVlp32cDataPacketsWithSensorClockStamps) {
  auto sim = make_simulator();
  const SceneSnapshot scene = street_scene(kT0);
  const std::int64_t offset_ns = 3'700'123'456;  // sensor clock 3.7 s ahead
  const RotationOutput out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, offset_ns, 1);
  // 100 ms / 663.552 us = 150.7 packets.
  ASSERT_GE(out.packets.size(), 150U);
  ASSERT_LE(out.packets.size(), 151U);
  constexpr std::int64_t kHourNs = 3'600'000'000'000;
  for (std::size_t i = 0; i < out.packets.size(); ++i) {
    const SimulatedPacket& p = out.packets[i];
    ASSERT_EQ(p.bytes.size(), 1206U);
    for (std::size_t b = 0; b < 12; ++b) {
      EXPECT_EQ(p.bytes[b * 100], 0xFF);
      EXPECT_EQ(p.bytes[b * 100 + 1], 0xEE);
      EXPECT_LT(u16(p.bytes.data() + b * 100 + 2), 36000);
    }
    EXPECT_EQ(p.bytes[1204], 0x37);
    EXPECT_EQ(p.bytes[1205], 0x28);
    EXPECT_EQ(p.true_stamp_ns, kT0 + static_cast<std::int64_t>(i) * LidarSimulator::kPacketPeriodNs);
    EXPECT_EQ(p.sensor_stamp_ns, p.true_stamp_ns + offset_ns);
    EXPECT_EQ(p.true_send_ns, p.true_stamp_ns + 663'552);
    EXPECT_EQ(u32(p.bytes.data() + 1200), static_cast<std::uint32_t>((p.sensor_stamp_ns % kHourNs) / 1000));
  }
  EXPECT_EQ(out.stats.packets, out.packets.size());
  EXPECT_EQ(out.stats.rays, out.packets.size() * 12 * 32);
  EXPECT_GT(out.stats.returns, out.stats.rays / 3);
  EXPECT_EQ(out.stats.returns, out.stats.ground_returns + out.stats.object_returns);
  std::uint64_t object_sum = 0;
  for (const auto& [id, n] : out.hits_per_object) object_sum += n;
  EXPECT_EQ(object_sum, out.stats.object_returns);
  EXPECT_EQ(out.ground_returns, out.stats.ground_returns);
}

TEST(LidarSimulator, TimestampFollowsTheSensorClockAcrossTheTopOfTheHour) {
  auto sim = make_simulator();
  const TimestampNs hour = (kT0 / 3'600'000'000'000 + 1) * 3'600'000'000'000;
  const TimestampNs begin = hour - 2'000'000;  // 2 ms before the full hour
  const RotationOutput out = sim.simulate(street_scene(begin), roof_lidar(begin), begin, begin + 5'000'000, 0, 1);
  ASSERT_GE(out.packets.size(), 7U);
  EXPECT_GT(u32(out.packets.front().bytes.data() + 1200), 3'599'990'000U);
  EXPECT_LT(u32(out.packets.back().bytes.data() + 1200), 4'000U);
  // The decoder puts every packet back on the true time line.
  lidar::DecoderConfig config;
  config.time_source = lidar::PacketTimeSource::kSensorTopOfHour;
  lidar::VelodyneDecoder decoder(config, lidar::default_calibration(lidar::VelodyneModel::kVlp32c));
  for (const SimulatedPacket& p : out.packets) {
    EXPECT_NEAR(static_cast<double>(decoder.packet_time(p.bytes, p.true_send_ns) - p.true_stamp_ns), 0.0, 1000.0);
  }
}

TEST(LidarSimulator, StreamIsContinuousAcrossCallsAndKeepsAzimuthPhase) {
  auto sim = make_simulator();
  const SceneSnapshot scene = street_scene(kT0);
  std::vector<SimulatedPacket> stream;
  for (int k = 0; k < 5; ++k) {
    const TimestampNs b = kT0 + k * kRotationNs;
    auto out = sim.simulate(scene, roof_lidar(kT0), b, b + kRotationNs, 0, 1);
    for (const SimulatedPacket& p : out.packets) {
      EXPECT_GE(p.true_stamp_ns, b);
      EXPECT_LT(p.true_stamp_ns, b + kRotationNs);
    }
    stream.insert(stream.end(), out.packets.begin(), out.packets.end());
  }
  // 0.5 s at 1507.1 packets / s.
  EXPECT_EQ(stream.size(), 754U);
  const double step_cdeg = sim.azimuth_step_deg() * 100.0;
  EXPECT_NEAR(sim.azimuth_step_deg(), 0.19907, 1e-4);
  std::int64_t previous = -1;
  std::size_t wraps = 0;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    if (i > 0) {
      EXPECT_EQ(stream[i].true_stamp_ns - stream[i - 1].true_stamp_ns, LidarSimulator::kPacketPeriodNs);
    }
    for (std::size_t b = 0; b < 12; ++b) {
      const std::int64_t az = u16(stream[i].bytes.data() + b * 100 + 2);
      if (previous >= 0) {
        const std::int64_t step = (az - previous + 36000) % 36000;
        EXPECT_NEAR(static_cast<double>(step), step_cdeg, 1.01) << "packet " << i << " block " << b;
        if (az < previous) ++wraps;
      }
      previous = az;
    }
  }
  EXPECT_EQ(wraps, 5U);  // 9048 firings x 0.199 deg = 1801 deg from azimuth 0
  // Overlapping and empty requests emit nothing twice.
  auto again = sim.simulate(scene, roof_lidar(kT0), kT0 + 4 * kRotationNs, kT0 + 5 * kRotationNs, 0, 1);
  EXPECT_TRUE(again.packets.empty());
  auto empty = sim.simulate(scene, roof_lidar(kT0), kT0 + 6 * kRotationNs, kT0 + 6 * kRotationNs, 0, 1);
  EXPECT_TRUE(empty.packets.empty());
}

TEST(LidarSimulator, GapBetweenCallsIsSkippedOnTheFiringGrid) {
  auto sim = make_simulator();
  const SceneSnapshot scene = street_scene(kT0);
  (void)sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 1);
  const TimestampNs later = kT0 + 3 * kRotationNs + 12'345;
  const auto out = sim.simulate(scene, roof_lidar(kT0), later, later + kRotationNs, 0, 1);
  ASSERT_FALSE(out.packets.empty());
  EXPECT_GT(out.stats.skipped_packets, 300U);
  const std::int64_t index = (out.packets.front().true_stamp_ns - kT0) / LidarSimulator::kPacketPeriodNs;
  EXPECT_EQ((out.packets.front().true_stamp_ns - kT0) % LidarSimulator::kPacketPeriodNs, 0);
  EXPECT_GE(out.packets.front().true_stamp_ns, later);
  const double expected_deg = std::fmod(static_cast<double>(index * 12) * sim.azimuth_step_deg(), 360.0);
  EXPECT_NEAR(u16(out.packets.front().bytes.data() + 2) * 0.01, expected_deg, 0.006);
}

TEST(LidarSimulator, EveryDecodedPointLiesOnTheGroundOrOnABoxSurface) {
  for (const double sigma_m : {0.0, 0.03}) {
    LidarSimConfig config;
    config.range_noise_sigma_m = sigma_m;
    auto sim = make_simulator(config);
    const SceneSnapshot scene = street_scene(kT0);
    RigidMotion motion = roof_lidar(kT0);
    motion.velocity_mps = Eigen::Vector3d(15.0, 1.0, 0.0);
    motion.angular_velocity_radps = Eigen::Vector3d(0.0, 0.0, 0.3);
    const auto out = sim.simulate(scene, motion, kT0, kT0 + kRotationNs, 0, 1);
    lidar::DecoderStats decoder_stats;
    const auto points = decode(out.packets, &decoder_stats);
    ASSERT_EQ(points.size(), out.stats.returns);
    std::size_t on_ground = 0, on_box = 0, off = 0;
    for (const lidar::LidarPoint& p : points) {
      const Eigen::Vector3d m = to_map(p, motion);
      // Range noise and quantisation along the beam; the 0.01 deg azimuth
      // grid of the packet across it.
      const double tol = 5.0 * sigma_m + 0.006 + 0.0003 * p.distance_m;
      if (std::fabs(m.z() - scene.ground.z_at(m.x(), m.y())) < tol) {
        ++on_ground;
        continue;
      }
      bool hit = false;
      for (const SceneBox& b : scene.boxes) {
        if (b.id == 1) continue;
        if (std::fabs(box_surface_distance(b, scene.time_ns, p.stamp_ns, m)) < tol) hit = true;
      }
      if (hit)
        ++on_box;
      else
        ++off;
    }
    EXPECT_EQ(off, 0U) << "sigma " << sigma_m;
    EXPECT_GT(on_box, 1000U);
    EXPECT_GT(on_ground, 10000U);
    // Points hitting both (box bottoms) count as ground, so the box count is a lower bound.
    EXPECT_LE(on_box, out.stats.object_returns);
    EXPECT_EQ(decoder_stats.no_return, out.stats.rays - out.stats.returns);
  }
}

TEST(LidarSimulator, FiresAbout1808SequencesPerRotationAtSixHundredRpm) {
  for (const double rpm : {300.0, 600.0, 1200.0}) {
    LidarSimConfig config;
    config.rpm = rpm;
    auto sim = make_simulator(config);
    const SceneSnapshot scene = street_scene(kT0);
    const DurationNs rotation_ns = static_cast<DurationNs>(60e9 / rpm);
    lidar::AssemblerConfig assembler_config;
    lidar::RotationAssembler assembler(assembler_config);
    std::vector<lidar::Rotation> rotations;
    for (int k = 0; k < 3; ++k) {
      const TimestampNs b = kT0 + k * rotation_ns;
      const auto out = sim.simulate(scene, roof_lidar(kT0), b, b + rotation_ns, 0, 1);
      const auto points = decode(out.packets);
      assembler.add(points, rotations);
    }
    ASSERT_GE(rotations.size(), 2U) << rpm;
    const lidar::Rotation& r = rotations[1];
    EXPECT_TRUE(r.complete);
    std::set<std::uint16_t> firing_azimuths;
    for (const auto& p : r.cloud.points) firing_azimuths.insert(p.firing_azimuth_cdeg);
    const double expected = 60.0 / rpm / 55.296e-6;  // 1808.4 at 600 rpm
    EXPECT_NEAR(static_cast<double>(firing_azimuths.size()), expected, 2.0) << rpm;
    // Consecutive firing azimuths of one laser differ by the step.
    std::vector<float> ring0;
    for (const auto& p : r.cloud.points) {
      if (p.laser_id == 0) ring0.push_back(p.azimuth_deg);
    }
    ASSERT_GT(ring0.size(), 100U);
    const double step = rpm / 60.0 * 360.0 * 55.296e-6;
    std::size_t steps = 0;
    for (std::size_t i = 1; i < ring0.size(); ++i) {
      const double d = std::fmod(ring0[i] - ring0[i - 1] + 360.0, 360.0);
      if (d < 5.0) {
        EXPECT_NEAR(d, step, 0.011);
        ++steps;
      }
    }
    EXPECT_GT(steps, 100U);
  }
}

/// Number of the 32 beams whose elevation from height `z_m` meets the
/// vertical interval [z_lo, z_hi] at horizontal distance `d_m`.
std::size_t beams_between(double z_m, double d_near_m, double d_far_m, double z_lo, double z_hi) {
  const auto cal = lidar::default_calibration(lidar::VelodyneModel::kVlp32c);
  // The near face spans [z_lo, z_hi] at d_near; the roof continues to d_far at z_hi.
  const double lo = std::atan2(z_lo - z_m, d_near_m);
  const double hi = std::max(std::atan2(z_hi - z_m, d_near_m), std::atan2(z_hi - z_m, d_far_m));
  std::size_t n = 0;
  for (const auto& l : cal.lasers) n += (l.vert_correction_rad > lo && l.vert_correction_rad < hi) ? 1 : 0;
  return n;
}

TEST(LidarSimulator, CarAtThirtyMetresGetsTheExpectedNumberOfReturns) {
  LidarSimConfig config;
  auto sim = make_simulator(config);
  SceneSnapshot scene;
  scene.time_ns = kT0;
  // Broadside: 4.5 m long across the view, 1.8 m deep, near face at 30 m.
  scene.boxes.push_back(standing_box(42, 30.9, 0.0, std::numbers::pi / 2, 4.5, 1.8, 1.5));
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  const std::size_t beams = beams_between(1.9, 30.0, 31.8, 0.0, 1.5);
  const double firings = 2.0 * std::atan2(2.25, 30.0) / (sim.azimuth_step_deg() * kDeg);
  const double expected = static_cast<double>(beams) * firings;
  EXPECT_EQ(beams, 8U);  // -3.333 .. -1.0 deg
  EXPECT_NEAR(expected, 345.0, 10.0);
  EXPECT_GT(out.returns_of(42), 0.85 * expected);
  EXPECT_LT(out.returns_of(42), 1.15 * expected);
  ASSERT_EQ(out.hits_per_object.size(), 1U);
  EXPECT_EQ(out.hits_per_object[0].first, 42U);

  // Rear view (1.8 m wide) gets proportionally fewer.
  auto sim2 = make_simulator(config);
  SceneSnapshot rear = scene;
  rear.boxes[0] = standing_box(43, 32.25, 0.0, 0.0, 4.5, 1.8, 1.5);
  const auto out2 = sim2.simulate(rear, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  const double rear_expected = static_cast<double>(beams_between(1.9, 30.0, 34.5, 0.0, 1.5)) * 2.0 *
                               std::atan2(0.9, 30.0) / (sim2.azimuth_step_deg() * kDeg);
  EXPECT_GT(out2.returns_of(43), 0.8 * rear_expected);
  EXPECT_LT(out2.returns_of(43), 1.2 * rear_expected);
}

TEST(LidarSimulator, CarBehindATruckGetsNoReturns) {
  auto sim = make_simulator();
  SceneSnapshot scene;
  scene.time_ns = kT0;
  scene.boxes.push_back(
      standing_box(10, 20.0, 0.0, std::numbers::pi / 2, 12.0, 2.5, 4.0, Surface::kMetal));  // truck, broadside
  scene.boxes.push_back(standing_box(11, 35.0, 1.0, 0.0, 4.5, 1.8, 1.5));                   // car hidden behind it
  scene.boxes.push_back(standing_box(12, 35.0, 15.0, 0.0, 4.5, 1.8, 1.5));                  // car in the open
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  EXPECT_GT(out.returns_of(10), 500U);
  EXPECT_EQ(out.returns_of(11), 0U);
  EXPECT_GT(out.returns_of(12), 50U);
  // Without the truck the hidden car is seen.
  auto sim2 = make_simulator();
  scene.boxes.erase(scene.boxes.begin());
  const auto out2 = sim2.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  EXPECT_GT(out2.returns_of(11), 100U);
}

TEST(LidarSimulator, OwnBodyIsSkippedOnlyWhenNamed) {
  SceneSnapshot scene;
  scene.time_ns = kT0;
  scene.boxes.push_back(standing_box(7, 0.0, 0.0, 0.0, 4.5, 1.8, 1.5));  // lidar 0.4 m above its roof
  auto a = make_simulator();
  const auto seen = a.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  auto b = make_simulator();
  const auto skipped = b.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 7);
  EXPECT_EQ(skipped.returns_of(7), 0U);
  EXPECT_TRUE(skipped.hits_per_object.empty());
  // Below min_range the roof gives no return, but its far parts do.
  EXPECT_GT(seen.returns_of(7) + seen.stats.too_close, 1000U);
  EXPECT_GT(skipped.ground_returns, seen.ground_returns);
}

TEST(LidarSimulator, RollingShutterPointsOfAStaticWallAreConsistent) {
  LidarSimConfig config;
  config.range_noise_sigma_m = 0.0;
  auto sim = make_simulator(config);
  SceneSnapshot scene;
  scene.time_ns = kT0;
  scene.ground.z0_m = -100.0;  // out of sight: only the walls
  // Walls at x = 25 (ahead) and y = +-12 (beside) of a lidar driving east at 30 m/s, turning.
  scene.boxes.push_back(standing_box(kClutterIdBase + 1, 25.25, 0.0, 0.0, 0.5, 80.0, 30.0, Surface::kConcrete));
  scene.boxes.push_back(standing_box(kClutterIdBase + 2, 0.0, 12.25, 0.0, 50.0, 0.5, 30.0, Surface::kConcrete));
  scene.boxes.back().centre_m.z() = -5.0;
  scene.boxes.front().centre_m.z() = -5.0;
  RigidMotion motion = roof_lidar(kT0);
  motion.velocity_mps = Eigen::Vector3d(30.0, 0.0, 0.0);
  motion.angular_velocity_radps = Eigen::Vector3d(0.0, 0.0, 0.5);
  const auto out = sim.simulate(scene, motion, kT0, kT0 + kRotationNs, 0, 0);
  const auto points = decode(out.packets);
  ASSERT_GT(points.size(), 5000U);
  double worst_rolling = 0.0, worst_fixed = 0.0;
  const Eigen::Isometry3d T_start = motion.pose_at(kT0);
  for (const auto& p : points) {
    const Eigen::Vector3d rolling = to_map(p, motion);
    const Eigen::Vector3d fixed = T_start * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
    auto wall_distance = [&](const Eigen::Vector3d& m) {
      return std::min(std::fabs(box_surface_distance(scene.boxes[0], kT0, kT0, m)),
                      std::fabs(box_surface_distance(scene.boxes[1], kT0, kT0, m)));
    };
    worst_rolling = std::max(worst_rolling, wall_distance(rolling));
    worst_fixed = std::max(worst_fixed, wall_distance(fixed));
  }
  EXPECT_LT(worst_rolling, 0.03);
  EXPECT_GT(worst_fixed, 1.0);  // ~3 m of travel during the sweep
}

TEST(LidarSimulator, MovingBoxIsHitWhereItIsAtEachFiring) {
  LidarSimConfig config;
  config.range_noise_sigma_m = 0.0;
  auto sim = make_simulator(config);
  SceneSnapshot scene;
  scene.time_ns = kT0 - 50'000'000;  // snapshot 50 ms before the sweep
  SceneBox car = standing_box(5, 10.0, -20.0, std::numbers::pi / 2, 4.5, 1.8, 1.5);
  car.velocity_mps = Eigen::Vector3d(0.0, 40.0, 0.0);  // crossing at 40 m/s
  scene.boxes.push_back(car);
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  const auto points = decode(out.packets);
  std::size_t on_car = 0, on_static_car = 0, off = 0;
  SceneBox frozen = car;
  frozen.velocity_mps.setZero();
  for (const auto& p : points) {
    const Eigen::Vector3d m = to_map(p, roof_lidar(kT0));
    const bool ground = std::fabs(m.z()) < 0.02;
    const bool moving = std::fabs(box_surface_distance(car, scene.time_ns, p.stamp_ns, m)) < 0.02;
    if (moving && !ground) ++on_car;
    if (!moving && !ground) ++off;
    if (std::fabs(box_surface_distance(frozen, scene.time_ns, kT0, m)) < 0.02 && !ground) ++on_static_car;
  }
  EXPECT_EQ(off, 0U);
  EXPECT_GT(on_car, 50U);
  EXPECT_GE(on_car + 10, out.stats.object_returns);  // a few hits at its bottom edge count as ground here
  EXPECT_LT(on_static_car, on_car / 4);
}

TEST(LidarSimulator, ReturnsFadeWithRangeAndLowReflectivity) {
  auto wall_returns = [](double distance_m, double reflectivity) {
    LidarSimConfig config;
    config.surfaces[static_cast<std::size_t>(Surface::kConcrete)].reflectivity = reflectivity;
    auto sim = make_simulator(config);
    SceneSnapshot scene;
    scene.time_ns = kT0;
    scene.ground.z0_m = -1000.0;
    // Wide, tall wall facing the lidar; its angular size falls with range, so
    // count per ray that reaches it (a box 10 x the range across and high).
    scene.boxes.push_back(standing_box(kClutterIdBase, distance_m + 0.5, 0.0, 0.0, 1.0, 0.8 * distance_m,
                                       0.6 * distance_m, Surface::kConcrete));
    scene.boxes.back().centre_m.z() = 1.9;
    const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
    return static_cast<double>(out.stats.returns) / static_cast<double>(out.stats.returns + out.stats.faded);
  };
  EXPECT_GT(wall_returns(50.0, 0.5), 0.99);
  EXPECT_GT(wall_returns(150.0, 0.5), 0.95);
  EXPECT_LT(wall_returns(150.0, 0.03), 0.02);  // r50 = 200 sqrt(0.3) = 110 m
  EXPECT_GT(wall_returns(80.0, 0.03), 0.9);
  const double mid = wall_returns(110.0, 0.03);
  EXPECT_GT(mid, 0.3);
  EXPECT_LT(mid, 0.7);
  // Beyond max range nothing returns.
  LidarSimConfig config;
  auto sim = make_simulator(config);
  SceneSnapshot far;
  far.time_ns = kT0;
  far.ground.z0_m = -1000.0;
  far.boxes.push_back(standing_box(kClutterIdBase, 210.0, 0.0, 0.0, 1.0, 200.0, 200.0, Surface::kPlate));
  const auto out = sim.simulate(far, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  EXPECT_EQ(out.stats.returns, 0U);
}

TEST(LidarSimulator, RangeNoiseHasTheConfiguredSigma) {
  for (const double sigma_m : {0.03, 0.10}) {
    LidarSimConfig config;
    config.range_noise_sigma_m = sigma_m;
    auto sim = make_simulator(config, 99);
    SceneSnapshot scene;
    scene.time_ns = kT0;
    scene.ground.z0_m = -1000.0;
    scene.boxes.push_back(standing_box(kClutterIdBase, 20.5, 0.0, 0.0, 1.0, 30.0, 20.0, Surface::kConcrete));
    scene.boxes.back().centre_m.z() = 1.9;
    const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
    const auto points = decode(out.packets);
    ASSERT_GT(points.size(), 3000U);
    double sum = 0, sum2 = 0;
    for (const auto& p : points) {
      const double r = std::sqrt(p.x_m * p.x_m + p.y_m * p.y_m + p.z_m * p.z_m);
      const double true_r = 20.0 * r / p.x_m;  // along the beam to the plane x = 20
      sum += r - true_r;
      sum2 += (r - true_r) * (r - true_r);
    }
    const double n = static_cast<double>(points.size());
    const double mean = sum / n;
    const double sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.005);
    EXPECT_NEAR(sd, sigma_m, 0.1 * sigma_m);
  }
}

TEST(LidarSimulator, RandomDropRemovesTheConfiguredShare) {
  LidarSimConfig config;
  config.drop_probability = 0.3;
  auto sim = make_simulator(config);
  const auto out = sim.simulate(street_scene(kT0), roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 1);
  const double share =
      static_cast<double>(out.stats.dropped) / static_cast<double>(out.stats.dropped + out.stats.returns);
  EXPECT_NEAR(share, 0.3, 0.01);
}

TEST(LidarSimulator, IntensityFollowsSurfaceIncidenceAndRange) {
  LidarSimConfig config;
  auto sim = make_simulator(config);
  SceneSnapshot scene;
  scene.time_ns = kT0;
  scene.boxes.push_back(standing_box(kClutterIdBase + 1, 10.0, 0.0, 0.0, 0.1, 1.0, 4.0, Surface::kPlate));
  scene.boxes.push_back(standing_box(kClutterIdBase + 2, 0.0, 10.0, 0.0, 1.0, 0.1, 4.0, Surface::kPaint));
  scene.boxes.push_back(standing_box(kClutterIdBase + 3, 0.0, -60.0, 0.0, 4.0, 0.1, 8.0, Surface::kPaint));
  // Seen at azimuth -135 deg with its face normal at 165 deg: 60 deg incidence.
  scene.boxes.push_back(standing_box(kClutterIdBase + 4, -10.0, -10.0, 75.0 * kDeg, 6.0, 0.1, 4.0, Surface::kPaint));
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  const auto points = decode(out.packets);
  std::map<int, std::vector<float>> by_sector;
  for (const auto& p : points) {
    const Eigen::Vector3d m = to_map(p, roof_lidar(kT0));
    if (m.z() < 0.05) {
      by_sector[0].push_back(p.intensity);
      continue;
    }
    if (m.x() > 9.0)
      by_sector[1].push_back(p.intensity);  // plate
    else if (m.y() > 9.0)
      by_sector[2].push_back(p.intensity);  // paint, normal, 10 m
    else if (m.y() < -50.0)
      by_sector[3].push_back(p.intensity);  // paint, normal, 60 m
    else if (m.x() < -5.0 && m.y() < -5.0)
      by_sector[4].push_back(p.intensity);  // paint, oblique
  }
  for (int s = 0; s < 5; ++s) ASSERT_FALSE(by_sector[s].empty()) << s;
  auto mean = [](const std::vector<float>& v) {
    double m = 0;
    for (float x : v) m += x;
    return m / static_cast<double>(v.size());
  };
  for (float v : by_sector[1]) EXPECT_GT(v, 100.0F);  // retro-reflective range
  for (float v : by_sector[2]) EXPECT_LE(v, 100.0F);
  EXPECT_NEAR(mean(by_sector[2]), 49.0, 2.0);               // 50 x exp(-10/400), near normal
  EXPECT_LT(mean(by_sector[3]), mean(by_sector[2]));        // range
  EXPECT_LT(mean(by_sector[4]), mean(by_sector[2]) - 8.0);  // incidence: 1 - 0.6 (1 - cos 60) = 0.7
  EXPECT_LT(mean(by_sector[0]), 12.0);                      // asphalt at grazing incidence
}

TEST(LidarSimulator, SameSeedGivesIdenticalBytesDifferentSeedDoesNot) {
  auto run = [](std::uint64_t seed, double bucket_deg) {
    LidarSimConfig config;
    config.drop_probability = 0.05;
    config.index_bucket_deg = bucket_deg;
    auto sim = make_simulator(config, seed);
    RigidMotion motion = roof_lidar(kT0);
    motion.velocity_mps = Eigen::Vector3d(20.0, 0.0, 0.0);
    std::vector<std::uint8_t> bytes;
    for (int k = 0; k < 2; ++k) {
      const auto out =
          sim.simulate(street_scene(kT0), motion, kT0 + k * kRotationNs, kT0 + (k + 1) * kRotationNs, 5, 1);
      for (const auto& p : out.packets) bytes.insert(bytes.end(), p.bytes.begin(), p.bytes.end());
    }
    return bytes;
  };
  const auto a = run(1234, 0.5);
  EXPECT_EQ(a, run(1234, 0.5));
  EXPECT_NE(a, run(1235, 0.5));
  // The index is only a speed-up: other bucket widths give the same bytes.
  EXPECT_EQ(a, run(1234, 0.05));
  EXPECT_EQ(a, run(1234, 45.0));
}

TEST(LidarSimulator, IndexTestsFewBoxesPerRay) {
  SceneSnapshot scene;
  scene.time_ns = kT0;
  // A ring of 150 posts and cars around the lidar.
  for (int i = 0; i < 150; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 150.0;
    const double r = 15.0 + 1.1 * i;
    scene.boxes.push_back(
        standing_box(static_cast<ObjectId>(i + 2), r * std::cos(a), r * std::sin(a), a, 4.5, 1.8, 1.5));
  }
  auto sim = make_simulator();
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 0);
  EXPECT_LT(static_cast<double>(out.stats.box_tests) / static_cast<double>(out.stats.rays), 3.0);
  EXPECT_GT(out.hits_per_object.size(), 100U);
}

TEST(LidarSimulator, BadInputIsCountedNotFatal) {
  auto sim = make_simulator();
  SceneSnapshot scene = street_scene(kT0);
  scene.boxes[2].centre_m.x() = std::nan("");
  scene.boxes[3].length_m = -1.0;
  const auto out = sim.simulate(scene, roof_lidar(kT0), kT0, kT0 + kRotationNs, 0, 1);
  EXPECT_EQ(out.stats.invalid_boxes, 2U);
  EXPECT_EQ(out.returns_of(3), 0U);
  EXPECT_GT(out.returns_of(2), 0U);
  RigidMotion broken = roof_lidar(kT0);
  broken.velocity_mps.x() = std::numeric_limits<double>::infinity();
  const auto out2 = sim.simulate(scene, broken, kT0 + kRotationNs, kT0 + 2 * kRotationNs, 0, 1);
  EXPECT_FALSE(out2.packets.empty());  // the stream goes on, without returns
  EXPECT_EQ(out2.stats.returns, 0U);
  EXPECT_EQ(out2.stats.invalid_poses, out2.stats.firings);
  const auto out3 = sim.simulate(scene, roof_lidar(kT0), kT0 + 5 * kRotationNs, kT0 + 4 * kRotationNs, 0, 1);
  EXPECT_TRUE(out3.packets.empty());
}

TEST(LidarSimulator, RejectsInvalidConfiguration) {
  auto cal = lidar::default_calibration(lidar::VelodyneModel::kVlp32c);
  LidarSimConfig c;
  c.rpm = 100;
  EXPECT_THROW(LidarSimulator(c, cal, 1), ConfigError);
  c = {};
  c.model = lidar::VelodyneModel::kHdl32e;
  EXPECT_THROW(LidarSimulator(c, cal, 1), ConfigError);
  c = {};
  c.drop_probability = 1.0;
  EXPECT_THROW(LidarSimulator(c, cal, 1), ConfigError);
  c = {};
  c.surfaces[0].reflectivity = 0.0;
  EXPECT_THROW(LidarSimulator(c, cal, 1), ConfigError);
  c = {};
  c.max_range_m = 300.0;  // beyond 65535 x 4 mm
  EXPECT_THROW(LidarSimulator(c, cal, 1), ConfigError);
  EXPECT_THROW(LidarSimulator({}, lidar::default_calibration(lidar::VelodyneModel::kVlp16), 1), ConfigError);
}

TEST(LidarSimulator, DefaultCalibrationMatchesTheRealVlp32cCalibration) {
  const std::filesystem::path path = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "lidar/calibration/VLP32.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared test data absent: " << path;
  std::ifstream in(path);
  const auto real = lidar::parse_calibration_yaml(in, path.string(), 32);
  const auto table = lidar::default_calibration(lidar::VelodyneModel::kVlp32c);
  ASSERT_EQ(real.lasers.size(), 32U);
  EXPECT_DOUBLE_EQ(real.distance_resolution_m, table.distance_resolution_m);
  for (std::size_t i = 0; i < 32; ++i) {
    EXPECT_NEAR(real.lasers[i].vert_correction_rad / kDeg, table.lasers[i].vert_correction_rad / kDeg, 0.01) << i;
    EXPECT_NEAR(real.lasers[i].rot_correction_rad / kDeg, table.lasers[i].rot_correction_rad / kDeg, 0.01) << i;
    EXPECT_EQ(real.lasers[i].ring, table.lasers[i].ring) << i;
  }
}

}  // namespace
}  // namespace cooptraj::sim
