// The whole path — feature map -> OpenCV DNN -> cluster2d — on models built
// here (1x1 convolutions with chosen weights, so every output is known), and
// the errors of missing / unreadable / wrong-shape models.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "cooptraj/cnn_seg/cnn_segmenter.hpp"
#include "cooptraj/common/error.hpp"
#include "test_model.hpp"

namespace cooptraj::cnn_seg {
namespace {

using lidar::LidarPoint;
using test::LinearHead;
using test::TestNet;
using ::testing::HasSubstr;

// Apollo blob planes.
constexpr std::size_t kMaxH = 0, kMeanH = 1, kTopI = 4, kNonEmpty = 7;

constexpr int kCells = 32;      // 32 x 32 cells
constexpr float kRangeM = 8.0F;  // of 0.5 m

FeatureMapConfig grid() {
  FeatureMapConfig f;
  f.rows = kCells;
  f.cols = kCells;
  f.range_m = kRangeM;
  return f;
}

// offset_row = mean height [m] (so a cell's points' height says where its
// centre is), offset_col = 0, objectness = non-empty, confidence = top
// intensity, height = 1 m everywhere, class: car = top intensity,
// pedestrian = 1 - top intensity.
TestNet known_net(bool with_offsets = true) {
  TestNet net;
  net.rows = kCells;
  net.cols = kCells;
  LinearHead offset = LinearHead::zeros("instance_pt", 2);
  if (with_offsets) offset.weight[0][kMeanH] = 1.0F;
  LinearHead objectness = LinearHead::zeros("category_score", 1);
  objectness.weight[0][kNonEmpty] = 1.0F;
  LinearHead confidence = LinearHead::zeros("confidence_score", 1);
  confidence.weight[0][kTopI] = 1.0F;
  LinearHead height = LinearHead::zeros("height_pt", 1);
  height.bias[0] = 1.0F;
  LinearHead cls = LinearHead::zeros("class_score", 5);
  cls.weight[1][kTopI] = 1.0F;
  cls.weight[4][kTopI] = -1.0F;
  cls.bias[4] = 1.0F;
  net.heads = {offset, objectness, confidence, height, cls};
  return net;
}

CnnSegConfig config_for(const std::string& model_path) {
  CnnSegConfig c;
  c.features = grid();
  c.model.model_path = model_path;
  return c;  // cluster: Apollo defaults (objectness 0.5, confidence 0.1, height 0.5 m, 3 points)
}

// Two objects: A (intensity 200) in column 16, rows 7, 8, 9 and 11 (row 10
// empty), whose heights make rows 7, 9 and 11 point at row 8, plus one high
// point in row 8; B (intensity 51) in column 8, rows 20-21, flat. NaN and
// far-away points are mixed in.
struct Scene {
  std::vector<LidarPoint> cloud;
  std::vector<std::uint32_t> a_rows_7_to_9;
  std::vector<std::uint32_t> a_row_11;
  std::uint32_t a_high_point = 0;
  std::vector<std::uint32_t> b;
  std::uint64_t nan_points = 0;
};

Scene two_objects() {
  Scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.1F, 0.1F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto add = [&](int row, int col, float z, float intensity) {
    LidarPoint p;
    p.x_m = kRangeM - (static_cast<float>(row) + 0.5F) * 0.5F + jitter(rng);
    p.y_m = kRangeM - (static_cast<float>(col) + 0.5F) * 0.5F + jitter(rng);
    p.z_m = z;
    p.intensity = intensity;
    s.cloud.push_back(p);
    return static_cast<std::uint32_t>(s.cloud.size() - 1);
  };
  auto add_nan = [&] {
    LidarPoint p;
    p.x_m = nan;
    p.z_m = 0.0F;
    s.cloud.push_back(p);
    ++s.nan_points;
  };
  add_nan();
  for (int i = 0; i < 3; ++i) s.a_rows_7_to_9.push_back(add(7, 16, 0.5F, 200.0F));    // +1 cell -> row 8
  for (int i = 0; i < 9; ++i) s.a_rows_7_to_9.push_back(add(8, 16, 0.0F, 200.0F));    // centre
  s.a_high_point = add(8, 16, 2.0F, 200.0F);  // mean height 0.2 m: still rounds to row 8
  add_nan();
  for (int i = 0; i < 3; ++i) s.a_rows_7_to_9.push_back(add(9, 16, -0.5F, 200.0F));   // -1 cell -> row 8
  for (int i = 0; i < 3; ++i) s.a_row_11.push_back(add(11, 16, -1.5F, 200.0F));       // -3 cells -> row 8
  for (int i = 0; i < 3; ++i) s.b.push_back(add(20, 8, 0.0F, 51.0F));
  add_nan();
  for (int i = 0; i < 3; ++i) s.b.push_back(add(21, 8, 0.0F, 51.0F));
  LidarPoint far;
  far.x_m = 40.0F;
  s.cloud.push_back(far);
  std::sort(s.a_rows_7_to_9.begin(), s.a_rows_7_to_9.end());
  return s;
}

std::vector<std::uint32_t> merged(std::vector<std::uint32_t> a, const std::vector<std::uint32_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  return a;
}

void expect_two_objects(CnnSegmenter& seg, const Scene& s) {
  std::vector<CnnCluster> clusters;
  const Status status = seg.segment(s.cloud, clusters);
  ASSERT_TRUE(status.is_ok()) << status.to_string();
  ASSERT_EQ(clusters.size(), 2U);
  // A: the offsets pull rows 7, 9 and 11 (across the empty row 10) to row 8;
  // the 2 m point is above height (1 m) + 0.5 m and is dropped.
  EXPECT_EQ(clusters[0].point_indices, merged(s.a_rows_7_to_9, s.a_row_11));
  EXPECT_NEAR(clusters[0].score, 200.0F / 255.0F, 1e-5F);
  EXPECT_EQ(clusters[0].label, ObjectClass::kCar);
  EXPECT_EQ(clusters[1].point_indices, s.b);
  EXPECT_NEAR(clusters[1].score, 51.0F / 255.0F, 1e-5F);
  EXPECT_EQ(clusters[1].label, ObjectClass::kPedestrian);
  EXPECT_EQ(seg.last_cluster_stats().points_above_height, 1U);
  EXPECT_EQ(seg.stats().non_finite, s.nan_points);
  EXPECT_EQ(seg.stats().outside_grid, 1U);
  EXPECT_EQ(seg.stats().frames_failed, 0U);
  // The network really ran: its outputs are the chosen maps of the features.
  const CnnOutputs& out = seg.last_outputs();
  const std::size_t row8 = 8 * kCells + 16;
  EXPECT_NEAR(out.objectness[row8], 1.0F, 1e-6F);
  EXPECT_NEAR(out.offset_m[7 * kCells + 16], 0.5F, 1e-6F);
  EXPECT_NEAR(out.offset_m[11 * kCells + 16], -1.5F, 1e-6F);
  EXPECT_NEAR(out.height_m[0], 1.0F, 1e-6F);
}

TEST(CnnSegmenter, OnnxModelSegmentsTwoObjectsAlongTheirCentreOffsets) {
  const test::TempDir dir;
  const auto path = dir / "known.onnx";
  test::write_file(path, test::onnx_bytes(known_net()));
  CnnSegmenter seg(config_for(path.string()));
  expect_two_objects(seg, two_objects());
}

TEST(CnnSegmenter, CaffePrototxtModelGivesTheSameClusters) {
  const test::TempDir dir;
  const auto path = dir / "known.prototxt";
  const std::string text = test::caffe_prototxt(known_net());
  test::write_file(path, std::vector<unsigned char>(text.begin(), text.end()));
  CnnSegmenter seg(config_for(path.string()));
  expect_two_objects(seg, two_objects());
}

TEST(CnnSegmenter, CaffeModelWithWeightsGivesTheSameClusters) {
  const test::TempDir dir;
  const auto weights = dir / "known.caffemodel";
  const auto prototxt = dir / "deploy.prototxt";
  const test::CaffeFiles files = test::caffe_conv_files(known_net());
  test::write_file(weights, files.caffemodel);
  test::write_file(prototxt, std::vector<unsigned char>(files.prototxt.begin(), files.prototxt.end()));
  CnnSegConfig cfg = config_for(weights.string());
  cfg.model.config_path = prototxt.string();
  CnnSegmenter seg(cfg);
  expect_two_objects(seg, two_objects());
}

TEST(CnnSegmenter, WithoutOffsetsEachConnectedBlobIsItsOwnCluster) {
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net(/*with_offsets=*/false));
  bytes.source = "memory:no-offsets";
  CnnSegmenter seg(config_for(""), bytes);
  const Scene s = two_objects();
  std::vector<CnnCluster> clusters;
  ASSERT_TRUE(seg.segment(s.cloud, clusters).is_ok());
  ASSERT_EQ(clusters.size(), 3U);
  EXPECT_EQ(clusters[0].point_indices, s.a_rows_7_to_9);
  EXPECT_EQ(clusters[1].point_indices, s.a_row_11);
  EXPECT_EQ(clusters[2].point_indices, s.b);
}

TEST(CnnSegmenter, ConfidenceThresholdRemovesTheDimObject) {
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net());
  CnnSegConfig cfg = config_for("");
  cfg.cluster.confidence_threshold = 0.5F;  // B scores 0.2
  CnnSegmenter seg(cfg, bytes);
  const Scene s = two_objects();
  std::vector<CnnCluster> clusters;
  ASSERT_TRUE(seg.segment(s.cloud, clusters).is_ok());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].label, ObjectClass::kCar);
  EXPECT_EQ(seg.last_cluster_stats().dropped_low_score, 1U);
}

