#pragma once
/// @file table_compare.hpp
/// How far two output tables of the same drive agree (e.g. a live run over DDS
/// and the batch processing of its recordings): per output instant, the rows
/// of A and B are paired by the minimum-cost assignment on centre distance
/// within a gate; the comparison counts paired rows, the position / speed
/// differences of the pairs and whether the pairing of track ids stays
/// consistent over time. Pure.

#include <cstdint>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/output/output_table.hpp"

namespace cooptraj::metrics {

struct TableCompareConfig {
  double max_distance_m = 1.0;            ///< gate for pairing a row of A with one of B [m]
  DurationNs time_resolution_ns = kNsPerMs;  ///< rows whose stamps agree to this are one instant [ns]
};

struct TableComparison {
  std::uint64_t rows_a = 0;
  std::uint64_t rows_b = 0;
  std::uint64_t paired = 0;             ///< rows of A paired with a row of B
  std::uint64_t instants_a = 0;         ///< distinct output instants of A
  std::uint64_t instants_b = 0;
  std::uint64_t instants_common = 0;
  std::uint64_t tracks_a = 0;           ///< distinct track ids
  std::uint64_t tracks_b = 0;
  /// Pairs whose B id differs from the B id the same A id was last paired with.
  std::uint64_t id_changes = 0;
  double position_diff_p50_m = 0;       ///< of the pairs [m]
  double position_diff_p95_m = 0;
  double position_diff_max_m = 0;
  double speed_diff_p95_mps = 0;        ///< [m/s]
  [[nodiscard]] double fraction_a_paired() const noexcept {
    return rows_a == 0 ? 1.0 : static_cast<double>(paired) / static_cast<double>(rows_a);
  }
  [[nodiscard]] double fraction_b_paired() const noexcept {
    return rows_b == 0 ? 1.0 : static_cast<double>(paired) / static_cast<double>(rows_b);
  }
};

/// Compares table `a` with table `b` (rows in any order).
[[nodiscard]] TableComparison compare_tables(const std::vector<output::OutputRow>& a,
                                             const std::vector<output::OutputRow>& b,
                                             const TableCompareConfig& config = {});

}  // namespace cooptraj::metrics
