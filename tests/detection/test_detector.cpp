// The whole pipeline on bad input (empty clouds, NaN / inf points, a wall,
// 1-2 point clusters, bad cluster indices) and its configuration.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "cooptraj/detection/box_fitting.hpp"
#include "cooptraj/detection/clustering.hpp"
#include "cooptraj/detection/detector.hpp"
#include "cooptraj/detection/ground_segmentation.hpp"
#include "synthetic_lidar.hpp"

namespace cooptraj::detection {
namespace {

using testing::SceneBox;

lidar::PointCloud street(std::uint32_t seed) {
  return testing::scan({{12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9}}, testing::flat_ground(1.9), testing::vlp32c_pattern(),
                       seed, nullptr, -60, 60);
}

lidar::LidarPoint at(float x, float y, float z) {
  lidar::LidarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  return p;
}

TEST(Detector, AnEmptyCloudGivesNoBoxes) {
  Detector d(DetectorConfig{});
  const auto r = d.detect(lidar::PointCloud{});
  EXPECT_TRUE(r.boxes.empty());
  EXPECT_EQ(r.counters.points_in, 0U);
  EXPECT_EQ(r.counters.clusters, 0U);
}

TEST(Detector, DropsAndCountsNonFinitePoints) {
  auto cloud = street(1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 50; ++i) cloud.points.push_back(at(nan, 1.0F, 0.0F));
  for (int i = 0; i < 30; ++i) cloud.points.push_back(at(3.0F, -inf, 0.0F));
  for (int i = 0; i < 20; ++i) cloud.points.push_back(at(3.0F, 1.0F, inf));
  Detector d(DetectorConfig{});
  const auto r = d.detect(cloud);
  EXPECT_EQ(r.counters.points_non_finite, 100U);
  ASSERT_EQ(r.boxes.size(), 1U);
  EXPECT_EQ(r.boxes[0].class_label, ObjectClass::kCar);
  // A cloud of nothing but NaN.
  lidar::PointCloud all_nan;
  all_nan.points.assign(1000, at(nan, nan, nan));
  const auto r2 = d.detect(all_nan);
  EXPECT_TRUE(r2.boxes.empty());
  EXPECT_EQ(r2.counters.points_non_finite, 1000U);
  EXPECT_EQ(d.totals().points_non_finite, 1100U);
}

TEST(Detector, RemovesTheSelfVehicleAndPointsOutsideTheRegionOfInterest) {
  auto cloud = street(2);
  const std::size_t n = cloud.points.size();
  for (int i = 0; i < 40; ++i) cloud.points.push_back(at(1.0F + 0.02F * static_cast<float>(i), 0.3F, -0.5F));  // own bonnet
  cloud.points.push_back(at(200.0F, 0.0F, 0.0F));  // beyond max range
  cloud.points.push_back(at(10.0F, 0.0F, 8.0F));   // above max z
  Detector d(DetectorConfig{});
  const auto r = d.detect(cloud);
  EXPECT_EQ(r.counters.points_in, n + 42);
  EXPECT_EQ(r.counters.points_self_vehicle, 40U);
  EXPECT_GE(r.counters.points_outside_roi, 2U);
  ASSERT_EQ(r.boxes.size(), 1U);
}

TEST(Detector, DropsAWallAsOneOversizedCluster) {
  // A 60 m wall 8 m to the left, and a car.
  const auto cloud = testing::scan({{10.0, 8.5, 60.0, 0.3, 3.5, 0.0, -1.9}, {12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9}},
                                   testing::flat_ground(1.9), testing::vlp32c_pattern(), 3);
  Detector d(DetectorConfig{});
  const auto r = d.detect(cloud);
  EXPECT_GE(r.counters.clusters_oversized, 1U);
  for (const auto& b : r.boxes) EXPECT_LT(b.length, DetectorConfig{}.box.max_footprint_m);
  std::size_t cars = 0;
  for (const auto& b : r.boxes) cars += b.class_label == ObjectClass::kCar ? 1 : 0;
  EXPECT_EQ(cars, 1U);
}

TEST(Detector, CountsOneAndTwoPointClustersWithoutBoxes) {
  lidar::PointCloud cloud;
  for (int i = 0; i < 5; ++i) cloud.points.push_back(at(5.0F + 4.0F * static_cast<float>(i), 3.0F, -1.0F));
  for (int i = 0; i < 3; ++i) {
    cloud.points.push_back(at(-8.0F, -5.0F + 5.0F * static_cast<float>(i), -1.0F));
    cloud.points.push_back(at(-8.0F, -4.9F + 5.0F * static_cast<float>(i), -1.0F));
  }
  Detector d(DetectorConfig{});
  const auto r = d.detect(cloud);
  EXPECT_TRUE(r.boxes.empty());
  EXPECT_EQ(r.counters.clusters, 8U);
  EXPECT_EQ(r.counters.clusters_too_few_points, 8U);
}

TEST(Detector, FitsGivenClustersAndCountsBadIndices) {
  testing::ScanTruth truth;
  auto cloud = testing::scan({{12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9}}, testing::flat_ground(1.9),
                             testing::vlp32c_pattern(), 4, &truth, -60, 60);
  Cluster car;
  for (std::uint32_t i = 0; i < truth.object.size(); ++i) {
    if (truth.object[i] == 0) car.push_back(i);
  }
  cloud.points.push_back(at(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  Cluster with_bad = car;
  with_bad.push_back(static_cast<std::uint32_t>(cloud.points.size() - 1));  // the NaN point
  with_bad.push_back(9'999'999);                                            // out of range
  const std::vector<Cluster> clusters{car, with_bad, Cluster{}, Cluster{0}};
  DetectorConfig config;
  config.max_overlap_of_smaller = 1.0;  // both copies of the car are kept (no fragment suppression)
  Detector d(config);
  const auto r = d.detect_clusters(cloud, clusters);
  EXPECT_EQ(r.counters.clusters_bad_indices, 1U);
  EXPECT_EQ(r.counters.clusters_too_few_points, 2U);
  ASSERT_EQ(r.boxes.size(), 2U);
  EXPECT_EQ(r.boxes[0], r.boxes[1]);
  EXPECT_EQ(r.boxes[0].class_label, ObjectClass::kCar);
  EXPECT_NEAR(r.boxes[0].center_x, 12.0, 0.5);
}

// Over-segmentation: a part of a car's points as a second cluster gives a box
// inside the car's box; it is dropped and counted. Two cars side by side in
// adjacent lanes (boxes 3.7 m apart) both stay.
TEST(Detector, DropsABoxMostlyInsideTheBoxOfMorePoints) {
  testing::ScanTruth truth;
  auto cloud = testing::scan({{12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9}, {12.0, 0.7, 4.5, 1.8, 1.5, 0.2, -1.9}},
                             testing::flat_ground(1.9), testing::vlp32c_pattern(), 4, &truth, -60, 60);
  Cluster car, other, fragment;
  for (std::uint32_t i = 0; i < truth.object.size(); ++i) {
    if (truth.object[i] == 0) car.push_back(i);
    if (truth.object[i] == 1) other.push_back(i);
  }
  ASSERT_GT(car.size(), 40u);
  // The car's points nearest its centre: a fragment well inside its box.
  for (const auto i : car) {
    if (std::abs(cloud.points[i].x_m - 12.0) < 1.0) fragment.push_back(i);
  }
  ASSERT_GE(fragment.size(), 5u);
  Detector d(DetectorConfig{});
  const auto r = d.detect_clusters(cloud, std::vector<Cluster>{fragment, car, other});
  EXPECT_EQ(r.counters.boxes_overlap_suppressed, 1U);
  ASSERT_EQ(r.boxes.size(), 2U);
  EXPECT_EQ(r.boxes[0].point_count, car.size());
  EXPECT_EQ(r.boxes[1].point_count, other.size());
  EXPECT_EQ(d.last_clusters().size(), 2U);
  // Off: all three.
  DetectorConfig off;
  off.max_overlap_of_smaller = 1.0;
  Detector keep_all(off);
  EXPECT_EQ(keep_all.detect_clusters(cloud, std::vector<Cluster>{fragment, car, other}).boxes.size(), 3U);
}

// A car straight ahead on the rotation seam: its right half fired at the
// start of the rotation, its left half at the end, 98 ms later, when the car
// (keeping pace with the sensor, moved by deskewing) is 2.6 m further: one
// smeared cluster. Only the side with more points is fitted, at its time.
TEST(Detector, KeepsOneSideOfAClusterOnTheRotationSeam) {
  testing::ScanTruth truth;
  auto cloud = testing::scan({{20.0, 0.3, 4.5, 1.8, 1.5, 0.0, -1.9}}, testing::flat_ground(1.9),
                             testing::vlp32c_pattern(), 5, &truth, -60, 60);
  Cluster car;
  std::size_t late = 0;
  for (std::uint32_t i = 0; i < truth.object.size(); ++i) {
    lidar::LidarPoint& p = cloud.points[i];
    const bool left = p.y_m >= 0.0F;
    p.stamp_ns = cloud.stamp_ns + (left ? 98 : 1) * kNsPerMs;
    if (truth.object[i] != 0) continue;
    car.push_back(i);
    if (left) {
      p.x_m += 2.6F;
      ++late;
    }
  }
  ASSERT_GT(late, car.size() / 2) << "the car sits left of the seam: the late side is larger";
  const std::vector<Cluster> clusters{car};
  DetectorConfig off;
  off.seam_gap_ns = 0;
  const auto smeared = Detector(off).detect_clusters(cloud, clusters);
  ASSERT_EQ(smeared.boxes.size(), 1U);
  // Stamped between the two firings, at a time the car was at neither place.
  EXPECT_GT(smeared.boxes[0].capture_offset_ns, 30 * kNsPerMs);
  EXPECT_LT(smeared.boxes[0].capture_offset_ns, 70 * kNsPerMs);

  const auto r = Detector(DetectorConfig{}).detect_clusters(cloud, clusters);
  EXPECT_EQ(r.counters.clusters_split_at_seam, 1U);
  ASSERT_EQ(r.boxes.size(), 1U);
  EXPECT_EQ(r.boxes[0].capture_offset_ns, 98 * kNsPerMs);
  EXPECT_EQ(r.boxes[0].point_count, late);
  // The late rear face (x = 20 - 2.25 + 2.6 = 20.35), nothing of the early one.
  EXPECT_NEAR(r.boxes[0].center_x, 20.4, 0.3);
}

// The same car's two sides as two clusters (deskewing put them 2.6 m apart):
// two boxes at opposite ends of the rotation, one object seen twice. The box
// of fewer points goes. A car 12 m further on stays.
TEST(Detector, DropsTheSmallerOfTwoBoxesOfOneObjectOnTheSeam) {
  testing::ScanTruth truth;
  auto cloud = testing::scan({{20.0, 0.3, 4.5, 1.8, 1.5, 0.0, -1.9}, {34.0, -0.3, 4.5, 1.8, 1.5, 0.0, -1.9}},
                             testing::flat_ground(1.9), testing::vlp32c_pattern(), 6, &truth, -60, 60);
  Cluster early_side, late_side, other;
  for (std::uint32_t i = 0; i < truth.object.size(); ++i) {
    lidar::LidarPoint& p = cloud.points[i];
    const bool left = p.y_m >= 0.0F;
    p.stamp_ns = cloud.stamp_ns + (left ? 98 : 1) * kNsPerMs;
    if (truth.object[i] == 1) {
      other.push_back(i);
    } else if (truth.object[i] == 0) {
      if (left) {
        p.x_m += 2.6F;
        late_side.push_back(i);
      } else {
        early_side.push_back(i);
      }
    }
  }
  ASSERT_GT(late_side.size(), early_side.size());
  const std::vector<Cluster> clusters{early_side, late_side, other};
  DetectorConfig off;
  off.seam_twin_speed_mps = 0;
  off.max_overlap_of_smaller = 1.0;
  EXPECT_EQ(Detector(off).detect_clusters(cloud, clusters).boxes.size(), 3U);

  const auto r = Detector(DetectorConfig{}).detect_clusters(cloud, clusters);
  EXPECT_EQ(r.counters.boxes_seam_twins, 1U);
  ASSERT_EQ(r.boxes.size(), 2U);
  std::size_t late_boxes = 0;
  for (const DetectedBox& b : r.boxes) {
    if (b.center_x < 30) {
      EXPECT_EQ(b.point_count, late_side.size()) << "the side with more points stays";
      ++late_boxes;
    }
  }
  EXPECT_EQ(late_boxes, 1U);
}

TEST(Detector, CanDropUnknownAndLowScoreBoxes) {
  const auto cloud = testing::scan({{6.0, 3.0, 0.3, 0.3, 4.0, 0.0, -1.9}, {12.0, -3.0, 4.5, 1.8, 1.5, 0.2, -1.9}},
                                   testing::flat_ground(1.9), testing::vlp32c_pattern(), 3, nullptr, -60, 60);
  DetectorConfig config;
  config.keep_unknown = false;
  Detector d(config);
  const auto r = d.detect(cloud);
  EXPECT_EQ(r.counters.boxes_unknown_dropped, 1U);
  ASSERT_EQ(r.boxes.size(), 1U);
  config.keep_unknown = true;
  config.min_score = 0.999F;
  Detector strict(config);
  const auto r2 = strict.detect(cloud);
  EXPECT_TRUE(r2.boxes.empty());
  EXPECT_EQ(r2.counters.boxes_low_score, 2U);
}

TEST(DetectorConfig, RejectsOutOfRangeValuesWithTheFieldName) {
  DetectorConfig c;
  c.roi.max_range_m = -1;
  try {
    Detector d(c);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("roi"), std::string::npos) << e.what();
  }
  DetectorConfig g;
  g.ground.sector_count = 1;
  EXPECT_THROW(Detector{g}, ConfigError);
  DetectorConfig k;
  k.cluster.cell_size_m = 0.001;
  EXPECT_THROW(Detector{k}, ConfigError);
}

TEST(DetectorConfig, ARangeOnceOnlyInTheBindingIsCheckedForAConfigBuiltInCode) {
  DetectorConfig c;
  c.max_overlap_of_smaller = 1.5;
  try {
    Detector d(c);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "detector config: max_overlap_of_smaller: must be in [0, 1] (got 1.5)");
  }
  // The stages' constructors run their section's check, the one the file's binding runs.
  BoxFitConfig box;
  box.occlusion_sector_deg = 20.0;
  try {
    BoxFitter fitter(box);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "box fitting: occlusion_sector_deg: must be in [0.01, 10] (got 20)");
  }
  GroundConfig ground;
  ground.bin_length_m = 0.01;
  EXPECT_THROW((GroundSegmenter{ground, 50.0}), ConfigError);
  ClusterConfig cluster;
  cluster.split_min_vehicle_length_m = -1.0;
  try {
    GridClusterer clusterer(cluster, 50.0);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "grid clustering: split_min_vehicle_length_m: must be >= 0 (got -1)");
  }
  // A file names the full key.
  try {
    (void)config::load_string<DetectorConfig>("box:\n  car: {min_length_m: -1}\n", "det.yaml");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "det.yaml:2:23: box.car.min_length_m: must be >= 0 (got -1)");
  }
}