TEST(CnnSegmenter, EmptyAndAllNanCloudsGiveNoClusters) {
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net());
  CnnSegmenter seg(config_for(""), bytes);
  std::vector<CnnCluster> clusters{CnnCluster{}};
  ASSERT_TRUE(seg.segment(std::vector<LidarPoint>{}, clusters).is_ok());
  EXPECT_TRUE(clusters.empty());
  std::vector<LidarPoint> nans(50);
  for (auto& p : nans) p.z_m = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(seg.segment(nans, clusters).is_ok());
  EXPECT_TRUE(clusters.empty());
  EXPECT_EQ(seg.stats().non_finite, 50U);
  EXPECT_EQ(seg.stats().frames, 2U);
}

// Apollo's default grid (640 x 640 over 120 m) with a random 100k-point cloud:
// indices are valid and disjoint; prints the time per frame.
TEST(CnnSegmenter, RunsOnApolloDefaultGrid) {
  TestNet net = known_net();
  net.rows = 640;
  net.cols = 640;
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(net);
  CnnSegConfig cfg;
  CnnSegmenter seg(cfg, bytes);
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> xy(-70.0F, 70.0F);
  std::uniform_real_distribution<float> z(-2.0F, 2.0F);
  std::uniform_real_distribution<float> in(0.0F, 255.0F);
  std::vector<LidarPoint> cloud(100000);
  for (auto& p : cloud) {
    p.x_m = xy(rng);
    p.y_m = xy(rng);
    p.z_m = z(rng);
    p.intensity = in(rng);
  }
  std::vector<CnnCluster> clusters;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(seg.segment(cloud, clusters).is_ok());
  const auto ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ timing ] 640x640 grid, 100k points: " << ms << " ms, " << clusters.size() << " clusters\n";
  EXPECT_FALSE(clusters.empty());
  std::set<std::uint32_t> seen;
  for (const auto& c : clusters) {
    EXPECT_GE(c.point_indices.size(), cfg.cluster.min_points);
    for (const std::uint32_t i : c.point_indices) {
      ASSERT_LT(i, cloud.size());
      EXPECT_TRUE(seen.insert(i).second) << "point " << i << " in two clusters";
    }
  }
}

