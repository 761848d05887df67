// GnssClockOffset: the agent's clock against GNSS time, from a live stream's receive stamps.

#include "cooptraj/edge/gnss_clock_offset.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cooptraj/common/error.hpp"

namespace cooptraj::edge {
namespace {

constexpr TimestampNs kT0 = 1'780'333'200'000'000'000;
constexpr DurationNs kMs = kNsPerMs;

TEST(GnssClockOffset, TheLowerEnvelopeIsTheOffsetAndTheMedianAboveItTheLatency) {
  GnssClockOffset clock;
  EXPECT_FALSE(clock.offset_ns().has_value());
  EXPECT_FALSE(clock.latency_ns().has_value());
  // This machine's clock runs 7 ms ahead of GNSS time; each sample arrives 1-9 ms after its epoch.
  std::mt19937 rng(3);
  std::uniform_int_distribution<DurationNs> delay(1 * kMs, 9 * kMs);
  for (int i = 0; i < 1000; ++i) {
    const TimestampNs gnss_ns = kT0 + i * 10 * kMs;
    clock.add(gnss_ns + 7 * kMs + delay(rng), gnss_ns);
  }
  ASSERT_TRUE(clock.offset_ns().has_value());
  EXPECT_NEAR(static_cast<double>(*clock.offset_ns()), 8.0 * kMs, 0.05 * kMs);  // offset + the shortest delay
  EXPECT_NEAR(static_cast<double>(*clock.latency_ns()), 4.0 * kMs, 0.5 * kMs);  // median delay above it
  EXPECT_EQ(clock.samples(), 1000U);
}

TEST(GnssClockOffset, OldSamplesLeaveTheWindowSoAClockStepIsSeen) {
  GnssClockOffset clock(1 * kNsPerSecond);
  for (int i = 0; i < 200; ++i) clock.add(kT0 + i * 10 * kMs + 1 * kMs, kT0 + i * 10 * kMs);
  EXPECT_EQ(*clock.offset_ns(), 1 * kMs);
  // The clock is stepped 40 ms ahead (NTP): after a window the estimate follows.
  for (int i = 200; i < 400; ++i) clock.add(kT0 + i * 10 * kMs + 41 * kMs, kT0 + i * 10 * kMs);
  EXPECT_EQ(*clock.offset_ns(), 41 * kMs);
  // A receive stamp that steps back starts the window afresh.
  clock.add(kT0, kT0 + 5 * kMs);
  EXPECT_EQ(*clock.offset_ns(), -5 * kMs);
  EXPECT_EQ(*clock.latency_ns(), 0);
  EXPECT_THROW(GnssClockOffset(0), ConfigError);
}

}  // namespace
}  // namespace cooptraj::edge
