// cluster2d on hand-made network outputs (no model): 6 x 6 cells of 1 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <set>
#include <vector>

#include "cooptraj/cnn_seg/cluster2d.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {
namespace {

using lidar::LidarPoint;

FeatureMapConfig grid(int cells = 6) {
  FeatureMapConfig c;
  c.rows = cells;
  c.cols = cells;
  c.range_m = static_cast<float>(cells) / 2.0F;  // 1 m cells
  return c;
}

// A frame under construction: points placed in cells, outputs set per cell.
struct Frame {
  explicit Frame(const FeatureMapConfig& config, int classes = 5) : cfg(config), gen(config) {
    out.resize(config.rows, config.cols, classes);
    std::fill(out.confidence.begin(), out.confidence.end(), 1.0F);
    std::fill(out.height_m.begin(), out.height_m.end(), 10.0F);
  }
  std::size_t idx(int r, int c) const { return static_cast<std::size_t>(r * cfg.cols + c); }
  // Adds `n` points to cell (r, c) at height z; returns the first index.
  std::uint32_t add_points(int r, int c, int n, float z = 0.0F) {
    const auto first = static_cast<std::uint32_t>(points.size());
    for (int i = 0; i < n; ++i) {
      LidarPoint p;
      p.x_m = cfg.range_m - (static_cast<float>(r) + 0.5F) + 0.1F * static_cast<float>(i % 3 - 1);
      p.y_m = cfg.range_m - (static_cast<float>(c) + 0.5F) + 0.1F * static_cast<float>(i % 2);
      p.z_m = z;
      points.push_back(p);
    }
    return first;
  }
  void object(int r, int c, float objectness = 1.0F) { out.objectness[idx(r, c)] = objectness; }
  void offset(int r, int c, float d_row_m, float d_col_m) {
    out.offset_m[idx(r, c)] = d_row_m;
    out.offset_m[out.objectness.size() + idx(r, c)] = d_col_m;
  }
  void class_prob(int r, int c, int k, float p) {
    out.class_prob[static_cast<std::size_t>(k) * out.objectness.size() + idx(r, c)] = p;
  }
  std::vector<CnnCluster> run(const ClusterConfig& config, ClusterStats* stats = nullptr) {
    const FeatureMap fm = gen.generate(points);
    CellClusterer clusterer(config, cfg);
    std::vector<CnnCluster> clusters;
    const Status s = clusterer.cluster(out, fm, points, clusters, stats);
    EXPECT_TRUE(s.is_ok()) << s.to_string();
    return clusters;
  }
  FeatureMapConfig cfg;
  FeatureGenerator gen;
  std::vector<LidarPoint> points;
  CnnOutputs out;
};

std::vector<std::uint32_t> range(std::uint32_t first, std::uint32_t n) {
  std::vector<std::uint32_t> v(n);
  for (std::uint32_t i = 0; i < n; ++i) v[i] = first + i;
  return v;
}

std::vector<std::uint32_t> concat(std::vector<std::uint32_t> a, const std::vector<std::uint32_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

ClusterConfig plain() {
  ClusterConfig c;
  c.confidence_threshold = 0.1F;
  c.height_threshold_m = -1.0F;
  c.min_points = 1;
  return c;
}

TEST(Cluster2d, CellsWhoseOffsetsReachOneCentreFormOneCluster) {
  Frame f(grid());
  // (2,0) and (2,4) are 4 cells apart; both point at the empty cell (2,2).
  const auto a = f.add_points(2, 0, 3);
  const auto b = f.add_points(2, 4, 3);
  f.object(2, 0);
  f.object(2, 4);
  f.offset(2, 0, 0.0F, 2.0F);
  f.offset(2, 4, 0.0F, -2.0F);
  ClusterStats st;
  const auto clusters = f.run(plain(), &st);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, concat(range(a, 3), range(b, 3)));
  EXPECT_EQ(st.object_cells, 2U);
  EXPECT_EQ(st.candidates, 1U);
}

TEST(Cluster2d, OffsetChainsFollowSeveralHops) {
  Frame f(grid());
  // (0,0) -> (0,2) -> (0,4) -> (0,4); (5,5) points at (0,4) by a long offset.
  const auto a = f.add_points(0, 0, 2);
  const auto b = f.add_points(0, 2, 2);
  const auto c = f.add_points(5, 5, 2);
  f.object(0, 0);
  f.object(0, 2);
  f.object(5, 5);
  f.offset(0, 0, 0.0F, 2.0F);
  f.offset(0, 2, 0.0F, 2.0F);
  f.offset(5, 5, -5.0F, -1.0F);
  const auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, concat(concat(range(a, 2), range(b, 2)), range(c, 2)));
}

