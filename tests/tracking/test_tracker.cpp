#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/tracking/kitti.hpp"
#include "cooptraj/tracking/tracker.hpp"

namespace cooptraj::tracking {
namespace {

constexpr DurationNs kPeriod = 100 * kNsPerMs;  // 10 Hz
constexpr TimestampNs kStart = 1'700'000'000 * kNsPerSecond;

Detection car(double x, double y, double yaw = 0.0, float score = 0.9F) {
  Detection d;
  d.x = x;
  d.y = y;
  d.z = 0.8;
  d.length = 4.5;
  d.width = 1.8;
  d.height = 1.6;
  d.yaw = yaw;
  d.score = score;
  d.object_class = ObjectClass::kCar;
  return d;
}

DetectionBatch batch_at(int frame, std::vector<Detection> dets) {
  return DetectionBatch{kStart + frame * kPeriod, std::move(dets)};
}

TrackerConfig test_config() {
  TrackerConfig c;
  c.min_hits_to_confirm = 3;
  c.max_coast_ns = 300 * kNsPerMs;
  c.max_tentative_coast_ns = 0;
  return c;
}

TEST(Tracker, TrackGoesTentativeConfirmedCoastingDeleted) {
  Tracker tracker(test_config());
  int frame = 0;
  ASSERT_TRUE(tracker.update(batch_at(frame++, {car(0, 0)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kTentative);
  ASSERT_TRUE(tracker.update(batch_at(frame++, {car(1, 0)})).is_ok());
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kTentative);
  ASSERT_TRUE(tracker.update(batch_at(frame++, {car(2, 0)})).is_ok());
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kConfirmed);
  EXPECT_EQ(tracker.tracks()[0].hits, 3U);
  EXPECT_EQ(tracker.tracks()[0].detection_index, 0);
  const std::uint64_t id = tracker.tracks()[0].id;
  // Unseen for 100, 200, 300 ms: coasting, predicted forward at ~10 m/s.
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(tracker.update(batch_at(frame++, {})).is_ok());
    ASSERT_EQ(tracker.tracks().size(), 1U) << "after " << k << " misses";
    EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kCoasting);
    EXPECT_EQ(tracker.tracks()[0].detection_index, -1);
    EXPECT_EQ(tracker.tracks()[0].time_since_update_ns, k * kPeriod);
  }
  EXPECT_GT(tracker.tracks()[0].x, 2.5);
  // 400 ms > max_coast: deleted.
  ASSERT_TRUE(tracker.update(batch_at(frame++, {})).is_ok());
  EXPECT_TRUE(tracker.tracks().empty());
  ASSERT_EQ(tracker.deleted_ids().size(), 1U);
  EXPECT_EQ(tracker.deleted_ids()[0], id);
  EXPECT_EQ(tracker.stats().tracks_deleted, 1U);
}

TEST(Tracker, CoastingTrackIsRecoveredWithItsId) {
  Tracker tracker(test_config());
  int frame = 0;
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(tracker.update(batch_at(frame++, {car(k * 1.0, 0)})).is_ok());
  const std::uint64_t id = tracker.tracks().at(0).id;
  ASSERT_TRUE(tracker.update(batch_at(frame++, {})).is_ok());
  ASSERT_TRUE(tracker.update(batch_at(frame++, {car(6.0, 0)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  EXPECT_EQ(tracker.tracks()[0].id, id);
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kConfirmed);
}

TEST(Tracker, TentativeTrackMissingOnceIsDeleted) {
  Tracker tracker(test_config());
  ASSERT_TRUE(tracker.update(batch_at(0, {car(0, 0)})).is_ok());
  ASSERT_TRUE(tracker.update(batch_at(1, {})).is_ok());
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(Tracker, IdsAreNeverReused) {
  Tracker tracker(test_config());
  std::set<std::uint64_t> seen;
  std::uint64_t last_max = 0;
  for (int frame = 0; frame < 60; ++frame) {
    // A new object every 5 frames far from the others, living 3 frames.
    std::vector<Detection> dets;
    for (int k = 0; k <= frame / 5; ++k) {
      if (frame - k * 5 < 3) dets.push_back(car(100.0 * k, 0));
    }
    ASSERT_TRUE(tracker.update(batch_at(frame, dets)).is_ok());
    for (const Track& t : tracker.tracks()) {
      if (t.age_frames == 1) {
        EXPECT_TRUE(seen.insert(t.id).second) << "id " << t.id << " reused";
        EXPECT_GT(t.id, last_max);
        last_max = t.id;
      }
    }
  }
  EXPECT_EQ(seen.size(), 12U);
  EXPECT_EQ(*seen.begin(), 1U);
}

TEST(Tracker, HeadingFlipIsResolvedWithTheVelocityDirection) {
  TrackerConfig c = test_config();
  c.heading_flip_min_speed_mps = 2.0;
  Tracker tracker(c);
  // Driving east at 10 m/s, but the detector reports the box turned by pi.
  for (int frame = 0; frame < 10; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(frame * 1.0, 0.0, std::numbers::pi)})).is_ok());
  }
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  EXPECT_NEAR(t.velocity_x, 10.0, 0.5);
  EXPECT_NEAR(t.heading, 0.0, 0.05);
  EXPECT_GE(t.heading_flips, 1U);
  // Flipped detections keep updating the track without fighting the heading.
  EXPECT_EQ(t.hits, 10U);
}

TEST(Tracker, HeadingFollowsTheBoxWhenResolutionIsOff) {
  TrackerConfig c = test_config();
  c.resolve_heading_with_velocity = false;
  Tracker tracker(c);
  for (int frame = 0; frame < 10; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(frame * 1.0, 0.0, std::numbers::pi)})).is_ok());
  }
  EXPECT_NEAR(std::abs(tracker.tracks().at(0).heading), std::numbers::pi, 0.05);
}

