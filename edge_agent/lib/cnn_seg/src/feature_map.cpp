#include "cooptraj/cnn_seg/feature_map.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {

namespace {

// Apollo blob plane of each FeatureChannel (enum order = paper order).
constexpr std::array<int, kFeatureChannels> kApolloPlane = {
    0,  // max height
    4,  // top intensity
    1,  // mean height
    5,  // mean intensity
    2,  // log count
    3,  // direction
    6,  // distance
    7,  // non-empty
};

bool finite(float v) noexcept { return std::isfinite(v); }

}  // namespace

int channel_index(FeatureChannel channel, ChannelOrder order) noexcept {
  const auto c = static_cast<std::size_t>(channel);
  return order == ChannelOrder::kApollo ? kApolloPlane[c] : static_cast<int>(c);
}

config::Problems problems(const FeatureMapConfig& c) {
  config::Problems out;
  config::require(out, c.rows >= 1 && c.rows <= 4096, "rows", "must be in [1, 4096] (got " + std::to_string(c.rows) + ")");
  config::require(out, c.cols >= 1 && c.cols <= 4096, "cols", "must be in [1, 4096] (got " + std::to_string(c.cols) + ")");
  config::require(out, finite(c.range_m) && c.range_m > 0.0F && c.range_m <= 500.0F, "range_m",
                  "must be in (0, 500] (got " + std::to_string(c.range_m) + ")");
  config::require(out, finite(c.min_height_m) && finite(c.max_height_m) && c.min_height_m < c.max_height_m,
                  "max_height_m",
                  "need min_height_m < max_height_m (got " + std::to_string(c.min_height_m) + " / " +
                      std::to_string(c.max_height_m) + ")");
  config::require(out, finite(c.distance_norm_m) && c.distance_norm_m > 0.0F, "distance_norm_m",
                  "must be > 0 (got " + std::to_string(c.distance_norm_m) + ")");
  return out;
}

BevGrid::BevGrid(const FeatureMapConfig& config)
    : rows_(config.rows), cols_(config.cols), range_m_(config.range_m) {
  config::throw_if_problems("cnn_seg", problems(config));
}

std::int32_t BevGrid::cell_of(float x_m, float y_m) const noexcept {
  if (!finite(x_m) || !finite(y_m)) return -1;
  // Apollo's F2I: floor((range - v) * cells / (2 range)); rows follow x, cols follow y.
  const double row = std::floor((static_cast<double>(range_m_) - x_m) * rows_ / (2.0 * range_m_));
  const double col = std::floor((static_cast<double>(range_m_) - y_m) * cols_ / (2.0 * range_m_));
  if (row < 0.0 || row >= rows_ || col < 0.0 || col >= cols_) return -1;
  return static_cast<std::int32_t>(row) * cols_ + static_cast<std::int32_t>(col);
}

std::array<float, 2> BevGrid::cell_centre_m(int row, int col) const noexcept {
  return {range_m_ - (static_cast<float>(row) + 0.5F) * row_size_m(),
          range_m_ - (static_cast<float>(col) + 0.5F) * col_size_m()};
}

FeatureGenerator::FeatureGenerator(const FeatureMapConfig& config) : config_(config), grid_(config) {
  direction_.resize(grid_.cells());
  distance_.resize(grid_.cells());
  for (int row = 0; row < grid_.rows(); ++row) {
    for (int col = 0; col < grid_.cols(); ++col) {
      const auto [x_m, y_m] = grid_.cell_centre_m(row, col);
      const auto idx = static_cast<std::size_t>(row) * static_cast<std::size_t>(grid_.cols()) +
                       static_cast<std::size_t>(col);
      direction_[idx] = static_cast<float>(std::atan2(static_cast<double>(y_m), static_cast<double>(x_m)) /
                                           (2.0 * std::numbers::pi));
      distance_[idx] = static_cast<float>(std::hypot(static_cast<double>(x_m), static_cast<double>(y_m)) /
                                              static_cast<double>(config_.distance_norm_m) -
                                          0.5);
    }
  }
}

void FeatureGenerator::generate(std::span<const lidar::LidarPoint> points, FeatureMap& out) const {
  const std::size_t cells = grid_.cells();
  const ChannelOrder order = config_.channel_order;
  out.rows = grid_.rows();
  out.cols = grid_.cols();
  out.channel_order = order;
  out.data.assign(cells * kFeatureChannels, 0.0F);
  out.point_cell.assign(points.size(), -1);
  out.cell_points.assign(cells, 0U);
  out.stats = FeatureStats{};
  out.stats.points_in = points.size();

  auto plane = [&](FeatureChannel c) {
    return out.data.data() + static_cast<std::size_t>(channel_index(c, order)) * cells;
  };
  float* max_height = plane(FeatureChannel::kMaxHeight);
  float* top_intensity = plane(FeatureChannel::kTopIntensity);
  float* mean_height = plane(FeatureChannel::kMeanHeight);
  float* mean_intensity = plane(FeatureChannel::kMeanIntensity);
  float* log_count = plane(FeatureChannel::kLogCount);
  float* non_empty = plane(FeatureChannel::kNonEmpty);

  for (std::size_t i = 0; i < points.size(); ++i) {
    const lidar::LidarPoint& p = points[i];
    if (!finite(p.x_m) || !finite(p.y_m) || !finite(p.z_m) || !finite(p.intensity)) {
      ++out.stats.non_finite;
      continue;
    }
    if (p.z_m <= config_.min_height_m || p.z_m >= config_.max_height_m) {
      ++out.stats.outside_height;
      continue;
    }
    const std::int32_t cell = grid_.cell_of(p.x_m, p.y_m);
    if (cell < 0) {
      ++out.stats.outside_grid;
      continue;
    }
    ++out.stats.points_used;
    out.point_cell[i] = cell;
    const auto c = static_cast<std::size_t>(cell);
    const float intensity = p.intensity / 255.0F;
    // The first point of a cell sets the maximum; later ones replace it only
    // when strictly higher (Apollo keeps the first of equal heights).
    if (out.cell_points[c] == 0U || p.z_m > max_height[c]) {
      max_height[c] = p.z_m;
      top_intensity[c] = intensity;
    }
    mean_height[c] += p.z_m;
    mean_intensity[c] += intensity;
    ++out.cell_points[c];
  }

  float* direction = plane(FeatureChannel::kDirection);
  float* distance = plane(FeatureChannel::kDistance);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint32_t n = out.cell_points[c];
    if (n > 0U) {
      mean_height[c] /= static_cast<float>(n);
      mean_intensity[c] /= static_cast<float>(n);
      non_empty[c] = 1.0F;
    }
    log_count[c] = std::log1p(static_cast<float>(n));
    direction[c] = direction_[c];
    distance[c] = distance_[c];
  }
}

FeatureMap FeatureGenerator::generate(std::span<const lidar::LidarPoint> points) const {
  FeatureMap out;
  generate(points, out);
  return out;
}

}  // namespace cooptraj::cnn_seg
