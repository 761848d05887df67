#include <gtest/gtest.h>

#include <cmath>

#include "cooptraj/metrics/track_eval.hpp"

using namespace cooptraj;
using namespace cooptraj::metrics;

namespace {

FrameObject obj(std::uint64_t id, double x, double y = 0) {
  FrameObject o;
  o.id = id;
  o.x_m = x;
  o.y_m = y;
  o.length_m = 4.0;
  o.width_m = 1.8;
  return o;
}

}  // namespace

TEST(MotAccumulator, PerfectTracksScoreOne) {
  MotAccumulator acc({});
  for (int f = 0; f < 5; ++f) {
    const std::vector<FrameObject> g{obj(1, f), obj(2, 20 + f)};
    acc.add_frame(g, g);
  }
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.tp, 10);
  EXPECT_EQ(r.fp + r.fn + r.id_switches + r.fragmentations, 0);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
  EXPECT_DOUBLE_EQ(r.motp, 0.0);
  EXPECT_DOUBLE_EQ(r.hota.hota, 1.0);
  EXPECT_DOUBLE_EQ(r.hota.deta, 1.0);
  EXPECT_DOUBLE_EQ(r.hota.assa, 1.0);
  EXPECT_DOUBLE_EQ(r.idf1, 1.0);
  EXPECT_EQ(r.mostly_tracked, 2);
  EXPECT_DOUBLE_EQ(r.errors.position_rmse_m, 0.0);
}

TEST(MotAccumulator, IdChangeIsOneSwitchNoFragmentation) {
  MotAccumulator acc({});
  for (int f = 0; f < 4; ++f) {
    acc.add_frame(std::vector{obj(1, f)}, std::vector{obj(f < 2 ? 10 : 11, f)});
  }
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.fragmentations, 0);
  EXPECT_DOUBLE_EQ(r.mota, 0.75);
  // HOTA: DetA 1; AssA = (2 * 2/4 + 2 * 2/4) / 4 = 0.5.
  EXPECT_DOUBLE_EQ(r.hota.deta, 1.0);
  EXPECT_NEAR(r.hota.assa, 0.5, 1e-12);
  EXPECT_NEAR(r.hota.hota, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(r.tracker_trajectories, 2);
  // IDF1: truth 1 pairs with one of the two ids for 2 frames: 2 * 2 / (4 + 4).
  EXPECT_EQ(r.idtp, 2);
  EXPECT_NEAR(r.idf1, 0.5, 1e-12);
}

TEST(MotAccumulator, KeepsPreviousMatchWhileItStaysInsideTheGate) {
  MotAccumulator acc({});
  acc.add_frame(std::vector{obj(1, 0)}, std::vector{obj(10, 1.5)});
  // A closer hypothesis appears; CLEAR MOT keeps the valid old pair.
  acc.add_frame(std::vector{obj(1, 0)}, std::vector{obj(10, 1.5), obj(11, 0.1)});
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_EQ(r.tp, 2);
  EXPECT_EQ(r.fp, 1);
  EXPECT_NEAR(r.motp, 1.5, 1e-12);
}

TEST(MotAccumulator, MissedMiddleFrameIsOneFragmentation) {
  MotAccumulator acc({});
  for (int f = 0; f < 5; ++f) {
    std::vector<FrameObject> h;
    if (f != 2) h.push_back(obj(10, f));
    acc.add_frame(std::vector{obj(1, f)}, h);
  }
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.fragmentations, 1);
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_DOUBLE_EQ(r.mota, 0.8);
  EXPECT_EQ(r.partially_tracked, 1);  // 4 / 5 = 0.8 is not > 0.8
  EXPECT_DOUBLE_EQ(r.recall, 0.8);
}

TEST(MotAccumulator, OutsideTheGateIsMissPlusFalsePositive) {
  MotAccumulator acc({});
  acc.add_frame(std::vector{obj(1, 0)}, std::vector{obj(10, 2.5)});
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.fp, 1);
  EXPECT_DOUBLE_EQ(r.mota, -1.0);
  EXPECT_EQ(r.mostly_lost, 1);
}

TEST(MotAccumulator, DontCareAndOutOfRangeObjectsAreNotCounted) {
  TrackEvalConfig config;
  config.max_range_m = 50;
  MotAccumulator acc(config);
  FrameObject hidden = obj(2, 10);
  hidden.dont_care = true;
  const std::vector<FrameObject> g{obj(1, 0), hidden, obj(3, 60)};
  const std::vector<FrameObject> h{obj(10, 0), obj(11, 10), obj(12, 60), obj(13, 70)};
  acc.add_frame(g, h, std::vector<double>{0, 10, 60}, std::vector<double>{0, 10, 60, 70});
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.gt_objects, 1);
  EXPECT_EQ(r.tp, 1);
  EXPECT_EQ(r.fp, 0);
  EXPECT_EQ(r.fn, 0);
  EXPECT_EQ(r.dont_care_gt, 2);
  EXPECT_EQ(r.dont_care_tracker, 3);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
}