TEST(Tracker, DimensionsAreSmoothed) {
  Tracker tracker(test_config());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int frame = 0; frame < 50; ++frame) {
    Detection d = car(frame * 1.0, 0.0);
    d.length += noise(rng);
    ASSERT_TRUE(tracker.update(batch_at(frame, {d})).is_ok());
  }
  EXPECT_NEAR(tracker.tracks().at(0).length, 4.5, 0.15);
}

/// Two cars on crossing paths, plus a third in the opposite lane; seeded noise.
TEST(Tracker, CrossingTargetsKeepTheirIds) {
  for (const MotionModel model : {MotionModel::kConstantVelocity, MotionModel::kConstantAcceleration,
                                  MotionModel::kCtrv}) {
    for (const AssociationCost cost : {AssociationCost::kEuclidean, AssociationCost::kMahalanobis,
                                       AssociationCost::kIouBev}) {
      TrackerConfig c = test_config();
      c.motion_model = model;
      c.association_cost = cost;
      c.min_iou = 0.01;
      Tracker tracker(c);
      std::mt19937 rng(42);
      std::normal_distribution<double> noise(0.0, 0.15);
      std::map<int, std::uint64_t> id_of_truth;
      int switches = 0;
      for (int frame = 0; frame < 80; ++frame) {
        const double t = frame * 0.1;
        // Car 0: east at 12 m/s along y = 0, at (48, 0) at t = 4 s; car 1: 12 m/s heading 0.6 rad,
        // through (48, 0) at t = 3.7 s (closest approach ~2 m); car 2: west at 15 m/s along y = 4,
        // passing both.
        const double x[3] = {12.0 * t, 48.0 + 12.0 * std::cos(0.6) * (t - 3.7), 100.0 - 15.0 * t};
        const double y[3] = {0.0, 12.0 * std::sin(0.6) * (t - 3.7), 4.0};
        const double yaw[3] = {0.0, 0.6, std::numbers::pi};
        std::vector<Detection> dets;
        std::vector<int> truth;
        for (int k : {2, 0, 1}) {  // fixed non-sorted order
          dets.push_back(car(x[k] + noise(rng), y[k] + noise(rng), yaw[k] + 0.3 * noise(rng)));
          truth.push_back(k);
        }
        ASSERT_TRUE(tracker.update(batch_at(frame, dets)).is_ok());
        for (const Track& tr : tracker.tracks()) {
          if (tr.detection_index < 0 || tr.status != TrackStatus::kConfirmed) continue;
          const int k = truth[static_cast<std::size_t>(tr.detection_index)];
          auto [it, inserted] = id_of_truth.try_emplace(k, tr.id);
          if (!inserted && it->second != tr.id) {
            ++switches;
            it->second = tr.id;
          }
        }
      }
      EXPECT_EQ(switches, 0) << "model " << static_cast<int>(model) << " cost " << static_cast<int>(cost);
      EXPECT_EQ(id_of_truth.size(), 3U);
      EXPECT_EQ(tracker.stats().tracks_born, 3U) << "model " << static_cast<int>(model) << " cost "
                                                 << static_cast<int>(cost);
    }
  }
}

TEST(Tracker, ConstantAccelerationModelEstimatesAcceleration) {
  TrackerConfig c = test_config();
  c.motion_model = MotionModel::kConstantAcceleration;
  Tracker tracker(c);
  for (int frame = 0; frame < 60; ++frame) {
    const double t = frame * 0.1;
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(5.0 * t + 0.5 * 2.0 * t * t, 0.0)})).is_ok());
  }
  const Track& tr = tracker.tracks().at(0);
  EXPECT_NEAR(tr.acceleration, 2.0, 0.2);
  EXPECT_NEAR(tr.speed, 5.0 + 2.0 * 5.9, 0.3);
}

TEST(Tracker, CtrvModelEstimatesTurnRate) {
  TrackerConfig c = test_config();
  c.motion_model = MotionModel::kCtrv;
  Tracker tracker(c);
  const double w = 0.3, v = 10.0, r = v / w;  // rad/s, m/s, m
  for (int frame = 0; frame < 60; ++frame) {
    const double a = w * frame * 0.1;
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(r * std::sin(a), r * (1 - std::cos(a)), a)})).is_ok());
  }
  const Track& tr = tracker.tracks().at(0);
  EXPECT_NEAR(tr.yaw_rate, w, 0.03);
  EXPECT_NEAR(tr.speed, v, 0.3);
  EXPECT_NEAR(tr.heading, w * 5.9, 0.05);
}

TEST(Tracker, InvalidDetectionsAreRejectedAndCounted) {
  Tracker tracker(test_config());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Detection> dets = {car(0, 0), car(nan, 0), car(0, inf), car(10, 10), car(20, 20), car(30, 30),
                                 car(2e6, 0)};
  dets[3].length = -1.0;
  dets[4].width = 500.0;
  dets[5].yaw = nan;
  ASSERT_TRUE(tracker.update(batch_at(0, dets)).is_ok());
  EXPECT_EQ(tracker.tracks().size(), 1U);
  EXPECT_EQ(tracker.stats().invalid_detections, 6U);
  EXPECT_EQ(tracker.stats().detections, 7U);
  Detection nan_score = car(1, 0);
  nan_score.score = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(tracker.update(batch_at(1, {nan_score})).is_ok());
  EXPECT_EQ(tracker.stats().invalid_detections, 7U);
  for (const Track& t : tracker.tracks()) EXPECT_TRUE(std::isfinite(t.x) && std::isfinite(t.length));
}

Detection truck(int frame) {
  Detection d = car(20.0 * 0.1 * frame, 0.0);
  d.length = 10.0;
  d.width = 2.5;
  d.height = 3.5;
  d.object_class = ObjectClass::kTruck;
  return d;
}

