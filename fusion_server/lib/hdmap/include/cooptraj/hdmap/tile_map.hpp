#pragma once
/// @file tile_map.hpp
/// Voxel-filtered aggregation of map points into Autoware-style tiles: the
/// map plane is cut into tiles of tile_size_x_m x tile_size_y_m (tile (i, j)
/// holds x in [i * size_x, (i + 1) * size_x), likewise y; its lower-left
/// corner names it), each tile into voxels of voxel_size_m; a voxel keeps the
/// centroid and the mean intensity of the points that fell into it.
/// Finished tiles (far behind the vehicle) are taken out, so that a caller
/// streams them to disk and memory stays bounded by the tiles near the vehicle.
///
/// Pure: no files. Deterministic: a tile's points come in voxel order.

#include <compare>
#include <functional>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace cooptraj::hdmap {

/// One map point, map frame [m]; intensity as the LiDAR reports it (0..255).
struct MapPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;
};

/// Tile and voxel sizes.
struct TileMapConfig {
  double voxel_size_m = 0.1;    ///< voxel edge [m]; the map keeps one point per voxel
  double tile_size_x_m = 20.0;  ///< tile width along x (Autoware x_resolution) [m]
  double tile_size_y_m = 20.0;  ///< tile height along y (Autoware y_resolution) [m]
};

/// What one later scan says of a map voxel (the free-space check, dynamic_filter.hpp).
enum class FreeSpace : std::uint8_t {
  kUnknown,      ///< not in view, occluded, or not tested
  kHit,          ///< the scan has a return at the voxel: it is still there
  kSeenThrough,  ///< the scan's beam passed the voxel and returned from beyond it: it was not static
};

/// The free-space rule: a voxel seen through by at least `min_seen_through` later scans, more often than it was
/// hit, is dropped when its tile is finished.
struct FreeSpaceRule {
  std::uint16_t min_seen_through = 2;
};

/// Index of a tile on the grid.
struct TileIndex {
  std::int64_t ix = 0, iy = 0;
  auto operator<=>(const TileIndex&) const = default;
};

/// A finished tile: where it is and its voxel points.
struct Tile {
  TileIndex index;
  double x_min_m = 0, y_min_m = 0;  ///< lower-left corner [m]
  std::vector<MapPoint> points;
};

/// Voxel grid cut into tiles.
class VoxelTileMap {
 public:
  /// Throws cooptraj::ConfigError unless all sizes are > 0 and each tile holds at least one voxel.
  explicit VoxelTileMap(const TileMapConfig& config, FreeSpaceRule free_space = {});

  /// Adds points (map frame); non-finite ones are skipped and counted.
  void add(std::span<const MapPoint> points);
  /// Asks `classify` about every voxel's centroid (map frame) in the tiles within `range_m` of (x_m, y_m) in the
  /// plane, and counts its hits and seen-throughs.
  void vote(double x_m, double y_m, double range_m, const std::function<FreeSpace(float x, float y, float z)>& classify);
  /// Voxels dropped by the free-space rule so far (at finish), and the points they held.
  [[nodiscard]] std::uint64_t seen_through_voxels() const noexcept { return seen_through_voxels_; }
  [[nodiscard]] std::uint64_t seen_through_points() const noexcept { return seen_through_points_; }

  /// Takes out every tile whose nearest point is farther than `distance_m` from (x_m, y_m) in the plane.
  [[nodiscard]] std::vector<Tile> take_tiles_beyond(double x_m, double y_m, double distance_m);
  /// Takes out every tile (at the end of the drive), in tile order.
  [[nodiscard]] std::vector<Tile> take_all();

  /// The tile that holds (x_m, y_m).
  [[nodiscard]] TileIndex tile_of(double x_m, double y_m) const noexcept;
  /// Lower-left corner of a tile [m].
  [[nodiscard]] double tile_x_min_m(const TileIndex& t) const noexcept { return static_cast<double>(t.ix) * config_.tile_size_x_m; }
  [[nodiscard]] double tile_y_min_m(const TileIndex& t) const noexcept { return static_cast<double>(t.iy) * config_.tile_size_y_m; }

  /// Voxels held now (the memory bound).
  [[nodiscard]] std::size_t voxels() const noexcept;
  /// Points skipped for a non-finite coordinate so far.
  [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_; }
  [[nodiscard]] const TileMapConfig& config() const noexcept { return config_; }

 private:
  struct Voxel {
    double sx = 0, sy = 0, sz = 0, si = 0;
    std::uint32_t n = 0;
    std::uint16_t hits = 0, seen_through = 0;  ///< free-space votes of later scans
  };
  using Voxels = std::unordered_map<std::uint64_t, Voxel>;
  [[nodiscard]] Tile finish(const TileIndex& index, const Voxels& voxels);
  /// Distance in the plane from (x_m, y_m) to the nearest point of tile `t` (0 inside it) [m].
  [[nodiscard]] double distance_to_tile(const TileIndex& t, double x_m, double y_m) const noexcept;

  TileMapConfig config_;
  FreeSpaceRule free_space_;
  std::map<TileIndex, Voxels> tiles_;
  std::uint64_t skipped_ = 0;
  std::uint64_t seen_through_voxels_ = 0, seen_through_points_ = 0;
};

/// Name of a tile's file: "<x_min>_<y_min>.pcd" with the corner in whole metres (e.g. "-20_1240.pcd").
[[nodiscard]] std::string tile_file_name(const Tile& tile);

/// A tile file written, for the metadata.
struct TileFile {
  std::string file_name;            ///< relative to the tiles' folder
  double x_min_m = 0, y_min_m = 0;  ///< lower-left corner [m]
};

/// Autoware's pointcloud_map_metadata.yaml: x_resolution, y_resolution, then "<file>: [x_min, y_min]" per tile.
[[nodiscard]] std::string tile_metadata_yaml(const TileMapConfig& config, std::span<const TileFile> files);

/// Autoware's map_projector_info.yaml for a local ENU map frame (projector_type LocalCartesian) at the origin.
[[nodiscard]] std::string map_projector_info_yaml(double latitude_deg, double longitude_deg, double altitude_m);

}  // namespace cooptraj::hdmap
