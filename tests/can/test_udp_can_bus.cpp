// UdpCanBus over loopback: cannelloni datagrams from a raw socket and from
// another bus, receive stamps (kernel and clock), sequence gaps, malformed
// datagrams, bind errors.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <vector>

#include "cooptraj/can/cannelloni.hpp"
#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::can_io {
namespace {

using Bytes = std::vector<std::uint8_t>;

TimestampNs wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// A bus on 127.0.0.1 and any free port.
UdpCanConfig loopback_config() {
  UdpCanConfig c;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  return c;
}

/// A plain UDP socket sending to 127.0.0.1:port.
class RawSender {
 public:
  explicit RawSender(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~RawSender() { ::close(fd_); }
  RawSender(const RawSender&) = delete;
  RawSender& operator=(const RawSender&) = delete;
  void send(const Bytes& b) const {
    ASSERT_EQ(::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_),
              static_cast<ssize_t>(b.size()));
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

can::CanFrame frame(std::uint32_t id, std::uint8_t first_byte) {
  can::CanFrame f;
  f.id = id;
  f.len = 2;
  f.data[0] = first_byte;
  f.data[1] = 0x5A;
  return f;
}

Bytes datagram(std::uint8_t seq, const std::vector<can::CanFrame>& frames) {
  auto d = can::cannelloni::encode_datagrams(frames, seq);
  EXPECT_TRUE(d);
  return d->front();
}

/// The next frame within 2 s (skipping nothing).
can::CanFrame next_frame(UdpCanBus& bus) {
  const auto r = bus.receive(2 * kNsPerSecond);
  EXPECT_TRUE(r) << r.status().to_string();
  return r ? r.value() : can::CanFrame{};
}

TEST(UdpCanBus, ReturnsEachFrameOfADatagramWithTheKernelReceiveStamp) {
  const ManualClock clock(42);
  UdpCanConfig config = loopback_config();
  config.interface = "vcan7";
  UdpCanBus bus(config, clock);
  ASSERT_NE(bus.bound_port(), 0);
  EXPECT_EQ(bus.name(), "udp:127.0.0.1:" + std::to_string(bus.bound_port()));
  std::vector<can::CanFrame> frames{frame(0x100, 1), frame(0x101, 2), frame(0x1ABCDEF, 3)};
  frames[2].extended = true;
  const TimestampNs before = wall_ns();
  RawSender(bus.bound_port()).send(datagram(0, frames));
  for (const can::CanFrame& sent : frames) {
    can::CanFrame got = next_frame(bus);
    EXPECT_EQ(got.interface, "vcan7");
    // The kernel's stamp (the system clock), not the manual clock.
    EXPECT_GE(got.receive_stamp_ns, before);
    EXPECT_LT(got.receive_stamp_ns, wall_ns() + 1);
    EXPECT_FALSE(got.sensor_stamp_ns.has_value());
    got.interface.clear();
    got.receive_stamp_ns = 0;
    EXPECT_EQ(got, sent);
  }
  EXPECT_EQ(frames.size(), bus.counters().frames);
  EXPECT_EQ(bus.receive(10 * kNsPerMs).status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(bus.datagram_counters().datagrams, 1U);
}

TEST(UdpCanBus, StampsWithTheClockWithoutKernelStamps) {
  const ManualClock clock(1'700'000'000'123'456'789);
  UdpCanConfig config = loopback_config();
  config.kernel_timestamps = false;
  UdpCanBus bus(config, clock);
  RawSender(bus.bound_port()).send(datagram(0, {frame(0x10, 1)}));
  EXPECT_EQ(next_frame(bus).receive_stamp_ns, 1'700'000'000'123'456'789);
}

TEST(UdpCanBus, SendsToAnotherBus) {
  const SystemClock clock;
  UdpCanBus receiver(loopback_config(), clock);
  UdpCanConfig config = loopback_config();
  config.remote_address = "127.0.0.1";
  config.remote_port = receiver.bound_port();
  UdpCanBus sender(config, clock);
  can::CanFrame fd;
  fd.id = 0x18DAF110;
  fd.extended = true;
  fd.fd = true;
  fd.fd_flags = can::kFdFlagBrs;
  fd.len = 24;
  fd.data[23] = 0x77;
  for (const can::CanFrame& f : {frame(0x7FF, 9), fd}) {
    ASSERT_TRUE(sender.send(f));
    can::CanFrame got = next_frame(receiver);
    EXPECT_EQ(got.interface, "can0");
    EXPECT_GT(got.receive_stamp_ns, 0);
    got.interface.clear();
    got.receive_stamp_ns = 0;
    EXPECT_EQ(got, f);
  }
  EXPECT_EQ(sender.counters().sent, 2U);
  // Consecutive sequence numbers: nothing lost.
  EXPECT_EQ(receiver.counters().lost_datagrams, 0U);
  EXPECT_EQ(receiver.datagram_counters().out_of_order, 0U);
  can::CanFrame too_long = frame(0x1, 0);
  too_long.len = 9;
  EXPECT_EQ(sender.send(too_long).code(), StatusCode::kOutOfRange);
}

TEST(UdpCanBus, CannotSendWithoutARemote) {
  const SystemClock clock;
  UdpCanBus bus(loopback_config(), clock);
  EXPECT_EQ(bus.send(frame(0x1, 0)).code(), StatusCode::kUnavailable);
}

TEST(UdpCanBus, CountsALostDatagramAsASequenceGap) {
  const SystemClock clock;
  UdpCanBus bus(loopback_config(), clock);
  const RawSender raw(bus.bound_port());
  raw.send(datagram(254, {frame(0x1, 0)}));
  raw.send(datagram(255, {frame(0x2, 0)}));
  raw.send(datagram(1, {frame(0x3, 0)}));  // 0 lost
  for (std::uint32_t id = 1; id <= 3; ++id) EXPECT_EQ(next_frame(bus).id, id);
  EXPECT_EQ(bus.counters().lost_datagrams, 1U);
  EXPECT_EQ(bus.datagram_counters().sequence_gaps, 1U);
  EXPECT_EQ(bus.counters().rejected, 0U);
}

TEST(UdpCanBus, CountsAndSkipsAMalformedDatagramKeepingTheFramesBeforeTheFault) {
  const SystemClock clock;
  UdpCanBus bus(loopback_config(), clock);
  const RawSender raw(bus.bound_port());
  Bytes bad_version = datagram(0, {frame(0x1, 0)});
  bad_version[0] = 1;
  raw.send(bad_version);
  Bytes cut = datagram(1, {frame(0x2, 0), frame(0x3, 0)});
  cut.pop_back();  // the second frame ends early
  raw.send(cut);
  raw.send({2, 0, 2, 0, 0});  // empty: ignored
  raw.send(datagram(3, {frame(0x4, 0)}));

  const auto first = bus.receive(2 * kNsPerSecond);
  ASSERT_FALSE(first);
  EXPECT_EQ(first.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(first.status().message().find("bad_version"), std::string::npos) << first.status().message();
  const auto second = bus.receive(2 * kNsPerSecond);
  ASSERT_FALSE(second);
  EXPECT_EQ(second.status().code(), StatusCode::kTruncated);
  EXPECT_EQ(next_frame(bus).id, 0x2U);  // kept: before the fault
  const auto empty = bus.receive(2 * kNsPerSecond);
  EXPECT_EQ(empty.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(next_frame(bus).id, 0x4U);

  const CanBusCounters c = bus.counters();
  EXPECT_EQ(c.frames, 2U);
  EXPECT_EQ(c.rejected, 2U);
  EXPECT_EQ(c.rejected_by_reason.at(StatusCode::kInvalidArgument), 1U);
  EXPECT_EQ(c.rejected_by_reason.at(StatusCode::kTruncated), 1U);
  EXPECT_EQ(c.lost_datagrams, 0U);
  EXPECT_EQ(bus.datagram_counters().by_fault.at(can::cannelloni::Fault::kBadVersion), 1U);
  EXPECT_EQ(bus.datagram_counters().by_fault.at(can::cannelloni::Fault::kTruncatedFrame), 1U);
  EXPECT_EQ(bus.datagram_counters().empty_datagrams, 1U);
}

TEST(UdpCanBus, BindFailureIsOneLineNamingAddressAndPort) {
  const SystemClock clock;
  UdpCanBus first(loopback_config(), clock);
  UdpCanConfig same = loopback_config();
  same.port = first.bound_port();
  try {
    UdpCanBus second(same, clock);
    FAIL() << "bound a port in use";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(same.port)), std::string::npos) << what;
    EXPECT_NE(what.find("bind"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  UdpCanConfig bad = loopback_config();
  bad.bind_address = "300.1.2.3";
  try {
    UdpCanBus b(bad, clock);
    FAIL() << "bound a bad address";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad bind address '300.1.2.3'"), std::string::npos) << e.what();
  }
  UdpCanConfig bad_group = loopback_config();
  bad_group.multicast_group = "not-a-group";
  EXPECT_THROW(UdpCanBus(bad_group, clock), IoError);
}

}  // namespace
}  // namespace cooptraj::can_io