// A second box of a tracked truck, on its front half: 4 m from its centre
// (beyond birth_exclusion_m) but inside its box.
TEST(Tracker, NoTrackIsBornFromASecondBoxInsideATrackedTrucksBox) {
  for (const double box_margin : {1.0, 0.0}) {
    TrackerConfig c = test_config();
    c.birth_exclusion_box_m = box_margin;
    Tracker tracker(c);
    int frame = 0;
    for (; frame < 10; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {truck(frame)})).is_ok());
    for (; frame < 15; ++frame) {
      Detection front = car(truck(frame).x + 4.0, 0.0);
      front.object_class = ObjectClass::kTruck;
      ASSERT_TRUE(tracker.update(batch_at(frame, {truck(frame), front})).is_ok());
    }
    if (box_margin > 0) {
      EXPECT_EQ(tracker.tracks().size(), 1U);
      EXPECT_EQ(tracker.stats().births_suppressed, 5U);
    } else {
      EXPECT_GT(tracker.tracks().size(), 1U) << "4 m from the centre is beyond birth_exclusion_m";
    }
  }
}

// A car drawing up abreast of a tracked one in the next lane of a city street (2.9 m apart, closer than
// birth_exclusion_m, their boxes 1.1 m apart) gets a track of its own; a second box of the tracked car
// overlapping its box (2 m ahead) does not, nor does an unknown fragment beside it.
TEST(Tracker, AVehicleAbreastIsBornADuplicateBoxIsNot) {
  TrackerConfig c = test_config();
  c.birth_exclusion_m = 6.0;  // the simulator's: partial views of trucks from several agents
  c.birth_exclusion_box_m = 0.0;
  Tracker tracker(c);
  int frame = 0;
  for (; frame < 10; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {car(1.0 * frame, 0.0)})).is_ok());
  for (; frame < 16; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(1.0 * frame, 0.0), car(1.0 * frame + 2.0, 0.0)})).is_ok());
  }
  EXPECT_EQ(tracker.tracks().size(), 1U) << "an overlapping box is a duplicate";
  EXPECT_EQ(tracker.stats().births_suppressed, 6U);
  for (; frame < 19; ++frame) {
    Detection fragment = car(1.0 * frame, 2.9);
    fragment.length = 1.5;
    fragment.width = 0.8;
    fragment.object_class = ObjectClass::kUnknown;
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(1.0 * frame, 0.0), fragment})).is_ok());
  }
  EXPECT_EQ(tracker.tracks().size(), 1U) << "an unknown fragment nearby is no object of its own";
  EXPECT_EQ(tracker.stats().births_suppressed, 9U);
  for (; frame < 25; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(1.0 * frame, 0.0), car(1.0 * frame, 2.9)})).is_ok());
  }
  ASSERT_EQ(tracker.tracks().size(), 2U) << "the neighbour is born";
  EXPECT_EQ(tracker.stats().births_suppressed, 9U);
}

// Two agents' boxes of one car, born 8 m apart (beyond the birth exclusion),
// drifting to 1.2 m apart, each keep a track of their own (the late fusion could not
// merge them): the younger track goes.
TEST(Tracker, TwoTracksOfOneObjectAreMergedIntoTheOlder) {
  for (const double merge_distance : {2.0, 0.0}) {
    TrackerConfig c = test_config();
    c.duplicate_distance_m = merge_distance;
    Tracker tracker(c);
    for (int frame = 0; frame < 40; ++frame) {
      Detection a = car(2.5 * frame, 0.0);
      Detection b = car(2.5 * frame, 0.0);
      b.x += std::max(1.2, 8.0 - 0.5 * std::max(0, frame - 5));
      ASSERT_TRUE(tracker.update(batch_at(frame, {a, b})).is_ok());
    }
    if (merge_distance > 0) {
      ASSERT_EQ(tracker.tracks().size(), 1U);
      EXPECT_EQ(tracker.stats().duplicates_merged, 1U);
      EXPECT_EQ(tracker.tracks()[0].id, 1U) << "the older id stays";
    } else {
      EXPECT_EQ(tracker.tracks().size(), 2U);
    }
  }
}

// A car at 25 m/s partly hidden: for a few frames only a small fragment of it
// shows, which the detector classes by its size as a pedestrian.
TEST(Tracker, AFastTrackTakesAFragmentOfAnyClass) {
  for (const bool take : {true, false}) {
    TrackerConfig c = test_config();
    c.fragments_of_fast_tracks = take;
    Tracker tracker(c);
    std::set<std::uint64_t> ids;
    for (int frame = 0; frame < 30; ++frame) {
      Detection d = car(2.5 * frame, 0.0);
      if (frame >= 10 && frame < 16) {
        d.length = d.width = 0.5;
        d.object_class = ObjectClass::kPedestrian;
      }
      ASSERT_TRUE(tracker.update(batch_at(frame, {d})).is_ok());
      for (const Track& t : tracker.tracks()) {
        if (t.status == TrackStatus::kConfirmed) ids.insert(t.id);
      }
    }
    if (take) {
      EXPECT_EQ(ids.size(), 1U);
      EXPECT_EQ(tracker.tracks()[0].object_class, ObjectClass::kCar);
    } else {
      EXPECT_GT(ids.size(), 1U) << "the car track coasted out; the fragments started one of their own";
    }
  }
  // Nothing but fragments, at 25 m/s: no pedestrian moves like that.
  Tracker tracker(test_config());
  for (int frame = 0; frame < 20; ++frame) {
    Detection d = car(2.5 * frame, 0.0);
    d.length = d.width = 0.5;
    d.object_class = ObjectClass::kPedestrian;
    ASSERT_TRUE(tracker.update(batch_at(frame, {d})).is_ok());
  }
  ASSERT_EQ(tracker.tracks().size(), 1U);
  EXPECT_EQ(tracker.tracks()[0].object_class, ObjectClass::kUnknown);
}

