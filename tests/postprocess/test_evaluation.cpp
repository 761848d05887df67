// End to end: synthetic ground truth -> tracker-like corruption -> postprocess -> metrics,
// asserting the issue's goals. Also checks the generator and the injector themselves.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "cooptraj/postprocess/evaluation.hpp"

namespace cooptraj::postprocess {
namespace {

TEST(GroundTruth, HasFreewayTrafficLaneChangesAndTheCavPair) {
  const auto gt = generate_ground_truth(GroundTruthConfig{});
  ASSERT_FALSE(gt.rows.empty());
  std::map<std::uint64_t, std::vector<const output::OutputRow*>> by_id;
  for (const auto& r : gt.rows) by_id[r.id].push_back(&r);
  EXPECT_GE(by_id.size(), 12U);
  std::size_t lane_changes = 0;
  for (auto& [id, rows] : by_id) {
    for (std::size_t k = 1; k < rows.size(); ++k) {
      if (rows[k]->lane_id_sv != rows[k - 1]->lane_id_sv) ++lane_changes;
      EXPECT_EQ(rows[k]->time_ns - rows[k - 1]->time_ns, 100 * kNsPerMs) << id;
    }
  }
  EXPECT_GE(lane_changes, 3U);
  // CAV2 follows CAV1 at ~40 m in the same lane.
  std::map<TimestampNs, const output::OutputRow*> lead;
  for (const auto* r : by_id[gt.lead_id]) lead[r->time_ns] = r;
  double sum = 0, min_gap = 1e9, max_gap = 0, min_v = 1e9, max_v = 0;
  std::size_t n = 0;
  for (const auto* r : by_id[gt.reference_id]) {
    const auto* l = lead.at(r->time_ns);
    const double gap = std::hypot(l->pos_x_sv_m - r->pos_x_sv_m, l->pos_y_sv_m - r->pos_y_sv_m);
    sum += gap;
    min_gap = std::min(min_gap, gap);
    max_gap = std::max(max_gap, gap);
    min_v = std::min(min_v, l->speed_sv);
    max_v = std::max(max_v, l->speed_sv);
    EXPECT_EQ(l->lane_id_sv, r->lane_id_sv);
    ++n;
  }
  EXPECT_NEAR(sum / static_cast<double>(n), 40.0, 3.0);
  EXPECT_GT(min_gap, 30.0);
  EXPECT_LT(max_gap, 50.0);
  EXPECT_GT(max_v - min_v, 3.0) << "the lead's speed should vary";
  EXPECT_GT(min_v, 20.0);
  // Deterministic for a seed.
  EXPECT_EQ(generate_ground_truth(GroundTruthConfig{}).rows, gt.rows);
}

TEST(Corruption, LabelsWhatItDid) {
  const auto gt = generate_ground_truth(GroundTruthConfig{});
  const CorruptionConfig cfg;
  const auto c = corrupt(gt.rows, cfg, gt.reference_id);
  EXPECT_GE(c.truth.cuts.size(), 10U);
  EXPECT_GT(c.truth.gap_rows, 0U);
  const double rate = static_cast<double>(c.truth.outliers.size()) / static_cast<double>(c.rows.size());
  EXPECT_NEAR(rate, cfg.outlier_rate, 0.01);
  for (const auto& r : c.rows) EXPECT_NE(c.truth.piece_to_truth_id.at(r.id), gt.reference_id);
  std::size_t truth_rows = 0;
  for (const auto& r : gt.rows) truth_rows += r.id != gt.reference_id ? 1 : 0;
  EXPECT_EQ(c.rows.size() + c.truth.gap_rows, truth_rows);
}

struct Run {
  EvaluationMetrics m;
  PostprocessReport report;
};

Run run_scenario(std::uint64_t seed, bool with_road) {
  GroundTruthConfig g;
  g.seed = seed;
  const auto gt = generate_ground_truth(g);
  CorruptionConfig c;
  c.seed = seed + 1000;
  const auto corrupted = corrupt(gt.rows, c, gt.reference_id);
  const auto result = postprocess(corrupted.rows, {}, PostprocessConfig{}, with_road ? gt.road.get() : nullptr);
  return {evaluate(gt.rows, corrupted, result.rows, gt.lead_id, gt.reference_id), result.report};
}

void expect_goals(const EvaluationMetrics& m) {
  EXPECT_GE(m.position_rmse_reduction, 0.5) << m.position_rmse_before_m << " -> " << m.position_rmse_after_m;
  EXPECT_GE(m.outlier_recall, 0.95) << m.outliers_detected << "/" << m.outliers_injected;
  EXPECT_LE(m.false_alarm_rate, 0.01) << m.false_alarms << "/" << m.clean_rows;
  EXPECT_GE(m.relink_rate, 0.9) << m.cuts_relinked << "/" << m.cuts;
  EXPECT_EQ(m.false_links, 0U);
  ASSERT_TRUE(m.lead_max_distance_error_after_m);
  EXPECT_LT(*m.lead_max_distance_error_after_m, 1.0);
  EXPECT_GT(m.gap_rows_filled, 0U);
}

class EndToEnd : public ::testing::TestWithParam<std::tuple<std::uint64_t, bool>> {};

TEST_P(EndToEnd, MeetsTheIssueGoals) {
  const auto [seed, with_road] = GetParam();
  const auto run = run_scenario(seed, with_road);
  expect_goals(run.m);
  EXPECT_TRUE(run.report.noise_estimated);
  EXPECT_NEAR(run.report.map_noise.position_sigma_m, 0.3, 0.06);
  std::cout << metrics_to_json(run.m) << '\n';
}

INSTANTIATE_TEST_SUITE_P(Seeds, EndToEnd,
                         ::testing::Combine(::testing::Values(1U, 2U, 3U), ::testing::Bool()));

TEST(EndToEnd, WithoutCorruptionNothingIsFlaggedOrLinked) {
  const auto gt = generate_ground_truth(GroundTruthConfig{});
  CorruptionConfig none;
  none.position_sigma_m = none.heading_sigma_deg = none.speed_sigma_mps = none.box_sigma_m = 0;
  none.outlier_rate = 0;
  none.cuts_per_minute = 0;
  const auto c = corrupt(gt.rows, none, gt.reference_id);
  const auto result = postprocess(c.rows, {}, PostprocessConfig{}, nullptr);
  const auto m = evaluate(gt.rows, c, result.rows, gt.lead_id, gt.reference_id);
  EXPECT_LE(m.false_alarm_rate, 0.002);
  EXPECT_EQ(m.false_links, 0U);
  EXPECT_LT(m.position_rmse_after_m, 0.05);
}

}  // namespace
}  // namespace cooptraj::postprocess
