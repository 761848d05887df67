// Feature map channels against values computed by hand (grid 4 x 4 cells of 1 m).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "cooptraj/cnn_seg/feature_map.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {
namespace {

using lidar::LidarPoint;

LidarPoint pt(float x, float y, float z, float intensity) {
  LidarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  p.intensity = intensity;
  return p;
}

// rows = cols = 4 over (-2, 2] m: row = floor(2 - x), col = floor(2 - y).
FeatureMapConfig small_grid(ChannelOrder order = ChannelOrder::kApollo) {
  FeatureMapConfig c;
  c.rows = 4;
  c.cols = 4;
  c.range_m = 2.0F;
  c.min_height_m = -5.0F;
  c.max_height_m = 5.0F;
  c.distance_norm_m = 2.0F;
  c.channel_order = order;
  return c;
}

constexpr float kTol = 1e-6F;

TEST(FeatureMap, OccupiedCellChannelsMatchHandComputedValues) {
  const FeatureGenerator gen(small_grid());
  // Three points in cell (row 1, col 2): x in (0, 1], y in (-1, 0]; centre (0.5, -0.5).
  const std::vector<LidarPoint> cloud = {pt(0.5F, -0.5F, 0.2F, 100.0F), pt(0.7F, -0.2F, 1.0F, 200.0F),
                                         pt(0.3F, -0.8F, -0.4F, 50.0F)};
  const FeatureMap fm = gen.generate(cloud);
  ASSERT_EQ(fm.rows, 4);
  ASSERT_EQ(fm.cols, 4);
  ASSERT_EQ(fm.data.size(), 8U * 16U);
  EXPECT_NEAR(fm.at(FeatureChannel::kMaxHeight, 1, 2), 1.0F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kTopIntensity, 1, 2), 200.0F / 255.0F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kMeanHeight, 1, 2), 0.8F / 3.0F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kMeanIntensity, 1, 2), 350.0F / 3.0F / 255.0F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kLogCount, 1, 2), std::log(4.0F), kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kDirection, 1, 2), -0.125F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kDistance, 1, 2), std::hypot(0.5F, 0.5F) / 2.0F - 0.5F, kTol);
  EXPECT_EQ(fm.at(FeatureChannel::kNonEmpty, 1, 2), 1.0F);
  EXPECT_EQ(fm.cell_points[1 * 4 + 2], 3U);
  EXPECT_EQ(fm.point_cell, (std::vector<std::int32_t>{6, 6, 6}));
  EXPECT_EQ(fm.stats.points_used, 3U);
}

TEST(FeatureMap, EmptyCellHasOnlyGeometryChannels) {
  const FeatureGenerator gen(small_grid());
  const FeatureMap fm = gen.generate(std::vector<LidarPoint>{pt(0.5F, -0.5F, 0.2F, 100.0F)});
  // Cell (0, 0): centre (1.5, 1.5).
  EXPECT_EQ(fm.at(FeatureChannel::kMaxHeight, 0, 0), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kTopIntensity, 0, 0), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kMeanHeight, 0, 0), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kMeanIntensity, 0, 0), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kLogCount, 0, 0), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kNonEmpty, 0, 0), 0.0F);
  EXPECT_NEAR(fm.at(FeatureChannel::kDirection, 0, 0), 0.125F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kDistance, 0, 0), std::hypot(1.5F, 1.5F) / 2.0F - 0.5F, kTol);
  // Cell (3, 3): centre (-1.5, -1.5), behind and to the right.
  EXPECT_NEAR(fm.at(FeatureChannel::kDirection, 3, 3), -0.375F, kTol);
}

TEST(FeatureMap, NegativeMaxHeightIsKeptAndFirstOfEqualHeightsGivesIntensity) {
  const FeatureGenerator gen(small_grid());
  const FeatureMap fm = gen.generate(std::vector<LidarPoint>{pt(1.5F, 1.5F, -2.0F, 10.0F),
                                                             pt(1.4F, 1.6F, -1.0F, 30.0F),
                                                             pt(1.6F, 1.4F, -1.0F, 90.0F)});
  EXPECT_NEAR(fm.at(FeatureChannel::kMaxHeight, 0, 0), -1.0F, kTol);
  EXPECT_NEAR(fm.at(FeatureChannel::kTopIntensity, 0, 0), 30.0F / 255.0F, kTol);
}

