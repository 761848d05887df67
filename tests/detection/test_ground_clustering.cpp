// Ground segmentation on sloped and crowned synthetic ground with curbs, and
// clustering: neighbours 1 m apart stay apart, a far car stays whole.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include "cooptraj/detection/detector.hpp"
#include "cooptraj/detection/ground_segmentation.hpp"
#include "cooptraj/detection/preprocess.hpp"
#include "synthetic_lidar.hpp"

namespace cooptraj::detection {
namespace {

using testing::GroundFn;
using testing::SceneBox;

/// How well ground and objects are told apart.
struct GroundScore {
  double ground_recall = 0;    ///< true ground points labelled ground
  double object_recall = 0;    ///< object points > 0.3 m above the ground labelled obstacle
  double flat_plane_misses = 0;  ///< true ground points a flat plane at -sensor_height + 0.2 would call obstacles
};

GroundScore score_ground(const std::vector<SceneBox>& boxes, const GroundFn& ground, const DetectorConfig& config) {
  testing::ScanTruth truth;
  const auto cloud = testing::scan(boxes, ground, testing::vlp32c_pattern(), 21, &truth);
  DetectionCounters counters;
  std::vector<std::uint32_t> roi;
  filter_roi(cloud, config.roi, roi, counters);
  GroundSegmenter seg(config.ground, config.roi.max_range_m);
  std::vector<std::uint32_t> obstacles;
  std::vector<std::uint32_t> ground_idx;
  seg.segment(cloud, roi, obstacles, &ground_idx, counters);
  std::vector<char> is_ground(cloud.points.size(), 0);
  for (const auto i : ground_idx) is_ground[i] = 1;
  std::size_t g_total = 0, g_hit = 0, o_total = 0, o_hit = 0, flat_miss = 0;
  for (const auto i : roi) {
    const auto& p = cloud.points[i];
    if (truth.object[i] < 0) {
      ++g_total;
      g_hit += is_ground[i];
      flat_miss += p.z_m > -config.ground.sensor_height_m + config.ground.ground_threshold_m ? 1 : 0;
    } else if (p.z_m - ground(p.x_m, p.y_m) > 0.3) {
      ++o_total;
      o_hit += is_ground[i] ? 0 : 1;
    }
  }
  EXPECT_GT(g_total, 1000U);
  EXPECT_GT(o_total, 100U);
  return {static_cast<double>(g_hit) / static_cast<double>(g_total),
          static_cast<double>(o_hit) / static_cast<double>(o_total),
          static_cast<double>(flat_miss) / static_cast<double>(g_total)};
}

std::vector<SceneBox> street_objects(const GroundFn& ground) {
  std::vector<SceneBox> boxes{
      {12.0, -1.5, 4.5, 1.8, 1.5, 0.05, 0},   {25.0, 2.0, 4.5, 1.8, 1.5, 0.0, 0},  {-14.0, 1.8, 4.6, 1.9, 1.6, 0.0, 0},
      {35.0, -2.0, 10.0, 2.5, 3.2, 0.0, 0},   {8.0, 8.0, 0.5, 0.5, 1.75, 0.0, 0},  {18.0, -8.5, 0.5, 0.5, 1.7, 0.0, 0},
      {-6.0, -7.5, 1.8, 0.6, 1.7, 0.0, 0}};
  for (auto& b : boxes) b.bottom_z_m = ground(b.center_x_m, b.center_y_m);
  return boxes;
}

/// Road rising 6 % ahead (falling behind), curbs of 0.15 m at |y| = 6 m, sidewalks beyond.
GroundFn sloped_ground_with_curbs() {
  return [](double x, double y) {
    double z = -1.9 + 0.06 * x;
    if (std::fabs(y) > 6.0) z += 0.15 + 0.02 * (std::fabs(y) - 6.0);
    return z;
  };
}

/// A crowned road (0.15 m crown over 5.25 m half width, centre 1.75 m left of
/// the sensor), curbs of 0.15 m at the road edges, sidewalks sloping up.
GroundFn crowned_ground_with_curbs() {
  return [](double, double y) {
    auto crown = [](double yy) {
      const double u = (yy - 1.75) / 5.25;
      return 0.15 * (1.0 - u * u);
    };
    const double u = std::fabs(y - 1.75);
    double z = -1.9 - crown(0.0);
    if (u <= 5.25) return z + crown(y);
    return z + 0.15 + 0.02 * (u - 5.25);
  };
}

TEST(GroundSegmentation, FollowsASlopedRoadWithCurbs) {
  const GroundFn ground = sloped_ground_with_curbs();
  const GroundScore s = score_ground(street_objects(ground), ground, DetectorConfig{});
  EXPECT_GT(s.ground_recall, 0.98);
  EXPECT_GT(s.object_recall, 0.95);
  // The scene is one a single flat plane gets wrong.
  EXPECT_GT(s.flat_plane_misses, 0.2);
}

TEST(GroundSegmentation, FollowsACrownedRoadWithCurbs) {
  const GroundFn ground = crowned_ground_with_curbs();
  const GroundScore s = score_ground(street_objects(ground), ground, DetectorConfig{});
  EXPECT_GT(s.ground_recall, 0.98);
  EXPECT_GT(s.object_recall, 0.95);
}

TEST(GroundSegmentation, WorksForAPoleMountedSensorWithItsHeightConfigured) {
  const GroundFn ground = [](double x, double y) { return -5.0 + 0.04 * x + 0.01 * y; };
  DetectorConfig config;
  config.ground.sensor_height_m = 5.0;
  config.roi.remove_self_vehicle = false;
  const GroundScore s = score_ground(street_objects(ground), ground, config);
  EXPECT_GT(s.ground_recall, 0.98);
  EXPECT_GT(s.object_recall, 0.95);
}

TEST(GroundSegmentation, ReportsTheLocalGroundHeight) {
  const GroundFn ground = sloped_ground_with_curbs();
  const auto cloud = testing::scan({}, ground, testing::vlp32c_pattern(), 3);
  DetectorConfig config;
  DetectionCounters counters;
  std::vector<std::uint32_t> roi, obstacles;
  filter_roi(cloud, config.roi, roi, counters);
  GroundSegmenter seg(config.ground, config.roi.max_range_m);
  seg.segment(cloud, roi, obstacles, nullptr, counters);
  for (const double x : {5.0, 15.0, 30.0}) {
    EXPECT_NEAR(seg.ground_z_at(x, 0.5), ground(x, 0.5), 0.12) << "x " << x;
  }
  EXPECT_LT(static_cast<double>(counters.points_obstacle), 0.01 * static_cast<double>(roi.size()));
}

/// Index of the cluster of `clusters` holding most points of object `object`, and that count.
std::pair<std::size_t, std::size_t> best_cluster(const std::vector<Cluster>& clusters, const testing::ScanTruth& truth,
                                                 int object) {
  std::size_t best = 0, best_n = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    std::size_t n = 0;
    for (const auto i : clusters[c]) n += truth.object[i] == object ? 1 : 0;
    if (n > best_n) {
      best_n = n;
      best = c;
    }
  }
  return {best, best_n};
}

TEST(Clustering, SeparatesTwoCarsOneMetreApartAtTenMetres) {
  for (const double yaw : {0.0, 0.3}) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    // Side by side: centres 2.8 m apart across the heading, so a 1.0 m gap.
    std::vector<SceneBox> cars{{10.0 - 1.4 * -s, 0.0 - 1.4 * c, 4.5, 1.8, 1.5, yaw, -1.9},
                               {10.0 + 1.4 * -s, 0.0 + 1.4 * c, 4.5, 1.8, 1.5, yaw, -1.9}};
    testing::ScanTruth truth;
    const auto cloud = testing::scan(cars, testing::flat_ground(1.9), testing::vlp32c_pattern(), 5, &truth);
    Detector detector(DetectorConfig{});
    const auto result = detector.detect(cloud);
    const auto [c0, n0] = best_cluster(detector.last_clusters(), truth, 0);
    const auto [c1, n1] = best_cluster(detector.last_clusters(), truth, 1);
    ASSERT_GT(n0, 50U);
    ASSERT_GT(n1, 50U);
    EXPECT_NE(c0, c1) << "yaw " << yaw;
    std::size_t cars_found = 0;
    for (const auto& b : result.boxes) cars_found += b.class_label == ObjectClass::kCar ? 1 : 0;
    EXPECT_EQ(cars_found, 2U) << "yaw " << yaw;
  }
}