TEST(MotAccumulator, ErrorsByRangeBin) {
  TrackEvalConfig config;
  config.range_bin_edges_m = {0, 20, 40};
  MotAccumulator acc(config);
  FrameObject g1 = obj(1, 10), g2 = obj(2, 30);
  g1.speed_mps = 10;
  g1.heading_deg = 179;
  FrameObject h1 = obj(10, 11), h2 = obj(11, 30, 0.5);
  h1.speed_mps = 12;
  h1.heading_deg = -179;  // 2 deg across the wrap
  acc.add_frame(std::vector{g1, g2}, std::vector{h1, h2}, std::vector<double>{10, 30}, std::vector<double>{11, 30});
  const TrackEvalResult r = acc.result();
  ASSERT_EQ(r.range_bins.size(), 3u);
  EXPECT_DOUBLE_EQ(r.range_bins[0].errors.position_rmse_m, 1.0);
  EXPECT_DOUBLE_EQ(r.range_bins[0].errors.speed_rmse_mps, 2.0);
  EXPECT_NEAR(r.range_bins[0].errors.heading_rmse_deg, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.range_bins[1].errors.position_rmse_m, 0.5);
  EXPECT_EQ(r.range_bins[2].gt, 0);
  EXPECT_TRUE(std::isinf(r.range_bins[2].max_m));
  EXPECT_NEAR(r.errors.position_rmse_m, std::sqrt((1.0 + 0.25) / 2.0), 1e-12);
  EXPECT_NEAR(r.errors.position_mean_m, 0.75, 1e-12);
  EXPECT_NEAR(r.errors.heading_rmse_deg, std::sqrt(4.0 / 2.0), 1e-9);
}

TEST(MotAccumulator, HotaCountsOnlyAlphasBelowTheSimilarity) {
  MotAccumulator acc({});  // similarity = 1 - d / 2 m
  for (int f = 0; f < 3; ++f) acc.add_frame(std::vector{obj(1, f)}, std::vector{obj(10, f + 0.75)});
  const TrackEvalResult r = acc.result();
  // similarity 0.625: matches for alpha 0.05 ... 0.60 (12 of 19), where DetA = AssA = 1.
  EXPECT_NEAR(r.hota.hota, 12.0 / 19.0, 1e-12);
  EXPECT_NEAR(r.hota.loca, (12 * 0.625 + 7 * 1.0) / 19.0, 1e-12);  // no match: LocA = 1e-10/1e-10
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
}

TEST(MotAccumulator, BevIouModeGatesOnOverlap) {
  TrackEvalConfig config;
  config.match = MatchMetric::kBevIou;
  config.min_bev_iou = 0.5;
  MotAccumulator acc(config);
  acc.add_frame(std::vector{obj(1, 0)}, std::vector{obj(10, 1.0)});  // 3 / 5 = 0.6
  acc.add_frame(std::vector{obj(1, 0)}, std::vector{obj(10, 2.0)});  // 2 / 6 = 0.33
  const TrackEvalResult r = acc.result();
  EXPECT_EQ(r.tp, 1);
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.fp, 1);
  EXPECT_NEAR(r.motp, 0.6, 1e-9);
}

namespace {

GroundTruthRow truth(TimestampNs t, std::uint64_t id, double x) {
  GroundTruthRow g;
  g.time_ns = t;
  g.id = id;
  g.x_m = x;
  g.length_m = 4;
  g.width_m = 1.8;
  g.speed_mps = 10;
  g.ref_x_m = x - 25;  // reference CAV 25 m behind
  g.ref_y_m = 0;
  return g;
}

output::OutputRow track(TimestampNs t, std::uint64_t id, double x) {
  output::OutputRow r;
  r.time_ns = t;
  r.id = id;
  r.pos_x_sv_m = x;
  r.dim_x_sv = 4;
  r.dim_y_sv = 1.8;
  r.speed_sv = 10;
  return r;
}

}  // namespace

