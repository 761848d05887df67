// The live simulator's schedule on an injected clock: stamps and send times
// agree at any launch instant (no real time: a ManualClock that the sleeps move).
#include "cooptraj/sim/live_pacer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace cooptraj::sim {
namespace {

constexpr DurationNs kLead = 300'000'000;

/// Sleeps move the manual clock by what was asked plus `overshoot_ns` (a loaded machine wakes late).
LivePacer::Sleep advancing(ManualClock& clock, DurationNs overshoot_ns, int& sleeps) {
  return [&clock, overshoot_ns, &sleeps](DurationNs ns) {
    ++sleeps;
    clock.advance_ns(ns + overshoot_ns);
  };
}

TEST(LivePacer, TheDriveStartsALeadAfterLaunchAtAnySubSecondInstant) {
  // Launch instants all over one second (the old schedule started on the next whole second,
  // so its first stamp led the clock by up to 0.94 s).
  for (const DurationNs phase : {0LL, 1LL, 60'000'000LL, 499'999'999LL, 940'000'000LL, 999'999'999LL}) {
    ManualClock clock(1'780'333'200'000'000'000 + phase);
    int sleeps = 0;
    const LivePacer pacer(clock, kLead, advancing(clock, 0, sleeps));
    EXPECT_EQ(pacer.start_ns() - clock.now_ns(), kLead) << "phase " << phase;
    EXPECT_EQ(sleeps, 0);
  }
}

TEST(LivePacer, AnAlignedDriveStartsOnTheClocksTickGridAtMostOneTickLater) {
  constexpr DurationNs kTick = 100'000'000;
  for (const DurationNs phase : {0LL, 1LL, 60'000'000LL, 499'999'999LL, 940'000'000LL, 999'999'999LL}) {
    ManualClock clock(1'780'333'200'000'000'000 + phase);
    int sleeps = 0;
    const LivePacer pacer(clock, kLead, advancing(clock, 0, sleeps), kTick);
    EXPECT_EQ(pacer.start_ns() % kTick, 0) << "phase " << phase;
    EXPECT_GE(pacer.start_ns() - clock.now_ns(), kLead) << "phase " << phase;
    EXPECT_LT(pacer.start_ns() - clock.now_ns(), kLead + kTick) << "phase " << phase;
  }
}

TEST(LivePacer, EveryItemIsSentWhenTheClockReadsItsStamp) {
  for (const DurationNs phase : {0LL, 123'456'789LL, 940'000'000LL}) {
    for (const DurationNs overshoot : {0LL, 2'000'000LL}) {
      ManualClock clock(1'780'333'200'000'000'000 + phase);
      int sleeps = 0;
      const LivePacer pacer(clock, kLead, advancing(clock, overshoot, sleeps));
      // One second of a 10 Hz LiDAR's packets (every 0.66 ms) and 100 Hz GNSS, in stamp order.
      std::vector<TimestampNs> stamps;
      for (TimestampNs t = pacer.start_ns(); t < pacer.start_ns() + 1'000'000'000; t += 663'552) stamps.push_back(t);
      DurationNs worst_ns = 0;
      for (const TimestampNs stamp : stamps) {
        const DurationNs late_ns = pacer.wait_until(stamp);
        const DurationNs sent_minus_stamp_ns = clock.now_ns() - stamp;  // when the datagram leaves
        EXPECT_GE(sent_minus_stamp_ns, 0) << "a stamp leads real time: the server rejects it";
        EXPECT_EQ(late_ns, sent_minus_stamp_ns);
        worst_ns = std::max(worst_ns, sent_minus_stamp_ns);
      }
      EXPECT_LE(worst_ns, overshoot) << "phase " << phase;
      EXPECT_GT(sleeps, 0);
    }
  }
}

TEST(LivePacer, ADueOrOverdueStampReturnsAtOnceWithItsLateness) {
  ManualClock clock(5'000'000'000);
  int sleeps = 0;
  const LivePacer pacer(clock, 0, advancing(clock, 0, sleeps));
  EXPECT_EQ(pacer.start_ns(), 5'000'000'000);
  EXPECT_EQ(pacer.wait_until(5'000'000'000), 0);
  EXPECT_EQ(pacer.wait_until(4'990'000'000), 10'000'000);
  EXPECT_EQ(sleeps, 0);
  EXPECT_EQ(clock.now_ns(), 5'000'000'000);
}

TEST(LivePacer, AnEarlyWakeupSleepsAgain) {
  ManualClock clock(0);
  int sleeps = 0;
  // Each sleep ends after half of what was asked.
  const LivePacer pacer(clock, 0, [&](DurationNs ns) {
    ++sleeps;
    clock.advance_ns(ns / 2 + 1);
  });
  EXPECT_EQ(pacer.wait_until(1'000'000), 0);
  EXPECT_GE(clock.now_ns(), 1'000'000);
  EXPECT_GT(sleeps, 1);
}

}  // namespace
}  // namespace cooptraj::sim
