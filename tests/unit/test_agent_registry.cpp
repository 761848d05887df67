// Unit tests of AgentRegistry (fusion_server/lib/agent_registry): discovery,
// per-stream ordering counters, staleness by silence and by DDS liveliness.
// Time is a parameter everywhere, so every test drives it by hand.

#include "cooptraj/fusion/agent_registry.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace {

using cooptraj::MessageHeader;
using cooptraj::StatusCode;
using cooptraj::TimestampNs;
using cooptraj::fusion::AgentRecord;
using cooptraj::fusion::AgentRegistry;
using cooptraj::fusion::AgentRegistryConfig;
using cooptraj::fusion::Stream;
using cooptraj::fusion::StreamCounters;

constexpr TimestampNs kMs = cooptraj::kNsPerMs;
constexpr TimestampNs kStaleAfter = 500 * kMs;

AgentRegistry make_registry() { return AgentRegistry(AgentRegistryConfig{kStaleAfter}); }

MessageHeader header(const std::string& agent, TimestampNs sensor_ns) {
  MessageHeader h;
  h.agent_id = agent;
  h.sensor_stamp_ns = sensor_ns;
  h.receive_stamp_ns = sensor_ns;
  return h;
}

const StreamCounters& counters(const AgentRegistry& r, const std::string& agent, Stream s) {
  return r.agents().at(agent).streams[static_cast<std::size_t>(s)];
}

TEST(AgentRegistry, NewAgentAppearsWithItsFirstSample) {
  AgentRegistry registry = make_registry();
  EXPECT_TRUE(registry.agents().empty());
  EXPECT_EQ(registry.live_count(), 0u);

  const auto status = registry.observe(Stream::kDetections, header("cav1", 1'000 * kMs), "w1", 1'030 * kMs);
  EXPECT_TRUE(status) << status.to_string();

  ASSERT_EQ(registry.agents().size(), 1u);
  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_EQ(cav1.agent_id, "cav1");
  EXPECT_EQ(cav1.writer_ids, std::set<std::string>{"w1"});
  EXPECT_TRUE(cav1.lost_writers.empty());
  EXPECT_EQ(cav1.first_seen_ns, 1'030 * kMs);
  EXPECT_EQ(cav1.last_seen_ns, 1'030 * kMs);
  EXPECT_FALSE(cav1.stale);
  EXPECT_EQ(cav1.stale_transitions, 0u);
  EXPECT_EQ(cav1.returns, 0u);
  EXPECT_EQ(cav1.last_transport_delay_ns, 30 * kMs);
  const StreamCounters& det = counters(registry, "cav1", Stream::kDetections);
  EXPECT_EQ(det.accepted, 1u);
  EXPECT_EQ(det.out_of_order, 0u);
  EXPECT_EQ(det.duplicates, 0u);
  EXPECT_EQ(det.last_sensor_stamp_ns, 1'000 * kMs);
  EXPECT_EQ(registry.live_count(), 1u);
}

TEST(AgentRegistry, SecondAgentIsTrackedSeparately) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 100), "w1", 100));
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("rsu1", 100), "w2", 150));
  ASSERT_EQ(registry.agents().size(), 2u);
  EXPECT_EQ(registry.live_count(), 2u);
  EXPECT_EQ(registry.agents().at("rsu1").first_seen_ns, 150);
  EXPECT_EQ(counters(registry, "cav1", Stream::kDetections).accepted, 1u);
  EXPECT_EQ(counters(registry, "rsu1", Stream::kDetections).accepted, 1u);
}

TEST(AgentRegistry, DuplicateStampIsCountedAndRejectedAsOutOfOrder) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 100 * kMs), "w1", 110 * kMs));
  const auto dup = registry.observe(Stream::kDetections, header("cav1", 100 * kMs), "w1", 120 * kMs);
  EXPECT_FALSE(dup);
  EXPECT_EQ(dup.code(), StatusCode::kOutOfOrder);
  EXPECT_NE(dup.message().find("duplicate"), std::string::npos) << dup.message();
  const StreamCounters& det = counters(registry, "cav1", Stream::kDetections);
  EXPECT_EQ(det.accepted, 1u);
  EXPECT_EQ(det.duplicates, 1u);
  EXPECT_EQ(det.out_of_order, 0u);
  EXPECT_EQ(det.last_sensor_stamp_ns, 100 * kMs);
}

