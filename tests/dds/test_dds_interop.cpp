// Interop over real DDS on loopback: for every message type, a writer of one
// vendor and a reader of the other (both directions, and each vendor with
// itself), each sample field-equal; raw CDR taken on one vendor and published
// again on the other; liveliness of a writer that goes away.

#include <gtest/gtest.h>

#include <chrono>

#include <tuple>

#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

using dds::Vendor;
using testing::loopback_participant;
using testing::sample;
using testing::test_domain_id;
using testing::wait_until;

constexpr int kSamples = 3;

struct Direction {
  Vendor writer;
  Vendor reader;
  int domain_offset;
};

std::string direction_name(const Direction& d) {
  return std::string(dds::to_string(d.writer)) + "_to_" + dds::to_string(d.reader);
}

std::string param_name(const ::testing::TestParamInfo<Direction>& p) { return direction_name(p.param); }

constexpr Direction kDirections[] = {
    {Vendor::kFastDds, Vendor::kCycloneDds, 0},
    {Vendor::kCycloneDds, Vendor::kFastDds, 1},
    {Vendor::kFastDds, Vendor::kFastDds, 2},
    {Vendor::kCycloneDds, Vendor::kCycloneDds, 3},
};

/// Publishes kSamples samples of T from `writer_vendor` to `reader_vendor` and
/// checks each arrives field-equal, in order, with its source timestamp.
/// `paced`: publish the next sample only once the previous one arrived, as a
/// camera does at its frame rate (a burst of several 70 kB samples overflows
/// the 208 kB default socket buffer of a CPU-starved reader, and Fast DDS ->
/// Cyclone repair of lost fragments was seen to stall; see README "DDS").
template <typename T>
void expect_round_trip(const Direction& d, int type_index, bool paced = false,
                       T (*make)(std::uint32_t) = &testing::sample<T>) {
  const int domain = test_domain_id(type_index * 4 + d.domain_offset);
  auto reader_participant = loopback_participant(d.reader, domain);
  auto writer_participant = loopback_participant(d.writer, domain);
  const std::string topic = "cooptraj/test/interop";

  dds::Subscriber<T> subscriber(*reader_participant, topic, dds::QosProfile::kReliable);
  dds::Publisher<T> publisher(*writer_participant, topic, dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return publisher.matched_readers() > 0 && subscriber.matched_writers() > 0; }))
      << direction_name(d) << ": endpoints never matched on domain " << domain;

  std::vector<dds::Received<T>> received;
  auto collect = [&](std::size_t n) {
    return wait_until([&] {
      for (auto& r : subscriber.take_all()) received.push_back(std::move(r));
      return received.size() >= n;
    });
  };
  for (int i = 0; i < kSamples; ++i) {
    const T message = make(static_cast<std::uint32_t>(i));
    ASSERT_TRUE(publisher.publish(message, message.header.sensor_stamp_ns).is_ok());
    if (paced) {
      ASSERT_TRUE(collect(static_cast<std::size_t>(i) + 1)) << direction_name(d) << ": sample " << i << " lost";
    }
  }
  ASSERT_TRUE(collect(kSamples)) << direction_name(d) << ": received " << received.size() << " of " << kSamples;

  for (int i = 0; i < kSamples; ++i) {
    const T expected = make(static_cast<std::uint32_t>(i));
    EXPECT_TRUE(received[static_cast<std::size_t>(i)].message == expected)
        << direction_name(d) << ": sample " << i << " differs after the round trip";
    EXPECT_EQ(received[static_cast<std::size_t>(i)].info.source_stamp_ns, expected.header.sensor_stamp_ns);
    EXPECT_EQ(received[static_cast<std::size_t>(i)].info.writer_id.size(), 32U);
  }
  EXPECT_EQ(subscriber.stats().dropped_queue_full, 0U);
}

class DdsInterop : public ::testing::TestWithParam<Direction> {};

