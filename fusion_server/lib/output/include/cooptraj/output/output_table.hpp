#pragma once
/// @file output_table.hpp
/// The paper's output table (Table "Output of data processing pipeline"): one
/// row per surrounding vehicle (SV) per fusion tick, the NGSIM-style dataset
/// CoopTraj produces. Shared by the fusion server (writer), post-processing
/// (reader and writer) and evaluation (reader).
///
/// Columns, in the paper's order, then CoopTraj's extra columns:
///
/// | column | unit | meaning |
/// |---|---|---|
/// | ID | | track id, unique in a run, never reused |
/// | Time | s | fusion time, seconds since the Unix epoch (9 decimals) |
/// | distance_sv | m | headway: reference point of the reference CAV to the SV centre |
/// | pos_x_sv_f | m | Frenet downtrack s |
/// | pos_y_sv_f | m | Frenet crosstrack d, positive to the right |
/// | pos_x_sv_m, pos_y_sv_m | m | SV centre in the map frame |
/// | heading_sv_m | deg | map-frame yaw, counter-clockwise from east, in (-180, 180] |
/// | dim_x_sv, dim_y_sv, dim_z_sv | m | length, width, height |
/// | speed_sv | m/s | speed in the map frame |
/// | acc_sv | m/s^2 | acceleration along the road (Frenet) |
/// | closest_distance_longitudinal | m | SV minus reference CAV downtrack (Frenet) |
/// | closest_distance_lateral | m | SV minus reference CAV crosstrack (Frenet) |
/// | lanelet_id_sv | | Lanelet2 id of the lanelet holding the SV centre |
/// | lane_id_sv | | 1 = leftmost lane in the driving direction |
/// | total_lanes | | lanes at the SV position |
/// | pos_z_sv_m | m | extra: centre height in the map frame |
/// | vel_x_sv_m, vel_y_sv_m | m/s | extra: velocity in the map frame |
/// | yaw_rate_sv | deg/s | extra |
/// | class | | extra: unknown, car, truck, pedestrian, cyclist |
/// | score | | extra: track confidence in [0, 1] |
/// | status | | extra: tentative, confirmed, coasting |
/// | observed_by | | extra: agents that saw the SV this tick, '|'-separated |
///
/// Values that are not known (e.g. the Frenet and lane columns without a map)
/// are empty cells. Readers accept any extra columns after these (e.g. the
/// post-processing flags) and keep them.

#include <cstdint>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::output {

/// One row of the output table. std::nullopt = empty cell.
struct OutputRow {
  std::uint64_t id = 0;
  TimestampNs time_ns = 0;
  std::optional<double> distance_sv;
  std::optional<double> pos_x_sv_f;  ///< Frenet s [m]
  std::optional<double> pos_y_sv_f;  ///< Frenet d [m], positive right
  double pos_x_sv_m = 0;
  double pos_y_sv_m = 0;
  double heading_sv_m_deg = 0;
  double dim_x_sv = 0, dim_y_sv = 0, dim_z_sv = 0;
  double speed_sv = 0;
  std::optional<double> acc_sv;
  std::optional<double> closest_distance_longitudinal;
  std::optional<double> closest_distance_lateral;
  std::optional<std::int64_t> lanelet_id_sv;
  std::optional<std::int32_t> lane_id_sv;
  std::optional<std::int32_t> total_lanes;
  // CoopTraj extras
  double pos_z_sv_m = 0;
  double vel_x_sv_m = 0, vel_y_sv_m = 0;
  double yaw_rate_sv_deg = 0;
  ObjectClass object_class = ObjectClass::kUnknown;
  double score = 0;
  TrackStatus status = TrackStatus::kConfirmed;
  std::vector<std::string> observed_by;
  /// Further columns found by a reader after the known ones, by name, as text.
  std::map<std::string, std::string> extra;

  bool operator==(const OutputRow&) const = default;
};

/// The known column names, in order.
const std::vector<std::string>& column_names();

/// "ID,Time,...,observed_by" plus `extra_columns` (no newline).
std::string csv_header(const std::vector<std::string>& extra_columns = {});

/// One CSV line (no newline); `extra_columns` are taken from row.extra (empty if absent).
std::string csv_row(const OutputRow& row, const std::vector<std::string>& extra_columns = {});

/// The header and a row of the paper's own table: its 18 columns only (ID .. total_lanes).
std::string paper_csv_header();
std::string paper_csv_row(const OutputRow& row);

/// One JSON object (one line, no newline) with the same field names; unknown values are null.
std::string json_row(const OutputRow& row);

/// "tentative" / "confirmed" / "coasting".
const char* to_string(TrackStatus status) noexcept;
bool parse_track_status(std::string_view name, TrackStatus& out) noexcept;

/// What reading found.
struct ReadReport {
  std::size_t rows = 0;        ///< rows accepted
  std::size_t skipped = 0;     ///< rows skipped as malformed
  std::vector<std::string> problems;  ///< "name:line: reason", the first kMaxProblems
  std::vector<std::string> extra_columns;  ///< unknown columns after the known ones, in file order
  std::vector<std::string> defaulted_columns;  ///< known columns the table lacks, filled with their defaults
  static constexpr std::size_t kMaxProblems = 20;
};

/// Reads a whole CSV table (RFC 4180): any table with the paper's columns, in any
/// order, CoopTraj's own output included. Required: ID, Time [s since the epoch,
/// up to 9 decimals], pos_x_sv_m, pos_y_sv_m, heading_sv_m [deg], dim_x_sv,
/// dim_y_sv, dim_z_sv, speed_sv; a missing one is an error (kInvalidArgument
/// naming it). The paper's other columns (distance_sv, pos_x_sv_f, pos_y_sv_f,
/// acc_sv, closest_distance_*, lanelet_id_sv, lane_id_sv, total_lanes) may be
/// absent or empty: no value. CoopTraj's extras may be absent, with defaults:
/// pos_z_sv_m 0, vel_x_sv_m / vel_y_sv_m = speed_sv along heading_sv_m,
/// yaw_rate_sv 0, class unknown, score 1, status confirmed, observed_by empty;
/// `report.defaulted_columns` names them. Other columns are kept as text
/// (OutputRow::extra). Malformed rows (wrong cell count, non-numeric or
/// non-finite numbers) are skipped and reported.
Result<std::vector<OutputRow>> read_csv(std::istream& in, std::string_view source_name, ReadReport& report);

/// The same from JSON lines (one object per line, json_row's field names; null
/// = empty; an exact `time_ns` is used over `Time`). The first object's keys are
/// the columns.
Result<std::vector<OutputRow>> read_jsonl(std::istream& in, std::string_view source_name, ReadReport& report);

/// read_jsonl when the first non-blank character is '{', else read_csv.
Result<std::vector<OutputRow>> read_table(std::istream& in, std::string_view source_name, ReadReport& report);

}  // namespace cooptraj::output