// Far away the detector's class of one truck flips between car and truck.
TEST(Tracker, CarAndTruckBoxesOfOneVehicleKeepOneTrackOfTheMajorityClass) {
  for (const bool compatible : {true, false}) {
    TrackerConfig c = test_config();
    c.vehicle_classes_compatible = compatible;
    c.birth_exclusion_m = 0.0;
    c.birth_exclusion_box_m = 0.0;
    Tracker tracker(c);
    std::set<std::uint64_t> ids;
    for (int frame = 0; frame < 30; ++frame) {
      Detection d = truck(frame);
      if (frame % 3 == 1) d.object_class = ObjectClass::kCar;
      ASSERT_TRUE(tracker.update(batch_at(frame, {d})).is_ok());
      for (const Track& t : tracker.tracks()) ids.insert(t.id);
    }
    if (compatible) {
      EXPECT_EQ(ids.size(), 1U);
      EXPECT_EQ(tracker.tracks()[0].object_class, ObjectClass::kTruck);
    } else {
      EXPECT_GT(ids.size(), 1U);
    }
  }
}

TEST(Tracker, OutOfOrderAndDuplicateStampsAreRejectedAndCounted) {
  Tracker tracker(test_config());
  ASSERT_TRUE(tracker.update(batch_at(5, {car(0, 0)})).is_ok());
  const Status dup = tracker.update(batch_at(5, {car(0, 0)}));
  EXPECT_EQ(dup.code(), StatusCode::kOutOfOrder);
  const Status old = tracker.update(batch_at(4, {car(0, 0)}));
  EXPECT_EQ(old.code(), StatusCode::kOutOfOrder);
  EXPECT_EQ(tracker.stats().out_of_order_batches, 2U);
  EXPECT_EQ(tracker.stats().batches, 1U);
  ASSERT_EQ(tracker.tracks().size(), 1U);
  EXPECT_EQ(tracker.tracks()[0].hits, 1U);
  EXPECT_TRUE(tracker.update(batch_at(6, {car(1, 0)})).is_ok());
  EXPECT_EQ(tracker.tracks()[0].hits, 2U);
}

