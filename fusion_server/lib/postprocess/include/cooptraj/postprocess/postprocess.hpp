#pragma once
/// @file postprocess.hpp
/// The whole post-processing of an output table (paper Fig. "Post-processing
/// pipeline"): group rows into trajectories, de-noise and reject outliers in the
/// map and Frenet frames, detect ID switches, fill the gaps, merge, bound the
/// kinematics (kinematics.hpp), resolve overlapping boxes, write flags.
///
///     auto result = postprocess::postprocess(rows, read_report.extra_columns, config, road_frame.get());
///     out << output::csv_header(result.extra_columns) << '\n';
///     for (const auto& row : result.rows) out << output::csv_row(row, result.extra_columns) << '\n';

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/output/output_table.hpp"
#include "cooptraj/postprocess/config.hpp"
#include "cooptraj/postprocess/kalman.hpp"
#include "cooptraj/postprocess/reconstruction.hpp"
#include "cooptraj/postprocess/road_frame.hpp"

namespace cooptraj::postprocess {

/// Flag columns added to the table (values "0"/"1"; merged_from = the input ID
/// the row had, written on every row of a merged trajectory that is not a
/// reconstructed one, empty elsewhere).
inline constexpr const char* kOutlierReplacedColumn = "outlier_replaced";
inline constexpr const char* kReconstructedColumn = "reconstructed";
inline constexpr const char* kMergedFromColumn = "merged_from";
/// "1" where the data break an acceleration or jerk bound and the kinematics
/// step kept them (a real hard manoeuvre, see kinematics.hpp).
inline constexpr const char* kHardManoeuvreColumn = "hard_manoeuvre";

/// The reference-relative columns (distance_sv, closest_distance_longitudinal /
/// _lateral) of a row whose SV moved ds downtrack and dd crosstrack (first
/// order for the distance); a column that is empty stays empty.
void move_reference_relative(output::OutputRow& row, double ds, double dd);

/// Throws cooptraj::ConfigError "postprocess config: <key>: <problem>" for the
/// first of `problems(config)` (config.hpp).
void validate(const PostprocessConfig& config);

/// One decided link, for the report: a fuzzy (paper) link carries the Thetas,
/// a re-entry link its cost and margin.
struct LinkRecord {
  std::uint64_t old_id = 0;
  std::uint64_t new_id = 0;
  bool reentry = false;
  double gap_s = 0;
  double theta = 0;
  double theta_downtrack = 0, theta_speed = 0, theta_box = 0;
  double implied_speed_mps = 0;
  double reentry_cost = 0, reentry_margin = 0;
  std::size_t filled_rows = 0;
  std::uint64_t id_after = 0;       ///< the ID both pieces carry in the output
  /// The filled gap's predictions (empty when it was not filled): forward from
  /// the old piece's last row, backward from the new piece's first row, and
  /// their fusion (the reconstructed rows' positions).
  std::vector<GapSample> predictions;
};

/// What post-processing did, counted.
struct PostprocessReport {
  std::size_t input_rows = 0;
  std::size_t output_rows = 0;
  std::size_t input_tracks = 0;
  std::size_t output_tracks = 0;
  // Bad input
  std::size_t skipped_nonfinite_rows = 0;   ///< a required value is NaN / inf
  std::size_t skipped_duplicate_rows = 0;   ///< same ID and Time as an earlier row (the first is kept)
  std::size_t reordered_rows = 0;           ///< rows found before an earlier time of their track (sorted)
  std::size_t short_tracks = 0;             ///< tracks below min_track_samples, passed through unchanged
  std::size_t short_track_rows = 0;
  // De-noising
  bool noise_estimated = false;             ///< measurement noise estimated from the data (else fixed)
  MapNoise map_noise;                       ///< used by the map-frame filter
  FrenetNoise frenet_noise;                 ///< used by the Frenet filters
  double chi2_threshold_map = 0;            ///< T for 4 dof
  double chi2_threshold_frenet = 0;         ///< T for 2 dof (the crosstrack test uses 1 dof)
  std::size_t outliers_map = 0;             ///< rows rejected by the map-frame test
  std::size_t outliers_frenet = 0;          ///< rows rejected by a Frenet test
  std::size_t outlier_rows = 0;             ///< rows flagged outlier_replaced
  std::size_t filter_restarts = 0;
  double nis_mean_map = 0;                  ///< mean lambda of accepted samples; ~4 when the noise model fits
  double nis_mean_frenet = 0;               ///< ~2 when the noise model fits
  std::string frenet_source;                ///< "map", "input" or "none"
  std::size_t road_frame_misses = 0;        ///< vehicle rows the road frame could not place (Frenet left empty)
  // Linking and reconstruction
  std::size_t link_candidates = 0;          ///< pairs inside the horizon
  std::size_t rejected_lane = 0;
  std::size_t rejected_implied_speed = 0;
  std::size_t rejected_score = 0;
  std::size_t reentry_links = 0;  ///< links of the second (re-entry) stage
  std::size_t unfilled_gaps = 0;  ///< links longer than reconstruction.max_gap_s
  std::vector<LinkRecord> links;
  std::size_t reconstructed_rows = 0;
  std::string gap_speed;                 ///< reconstruction.speed: "gap_mean" or "ends"
  std::size_t overlap_rows_dropped = 0;  ///< rows of an old piece where the linked new piece had begun
  std::size_t linked_end_outliers_dropped = 0;  ///< outlier rows past a linked piece's last (first) accepted row
  std::size_t birth_speeds_replaced = 0; ///< first rows of tracks whose speed came from their positions
  // Overlaps: rows removed where two trajectories' boxes overlapped
  std::size_t overlap_reconstructed_rows_removed = 0;
  std::size_t overlap_measured_rows_removed = 0;
  // Kinematics (kinematics.hpp)
  std::size_t kinematics_spans = 0;              ///< spans re-solved
  std::size_t kinematics_bounded_rows = 0;       ///< rows where a bound is active in the answer
  std::size_t hard_manoeuvre_rows = 0;           ///< rows flagged hard_manoeuvre (bounds released)
  std::size_t kinematics_unconverged_spans = 0;  ///< spans the step limit ended (should be 0)
  double kinematics_max_shift_m = 0;             ///< largest move of a row along its path [m]
};

/// The refined table.
struct PostprocessResult {
  std::vector<output::OutputRow> rows;     ///< sorted by time, then ID
  std::vector<std::string> extra_columns;  ///< the input's extra columns, then the flag columns
  PostprocessReport report;
};

/// Post-processes `rows` (any order). `input_extra_columns` are the extra
/// columns the reader found (kept). With `road_frame`, the Frenet and lane
/// columns are recomputed from the refined map positions; without it, the
/// input's Frenet columns are filtered when every row of a track has them and
/// otherwise left as they are. Bad rows are skipped and counted, never thrown.
/// Throws ConfigError for an invalid config (see validate).
[[nodiscard]] PostprocessResult postprocess(std::span<const output::OutputRow> rows,
                                            std::span<const std::string> input_extra_columns,
                                            const PostprocessConfig& config, const RoadFrame* road_frame);

/// The report as one JSON document (pretty-printed).
[[nodiscard]] std::string report_to_json(const PostprocessReport& report);

}  // namespace cooptraj::postprocess
