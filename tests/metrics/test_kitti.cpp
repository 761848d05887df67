#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "cooptraj/metrics/kitti.hpp"

using namespace cooptraj::metrics;

namespace {

// A Car label / result: 2D box 100 px high, 3D box 1.5 x 1.6 x 4 m at (x, 1.6, z).
KittiObject car(int frame, int id, double x, double z, std::string type = "Car") {
  KittiObject o;
  o.frame = frame;
  o.track_id = id;
  o.type = std::move(type);
  o.x1 = 100 + 10 * x;
  o.x2 = o.x1 + 80;
  o.y1 = 100;
  o.y2 = 200;
  o.h = 1.5;
  o.w = 1.6;
  o.l = 4.0;
  o.x = x;
  o.y = 1.6;
  o.z = z;
  o.rotation_y = 0.3;
  return o;
}

KittiObject scored(KittiObject o, double score) {
  o.score = score;
  o.has_score = true;
  return o;
}

KittiClearMot one_pass(const std::vector<KittiObject>& labels, const std::vector<KittiObject>& results,
                       const KittiEvalConfig& config = {}) {
  std::vector<KittiSequence> seqs{{"0000", labels, results, 0}};
  return evaluate_kitti_clear_mot(seqs, config);
}

// Labels: one car, id 1, frames 0..3, moving along z.
std::vector<KittiObject> four_frames() {
  std::vector<KittiObject> v;
  for (int f = 0; f < 4; ++f) v.push_back(car(f, 1, 2.0, 10.0 + f));
  return v;
}

}  // namespace

TEST(KittiFormat, ParsesLabelAndResultLinesAndCountsBadOnes) {
  std::istringstream in(
      "0 -1 DontCare -1 -1 -10.000000 219.31 188.49 245.50 218.56 -1000 -1000 -1000 -10 -1 -1 -1\n"
      "\n"
      "3 7 Car 0 1 -1.79 296.7 161.7 455.2 292.3 2.0 1.82 4.43 -4.55 1.85 13.41 -2.11 0.93\n"
      "3 7 Car 0 1 -1.79 296.7\n"
      "4 x Car 0 1 -1.79 296.7 161.7 455.2 292.3 2.0 1.82 4.43 -4.55 1.85 13.41 -2.11\n"
      "5 8 Car 0 1 -1.79 296.7 161.7 455.2 292.3 2.0 1.82 4.43 -4.55 nan 13.41 -2.11\n"
      "9999999 8 Car 0 1 -1.79 296.7 161.7 455.2 292.3 2.0 1.82 4.43 -4.55 1.85 13.41 -2.11\n");
  KittiReadReport report;
  const auto objects = parse_kitti_tracking(in, "seq.txt", report);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(report.rows, 2u);
  EXPECT_EQ(report.skipped, 4u);
  ASSERT_EQ(report.problems.size(), 4u);
  EXPECT_EQ(report.problems[0].rfind("seq.txt:4:", 0), 0u) << report.problems[0];
  EXPECT_EQ(objects[0].type, "DontCare");
  EXPECT_FALSE(objects[0].has_score);
  EXPECT_EQ(objects[1].frame, 3);
  EXPECT_EQ(objects[1].track_id, 7);
  EXPECT_EQ(objects[1].occluded, 1);
  EXPECT_DOUBLE_EQ(objects[1].z, 13.41);
  EXPECT_TRUE(objects[1].has_score);
  EXPECT_DOUBLE_EQ(objects[1].score, 0.93);
  // The writer's line reads back as the same object.
  std::istringstream again(kitti_tracking_line(objects[1]));
  KittiReadReport r2;
  const auto back = parse_kitti_tracking(again, "line", r2);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR(back[0].rotation_y, objects[1].rotation_y, 1e-6);
  EXPECT_NEAR(back[0].score, 0.93, 1e-6);
}