TEST(Tracker, LowScoreDetectionsAreIgnoredAndLowBirthScoresStartNoTrack) {
  TrackerConfig c = test_config();
  c.min_detection_score = 0.2F;
  c.min_birth_score = 0.6F;
  Tracker tracker(c);
  ASSERT_TRUE(tracker.update(batch_at(0, {car(0, 0, 0, 0.1F), car(50, 0, 0, 0.4F)})).is_ok());
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_EQ(tracker.stats().low_score_detections, 1U);
  ASSERT_TRUE(tracker.update(batch_at(1, {car(50, 0, 0, 0.9F)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  // ... but a low-score detection still updates an existing track.
  ASSERT_TRUE(tracker.update(batch_at(2, {car(50, 0, 0, 0.4F)})).is_ok());
  EXPECT_EQ(tracker.tracks()[0].hits, 2U);
}

TEST(Tracker, TracksCarryObservingAgentsAndScore) {
  TrackerConfig c = test_config();
  c.min_hits_to_confirm = 2;
  Tracker tracker(c);
  Detection a = car(0, 0, 0, 0.8F);
  a.observed_by = {"cav1"};
  Detection b = car(1, 0, 0, 0.4F);
  b.observed_by = {"cav2", "rsu1"};
  ASSERT_TRUE(tracker.update(batch_at(0, {a})).is_ok());
  ASSERT_TRUE(tracker.update(batch_at(1, {b})).is_ok());
  const Track& t = tracker.tracks().at(0);
  EXPECT_EQ(t.observed_by, (std::vector<std::string>{"cav2", "rsu1"}));
  EXPECT_EQ(t.observed_by_all, (std::vector<std::string>{"cav1", "cav2", "rsu1"}));
  EXPECT_NEAR(t.score, 0.5 * 0.4 + 0.5 * 0.8, 1e-6);  // default score_smoothing 0.5
  ASSERT_TRUE(tracker.update(batch_at(2, {})).is_ok());
  EXPECT_TRUE(tracker.tracks().at(0).observed_by.empty());
}

TEST(Tracker, CoastingTrackScoreHalvesEveryHalfLifeAndRecoversWithTheNextBox) {
  TrackerConfig c = test_config();
  c.min_hits_to_confirm = 1;
  c.score_smoothing = 1.0;
  c.coast_score_half_life_ns = 200 * kNsPerMs;
  Tracker tracker(c);
  ASSERT_TRUE(tracker.update(batch_at(0, {car(0, 0, 0, 0.8F)})).is_ok());
  ASSERT_TRUE(tracker.update(batch_at(1, {})).is_ok());
  EXPECT_NEAR(tracker.tracks().at(0).score, 0.8 * std::sqrt(0.5), 1e-6);
  ASSERT_TRUE(tracker.update(batch_at(3, {})).is_ok());
  EXPECT_NEAR(tracker.tracks().at(0).score, 0.8 * 0.5 * std::sqrt(0.5), 1e-6);  // 300 ms unseen
  ASSERT_TRUE(tracker.update(batch_at(4, {car(0, 0, 0, 0.7F)})).is_ok());
  EXPECT_NEAR(tracker.tracks().at(0).score, 0.7, 1e-6);
  // Off (the default): a coasting track keeps its last score.
  c.coast_score_half_life_ns = 0;
  Tracker plain(c);
  ASSERT_TRUE(plain.update(batch_at(0, {car(0, 0, 0, 0.8F)})).is_ok());
  ASSERT_TRUE(plain.update(batch_at(2, {})).is_ok());
  EXPECT_NEAR(plain.tracks().at(0).score, 0.8, 1e-6);
}

TEST(Tracker, AVehicleTrackTakesNoBoxALaneAside) {
  // A car at 25 m/s along x; its own box missing, a neighbour's box appears
  // 3.5 m to its side (inside the 4 m distance gate): no vehicle moves a lane
  // sideways in 0.1 s, so the neighbour gets a track of its own.
  const auto run = [](double lateral_gate_m) {
    TrackerConfig c = test_config();
    c.max_distance_m = 4.0;
    c.lateral_gate_m = lateral_gate_m;
    c.initial_velocity_std_mps = 20.0;
    Tracker tracker(c);
    int frame = 0;
    for (; frame < 20; ++frame) EXPECT_TRUE(tracker.update(batch_at(frame, {car(2.5 * frame, 0)})).is_ok());
    const std::uint64_t id = tracker.tracks().at(0).id;
    EXPECT_TRUE(tracker.update(batch_at(frame, {car(2.5 * frame + 0.5, 3.5)})).is_ok());
    const auto taken =
        std::find_if(tracker.tracks().begin(), tracker.tracks().end(), [&](const Track& t) { return t.id == id; });
    return std::pair{taken->detection_index >= 0, tracker.stats().lateral_gate_rejections};
  };
  EXPECT_EQ(run(0.0), std::pair(true, std::uint64_t{0}));   // off: the neighbour's box is taken
  EXPECT_EQ(run(2.5), std::pair(false, std::uint64_t{1}));  // on: the track coasts
}

TEST(Tracker, AVehicleTrackFollowsALaneChange) {
  // 1.5 m/s sideways at 25 m/s (a lane change in 2.5 s): every box is taken.
  TrackerConfig c = test_config();
  c.lateral_gate_m = 2.5;
  c.initial_velocity_std_mps = 20.0;
  Tracker tracker(c);
  for (int frame = 0; frame < 60; ++frame) {
    const double y = frame < 20 ? 0.0 : std::min(3.7, 0.15 * (frame - 20));
    ASSERT_TRUE(tracker.update(batch_at(frame, {car(2.5 * frame, y)})).is_ok());
  }
  EXPECT_EQ(tracker.stats().tracks_born, 1U);
  EXPECT_EQ(tracker.stats().lateral_gate_rejections, 0U);
}

TEST(Tracker, ClassesDoNotAssociateAcrossTypes) {
  Tracker tracker(test_config());
  ASSERT_TRUE(tracker.update(batch_at(0, {car(0, 0)})).is_ok());
  Detection ped = car(0.2, 0);
  ped.object_class = ObjectClass::kPedestrian;
  ASSERT_TRUE(tracker.update(batch_at(1, {ped})).is_ok());
  EXPECT_EQ(tracker.stats().tracks_born, 2U);
}

TEST(Tracker, StartupConfirmationConfirmsTracksOfTheFirstBatches) {
  TrackerConfig c = test_config();
  c.startup_confirm_batches = 2;
  Tracker tracker(c);
  ASSERT_TRUE(tracker.update(batch_at(0, {car(0, 0)})).is_ok());
  EXPECT_EQ(tracker.tracks().at(0).status, TrackStatus::kConfirmed);
  ASSERT_TRUE(tracker.update(batch_at(1, {car(1, 0)})).is_ok());
  ASSERT_TRUE(tracker.update(batch_at(2, {car(1.5, 0), car(40, 0)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 2U);
  EXPECT_EQ(tracker.tracks()[1].status, TrackStatus::kTentative);
}

TEST(TrackerConfig, BindsFromYamlAndRejectsUnknownKeys) {
  const auto c = config::load_string<TrackerConfig>(
      "tracker:\n  motion_model: ctrv\n  association_cost: iou_3d\n  max_coast: 2s\n"
      "  process_noise: {acceleration: 9.0}\n  min_hits_to_confirm: 2\n",
      "test.yaml", "tracker");
  EXPECT_EQ(c.motion_model, MotionModel::kCtrv);
  EXPECT_EQ(c.association_cost, AssociationCost::kIou3d);
  EXPECT_EQ(c.max_coast_ns, 2 * kNsPerSecond);
  EXPECT_EQ(c.process_noise.acceleration, 9.0);
  EXPECT_EQ(c.min_hits_to_confirm, 2U);
  EXPECT_THROW((void)config::load_string<TrackerConfig>("max_distanse_m: 2\n", "t.yaml"), ConfigError);
  EXPECT_THROW((void)config::load_string<TrackerConfig>("motion_model: bicycle9\n", "t.yaml"), ConfigError);
  EXPECT_THROW((void)config::load_string<TrackerConfig>("position_std_m: -1\n", "t.yaml"), ConfigError);
}

TEST(TrackerConfig, ShippedConfigFilesLoad) {
  const std::string dir = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/config/";
  const auto server = config::load_file<TrackerConfig>(dir + "tracker.yaml", "tracker");
  EXPECT_NO_THROW(validate(server));
  EXPECT_EQ(server, TrackerConfig{}) << "tracker.yaml must list the built-in defaults";
  const auto kitti = config::load_file<TrackerConfig>(dir + "tracker_kitti.yaml", "tracker");
  EXPECT_NO_THROW(validate(kitti));
  EXPECT_EQ(kitti, kitti::tuned_tracker_config()) << "tracker_kitti.yaml must match the built-in KITTI config";
}

TEST(TrackerConfig, FileAndCodeAreHeldToTheSameChecks) {
  // From a file: the file, line and column of the value and the full key.
  try {
    (void)config::load_string<TrackerConfig>("tracker:\n  max_coast: -1s\n", "t.yaml", "tracker");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "t.yaml:2:14: tracker.max_coast: must be >= 0s (got -1s)");
  }
  try {
    (void)config::load_string<TrackerConfig>("tracker:\n  process_noise: {jerk: -2}\n", "t.yaml", "tracker");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.yaml:2:25: tracker.process_noise.jerk: must be >= 0 (got -2)"), std::string::npos)
        << e.what();
  }
  // Built in code: the same rule, named by the struct and the key.
  TrackerConfig c;
  c.max_distance_m = -1.0;
  try {
    Tracker t(c);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "tracker: max_distance_m: must be > 0 (got -1)");
  }
  c = TrackerConfig{};
  c.process_noise.jerk = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(problems(c).empty());
  EXPECT_EQ(problems(c).front().key, "process_noise.jerk");
  EXPECT_TRUE(problems(TrackerConfig{}).empty());
}

TEST(TrackerConfig, ARangeOnceOnlyInTheBindingIsCheckedForAConfigBuiltInCode) {
  TrackerConfig c;
  c.vehicle_min_speed_mps = -1.0;
  try {
    Tracker t(c);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "tracker: vehicle_min_speed_mps: must be >= 0 (got -1)");
  }
  c = TrackerConfig{};
  c.min_hits_to_confirm = 1001;
  EXPECT_THROW(Tracker{c}, ConfigError);
  c = TrackerConfig{};
  c.coast_score_half_life_ns = -1;
  EXPECT_THROW(Tracker{c}, ConfigError);
}

TEST(TrackerConfig, InvalidConfigThrowsAtConstruction) {
  TrackerConfig c;
  c.score_smoothing = 0.0;
  EXPECT_THROW(Tracker{c}, ConfigError);
  c = TrackerConfig{};
  c.min_hits_to_confirm = 0;
  EXPECT_THROW(Tracker{c}, ConfigError);
}

}  // namespace
}  // namespace cooptraj::tracking

namespace cooptraj::tracking {
namespace {

/// A car at `x` (centre) driving along +x at 25 m/s, seen as a whole box.
Detection moving_car(int frame) { return car(25.0 * 0.1 * frame, 0.0); }

/// Only the rear face of that car (sensor 40 m behind it): a thin box at the
/// car's rear, length `face` m, unknown class (what the detector emits when
/// it cannot tell it is a vehicle).
Detection rear_face(int frame, double face = 0.4) {
  Detection d = moving_car(frame);
  const double rear = d.x - 0.5 * d.length;
  d.x = rear + 0.5 * face;
  d.length = face;
  d.object_class = ObjectClass::kUnknown;
  d.has_sensor = true;
  d.sensor_x = rear - 40.0;
  d.sensor_y = 0.0;
  return d;
}

TEST(TrackerPartialViews, AFaceUpdatesTheTrackAsThatFaceOfABoxOfTheTracksSize) {
  for (const bool anchor : {true, false}) {
    TrackerConfig c = test_config();
    c.anchor_partial_views = anchor;
    Tracker tracker(c);
    int frame = 0;
    for (; frame < 10; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {moving_car(frame)})).is_ok());
    for (; frame < 20; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {rear_face(frame)})).is_ok());
    ASSERT_EQ(tracker.tracks().size(), 1U);
    const Track& t = tracker.tracks()[0];
    const double truth_x = moving_car(frame - 1).x;
    if (anchor) {
      EXPECT_NEAR(t.x, truth_x, 0.15) << "the rear face is 2.25 m behind the centre of a 4.5 m car";
      EXPECT_NEAR(t.length, 4.5, 0.1) << "a face is no length measurement";
    } else {
      EXPECT_LT(t.x, truth_x - 1.0) << "as centres, faces pull the track back";
      EXPECT_LT(t.length, 2.0);
    }
  }
}

