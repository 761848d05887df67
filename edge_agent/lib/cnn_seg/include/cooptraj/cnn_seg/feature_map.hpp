#pragma once
/// @file feature_map.hpp
/// Channel feature extraction of Apollo's CNN segmentation (paper, section
/// "Object detection based on Apollo CNN segmentation", stage 1): the point
/// cloud is projected onto a bird's-eye grid around the sensor and each cell
/// gets 8 statistics, A in R^{rows x cols x 8}.
///
/// Grid geometry (Apollo's cnn_seg convention, sensor frame, x forward, y left):
///   the grid covers x, y in (-range_m, range_m];
///   row = floor((range_m - x) * rows / (2 range_m))   (row 0 is the far front)
///   col = floor((range_m - y) * cols / (2 range_m))   (col 0 is the far left)
///   cell index = row * cols + col.
/// Cell centre: x_c = range_m - (row + 0.5) * 2 range_m / rows, likewise y_c with col.
///
/// The 8 channels (values exactly as Apollo's FeatureGenerator computes them):
///   max height       max z of the cell's points [m], 0 for an empty cell
///   top intensity    intensity / 255 of the highest point, 0 for an empty cell
///   mean height      mean z [m], 0 for an empty cell
///   mean intensity   mean intensity / 255, 0 for an empty cell
///   log count        log(1 + number of points)
///   direction        atan2(y_c, x_c) / (2 pi) of the cell centre, in (-0.5, 0.5]
///   distance         hypot(x_c, y_c) / distance_norm_m - 0.5 of the cell centre
///   non-empty        1 if the cell holds a point, else 0
/// Only finite points with min_height_m < z < max_height_m inside the grid count.
/// (Max height is the true maximum; Apollo starts it at -5 m, which differs
/// only when min_height_m < -5 m.) Intensity is expected in 0..255.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::cnn_seg {

/// The 8 bird's-eye statistics of a cell.
enum class FeatureChannel : std::uint8_t {
  kMaxHeight = 0,
  kTopIntensity,
  kMeanHeight,
  kMeanIntensity,
  kLogCount,
  kDirection,
  kDistance,
  kNonEmpty,
};

/// Number of feature channels.
inline constexpr int kFeatureChannels = 8;

/// Order of the channels in the network input blob.
enum class ChannelOrder : std::uint8_t {
  /// Apollo's blob order, what Apollo-trained cnn_seg models expect:
  /// max height, mean height, log count, direction, top intensity,
  /// mean intensity, distance, non-empty.
  kApollo = 0,
  /// The paper's listing order (the FeatureChannel enum order): max height,
  /// top intensity, mean height, mean intensity, log count, direction,
  /// distance, non-empty.
  kPaper = 1,
};

/// Plane index of `channel` in a blob laid out in `order` (0..7).
int channel_index(FeatureChannel channel, ChannelOrder order) noexcept;

/// Bird's-eye grid and feature settings. Defaults are Apollo's cnnseg.conf.
struct FeatureMapConfig {
  int rows = 640;                 ///< cells along x (network input height)
  int cols = 640;                 ///< cells along y (network input width)
  float range_m = 60.0F;          ///< half side of the grid: it covers (-range_m, range_m] in x and y [m]
  float min_height_m = -5.0F;     ///< points with z <= this are ignored [m]
  float max_height_m = 5.0F;      ///< points with z >= this are ignored [m]
  float distance_norm_m = 60.0F;  ///< divisor of the distance channel; Apollo uses a fixed 60 [m]
  ChannelOrder channel_order = ChannelOrder::kApollo;  ///< plane order of the blob
};

/// The rules a FeatureMapConfig must meet, keyed as `detection.cnn_seg` writes
/// them (rows, cols, range_m, min_height_m, max_height_m, distance_norm_m):
/// checked by its YAML binding and by BevGrid's constructor alike.
[[nodiscard]] config::Problems problems(const FeatureMapConfig& config);