TEST(FeatureMap, ApolloOrderPutsPlanesWhereApolloModelsExpectThem) {
  const FeatureGenerator apollo(small_grid(ChannelOrder::kApollo));
  const FeatureGenerator paper(small_grid(ChannelOrder::kPaper));
  const std::vector<LidarPoint> cloud = {pt(0.5F, -0.5F, 0.25F, 51.0F), pt(0.6F, -0.4F, 0.75F, 102.0F)};
  const FeatureMap a = apollo.generate(cloud);
  const FeatureMap p = paper.generate(cloud);
  const std::size_t cell = 1 * 4 + 2;
  auto raw = [&](const FeatureMap& fm, int plane) { return fm.data[static_cast<std::size_t>(plane) * 16 + cell]; };
  // Apollo blob: max h, mean h, log count, direction, top intensity, mean intensity, distance, non-empty.
  const std::vector<float> apollo_expected = {0.75F, 0.5F, std::log(3.0F), -0.125F, 0.4F, 0.3F,
                                              std::hypot(0.5F, 0.5F) / 2.0F - 0.5F, 1.0F};
  // Paper order: max h, top intensity, mean h, mean intensity, log count, direction, distance, non-empty.
  const std::vector<float> paper_expected = {0.75F, 0.4F, 0.5F, 0.3F, std::log(3.0F), -0.125F,
                                             std::hypot(0.5F, 0.5F) / 2.0F - 0.5F, 1.0F};
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(raw(a, k), apollo_expected[static_cast<std::size_t>(k)], 1e-6F) << "apollo plane " << k;
    EXPECT_NEAR(raw(p, k), paper_expected[static_cast<std::size_t>(k)], 1e-6F) << "paper plane " << k;
  }
}

TEST(FeatureMap, BadAndOutOfRangePointsAreSkippedAndCounted) {
  const FeatureGenerator gen(small_grid());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<LidarPoint> cloud = {
      pt(nan, 0.0F, 0.0F, 1.0F),   // 0 non-finite
      pt(0.5F, -0.5F, 0.0F, 1.0F),  // 1 used, cell 6
      pt(0.0F, inf, 0.0F, 1.0F),   // 2 non-finite
      pt(0.0F, 0.0F, nan, 1.0F),   // 3 non-finite
      pt(0.0F, 0.0F, 0.0F, nan),   // 4 non-finite
      pt(0.0F, 0.0F, 5.0F, 1.0F),  // 5 z == max height: outside
      pt(0.0F, 0.0F, -6.0F, 1.0F),  // 6 below min height
      pt(-2.0F, 0.0F, 0.0F, 1.0F),  // 7 x == -range: outside the grid
      pt(2.0F, 2.0F, 0.0F, 1.0F),  // 8 x == y == range: inside, cell 0
      pt(0.0F, 3.0F, 0.0F, 1.0F),  // 9 outside the grid
  };
  const FeatureMap fm = gen.generate(cloud);
  EXPECT_EQ(fm.stats.points_in, 10U);
  EXPECT_EQ(fm.stats.non_finite, 4U);
  EXPECT_EQ(fm.stats.outside_height, 2U);
  EXPECT_EQ(fm.stats.outside_grid, 2U);
  EXPECT_EQ(fm.stats.points_used, 2U);
  EXPECT_EQ(fm.point_cell, (std::vector<std::int32_t>{-1, 6, -1, -1, -1, -1, -1, -1, 0, -1}));
  for (const float v : fm.data) EXPECT_TRUE(std::isfinite(v));
}

TEST(FeatureMap, ReusedMapIsResetBetweenFrames) {
  const FeatureGenerator gen(small_grid());
  FeatureMap fm;
  gen.generate(std::vector<LidarPoint>{pt(0.5F, -0.5F, 1.0F, 255.0F), pt(0.5F, -0.5F, 1.0F, 255.0F)}, fm);
  gen.generate(std::vector<LidarPoint>{pt(1.5F, 1.5F, 0.5F, 0.0F)}, fm);
  EXPECT_EQ(fm.at(FeatureChannel::kNonEmpty, 1, 2), 0.0F);
  EXPECT_EQ(fm.at(FeatureChannel::kMaxHeight, 1, 2), 0.0F);
  EXPECT_NEAR(fm.at(FeatureChannel::kMaxHeight, 0, 0), 0.5F, kTol);
  EXPECT_EQ(fm.point_cell.size(), 1U);
  EXPECT_EQ(fm.stats.points_in, 1U);
}

TEST(FeatureMap, NonSquareGridMapsRowsToXAndColsToY) {
  FeatureMapConfig c = small_grid();
  c.rows = 8;  // 0.5 m along x
  c.cols = 2;  // 2 m along y
  const FeatureGenerator gen(c);
  EXPECT_EQ(gen.grid().cell_of(1.9F, 1.0F), 0 * 2 + 0);
  EXPECT_EQ(gen.grid().cell_of(1.4F, -1.0F), 1 * 2 + 1);
  EXPECT_EQ(gen.grid().cell_of(-1.9F, -0.1F), 7 * 2 + 1);
  const auto centre = gen.grid().cell_centre_m(7, 0);
  EXPECT_NEAR(centre[0], -1.75F, kTol);
  EXPECT_NEAR(centre[1], 1.0F, kTol);
}

TEST(FeatureMap, InvalidGridIsAConfigError) {
  FeatureMapConfig c = small_grid();
  c.rows = 0;
  EXPECT_THROW(FeatureGenerator{c}, ConfigError);
  c = small_grid();
  c.range_m = 0.0F;
  EXPECT_THROW(FeatureGenerator{c}, ConfigError);
  c = small_grid();
  c.min_height_m = 1.0F;
  c.max_height_m = 1.0F;
  EXPECT_THROW(FeatureGenerator{c}, ConfigError);
  c = small_grid();
  c.distance_norm_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(FeatureGenerator{c}, ConfigError);
}

}  // namespace
}  // namespace cooptraj::cnn_seg