TEST(CnnModelErrors, MissingModelFileIsAnIoErrorNamingTheFile) {
  const test::TempDir dir;
  const std::string path = (dir / "absent.onnx").string();
  try {
    CnnSegmenter seg(config_for(path));
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("no such file"));
  }
}

TEST(CnnModelErrors, EmptyOrDirectoryModelIsAnIoError) {
  const test::TempDir dir;
  const auto empty = dir / "empty.onnx";
  test::write_file(empty, {});
  EXPECT_THROW(CnnSegmenter{config_for(empty.string())}, IoError);
  const auto folder = dir / "folder.onnx";
  std::filesystem::create_directory(folder);
  EXPECT_THROW(CnnSegmenter{config_for(folder.string())}, IoError);
}

TEST(CnnModelErrors, UnparsableModelIsAConfigErrorNamingTheFile) {
  const test::TempDir dir;
  const auto path = dir / "garbage.onnx";
  test::write_file(path, std::vector<unsigned char>{'n', 'o', 't', ' ', 'o', 'n', 'n', 'x', 0xff, 0x01});
  try {
    CnnSegmenter seg(config_for(path.string()));
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
}

TEST(CnnModelErrors, WrongOutputShapeIsAConfigErrorNamingFileAndOutput) {
  TestNet net = known_net();
  net.heads[4] = LinearHead::zeros("class_score", 3);  // 3 class planes, config says 5
  const test::TempDir dir;
  const auto path = dir / "three_classes.onnx";
  test::write_file(path, test::onnx_bytes(net));
  try {
    CnnSegmenter seg(config_for(path.string()));
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("class_score"));
    EXPECT_THAT(e.what(), HasSubstr("[1, 3, 32, 32]"));
  }
}

