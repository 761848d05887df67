#pragma once
/// @file turn_counts.hpp
/// Turn movements per approach (`eval --map`): the junction passages of the
/// truth trajectories and of an output table on one map, counted per approach
/// lanelet and turn, and how many of the truth's the table counts.

#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/output/output_table.hpp"
#include "cooptraj/worldmodel/junctions.hpp"

namespace cooptraj::fusion {

/// One cell of the count: vehicles from one approach lanelet making one turn.
struct TurnCountCell {
  worldmodel::Id approach = 0;
  worldmodel::Turn turn = worldmodel::Turn::kStraight;
  std::size_t truth = 0;   ///< observable truth passages
  std::size_t tracks = 0;  ///< passages of the table's tracks
};

struct TurnCounts {
  std::vector<TurnCountCell> cells;    ///< by approach id, then turn
  std::size_t truth_passages = 0;      ///< observable ones (the count's reference)
  std::size_t truth_unobservable = 0;  ///< passed while don't care (too few returns) on most of its rows: left out
  std::size_t track_passages = 0;
  std::size_t counted = 0;      ///< sum over cells of min(truth, tracks)
  std::size_t overcounted = 0;  ///< sum over cells of max(0, tracks - truth)
  /// counted / truth_passages: the share of vehicles the table counts in the right approach and turn
  /// (1 when the truth has no passage).
  [[nodiscard]] double accuracy() const { return truth_passages > 0 ? double(counted) / double(truth_passages) : 1.0; }
};

/// Counts the junction passages of `truth` (per vehicle id, in time order) and of `tracks` (per track id).
[[nodiscard]] TurnCounts count_turns(const worldmodel::WorldModel& world, const worldmodel::Junctions& junctions,
                                     const std::vector<metrics::GroundTruthRow>& truth,
                                     const std::vector<output::OutputRow>& tracks);

[[nodiscard]] nlohmann::json to_json(const TurnCounts& counts);

}  // namespace cooptraj::fusion
