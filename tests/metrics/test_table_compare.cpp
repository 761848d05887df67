#include "cooptraj/metrics/table_compare.hpp"

#include <gtest/gtest.h>

namespace cooptraj::metrics {
namespace {

output::OutputRow row(std::uint64_t id, TimestampNs t_ns, double x, double y, double speed = 20.0) {
  output::OutputRow r;
  r.id = id;
  r.time_ns = t_ns;
  r.pos_x_sv_m = x;
  r.pos_y_sv_m = y;
  r.speed_sv = speed;
  return r;
}

/// Two vehicles side by side for `n` ticks.
std::vector<output::OutputRow> drive(std::uint64_t id_base, int n, double dx = 0.0) {
  std::vector<output::OutputRow> rows;
  for (int i = 0; i < n; ++i) {
    const TimestampNs t = i * 100 * kNsPerMs;
    rows.push_back(row(id_base + 1, t, 2.0 * i + dx, 0.0));
    rows.push_back(row(id_base + 2, t, 2.0 * i + dx, 3.7));
  }
  return rows;
}

TEST(TableCompare, IdenticalTablesPairEveryRow) {
  const auto a = drive(0, 50);
  const TableComparison c = compare_tables(a, a);
  EXPECT_EQ(c.paired, a.size());
  EXPECT_DOUBLE_EQ(c.fraction_a_paired(), 1.0);
  EXPECT_DOUBLE_EQ(c.position_diff_max_m, 0.0);
  EXPECT_EQ(c.id_changes, 0u);
  EXPECT_EQ(c.tracks_a, 2u);
  EXPECT_EQ(c.instants_common, 50u);
}

TEST(TableCompare, OtherIdsAndSmallOffsetsStillPair) {
  const TableComparison c = compare_tables(drive(0, 20), drive(100, 20, 0.3));
  EXPECT_EQ(c.paired, 40u);
  EXPECT_NEAR(c.position_diff_p95_m, 0.3, 1e-9);
  EXPECT_EQ(c.id_changes, 0u);
}

TEST(TableCompare, RowsBeyondTheGateOrAtOtherInstantsStayUnpaired) {
  auto b = drive(0, 20, 1.5);  // 1.5 m off: outside the 1 m gate
  TableComparison c = compare_tables(drive(0, 20), b);
  EXPECT_EQ(c.paired, 0u);
  b = drive(0, 20);
  for (auto& r : b) r.time_ns += 50 * kNsPerMs;  // half a tick later: no common instant
  c = compare_tables(drive(0, 20), b);
  EXPECT_EQ(c.instants_common, 0u);
  EXPECT_DOUBLE_EQ(c.fraction_b_paired(), 0.0);
}

TEST(TableCompare, AnIdSwitchInOneTableIsCounted) {
  auto b = drive(0, 20);
  for (auto& r : b) {
    if (r.time_ns >= 1 * kNsPerSecond && r.id == 1) r.id = 7;  // the same car under a new id from t = 1 s
  }
  const TableComparison c = compare_tables(drive(0, 20), b);
  EXPECT_EQ(c.paired, 40u);
  EXPECT_EQ(c.id_changes, 1u);
  EXPECT_EQ(c.tracks_b, 3u);
}

TEST(TableCompare, EmptyTables) {
  const TableComparison c = compare_tables({}, {});
  EXPECT_EQ(c.paired, 0u);
  EXPECT_DOUBLE_EQ(c.fraction_a_paired(), 1.0);
}

}  // namespace
}  // namespace cooptraj::metrics
