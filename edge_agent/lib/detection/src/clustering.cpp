// Bird's-eye grid clustering with a range-adaptive link distance.

#include "cooptraj/detection/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/config_yaml.hpp"

namespace cooptraj::detection {

GridClusterer::GridClusterer(const ClusterConfig& config, double max_range_m)
    : config_(config), max_range_m_(max_range_m) {
  config::throw_if_problems("grid clustering", problems(config_));
  if (!(max_range_m_ > 0) || max_range_m_ / config_.cell_size_m > 2048) {
    throw ConfigError("grid clustering: need max_range_m > 0 and max_range_m / cell_size_m <= 2048");
  }
  const double reach_m = std::max(config_.max_distance_m, config_.radial_max_distance_m);
  side_ = 2 * static_cast<std::int32_t>(std::ceil(max_range_m_ / config_.cell_size_m));
  grid_.assign(static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_), -1);
  occupied_bits_.assign(grid_.size() / 64 + 1, 0);
  // Offset lists per (range band, direction): the ellipse of the band's far
  // edge (the larger one) around the direction's centre.
  const auto k = static_cast<std::int32_t>(std::ceil(reach_m / config_.cell_size_m));
  const auto bands = static_cast<std::size_t>(std::ceil(max_range_m_ * std::numbers::sqrt2 / band_m_)) + 1;
  list_begin_.reserve(bands * kDirections + 1);
  for (std::size_t b = 0; b < bands; ++b) {
    const double r = (static_cast<double>(b) + 1.0) * band_m_;
    const double at = link_distance_m(r) / config_.cell_size_m;
    const double ar = radial_link_distance_m(r) / config_.cell_size_m;
    for (std::size_t d = 0; d < kDirections; ++d) {
      list_begin_.push_back(static_cast<std::uint32_t>(offsets_.size()));
      const double theta = (static_cast<double>(d) + 0.5) * std::numbers::pi / static_cast<double>(kDirections);
      const double ux = std::cos(theta);
      const double uy = std::sin(theta);
      std::vector<std::pair<std::int16_t, std::int16_t>> elongated;
      const double short2 = std::min(at, ar) * std::min(at, ar);
      for (std::int32_t dy = 0; dy <= k; ++dy) {
        for (std::int32_t dx = -k; dx <= k; ++dx) {
          if (dy == 0 && dx <= 0) continue;
          const double along = dx * ux + dy * uy;
          const double across = dy * ux - dx * uy;
          if ((along * along) / (ar * ar) + (across * across) / (at * at) > 1.0) continue;
          const std::pair<std::int16_t, std::int16_t> o{static_cast<std::int16_t>(dx), static_cast<std::int16_t>(dy)};
          if (dx * dx + dy * dy <= short2) {
            offsets_.push_back(o);
          } else {
            elongated.push_back(o);
          }
        }
      }
      list_short_end_.push_back(static_cast<std::uint32_t>(offsets_.size()));
      offsets_.insert(offsets_.end(), elongated.begin(), elongated.end());
    }
  }
  list_begin_.push_back(static_cast<std::uint32_t>(offsets_.size()));
}

double GridClusterer::link_distance_m(double range_m) const {
  return std::min(config_.base_distance_m + config_.distance_per_range * range_m, config_.max_distance_m);
}

double GridClusterer::radial_link_distance_m(double range_m) const {
  return std::min(config_.radial_base_distance_m + config_.radial_distance_per_range * range_m,
                  config_.radial_max_distance_m);
}

std::int32_t GridClusterer::find(std::int32_t i) {
  while (parent_[static_cast<std::size_t>(i)] != i) {
    auto& p = parent_[static_cast<std::size_t>(i)];
    p = parent_[static_cast<std::size_t>(p)];  // path halving
    i = p;
  }
  return i;
}