TEST(Cluster2d, ZeroOffsetsGiveFourConnectedBlobs) {
  Frame f(grid());
  const auto a = f.add_points(0, 0, 1);
  const auto b = f.add_points(0, 1, 1);
  const auto c = f.add_points(1, 1, 1);
  const auto d = f.add_points(0, 3, 1);
  const auto e = f.add_points(2, 2, 1);  // diagonal neighbour of (1,1): not joined
  for (const auto& [r, col] : {std::pair{0, 0}, {0, 1}, {1, 1}, {0, 3}, {2, 2}}) f.object(r, col);
  const auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 3U);
  EXPECT_EQ(clusters[0].point_indices, (std::vector<std::uint32_t>{a, b, c}));
  EXPECT_EQ(clusters[1].point_indices, (std::vector<std::uint32_t>{d}));
  EXPECT_EQ(clusters[2].point_indices, (std::vector<std::uint32_t>{e}));
}

TEST(Cluster2d, CellsPointingAtEachOtherFormOneCluster) {
  Frame f(grid());
  const auto a = f.add_points(0, 0, 2);
  const auto b = f.add_points(0, 3, 2);
  f.object(0, 0);
  f.object(0, 3);
  f.offset(0, 0, 0.0F, 3.0F);
  f.offset(0, 3, 0.0F, -3.0F);
  const auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, concat(range(a, 2), range(b, 2)));
}

TEST(Cluster2d, OffsetsAreRoundedAndClampedToTheGrid) {
  Frame f(grid());
  const auto a = f.add_points(0, 0, 1);
  const auto b = f.add_points(0, 1, 1);
  const auto c = f.add_points(5, 5, 1);
  f.object(0, 0);
  f.object(0, 1);
  f.object(5, 5);
  f.offset(0, 0, -7.0F, 0.6F);   // -> (0, 1) after clamping the row and rounding the col
  f.offset(0, 1, 0.0F, 0.4F);    // rounds to itself
  f.offset(5, 5, 50.0F, 50.0F);  // clamps to itself
  const auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 2U);
  EXPECT_EQ(clusters[0].point_indices, (std::vector<std::uint32_t>{a, b}));
  EXPECT_EQ(clusters[1].point_indices, (std::vector<std::uint32_t>{c}));
}

TEST(Cluster2d, ObjectnessBelowThresholdIsNotAnObjectCell) {
  Frame f(grid());
  f.add_points(1, 1, 3);
  const auto b = f.add_points(4, 4, 3);
  f.object(1, 1, 0.49F);
  f.object(4, 4, 0.5F);
  ClusterStats st;
  const auto clusters = f.run(plain(), &st);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, range(b, 3));
  EXPECT_EQ(st.object_cells, 1U);
}