// A car and a pedestrian in every frame; the car tracked, the pedestrian tracked half the time (by an
// unknown track), a false pedestrian and a false car track elsewhere, and a pedestrian track beside the
// car. Each group counts its own truth, matched to its own classes' tracks and unknown ones, and only its
// own classes' unmatched tracks as false positives.
TEST(EvaluateTracks, ClassGroupsCountTheirOwnObjects) {
  const TimestampNs t0 = 1700000000000000000LL;
  std::vector<GroundTruthRow> gt;
  std::vector<output::OutputRow> tr;
  for (int f = 0; f < 4; ++f) {
    const TimestampNs t = t0 + f * 100 * kNsPerMs;
    gt.push_back(truth(t, 1, 10.0 + f));
    gt.back().object_class = ObjectClass::kCar;
    gt.push_back(truth(t, 2, 30.0));
    gt.back().object_class = ObjectClass::kPedestrian;
    tr.push_back(track(t, 7, 10.0 + f));
    tr.back().object_class = ObjectClass::kCar;
    if (f % 2 == 0) {
      tr.push_back(track(t, 8, 30.2));
      tr.back().object_class = ObjectClass::kUnknown;  // tracked, whatever its class
    }
    tr.push_back(track(t, 9, 60.0));
    tr.back().object_class = ObjectClass::kPedestrian;
    tr.push_back(track(t, 10, 80.0));
    tr.back().object_class = ObjectClass::kCar;
  }
  // A second frame set: the car seen only as a pedestrian-sized corner (a pedestrian track 1.5 m off).
  for (int f = 4; f < 6; ++f) {
    const TimestampNs t = t0 + f * 100 * kNsPerMs;
    gt.push_back(truth(t, 1, 10.0 + f));
    gt.back().object_class = ObjectClass::kCar;
    tr.push_back(track(t, 11, 11.5 + f));
    tr.back().object_class = ObjectClass::kPedestrian;
  }
  TrackEvalConfig config;
  const TrackEvalResult all = evaluate_tracks(gt, tr, config);
  EXPECT_EQ(all.gt_objects, 10);
  EXPECT_EQ(all.tp, 8) << "everything matches everything";
  EXPECT_EQ(all.fp, 8);
  config.classes = ClassGroup::kVehicles;
  const TrackEvalResult vehicles = evaluate_tracks(gt, tr, config);
  EXPECT_EQ(vehicles.gt_objects, 6);
  EXPECT_EQ(vehicles.tp, 4);
  EXPECT_EQ(vehicles.fn, 2) << "a pedestrian track is no car's";
  EXPECT_EQ(vehicles.fp, 4) << "the false car, not the false pedestrian";
  EXPECT_EQ(vehicles.dont_care_tracker, 2) << "the unknown track of the pedestrian";
  config.classes = ClassGroup::kPersons;
  const TrackEvalResult persons = evaluate_tracks(gt, tr, config);
  EXPECT_EQ(persons.gt_objects, 4);
  EXPECT_EQ(persons.tp, 2);
  EXPECT_EQ(persons.fn, 2);
  EXPECT_EQ(persons.fp, 4) << "the false pedestrian, not the false car";
  EXPECT_DOUBLE_EQ(persons.recall, 0.5);
  ClassGroup parsed = ClassGroup::kAll;
  EXPECT_TRUE(parse_class_group("persons", parsed));
  EXPECT_EQ(parsed, ClassGroup::kPersons);
  EXPECT_FALSE(parse_class_group("people", parsed));
}

TEST(EvaluateTracks, MatchesRowsByTimeWithinTolerance) {
  const TimestampNs t0 = 1700000000000000000LL;
  std::vector<GroundTruthRow> gt;
  std::vector<output::OutputRow> tr;
  for (int f = 0; f < 4; ++f) {
    const TimestampNs t = t0 + f * 100 * kNsPerMs;
    gt.push_back(truth(t, 1, 10.0 * f));
    tr.push_back(track(t + 2 * kNsPerMs, 7, 10.0 * f + 0.5));  // 2 ms late: same frame
  }
  tr.push_back(track(t0 + 50 * kNsPerMs, 8, 0));   // between frames: outside the tolerance
  tr.push_back(track(t0, 7, 0.4));                 // second row of id 7 in frame 0
  const TrackEvalResult r = evaluate_tracks(gt, tr, {});
  EXPECT_EQ(r.frames, 4);
  EXPECT_EQ(r.tp, 4);
  EXPECT_EQ(r.fp, 0);
  EXPECT_EQ(r.track_rows_outside_frames, 1);
  EXPECT_EQ(r.duplicate_rows, 1);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
  EXPECT_NEAR(r.errors.position_rmse_m, 0.5, 1e-9);
  // Range 25 m from the reference: the [20, 40) bin holds everything.
  EXPECT_EQ(r.range_bins[1].tp, 4);
}