TEST(AgentRegistry, OlderStampIsCountedAndRejectedAsOutOfOrder) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 200 * kMs), "w1", 210 * kMs));
  const auto old = registry.observe(Stream::kEgoState, header("cav1", 100 * kMs), "w1", 220 * kMs);
  EXPECT_FALSE(old);
  EXPECT_EQ(old.code(), StatusCode::kOutOfOrder);
  EXPECT_NE(old.message().find("out-of-order"), std::string::npos) << old.message();
  const StreamCounters& ego = counters(registry, "cav1", Stream::kEgoState);
  EXPECT_EQ(ego.accepted, 1u);
  EXPECT_EQ(ego.out_of_order, 1u);
  EXPECT_EQ(ego.duplicates, 0u);
  EXPECT_EQ(ego.last_sensor_stamp_ns, 200 * kMs);  // the rejected stamp does not move it back

  // The next newer stamp is accepted again.
  EXPECT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 201 * kMs), "w1", 230 * kMs));
  EXPECT_EQ(counters(registry, "cav1", Stream::kEgoState).accepted, 2u);
}

TEST(AgentRegistry, FirstSampleWithStampZeroIsAccepted) {
  AgentRegistry registry = make_registry();
  EXPECT_TRUE(registry.observe(Stream::kStatus, header("cav1", 0), "w1", 5));
  EXPECT_EQ(registry.observe(Stream::kStatus, header("cav1", 0), "w1", 6).code(), StatusCode::kOutOfOrder);
  EXPECT_EQ(counters(registry, "cav1", Stream::kStatus).duplicates, 1u);
}

TEST(AgentRegistry, StreamsOfOneAgentAreOrderedIndependently) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 500), "wd", 500));
  // Older stamps on other streams are fine: each stream has its own order.
  EXPECT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 100), "we", 510));
  EXPECT_TRUE(registry.observe(Stream::kVehicleState, header("cav1", 500), "wv", 520));
  EXPECT_TRUE(registry.observe(Stream::kStatus, header("cav1", 1), "ws", 530));
  EXPECT_FALSE(registry.observe(Stream::kDetections, header("cav1", 400), "wd", 540));

  EXPECT_EQ(counters(registry, "cav1", Stream::kDetections).out_of_order, 1u);
  for (const Stream s : {Stream::kEgoState, Stream::kVehicleState, Stream::kStatus}) {
    EXPECT_EQ(counters(registry, "cav1", s).accepted, 1u) << cooptraj::fusion::to_string(s);
    EXPECT_EQ(counters(registry, "cav1", s).out_of_order, 0u) << cooptraj::fusion::to_string(s);
    EXPECT_EQ(counters(registry, "cav1", s).duplicates, 0u) << cooptraj::fusion::to_string(s);
  }
  EXPECT_EQ(registry.agents().at("cav1").writer_ids.size(), 4u);
}

TEST(AgentRegistry, SameStampFromDifferentAgentsIsNoDuplicate) {
  AgentRegistry registry = make_registry();
  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav1", 100), "w1", 100));
  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav2", 100), "w2", 100));
  EXPECT_EQ(counters(registry, "cav2", Stream::kDetections).duplicates, 0u);
}

TEST(AgentRegistry, EmptyAgentIdIsRejected) {
  AgentRegistry registry = make_registry();
  const auto status = registry.observe(Stream::kDetections, header("", 100), "w1", 100);
  EXPECT_FALSE(status);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(registry.agents().empty());
  EXPECT_EQ(registry.live_count(), 0u);
  // Nor does the writer become known: its liveliness changes are ignored.
  registry.writer_liveliness("w1", false, 200);
  EXPECT_TRUE(registry.agents().empty());
}

TEST(AgentRegistry, GoesStaleOnlyAfterMoreThanTheSilencePeriod) {
  AgentRegistry registry = make_registry();
  const TimestampNs last = 1'000 * kMs;
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", last), "w1", last));

  EXPECT_TRUE(registry.update(last + kStaleAfter - 1).empty());
  EXPECT_TRUE(registry.update(last + kStaleAfter).empty());  // exactly the period: still live
  EXPECT_FALSE(registry.agents().at("cav1").stale);

  const std::vector<std::string> newly = registry.update(last + kStaleAfter + 1);
  EXPECT_EQ(newly, std::vector<std::string>{"cav1"});
  EXPECT_TRUE(registry.agents().at("cav1").stale);
  EXPECT_EQ(registry.agents().at("cav1").stale_transitions, 1u);
  EXPECT_EQ(registry.live_count(), 0u);

  // Reported once, not at every later update.
  EXPECT_TRUE(registry.update(last + 10 * kStaleAfter).empty());
  EXPECT_EQ(registry.agents().at("cav1").stale_transitions, 1u);
}

TEST(AgentRegistry, SilenceCountsFromTheLastSampleOfAnyStream) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 0), "w1", 0));
  ASSERT_TRUE(registry.observe(Stream::kStatus, header("cav1", 400 * kMs), "w1", 400 * kMs));
  EXPECT_TRUE(registry.update(800 * kMs).empty());
  EXPECT_EQ(registry.update(901 * kMs), std::vector<std::string>{"cav1"});
}

