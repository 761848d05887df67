// dds::BoundedQueue, the queue between a reader's middleware thread and the
// app: push drops the oldest item when full; push_or_wait holds the producer
// until there is room and gives up only when the queue closes.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj {
namespace {

using dds::BoundedQueue;

TEST(BoundedQueue, PushDropsTheOldestWhenFull) {
  BoundedQueue<int> q(2);
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  EXPECT_FALSE(q.push(3));
  EXPECT_EQ(q.pop_all(10), (std::vector<int>{2, 3}));
}

TEST(BoundedQueue, PushOrWaitHoldsTheProducerUntilTheConsumerTakes) {
  BoundedQueue<int> q(2);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 1000; ++i) {
      ASSERT_TRUE(q.push_or_wait(int{i}));
      ++pushed;
    }
  });
  // The producer stops at the capacity while nobody takes.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(pushed.load(), 2);
  EXPECT_EQ(q.size(), 2U);
  std::vector<int> got;
  while (got.size() < 1000) {
    if (auto item = q.pop()) {
      got.push_back(*item);
    } else {
      q.wait(std::chrono::milliseconds(10));
    }
  }
  producer.join();
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(got[static_cast<std::size_t>(i)], i) << "nothing lost, in order";
}

TEST(BoundedQueue, CloseReleasesAWaitingProducerWhichThenDrops) {
  BoundedQueue<int> q(1);
  ASSERT_TRUE(q.push_or_wait(1));
  std::atomic<bool> returned{false};
  bool kept = true;
  std::thread producer([&] {
    kept = q.push_or_wait(2);
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_FALSE(returned.load());
  q.close();
  producer.join();
  EXPECT_FALSE(kept);
  EXPECT_FALSE(q.push_or_wait(3));
  EXPECT_EQ(q.pop_all(10), (std::vector<int>{1}));
}

TEST(QosProfiles, NamesRoundTripAndKeepAllIsBoundedAndBlocks) {
  for (auto p : {dds::QosProfile::kSensorStream, dds::QosProfile::kReliable, dds::QosProfile::kReliableKeepAll}) {
    EXPECT_EQ(dds::parse_qos_profile(dds::to_string(p)), p);
  }
  const dds::QosSettings s = dds::qos_settings(dds::QosProfile::kReliableKeepAll);
  EXPECT_TRUE(s.reliable);
  EXPECT_TRUE(s.keep_all);
  EXPECT_GT(s.max_samples, 0);
  EXPECT_GT(s.max_blocking_ns, 0);
  EXPECT_FALSE(dds::qos_settings(dds::QosProfile::kReliable).keep_all);
}

}  // namespace
}  // namespace cooptraj