TEST(Cluster2d, UseAllCellsLetsEmptyObjectCellsBridgeNeighbours) {
  Frame f(grid());
  const auto a = f.add_points(3, 0, 2);
  const auto b = f.add_points(3, 2, 2);
  f.object(3, 0);
  f.object(3, 1);  // empty but predicted as object
  f.object(3, 2);
  ClusterConfig cfg = plain();
  cfg.use_all_cells = true;
  auto clusters = f.run(cfg);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, concat(range(a, 2), range(b, 2)));
  cfg.use_all_cells = false;
  clusters = f.run(cfg);
  ASSERT_EQ(clusters.size(), 2U);
  EXPECT_EQ(clusters[0].point_indices, range(a, 2));
  EXPECT_EQ(clusters[1].point_indices, range(b, 2));
}

TEST(Cluster2d, ScoreIsMeanConfidenceAndLabelIsArgmaxOfMeanClassProbabilities) {
  Frame f(grid());
  f.add_points(1, 1, 2);
  f.add_points(1, 2, 2);
  f.object(1, 1);
  f.object(1, 2);
  f.out.confidence[f.idx(1, 1)] = 0.2F;
  f.out.confidence[f.idx(1, 2)] = 0.6F;
  // Apollo planes: 1 small motor (car), 4 pedestrian. Cell (1,1) alone would be a car.
  f.class_prob(1, 1, 1, 0.6F);
  f.class_prob(1, 1, 4, 0.4F);
  f.class_prob(1, 2, 1, 0.1F);
  f.class_prob(1, 2, 4, 0.9F);
  auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_NEAR(clusters[0].score, 0.4F, 1e-6F);
  EXPECT_EQ(clusters[0].label, ObjectClass::kPedestrian);

  f.object(1, 2, 0.0F);
  clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_NEAR(clusters[0].score, 0.2F, 1e-6F);
  EXPECT_EQ(clusters[0].label, ObjectClass::kCar);

  ClusterConfig relabel = plain();
  relabel.class_labels = {ObjectClass::kUnknown, ObjectClass::kTruck};  // planes 2.. have no label
  clusters = f.run(relabel);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].label, ObjectClass::kTruck);
}

TEST(Cluster2d, PostProcessingDropsLowScoreSmallClustersAndHighPoints) {
  Frame f(grid());
  f.add_points(0, 0, 5);  // low score
  f.add_points(0, 5, 2);  // too few points
  const auto c_low = f.add_points(5, 0, 3, 1.5F);
  f.add_points(5, 0, 2, 1.6F);  // above height + threshold
  f.object(0, 0);
  f.object(0, 5);
  f.object(5, 0);
  f.out.confidence[f.idx(0, 0)] = 0.05F;
  f.out.height_m[f.idx(5, 0)] = 1.0F;
  ClusterConfig cfg;  // Apollo defaults: confidence 0.1, height 0.5 m, 3 points
  ClusterStats st;
  const auto clusters = f.run(cfg, &st);
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, range(c_low, 3));
  EXPECT_EQ(st.candidates, 3U);
  EXPECT_EQ(st.dropped_low_score, 1U);
  EXPECT_EQ(st.dropped_few_points, 1U);
  EXPECT_EQ(st.points_above_height, 2U);
  EXPECT_EQ(st.clusters, 1U);
}

TEST(Cluster2d, NanOutputsFailThresholdsWithoutCrashing) {
  Frame f(grid());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  f.add_points(1, 1, 3);
  const auto b = f.add_points(3, 3, 3);
  f.add_points(5, 5, 3);
  f.out.objectness[f.idx(1, 1)] = nan;
  f.object(3, 3);
  f.offset(3, 3, nan, nan);  // points at itself
  f.object(5, 5);
  f.out.confidence[f.idx(5, 5)] = nan;
  const auto clusters = f.run(plain());
  ASSERT_EQ(clusters.size(), 1U);
  EXPECT_EQ(clusters[0].point_indices, range(b, 3));
}

