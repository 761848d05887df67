// Unit tests of the pipeline's late fusion (fusion_server/lib/pipeline
// late_fusion.hpp): the paper's rule (IoU above a threshold between boxes of
// different agents -> keep the higher-confidence box; below -> keep both),
// the covariance-weighted merge, the spatial index against all pairs, and a
// seeded ground-truth comparison of the two merge strategies.

#include "cooptraj/pipeline/late_fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace {

using cooptraj::DetectedBox;
using cooptraj::ObjectClass;
using cooptraj::pipeline::CandidateSearch;
using cooptraj::pipeline::FusionConfig;
using cooptraj::pipeline::IouKind;
using cooptraj::pipeline::LateFusion;
using cooptraj::pipeline::MapBox;
using cooptraj::pipeline::MergeStrategy;
using cooptraj::tracking::DetectionBatch;

const std::vector<std::string> kAgents{"cav1", "cav2", "rsu1", "rsu2"};

MapBox box(std::uint32_t agent, double x, double y, float score, double length = 4.5, double width = 1.9,
           double yaw = 0.0) {
  MapBox m;
  m.agent_index = agent;
  m.box.center_x = x;
  m.box.center_y = y;
  m.box.center_z = 0.8;
  m.box.length = length;
  m.box.width = width;
  m.box.height = 1.6;
  m.box.yaw = yaw;
  m.box.score = score;
  m.box.class_label = ObjectClass::kCar;
  return m;
}

DetectionBatch fuse(const std::vector<MapBox>& boxes, FusionConfig c = {},
                    CandidateSearch search = CandidateSearch::kGrid) {
  LateFusion f(c);
  return f.fuse(boxes, kAgents, 123, search);
}

TEST(LateFusion, IdenticalBoxesFromTwoAgentsBecomeTheHigherConfidenceOne) {
  MapBox a = box(0, 10, 5, 0.6F);
  MapBox b = box(1, 10, 5, 0.9F);
  b.box.width = 2.0;  // tell them apart
  const DetectionBatch out = fuse({a, b});
  EXPECT_EQ(out.stamp_ns, 123);
  ASSERT_EQ(out.detections.size(), 1U);
  EXPECT_FLOAT_EQ(out.detections[0].score, 0.9F);
  EXPECT_EQ(out.detections[0].width, 2.0);
  EXPECT_EQ(out.detections[0].observed_by, (std::vector<std::string>{"cav2", "cav1"}));
}

TEST(LateFusion, BoxesBelowTheThresholdAreBothKept) {
  // 4.5 m cars 3.8 m apart along their length: IoU = 0.7 / 8.3 < 0.2.
  const DetectionBatch out = fuse({box(0, 0, 0, 0.9F), box(1, 3.8, 0, 0.8F)});
  ASSERT_EQ(out.detections.size(), 2U);
  EXPECT_EQ(out.detections[0].observed_by, (std::vector<std::string>{"cav1"}));
  EXPECT_EQ(out.detections[1].observed_by, (std::vector<std::string>{"cav2"}));
  // With a threshold below their IoU they are one object.
  FusionConfig c;
  c.iou_threshold = 0.05;
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), box(1, 3.8, 0, 0.8F)}, c).detections.size(), 1U);
}

TEST(LateFusion, OneAgentsOverlappingBoxesAreNeverFusedWithEachOther) {
  const DetectionBatch out = fuse({box(0, 0, 0, 0.9F), box(0, 0.2, 0, 0.8F), box(0, 0.1, 0.1, 0.7F)});
  EXPECT_EQ(out.detections.size(), 3U);
}

TEST(LateFusion, ThreeAgentsSeeingOneCarGiveOneDetection) {
  const DetectionBatch out = fuse({box(2, 0.2, 0, 0.5F), box(0, 0, 0, 0.7F), box(1, 0, 0.1, 0.95F)});
  ASSERT_EQ(out.detections.size(), 1U);
  EXPECT_FLOAT_EQ(out.detections[0].score, 0.95F);
  EXPECT_EQ(out.detections[0].observed_by, (std::vector<std::string>{"cav2", "cav1", "rsu1"}));
}

