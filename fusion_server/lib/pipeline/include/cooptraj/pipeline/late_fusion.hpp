#pragma once
/// @file late_fusion.hpp
/// The paper's late fusion strategy (sec. "Late fusion strategy"): after all
/// boxes are in one frame, the IoU between boxes of different agents is
/// computed; above a threshold the box with the higher confidence is kept,
/// below it both are kept.
///
/// Precisely, for boxes already brought to one instant in the map frame:
///  1. Candidate pairs are pairs of boxes from *different* agents (a single
///     agent's overlapping boxes are never fused with each other) whose
///     rotated-box IoU (BEV or 3D) is > `iou_threshold` (and, with
///     `require_same_class`, whose classes agree; kUnknown agrees with all).
///     They are found through a uniform grid over the map plane (each box is
///     filed under every cell its bounding circle's square touches), so only
///     nearby boxes are compared; `CandidateSearch::kAllPairs` compares every
///     pair and gives exactly the same pairs (the reference and benchmark baseline).
///  2. Boxes are visited by descending score (ties: lower agent index, then
///     lower input index). An unassigned box becomes a cluster's "keeper" and
///     takes, from every other agent, its unassigned candidate partner with
///     the highest IoU (ties: lower input index). So a cluster holds at most
///     one box per agent and never chains through intermediate boxes.
///  3. Each cluster gives one Detection, `observed_by` = its agents (the
///     keeper's first, then by agent index):
///     - kKeepHigherConfidence (the paper): the keeper box as is.
///     - kCovarianceWeighted: centre = information-weighted mean of the
///       members' centres, x = P * sum(C_i^-1 x_i), covariance
///       P = (sum C_i^-1)^-1; size, heading, class and score of the keeper. A
///       member covariance that is not symmetric positive definite is
///       replaced by `default_position_sigma_m`^2 * I.
/// Pure and deterministic; per-call scratch memory is kept between calls.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/pipeline/projection.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::pipeline {

/// How the boxes of one object seen by several agents become one box.
enum class MergeStrategy : std::uint8_t {
  kKeepHigherConfidence = 0,  ///< the paper: keep the higher-confidence box
  kCovarianceWeighted,        ///< information-weighted mean of the centres
};
/// Which overlap measure decides "same object".
enum class IouKind : std::uint8_t { kBev = 0, k3d };
/// How candidate pairs are found.
enum class CandidateSearch : std::uint8_t {
  kGrid = 0,  ///< uniform grid spatial index
  kAllPairs,  ///< every pair (reference / baseline, O(n^2))
};

/// Settings of the late fusion.
struct FusionConfig {
  /// IoU above which two boxes of different agents are one object [-], in [0, 1).
  /// The paper gives no value; 0.2 tolerates the decimetre-level misalignment
  /// of two agents' GNSS/INS poses on car-sized boxes.
  double iou_threshold = 0.2;
  IouKind iou = IouKind::kBev;
  MergeStrategy merge = MergeStrategy::kKeepHigherConfidence;
  bool require_same_class = false;        ///< only fuse boxes whose classes agree
  double grid_cell_m = 4.0;               ///< spatial index cell size [m], > 0
  double default_position_sigma_m = 0.5;  ///< weighted merge: sigma for a box without a usable covariance [m], > 0
  /// kGrid in service; kAllPairs only as the reference for tests and benchmarks.
  CandidateSearch candidate_search = CandidateSearch::kGrid;
};

/// Reads a `FusionConfig` (keys: iou_threshold, iou: bev|3d, merge:
/// keep_higher_confidence|covariance_weighted, require_same_class,
/// grid_cell, default_position_sigma, candidate_search: grid|all_pairs).
void bind(config::Node& node, FusionConfig& config);

/// The unusable values of `config` by YAML key (see config::Problem).
[[nodiscard]] config::Problems problems(const FusionConfig& config);
/// Throws cooptraj::ConfigError "fusion: <key>: <problem>" for the first of `problems(config)`.
void validate(const FusionConfig& config);

/// What one fusion call did.
struct FusionStats {
  std::size_t boxes_in = 0;          ///< boxes offered
  std::size_t boxes_invalid = 0;     ///< skipped: invalid box (see oriented_box.hpp) or agent index out of range
  std::size_t iou_evaluations = 0;   ///< IoU computations (the cost the index saves)
  std::size_t candidate_pairs = 0;   ///< pairs above the threshold
  std::size_t boxes_merged = 0;      ///< boxes absorbed into another agent's box
  std::size_t detections_out = 0;    ///< detections produced
  bool operator==(const FusionStats&) const = default;
};

/// The late-fusion engine (see file comment).
class LateFusion {
 public:
  /// @throws cooptraj::ConfigError for an invalid config.
  explicit LateFusion(const FusionConfig& config);

  /// Fuses `boxes` (map frame, all at `stamp_ns`). `agent_ids[b.agent_index]`
  /// names each box's agent in `observed_by`.
  [[nodiscard]] tracking::DetectionBatch fuse(std::span<const MapBox> boxes, std::span<const std::string> agent_ids,
                                              TimestampNs stamp_ns, CandidateSearch search);
  /// `fuse` with the configured `candidate_search`.
  [[nodiscard]] tracking::DetectionBatch fuse(std::span<const MapBox> boxes, std::span<const std::string> agent_ids,
                                              TimestampNs stamp_ns) {
    return fuse(boxes, agent_ids, stamp_ns, config_.candidate_search);
  }

  /// Statistics of the latest `fuse` call.
  [[nodiscard]] const FusionStats& last_stats() const noexcept { return stats_; }
  [[nodiscard]] const FusionConfig& config() const noexcept { return config_; }

 private:
  struct Edge {
    std::uint32_t a = 0, b = 0;  ///< a < b (indices into valid_)
    double iou = 0;
  };
  void find_pairs_grid();
  void find_pairs_all();
  void consider(std::uint32_t a, std::uint32_t b);

  FusionConfig config_;
  FusionStats stats_;
  // Scratch, reused between calls.
  std::vector<std::uint32_t> valid_;       ///< input indices of valid boxes
  std::vector<OrientedBox3D> shapes_;      ///< per valid box
  std::vector<std::uint32_t> agents_;      ///< per valid box
  std::vector<ObjectClass> classes_;       ///< per valid box
  std::vector<Edge> edges_;
  std::vector<std::uint64_t> cell_keys_;   ///< sorted grid entries: key << 32 | index
  std::vector<std::uint32_t> seen_;        ///< de-duplication stamp per valid box
  std::vector<std::uint32_t> oversized_;   ///< boxes spanning too many cells to file
};

}  // namespace cooptraj::pipeline
