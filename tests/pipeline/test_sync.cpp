// Unit tests of the pipeline's time synchronisation (fusion_server/lib/pipeline
// sync.hpp, clock_offset.hpp): frames matched by LiDAR capture time, latency
// budget and horizon, duplicates / out-of-order / too-late frames counted,
// agents joining, stalling and returning, and per-agent clock-offset flags.

#include "cooptraj/pipeline/sync.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/pipeline/clock_offset.hpp"

namespace {

using cooptraj::DetectionArray;
using cooptraj::DurationNs;
using cooptraj::kNsPerMs;
using cooptraj::StatusCode;
using cooptraj::TimestampNs;
using cooptraj::pipeline::ClockOffsetConfig;
using cooptraj::pipeline::ClockOffsetEstimator;
using cooptraj::pipeline::FrameSynchronizer;
using cooptraj::pipeline::OffsetVerdict;
using cooptraj::pipeline::SyncConfig;
using cooptraj::pipeline::SyncedTick;

constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;  // a round epoch [ns]
constexpr DurationNs kMs = kNsPerMs;

DetectionArray frame(const std::string& agent, TimestampNs capture_ns) {
  DetectionArray f;
  f.header.agent_id = agent;
  f.header.sensor_stamp_ns = capture_ns;
  f.boxes.resize(1);
  return f;
}

/// Default config: 100 ms period, 150 ms budget, 300 ms horizon.
SyncConfig config() { return SyncConfig{}; }

const cooptraj::pipeline::AgentClockStatus& status_of(const std::vector<cooptraj::pipeline::AgentClockStatus>& all,
                                                      const std::string& id) {
  for (const auto& s : all) {
    if (s.agent_id == id) return s;
  }
  throw std::runtime_error("no agent " + id);
}

// --------------------------------------------------------------- clock offset

TEST(ClockOffset, MedianIgnoresOneDelayedFrame) {
  ClockOffsetEstimator est(ClockOffsetConfig{});
  for (int i = 0; i < 10; ++i) EXPECT_EQ(est.add(60 * kMs + i * kMs), OffsetVerdict::kConsistent);
  EXPECT_EQ(est.add(400 * kMs), OffsetVerdict::kLate);  // one frame stuck in the network
  EXPECT_EQ(est.add(64 * kMs), OffsetVerdict::kConsistent);
  ASSERT_TRUE(est.offset_ns());
  EXPECT_NEAR(static_cast<double>(*est.offset_ns()), 64.0 * kMs, 1.0 * kMs);
  EXPECT_FALSE(est.offset_suspicious());
  EXPECT_FALSE(est.unsettled());
  EXPECT_EQ(est.jumps(), 0U);
}

TEST(ClockOffset, TwoHundredMillisecondOffsetIsSuspicious) {
  ClockOffsetEstimator est(ClockOffsetConfig{});
  for (int i = 0; i < 8; ++i) (void)est.add(250 * kMs);  // 50 ms latency + 200 ms clock offset
  EXPECT_TRUE(est.offset_suspicious());
  EXPECT_EQ(*est.offset_ns(), 250 * kMs);
}

TEST(ClockOffset, JumpIsConfirmedAfterConsistentOffSamples) {
  ClockOffsetConfig c;
  c.jump_confirm_samples = 4;
  ClockOffsetEstimator est(c);
  for (int i = 0; i < 10; ++i) (void)est.add(50 * kMs);
  // The agent's clock steps 2 s ahead: receive - capture drops by 2 s.
  EXPECT_EQ(est.add(50 * kMs - 2000 * kMs), OffsetVerdict::kEarly);
  EXPECT_TRUE(est.unsettled());
  EXPECT_EQ(est.add(51 * kMs - 2000 * kMs), OffsetVerdict::kEarly);
  EXPECT_EQ(est.add(49 * kMs - 2000 * kMs), OffsetVerdict::kEarly);
  EXPECT_EQ(est.add(50 * kMs - 2000 * kMs), OffsetVerdict::kJumpConfirmed);
  EXPECT_EQ(est.jumps(), 1U);
  EXPECT_FALSE(est.unsettled());
  EXPECT_NEAR(static_cast<double>(*est.offset_ns()), -1950.0 * kMs, 1.0 * kMs);
  EXPECT_TRUE(est.offset_suspicious());
  EXPECT_EQ(est.add(50 * kMs - 2000 * kMs), OffsetVerdict::kConsistent);
}

TEST(ClockOffset, ScatteredOutliersNeverConfirmAJump) {
  ClockOffsetEstimator est(ClockOffsetConfig{});
  for (int i = 0; i < 40; ++i) {
    (void)est.add(50 * kMs);
    // Off samples that disagree with each other (alternating sign): no jump.
    (void)est.add((i % 2 == 0 ? 500 : -400) * kMs);
  }
  EXPECT_EQ(est.jumps(), 0U);
  EXPECT_EQ(*est.offset_ns(), 50 * kMs);
}

TEST(ClockOffset, ZeroWindowIsAConfigError) {
  ClockOffsetConfig c;
  c.window = 0;
  EXPECT_THROW(ClockOffsetEstimator{c}, cooptraj::ConfigError);
}

// ---------------------------------------------------------------- sync

TEST(FrameSynchronizer, MatchesFramesByCaptureTimeNotArrival) {
  FrameSynchronizer sync(config());
  // cav2's frame was captured first but arrives last; rsu1's frame was
  // captured after the fusion instant although it arrived first.
  const TimestampNs tick = kT0 + 1000 * kMs;  // fusion instant = kT0 + 850 ms
  ASSERT_TRUE(sync.add_frame(frame("rsu1", kT0 + 870 * kMs), kT0 + 880 * kMs).is_ok());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 820 * kMs), kT0 + 900 * kMs).is_ok());
  ASSERT_TRUE(sync.add_frame(frame("cav2", kT0 + 800 * kMs), kT0 + 990 * kMs).is_ok());
  const SyncedTick t = sync.frames_for_tick(tick);
  EXPECT_EQ(t.fusion_ns, kT0 + 850 * kMs);
  ASSERT_EQ(t.frames.size(), 2U);
  EXPECT_EQ(t.frames[0].frame.header.agent_id, "cav1");
  EXPECT_EQ(t.frames[1].frame.header.agent_id, "cav2");
  EXPECT_EQ(t.frames[1].receive_ns, kT0 + 990 * kMs);
  // rsu1's frame waits for the next tick (fusion instant kT0 + 950 ms).
  const SyncedTick next = sync.frames_for_tick(tick + 100 * kMs);
  ASSERT_EQ(next.frames.size(), 1U);
  EXPECT_EQ(next.frames[0].frame.header.agent_id, "rsu1");
  EXPECT_FALSE(next.frames[0].late);
}