TEST(LateFusion, ClustersDoNotChainThroughAnIntermediateBox) {
  // a overlaps b, b overlaps c, a and c do not; a has the highest score.
  const MapBox a = box(0, 0, 0, 0.9F);
  const MapBox b = box(1, 1.5, 0, 0.8F);
  const MapBox c = box(2, 3.0, 0, 0.7F);
  const DetectionBatch out = fuse({a, b, c});
  ASSERT_EQ(out.detections.size(), 2U);
  EXPECT_EQ(out.detections[0].observed_by, (std::vector<std::string>{"cav1", "cav2"}));
  EXPECT_EQ(out.detections[1].observed_by, (std::vector<std::string>{"rsu1"}));
}

TEST(LateFusion, KeeperTakesOnlyTheBestOverlappingBoxOfEachOtherAgent) {
  // cav2 has two boxes on cav1's car (a split detection); the closer one merges.
  const DetectionBatch out = fuse({box(0, 0, 0, 0.9F), box(1, 1.2, 0, 0.8F), box(1, 0.3, 0, 0.6F)});
  ASSERT_EQ(out.detections.size(), 2U);
  EXPECT_EQ(out.detections[0].observed_by, (std::vector<std::string>{"cav1", "cav2"}));
  EXPECT_FLOAT_EQ(out.detections[1].score, 0.8F);  // the worse-overlapping one stays on its own
}

TEST(LateFusion, CovarianceWeightedMergeIsTheInformationWeightedMean) {
  // Two 10 m x 10 m boxes offset by (2, 2): IoU = 64 / 136.
  MapBox a = box(0, 0, 0, 0.9F, 10, 10);
  MapBox b = box(1, 2, 2, 0.6F, 10, 10);
  a.box.visible_length = 2.5F;  // a partial view, grown
  a.box.visible_width = 10.0F;
  a.box.position_covariance = {1, 0, 0, 0, 4, 0, 0, 0, 1};
  b.box.position_covariance = {4, 0, 0, 0, 1, 0, 0, 0, 1};
  b.box.center_z = 1.8;
  FusionConfig c;
  c.merge = MergeStrategy::kCovarianceWeighted;
  const DetectionBatch out = fuse({a, b}, c);
  ASSERT_EQ(out.detections.size(), 1U);
  const auto& d = out.detections[0];
  // x = (0/1 + 2/4) / (1 + 1/4) = 0.4; y = (0/4 + 2/1) / (1/4 + 1) = 1.6; z = (0.8 + 1.8) / 2.
  EXPECT_NEAR(d.x, 0.4, 1e-12);
  EXPECT_NEAR(d.y, 1.6, 1e-12);
  EXPECT_NEAR(d.z, 1.3, 1e-12);
  EXPECT_NEAR(d.position_covariance[0], 0.8, 1e-12);
  EXPECT_NEAR(d.position_covariance[4], 0.8, 1e-12);
  EXPECT_NEAR(d.position_covariance[8], 0.5, 1e-12);
  EXPECT_NEAR(d.position_covariance[1], 0.0, 1e-12);
  EXPECT_FLOAT_EQ(d.score, 0.9F);  // keeper's score, size and heading
  EXPECT_EQ(d.length, 10.0);
  EXPECT_EQ(d.visible_length, 0.0) << "a blend of boxes has no one sensor's faces: taken as measured";
  // Keep-higher-confidence keeps a as it is, with the extents its sensor saw.
  const DetectionBatch keep = fuse({a, b});
  EXPECT_EQ(keep.detections[0].x, 0.0);
  EXPECT_EQ(keep.detections[0].position_covariance, a.box.position_covariance);
  EXPECT_EQ(keep.detections[0].visible_length, 2.5);
  EXPECT_EQ(keep.detections[0].visible_width, 10.0);
}