/// Why an input point did not go into a cell. Counted per frame.
struct FeatureStats {
  std::uint64_t points_in = 0;       ///< points offered
  std::uint64_t points_used = 0;     ///< points that landed in a cell
  std::uint64_t non_finite = 0;      ///< NaN / infinite x, y, z or intensity: skipped
  std::uint64_t outside_height = 0;  ///< z outside (min_height_m, max_height_m): skipped
  std::uint64_t outside_grid = 0;    ///< x or y outside the grid: skipped
};

/// The network input of one frame plus the point-to-cell map.
struct FeatureMap {
  int rows = 0;                                        ///< grid rows (along x)
  int cols = 0;                                        ///< grid columns (along y)
  ChannelOrder channel_order = ChannelOrder::kApollo;  ///< plane order of `data`
  /// 8 planes of rows * cols floats (NCHW with N = 1), planes in `channel_order`.
  std::vector<float> data;
  /// For each input point: its cell index (row * cols + col), or -1 when skipped.
  std::vector<std::int32_t> point_cell;
  /// Number of points per cell (rows * cols), the un-normalised count.
  std::vector<std::uint32_t> cell_points;
  FeatureStats stats;  ///< what happened to the points of this frame

  /// Value of `channel` at (row, col); no bounds check.
  [[nodiscard]] float at(FeatureChannel channel, int row, int col) const noexcept {
    const auto plane = static_cast<std::size_t>(channel_index(channel, channel_order));
    const auto cells = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
    return data[plane * cells + static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                static_cast<std::size_t>(col)];
  }
};

/// Cell geometry of a bird's-eye grid (see the file comment).
class BevGrid {
 public:
  /// Throws ConfigError for rows / cols < 1, range_m <= 0, min >= max height or
  /// distance_norm_m <= 0 (any non-finite value too).
  explicit BevGrid(const FeatureMapConfig& config);

  /// Cell index of (x_m, y_m) in the sensor frame, or -1 outside the grid / not finite.
  [[nodiscard]] std::int32_t cell_of(float x_m, float y_m) const noexcept;
  /// Centre of cell (row, col) in the sensor frame [m].
  [[nodiscard]] std::array<float, 2> cell_centre_m(int row, int col) const noexcept;
  /// Row-direction cell size [m] (2 range_m / rows).
  [[nodiscard]] float row_size_m() const noexcept { return 2.0F * range_m_ / static_cast<float>(rows_); }
  /// Column-direction cell size [m] (2 range_m / cols).
  [[nodiscard]] float col_size_m() const noexcept { return 2.0F * range_m_ / static_cast<float>(cols_); }
  /// Number of rows (cells along x).
  [[nodiscard]] int rows() const noexcept { return rows_; }
  /// Number of columns (cells along y).
  [[nodiscard]] int cols() const noexcept { return cols_; }
  /// Half side of the grid [m].
  [[nodiscard]] float range_m() const noexcept { return range_m_; }
  /// rows * cols.
  [[nodiscard]] std::size_t cells() const noexcept {
    return static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_);
  }

 private:
  int rows_;
  int cols_;
  float range_m_;
};

/// Builds the 8-channel feature map of a cloud (Apollo FeatureGenerator).
class FeatureGenerator {
 public:
  /// Throws ConfigError on an invalid grid (see BevGrid).
  explicit FeatureGenerator(const FeatureMapConfig& config);

  /// Fills `out` for `points` (sensor frame). Reuses `out`'s buffers; never
  /// throws on bad points: they are skipped and counted in `out.stats`.
  void generate(std::span<const lidar::LidarPoint> points, FeatureMap& out) const;
  /// Convenience form of generate().
  [[nodiscard]] FeatureMap generate(std::span<const lidar::LidarPoint> points) const;

  /// The configuration given at construction.
  [[nodiscard]] const FeatureMapConfig& config() const noexcept { return config_; }
  /// The cell geometry.
  [[nodiscard]] const BevGrid& grid() const noexcept { return grid_; }

 private:
  FeatureMapConfig config_;
  BevGrid grid_;
  std::vector<float> direction_;  ///< constant plane, rows * cols
  std::vector<float> distance_;   ///< constant plane, rows * cols
};

}  // namespace cooptraj::cnn_seg