void GridClusterer::cluster(const lidar::PointCloud& cloud, std::span<const std::uint32_t> indices,
                            std::vector<Cluster>& clusters) {
  const double inv_cell = 1.0 / config_.cell_size_m;
  const std::int32_t half = side_ / 2;
  occupied_cell_.clear();
  slot_top_z_.clear();
  point_slot_.resize(indices.size());
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const auto& p = cloud.points[indices[k]];
    // Shifted to positive before the cast: truncation is floor there.
    const double fx = p.x_m * inv_cell + half;
    const double fy = p.y_m * inv_cell + half;
    if (!(fx >= 0 && fy >= 0 && fx < side_ && fy < side_)) {
      point_slot_[k] = -1;
      continue;
    }
    const std::int32_t cell = static_cast<std::int32_t>(fy) * side_ + static_cast<std::int32_t>(fx);
    auto& slot = grid_[static_cast<std::size_t>(cell)];
    if (slot < 0) {
      slot = static_cast<std::int32_t>(occupied_cell_.size());
      occupied_cell_.push_back(cell);
      slot_top_z_.push_back(p.z_m);
      occupied_bits_[static_cast<std::size_t>(cell) >> 6U] |= std::uint64_t{1} << (static_cast<unsigned>(cell) & 63U);
    }
    auto& top = slot_top_z_[static_cast<std::size_t>(slot)];
    top = std::max(top, p.z_m);
    point_slot_[k] = slot;
  }

  const auto n_slots = static_cast<std::int32_t>(occupied_cell_.size());
  parent_.resize(static_cast<std::size_t>(n_slots));
  std::iota(parent_.begin(), parent_.end(), 0);
  for (std::int32_t s = 0; s < n_slots; ++s) {
    const std::int32_t cell = occupied_cell_[static_cast<std::size_t>(s)];
    const std::int32_t ix = cell % side_;
    const std::int32_t iy = cell / side_;
    const double cx = (ix - half + 0.5) * config_.cell_size_m;
    const double cy = (iy - half + 0.5) * config_.cell_size_m;
    const double r = std::sqrt(cx * cx + cy * cy);  // cell centres: no overflow for hypot to guard against
    // The line of sight modulo pi picks the direction list.
    double theta = std::atan2(cy, cx);
    if (theta < 0) theta += std::numbers::pi;
    auto dir = static_cast<std::size_t>(theta * static_cast<double>(kDirections) / std::numbers::pi);
    if (dir >= kDirections) dir = kDirections - 1;
    auto band = static_cast<std::size_t>(r / band_m_);
    if (band * kDirections + dir + 1 >= list_begin_.size()) band = (list_begin_.size() - 1) / kDirections - 1;
    const std::size_t list = band * kDirections + dir;
    const std::uint32_t short_end = list_short_end_[list];
    const float top = slot_top_z_[static_cast<std::size_t>(s)];
    const auto height_tolerance = static_cast<float>(config_.radial_height_tolerance_m);
    for (std::uint32_t o = list_begin_[list]; o < list_begin_[list + 1]; ++o) {
      const std::int32_t nx = ix + offsets_[o].first;
      const std::int32_t ny = iy + offsets_[o].second;
      if (nx < 0 || nx >= side_ || ny >= side_) continue;
      const auto ncell = static_cast<std::size_t>(ny * side_ + nx);
      if ((occupied_bits_[ncell >> 6U] & (std::uint64_t{1} << (ncell & 63U))) == 0) continue;
      const std::int32_t t = grid_[ncell];
      if (o >= short_end && std::fabs(slot_top_z_[static_cast<std::size_t>(t)] - top) > height_tolerance) continue;
      const std::int32_t a = find(s);
      const std::int32_t b = find(t);
      if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }

  // Components -> clusters (reusing the inner vectors' capacity).
  root_cluster_.assign(static_cast<std::size_t>(n_slots), -1);
  std::size_t count = 0;
  for (std::int32_t s = 0; s < n_slots; ++s) {
    const std::int32_t r = find(s);
    if (root_cluster_[static_cast<std::size_t>(r)] < 0) root_cluster_[static_cast<std::size_t>(r)] = static_cast<std::int32_t>(count++);
  }
  clusters.resize(count);
  for (auto& c : clusters) c.clear();
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::int32_t slot = point_slot_[k];
    if (slot < 0) continue;
    const auto ci = root_cluster_[static_cast<std::size_t>(find(slot))];
    clusters[static_cast<std::size_t>(ci)].push_back(indices[k]);
  }
  for (const std::int32_t cell : occupied_cell_) {
    grid_[static_cast<std::size_t>(cell)] = -1;
    occupied_bits_[static_cast<std::size_t>(cell) >> 6U] = 0;
  }
}

}  // namespace cooptraj::detection