TEST(LateFusion, WeightedMergeUsesTheDefaultSigmaForUnknownCovariance) {
  MapBox a = box(0, 0, 0, 0.9F, 10, 10);
  MapBox b = box(1, 1, 0, 0.6F, 10, 10);  // covariance all zero = unknown
  a.box.position_covariance = {-1, 0, 0, 0, 1, 0, 0, 0, 1};  // not positive definite
  FusionConfig c;
  c.merge = MergeStrategy::kCovarianceWeighted;
  c.default_position_sigma_m = 0.5;
  const DetectionBatch out = fuse({a, b}, c);
  ASSERT_EQ(out.detections.size(), 1U);
  EXPECT_NEAR(out.detections[0].x, 0.5, 1e-12);
  EXPECT_NEAR(out.detections[0].position_covariance[0], 0.125, 1e-12);
}

TEST(LateFusion, RequireSameClassKeepsACarAndATruckApart) {
  MapBox truck = box(1, 0, 0, 0.8F);
  truck.box.class_label = ObjectClass::kTruck;
  FusionConfig c;
  c.require_same_class = true;
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), truck}, c).detections.size(), 2U);
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), truck}).detections.size(), 1U);
  truck.box.class_label = ObjectClass::kUnknown;  // unknown agrees with any class
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), truck}, c).detections.size(), 1U);
}

TEST(LateFusion, ThreeDimensionalIouSeparatesBoxesStackedInHeight) {
  MapBox high = box(1, 0, 0, 0.8F);
  high.box.center_z = 5.0;  // same footprint, 4.2 m higher: e.g. a bridge deck
  FusionConfig c;
  c.iou = IouKind::k3d;
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), high}, c).detections.size(), 2U);
  EXPECT_EQ(fuse({box(0, 0, 0, 0.9F), high}).detections.size(), 1U);  // BEV sees one
}

TEST(LateFusion, InvalidBoxesAreSkippedAndCounted) {
  MapBox nan_box = box(0, std::numeric_limits<double>::quiet_NaN(), 0, 0.9F);
  MapBox bad_agent = box(17, 0, 0, 0.9F);
  MapBox zero = box(1, 0, 0, 0.9F, 0.0, 1.9);
  LateFusion f{FusionConfig{}};
  const DetectionBatch out = f.fuse(std::vector<MapBox>{nan_box, bad_agent, zero, box(0, 0, 0, 0.5F)}, kAgents, 0);
  EXPECT_EQ(out.detections.size(), 1U);
  EXPECT_EQ(f.last_stats().boxes_invalid, 3U);
  EXPECT_EQ(f.last_stats().boxes_in, 4U);
}

TEST(LateFusion, EmptyInputGivesAnEmptyBatch) {
  EXPECT_TRUE(fuse({}).detections.empty());
}

TEST(LateFusion, InvalidConfigThrows) {
  FusionConfig c;
  c.iou_threshold = 1.0;
  EXPECT_THROW(LateFusion{c}, cooptraj::ConfigError);
  c = FusionConfig{};
  c.grid_cell_m = 0.0;
  EXPECT_THROW(LateFusion{c}, cooptraj::ConfigError);
}

/// Random scene: `agents` agents each see a noisy copy of a share of `objects`
/// cars / trucks in a `extent_m` square, plus clutter.
std::vector<MapBox> random_scene(std::mt19937_64& rng, int objects, int agents, double extent_m) {
  std::uniform_real_distribution<double> pos(-extent_m / 2, extent_m / 2);
  std::uniform_real_distribution<double> yaw(-3.14159, 3.14159);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.4);
  std::vector<MapBox> out;
  for (int o = 0; o < objects; ++o) {
    const double x = pos(rng);
    const double y = pos(rng);
    const double h = yaw(rng);
    const bool truck = unit(rng) < 0.1;
    const double length = truck ? 8.0 + 10.0 * unit(rng) : 3.5 + 1.5 * unit(rng);
    const double width = truck ? 2.5 : 1.7 + 0.4 * unit(rng);
    for (int a = 0; a < agents; ++a) {
      if (unit(rng) < 0.4) continue;
      MapBox m = box(static_cast<std::uint32_t>(a), x + noise(rng), y + noise(rng),
                     static_cast<float>(std::round(unit(rng) * 20.0) / 20.0),  // ties on purpose
                     length + 0.3 * noise(rng), width, h + 0.1 * noise(rng));
      out.push_back(m);
      if (unit(rng) < 0.1) out.push_back(box(static_cast<std::uint32_t>(a), x + 0.5, y, 0.3F, length, width, h));
    }
  }
  return out;
}

