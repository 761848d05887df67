// The agent's detection stage with the cnn_seg backend: clusters from the
// segmentation (a seam here; the network path is tested in test_cnn_segmenter)
// become boxes through the shared box fitting, with the CNN's class and score.
#include "cooptraj/edge/detection_stage.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::edge {
namespace {

/// Points on the visible faces (rear and left side) of a box seen from the origin, plus flat ground.
lidar::PointCloud scene(std::vector<std::vector<std::uint32_t>>& truth_clusters) {
  lidar::PointCloud cloud;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto add = [&](double x, double y, double z) {
    lidar::LidarPoint p;
    p.x_m = static_cast<float>(x);
    p.y_m = static_cast<float>(y);
    p.z_m = static_cast<float>(z);
    p.intensity = 40;
    p.distance_m = static_cast<float>(std::sqrt(x * x + y * y + z * z));
    cloud.points.push_back(p);
    return static_cast<std::uint32_t>(cloud.points.size() - 1);
  };
  for (double x = -30; x <= 30; x += 0.4) {
    for (double y = -15; y <= 15; y += 0.4) add(x, y, -1.9 + 0.01 * u(rng));
  }
  // Car A: rear at x = 12, 4.5 x 1.8 m, centred on y = 0; car B: a truck's rear at x = 20, y = 6.
  for (const auto& [x0, y0, len, wid, hgt] :
       std::vector<std::array<double, 5>>{{12, 0, 4.5, 1.8, 1.5}, {20, 6, 10, 2.5, 3.5}}) {
    std::vector<std::uint32_t> idx;
    for (double z = -1.6; z <= -1.9 + hgt; z += 0.1) {
      for (double y = y0 - wid / 2; y <= y0 + wid / 2; y += 0.1) idx.push_back(add(x0, y, z));
      for (double x = x0; x <= x0 + len; x += 0.1) idx.push_back(add(x, y0 - wid / 2, z));
    }
    truth_clusters.push_back(idx);
  }
  return cloud;
}

TEST(DetectionStage, CnnClustersBecomeBoxesWithTheCnnClassAndScore) {
  std::vector<std::vector<std::uint32_t>> clusters;
  const lidar::PointCloud cloud = scene(clusters);
  DetectionStageConfig config;
  std::size_t calls = 0;
  DetectionStage stage(config, [&](const lidar::PointCloud& c) {
    ++calls;
    EXPECT_EQ(c.points.size(), cloud.points.size());
    std::vector<cnn_seg::CnnCluster> out;
    out.push_back({clusters[0], 0.9F, ObjectClass::kCar});
    out.push_back({clusters[1], 0.7F, ObjectClass::kTruck});
    out.push_back({{0, 1, 999'999'999}, 0.5F, ObjectClass::kPedestrian});  // bad indices: skipped, not a crash
    return out;
  });
  const detection::DetectionResult r = stage.detect(cloud);
  EXPECT_EQ(calls, 1U);
  ASSERT_EQ(r.boxes.size(), 2U);
  const DetectedBox& car = r.boxes[0].center_x < r.boxes[1].center_x ? r.boxes[0] : r.boxes[1];
  const DetectedBox& truck = &car == &r.boxes[0] ? r.boxes[1] : r.boxes[0];
  EXPECT_EQ(car.class_label, ObjectClass::kCar);
  EXPECT_EQ(truck.class_label, ObjectClass::kTruck);
  EXPECT_NEAR(car.center_x, 12 + 2.25, 0.4);
  EXPECT_NEAR(car.center_y, 0, 0.3);
  EXPECT_NEAR(truck.center_x, 25, 0.8);
  EXPECT_GT(car.score, 0.45F);  // the mean of the fit's and the CNN's score
  EXPECT_LE(car.score, 0.95F);
}

TEST(DetectionStage, GeometricBackendIsTheDetector) {
  std::vector<std::vector<std::uint32_t>> clusters;
  const lidar::PointCloud cloud = scene(clusters);
  DetectionStage stage(DetectionStageConfig{});
  const detection::DetectionResult r = stage.detect(cloud);
  EXPECT_EQ(r.boxes.size(), 2U);
}

TEST(DetectionStage, ConfigReadsBackendAndCnnSectionBesideTheDetectorKeys) {
  const auto c = config::load_string<DetectionStageConfig>(
      "backend: cnn_seg\ncnn_seg: {model_path: /models/cnnseg.onnx, rows: 512, cols: 512, range_m: 70}\n"
      "ground: {sensor_height_m: 1.85}\n",
      "agent.yaml");
  EXPECT_EQ(c.backend, DetectionStageConfig::Backend::kCnnSeg);
  EXPECT_EQ(c.cnn.model.model_path, "/models/cnnseg.onnx");
  EXPECT_EQ(c.cnn.features.rows, 512);
  EXPECT_FLOAT_EQ(c.cnn.features.range_m, 70.0F);
  EXPECT_DOUBLE_EQ(c.detector.ground.sensor_height_m, 1.85);
  EXPECT_THROW((void)config::load_string<DetectionStageConfig>("backend: cnn_seg\n", "agent.yaml"), ConfigError);
  EXPECT_THROW((void)config::load_string<DetectionStageConfig>("cnn_seg: {rows: 512}\n", "agent.yaml"), ConfigError);
  // A missing model file is one clear error naming it.
  DetectionStageConfig missing = c;
  missing.cnn.model.model_path = "/nonexistent/cnnseg.onnx";
  try {
    DetectionStage stage(missing);
    ADD_FAILURE() << "no error for a missing model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cnnseg.onnx"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cooptraj::edge