TEST(AgentRegistry, OnlySilentAgentsGoStale) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 0), "w1", 0));
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav2", 0), "w2", 0));
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav2", 300 * kMs), "w2", 300 * kMs));
  EXPECT_EQ(registry.update(600 * kMs), std::vector<std::string>{"cav1"});
  EXPECT_FALSE(registry.agents().at("cav2").stale);
  EXPECT_EQ(registry.live_count(), 1u);
}

TEST(AgentRegistry, StaleAgentComesBackWithItsNextSample) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 0), "w1", 0));
  ASSERT_EQ(registry.update(kStaleAfter + 1).size(), 1u);

  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav1", 2 * kStaleAfter), "w1", 2 * kStaleAfter));
  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_FALSE(cav1.stale);
  EXPECT_EQ(cav1.returns, 1u);
  EXPECT_EQ(cav1.last_seen_ns, 2 * kStaleAfter);
  EXPECT_EQ(cav1.first_seen_ns, 0);
  EXPECT_EQ(registry.live_count(), 1u);

  // A second silence and return are counted again.
  EXPECT_EQ(registry.update(3 * kStaleAfter + 1).size(), 1u);
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 4 * kStaleAfter), "w1", 4 * kStaleAfter));
  EXPECT_EQ(registry.agents().at("cav1").stale_transitions, 2u);
  EXPECT_EQ(registry.agents().at("cav1").returns, 2u);
}

TEST(AgentRegistry, LosingEveryWriterMakesTheAgentStale) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "wd", 10));
  ASSERT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 10), "we", 10));

  registry.writer_liveliness("wd", false, 20);
  EXPECT_FALSE(registry.agents().at("cav1").stale);
  registry.writer_liveliness("we", false, 30);
  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_TRUE(cav1.stale);  // long before the silence period ran out
  EXPECT_EQ(cav1.stale_transitions, 1u);
  EXPECT_EQ(cav1.lost_writers, (std::set<std::string>{"wd", "we"}));
  EXPECT_EQ(registry.live_count(), 0u);
  // Already stale: the silence check does not report it a second time.
  EXPECT_TRUE(registry.update(10 + kStaleAfter + 1).empty());
  EXPECT_EQ(registry.agents().at("cav1").stale_transitions, 1u);
}

TEST(AgentRegistry, LosingOneOfTwoWritersKeepsTheAgentLive) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "wd", 10));
  ASSERT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 10), "we", 10));
  registry.writer_liveliness("wd", false, 20);
  EXPECT_FALSE(registry.agents().at("cav1").stale);
  EXPECT_EQ(registry.agents().at("cav1").lost_writers, std::set<std::string>{"wd"});
  EXPECT_EQ(registry.live_count(), 1u);
}

TEST(AgentRegistry, RegainedWriterIsNoLongerCountedAsLost) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "wd", 10));
  ASSERT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 10), "we", 10));
  registry.writer_liveliness("wd", false, 20);
  registry.writer_liveliness("wd", true, 25);
  registry.writer_liveliness("we", false, 30);
  EXPECT_FALSE(registry.agents().at("cav1").stale);
  EXPECT_EQ(registry.agents().at("cav1").lost_writers, std::set<std::string>{"we"});
}

TEST(AgentRegistry, AgentStaleByLivelinessReturnsWithItsNextSample) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "wd", 10));
  registry.writer_liveliness("wd", false, 20);
  ASSERT_TRUE(registry.agents().at("cav1").stale);
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 40), "wd", 40));
  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_FALSE(cav1.stale);
  EXPECT_EQ(cav1.returns, 1u);
  EXPECT_TRUE(cav1.lost_writers.empty());
}

TEST(AgentRegistry, UnknownWriterLivelinessIsIgnored) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "wd", 10));
  registry.writer_liveliness("never-sent", false, 20);
  registry.writer_liveliness("never-sent", true, 30);
  ASSERT_EQ(registry.agents().size(), 1u);
  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_FALSE(cav1.stale);
  EXPECT_TRUE(cav1.lost_writers.empty());
  EXPECT_EQ(cav1.writer_ids, std::set<std::string>{"wd"});
}

TEST(AgentRegistry, LivelinessOfOneAgentsWriterLeavesOtherAgentsAlone) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "w1", 10));
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav2", 10), "w2", 10));
  registry.writer_liveliness("w1", false, 20);
  EXPECT_TRUE(registry.agents().at("cav1").stale);
  EXPECT_FALSE(registry.agents().at("cav2").stale);
  EXPECT_TRUE(registry.agents().at("cav2").lost_writers.empty());
}