TEST(KittiIou, IsOneForIdenticalAndAThirdForHalfShiftedBoxes) {
  KittiObject a = car(0, 1, 0, 10);
  a.rotation_y = 0;  // length along camera x
  KittiObject b = a;
  EXPECT_NEAR(kitti_iou_3d(a, b), 1.0, 1e-9);
  b.x += 2.0;  // half the length along the heading: overlap 1/2 of each -> IoU 1/3
  EXPECT_NEAR(kitti_iou_3d(a, b), 1.0 / 3.0, 1e-9);
  b = a;
  b.y += 0.75;  // half the height lower
  EXPECT_NEAR(kitti_iou_3d(a, b), 1.0 / 3.0, 1e-9);
  b = a;
  b.z += 0.8;  // half the width along z (width axis when ry = 0)
  EXPECT_NEAR(kitti_iou_3d(a, b), 1.0 / 3.0, 1e-9);
  b = a;
  b.rotation_y = std::numbers::pi / 2;  // 4 x 1.6 crossed with 1.6 x 4: inter 1.6^2
  const double inter = 1.6 * 1.6;
  EXPECT_NEAR(kitti_iou_3d(a, b), inter / (2 * 6.4 - inter), 1e-9);
  b.x += 10;
  EXPECT_EQ(kitti_iou_3d(a, b), 0.0);
}

TEST(KittiClearMot, PerfectResultsGiveMotaOne) {
  const auto labels = four_frames();
  const KittiClearMot m = one_pass(labels, labels);
  EXPECT_EQ(m.tp, 4);
  EXPECT_EQ(m.fp, 0);
  EXPECT_EQ(m.fn, 0);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.fragmentations, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_NEAR(m.motp, 1.0, 1e-12);
  EXPECT_EQ(m.mt_count, 1);
}

TEST(KittiClearMot, IdChangeIsOneSwitchAndOneFragmentation) {
  const auto labels = four_frames();
  auto results = labels;
  results[2].track_id = 11;
  results[3].track_id = 11;
  const KittiClearMot m = one_pass(labels, results);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_EQ(m.fragmentations, 1);  // the devkit counts a switch as a fragmentation as well
  EXPECT_DOUBLE_EQ(m.mota, 1.0 - 1.0 / 4.0);
}

TEST(KittiClearMot, MissedMiddleFrameIsOneFalseNegativeAndOneFragmentation) {
  const auto labels = four_frames();
  auto results = labels;
  results.erase(results.begin() + 1);
  const KittiClearMot m = one_pass(labels, results);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_DOUBLE_EQ(m.mota, 0.75);
  EXPECT_EQ(m.mt_count, 0);  // 3 of 4 frames = 0.75, not > 0.8
  EXPECT_EQ(m.pt_count, 1);
}

TEST(KittiClearMot, FarResultIsFalsePositiveUnlessSmallOrInDontCare) {
  auto labels = four_frames();
  auto results = labels;
  results.push_back(car(0, 50, -10, 40));  // no label near: FP
  KittiObject small = car(1, 51, -10, 40);
  small.y2 = small.y1 + 25;  // height 25 px <= 25: ignored
  results.push_back(small);
  KittiObject in_dc = car(2, 52, -10, 40);
  results.push_back(in_dc);
  KittiObject dc = in_dc;
  dc.type = "DontCare";
  dc.track_id = -1;
  dc.x1 -= 10;  // the DontCare region holds the whole 2D box of result 52
  dc.x2 += 10;
  labels.push_back(dc);
  KittiObject van = car(3, 53, -10, 40, "Van");  // unmatched neighbour-class result: ignored
  results.push_back(van);
  const KittiClearMot m = one_pass(labels, results);
  EXPECT_EQ(m.fp, 1);
  EXPECT_EQ(m.n_itr, 3);
  EXPECT_EQ(m.fn, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0 - 1.0 / 4.0);
}

