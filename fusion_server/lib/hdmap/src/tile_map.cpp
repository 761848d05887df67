#include "cooptraj/hdmap/tile_map.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cooptraj/common/error.hpp"

namespace cooptraj::hdmap {

namespace {

// A voxel's key packs its global grid indices, 21 bits each (offset by 2^20): +-2^20 voxels from the origin.
constexpr std::int64_t kVoxelOffset = std::int64_t{1} << 20;
constexpr std::uint64_t kVoxelMask = (std::uint64_t{1} << 21) - 1;

std::uint64_t voxel_key(std::int64_t vx, std::int64_t vy, std::int64_t vz) {
  const auto pack = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kVoxelOffset) & kVoxelMask; };
  return (pack(vx) << 42U) | (pack(vy) << 21U) | pack(vz);
}

}  // namespace

VoxelTileMap::VoxelTileMap(const TileMapConfig& config, FreeSpaceRule free_space)
    : config_(config), free_space_(free_space) {
  if (!(config.voxel_size_m > 0)) throw ConfigError("map: voxel_size must be > 0");
  if (!(config.tile_size_x_m >= config.voxel_size_m) || !(config.tile_size_y_m >= config.voxel_size_m)) {
    throw ConfigError("map: tile_size_x and tile_size_y must be at least voxel_size");
  }
}

TileIndex VoxelTileMap::tile_of(double x_m, double y_m) const noexcept {
  return {static_cast<std::int64_t>(std::floor(x_m / config_.tile_size_x_m)),
          static_cast<std::int64_t>(std::floor(y_m / config_.tile_size_y_m))};
}

void VoxelTileMap::add(std::span<const MapPoint> points) {
  const double inv = 1.0 / config_.voxel_size_m;
  for (const MapPoint& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity)) {
      ++skipped_;
      continue;
    }
    const auto vx = static_cast<std::int64_t>(std::floor(p.x * inv));
    const auto vy = static_cast<std::int64_t>(std::floor(p.y * inv));
    const auto vz = static_cast<std::int64_t>(std::floor(p.z * inv));
    if (std::abs(vx) >= kVoxelOffset || std::abs(vy) >= kVoxelOffset || std::abs(vz) >= kVoxelOffset) {
      ++skipped_;
      continue;
    }
    Voxel& v = tiles_[tile_of(p.x, p.y)][voxel_key(vx, vy, vz)];
    v.sx += p.x;
    v.sy += p.y;
    v.sz += p.z;
    v.si += p.intensity;
    ++v.n;
  }
}

double VoxelTileMap::distance_to_tile(const TileIndex& t, double x_m, double y_m) const noexcept {
  const double x0 = tile_x_min_m(t), y0 = tile_y_min_m(t);
  const double dx = std::max({x0 - x_m, 0.0, x_m - (x0 + config_.tile_size_x_m)});
  const double dy = std::max({y0 - y_m, 0.0, y_m - (y0 + config_.tile_size_y_m)});
  return std::hypot(dx, dy);
}

void VoxelTileMap::vote(double x_m, double y_m, double range_m,
                        const std::function<FreeSpace(float x, float y, float z)>& classify) {
  for (auto& [index, voxels] : tiles_) {
    if (distance_to_tile(index, x_m, y_m) > range_m) continue;
    for (auto& [key, v] : voxels) {
      const double n = v.n;
      const FreeSpace f = classify(static_cast<float>(v.sx / n), static_cast<float>(v.sy / n), static_cast<float>(v.sz / n));
      if (f == FreeSpace::kHit && v.hits < UINT16_MAX) ++v.hits;
      if (f == FreeSpace::kSeenThrough && v.seen_through < UINT16_MAX) ++v.seen_through;
    }
  }
}

Tile VoxelTileMap::finish(const TileIndex& index, const Voxels& voxels) {
  std::vector<std::pair<std::uint64_t, const Voxel*>> ordered;
  ordered.reserve(voxels.size());
  for (const auto& [key, v] : voxels) {
    if (free_space_.min_seen_through > 0 && v.seen_through >= free_space_.min_seen_through && v.seen_through > v.hits) {
      ++seen_through_voxels_;
      seen_through_points_ += v.n;
      continue;
    }
    ordered.emplace_back(key, &v);
  }
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Tile t;
  t.index = index;
  t.x_min_m = tile_x_min_m(index);
  t.y_min_m = tile_y_min_m(index);
  t.points.reserve(ordered.size());
  for (const auto& [key, v] : ordered) {
    const double n = v->n;
    t.points.push_back({static_cast<float>(v->sx / n), static_cast<float>(v->sy / n), static_cast<float>(v->sz / n),
                        static_cast<float>(v->si / n)});
  }
  return t;
}

std::vector<Tile> VoxelTileMap::take_tiles_beyond(double x_m, double y_m, double distance_m) {
  std::vector<Tile> out;
  for (auto it = tiles_.begin(); it != tiles_.end();) {
    if (distance_to_tile(it->first, x_m, y_m) > distance_m) {
      out.push_back(finish(it->first, it->second));
      it = tiles_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

std::vector<Tile> VoxelTileMap::take_all() {
  std::vector<Tile> out;
  for (const auto& [index, voxels] : tiles_) out.push_back(finish(index, voxels));
  tiles_.clear();
  return out;
}

std::size_t VoxelTileMap::voxels() const noexcept {
  std::size_t n = 0;
  for (const auto& [index, voxels] : tiles_) n += voxels.size();
  return n;
}

std::string tile_file_name(const Tile& tile) {
  return fmt::format("{}_{}.pcd", std::llround(tile.x_min_m), std::llround(tile.y_min_m));
}

std::string tile_metadata_yaml(const TileMapConfig& config, std::span<const TileFile> files) {
  std::string out = fmt::format("x_resolution: {}\ny_resolution: {}\n", config.tile_size_x_m, config.tile_size_y_m);
  for (const TileFile& f : files) out += fmt::format("{}: [{}, {}]\n", f.file_name, f.x_min_m, f.y_min_m);
  return out;
}

std::string map_projector_info_yaml(double latitude_deg, double longitude_deg, double altitude_m) {
  return fmt::format(
      "projector_type: LocalCartesian\nvertical_datum: WGS84\nmap_origin:\n  latitude: {:.9f}\n  longitude: {:.9f}\n"
      "  altitude: {:.4f}\n",
      latitude_deg, longitude_deg, altitude_m);
}

}  // namespace cooptraj::hdmap