TEST(EvaluateTracks, ReportsEachFramesMatchesWithTheirRows) {
  const TimestampNs t0 = 1700000000000000000LL;
  std::vector<GroundTruthRow> gt;
  std::vector<output::OutputRow> tr;
  for (int f = 0; f < 3; ++f) {
    const TimestampNs t = t0 + f * 100 * kNsPerMs;
    gt.push_back(truth(t, 1, 10.0 * f));
    gt.push_back(truth(t, 2, 100.0 + 10.0 * f));
    tr.push_back(track(t, 7, 10.0 * f + 0.5));
    tr.push_back(track(t, 9, 50.0));  // near nobody: a false positive, no match
  }
  gt[5].visible = false;  // don't care, matched all the same
  tr.push_back(track(t0 + 200 * kNsPerMs, 8, 120.3));
  std::vector<TrackMatch> matches;
  const TrackEvalResult r = evaluate_tracks(gt, tr, {}, &matches);
  ASSERT_EQ(matches.size(), 4U);  // truth 1 in every frame, truth 2 in the last
  EXPECT_EQ(r.tp, 3);
  for (const TrackMatch& m : matches) {
    EXPECT_EQ(tr[m.track_row].id, m.track_id);
    EXPECT_EQ(m.track_id, m.truth_id == 1 ? 7U : 8U);
    EXPECT_EQ(m.counted, m.truth_id == 1);
    EXPECT_NEAR(m.distance_m, m.truth_id == 1 ? 0.5 : 0.3, 1e-9);
  }
  EXPECT_EQ(matches.front().time_ns, t0);
  EXPECT_EQ(matches.back().time_ns, t0 + 200 * kNsPerMs);
}

TEST(EvaluateTracks, ListsEachIdSwitchWhereItHappened) {
  // Truth 1 is track 7, then 8 from the third frame, then 7 again; truth 2 is
  // don't care while its track changes (not counted), then counted on a third.
  const TimestampNs t0 = 1700000000000000000LL;
  std::vector<GroundTruthRow> gt;
  std::vector<output::OutputRow> tr;
  const std::uint64_t truth1_tracks[] = {7, 7, 8, 8, 7};
  const std::uint64_t truth2_tracks[] = {20, 21, 21, 22, 22};
  for (int f = 0; f < 5; ++f) {
    const TimestampNs t = t0 + f * 100 * kNsPerMs;
    gt.push_back(truth(t, 1, 10.0 * f));
    gt.push_back(truth(t, 2, 100.0 + 10.0 * f));
    gt.back().visible = f >= 2;
    tr.push_back(track(t, truth1_tracks[f], 10.0 * f + 0.2));
    tr.push_back(track(t, truth2_tracks[f], 100.0 + 10.0 * f + 0.2));
  }
  std::vector<TrackMatch> matches;
  const TrackEvalResult r = evaluate_tracks(gt, tr, {}, &matches);
  const std::vector<IdSwitchEvent> events = id_switch_events(matches);
  ASSERT_EQ(static_cast<std::int64_t>(events.size()), r.id_switches);
  ASSERT_EQ(events.size(), 3U);
  EXPECT_EQ(events[0].time_ns, t0 + 200 * kNsPerMs);
  EXPECT_EQ(events[0].truth_id, 1U);
  EXPECT_EQ(events[0].from_track_id, 7U);
  EXPECT_EQ(events[0].to_track_id, 8U);
  EXPECT_EQ(events[1].truth_id, 2U);  // 21 -> 22 at the fourth frame (20 -> 21 was don't care)
  EXPECT_EQ(events[1].from_track_id, 21U);
  EXPECT_EQ(events[2].to_track_id, 7U);
}

TEST(EvaluateTracks, TrackTicksModeSkipsFramesWithoutOutput) {
  std::vector<GroundTruthRow> gt{truth(0, 1, 0), truth(kNsPerSecond, 1, 1)};
  std::vector<output::OutputRow> tr{track(0, 5, 0)};
  TrackEvalConfig config;
  EXPECT_EQ(evaluate_tracks(gt, tr, config).fn, 1);
  config.frames = FrameSelection::kTrackTicks;
  const TrackEvalResult r = evaluate_tracks(gt, tr, config);
  EXPECT_EQ(r.fn, 0);
  EXPECT_EQ(r.frames, 1);
}

TEST(HeadingDifference, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(heading_difference_deg(-179, 179), 2);
  EXPECT_DOUBLE_EQ(heading_difference_deg(179, -179), -2);
  EXPECT_DOUBLE_EQ(heading_difference_deg(90, -90), 180);
  EXPECT_DOUBLE_EQ(heading_difference_deg(-90, 90), 180);
  EXPECT_DOUBLE_EQ(heading_difference_deg(720, 0), 0);
}
