#include "cooptraj/engine/tick_schedule.hpp"

#include <gtest/gtest.h>

namespace cooptraj::engine {
namespace {

constexpr DurationNs kPeriod = 100 * kNsPerMs;

TEST(TickSchedule, NothingBeforeTheFirstData) {
  TickSchedule s(kPeriod, 100);
  EXPECT_TRUE(s.advance(0).ticks_ns.empty());
  EXPECT_FALSE(s.next_ns());
}

TEST(TickSchedule, StartsOnTheGridAtOrAfterTheFirstInstant) {
  TickSchedule s(kPeriod, 100);
  const TimestampNs t0 = 1'000 * kNsPerSecond + 30 * kNsPerMs;  // 30 ms past a grid point
  EXPECT_TRUE(s.advance(t0).ticks_ns.empty());
  ASSERT_TRUE(s.next_ns());
  EXPECT_EQ(*s.next_ns(), 1'000 * kNsPerSecond + kPeriod);
  // Exactly on the grid: that instant is due.
  TickSchedule on(kPeriod, 100);
  EXPECT_EQ(on.advance(1'000 * kNsPerSecond).ticks_ns, std::vector<TimestampNs>{1'000 * kNsPerSecond});
}

TEST(TickSchedule, ReturnsEveryTickOnceInOrder) {
  TickSchedule s(kPeriod, 100);
  const TimestampNs t0 = 50 * kNsPerSecond;
  std::vector<TimestampNs> all;
  for (TimestampNs t = t0; t <= t0 + kNsPerSecond; t += 37 * kNsPerMs) {
    for (const TimestampNs tick : s.advance(t).ticks_ns) all.push_back(tick);
  }
  ASSERT_FALSE(all.empty());
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_EQ(all[i] - all[i - 1], kPeriod);
  EXPECT_EQ(all.front(), t0);
  // A clock that stands still or goes back gives nothing new.
  EXPECT_TRUE(s.advance(t0).ticks_ns.empty());
}

TEST(TickSchedule, ALeapIsSkippedDownToTheCatchUpWindowAndCounted) {
  TickSchedule s(kPeriod, 10);
  const TimestampNs t0 = 10 * kNsPerSecond;
  (void)s.advance(t0);
  const DueTicks due = s.advance(t0 + 3'600 * kNsPerSecond);  // an hour later
  EXPECT_EQ(due.ticks_ns.size(), 11u);  // the last 10 periods and the instant itself
  EXPECT_EQ(due.skipped, 3'600 * 10 - 10 - 1);  // from the tick after t0 up to the window
  EXPECT_EQ(due.ticks_ns.back(), t0 + 3'600 * kNsPerSecond);
}

}  // namespace
}  // namespace cooptraj::engine