TEST(CnnModelErrors, ModelForOtherInputChannelsIsAConfigError) {
  TestNet net = known_net();
  net.input_channels = 6;  // Apollo's intensity-free variant
  const test::TempDir dir;
  const auto path = dir / "six_channels.onnx";
  test::write_file(path, test::onnx_bytes(net));
  try {
    CnnSegmenter seg(config_for(path.string()));
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr("[1, 8, 32, 32]"));
  }
}

TEST(CnnModelErrors, MissingOutputOrInputNameIsAConfigError) {
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net());
  bytes.source = "memory:known";
  CnnSegConfig cfg = config_for("");
  cfg.model.height_output = "height";
  try {
    CnnSegmenter seg(cfg, bytes);
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("memory:known"));
    EXPECT_THAT(e.what(), HasSubstr("'height'"));
  }
  cfg = config_for("");
  cfg.model.input_name = "points";
  EXPECT_THROW(CnnSegmenter(cfg, bytes), ConfigError);
}

TEST(CnnModelErrors, BadPathsAndCountsAreConfigErrors) {
  EXPECT_THROW(CnnSegmenter{config_for("")}, ConfigError);
  EXPECT_THROW(CnnSegmenter{config_for("/tmp/model.tflite")}, ConfigError);
  CnnSegConfig caffe = config_for("/tmp/weights.caffemodel");  // no prototxt
  EXPECT_THROW(CnnSegmenter{caffe}, ConfigError);
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net());
  CnnSegConfig cfg = config_for("");
  cfg.cluster.class_labels.pop_back();
  EXPECT_THROW(CnnSegmenter(cfg, bytes), ConfigError);
}

TEST(CnnModelErrors, FeatureMapOfAnotherGridIsAStatusNotAThrow) {
  ModelBytes bytes;
  bytes.model = test::onnx_bytes(known_net());
  CnnModel model(bytes, ModelConfig{}, kCells, kCells);
  FeatureMapConfig other = grid();
  other.rows = 16;
  const FeatureMap fm = FeatureGenerator(other).generate(std::vector<LidarPoint>{});
  CnnOutputs out;
  EXPECT_EQ(model.infer(fm, out).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cooptraj::cnn_seg