/// The rear face as the detector emits it: its length (1.8 m) runs across the road.
Detection rear_face_across(int frame) {
  Detection d = rear_face(frame, 0.1);
  d.length = 1.8;
  d.width = 0.1;
  d.yaw = std::numbers::pi / 2;
  return d;
}

// What the detector really emits for a rear face: a box whose length (the
// face, 1.8 m) runs across the road. It is the same face in the track's axes;
// its heading is no evidence against the track's.
TEST(TrackerPartialViews, AFaceAcrossTheTrackIsTakenInTheTracksAxes) {
  Tracker tracker(test_config());
  int frame = 0;
  for (; frame < 10; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {moving_car(frame)})).is_ok());
  for (; frame < 20; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {rear_face_across(frame)})).is_ok());
  }
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  EXPECT_NEAR(t.x, moving_car(frame - 1).x, 0.15);
  EXPECT_NEAR(t.heading, 0.0, 0.02);
  EXPECT_NEAR(t.length, 4.5, 0.1);
  EXPECT_NEAR(t.width, 1.8, 0.1);

  // A rear face the detector grew along the wrong axis (4.5 m across the
  // road, 1.8 m along it, away from the sensor 40 m behind): its rear face is
  // still measured, its size and centre are not.
  for (int k = 0; k < 5; ++k, ++frame) {
    Detection grown = moving_car(frame);
    const double rear = grown.x - 0.5 * grown.length;
    grown.x = rear + 0.9;
    grown.yaw = std::numbers::pi / 2;
    grown.has_sensor = true;
    grown.sensor_x = rear - 40.0;
    ASSERT_TRUE(tracker.update(batch_at(frame, {grown})).is_ok());
  }
  const Track& after = tracker.tracks()[0];
  EXPECT_NEAR(after.x, moving_car(frame - 1).x, 0.15) << "the box centre is 1.35 m behind the car's";
  EXPECT_NEAR(after.y, 0.0, 0.05);
  EXPECT_NEAR(after.heading, 0.0, 0.02);
  EXPECT_NEAR(after.length, 4.5, 0.1);
  EXPECT_NEAR(after.width, 1.8, 0.1);
}

// A track born from faces alone has the face's axes ("length" across the
// road); once it moves like a vehicle its length axis turns to its travel.
TEST(TrackerPartialViews, ATrackBornFromAFaceTurnsItsAxesToItsTravel) {
  Tracker tracker(test_config());
  for (int frame = 0; frame < 30; ++frame) {
    ASSERT_TRUE(tracker.update(batch_at(frame, {rear_face_across(frame)})).is_ok());
  }
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  EXPECT_NEAR(std::cos(t.heading), 1.0, 0.01) << t.heading;
  EXPECT_GE(t.length, 4.0 - 0.1);
  EXPECT_NEAR(t.width, 1.8, 0.2);
  EXPECT_NEAR(t.x, moving_car(29).x - 2.25 + 2.0, 0.3);
}