void expect_same(const DetectionBatch& a, const DetectionBatch& b) {
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    const auto& p = a.detections[i];
    const auto& q = b.detections[i];
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.z, q.z);
    EXPECT_EQ(p.yaw, q.yaw);
    EXPECT_EQ(p.length, q.length);
    EXPECT_EQ(p.score, q.score);
    EXPECT_EQ(p.position_covariance, q.position_covariance);
    EXPECT_EQ(p.observed_by, q.observed_by);
  }
}

TEST(LateFusion, SpatialIndexGivesExactlyTheAllPairsResultOnRandomScenes) {
  std::mt19937_64 rng(20261212);
  for (int scene = 0; scene < 24; ++scene) {
    const int objects = 20 + 40 * (scene % 6);
    const double extent = scene % 3 == 0 ? 40.0 : 300.0;  // dense and sparse
    const std::vector<MapBox> boxes = random_scene(rng, objects, 2 + scene % 3, extent);
    FusionConfig c;
    c.merge = scene % 2 == 0 ? MergeStrategy::kKeepHigherConfidence : MergeStrategy::kCovarianceWeighted;
    c.grid_cell_m = scene % 4 == 0 ? 0.5 : 4.0;  // 0.5 m: trucks span > 256 cells (oversized path)
    LateFusion grid(c);
    LateFusion all(c);
    const DetectionBatch g = grid.fuse(boxes, kAgents, 7, CandidateSearch::kGrid);
    const DetectionBatch r = all.fuse(boxes, kAgents, 7, CandidateSearch::kAllPairs);
    SCOPED_TRACE("scene " + std::to_string(scene));
    expect_same(g, r);
    EXPECT_EQ(grid.last_stats().candidate_pairs, all.last_stats().candidate_pairs);
    EXPECT_EQ(grid.last_stats().boxes_merged, all.last_stats().boxes_merged);
    EXPECT_GT(grid.last_stats().boxes_merged, 0U);
    if (extent > 100.0 && c.grid_cell_m > 1.0) {
      EXPECT_LT(grid.last_stats().iou_evaluations * 5, all.last_stats().iou_evaluations);
    }
  }
}