TEST(FrameSynchronizer, LatencyBudgetSetsTheFusionInstant) {
  SyncConfig c = config();
  c.latency_budget_ns = 40 * kMs;
  FrameSynchronizer sync(c);
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 955 * kMs), kT0 + 959 * kMs).is_ok());
  EXPECT_TRUE(sync.frames_for_tick(kT0 + 990 * kMs).frames.empty());  // fusion instant 950 ms < 955 ms
  EXPECT_EQ(sync.frames_for_tick(kT0 + 1000 * kMs).frames.size(), 1U);  // 960 ms
}

TEST(FrameSynchronizer, LateFrameInsideTheHorizonIsUsedAndCounted) {
  FrameSynchronizer sync(config());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 800 * kMs), kT0 + 850 * kMs).is_ok());
  EXPECT_EQ(sync.frames_for_tick(kT0 + 1000 * kMs).frames.size(), 1U);  // fusion 850 ms
  // cav2's frame of 840 ms belonged to that tick but arrives 220 ms late.
  ASSERT_TRUE(sync.add_frame(frame("cav2", kT0 + 840 * kMs), kT0 + 1060 * kMs).is_ok());
  const SyncedTick t = sync.frames_for_tick(kT0 + 1100 * kMs);  // fusion 950 ms, horizon (650, 950]
  ASSERT_EQ(t.frames.size(), 1U);
  EXPECT_EQ(t.frames[0].frame.header.agent_id, "cav2");
  EXPECT_TRUE(t.frames[0].late);
  EXPECT_EQ(sync.counters().late_frames_used, 1U);
  EXPECT_EQ(sync.counters().frames_used, 2U);
  EXPECT_EQ(sync.counters().frames_too_late, 0U);
}