TEST(TrackerPartialViews, AnObjectMovingLikeAVehicleIsAtLeastAVehicleLong) {
  TrackerConfig c = test_config();
  c.vehicle_min_speed_mps = 8.0;
  c.vehicle_min_length_m = 4.0;
  Tracker tracker(c);
  // Seen only from behind, ever: a 1.8 m wide, 0.4 m deep face at 25 m/s.
  for (int frame = 0; frame < 30; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {rear_face(frame)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  const double rear = moving_car(29).x - 2.25;
  EXPECT_NEAR(t.length, 4.0, 0.2);
  EXPECT_NEAR(t.x, rear + 2.0, 0.3) << "centre half a vehicle ahead of the face the sensor sees";

  // A slow object (a pedestrian's 0.4 m) keeps its own size.
  Tracker slow(c);
  for (int frame = 0; frame < 30; ++frame) {
    Detection d = rear_face(frame);
    d.x = 0.1 * frame;  // 1 m/s
    d.sensor_x = d.x - 20.0;
    ASSERT_TRUE(slow.update(batch_at(frame, {d})).is_ok());
  }
  EXPECT_LT(slow.tracks()[0].length, 1.0);
}

// City traffic turns and queues at 2-8 m/s, below vehicle_min_speed_mps. A
// track whose boxes are cars moves like a vehicle from
// road_vehicle_min_speed_mps: its class already tells it from a person.
TEST(TrackerPartialViews, ACarTrackMovesLikeAVehicleAtCitySpeeds) {
  // Only the rear face, boxed as the detector does (1.8 m across the road,
  // 0.1 m deep), classed car, at 5 m/s; the sensor 20 m behind.
  const auto face_at = [](int frame, ObjectClass object_class) {
    Detection d = car(0.5 * frame, 0.0, std::numbers::pi / 2);
    d.length = 1.8;
    d.width = 0.1;
    d.object_class = object_class;
    d.has_sensor = true;
    d.sensor_x = d.x - 20.0;
    return d;
  };
  const auto run = [&](double road_vehicle_min_speed_mps, ObjectClass object_class) {
    TrackerConfig c = test_config();
    c.vehicle_min_speed_mps = 8.0;
    c.road_vehicle_min_speed_mps = road_vehicle_min_speed_mps;
    Tracker tracker(c);
    for (int frame = 0; frame < 40; ++frame) {
      EXPECT_TRUE(tracker.update(batch_at(frame, {face_at(frame, object_class)})).is_ok());
    }
    EXPECT_EQ(tracker.tracks().size(), 1U);
    return tracker.tracks().empty() ? Track{} : tracker.tracks()[0];
  };
  const Track car_track = run(3.0, ObjectClass::kCar);
  EXPECT_NEAR(std::cos(car_track.heading), 1.0, 0.01) << "its length axis is its travel";
  EXPECT_GE(car_track.length, 4.0 - 0.1);
  EXPECT_NEAR(car_track.x, 0.5 * 39 + 2.0, 0.3) << "centre half a vehicle ahead of the face";

  const Track off = run(0.0, ObjectClass::kCar);
  EXPECT_LT(off.length, 2.0) << "off: below vehicle_min_speed_mps the face's axes stay";

  // A person's or a cyclist's track at that speed keeps its own size.
  const Track cyclist = run(3.0, ObjectClass::kCyclist);
  EXPECT_LT(cyclist.length, 2.0);
}

// A car at 6 m/s seen from its side (a sensor 30 m aside and ahead of it)
// drives in behind an occluder: the part still visible shrinks from the
// front. Which end another object hides is unknown, so the part measures the
// centre only where the prediction leaves it. Taken as the front face (the
// sensor is ahead), it dragged the track back and stopped it: x 11.2 m for
// 15.6 m, 0.7 m/s (the car came out 7 m ahead of it as a new track).
TEST(TrackerPartialViews, APartOfAVehicleSeenFromBesideDoesNotDragItsTrack) {
  constexpr double kSpeed = 6.0;
  constexpr double kEdge = 0.6 * 20 + 1.0;  // the occluder's edge: the front reaches it at frame 20
  const auto view = [&](int frame) {
    Detection d = car(0.1 * kSpeed * frame, 0.0);
    d.has_sensor = true;
    d.sensor_x = 25.0;  // ahead of the car as well as beside it: the part is no front face
    d.sensor_y = -30.0;
    const double rear = d.x - 0.5 * d.length;
    const double front = std::min(d.x + 0.5 * d.length, kEdge);
    d.x = 0.5 * (rear + front);
    d.length = front - rear;
    if (d.length < 1.0) d.object_class = ObjectClass::kPedestrian;  // what the detector calls a small part
    return d;
  };
  Tracker tracker(test_config());
  int frame = 0;
  for (; frame < 27; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {view(frame)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  EXPECT_LT(view(frame - 1).length, 1.0) << "the test ends with a small part";
  EXPECT_NEAR(t.x, 0.1 * kSpeed * (frame - 1), 0.3);
  EXPECT_NEAR(t.speed, kSpeed, 0.5);
  EXPECT_NEAR(t.length, 4.5, 0.2) << "a part is no length measurement";
}

// A car first boxed square (4.5 x 4.5: a face expanded along the wrong axis),
// then seen from the side by a sensor 30 m to its right (4.5 x 1.8 boxes at the
// true centre). Narrower views are partial views, so without a cap the width
// never shrinks and every side view moves the centre 1.35 m away from the sensor.
TEST(TrackerPartialViews, ACarIsNoWiderThanACar) {
  for (const bool cap : {true, false}) {
    TrackerConfig c = test_config();
    if (!cap) c.car_max_width_m = c.vehicle_max_width_m = 0.0;
    Tracker tracker(c);
    int frame = 0;
    for (; frame < 10; ++frame) {
      Detection square = moving_car(frame);
      square.width = 4.5;
      ASSERT_TRUE(tracker.update(batch_at(frame, {square})).is_ok());
    }
    for (; frame < 30; ++frame) {
      Detection side = moving_car(frame);
      side.has_sensor = true;
      side.sensor_x = side.x;
      side.sensor_y = -30.0;
      ASSERT_TRUE(tracker.update(batch_at(frame, {side})).is_ok());
    }
    ASSERT_EQ(tracker.tracks().size(), 1U);
    const Track& t = tracker.tracks()[0];
    if (cap) {
      EXPECT_LE(t.width, c.car_max_width_m + 1e-9);
      EXPECT_NEAR(t.y, 0.0, 0.25) << "at most half the cap's excess over the seen 1.8 m";
    } else {
      EXPECT_GT(t.width, 4.0);
      EXPECT_GT(t.y, 1.0) << "held 1.35 m away from the sensor by the wrong width";
    }
  }
}

/// A 9 m truck (2.5 m wide) driving along +x at 22 m/s, seen only from 40 m
/// behind: its rear face (2.5 m across, 0.2 m deep), which the detector grew
/// to a car's 4.5 x 2.5 m away from the sensor (class car: it saw too little
/// of the truck to tell), saying what its returns spanned.
Detection grown_truck_rear(int frame) {
  const double centre = 22.0 * 0.1 * frame;
  const double rear = centre - 4.5;
  Detection d;
  d.x = rear + 2.25;  // the box grew forward, away from the sensor
  d.y = 0.0;
  d.z = 1.6;
  d.length = 4.5;
  d.width = 2.5;
  d.height = 3.2;
  d.score = 0.8F;
  d.object_class = ObjectClass::kCar;
  d.has_sensor = true;
  d.sensor_x = rear - 40.0;
  d.visible_length = 0.2;
  d.visible_width = 2.5;
  return d;
}

// A box grown from a partial view measures its faces towards the sensor, not
// its size: the grown car-sized box of a truck's rear moves neither the rear
// face (measured) nor, once the track knows better, the length. Measured
// 2.5 m across, it is no car but a truck, whose length a rear does not show:
// the typical truck's.
TEST(TrackerPartialViews, AGrownBoxMeasuresOnlyItsVisibleFacesAndATruckWideRearIsATrucks) {
  TrackerConfig c = test_config();
  Tracker tracker(c);
  int frame = 0;
  for (; frame < 60; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {grown_truck_rear(frame)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  const double rear = 22.0 * 0.1 * (frame - 1) - 4.5;
  EXPECT_EQ(t.object_class, ObjectClass::kTruck) << "2.5 m measured across: wider than any car";
  EXPECT_NEAR(t.length, c.truck_typical_length_m, 0.5);
  EXPECT_NEAR(t.x - 0.5 * t.length, rear, 0.3) << "the rear face stays where it was measured";
  EXPECT_NEAR(t.width, 2.5, 0.15);

  // Without the width vote the class stays the detector's, and the grown
  // length is no measurement: the rear face still anchors the box.
  c.truck_min_width_m = 0;
  Tracker cars(c);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(cars.update(batch_at(k, {grown_truck_rear(k)})).is_ok());
  const Track& car_track = cars.tracks()[0];
  EXPECT_EQ(car_track.object_class, ObjectClass::kCar);
  EXPECT_NEAR(car_track.x - 0.5 * car_track.length, rear, 0.3);
}

// Once the truck's side comes into view (a sensor beside it measures its whole
// 9 m), the measured length wins over the typical truck's, and later rear
// views do not pull it back.
TEST(TrackerPartialViews, AMeasuredLengthWinsOverTheTypicalTrucks) {
  Tracker tracker(test_config());
  int frame = 0;
  for (; frame < 20; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {grown_truck_rear(frame)})).is_ok());
  for (; frame < 40; ++frame) {
    Detection side = grown_truck_rear(frame);
    side.x = 22.0 * 0.1 * frame;
    side.length = side.visible_length = 9.0;
    side.width = side.visible_width = 2.5;
    side.object_class = ObjectClass::kTruck;
    side.sensor_x = side.x;
    side.sensor_y = -20.0;
    ASSERT_TRUE(tracker.update(batch_at(frame, {side})).is_ok());
  }
  for (; frame < 60; ++frame) ASSERT_TRUE(tracker.update(batch_at(frame, {grown_truck_rear(frame)})).is_ok());
  ASSERT_EQ(tracker.tracks().size(), 1U);
  const Track& t = tracker.tracks()[0];
  EXPECT_NEAR(t.length, 9.0, 0.3);
  EXPECT_NEAR(t.x, 22.0 * 0.1 * (frame - 1), 0.3);

  // A short rigid truck (6.5 m) measured whole keeps its length.
  Tracker rigid(test_config());
  for (int k = 0; k < 40; ++k) {
    Detection side = grown_truck_rear(k);
    side.x = 22.0 * 0.1 * k;
    side.length = side.visible_length = 6.5;
    side.object_class = ObjectClass::kTruck;
    side.sensor_x = side.x;
    side.sensor_y = -20.0;
    ASSERT_TRUE(rigid.update(batch_at(k, {side})).is_ok());
  }
  EXPECT_NEAR(rigid.tracks()[0].length, 6.5, 0.1);
}

TEST(TrackerPartialViews, ABoxMeasuredEarlierThanTheBatchIsComparedWithTheTrackThen) {
  for (const bool with_offset : {true, false}) {
    Tracker tracker(test_config());
    int frame = 0;
    for (; frame < 30; ++frame) {
      // Seen 60 ms before the batch instant: 1.5 m behind where the car is then.
      Detection d = car(25.0 * (0.1 * frame - 0.06), 0.0);
      if (with_offset) d.capture_offset_ns = -60 * kNsPerMs;
      ASSERT_TRUE(tracker.update(batch_at(frame, {d})).is_ok());
    }
    const double truth_x = 25.0 * 0.1 * (frame - 1);
    if (with_offset) {
      EXPECT_NEAR(tracker.tracks()[0].x, truth_x, 0.1);
    } else {
      EXPECT_NEAR(tracker.tracks()[0].x, truth_x - 1.5, 0.1) << "a lag of 60 ms at 25 m/s";
    }
  }
}

}  // namespace
}  // namespace cooptraj::tracking
