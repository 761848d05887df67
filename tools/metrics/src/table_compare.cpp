#include "cooptraj/metrics/table_compare.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "cooptraj/common/assignment.hpp"
#include "sample_stats.hpp"

namespace cooptraj::metrics {
namespace {

using Instants = std::map<TimestampNs, std::vector<const output::OutputRow*>>;

Instants by_instant(const std::vector<output::OutputRow>& rows, DurationNs resolution_ns) {
  Instants out;
  const DurationNs r = std::max<DurationNs>(1, resolution_ns);
  for (const auto& row : rows) {
    // Round to the nearest multiple of the resolution (negative stamps too).
    const TimestampNs key = static_cast<TimestampNs>(std::llround(static_cast<double>(row.time_ns) / static_cast<double>(r))) * r;
    out[key].push_back(&row);
  }
  return out;
}

/// Nearest-rank quantile; 0 for no values (the comparison reports no difference).
double quantile(std::vector<double> values, double q) {
  return values.empty() ? 0.0 : detail::quantile_nearest_rank(std::move(values), q);
}

std::uint64_t distinct_ids(const std::vector<output::OutputRow>& rows) {
  std::set<std::uint64_t> ids;
  for (const auto& r : rows) ids.insert(r.id);
  return ids.size();
}

}  // namespace

TableComparison compare_tables(const std::vector<output::OutputRow>& a, const std::vector<output::OutputRow>& b,
                               const TableCompareConfig& config) {
  TableComparison c;
  c.rows_a = a.size();
  c.rows_b = b.size();
  c.tracks_a = distinct_ids(a);
  c.tracks_b = distinct_ids(b);
  const Instants ia = by_instant(a, config.time_resolution_ns);
  const Instants ib = by_instant(b, config.time_resolution_ns);
  c.instants_a = ia.size();
  c.instants_b = ib.size();
  std::vector<double> position_diffs, speed_diffs;
  std::unordered_map<std::uint64_t, std::uint64_t> last_partner;  // A id -> B id
  std::vector<double> cost;
  for (const auto& [t, rows_a] : ia) {
    const auto it = ib.find(t);
    if (it == ib.end()) continue;
    ++c.instants_common;
    const auto& rows_b = it->second;
    cost.assign(rows_a.size() * rows_b.size(), kAssignmentForbidden);
    for (std::size_t i = 0; i < rows_a.size(); ++i) {
      for (std::size_t j = 0; j < rows_b.size(); ++j) {
        const double d = std::hypot(rows_a[i]->pos_x_sv_m - rows_b[j]->pos_x_sv_m,
                                    rows_a[i]->pos_y_sv_m - rows_b[j]->pos_y_sv_m);
        if (d <= config.max_distance_m) cost[i * rows_b.size() + j] = d;
      }
    }
    const std::vector<int> assigned = min_cost_assignment(cost, rows_a.size(), rows_b.size());
    for (std::size_t i = 0; i < rows_a.size(); ++i) {
      if (assigned[i] < 0) continue;
      const output::OutputRow& ra = *rows_a[i];
      const output::OutputRow& rb = *rows_b[static_cast<std::size_t>(assigned[i])];
      ++c.paired;
      position_diffs.push_back(cost[i * rows_b.size() + static_cast<std::size_t>(assigned[i])]);
      speed_diffs.push_back(std::abs(ra.speed_sv - rb.speed_sv));
      const auto [partner, inserted] = last_partner.try_emplace(ra.id, rb.id);
      if (!inserted && partner->second != rb.id) {
        ++c.id_changes;
        partner->second = rb.id;
      }
    }
  }
  c.position_diff_p50_m = quantile(position_diffs, 0.50);
  c.position_diff_p95_m = quantile(position_diffs, 0.95);
  c.position_diff_max_m = position_diffs.empty() ? 0.0 : *std::max_element(position_diffs.begin(), position_diffs.end());
  c.speed_diff_p95_mps = quantile(speed_diffs, 0.95);
  return c;
}

}  // namespace cooptraj::metrics