TEST(FrameSynchronizer, FrameBeyondTheHorizonIsDroppedAtArrival) {
  FrameSynchronizer sync(config());
  (void)sync.frames_for_tick(kT0 + 1000 * kMs);  // fusion 850 ms, horizon starts after 550 ms
  const auto s = sync.add_frame(frame("cav2", kT0 + 550 * kMs), kT0 + 1010 * kMs);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(sync.counters().frames_too_late, 1U);
  EXPECT_EQ(sync.counters().frames_accepted, 0U);
  EXPECT_TRUE(sync.add_frame(frame("cav2", kT0 + 551 * kMs), kT0 + 1010 * kMs).is_ok());  // just inside
}

TEST(FrameSynchronizer, BufferedFrameThatAgesOutExpires) {
  FrameSynchronizer sync(config());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 900 * kMs), kT0 + 950 * kMs).is_ok());
  // The server stalls; the next tick's horizon (fusion 2850 ms - 300 ms) has passed it.
  const SyncedTick t = sync.frames_for_tick(kT0 + 3000 * kMs);
  EXPECT_TRUE(t.frames.empty());
  EXPECT_EQ(sync.counters().frames_expired, 1U);
  EXPECT_EQ(sync.counters().frames_too_late, 0U);
  EXPECT_EQ(sync.agent_status()[0].buffered_frames, 0U);
}

TEST(FrameSynchronizer, NewestFrameInTheHorizonSupersedesOlderOnes) {
  FrameSynchronizer sync(config());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 700 * kMs), kT0 + 750 * kMs).is_ok());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 800 * kMs), kT0 + 850 * kMs).is_ok());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 900 * kMs), kT0 + 950 * kMs).is_ok());
  const SyncedTick t = sync.frames_for_tick(kT0 + 1000 * kMs);  // fusion 850 ms
  ASSERT_EQ(t.frames.size(), 1U);
  EXPECT_EQ(t.frames[0].frame.header.sensor_stamp_ns, kT0 + 800 * kMs);
  EXPECT_EQ(sync.counters().frames_superseded, 1U);
  // The 900 ms frame is still buffered and used once, next tick.
  const SyncedTick next = sync.frames_for_tick(kT0 + 1100 * kMs);
  ASSERT_EQ(next.frames.size(), 1U);
  EXPECT_EQ(next.frames[0].frame.header.sensor_stamp_ns, kT0 + 900 * kMs);
  EXPECT_TRUE(sync.frames_for_tick(kT0 + 1200 * kMs).frames.empty());  // never used twice
}

TEST(FrameSynchronizer, DuplicateAndOutOfOrderFramesAreCountedAndDropped) {
  FrameSynchronizer sync(config());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 800 * kMs), kT0 + 850 * kMs).is_ok());
  EXPECT_EQ(sync.add_frame(frame("cav1", kT0 + 800 * kMs), kT0 + 851 * kMs).code(), StatusCode::kOutOfOrder);
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 900 * kMs), kT0 + 950 * kMs).is_ok());
  EXPECT_EQ(sync.add_frame(frame("cav1", kT0 + 850 * kMs), kT0 + 955 * kMs).code(), StatusCode::kOutOfOrder);
  // Another agent may use the same stamps.
  EXPECT_TRUE(sync.add_frame(frame("cav2", kT0 + 800 * kMs), kT0 + 860 * kMs).is_ok());
  EXPECT_EQ(sync.counters().duplicates, 1U);
  EXPECT_EQ(sync.counters().out_of_order, 1U);
  EXPECT_EQ(sync.counters().frames_accepted, 3U);
  EXPECT_EQ(sync.counters().frames_received, 5U);
}