TEST_P(DdsInterop, DetectionArrayArrivesFieldEqual) { expect_round_trip<DetectionArray>(GetParam(), 0); }
TEST_P(DdsInterop, EgoStateArrivesFieldEqual) { expect_round_trip<EgoState>(GetParam(), 1); }
TEST_P(DdsInterop, VehicleStateArrivesFieldEqual) { expect_round_trip<VehicleState>(GetParam(), 2); }
TEST_P(DdsInterop, TrackArrayArrivesFieldEqual) { expect_round_trip<TrackArray>(GetParam(), 3); }
TEST_P(DdsInterop, AgentStatusArrivesFieldEqual) { expect_round_trip<AgentStatus>(GetParam(), 4); }
TEST_P(DdsInterop, CompressedImageArrivesFieldEqual) { expect_round_trip<CompressedImage>(GetParam(), 5); }

CompressedImage large_image(std::uint32_t seq) { return testing::sample_compressed_image(seq, 70'000); }

// A 70 kB frame travels as several DATA_FRAGs (16 kB datagrams).
TEST_P(DdsInterop, LargeFragmentedSampleArrivesFieldEqual) {
  expect_round_trip<CompressedImage>(GetParam(), 6, true, &large_image);
}

TEST_P(DdsInterop, EmptySequencesAndStringsArriveFieldEqual) {
  const Direction d = GetParam();
  const int domain = test_domain_id(28 + d.domain_offset);
  auto rp = loopback_participant(d.reader, domain);
  auto wp = loopback_participant(d.writer, domain);
  dds::Subscriber<DetectionArray> sub(*rp, "cooptraj/test/empty", dds::QosProfile::kReliable);
  dds::Publisher<DetectionArray> pub(*wp, "cooptraj/test/empty", dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return pub.matched_readers() > 0 && sub.matched_writers() > 0; }));
  DetectionArray empty;  // no boxes, empty strings, zero stamps
  ASSERT_TRUE(pub.publish(empty).is_ok());
  std::optional<dds::Received<DetectionArray>> got;
  ASSERT_TRUE(wait_until([&] { return (got = sub.take()).has_value(); }));
  EXPECT_TRUE(got->message == empty);
}

INSTANTIATE_TEST_SUITE_P(AllDirections, DdsInterop, ::testing::ValuesIn(kDirections),
                         param_name);

// ---- raw samples -----------------------------------------------------------

class DdsRaw : public ::testing::TestWithParam<Direction> {};

// Raw bytes taken from one vendor are published raw on the other and arrive
// as the original message at a typed reader: the recording/replay path.
TEST_P(DdsRaw, RawSampleTakenOnOneVendorReplaysOnTheOther) {
  const Direction d = GetParam();
  const int domain = test_domain_id(32 + d.domain_offset);
  auto source = loopback_participant(d.writer, domain);
  auto recorder = loopback_participant(d.reader, domain);
  auto player = loopback_participant(d.reader, domain);
  auto consumer = loopback_participant(d.writer, domain);

  dds::Publisher<TrackArray> original(*source, "cooptraj/test/raw_in", dds::QosProfile::kReliable);
  dds::RawSubscriber raw_in(*recorder, dds::MessageType::kTrackArray, "cooptraj/test/raw_in",
                            dds::QosProfile::kReliable);
  dds::RawPublisher raw_out(*player, dds::MessageType::kTrackArray, "cooptraj/test/raw_out",
                            dds::QosProfile::kReliable);
  dds::Subscriber<TrackArray> replayed(*consumer, "cooptraj/test/raw_out", dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return original.matched_readers() > 0 && raw_out.matched_readers() > 0; }));

  const TrackArray message = sample<TrackArray>(7);
  ASSERT_TRUE(original.publish(message, 1'700'000'123'000'000'000LL).is_ok());
  std::optional<dds::RawSample> raw;
  ASSERT_TRUE(wait_until([&] { return (raw = raw_in.take()).has_value(); }));
  ASSERT_GE(raw->cdr.size(), 4U);
  EXPECT_EQ(raw->cdr[0], 0x00);
  EXPECT_TRUE(raw->cdr[1] == 0x00 || raw->cdr[1] == 0x01) << "plain CDR encapsulation expected";
  EXPECT_EQ(raw->info.source_stamp_ns, 1'700'000'123'000'000'000LL);

  ASSERT_TRUE(raw_out.publish(raw->cdr, raw->info.source_stamp_ns).is_ok());
  std::optional<dds::Received<TrackArray>> got;
  ASSERT_TRUE(wait_until([&] { return (got = replayed.take()).has_value(); }));
  EXPECT_TRUE(got->message == message);
  EXPECT_EQ(got->info.source_stamp_ns, 1'700'000'123'000'000'000LL);
}

