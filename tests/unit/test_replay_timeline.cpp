// The sensor agent's pacing (edge_agent/app replay_timeline.hpp): one loop for
// every source, a timeline on an injected clock, and a stop token per agent.

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <optional>
#include <thread>
#include <vector>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/clock.hpp"
#include "replay_timeline.hpp"

namespace cooptraj::edge {
namespace {

/// A recorded source of bare stamps [s on the recording's timeline].
struct Stamps {
  std::vector<TimestampNs> items;
  std::size_t next = 0;
  PacedSource<TimestampNs> source(DurationNs lead_ns = 0) {
    return {.next = [this]() -> std::optional<TimestampNs> {
              if (next >= items.size()) return std::nullopt;
              return items[next++];
            },
            .ended = [this] { return next >= items.size(); },
            .stamp = [](const TimestampNs& t) { return std::optional(t); },
            .lead_ns = lead_ns};
  }
};

Stamps seconds(int from, int to) {
  Stamps s;
  for (int k = from; k < to; ++k) s.items.push_back(k * kNsPerSecond);
  return s;
}

std::vector<TimestampNs> run(const PacedSource<TimestampNs>& source, ReplayTimeline* timeline,
                             const app::StopToken& stop) {
  std::vector<TimestampNs> seen;
  run_paced(source, timeline, stop, [&](const TimestampNs& t) { seen.push_back(t); });
  return seen;
}

TEST(RunPaced, ReplaysEveryItemInOrderFromTheReplayStart) {
  const ManualClock clock(1'000 * kNsPerSecond);
  const app::StopToken stop;
  ReplayTimeline timeline(0.0, 1, 0, clock, stop);  // as fast as possible
  timeline.set_skip(3 * kNsPerSecond);
  Stamps s = seconds(10, 20);
  EXPECT_EQ(run(s.source(), &timeline, stop), seconds(13, 20).items);
}

TEST(RunPaced, ALeadKeepsItemsFromBeforeTheStart) {
  const ManualClock clock(0);
  const app::StopToken stop;
  ReplayTimeline timeline(0.0, 1, 0, clock, stop);
  timeline.set_skip(3 * kNsPerSecond);
  Stamps s = seconds(10, 20);
  EXPECT_EQ(run(s.source(kNsPerSecond), &timeline, stop), seconds(12, 20).items);
}

TEST(RunPaced, ALiveSourceIgnoresTheTimeline) {
  const ManualClock clock(0);
  const app::StopToken stop;
  Stamps s = seconds(0, 5);
  EXPECT_EQ(run(s.source(), nullptr, stop), s.items);
}

TEST(RunPaced, ARaisedTokenEndsTheLoopBeforeTheNextItem) {
  const ManualClock clock(0);
  app::StopToken stop;
  Stamps s = seconds(0, 10);
  std::vector<TimestampNs> seen;
  run_paced(s.source(), nullptr, stop, [&](const TimestampNs& t) {
    seen.push_back(t);
    if (seen.size() == 3) stop.request();
  });
  EXPECT_EQ(seen.size(), 3u);
}

TEST(ReplayTimeline, StampsAreDueOnTheInjectedClock) {
  ManualClock clock(500 * kNsPerSecond);
  const app::StopToken stop;
  ReplayTimeline timeline(1.0, 1, 0, clock, stop);
  ASSERT_TRUE(timeline.arrive(100 * kNsPerSecond));  // the recording's 100 s is the clock's 500 s
  clock.set_ns(510 * kNsPerSecond);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(timeline.wait_until_due(109 * kNsPerSecond));  // due at 509 s: already past
  EXPECT_TRUE(timeline.wait_until_due(110 * kNsPerSecond));  // due now
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
}

TEST(ReplayTimeline, AWaitEndsWhenItsAgentIsStoppedAndOnlyThen) {
  const ManualClock clock(0);
  app::StopToken stop_a;
  const app::StopToken stop_b;
  ReplayTimeline timeline_a(1.0, 1, 0, clock, stop_a);
  ReplayTimeline timeline_b(1.0, 2, 0, clock, stop_b);  // waits for a second source that never comes
  ASSERT_TRUE(timeline_a.arrive(0));
  auto waiting_a = std::async(std::launch::async, [&] { return timeline_a.wait_until_due(3600 * kNsPerSecond); });
  auto waiting_b = std::async(std::launch::async, [&] { return timeline_b.arrive(0); });
  EXPECT_EQ(waiting_a.wait_for(std::chrono::milliseconds(150)), std::future_status::timeout);
  stop_a.request();
  ASSERT_EQ(waiting_a.wait_for(std::chrono::seconds(2)), std::future_status::ready);
  EXPECT_FALSE(waiting_a.get());
  EXPECT_EQ(waiting_b.wait_for(std::chrono::milliseconds(150)), std::future_status::timeout);  // b still waits
  EXPECT_FALSE(app::StopSignal::requested());
  timeline_b.set_participants(1);  // let b's wait end: the arrival of its second source
  (void)timeline_b.arrive(std::nullopt);
  ASSERT_EQ(waiting_b.wait_for(std::chrono::seconds(2)), std::future_status::ready);
  EXPECT_TRUE(waiting_b.get());
}

}  // namespace
}  // namespace cooptraj::edge
