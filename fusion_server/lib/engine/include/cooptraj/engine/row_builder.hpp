#pragma once
/// @file row_builder.hpp
/// Tracks -> rows of the paper's output table: map-frame state from the
/// tracker, Frenet / lanelet / lane columns from the road model, headway and
/// closest distances relative to the reference CAV.

#include <optional>
#include <vector>

#include "cooptraj/engine/road_model.hpp"
#include "cooptraj/output/output_table.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::engine {

/// The reference CAV at the tick (the paper's Tesla), map frame.
struct ReferencePose {
  double x_m = 0, y_m = 0;   ///< its reference point (GNSS antenna / body origin)
  double heading_rad = 0;
};

struct RowBuilderConfig {
  bool drop_off_road = true;      ///< drop tracks the road model says are off the road
  bool confirmed_only = true;     ///< emit only confirmed (and coasting) tracks
};

/// Counters of one build call.
struct RowStats {
  std::size_t rows = 0;
  std::size_t off_road_dropped = 0;
  std::size_t off_road_flagged = 0;
  std::size_t tentative_skipped = 0;
};

/// Builds the rows of one tick. `road` and `reference` may be null/absent: the
/// dependent columns stay empty.
std::vector<output::OutputRow> build_rows(const std::vector<tracking::Track>& tracks, TimestampNs tick_ns,
                                          const RowBuilderConfig& config, const RoadModel* road,
                                          const std::optional<ReferencePose>& reference, RowStats& stats);

}  // namespace cooptraj::engine
