// Reliable large samples (70 kB, a camera's JPEG frame) at 30 Hz over loopback
// UDP from each vendor's writer to each vendor's reader: every one delivered.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>

#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

using dds::Vendor;
using testing::loopback_participant;
using testing::test_domain_id;
using testing::wait_until;

struct Direction {
  Vendor writer;
  Vendor reader;
  int domain_offset;
};

std::string name(const ::testing::TestParamInfo<Direction>& info) {
  return std::string(dds::to_string(info.param.writer)) + "_to_" + dds::to_string(info.param.reader);
}

int sample_count() {
  if (const char* env = std::getenv("COOPTRAJ_LARGE_SAMPLES")) return std::atoi(env);
  return 150;
}

class LargeSamples : public ::testing::TestWithParam<Direction> {};

TEST_P(LargeSamples, EveryReliable70kBFrameAt30HzArrives) {
  const Direction d = GetParam();
  const int domain = test_domain_id(120 + d.domain_offset);
  auto reader_participant = loopback_participant(d.reader, domain);
  auto writer_participant = loopback_participant(d.writer, domain);
  const std::string topic = "cooptraj/test/large";
  dds::Subscriber<CompressedImage> subscriber(*reader_participant, topic, dds::QosProfile::kReliable);
  dds::Publisher<CompressedImage> publisher(*writer_participant, topic, dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return publisher.matched_readers() > 0 && subscriber.matched_writers() > 0; }));

  const int n = sample_count();
  std::set<std::uint32_t> seen;
  std::size_t differ = 0;
  auto drain = [&] {
    for (auto& r : subscriber.take_all()) {
      const std::uint32_t seq = r.message.header.sequence_number;
      if (!(r.message == testing::sample_compressed_image(seq, 70'000))) ++differ;
      seen.insert(seq);
    }
  };
  auto next = std::chrono::steady_clock::now();
  int failed_writes = 0;
  for (int i = 0; i < n; ++i) {
    const CompressedImage m = testing::sample_compressed_image(static_cast<std::uint32_t>(i), 70'000);
    if (!publisher.publish(m, m.header.sensor_stamp_ns).is_ok()) ++failed_writes;
    next += std::chrono::microseconds(33'333);
    std::this_thread::sleep_until(next);
    drain();
  }
  wait_until([&] { drain(); return seen.size() >= static_cast<std::size_t>(n); }, std::chrono::seconds(5));
  std::cout << dds::to_string(d.writer) << " -> " << dds::to_string(d.reader) << ": " << seen.size() << " of " << n
            << " delivered, " << failed_writes << " writes failed";
  for (int i = 0, shown = 0; i < n && shown < 10; ++i) {
    if (!seen.contains(static_cast<std::uint32_t>(i))) {
      std::cout << (shown++ == 0 ? "; missing" : "") << ' ' << i;
    }
  }
  std::cout << '\n';
  EXPECT_EQ(failed_writes, 0);
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(differ, 0U);
}

INSTANTIATE_TEST_SUITE_P(AllDirections, LargeSamples,
                         ::testing::Values(Direction{Vendor::kFastDds, Vendor::kFastDds, 0},
                                           Direction{Vendor::kFastDds, Vendor::kCycloneDds, 1},
                                           Direction{Vendor::kCycloneDds, Vendor::kFastDds, 2},
                                           Direction{Vendor::kCycloneDds, Vendor::kCycloneDds, 3}),
                         name);

}  // namespace
}  // namespace cooptraj
