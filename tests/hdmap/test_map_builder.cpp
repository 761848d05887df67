// The map builder on a synthetic structured scene: NDT odometry, GNSS fusion, keyframes, tiles, and the
// detector's boxes kept out of the map.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cooptraj/common/error.hpp"
#include "cooptraj/hdmap/map_builder.hpp"

namespace cooptraj::hdmap {
namespace {

/// A corridor of posts and walls: static points in the map frame (ground, two side walls with
/// irregular posts, cross structures), dense enough for NDT at 1 m cells.
std::vector<Eigen::Vector3d> corridor(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> world;
  for (double x = -40; x < 200; x += 0.25) {
    for (double y = -12; y <= 12; y += 0.5) world.emplace_back(x, y, 0.02 * std::sin(0.1 * x));  // ground
    for (double z = 0; z < 3; z += 0.25) {
      world.emplace_back(x, 12.0 + 0.3 * std::sin(0.37 * x), z);  // walls with a profile
      world.emplace_back(x, -12.0 + 0.3 * std::cos(0.23 * x), z);
    }
  }
  for (int k = 0; k < 60; ++k) {  // posts at random places beside the road
    const double px = -40 + 240 * u(rng), py = (u(rng) < 0.5 ? -1 : 1) * (6 + 5 * u(rng));
    for (double a = 0; a < 6.28; a += 0.3) {
      for (double z = 0; z < 4; z += 0.2) world.emplace_back(px + 0.3 * std::cos(a), py + 0.3 * std::sin(a), z);
    }
  }
  return world;
}

/// The world seen from `T_map_sensor` within 40 m, in the sensor frame.
std::vector<MapPoint> scan_of(const std::vector<Eigen::Vector3d>& world, const Pose& T_map_sensor) {
  std::vector<MapPoint> out;
  const Pose T_sensor_map = T_map_sensor.inverse();
  for (const Eigen::Vector3d& p : world) {
    const Eigen::Vector3d q = T_sensor_map * p;
    if (q.norm() < 40) out.push_back({float(q.x()), float(q.y()), float(q.z()), 10.0F});
  }
  return out;
}

/// The body moves along +x at 10 m/s with a slow turn; pose at scan k (0.1 s apart).
Pose truth_body(int k) {
  const double t = 0.1 * k;
  return make_pose(10.0 * t, 0.5 * std::sin(0.2 * t), 0.0, 0.0, 0.0, 0.1 * std::cos(0.2 * t));
}

TEST(MapBuilder, OdometryAloneFollowsAStructuredDrive) {
  const auto world = corridor(1);
  const Pose T_base_sensor = make_pose(1.0, 0.0, 1.8, 0, 0, 0);
  MapBuildConfig config;
  MapBuilder builder(config, T_base_sensor, /*gnss_expected=*/false);
  double worst_m = 0;
  for (int k = 0; k < 100; ++k) {
    ScanInput scan;
    scan.stamp_ns = 1'000'000'000 + k * 100'000'000LL;
    // The truth relative to the first pose: without GNSS the map frame is the first body frame.
    const Pose T_first_body = truth_body(0).inverse() * truth_body(k);
    scan.points = scan_of(world, truth_body(k) * T_base_sensor);
    const auto out = builder.add_scan(std::move(scan));
    ASSERT_TRUE(out);
    EXPECT_EQ(out->row.source, PoseSource::kOdometryOnly);
    EXPECT_FALSE(out->row.gnss);
    worst_m = std::max(worst_m, (make_pose(out->row.fused).translation() - T_first_body.translation()).norm());
  }
  EXPECT_LT(worst_m, 0.3) << "100 m of odometry on a corridor";
  EXPECT_GE(builder.counts().matched, 95U);
  EXPECT_NEAR(static_cast<double>(builder.counts().keyframes), 100.0 / config.keyframe_distance_m, 2.0);
  EXPECT_NEAR(builder.counts().travelled_m, 99.0, 1.5);
}

TEST(MapBuilder, FusesGnssAndRejectsAJump) {
  const auto world = corridor(2);
  const Pose T_base_sensor = make_pose(1.0, 0.0, 1.8, 0, 0, 0);
  MapBuildConfig config;
  MapBuilder builder(config, T_base_sensor, /*gnss_expected=*/true);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  const Covariance3 rtk{0.02 * 0.02, 0, 0, 0, 0.02 * 0.02, 0, 0, 0, 0.04 * 0.04};
  int rejected_jumps = 0;
  double worst_m = 0;
  for (int k = 0; k < 80; ++k) {
    ScanInput scan;
    scan.stamp_ns = 1'000'000'000 + k * 100'000'000LL;
    scan.points = scan_of(world, truth_body(k) * T_base_sensor);
    Pose3D fix = to_pose3d(truth_body(k));
    fix.x += noise(rng);
    fix.y += noise(rng);
    const bool jump = k >= 40 && k < 45;  // multipath: 3 m east, reported as RTK fixed
    if (jump) fix.x += 3.0;
    scan.gnss = GnssFix{fix, fix_covariance(rtk, config)};
    if (k > 0) scan.motion_hint = truth_body(k - 1).inverse() * truth_body(k);
    const auto out = builder.add_scan(std::move(scan));
    ASSERT_TRUE(out);
    if (jump) rejected_jumps += out->gnss.accepted ? 0 : 1;
    if (jump) EXPECT_EQ(out->row.source, PoseSource::kGnssRejected);
    worst_m = std::max(worst_m, (make_pose(out->row.fused).translation() - truth_body(k).translation()).norm());
  }
  EXPECT_EQ(rejected_jumps, 5);
  EXPECT_LT(worst_m, 0.25);
}

TEST(MapBuilder, ScansBeforeTheFirstFixAreSkippedAndBoxesStayOutOfTheMap) {
  const auto world = corridor(3);
  MapBuildConfig config;
  config.tiles.voxel_size_m = 0.2;
  MapBuilder builder(config, Pose::Identity(), /*gnss_expected=*/true);
  ScanInput early;
  early.stamp_ns = 1;
  early.points = scan_of(world, truth_body(0));
  EXPECT_FALSE(builder.add_scan(std::move(early)));
  EXPECT_EQ(builder.counts().skipped_before_first_fix, 1U);

  ScanInput scan;
  scan.stamp_ns = 2;
  scan.points = scan_of(world, truth_body(0));
  for (int i = 0; i < 200; ++i) scan.points.push_back({8.0F + 0.01F * float(i), 0.0F, 1.0F, 50.0F});  // a "car"
  DetectedBox car;
  car.center_x = 9;
  car.center_z = 1;
  car.length = 4.5;
  car.width = 1.8;
  car.height = 1.5;
  const std::vector<DetectedBox> boxes{car};
  scan.boxes = boxes;
  const Covariance3 rtk{1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  scan.gnss = GnssFix{to_pose3d(truth_body(0)), fix_covariance(rtk, config)};
  const auto out = builder.add_scan(std::move(scan));
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->keyframe);
  EXPECT_GE(builder.counts().dynamic.in_detected_box, 200U);
  const std::vector<Tile> tiles = builder.take_all_tiles();
  std::size_t points = 0, in_car = 0;
  for (const Tile& t : tiles) {
    points += t.points.size();
    for (const MapPoint& p : t.points) in_car += (p.x > 7 && p.x < 11 && std::abs(p.y) < 0.8 && p.z > 0.5) ? 1 : 0;
  }
  EXPECT_GT(points, 1000U);
  EXPECT_EQ(in_car, 0U);
}

TEST(MapBuilder, AVehicleTheDetectorMissedIsSeenThroughLaterAndLeavesTheMap) {
  const auto world = corridor(4);
  const Pose T_base_sensor = make_pose(1.0, 0.0, 1.8, 0, 0, 0);
  MapBuildConfig config;
  config.keyframe_distance_m = 1.0;  // every scan a keyframe
  MapBuilder builder(config, T_base_sensor, /*gnss_expected=*/true);
  const Covariance3 rtk{1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  for (int k = 0; k < 12; ++k) {
    ScanInput scan;
    scan.stamp_ns = 1'000'000'000 + k * 100'000'000LL;
    const Pose T_map_body = truth_body(k);
    // A truck's side 15-19 m ahead at the first scan only (then it drove off), a building front at 40 m behind it.
    std::vector<Eigen::Vector3d> scene = world;
    for (double y = -10; y <= 10; y += 0.05) {
      for (double z = 0; z < 10; z += 0.05) scene.emplace_back(40.0, y, z);
    }
    if (k == 0) {
      for (double x = 15; x < 19.5; x += 0.1) {
        for (double z = 2.2; z < 3.5; z += 0.1) scene.emplace_back(x, 1.5, z);
      }
    }
    scan.points = scan_of(scene, T_map_body * T_base_sensor);
    scan.gnss = GnssFix{to_pose3d(T_map_body), fix_covariance(rtk, config)};
    if (k > 0) scan.motion_hint = truth_body(k - 1).inverse() * T_map_body;
    ASSERT_TRUE(builder.add_scan(std::move(scan)));
  }
  std::size_t car = 0, posts_and_walls = 0;  // the truck's voxels; the side walls' (later scans hit them)
  for (const Tile& t : builder.take_all_tiles()) {
    for (const MapPoint& p : t.points) {
      if (p.x > 15 && p.x < 19.5 && std::abs(p.y - 1.5) < 0.3 && p.z > 2.1) ++car;
      if (std::abs(std::abs(p.y) - 12) < 0.5 && p.z > 0.5) ++posts_and_walls;
    }
  }
  EXPECT_EQ(car, 0U);
  EXPECT_GT(posts_and_walls, 1000U);  // the walls stay: later scans hit them
  EXPECT_GT(builder.counts().seen_through_voxels, 0U);
}

TEST(MapBuilder, ACorruptStampIsLeftOutAndARealGapIsBridgedAtTheNextFix) {
  const auto world = corridor(5);
  const Pose T_base_sensor = make_pose(1.0, 0.0, 1.8, 0, 0, 0);
  MapBuildConfig config;
  MapBuilder builder(config, T_base_sensor, /*gnss_expected=*/true);
  const Covariance3 rtk{1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  const auto scan_at = [&](int k, TimestampNs stamp_ns) {
    ScanInput scan;
    scan.stamp_ns = stamp_ns;
    scan.points = scan_of(world, truth_body(k) * T_base_sensor);
    scan.gnss = GnssFix{to_pose3d(truth_body(k)), fix_covariance(rtk, config)};
    return builder.add_scan(std::move(scan));
  };
  const TimestampNs t0 = 1'000'000'000;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(scan_at(k, t0 + k * 100'000'000LL));
  EXPECT_FALSE(scan_at(10, t0 + 500'000'000'000LL));  // a corrupt packet's stamp, 500 s ahead: left out
  for (int k = 10; k < 15; ++k) ASSERT_TRUE(scan_at(k, t0 + k * 100'000'000LL));
  // A real 3 s gap in the recording (the vehicle drove 30 m): the first scan after it is left out, the next
  // continues the timeline at its fix.
  EXPECT_FALSE(scan_at(45, t0 + 45 * 100'000'000LL));
  const auto after = scan_at(46, t0 + 46 * 100'000'000LL);
  ASSERT_TRUE(after);
  EXPECT_LT((make_pose(after->row.fused).translation() - truth_body(46).translation()).norm(), 0.05);
  EXPECT_EQ(builder.counts().time_jumps, 2U);
  EXPECT_EQ(builder.counts().gaps_bridged, 1U);
  EXPECT_LT(builder.counts().travelled_m, 20.0);  // no motion was made up across the gaps
}

TEST(RangeImage, TellsHitsSeenThroughAndOccludedPoints) {
  std::vector<MapPoint> wall;  // a wall 20 m ahead, 10 m wide, 4 m high
  for (float y = -5; y <= 5; y += 0.05F) {
    for (float z = -1.5F; z <= 2.5F; z += 0.05F) wall.push_back({20.0F, y, z, 1.0F});
  }
  const RangeImage image(wall, RangeImageConfig{});
  EXPECT_EQ(image.classify(20.0F, 0.0F, 0.0F), FreeSpace::kHit);
  EXPECT_EQ(image.classify(10.0F, 0.0F, 0.0F), FreeSpace::kSeenThrough);  // the beam went on to the wall
  EXPECT_EQ(image.classify(30.0F, 0.0F, 0.0F), FreeSpace::kUnknown);      // behind the wall: occluded
  EXPECT_EQ(image.classify(-10.0F, 0.0F, 0.0F), FreeSpace::kUnknown);     // no return that way
  EXPECT_EQ(image.classify(19.6F, 0.0F, 0.0F), FreeSpace::kUnknown);      // within the margin: too close to call
}

TEST(MapBuilder, InvalidSettingsAreRefusedByKey) {
  MapBuildConfig config;
  config.keyframe_distance_m = 0;
  const auto p = problems(config);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.front().key, "keyframe_distance_m");
  EXPECT_THROW(MapBuilder(config, Pose::Identity(), true), ConfigError);
  config = {};
  config.max_range_m = 200;  // beyond finished_tile_distance_m: a finished tile could still grow
  EXPECT_FALSE(problems(config).empty());
}

}  // namespace
}  // namespace cooptraj::hdmap
