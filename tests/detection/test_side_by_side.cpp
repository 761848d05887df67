// People standing side by side (SideBySide): cut in two where two bodies
// meet; a solid face as wide as a car's rear and a single person are not cut.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "cooptraj/detection/detector.hpp"
#include "cooptraj/detection/side_by_side.hpp"
#include "synthetic_lidar.hpp"

namespace cooptraj::detection {
namespace {

using testing::SceneBox;

constexpr double kSensorHeight = 1.9;
constexpr double kGround = -kSensorHeight;

/// A person at (x, y): a body 0.3 m deep, 0.5 m wide, 1.5 m tall, and a head
/// 0.2 x 0.2 x 0.25 m on it.
void add_person(std::vector<SceneBox>& scene, double x, double y) {
  scene.push_back({x, y, 0.3, 0.5, 1.5, 0.0, kGround});
  scene.push_back({x, y, 0.2, 0.2, 0.25, 0.0, kGround + 1.5});
}

/// Two people side by side at `range` ahead, across the line of sight, their
/// bodies 0.3 m apart (1.3 m together: a car's length, not a pedestrian's)
/// with a hand between them at hip height.
std::vector<SceneBox> two_people(double range) {
  std::vector<SceneBox> scene;
  add_person(scene, range, -0.4);
  add_person(scene, range, 0.4);
  scene.push_back({range - 0.05, 0.0, 0.1, 0.4, 0.1, 0.0, kGround + 0.9});
  return scene;
}

/// Every point of `cloud` above the ground (the objects' returns).
std::vector<std::uint32_t> above_ground(const lidar::PointCloud& cloud) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < cloud.points.size(); ++i) {
    if (cloud.points[i].z_m > kGround + 0.1) out.push_back(i);
  }
  return out;
}

lidar::PointCloud scan(const std::vector<SceneBox>& scene, double range) {
  const double half = std::atan2(3.0, range) * 180.0 / std::numbers::pi;
  return testing::scan(scene, testing::flat_ground(kSensorHeight), testing::vlp32c_pattern(), 7, nullptr, -half, half);
}

TEST(SideBySide, CutsTwoPeopleWhereTheirBodiesMeet) {
  for (const double range : {8.0, 15.0, 22.0}) {
    const lidar::PointCloud cloud = scan(two_people(range), range);
    const auto cluster = above_ground(cloud);
    SideBySide split;
    const auto cut = split.cut(cloud, cluster, kGround, SideBySideConfig{});
    ASSERT_TRUE(cut) << "range " << range << " m, " << cluster.size() << " returns";
    // The cut runs across the line of sight (the pair's long side is along y), between the bodies.
    // Where the cut line crosses x = range.
    const double position_y = (cut->u - range * std::cos(cut->heading)) / std::sin(cut->heading);
    EXPECT_NEAR(std::abs(std::sin(cut->heading)), 1.0, 0.05) << range;
    EXPECT_NEAR(position_y, 0.0, 0.12) << range;
  }
}

TEST(SideBySide, LeavesASolidFaceAsWideAsACarsRearAndOnePerson) {
  SideBySide split;
  // A solid face 1.8 m wide, 0.6 m deep and 1.6 m tall (the pair's size): as full in the middle as at its sides.
  const lidar::PointCloud face = scan({{15.0, 0.0, 0.6, 1.8, 1.6, 0.0, kGround}}, 15.0);
  EXPECT_FALSE(split.cut(face, above_ground(face), kGround, SideBySideConfig{}));
  // A car's rear with the cabin above it: highest in the middle.
  const lidar::PointCloud rear =
      scan({{15.0, 0.0, 0.6, 1.8, 1.0, 0.0, kGround}, {15.2, 0.0, 0.4, 1.3, 0.5, 0.0, kGround + 1.0}}, 15.0);
  EXPECT_FALSE(split.cut(rear, above_ground(rear), kGround, SideBySideConfig{}));
  // One person: highest at the head.
  std::vector<SceneBox> one;
  add_person(one, 12.0, 0.0);
  const lidar::PointCloud person = scan(one, 12.0);
  EXPECT_FALSE(split.cut(person, above_ground(person), kGround, SideBySideConfig{}));
}

TEST(SideBySide, NeedsFullColumnsOnBothSides) {
  // The same pair with 1 return in 12 left: a window of a sparse cluster is empty by chance.
  const lidar::PointCloud dense = scan(two_people(15.0), 15.0);
  lidar::PointCloud sparse;
  for (std::size_t i = 0; i < dense.points.size(); i += 12) sparse.points.push_back(dense.points[i]);
  SideBySide split;
  EXPECT_FALSE(split.cut(sparse, above_ground(sparse), kGround, SideBySideConfig{}));
}

TEST(SideBySide, TheDetectorBoxesTwoPedestriansNotOneCar) {
  const lidar::PointCloud cloud = scan(two_people(15.0), 15.0);
  auto count = [](const DetectionResult& r, ObjectClass c) {
    return std::count_if(r.boxes.begin(), r.boxes.end(), [&](const DetectedBox& b) { return b.class_label == c; });
  };
  DetectorConfig config;
  config.ground.sensor_height_m = kSensorHeight;
  Detector cut(config);
  const DetectionResult r = cut.detect(cloud);
  EXPECT_EQ(r.counters.clusters_split_side_by_side, 1u);
  EXPECT_EQ(count(r, ObjectClass::kPedestrian), 2);
  EXPECT_EQ(count(r, ObjectClass::kCar), 0);

  config.cluster.split_side_by_side = false;
  Detector whole(config);
  const DetectionResult w = whole.detect(cloud);
  EXPECT_EQ(w.counters.clusters_split_side_by_side, 0u);
  EXPECT_EQ(count(w, ObjectClass::kPedestrian), 0) << "the pair is one cluster without the cut";
}

}  // namespace
}  // namespace cooptraj::detection