TEST(FrameSynchronizer, AgentJoiningLateStallingAndReturning) {
  FrameSynchronizer sync(config());
  std::vector<std::size_t> frames_per_tick;
  for (int k = 0; k < 30; ++k) {
    const TimestampNs capture = kT0 + k * 100 * kMs;
    (void)sync.add_frame(frame("cav1", capture), capture + 60 * kMs);
    const bool cav2_alive = (k >= 5 && k < 12) || k >= 20;  // joins at 5, stalls 12..19, returns
    if (cav2_alive) {
      ASSERT_TRUE(sync.add_frame(frame("cav2", capture + 10 * kMs), capture + 70 * kMs).is_ok());
    }
    frames_per_tick.push_back(sync.frames_for_tick(capture + 200 * kMs).frames.size());  // fusion = capture + 50 ms
  }
  for (int k = 0; k < 30; ++k) {
    const bool cav2_alive = (k >= 5 && k < 12) || k >= 20;
    EXPECT_EQ(frames_per_tick[static_cast<std::size_t>(k)], cav2_alive ? 2U : 1U) << "tick " << k;
  }
  EXPECT_EQ(sync.counters().frames_too_late + sync.counters().frames_expired + sync.counters().out_of_order +
                sync.counters().duplicates,
            0U);
  EXPECT_EQ(sync.counters().late_frames_used, 0U);
}

