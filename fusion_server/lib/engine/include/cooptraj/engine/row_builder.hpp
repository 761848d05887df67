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
  /// A pedestrian or cyclist track off the road but within this distance of it (on a sidewalk, a
  /// crossing's kerb) is kept: the people beside the traffic are part of the scene, the clutter farther
  /// away is not. 4 m holds the sidewalk and the verge of a city street (kerb to building line 2-4 m) [m];
  /// 0 = treated like the vehicles.
  double person_road_margin_m = 4.0;
  /// A box's heading is ambiguous by pi, and the tracker resolves it with the velocity only above its
  /// heading_flip_min_speed_mps (2 m/s): a track slower than this whose heading opposes its lane's
  /// direction (by more than 90 deg) is written pointing along the lane, a vehicle queued at a junction
  /// not being one that reverses. The tracker's own state is left alone [m/s]; 0 = off.
  double heading_from_lane_below_mps = 2.0;
};

/// Counters of one build call.
struct RowStats {
  std::size_t rows = 0;
  std::size_t off_road_dropped = 0;
  std::size_t off_road_flagged = 0;
  std::size_t persons_beside_road = 0;  ///< pedestrian / cyclist rows kept within person_road_margin_m
  std::size_t tentative_skipped = 0;
  std::size_t headings_from_lane = 0;  ///< rows whose heading was turned to their lane's direction
};

/// Builds the rows of one tick. `road` and `reference` may be null/absent: the
/// dependent columns stay empty.
std::vector<output::OutputRow> build_rows(const std::vector<tracking::Track>& tracks, TimestampNs tick_ns,
                                          const RowBuilderConfig& config, const RoadModel* road,
                                          const std::optional<ReferencePose>& reference, RowStats& stats);

}  // namespace cooptraj::engine