TEST(DetectorConfig, LoadsFromYamlAndNamesFileAndKeyOfAnUnknownKey) {
  const auto c = config::load_string<DetectorConfig>(
      "ground:\n  sensor_height_m: 5.0\ncluster:\n  backend: pcl_euclidean\nbox:\n  heading: l_shape\n"
      "  car: {typical_length_m: 4.2}\n",
      "det.yaml");
  EXPECT_DOUBLE_EQ(c.ground.sensor_height_m, 5.0);
  EXPECT_EQ(c.cluster.backend, ClusterBackend::kPclEuclidean);
  EXPECT_EQ(c.box.heading, HeadingMethod::kLShape);
  EXPECT_DOUBLE_EQ(c.box.car.typical_length_m, 4.2);
  EXPECT_DOUBLE_EQ(c.box.car.max_width_m, DetectorConfig{}.box.car.max_width_m);
  try {
    (void)config::load_string<DetectorConfig>("ground:\n  sensor_hieght_m: 5.0\n", "det.yaml");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("det.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("ground.sensor_hieght_m"), std::string::npos) << what;
  }
  EXPECT_THROW((void)config::load_string<DetectorConfig>("cluster: {backend: kdtree}\n", "det.yaml"), ConfigError);
}

}  // namespace
}  // namespace cooptraj::detection