TEST(Clustering, KeepsOneCarTogetherAtFiftyMetres) {
  for (const double yaw : {0.0, 0.5, 1.5}) {
    std::vector<SceneBox> car{{50.0 * std::cos(0.2), 50.0 * std::sin(0.2), 4.5, 1.8, 1.5, yaw, -1.9}};
    testing::ScanTruth truth;
    const auto cloud = testing::scan(car, testing::flat_ground(1.9), testing::vlp32c_pattern(), 8, &truth, 0, 25);
    Detector detector(DetectorConfig{});
    const auto result = detector.detect(cloud);
    std::size_t car_obstacle_points = 0;
    for (const auto& cl : detector.last_clusters()) {
      for (const auto i : cl) car_obstacle_points += truth.object[i] == 0 ? 1 : 0;
    }
    const auto [c, n] = best_cluster(detector.last_clusters(), truth, 0);
    ASSERT_GT(car_obstacle_points, 10U) << "yaw " << yaw;
    EXPECT_EQ(n, car_obstacle_points) << "yaw " << yaw << ": the car is split";
    ASSERT_EQ(result.boxes.size(), 1U) << "yaw " << yaw;
    EXPECT_LT(std::hypot(result.boxes[0].center_x - car[0].center_x_m, result.boxes[0].center_y - car[0].center_y_m), 1.0);
  }
}