TEST_P(DdsRaw, GarbageRawSampleIsRejectedNotSent) {
  const Direction d = GetParam();
  auto participant = loopback_participant(d.writer, test_domain_id(40 + d.domain_offset));
  dds::RawPublisher pub(*participant, dds::MessageType::kDetectionArray, "cooptraj/test/garbage",
                        dds::QosProfile::kReliable);
  const std::vector<std::uint8_t> too_short{0x00, 0x01};
  EXPECT_FALSE(pub.publish(too_short).is_ok());
  // Header says 1 box follows, but the bytes end right after the count.
  std::vector<std::uint8_t> truncated{0x00, 0x01, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 'c', 'a', 'v', 0x00};
  EXPECT_FALSE(pub.publish(truncated).is_ok());
  std::vector<std::uint8_t> bad_encapsulation{0x7f, 0x7f, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04};
  EXPECT_FALSE(pub.publish(bad_encapsulation).is_ok());
}

INSTANTIATE_TEST_SUITE_P(CrossVendor, DdsRaw, ::testing::Values(kDirections[0], kDirections[1]),
                         param_name);

// ---- liveliness ----------------------------------------------------------------

class DdsLiveliness : public ::testing::TestWithParam<Direction> {};

TEST_P(DdsLiveliness, ReaderSeesWriterComeAndGo) {
  const Direction d = GetParam();
  const int domain = test_domain_id(50 + d.domain_offset);
  auto rp = loopback_participant(d.reader, domain);
  dds::Subscriber<AgentStatus> sub(*rp, "cooptraj/test/liveliness", dds::QosProfile::kReliable);
  std::string writer_id;
  {
    auto wp = loopback_participant(d.writer, domain);
    dds::Publisher<AgentStatus> pub(*wp, "cooptraj/test/liveliness", dds::QosProfile::kReliable);
    ASSERT_TRUE(wait_until([&] { return pub.matched_readers() > 0; }));
    // The writer may match the reader before the reader matches the writer (asymmetric discovery
    // across vendors): publish until one sample arrives — this test is about liveliness, not delivery.
    std::optional<dds::Received<AgentStatus>> got;
    auto last_publish = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    ASSERT_TRUE(wait_until([&] {
      if (std::chrono::steady_clock::now() - last_publish > std::chrono::milliseconds(200)) {
        EXPECT_TRUE(pub.publish(sample<AgentStatus>(1)).is_ok());
        last_publish = std::chrono::steady_clock::now();
      }
      return (got = sub.take()).has_value();
    }));
    writer_id = got->info.writer_id;
  }  // the writer's participant goes away
  std::vector<dds::LivelinessEvent> events;
  ASSERT_TRUE(wait_until([&] {
    for (auto& e : sub.take_liveliness_events()) events.push_back(e);
    for (const auto& e : events) {
      if (!e.alive && e.writer_id == writer_id) return true;
    }
    return false;
  })) << "no lost-liveliness event for writer " << writer_id;
  bool saw_alive = false;
  for (const auto& e : events) saw_alive |= e.alive && e.writer_id == writer_id;
  EXPECT_TRUE(saw_alive);
  EXPECT_TRUE(wait_until([&] { return sub.matched_writers() == 0; }));
}

INSTANTIATE_TEST_SUITE_P(AllDirections, DdsLiveliness, ::testing::ValuesIn(kDirections),
                         param_name);

}  // namespace
}  // namespace cooptraj