TEST(FrameSynchronizer, FutureStampIsRejected) {
  FrameSynchronizer sync(config());
  EXPECT_EQ(sync.add_frame(frame("cav1", kT0 + 1000 * kMs), kT0 + 900 * kMs).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(sync.counters().future_stamps, 1U);
}

TEST(FrameSynchronizer, AgentWithJumpingClockIsFlaggedAndRecovers) {
  SyncConfig c = config();
  c.clock.jump_confirm_samples = 3;
  FrameSynchronizer sync(c);
  std::size_t cav1_frames = 0;
  std::size_t cav2_frames = 0;
  for (int k = 0; k < 40; ++k) {
    const TimestampNs receive = kT0 + k * 100 * kMs + 60 * kMs;
    const TimestampNs true_capture = kT0 + k * 100 * kMs;
    // cav2's clock steps 5 s back at k = 20 (its stamps go back in time).
    const TimestampNs cav2_capture = k < 20 ? true_capture : true_capture - 5000 * kMs;
    (void)sync.add_frame(frame("cav1", true_capture), receive);
    (void)sync.add_frame(frame("cav2", cav2_capture), receive);
    for (const auto& f : sync.frames_for_tick(true_capture + 200 * kMs).frames) {
      (f.frame.header.agent_id == "cav1" ? cav1_frames : cav2_frames)++;
    }
  }
  EXPECT_EQ(cav1_frames, 40U);  // the other agent is untouched
  const auto status = sync.agent_status();
  const auto& cav2 = status_of(status, "cav2");
  EXPECT_EQ(cav2.clock_jumps, 1U);
  EXPECT_TRUE(cav2.flagged);
  EXPECT_TRUE(cav2.offset_suspicious);  // receive - capture is now ~5 s
  EXPECT_FALSE(status_of(status, "cav1").flagged);
  // While the jump was being confirmed its frames were out of order; after it
  // cav2's frames are accepted again, but they lie 5 s before the fusion
  // instant, beyond the horizon, so they are dropped as too late.
  EXPECT_EQ(cav2_frames, 20U);
  EXPECT_GE(sync.counters().out_of_order, 2U);
  EXPECT_GE(sync.counters().frames_too_late, 15U);
}

TEST(FrameSynchronizer, ClockJumpingAheadIsRejectedAsInconsistent) {
  FrameSynchronizer sync(config());
  for (int k = 0; k < 10; ++k) {
    const TimestampNs capture = kT0 + k * 100 * kMs;
    ASSERT_TRUE(sync.add_frame(frame("cav1", capture), capture + 80 * kMs).is_ok());
  }
  // Capture stamp 30 ms after arrival: within max_future (50 ms), but
  // receive - capture = -30 ms is 110 ms below the agent's usual 80 ms.
  const TimestampNs capture = kT0 + 1150 * kMs;
  EXPECT_EQ(sync.add_frame(frame("cav1", capture), kT0 + 1120 * kMs).code(), StatusCode::kOutOfOrder);
  EXPECT_EQ(sync.counters().clock_inconsistent, 1U);
  EXPECT_TRUE(sync.agent_status()[0].clock_unsettled);
  EXPECT_TRUE(sync.agent_status()[0].flagged);
}

TEST(FrameSynchronizer, SuspiciousClockOffsetIsFlaggedButFramesStillUsedInsideTheHorizon) {
  FrameSynchronizer sync(config());
  std::size_t used = 0;
  for (int k = 0; k < 20; ++k) {
    const TimestampNs capture = kT0 + k * 100 * kMs;
    (void)sync.add_frame(frame("rsu1", capture), capture + 250 * kMs);  // 200 ms too slow
    used += sync.frames_for_tick(capture + 260 * kMs).frames.size();
  }
  const auto st = sync.agent_status()[0];
  EXPECT_TRUE(st.offset_suspicious);
  EXPECT_TRUE(st.flagged);
  EXPECT_EQ(*st.receive_delay_ns, 250 * kMs);
  EXPECT_EQ(used, 20U);
  EXPECT_EQ(sync.counters().late_frames_used, 19U);  // each missed its own tick (the first tick had no previous)
}

TEST(FrameSynchronizer, TickNotAfterThePreviousIsCountedAndEmpty) {
  FrameSynchronizer sync(config());
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 800 * kMs), kT0 + 850 * kMs).is_ok());
  EXPECT_EQ(sync.frames_for_tick(kT0 + 1000 * kMs).frames.size(), 1U);
  ASSERT_TRUE(sync.add_frame(frame("cav1", kT0 + 840 * kMs), kT0 + 900 * kMs).is_ok());
  EXPECT_TRUE(sync.frames_for_tick(kT0 + 1000 * kMs).frames.empty());
  EXPECT_EQ(sync.counters().ticks_out_of_order, 1U);
}

TEST(FrameSynchronizer, FrameWithoutAgentIdIsRejected) {
  FrameSynchronizer sync(config());
  EXPECT_EQ(sync.add_frame(frame("", kT0), kT0 + 1).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(sync.counters().rejected_invalid, 1U);
}

TEST(FrameSynchronizer, NextTickIsOnTheCadenceGrid) {
  FrameSynchronizer sync(config());
  EXPECT_EQ(sync.next_tick_at_or_after(kT0 + 1), kT0 + 100 * kMs);
  EXPECT_EQ(sync.next_tick_at_or_after(kT0), kT0);
  EXPECT_EQ(sync.next_tick_at_or_after(-150 * kMs), -100 * kMs);
}

TEST(FrameSynchronizer, InvalidConfigThrows) {
  SyncConfig c = config();
  c.period_ns = 0;
  EXPECT_THROW(FrameSynchronizer{c}, cooptraj::ConfigError);
  c = config();
  c.max_frame_age_ns = -1;
  EXPECT_THROW(FrameSynchronizer{c}, cooptraj::ConfigError);
}

}  // namespace
