// Voxel tiles, their metadata and PCD files, in memory.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/hdmap/tile_map.hpp"

namespace cooptraj::hdmap {
namespace {

TEST(VoxelTileMap, TilesAreNamedByTheirLowerLeftCorner) {
  VoxelTileMap map(TileMapConfig{});
  EXPECT_EQ(map.tile_of(0.0, 0.0), (TileIndex{0, 0}));
  EXPECT_EQ(map.tile_of(19.99, 39.99), (TileIndex{0, 1}));
  EXPECT_EQ(map.tile_of(-0.01, 20.0), (TileIndex{-1, 1}));
  const std::vector<MapPoint> points{{-0.5F, 25.0F, 1.0F, 10.0F}, {1213.0F, -7.0F, 0.0F, 20.0F}};
  map.add(points);
  const std::vector<Tile> tiles = map.take_all();
  ASSERT_EQ(tiles.size(), 2U);
  EXPECT_DOUBLE_EQ(tiles[0].x_min_m, -20);
  EXPECT_DOUBLE_EQ(tiles[0].y_min_m, 20);
  EXPECT_EQ(tile_file_name(tiles[0]), "-20_20.pcd");
  EXPECT_EQ(tile_file_name(tiles[1]), "1200_-20.pcd");
  EXPECT_EQ(map.voxels(), 0U);
}

TEST(VoxelTileMap, AVoxelKeepsTheCentroidAndMeanIntensity) {
  VoxelTileMap map(TileMapConfig{.voxel_size_m = 0.5});
  const std::vector<MapPoint> points{{1.1F, 1.1F, 0.1F, 10.0F}, {1.3F, 1.4F, 0.3F, 30.0F}, {2.2F, 1.1F, 0.1F, 5.0F}};
  map.add(points);
  EXPECT_EQ(map.voxels(), 2U);
  const std::vector<Tile> tiles = map.take_all();
  ASSERT_EQ(tiles.size(), 1U);
  ASSERT_EQ(tiles[0].points.size(), 2U);
  EXPECT_NEAR(tiles[0].points[0].x, 1.2, 1e-6);
  EXPECT_NEAR(tiles[0].points[0].y, 1.25, 1e-6);
  EXPECT_NEAR(tiles[0].points[0].z, 0.2, 1e-6);
  EXPECT_NEAR(tiles[0].points[0].intensity, 20, 1e-6);
  EXPECT_NEAR(tiles[0].points[1].x, 2.2, 1e-6);
}

TEST(VoxelTileMap, FinishedTilesBehindAreTakenOutAndMemoryStaysBounded) {
  VoxelTileMap map(TileMapConfig{});
  std::size_t taken = 0, most_voxels = 0;
  for (int k = 0; k < 1000; ++k) {  // a 1 km drive along x, a 10 m wide strip of points each metre
    std::vector<MapPoint> row;
    for (int j = 0; j < 100; ++j) row.push_back({static_cast<float>(k), static_cast<float>(0.1 * j), 0.0F, 1.0F});
    map.add(row);
    taken += map.take_tiles_beyond(k, 0, 60).size();
    most_voxels = std::max(most_voxels, map.voxels());
  }
  EXPECT_GE(taken, 45U);
  EXPECT_LT(most_voxels, 8U * 2000U);  // about the 80 m within reach, not the 1 km
  EXPECT_EQ(taken + map.take_all().size(), 50U);
  EXPECT_EQ(map.skipped(), 0U);
}

TEST(VoxelTileMap, NonFiniteAndFarPointsAreSkippedAndCounted) {
  VoxelTileMap map(TileMapConfig{});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<MapPoint> points{{nan, 0, 0, 1}, {0, 0, 0, nan}, {1e6F, 0, 0, 1}, {1, 1, 1, 1}};
  map.add(points);
  EXPECT_EQ(map.skipped(), 3U);
  EXPECT_EQ(map.voxels(), 1U);
  EXPECT_THROW(VoxelTileMap(TileMapConfig{.voxel_size_m = 0}), ConfigError);
  EXPECT_THROW(VoxelTileMap(TileMapConfig{.voxel_size_m = 1, .tile_size_x_m = 0.5}), ConfigError);
}

TEST(TileMetadata, ListsResolutionAndEachFilesLowerLeftCorner) {
  const std::vector<TileFile> files{{"-20_20.pcd", -20, 20}, {"1200_-20.pcd", 1200, -20}};
  EXPECT_EQ(tile_metadata_yaml(TileMapConfig{}, files),
            "x_resolution: 20\ny_resolution: 20\n-20_20.pcd: [-20, 20]\n1200_-20.pcd: [1200, -20]\n");
  EXPECT_EQ(map_projector_info_yaml(34.0689, -118.4452, 100),
            "projector_type: LocalCartesian\nvertical_datum: WGS84\nmap_origin:\n  latitude: 34.068900000\n"
            "  longitude: -118.445200000\n  altitude: 100.0000\n");
}

TEST(Pcd, BinaryFileRoundTripsAndHasThePclHeader) {
  const std::vector<MapPoint> points{{1.5F, -2.25F, 3.0F, 40.0F}, {1000.125F, 2000.5F, -1.0F, 255.0F}};
  std::stringstream file;
  ASSERT_TRUE(write_pcd(file, points));
  const std::string text = file.str();
  EXPECT_EQ(text.substr(0, text.find("DATA binary\n") + 12),
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
            "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n");
  EXPECT_EQ(text.size(), pcd_header(2).size() + 32);
  const Result<std::vector<MapPoint>> back = read_pcd(file);
  ASSERT_TRUE(back) << back.status().message();
  ASSERT_EQ(back->size(), 2U);
  EXPECT_EQ((*back)[1].x, 1000.125F);
  EXPECT_EQ((*back)[1].intensity, 255.0F);
}

TEST(Pcd, ReadsAsciiWithOtherFieldsAndRejectsBadFiles) {
  std::istringstream ascii(
      "VERSION 0.7\nFIELDS x y z rgb intensity\nSIZE 4 4 4 4 4\nTYPE F F F F F\nCOUNT 1 1 1 1 1\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 0 7\n");
  const auto a = read_pcd(ascii);
  ASSERT_TRUE(a) << a.status().message();
  EXPECT_EQ((*a)[0].z, 3.0F);
  EXPECT_EQ((*a)[0].intensity, 7.0F);
  std::istringstream no_intensity("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 0\nDATA binary\n");
  EXPECT_EQ(read_pcd(no_intensity).status().code(), StatusCode::kInvalidArgument);
  std::stringstream truncated;
  ASSERT_TRUE(write_pcd(truncated, std::vector<MapPoint>(3)));
  std::string cut = truncated.str();
  cut.resize(cut.size() - 5);
  std::istringstream short_file(cut);
  EXPECT_EQ(read_pcd(short_file).status().code(), StatusCode::kTruncated);
}

TEST(Pcd, RejectsHeadersThatPromiseMoreThanTheyCanHold) {
  // Found by fuzz_map_pcd: an overflowing POINTS was read as the largest count and reserved
  // (std::length_error, an abort); negative SIZE / COUNT made the record size negative.
  const std::string fields = "FIELDS x y z intensity\nTYPE F F F F\n";
  std::istringstream huge(fields + "SIZE 4 4 4 4\nPOINTS 65555555555555555555555\nDATA binary\n");
  EXPECT_EQ(read_pcd(huge).status().code(), StatusCode::kInvalidArgument);
  std::istringstream many(fields + "SIZE 4 4 4 4\nPOINTS 4000000000000\nDATA binary\n" + std::string(16, '\0'));
  EXPECT_EQ(read_pcd(many).status().code(), StatusCode::kTruncated);
  std::istringstream negative_size(fields + "SIZE 4 4 4 -4000\nPOINTS 1\nDATA binary\n");
  EXPECT_EQ(read_pcd(negative_size).status().code(), StatusCode::kInvalidArgument);
  std::istringstream negative_count(fields + "SIZE 4 4 4 4\nCOUNT 1 1 1 -9\nPOINTS 1\nDATA ascii\n1 2 3 4\n");
  EXPECT_EQ(read_pcd(negative_count).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cooptraj::hdmap