TEST(Clustering, KeepsAPedestrianBesideAWallApart) {
  // A building wall along the street and a pedestrian 1 m in front of it, at
  // bearings where the gap runs partly along the line of sight.
  for (const double x : {-16.0, 12.0, 25.0}) {
    std::vector<SceneBox> scene{{0.0, -21.75, 80.0, 0.5, 6.0, 0.0, -1.9}, {x, -20.25, 0.5, 0.5, 1.75, 0.0, -1.9}};
    testing::ScanTruth truth;
    const auto cloud = testing::scan(scene, testing::flat_ground(1.9), testing::vlp32c_pattern(), 12, &truth);
    Detector detector(DetectorConfig{});
    const auto result = detector.detect(cloud);
    const auto [c, n] = best_cluster(detector.last_clusters(), truth, 1);
    ASSERT_GT(n, 10U) << "x " << x;
    for (const auto i : detector.last_clusters()[c]) ASSERT_NE(truth.object[i], 0) << "x " << x << ": merged with the wall";
    std::size_t pedestrians = 0;
    for (const auto& b : result.boxes) pedestrians += b.class_label == ObjectClass::kPedestrian ? 1 : 0;
    EXPECT_EQ(pedestrians, 1U) << "x " << x;
  }
}

TEST(Clustering, LinkDistanceGrowsWithRangeUpToItsCap) {
  ClusterConfig config;
  GridClusterer grid(config, 80.0);
  EXPECT_LT(grid.link_distance_m(10.0), 0.7);  // below the 1 m gap minus the cell diagonal
  EXPECT_GT(grid.link_distance_m(50.0), grid.link_distance_m(10.0));
  EXPECT_DOUBLE_EQ(grid.link_distance_m(1000.0), config.max_distance_m);
}

TEST(Clustering, PclReferenceFindsTheSameSeparateObjects) {
  std::vector<SceneBox> scene{{12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9},
                              {20.0, 6.0, 4.5, 1.8, 1.5, 1.2, -1.9},
                              {9.0, 4.0, 0.5, 0.5, 1.75, 0.0, -1.9}};
  const auto cloud = testing::scan(scene, testing::flat_ground(1.9), testing::vlp32c_pattern(), 9);
  DetectorConfig grid_config;
  DetectorConfig pcl_config;
  pcl_config.cluster.backend = ClusterBackend::kPclEuclidean;
  Detector grid(grid_config);
  Detector pcl(pcl_config);
  const auto a = grid.detect(cloud);
  const auto b = pcl.detect(cloud);
  auto count = [](const DetectionResult& r, ObjectClass c) {
    return std::count_if(r.boxes.begin(), r.boxes.end(), [&](const DetectedBox& x) { return x.class_label == c; });
  };
  EXPECT_EQ(count(a, ObjectClass::kCar), 2);
  EXPECT_EQ(count(b, ObjectClass::kCar), 2);
  EXPECT_EQ(count(a, ObjectClass::kPedestrian), 1);
  EXPECT_EQ(count(b, ObjectClass::kPedestrian), 1);
}

}  // namespace
}  // namespace cooptraj::detection
