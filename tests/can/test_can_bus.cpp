// CanBus adapters: memory bus, candump log replay, SocketCAN's failure on a
// kernel without CAN (and a vcan round trip where vcan0 exists).

#include <gtest/gtest.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/error.hpp"

#ifndef PF_CAN
#define PF_CAN 29
#endif

namespace cooptraj::can_io {
namespace {

can::CanFrame frame(std::uint32_t id, TimestampNs t) {
  can::CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = 0x42;
  f.interface = "can0";
  f.receive_stamp_ns = t;
  return f;
}

TEST(MemoryBus, DeliversPushedFramesAcrossThreadsAndEndsWhenClosed) {
  MemoryBus bus;
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < 100; ++i) bus.push(frame(i, i));
    bus.close();
  });
  std::uint32_t expected = 0;
  while (!bus.at_end()) {
    const auto f = bus.receive(100 * kNsPerMs);
    if (f) {
      EXPECT_EQ(f->id, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(expected, 100U);
  EXPECT_EQ(bus.counters().frames, 100U);
  EXPECT_EQ(bus.receive(0).status().code(), StatusCode::kUnavailable);
}

TEST(MemoryBus, TimesOutAndLoopsBackSentFrames) {
  MemoryBus bus(/*loopback=*/true);
  EXPECT_EQ(bus.receive(kNsPerMs).status().code(), StatusCode::kUnavailable);
  ASSERT_TRUE(bus.send(frame(7, 1)));
  ASSERT_EQ(bus.sent().size(), 1U);
  const auto f = bus.receive(0);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->id, 7U);
  bus.close();
  EXPECT_FALSE(bus.send(frame(8, 2)));
}

constexpr const char* kLog =
    "(100.000000) can0 123#01\n"
    "(100.010000) can1 456#02\n"
    "garbage line\n"
    "(100.020000) can0 789#03\n"
    "(100.500000) can0 12345678#04\n";

TEST(LogBus, ReplaysFastWithLogStampsCountingBadLines) {
  std::istringstream in(kLog);
  ManualClock clock(5);
  LogBus bus(in, "mem.candump", {}, clock);
  std::vector<can::CanFrame> frames;
  while (!bus.at_end()) {
    auto f = bus.receive(0);
    if (f) frames.push_back(*f);
  }
  ASSERT_EQ(frames.size(), 4U);
  EXPECT_EQ(frames[0].receive_stamp_ns, 100 * kNsPerSecond);
  EXPECT_EQ(frames[3].receive_stamp_ns, 100 * kNsPerSecond + 500 * kNsPerMs);
  EXPECT_TRUE(frames[3].extended);
  const CanBusCounters c = bus.counters();
  EXPECT_EQ(c.frames, 4U);
  EXPECT_EQ(c.rejected, 1U);
  EXPECT_EQ(c.rejected_by_reason.at(StatusCode::kTruncated), 1U);
  EXPECT_FALSE(bus.send(frames[0]));
}

TEST(LogBus, PacesRealTimeOnTheClockAndFiltersInterfaces) {
  std::istringstream in(kLog);
  ManualClock clock(1'000 * kNsPerSecond);
  LogBusConfig config;
  config.speed = 1.0;
  config.restamp_receive = true;
  config.interfaces = {"can0"};
  LogBus bus(in, "mem.candump", config, clock);
  auto first = bus.receive(0);  // due at once
  ASSERT_TRUE(first);
  EXPECT_EQ(first->receive_stamp_ns, 1'000 * kNsPerSecond);
  EXPECT_EQ(bus.receive(0).status().code(), StatusCode::kUnavailable);  // 789 is due 20 ms later
  clock.advance_ns(19 * kNsPerMs);
  EXPECT_FALSE(bus.receive(0));
  clock.advance_ns(1 * kNsPerMs);
  auto second = bus.receive(0);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->id, 0x789U);  // can1's 456 was filtered out
  EXPECT_EQ(second->receive_stamp_ns, 1'000 * kNsPerSecond + 20 * kNsPerMs);
  clock.advance_ns(480 * kNsPerMs);
  auto third = bus.receive(0);
  ASSERT_TRUE(third);
  EXPECT_EQ(third->id, 0x12345678U);
  EXPECT_FALSE(bus.receive(0));
  EXPECT_TRUE(bus.at_end());
}

TEST(LogBus, MissingFileIsOneClearError) {
  ManualClock clock;
  try {
    LogBus bus(std::filesystem::path("/nonexistent/drive.candump"), {}, clock);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/drive.candump: cannot open CAN log");
  }
}

bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /*CAN_RAW*/);
  if (fd >= 0) {
    ::close(fd);
    return true;
  }
  return false;
}

TEST(SocketCanBus, FailsWithOneLineNamingTheInterface) {
  ManualClock clock;
  SocketCanConfig config;
  config.interface = "can0";
  const bool has_can = kernel_has_can();
  if (has_can && ::if_nametoindex("can0") != 0) GTEST_SKIP() << "this machine has a real can0";
  try {
    SocketCanBus bus(config, clock);
    FAIL() << "opened can0";
  } catch (const IoError& e) {
    const std::string what = e.what();
    if (!has_can) {
      EXPECT_EQ(what, "SocketCAN interface 'can0': this kernel has no CAN support (AF_CAN unavailable)");
    } else {
      EXPECT_EQ(what.rfind("SocketCAN interface 'can0': no such interface", 0), 0U) << what;
    }
  }
}

TEST(SocketCanBus, RejectsAnInvalidInterfaceName) {
  ManualClock clock;
  SocketCanConfig config;
  config.interface = "a_name_longer_than_ifnamsiz";
  EXPECT_THROW(SocketCanBus(config, clock), IoError);
}

TEST(SocketCanBus, RoundTripsOnVcan0WhereAvailable) {
  if (!kernel_has_can() || ::if_nametoindex("vcan0") == 0) {
    GTEST_SKIP() << "no AF_CAN or no vcan0 on this machine (modprobe vcan; ip link add vcan0 type vcan)";
  }
  SystemClock clock;
  SocketCanConfig config;
  config.interface = "vcan0";
  SocketCanBus rx(config, clock);
  SocketCanBus tx(config, clock);
  can::CanFrame f = frame(0x321, 0);
  f.interface = "vcan0";
  ASSERT_TRUE(tx.send(f));
  const auto got = rx.receive(kNsPerSecond);
  ASSERT_TRUE(got) << got.status().to_string();
  EXPECT_EQ(got->id, 0x321U);
  EXPECT_EQ(got->data[0], 0x42);
  EXPECT_GT(got->receive_stamp_ns, 0);
}

}  // namespace
}  // namespace cooptraj::can_io