TEST(AgentRegistry, LateReceiveTimeDoesNotMoveLastSeenBack) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 10), "w1", 1'000));
  ASSERT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 10), "w1", 900));
  EXPECT_EQ(registry.agents().at("cav1").last_seen_ns, 1'000);
}

TEST(AgentRegistry, StreamNamesAreStable) {
  EXPECT_STREQ(cooptraj::fusion::to_string(Stream::kDetections), "detections");
  EXPECT_STREQ(cooptraj::fusion::to_string(Stream::kEgoState), "ego_state");
  EXPECT_STREQ(cooptraj::fusion::to_string(Stream::kVehicleState), "vehicle_state");
  EXPECT_STREQ(cooptraj::fusion::to_string(Stream::kStatus), "status");
}

TEST(AgentRegistry, KeepsTheNewestStatusOfEachAgent) {
  AgentRegistry registry = make_registry();
  cooptraj::AgentStatus status;
  status.header = header("cav1", 1'000 * kMs);
  status.clock_offset_ns = 2 * kMs;
  status.clock_offset_source = cooptraj::ClockOffsetSource::kGnss;
  EXPECT_TRUE(registry.observe_status(status, "w1", 1'001 * kMs));
  status.header.sensor_stamp_ns = 900 * kMs;  // older: dropped, the newest stays
  status.clock_offset_ns = 99 * kMs;
  EXPECT_EQ(registry.observe_status(status, "w1", 1'002 * kMs).code(), StatusCode::kOutOfOrder);
  const auto& kept = registry.agents().at("cav1").last_status;
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(kept->clock_offset_ns, 2 * kMs);
  EXPECT_EQ(kept->clock_offset_source, cooptraj::ClockOffsetSource::kGnss);
  EXPECT_EQ(counters(registry, "cav1", Stream::kStatus).accepted, 1u);
}

TEST(AgentRegistry, SecondWriterClaimingALiveAgentsIdIsRefusedAndFlagged) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 100 * kMs), "owner", 100 * kMs));
  // Another vehicle configured as cav1, its clock ahead: refused while the owner keeps sending.
  const auto impostor = registry.observe(Stream::kDetections, header("cav1", 900 * kMs), "twin", 150 * kMs);
  EXPECT_EQ(impostor.code(), StatusCode::kUnavailable) << impostor.to_string();
  EXPECT_NE(impostor.message().find("second writer"), std::string::npos) << impostor.message();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 200 * kMs), "owner", 200 * kMs));
  EXPECT_EQ(registry.observe(Stream::kDetections, header("cav1", 950 * kMs), "twin", 250 * kMs).code(),
            StatusCode::kUnavailable);

  const AgentRecord& cav1 = registry.agents().at("cav1");
  EXPECT_TRUE(cav1.id_conflict);
  EXPECT_EQ(cav1.writer_ids, std::set<std::string>{"owner"});
  const StreamCounters& det = counters(registry, "cav1", Stream::kDetections);
  EXPECT_EQ(det.accepted, 2u);
  EXPECT_EQ(det.other_writer, 2u);
  EXPECT_EQ(det.owner_changes, 0u);
  EXPECT_EQ(det.last_sensor_stamp_ns, 200 * kMs);
  // Each stream has its own owner: the agent's ego-state writer is another DDS writer.
  EXPECT_TRUE(registry.observe(Stream::kEgoState, header("cav1", 200 * kMs), "owner_ego", 260 * kMs));
}

TEST(AgentRegistry, RestartedAgentsNewWriterTakesOverOnceTheOldOneIsGone) {
  AgentRegistry registry = make_registry();
  ASSERT_TRUE(registry.observe(Stream::kDetections, header("cav1", 5'000 * kMs), "old", 100 * kMs));
  // Lost liveliness: the new writer takes over at once, even with earlier stamps (a reset clock).
  registry.writer_liveliness("old", false, 200 * kMs);
  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav1", 1'000 * kMs), "new", 210 * kMs));
  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav1", 1'100 * kMs), "new", 310 * kMs));
  // The old writer is now the outsider.
  EXPECT_EQ(registry.observe(Stream::kDetections, header("cav1", 6'000 * kMs), "old", 320 * kMs).code(),
            StatusCode::kUnavailable);
  // Silence longer than stale_after also hands the stream over, without any liveliness event.
  EXPECT_TRUE(registry.observe(Stream::kDetections, header("cav1", 2'000 * kMs), "third", 310 * kMs + kStaleAfter + 1));
  const StreamCounters& det = counters(registry, "cav1", Stream::kDetections);
  EXPECT_EQ(det.owner_changes, 2u);
  EXPECT_EQ(det.accepted, 4u);
  EXPECT_EQ(det.other_writer, 1u);
}

}  // namespace