TEST(Cluster2d, MismatchedInputsAreRejectedWithStatus) {
  Frame f(grid());
  f.add_points(1, 1, 3);
  const FeatureMap fm = f.gen.generate(f.points);
  CellClusterer clusterer(plain(), f.cfg);
  std::vector<CnnCluster> clusters{CnnCluster{}};
  std::vector<LidarPoint> fewer(f.points.begin(), f.points.end() - 1);
  EXPECT_EQ(clusterer.cluster(f.out, fm, fewer, clusters).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(clusters.empty());
  CnnOutputs small;
  small.resize(3, 3, 5);
  EXPECT_EQ(clusterer.cluster(small, fm, f.points, clusters).code(), StatusCode::kInvalidArgument);
  CnnOutputs short_class = f.out;
  short_class.class_prob.resize(3);
  EXPECT_EQ(clusterer.cluster(short_class, fm, f.points, clusters).code(), StatusCode::kInvalidArgument);
  ClusterConfig bad = plain();
  bad.objectness_threshold = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(CellClusterer(bad, f.cfg), ConfigError);
  // The same rules as the YAML binding: thresholds in [0, 1], at least one point.
  ClusterConfig above = plain();
  above.confidence_threshold = 1.5F;
  EXPECT_THROW(CellClusterer(above, f.cfg), ConfigError);
  ASSERT_EQ(problems(above).size(), 1U);
  EXPECT_EQ(problems(above)[0].key, "confidence_threshold");
  FeatureMapConfig no_cells = f.cfg;
  no_cells.rows = 0;
  EXPECT_THROW(BevGrid{no_cells}, ConfigError);
}

// With zero offsets and only occupied cells, clusters are exactly the
// 4-connected components of the object cells (checked against a BFS).
TEST(Cluster2d, ZeroOffsetClustersEqualConnectedComponentsOnRandomGrids) {
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<float> unit(0.0F, 1.0F);
  for (int trial = 0; trial < 20; ++trial) {
    Frame f(grid(20));
    std::vector<int> first(400, -1);
    std::vector<int> count(400, 0);
    for (int r = 0; r < 20; ++r) {
      for (int c = 0; c < 20; ++c) {
        if (unit(rng) < 0.35F) {
          const int n = 1 + static_cast<int>(unit(rng) * 3.0F);
          first[f.idx(r, c)] = static_cast<int>(f.add_points(r, c, n));
          count[f.idx(r, c)] = n;
        }
        f.out.objectness[f.idx(r, c)] = unit(rng);
      }
    }
    ClusterConfig cfg = plain();
    cfg.use_all_cells = false;
    cfg.confidence_threshold = 0.0F;
    const auto clusters = f.run(cfg);

    std::set<std::vector<std::uint32_t>> expected;
    std::vector<bool> seen(400, false);
    auto is_obj = [&](std::size_t i) { return count[i] > 0 && f.out.objectness[i] >= 0.5F; };
    for (std::size_t s = 0; s < 400; ++s) {
      if (!is_obj(s) || seen[s]) continue;
      std::vector<std::uint32_t> pts;
      std::queue<std::size_t> q;
      q.push(s);
      seen[s] = true;
      while (!q.empty()) {
        const std::size_t i = q.front();
        q.pop();
        for (int k = 0; k < count[i]; ++k) pts.push_back(static_cast<std::uint32_t>(first[i] + k));
        const int r = static_cast<int>(i) / 20;
        const int c = static_cast<int>(i) % 20;
        for (const auto& [dr, dc] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          if (r + dr < 0 || r + dr >= 20 || c + dc < 0 || c + dc >= 20) continue;
          const std::size_t j = f.idx(r + dr, c + dc);
          if (is_obj(j) && !seen[j]) {
            seen[j] = true;
            q.push(j);
          }
        }
      }
      std::sort(pts.begin(), pts.end());
      expected.insert(pts);
    }
    std::set<std::vector<std::uint32_t>> actual;
    for (const auto& c : clusters) actual.insert(c.point_indices);
    EXPECT_EQ(clusters.size(), expected.size()) << "trial " << trial;
    EXPECT_EQ(actual, expected) << "trial " << trial;
  }
}

}  // namespace
}  // namespace cooptraj::cnn_seg
