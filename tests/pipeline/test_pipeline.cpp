// End-to-end tests of the fusion pipeline (fusion_server/lib/pipeline
// pipeline.hpp): frames of several agents in, one fused map-frame batch per
// tick out; motion to the fusion instant from track hints; robustness against
// bad agents (NaN / absurd boxes, wrong frame convention, pose jumps, bad
// EgoStates) without touching the other agents; YAML binding.

#include "cooptraj/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cooptraj/app/parallel.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/config/config.hpp"

namespace {

using cooptraj::DetectedBox;
using cooptraj::DetectionArray;
using cooptraj::DurationNs;
using cooptraj::EgoState;
using cooptraj::kNsPerMs;
using cooptraj::Pose3D;
using cooptraj::TimestampNs;
using cooptraj::pipeline::FrameRejection;
using cooptraj::pipeline::BoxRejection;
using cooptraj::pipeline::FusionPipeline;
using cooptraj::pipeline::PipelineConfig;
using cooptraj::pipeline::TickResult;
using cooptraj::pipeline::TrackHint;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;
constexpr DurationNs kMs = kNsPerMs;

DetectedBox car(double x, double y, double yaw = 0.0, float score = 0.8F) {
  DetectedBox b;
  b.center_x = x;
  b.center_y = y;
  b.center_z = -1.0;
  b.length = 4.5;
  b.width = 1.9;
  b.height = 1.5;
  b.yaw = yaw;
  b.score = score;
  b.class_label = cooptraj::ObjectClass::kCar;
  return b;
}

DetectionArray frame(const std::string& agent, TimestampNs capture_ns, const Pose3D& pose,
                     std::vector<DetectedBox> boxes) {
  DetectionArray f;
  f.header.agent_id = agent;
  f.header.sensor_stamp_ns = capture_ns;
  f.sensor_pose = pose;
  f.boxes = std::move(boxes);
  return f;
}

/// A box in the LiDAR frame of `T_map_lidar` for a map position and heading.
DetectedBox car_seen_from(const Pose3D& T_map_lidar, double map_x, double map_y, double map_yaw, float score) {
  DetectedBox in_map = car(map_x, map_y, map_yaw, score);
  in_map.center_z = T_map_lidar.z - 1.0;
  return cooptraj::transform_box(cooptraj::make_pose(T_map_lidar).inverse(), in_map);
}

const Pose3D kCav1{0, 0, 1.8, 0, 0, 0};
const Pose3D kCav2{40, 0, 1.8, 0, 0, kPi};

TEST(FusionPipeline, TwoAgentsSeeingOneCarGiveOneDetectionObservedByBoth) {
  FusionPipeline p(PipelineConfig{});
  ASSERT_TRUE(p.add(frame("cav1", kT0 + 800 * kMs, kCav1, {car_seen_from(kCav1, 20, 2, 0.1, 0.7F)}), kT0 + 860 * kMs).is_ok());
  ASSERT_TRUE(p.add(frame("cav2", kT0 + 810 * kMs, kCav2, {car_seen_from(kCav2, 20.1, 2, 0.1, 0.9F),
                                                           car_seen_from(kCav2, 50, -3, 0.0, 0.6F)}),
                    kT0 + 870 * kMs).is_ok());
  const TickResult r = p.tick(kT0 + 1000 * kMs);
  EXPECT_EQ(r.batch.stamp_ns, kT0 + 850 * kMs);
  ASSERT_EQ(r.batch.detections.size(), 2U);
  const auto& fused = r.batch.detections[0];
  EXPECT_NEAR(fused.x, 20.1, 1e-9);
  EXPECT_NEAR(fused.y, 2.0, 1e-9);
  EXPECT_NEAR(fused.yaw, 0.1, 1e-9);
  EXPECT_FLOAT_EQ(fused.score, 0.9F);
  EXPECT_EQ(fused.observed_by, (std::vector<std::string>{"cav2", "cav1"}));
  EXPECT_EQ(r.batch.detections[1].observed_by, (std::vector<std::string>{"cav2"}));
  EXPECT_NEAR(r.batch.detections[1].x, 50.0, 1e-9);
  EXPECT_EQ(r.stats.sync.frames_used, 2U);
  EXPECT_EQ(r.stats.boxes_in, 3U);
  EXPECT_EQ(r.stats.fusion.boxes_merged, 1U);
  EXPECT_TRUE(r.stats.agents_flagged.empty());
  ASSERT_EQ(r.stats.agents.size(), 2U);
  EXPECT_EQ(r.stats.agents[0].clock.agent_id, "cav1");
  EXPECT_EQ(r.stats.agents[0].clock.receive_delay_ns, 60 * kMs);  // receive - capture
  EXPECT_EQ(r.stats.agents[1].frames_used, 1U);
}

TEST(FusionPipeline, TrackVelocitiesBringBoxesFromDifferentInstantsToTheFusionInstant) {
  // A car at 30 m/s along +x. cav1 captured it 150 ms before cav2 did, so
  // without motion the two boxes are 4.5 m apart (no overlap).
  const double v = 30.0;
  const TimestampNs fusion = kT0 + 850 * kMs;
  const auto x_at = [&](TimestampNs t) { return 10.0 + v * cooptraj::to_seconds(t - kT0); };
  const TimestampNs c1 = kT0 + 690 * kMs;
  const TimestampNs c2 = kT0 + 840 * kMs;
  const auto feed = [&](FusionPipeline& p) {
    ASSERT_TRUE(p.add(frame("cav1", c1, kCav1, {car_seen_from(kCav1, x_at(c1), 1.0, 0.0, 0.9F)}), c1 + 50 * kMs).is_ok());
    ASSERT_TRUE(p.add(frame("cav2", c2, kCav2, {car_seen_from(kCav2, x_at(c2), 1.0, 0.0, 0.8F)}), c2 + 50 * kMs).is_ok());
  };
  {
    FusionPipeline p(PipelineConfig{});
    feed(p);
    const TickResult r = p.tick(kT0 + 1000 * kMs);
    EXPECT_EQ(r.batch.detections.size(), 2U);
    EXPECT_EQ(r.stats.boxes_uncompensated, 2U);
  }
  FusionPipeline p(PipelineConfig{});
  feed(p);
  // The tracker's track from the previous tick (fusion instant 750 ms), 0.4 m off.
  const TimestampNs prev = kT0 + 750 * kMs;
  const std::vector<TrackHint> hints{{x_at(prev) + 0.4, 1.2, v, 0.0, prev}, {x_at(prev) + 30.0, 1.0, -v, 0.0, prev}};
  const TickResult r = p.tick(kT0 + 1000 * kMs, hints);
  EXPECT_EQ(r.stats.boxes_compensated, 2U);
  ASSERT_EQ(r.batch.detections.size(), 1U);
  EXPECT_EQ(r.batch.detections[0].observed_by.size(), 2U);  // the moved boxes overlap: one object
  // The tracker gets the kept box (cav1's, higher score) as measured, with its
  // capture time: 160 ms before the fusion instant, v * 160 ms behind.
  const cooptraj::tracking::Detection& d = r.batch.detections[0];
  EXPECT_NEAR(d.x, x_at(c1), 1e-6);
  EXPECT_EQ(d.capture_offset_ns, c1 - fusion);
  EXPECT_NEAR(d.x - v * cooptraj::to_seconds(d.capture_offset_ns), x_at(fusion), 1e-6);
  EXPECT_TRUE(d.has_sensor);
}

TEST(FusionPipeline, BoxWithoutANearbyTrackStaysWhereItWasCaptured) {
  FusionPipeline p(PipelineConfig{});
  ASSERT_TRUE(p.add(frame("cav1", kT0 + 800 * kMs, kCav1, {car_seen_from(kCav1, 20, 2, 0.0, 0.8F)}), kT0 + 850 * kMs).is_ok());
  const std::vector<TrackHint> far{{30.0, 2.0, 10.0, 0.0, kT0 + 750 * kMs}};  // 10 m away: outside the gate
  const TickResult r = p.tick(kT0 + 1000 * kMs, far);
  ASSERT_EQ(r.batch.detections.size(), 1U);
  EXPECT_NEAR(r.batch.detections[0].x, 20.0, 1e-9);
  EXPECT_EQ(r.stats.boxes_uncompensated, 1U);
}

TEST(FusionPipeline, BadAgentsAreRejectedAndCountedWithoutTouchingTheOthers) {
  FusionPipeline p(PipelineConfig{});
  std::size_t good_detections = 0;
  for (int k = 0; k < 20; ++k) {
    const TimestampNs c = kT0 + k * 100 * kMs;
    const Pose3D cav1{k * 1.0, 0, 1.8, 0, 0, 0};  // 10 m/s
    ASSERT_TRUE(p.add(frame("cav1", c, cav1, {car_seen_from(cav1, 30 + k, 3, 0, 0.8F)}), c + 50 * kMs).is_ok());
    // nan_agent: NaN and absurd boxes, one good box far from cav1's car.
    DetectedBox nan_box = car(5, 0);
    nan_box.center_y = kNaN;
    DetectedBox huge = car(8, 0);
    huge.length = 1e6;
    (void)p.add(frame("nan_agent", c, Pose3D{200, 200, 1.8, 0, 0, 0}, {nan_box, huge, car(12, 0)}), c + 50 * kMs);
    // utm_agent: raw UTM poses (wrong frame convention); its boxes copy cav1's car.
    (void)p.add(frame("utm_agent", c, Pose3D{369'000 + k * 1.0, 3'770'000, 1.8, 0, 0, 0}, {car(30, 3)}), c + 50 * kMs);
    // dup_agent repeats each frame.
    const DetectionArray dup = frame("dup_agent", c, Pose3D{-100, 0, 1.8, 0, 0, 0}, {car(10, 0)});
    (void)p.add(dup, c + 50 * kMs);
    (void)p.add(dup, c + 51 * kMs);
    const TickResult r = p.tick(c + 200 * kMs);
    for (const auto& d : r.batch.detections) {
      if (d.observed_by.front() == "cav1") {
        ++good_detections;
        EXPECT_NEAR(d.x, 30.0 + k, 1e-9);  // the car, untouched
        EXPECT_EQ(d.observed_by.size(), 1U);         // no ghost partner from the UTM agent
      }
    }
    EXPECT_EQ(r.batch.detections.size(), 3U);  // cav1, nan_agent's good box, dup_agent
  }
  EXPECT_EQ(good_detections, 20U);
  const auto& t = p.totals();
  EXPECT_EQ(t.rejected[BoxRejection::kNonFinite], 20U);
  EXPECT_EQ(t.rejected[BoxRejection::kAbsurdSize], 20U);
  EXPECT_EQ(t.rejected[FrameRejection::kPoseOutsideMap], 20U);
  EXPECT_EQ(t.rejected.boxes_in_rejected_frames, 20U);
  EXPECT_EQ(t.sync.duplicates, 20U);
  bool utm_flagged = false;
  for (const auto& a : p.agents()) {
    if (a.clock.agent_id == "utm_agent") {
      utm_flagged = a.frame_convention_flagged && a.flagged;
      EXPECT_EQ(a.last_frame_rejection, FrameRejection::kPoseOutsideMap);
    }
    if (a.clock.agent_id == "cav1") {
      EXPECT_FALSE(a.flagged);
      EXPECT_EQ(a.frames_used, 20U);
    }
    if (a.clock.agent_id == "nan_agent") {
      EXPECT_EQ(a.boxes_rejected, 40U);
    }
  }
  EXPECT_TRUE(utm_flagged);
}

TEST(FusionPipeline, RejectedFramesAreCountedPerAgentByReason) {
  FusionPipeline p(PipelineConfig{});
  for (int k = 0; k < 10; ++k) {
    const TimestampNs c = kT0 + k * 100 * kMs;
    // cav1: fine. ahead: its clock leads the server's by 0.5 s (sync.max_future is 50 ms), every frame.
    ASSERT_TRUE(p.add(frame("cav1", c, kCav1, {car(20, 2)}), c + 60 * kMs).is_ok());
    const cooptraj::Status ahead = p.add(frame("ahead", c + 500 * kMs, kCav1, {car(20, 2)}), c + 60 * kMs);
    EXPECT_FALSE(ahead.is_ok());
    EXPECT_NE(ahead.message().find("lies 440 ms after its arrival"), std::string::npos) << ahead.message();
    EXPECT_NE(ahead.message().find("sync.max_future 50 ms"), std::string::npos) << ahead.message();
    // utm: raw UTM poses (wrong frame convention), every frame; half of them sent twice.
    (void)p.add(frame("utm", c, Pose3D{369'000, 3'770'000, 1.8, 0, 0, 0}, {car(30, 3)}), c + 50 * kMs);
    if (k % 2 == 0) (void)p.add(frame("utm", c, Pose3D{369'000, 3'770'000, 1.8, 0, 0, 0}, {car(30, 3)}), c + 51 * kMs);
    (void)p.tick(c + 200 * kMs);
  }
  std::map<std::string, cooptraj::pipeline::AgentReport> by_id;
  for (const auto& a : p.agents()) by_id[a.clock.agent_id] = a;
  ASSERT_EQ(by_id.size(), 3U);
  const auto& cav1 = by_id["cav1"];
  EXPECT_TRUE(cav1.frames_rejected_by_reason().empty());
  EXPECT_EQ(cav1.clock.frames_received, 10U);
  EXPECT_FALSE(cav1.every_frame_rejected());
  const auto& ahead = by_id["ahead"];
  EXPECT_EQ(ahead.frames_rejected_by_reason(), (std::map<std::string, std::uint64_t>{{"future_stamp", 10}}));
  EXPECT_TRUE(ahead.every_frame_rejected());
  const auto& utm = by_id["utm"];
  EXPECT_EQ(utm.frames_rejected_by_reason(),
            (std::map<std::string, std::uint64_t>{{"duplicate", 5}, {"pose_outside_map", 10}}));
  EXPECT_EQ(utm.clock.frames_received, 15U);
  EXPECT_EQ(utm.frames_rejected_total(), 15U);
  EXPECT_TRUE(utm.every_frame_rejected());

  // Over a later period in which ahead's clock is right again, it is not in error any more.
  const auto before = by_id["ahead"];
  for (int k = 10; k < 15; ++k) {
    const TimestampNs c = kT0 + k * 100 * kMs + 600 * kMs;
    ASSERT_TRUE(p.add(frame("ahead", c, kCav1, {car(20, 2)}), c + 60 * kMs).is_ok());
    (void)p.tick(c + 200 * kMs);
  }
  cooptraj::pipeline::AgentReport now;
  for (const auto& a : p.agents()) {
    if (a.clock.agent_id == "ahead") now = a;
  }
  const auto period = cooptraj::pipeline::frames_since(now, before);
  EXPECT_EQ(period.clock.frames_received, 5U);
  EXPECT_TRUE(period.frames_rejected_by_reason().empty());
  EXPECT_FALSE(period.every_frame_rejected());
  EXPECT_TRUE(now.frames_rejected_total() == 10U && !now.every_frame_rejected());
}

TEST(FusionPipeline, SensorPoseJumpRejectsOneFrame) {
  FusionPipeline p(PipelineConfig{});
  std::vector<std::size_t> detections;
  for (int k = 0; k < 6; ++k) {
    const TimestampNs c = kT0 + k * 100 * kMs;
    // At k = 3 the pose jumps 2 km (a map-origin mix-up), then stays there.
    const Pose3D pose{k < 3 ? k * 1.0 : 2000.0 + k, 0, 1.8, 0, 0, 0};
    ASSERT_TRUE(p.add(frame("cav1", c, pose, {car(10, 0)}), c + 50 * kMs).is_ok());
    detections.push_back(p.tick(c + 200 * kMs).batch.detections.size());
  }
  EXPECT_EQ(detections, (std::vector<std::size_t>{1, 1, 1, 0, 1, 1}));
  EXPECT_EQ(p.totals().rejected[FrameRejection::kPoseJump], 1U);
}

TEST(FusionPipeline, FramePoseFarFromTheAgentsEgoStateIsRejected) {
  PipelineConfig c;
  c.ego_check.map_utm_offset_m = std::array<double, 3>{360'000.0, 3'770'000.0, 0.0};
  FusionPipeline p(c);
  EgoState ego;
  ego.header.agent_id = "cav1";
  ego.header.sensor_stamp_ns = kT0 + 790 * kMs;
  ego.utm_x = 360'010.0;
  ego.utm_y = 3'770'020.0;
  ego.velocity_east = 10.0;  // at 800 ms: map (10.1, 20)
  ASSERT_TRUE(p.add(ego, kT0 + 795 * kMs).is_ok());
  ASSERT_TRUE(p.add(frame("cav1", kT0 + 800 * kMs, Pose3D{11.0, 20.0, 1.8, 0, 0, 0}, {car(10, 0)}), kT0 + 850 * kMs).is_ok());
  EXPECT_EQ(p.tick(kT0 + 1000 * kMs).batch.detections.size(), 1U);
  // Next frame: the LiDAR pose is 190 m from where the GNSS/INS says the car is.
  ASSERT_TRUE(p.add(frame("cav1", kT0 + 900 * kMs, Pose3D{202.0, 20.0, 1.8, 0, 0, 0}, {car(10, 0)}), kT0 + 950 * kMs).is_ok());
  // (The jump check would also fire for 190 m in 100 ms; turn it off to see the ego check.)
  const TickResult r = p.tick(kT0 + 1100 * kMs);
  EXPECT_TRUE(r.batch.detections.empty());
  EXPECT_EQ(r.stats.rejected.frames[static_cast<std::size_t>(FrameRejection::kPoseJump)] +
                r.stats.rejected.frames[static_cast<std::size_t>(FrameRejection::kPoseDisagreesWithEgo)],
            1U);
  PipelineConfig lenient = c;
  lenient.projection.max_agent_speed_mps = 1e4;
  FusionPipeline q(lenient);
  ASSERT_TRUE(q.add(ego, kT0 + 795 * kMs).is_ok());
  ASSERT_TRUE(q.add(frame("cav1", kT0 + 800 * kMs, Pose3D{202.0, 20.0, 1.8, 0, 0, 0}, {car(10, 0)}), kT0 + 850 * kMs).is_ok());
  const TickResult s = q.tick(kT0 + 1000 * kMs);
  EXPECT_TRUE(s.batch.detections.empty());
  EXPECT_EQ(s.stats.rejected[FrameRejection::kPoseDisagreesWithEgo], 1U);
  EXPECT_TRUE(q.agents()[0].frame_convention_flagged);
}

TEST(FusionPipeline, BadEgoStatesAreRejectedAndCounted) {
  FusionPipeline p(PipelineConfig{});
  EgoState e;
  e.header.agent_id = "cav1";
  e.header.sensor_stamp_ns = kT0;
  EXPECT_TRUE(p.add(e, kT0).is_ok());
  EXPECT_EQ(p.add(e, kT0).code(), cooptraj::StatusCode::kOutOfOrder);  // same stamp again
  EgoState nan = e;
  nan.header.sensor_stamp_ns = kT0 + 10;
  nan.utm_x = kNaN;
  EXPECT_EQ(p.add(nan, kT0).code(), cooptraj::StatusCode::kInvalidArgument);
  EgoState anonymous = e;
  anonymous.header.agent_id.clear();
  EXPECT_FALSE(p.add(anonymous, kT0).is_ok());
  EXPECT_EQ(p.totals().ego_received, 4U);
  EXPECT_EQ(p.totals().ego_rejected, 3U);
  ASSERT_EQ(p.agents().size(), 1U);
  EXPECT_EQ(p.agents()[0].ego_states, 1U);
}

TEST(FusionPipeline, ReferenceAgentFrameGivesThePapersCav2Coordinates) {
  PipelineConfig c;
  c.reference_agent = "cav2";
  FusionPipeline p(c);
  const DetectedBox in_cav2 = car_seen_from(kCav2, 20.0, 2.0, 0.3, 0.9F);
  ASSERT_TRUE(p.add(frame("cav1", kT0 + 800 * kMs, kCav1, {car_seen_from(kCav1, 20.0, 2.0, 0.3, 0.7F)}), kT0 + 850 * kMs).is_ok());
  ASSERT_TRUE(p.add(frame("cav2", kT0 + 800 * kMs, kCav2, {in_cav2}), kT0 + 850 * kMs).is_ok());
  const TickResult r = p.tick(kT0 + 1000 * kMs);
  ASSERT_TRUE(r.T_map_reference.has_value());
  EXPECT_EQ(*r.T_map_reference, kCav2);
  const auto batch = cooptraj::pipeline::express_in_frame(r.batch, cooptraj::make_pose(*r.T_map_reference));
  ASSERT_EQ(batch.detections.size(), 1U);
  EXPECT_NEAR(batch.detections[0].x, in_cav2.center_x, 1e-9);
  EXPECT_NEAR(batch.detections[0].y, in_cav2.center_y, 1e-9);
  EXPECT_NEAR(cooptraj::wrap_angle(batch.detections[0].yaw - in_cav2.yaw), 0.0, 1e-9);
}

TEST(FusionPipeline, TickStatisticsCountOnlyTheirOwnTick) {
  FusionPipeline p(PipelineConfig{});
  const DetectionArray f = frame("cav1", kT0 + 800 * kMs, kCav1, {car(10, 0)});
  ASSERT_TRUE(p.add(f, kT0 + 850 * kMs).is_ok());
  EXPECT_FALSE(p.add(f, kT0 + 851 * kMs).is_ok());
  const TickResult a = p.tick(kT0 + 1000 * kMs);
  EXPECT_EQ(a.stats.sync.duplicates, 1U);
  EXPECT_EQ(a.stats.sync.frames_received, 2U);
  const TickResult b = p.tick(kT0 + 1100 * kMs);
  EXPECT_EQ(b.stats.sync.duplicates, 0U);
  EXPECT_EQ(b.stats.sync.frames_received, 0U);
  EXPECT_EQ(p.totals().sync.duplicates, 1U);
  EXPECT_EQ(p.totals().ticks, 2U);
}

TEST(FusionPipeline, RandomGarbageNeverCrashesAndEveryFrameIsAccountedFor) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> wild(-1e7, 1e7);
  std::uniform_int_distribution<int> pick(0, 9);
  const double specials[] = {kNaN, std::numeric_limits<double>::infinity(), -0.0, 1e308, -1e-300};
  PipelineConfig config;
  config.ego_check.map_utm_offset_m = std::array<double, 3>{0.0, 0.0, 0.0};
  FusionPipeline p(config);
  std::size_t added = 0;
  const auto value = [&]() { return pick(rng) == 0 ? specials[pick(rng) % 5] : wild(rng) * (pick(rng) < 7 ? 1e-5 : 1.0); };
  for (int k = 0; k < 300; ++k) {
    const TimestampNs t = kT0 + k * 33 * kMs;
    for (int a = 0; a < 4; ++a) {
      std::vector<DetectedBox> boxes;
      for (int b = 0; b < pick(rng); ++b) {
        DetectedBox x = car(value(), value(), value(), static_cast<float>(value()));
        x.length = std::abs(value());
        x.position_covariance = {value(), 0, 0, 0, value(), 0, 0, 0, value()};
        boxes.push_back(x);
      }
      TimestampNs capture = t + static_cast<TimestampNs>(wild(rng) * 1e2);  // +-1 s of clock noise
      if (pick(rng) == 0) {
        capture = pick(rng) < 5 ? std::numeric_limits<TimestampNs>::min() : std::numeric_limits<TimestampNs>::max();
      }
      (void)p.add(frame("agent" + std::to_string(a), capture, Pose3D{value(), value(), value(), value(), value(), value()}, boxes),
                  t + 40 * kMs);
      ++added;
    }
    EgoState ego;
    ego.header.agent_id = "agent" + std::to_string(k % 4);
    ego.header.sensor_stamp_ns = pick(rng) == 0 ? std::numeric_limits<TimestampNs>::min() : t;
    ego.utm_x = value();
    ego.utm_y = value();
    (void)p.add(ego, t);
    std::vector<TrackHint> hints;
    for (int h = 0; h < 5; ++h) {
      hints.push_back({value(), value(), value(), value(),
                       pick(rng) == 0 ? std::numeric_limits<TimestampNs>::max() : t - 100 * kMs});
    }
    const TickResult r = p.tick(t + 150 * kMs, hints);
    for (const auto& d : r.batch.detections) {
      EXPECT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
    }
  }
  const auto& s = p.totals().sync;
  EXPECT_EQ(s.frames_received, added);
  EXPECT_EQ(s.frames_received, s.frames_accepted + s.duplicates + s.out_of_order + s.future_stamps +
                                   s.clock_inconsistent + s.rejected_invalid + s.frames_too_late);
  std::size_t buffered = 0;
  for (const auto& a : p.agents()) buffered += a.clock.buffered_frames;
  EXPECT_EQ(s.frames_accepted, s.frames_used + s.frames_superseded + s.frames_expired + s.buffer_overflows + buffered);
  // Every used frame was projected or rejected as a whole.
  std::uint64_t frame_rejections = 0;
  for (const auto n : p.totals().rejected.frames) frame_rejections += n;
  std::uint64_t frames_projected = 0;
  for (const auto& a : p.agents()) frames_projected += a.frames_used;
  EXPECT_EQ(frames_projected + frame_rejections, s.frames_used);
  EXPECT_GE(s.frames_accepted, s.frames_used);
}

TEST(FusionPipelineConfig, ReadsEverySectionFromYaml) {
  const auto c = cooptraj::config::load_string<PipelineConfig>(
      "sync:\n"
      "  period: 50ms\n"
      "  latency_budget: 80ms\n"
      "  max_frame_age: 250ms\n"
      "  clock:\n"
      "    max_abs_offset: 200ms\n"
      "projection:\n"
      "  max_range: 150\n"
      "  map_center: [10, 20]\n"
      "motion:\n"
      "  track_gate: 3.5\n"
      "fusion:\n"
      "  merge: covariance_weighted\n"
      "  iou: 3d\n"
      "  iou_threshold: 0.3\n"
      "ego_check:\n"
      "  map_utm_offset: [360000, 3770000, 0]\n"
      "reference_agent: cav2\n",
      "pipeline.yaml");
  EXPECT_EQ(c.sync.period_ns, 50 * kMs);
  EXPECT_EQ(c.sync.latency_budget_ns, 80 * kMs);
  EXPECT_EQ(c.sync.max_frame_age_ns, 250 * kMs);
  EXPECT_EQ(c.sync.clock.max_abs_offset_ns, 200 * kMs);
  EXPECT_EQ(c.projection.max_range_m, 150.0);
  EXPECT_EQ(c.projection.map_center_m[1], 20.0);
  EXPECT_EQ(c.motion.track_gate_m, 3.5);
  EXPECT_EQ(c.fusion.merge, cooptraj::pipeline::MergeStrategy::kCovarianceWeighted);
  EXPECT_EQ(c.fusion.iou, cooptraj::pipeline::IouKind::k3d);
  EXPECT_EQ(c.fusion.iou_threshold, 0.3);
  ASSERT_TRUE(c.ego_check.map_utm_offset_m.has_value());
  EXPECT_EQ((*c.ego_check.map_utm_offset_m)[0], 360000.0);
  EXPECT_EQ(c.reference_agent, "cav2");
  EXPECT_NO_THROW(FusionPipeline{c});
}

TEST(FusionPipelineConfig, UnknownKeyAndBadValuesAreErrors) {
  EXPECT_THROW((void)cooptraj::config::load_string<PipelineConfig>("fusion:\n  iou_treshold: 0.3\n", "p.yaml"),
               cooptraj::ConfigError);
  EXPECT_THROW((void)cooptraj::config::load_string<PipelineConfig>("fusion:\n  merge: average\n", "p.yaml"),
               cooptraj::ConfigError);
  EXPECT_THROW((void)cooptraj::config::load_string<PipelineConfig>("sync:\n  period: 0ms\n", "p.yaml"),
               cooptraj::ConfigError);
  PipelineConfig bad;
  bad.motion.track_gate_m = -1;
  EXPECT_THROW(FusionPipeline{bad}, cooptraj::ConfigError);
}

}  // namespace

namespace {

// The app's thread pool (header-only) drives the per-agent work in parallel:
// the batches must be identical to the sequential ones, box for box.
TEST(FusionPipeline, ParallelProjectionAndMotionGiveTheSequentialResult) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-200, 200), vel(-30, 30), jitter(0, 60);
  PipelineConfig config;
  FusionPipeline sequential(config), parallel(config);
  parallel.set_parallel_for(cooptraj::app::ParallelFor(4));
  std::vector<TrackHint> hints;
  for (int h = 0; h < 600; ++h) hints.push_back({pos(rng), pos(rng), vel(rng), vel(rng), kT0 - 100 * kMs});
  for (int k = 0; k < 20; ++k) {
    const TimestampNs t = kT0 + k * 100 * kMs;
    for (int a = 0; a < 12; ++a) {
      const Pose3D pose{pos(rng), pos(rng), 1.8, 0, 0, pos(rng) / 100};
      std::vector<DetectedBox> boxes;
      for (int b = 0; b < 120; ++b) boxes.push_back(car_seen_from(pose, pose.x + pos(rng) / 4, pose.y + pos(rng) / 4, 0, 0.7F));
      if (a == 3) boxes[0].center_x = kNaN;  // a rejected box in the middle of one frame
      const DetectionArray f = frame("agent" + std::to_string(a), t + static_cast<TimestampNs>(jitter(rng)) * kMs, pose, boxes);
      (void)sequential.add(f, t + 70 * kMs);
      (void)parallel.add(f, t + 70 * kMs);
    }
    for (TrackHint& h : hints) h.stamp_ns = t - 50 * kMs;
    const TickResult a = sequential.tick(t + 200 * kMs, hints);
    const TickResult b = parallel.tick(t + 200 * kMs, hints);
    ASSERT_EQ(a.batch.detections.size(), b.batch.detections.size()) << "tick " << k;
    for (std::size_t i = 0; i < a.batch.detections.size(); ++i) {
      EXPECT_EQ(a.batch.detections[i].x, b.batch.detections[i].x);
      EXPECT_EQ(a.batch.detections[i].y, b.batch.detections[i].y);
    }
    EXPECT_EQ(a.stats.boxes_compensated, b.stats.boxes_compensated);
    EXPECT_EQ(a.stats.rejected, b.stats.rejected);
  }
  EXPECT_GT(sequential.totals().detections_out, 1000U);
}

}  // namespace
