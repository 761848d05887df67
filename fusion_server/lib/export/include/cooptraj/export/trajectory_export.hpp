#pragma once
/// @file trajectory_export.hpp
/// The output table as the datasets car-following research already reads:
/// NGSIM (the US-101 / I-80 trajectory columns) and highD (recordingMeta,
/// tracksMeta, tracks). Pure: rows in, text to streams out.
///
/// Lane frame. Every vehicle row is placed on a lane chain (a run of lanelets
/// each the only successor of the one before, world_model.hpp) with s along
/// the chain, the chain of its left and right neighbour lanes (same direction)
/// with its s projected there, and its lateral distance from the left edge of
/// the leftmost same-direction lane. With a map the world model gives these;
/// without one the table's own columns do: chain = lane_id_sv, s =
/// pos_x_sv_f, neighbours = lane_id_sv -/+ 1, lateral = (lane - 0.5) *
/// lane width + pos_y_sv_f (right for a freeway table; roads with merges need
/// the map).
///
/// Car following, per frame, among vehicles (car, truck, unknown; pedestrians
/// and cyclists are left out and counted): the preceding vehicle is the
/// nearest ahead on the same chain (centres at most max_gap_m apart), the
/// following the nearest behind; on a neighbour chain the alongside vehicle
/// overlaps the ego's length (|ds| < (length + length') / 2), else the
/// nearest ahead / behind. Gaps (ego e, preceding p, centres s, lengths L):
///  - highD dhw = s_p - s_e - (L_p + L_e) / 2 (rear bumper of p to front of e),
///    thw = dhw / v_e, ttc = dhw / (v_e - v_p) while closing; 0 = none;
///  - NGSIM Space_Headway = front to front = s_p - s_e + (L_p - L_e) / 2,
///    Time_Headway = Space_Headway / v_e (9999.99 at standstill, as NGSIM);
///    0 without a preceding vehicle.
/// v is the velocity (vel_x_sv_m, vel_y_sv_m) along the lane's direction
/// (without a map: along the vehicle's heading). Frames: 1 + the tick index at
/// the table's median tick period.

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/output/output_table.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::trajexport {

/// Settings of the exports.
struct ExportConfig {
  enum class Units { kFeet, kMetres };
  Units ngsim_units = Units::kFeet;  ///< NGSIM's files are in feet
  double max_gap_m = 250.0;          ///< no preceding / following vehicle further than this (centres) [m]
  double lane_width_m = 3.7;         ///< lateral position without a map [m]
  int recording_id = 1;              ///< highD file prefix (01_tracks.csv, ...)
};

/// Where a row is on the lanes (see the file comment).
struct LanePosition {
  bool valid = false;           ///< false: off the lanes (or not a vehicle); left out of the exports
  std::int64_t chain = -1;      ///< lane chain key
  double s_m = 0;               ///< along the chain [m]
  double chain_length_m = 0;    ///< the chain's length (0 = unknown) [m]
  std::optional<std::int64_t> left_chain, right_chain;  ///< same-direction neighbour chains
  double s_left_m = 0, s_right_m = 0;                   ///< s projected onto them [m]
  double lateral_m = 0;         ///< from the left edge of the leftmost same-direction lane, positive right [m]
  int lane_id = 0;              ///< 1 = leftmost
  double lane_heading_rad = 0;  ///< the lane's direction at the point (map yaw) [rad]
  double v_long_mps = 0;        ///< speed along the lane [m/s]
  double v_lat_mps = 0;         ///< speed across it, positive right [m/s]
};

/// Lane positions from the table's own columns (no map).
[[nodiscard]] std::vector<LanePosition> lane_positions_from_table(const std::vector<output::OutputRow>& rows,
                                                                  const ExportConfig& config);
/// Lane positions from the world model (the map the table was written on, in its frame).
[[nodiscard]] std::vector<LanePosition> lane_positions_from_map(const std::vector<output::OutputRow>& rows,
                                                                const worldmodel::WorldModel& model);

/// Neighbours and gaps of one row; ids 0 = none (as highD and NGSIM write them).
struct Relations {
  std::uint64_t preceding = 0, following = 0;
  std::uint64_t left_preceding = 0, left_alongside = 0, left_following = 0;
  std::uint64_t right_preceding = 0, right_alongside = 0, right_following = 0;
  double dhw_m = 0;               ///< highD distance headway (net gap) [m]
  double thw_s = 0;               ///< highD time headway [s]
  double ttc_s = 0;               ///< time to collision [s]
  double preceding_v_mps = 0;     ///< the preceding vehicle's speed along the lane [m/s]
  double space_headway_m = 0;     ///< NGSIM front to front [m]
  double time_headway_s = 0;      ///< NGSIM [s]
};

/// The frame numbering of a table.
struct Frames {
  TimestampNs start_ns = 0;   ///< time of frame 1
  TimestampNs period_ns = 0;  ///< median tick period
  std::vector<int> frame;     ///< per row, 1-based
};
/// Frames of the rows (period = the median difference of consecutive distinct times; 100 ms when there is one time).
[[nodiscard]] Frames number_frames(const std::vector<output::OutputRow>& rows);

/// Car-following relations of every row (rows with invalid positions get none).
[[nodiscard]] std::vector<Relations> car_following(const std::vector<output::OutputRow>& rows,
                                                   const std::vector<LanePosition>& positions, const Frames& frames,
                                                   const ExportConfig& config);

/// What an export wrote.
struct ExportSummary {
  std::size_t rows = 0;        ///< rows written
  std::size_t vehicles = 0;    ///< distinct vehicle ids written
  std::size_t off_lanes = 0;   ///< vehicle rows left out: no lane position
  std::size_t not_vehicles = 0;  ///< pedestrian / cyclist rows left out
  std::size_t with_preceding = 0;  ///< rows that have a preceding vehicle
};

/// NGSIM trajectory table (header + one line per vehicle row, sorted by vehicle then frame).
ExportSummary write_ngsim(std::ostream& out, const std::vector<output::OutputRow>& rows,
                          const std::vector<LanePosition>& positions, const std::vector<Relations>& relations,
                          const Frames& frames, const ExportConfig& config);

/// highD's three files. `lane_markings_m`: lateral positions of the lane
/// markings from the left edge (recordingMeta lowerLaneMarkings; every
/// vehicle is written with drivingDirection 2, x along its lane chain).
ExportSummary write_highd(std::ostream& recording_meta, std::ostream& tracks_meta, std::ostream& tracks,
                          const std::vector<output::OutputRow>& rows, const std::vector<LanePosition>& positions,
                          const std::vector<Relations>& relations, const Frames& frames,
                          const std::vector<double>& lane_markings_m, const ExportConfig& config);

/// Lane marking positions from the left edge at a map point: the borders of
/// the same-direction road lanes there, left to right; empty off the road.
/// (Without a map, `fusion_server export` writes k * lane width, k = 0..lanes.)
[[nodiscard]] std::vector<double> lane_markings_at(const worldmodel::WorldModel& model, double x_m, double y_m,
                                                   double heading_rad);

}  // namespace cooptraj::trajexport