TEST(LateFusion, FarAwayCoordinatesStillMatch) {
  // Raw UTM-sized coordinates wrap the 16-bit cell keys; pairs are still found.
  const DetectionBatch out = fuse({box(0, 369'000.0, 3'770'000.0, 0.9F), box(1, 369'000.2, 3'770'000.1, 0.8F),
                                   box(0, 369'000.0 + 4.0 * 65536.0, 3'770'000.0, 0.7F)});
  EXPECT_EQ(out.detections.size(), 2U);
}

/// Ground-truth comparison of the merge strategies: three agents observe the
/// same cars; each agent's position noise grows with range (sigma = 0.10 m +
/// 1.5 % of range per axis, reported in its covariance) and its confidence
/// falls with range, noisily. Returns {keep-higher error, weighted error,
/// fused-object count} over objects seen by at least two agents.
struct MergeComparison {
  double keep_error_m = 0;
  double weighted_error_m = 0;
  double single_error_m = 0;  ///< objects seen by one agent (both strategies equal)
  std::size_t multi_objects = 0;
};

MergeComparison compare_merges(std::uint64_t seed, int frames) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double agent_x[3] = {-30.0, 30.0, 0.0};
  const double agent_y[3] = {0.0, 0.0, 40.0};
  MergeComparison out;
  double keep_sum = 0;
  double weighted_sum = 0;
  double single_sum = 0;
  std::size_t singles = 0;
  for (int f = 0; f < frames; ++f) {
    struct Truth {
      double x, y;
    };
    std::vector<Truth> truth;
    for (int o = 0; o < 40; ++o) truth.push_back({-60 + 120 * unit(rng), -40 + 100 * unit(rng)});
    std::vector<MapBox> boxes;
    std::vector<std::size_t> truth_of;
    for (std::size_t t = 0; t < truth.size(); ++t) {
      for (std::uint32_t a = 0; a < 3; ++a) {
        const double range = std::hypot(truth[t].x - agent_x[a], truth[t].y - agent_y[a]);
        if (range > 70.0) continue;  // out of sensor range
        const double sigma = 0.10 + 0.015 * range;
        MapBox m = box(a, truth[t].x + sigma * gauss(rng), truth[t].y + sigma * gauss(rng),
                       static_cast<float>(std::clamp(0.95 - 0.006 * range + 0.08 * gauss(rng), 0.05, 1.0)));
        m.box.center_z = 0.8;
        m.box.position_covariance = {sigma * sigma, 0, 0, 0, sigma * sigma, 0, 0, 0, 0.04};
        boxes.push_back(m);
        truth_of.push_back(t);
      }
    }
    FusionConfig keep_cfg;
    keep_cfg.iou_threshold = 0.1;
    FusionConfig weighted_cfg = keep_cfg;
    weighted_cfg.merge = MergeStrategy::kCovarianceWeighted;
    const DetectionBatch keep = fuse(boxes, keep_cfg);
    const DetectionBatch weighted = fuse(boxes, weighted_cfg);
    // Same clusters (the strategy changes only the merged centre): match each
    // fused detection to its nearest truth.
    EXPECT_EQ(keep.detections.size(), weighted.detections.size());
    for (std::size_t i = 0; i < std::min(keep.detections.size(), weighted.detections.size()); ++i) {
      const auto nearest = [&](double x, double y) {
        double best = 1e9;
        for (const Truth& t : truth) best = std::min(best, std::hypot(x - t.x, y - t.y));
        return best;
      };
      const double ek = nearest(keep.detections[i].x, keep.detections[i].y);
      const double ew = nearest(weighted.detections[i].x, weighted.detections[i].y);
      if (keep.detections[i].observed_by.size() >= 2) {
        keep_sum += ek;
        weighted_sum += ew;
        ++out.multi_objects;
      } else {
        single_sum += ek;
        ++singles;
      }
    }
  }
  out.keep_error_m = keep_sum / static_cast<double>(std::max<std::size_t>(out.multi_objects, 1));
  out.weighted_error_m = weighted_sum / static_cast<double>(std::max<std::size_t>(out.multi_objects, 1));
  out.single_error_m = single_sum / static_cast<double>(std::max<std::size_t>(singles, 1));
  return out;
}

TEST(LateFusion, CovarianceWeightedMergeIsMoreAccurateThanKeepHigherOnSyntheticGroundTruth) {
  const MergeComparison m = compare_merges(42, 200);
  std::printf("merge comparison (seed 42, 200 frames, %zu multi-agent objects): mean position error "
              "keep_higher_confidence %.3f m, covariance_weighted %.3f m (single-agent objects %.3f m)\n",
              m.multi_objects, m.keep_error_m, m.weighted_error_m, m.single_error_m);
  RecordProperty("keep_higher_confidence_error_m", std::to_string(m.keep_error_m));
  RecordProperty("covariance_weighted_error_m", std::to_string(m.weighted_error_m));
  ASSERT_GT(m.multi_objects, 1000U);
  EXPECT_LT(m.weighted_error_m, m.keep_error_m);
  // Not a fluke of one seed.
  const MergeComparison other = compare_merges(7, 100);
  EXPECT_LT(other.weighted_error_m, other.keep_error_m);
}

}  // namespace