TEST(KittiClearMot, IgnoresVanTruncatedAndOccludedLabels) {
  std::vector<KittiObject> labels;
  labels.push_back(car(0, 1, 0, 10));
  labels.push_back(car(0, 2, 5, 10, "Van"));
  KittiObject truncated = car(0, 3, 10, 10);
  truncated.truncated = 1;
  labels.push_back(truncated);
  KittiObject occluded = car(0, 4, -5, 10);
  occluded.occluded = 3;
  labels.push_back(occluded);
  // Results: the car and the van (reported as Car): the van match is an ignored TP.
  std::vector<KittiObject> results{labels[0], labels[1]};
  results[1].type = "Car";
  const KittiClearMot m = one_pass(labels, results);
  EXPECT_EQ(m.n_gt, 1);
  EXPECT_EQ(m.n_igt, 3);
  EXPECT_EQ(m.itp, 1);
  EXPECT_EQ(m.ifn, 2);
  EXPECT_EQ(m.fn, 0);
  EXPECT_EQ(m.fp, 0);
  EXPECT_EQ(m.tp, 2);  // devkit: TP includes ignored matches
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_EQ(m.gt_trajectories, 4);
  EXPECT_EQ(m.ignored_trajectories, 3);
}

TEST(KittiClearMot, LowOverlapIsMissPlusFalsePositive) {
  const auto labels = four_frames();
  auto results = labels;
  results[0].x += 3.5;  // along camera x: IoU well below 0.25
  ASSERT_LT(kitti_iou_3d(labels[0], results[0]), 0.25);
  const KittiClearMot m = one_pass(labels, results);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fp, 1);
  EXPECT_DOUBLE_EQ(m.mota, 0.5);
}

TEST(KittiRecall, ThresholdsFollowAb3dmotRule) {
  std::vector<double> t, r;
  kitti_recall_thresholds(std::vector<double>(5, 0.9), 10, 3, t, r);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_DOUBLE_EQ(t[0], 0.9);
  EXPECT_DOUBLE_EQ(r[0], 0.5);
  kitti_recall_thresholds({0.1, 0.9, 0.5, 0.7}, 4, 5, t, r);  // recall steps 0.25, one score each
  EXPECT_EQ(t, (std::vector<double>{0.7, 0.5, 0.1}));
  EXPECT_EQ(r, (std::vector<double>{0.25, 0.5, 0.75}));
}

TEST(KittiSweep, SamotaOnHandMadeCase) {
  // One car over 10 frames; track 1 (score 0.9) covers frames 0..4, track 2
  // (score 0.1) is a false positive in every frame.
  std::vector<KittiObject> labels, results;
  for (int f = 0; f < 10; ++f) {
    labels.push_back(car(f, 1, 0, 10 + f));
    if (f < 5) results.push_back(scored(labels.back(), 0.9));
    results.push_back(scored(car(f, 2, -10, 40), 0.1));
  }
  KittiEvalConfig config;
  config.num_sample_points = 3;  // recall levels 0.5, 1.0
  std::vector<KittiSequence> seqs{{"0000", labels, results, 0}};
  const KittiEvalResult r = evaluate_kitti(seqs, config);
  // No cut: TP 5, FN 5, FP 10 -> MOTA 1 - 15/10.
  EXPECT_DOUBLE_EQ(r.all.mota, -0.5);
  // Matched scores 5 x 0.9 over 10 labels: one level, r = 0.5 at threshold 0.9.
  ASSERT_EQ(r.sweep.size(), 1u);
  EXPECT_DOUBLE_EQ(r.sweep[0].score_threshold, 0.9);
  EXPECT_EQ(r.sweep[0].fp, 0);
  EXPECT_EQ(r.sweep[0].fn, 5);
  EXPECT_DOUBLE_EQ(r.sweep[0].mota, 0.5);
  // sMOTA_0.5 = 1 - (5 - 0.5 * 10) / (0.5 * 10) = 1.
  EXPECT_DOUBLE_EQ(r.sweep[0].smota, 1.0);
  EXPECT_DOUBLE_EQ(r.samota, 0.5);  // (1) / (3 - 1)
  EXPECT_DOUBLE_EQ(r.amota, 0.25);
  EXPECT_NEAR(r.amotp, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.best.score_threshold, 0.9);
  EXPECT_DOUBLE_EQ(r.best.mota, 0.5);
}

