#pragma once
/// @file cluster2d.hpp
/// Cell clustering of Apollo's CNN segmentation (Apollo cluster2d; paper,
/// "Object detection based on Apollo CNN segmentation", stage 3):
///  1. a cell is an object cell when objectness >= objectness_threshold (and,
///     unless use_all_cells, it holds a point);
///  2. every cell points at a centre cell: (row, col) + offset / cell size,
///     rounded and clamped to the grid;
///  3. from each object cell the chain cell -> centre -> centre ... is followed;
///     a chain that closes on itself marks its loop cells as centres, and every
///     cell of a chain joins the set (union-find) of the cell the chain ends at;
///  4. 4-neighbouring centre cells are united;
///  5. each set of object cells is a candidate: score = mean confidence of its
///     cells, height = mean height output, class = argmax of the mean class
///     probabilities;
///  6. a candidate keeps the points of its cells with z <= height + height_threshold_m,
///     and survives when score >= confidence_threshold and it has >= min_points points.
/// Points are those the FeatureMap placed in a cell (so points outside the
/// height limits are never clustered; Apollo clusters every ROI point).

#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/cnn_seg/cnn_model.hpp"
#include "cooptraj/cnn_seg/feature_map.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::cnn_seg {

/// Apollo's 5 classes (MetaType order: unknown, small motor vehicle, big motor
/// vehicle, non-motor vehicle, pedestrian) as CoopTraj classes.
inline const std::vector<ObjectClass> kApolloClassLabels = {ObjectClass::kUnknown, ObjectClass::kCar,
                                                            ObjectClass::kTruck, ObjectClass::kCyclist,
                                                            ObjectClass::kPedestrian};

/// Clustering and post-processing settings; defaults are Apollo's cnnseg.conf.
struct ClusterConfig {
  float objectness_threshold = 0.5F;  ///< object cell when objectness >= this
  float confidence_threshold = 0.1F;  ///< drop clusters whose mean confidence is below [0..1]
  float height_threshold_m = 0.5F;    ///< drop points above cluster height + this; < 0 keeps all [m]
  std::uint32_t min_points = 3;       ///< drop clusters with fewer points
  bool use_all_cells = true;          ///< empty cells may be object cells too (links clusters across gaps)
  /// Label of class plane k; a plane beyond the list gives ObjectClass::kUnknown.
  std::vector<ObjectClass> class_labels = kApolloClassLabels;
};

/// The rules a ClusterConfig must meet (objectness_threshold and
/// confidence_threshold in [0, 1], a finite height_threshold_m, min_points >= 1):
/// checked by its YAML binding and by CellClusterer's constructor alike.
[[nodiscard]] config::Problems problems(const ClusterConfig& config);

/// One segmented object: the input points it owns, for box fitting.
struct CnnCluster {
  std::vector<std::uint32_t> point_indices;  ///< indices into the input cloud, ascending
  float score = 0.0F;                        ///< mean confidence (positiveness) of its cells [0..1]
  ObjectClass label = ObjectClass::kUnknown;  ///< class of the highest mean class probability
};

/// What happened in one clustering call.
struct ClusterStats {
  std::uint64_t object_cells = 0;          ///< cells that passed the objectness threshold
  std::uint64_t candidates = 0;            ///< cell sets before post-processing
  std::uint64_t dropped_low_score = 0;     ///< candidates below confidence_threshold
  std::uint64_t dropped_few_points = 0;    ///< candidates with fewer than min_points points
  std::uint64_t points_above_height = 0;   ///< points removed by the height filter
  std::uint64_t clusters = 0;              ///< clusters returned
};

/// Groups object cells into clusters and maps them back to points.
class CellClusterer {
 public:
  /// `grid` gives the cell size the metric offsets are divided by. Throws
  /// ConfigError for non-finite thresholds or an invalid grid.
  CellClusterer(const ClusterConfig& config, const FeatureMapConfig& grid);

  /// Clusters one frame. `features` must be the map built from `points` and
  /// `outputs` the network outputs for it (this grid); otherwise returns
  /// kInvalidArgument and leaves `clusters` empty. Never throws on bad values:
  /// NaN outputs simply fail the thresholds.
  Status cluster(const CnnOutputs& outputs, const FeatureMap& features, std::span<const lidar::LidarPoint> points,
                 std::vector<CnnCluster>& clusters, ClusterStats* stats = nullptr);

  /// The configuration given at construction.
  [[nodiscard]] const ClusterConfig& config() const noexcept { return config_; }

 private:
  std::uint32_t find(std::uint32_t cell) noexcept;

  ClusterConfig config_;
  BevGrid grid_;
  // Per-cell scratch, reused between frames.
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> centre_;
  std::vector<std::uint8_t> state_;  // 0 untouched, 1 done, 2 on the current chain
  std::vector<std::uint8_t> is_object_;
  std::vector<std::uint8_t> is_centre_;
  std::vector<std::int32_t> cluster_of_cell_;  // candidate id of each object cell
  std::vector<std::int32_t> id_of_root_;      // candidate id of each set root
  std::vector<std::uint32_t> chain_;
};

}  // namespace cooptraj::cnn_seg