TEST(KittiSweep, ReproducesAb3dmotScoreReaveragingUnlessIndependent) {
  // Mean of these six scores is 4.463333333333333; the mean of six copies of
  // that mean is one ulp lower, so AB3DMOT's second pass drops the track that
  // defines the threshold.
  const double scores[] = {0.13, 9.95, 0.07, 5.64, 3.97, 7.02};
  std::vector<KittiObject> labels, results;
  for (int f = 0; f < 6; ++f) {
    labels.push_back(car(f, 1, 0, 10 + f));
    results.push_back(scored(labels.back(), scores[f]));
  }
  KittiEvalConfig config;
  config.num_sample_points = 3;
  std::vector<KittiSequence> seqs{{"0000", labels, results, 0}};
  const KittiEvalResult compat = evaluate_kitti(seqs, config);
  ASSERT_EQ(compat.sweep.size(), 2u);
  EXPECT_EQ(compat.sweep[0].tp, 0);
  EXPECT_DOUBLE_EQ(compat.samota, 0.0);
  config.ab3dmot_side_effects = false;
  const KittiEvalResult independent = evaluate_kitti(seqs, config);
  ASSERT_EQ(independent.sweep.size(), 2u);
  EXPECT_EQ(independent.sweep[0].tp, 6);
  EXPECT_DOUBLE_EQ(independent.samota, 1.0);
}

namespace {

std::filesystem::path kitti_dir() { return std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "kitti_tracking"; }

std::vector<KittiSequence> load_real_labels() {
  std::vector<KittiSequence> seqs;
  for (const char* name : {"0000", "0002", "0003", "0004", "0005", "0007", "0009", "0011", "0017", "0020"}) {
    std::ifstream in(kitti_dir() / "label_02" / (std::string(name) + ".txt"));
    if (!in) return {};
    KittiReadReport report;
    KittiSequence s;
    s.name = name;
    s.labels = parse_kitti_tracking(in, name, report);
    EXPECT_EQ(report.skipped, 0u) << name;
    s.results = s.labels;
    seqs.push_back(std::move(s));
  }
  return seqs;
}

}  // namespace

TEST(KittiRealLabels, LabelsAsResultsArePerfect) {
  auto seqs = load_real_labels();
  if (seqs.empty()) GTEST_SKIP() << "KITTI tracking labels not found under " << kitti_dir();
  const KittiEvalResult r = evaluate_kitti(seqs, {});
  EXPECT_DOUBLE_EQ(r.best.mota, 1.0);
  EXPECT_NEAR(r.best.motp, 1.0, 1e-9);
  EXPECT_EQ(r.best.id_switches, 0);
  EXPECT_EQ(r.best.fragmentations, 0);
  EXPECT_EQ(r.best.fp, 0);
  EXPECT_EQ(r.best.fn, 0);
  EXPECT_GT(r.best.n_gt, 1000);
  EXPECT_DOUBLE_EQ(r.samota, 1.0);
}

TEST(KittiRealLabels, DroppingAFrameCostsItsCountedCars) {
  auto seqs = load_real_labels();
  if (seqs.empty()) GTEST_SKIP() << "KITTI tracking labels not found under " << kitti_dir();
  const KittiClearMot perfect = evaluate_kitti_clear_mot(seqs, {});
  // Frame 125 of 0000: count the cars the protocol does not ignore.
  std::int64_t counted = 0;
  std::vector<KittiObject> kept;
  for (const KittiObject& o : seqs[0].labels) {
    const bool drop = o.frame == 125 && o.type == "Car";
    if (drop && o.truncated <= 0 && o.occluded <= 2) ++counted;
    if (!drop) kept.push_back(o);
  }
  ASSERT_GT(counted, 0);
  seqs[0].results = kept;
  seqs[0].num_frames = 154;
  const KittiClearMot m = evaluate_kitti_clear_mot(seqs, {});
  EXPECT_EQ(m.fn, counted);
  EXPECT_EQ(m.fp, 0);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0 - static_cast<double>(counted) / static_cast<double>(perfect.n_gt));
}
