#pragma once
/// @file agent_registry.hpp
/// Which agents are on the domain, what they sent, and whether they are alive.
/// Pure: every call takes the current time; the app feeds it samples and DDS
/// liveliness events. An agent is stale when it sent nothing for
/// `stale_after_ns` or when all of its writers lost liveliness; it becomes
/// live again with its next sample.
///
/// One DDS writer owns each stream of an agent id: the first to send on it.
/// Another writer claiming the same id on that stream (a second vehicle
/// configured with the same id) is refused while the owner is alive, counted
/// and flagged; it takes the stream over once the owner lost liveliness or was
/// silent for `stale_after_ns` (an agent that restarted with new writers).

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::fusion {

/// The streams an agent publishes.
enum class Stream : std::uint8_t { kDetections = 0, kEgoState = 1, kVehicleState = 2, kStatus = 3 };
inline constexpr std::size_t kStreamCount = 4;
const char* to_string(Stream s) noexcept;

struct AgentRegistryConfig {
  DurationNs stale_after_ns = kNsPerSecond;  ///< silence after which an agent is stale [ns]
};

/// Per-stream counters of one agent.
struct StreamCounters {
  std::uint64_t accepted = 0;      ///< samples passed on
  std::uint64_t out_of_order = 0;  ///< sensor stamp older than the last accepted one (dropped)
  std::uint64_t duplicates = 0;    ///< same sensor stamp again (dropped)
  std::uint64_t other_writer = 0;  ///< from a writer other than the stream's live owner (dropped)
  std::uint32_t owner_changes = 0; ///< how often another writer took the stream over
  TimestampNs last_sensor_stamp_ns = 0;
  std::string owner_writer;        ///< the writer whose samples are accepted (empty: none yet)
  TimestampNs owner_last_ns = 0;   ///< receive time of the owner's latest sample
};

/// What the registry knows about one agent.
struct AgentRecord {
  std::string agent_id;
  std::set<std::string> writer_ids;   ///< DDS writers seen for this agent
  std::set<std::string> lost_writers; ///< of those, the ones whose liveliness is lost
  TimestampNs first_seen_ns = 0;      ///< receive time of the first sample
  TimestampNs last_seen_ns = 0;       ///< receive time of the latest sample
  bool stale = false;
  bool id_conflict = false;            ///< two live writers claimed this agent id on one stream
  std::uint32_t stale_transitions = 0; ///< how often it went stale
  std::uint32_t returns = 0;           ///< how often it came back after being stale
  StreamCounters streams[kStreamCount];
  /// Latest (receive - sensor) stamp difference [ns]: latency plus clock offset.
  DurationNs last_transport_delay_ns = 0;
  /// The agent's newest AgentStatus (its clock offset against GNSS time, health, counters).
  std::optional<AgentStatus> last_status;
};

class AgentRegistry {
 public:
  explicit AgentRegistry(AgentRegistryConfig config = {});

  /// Records a sample of `stream` from the header's agent, received at
  /// `receive_ns` through writer `writer_id`. Returns kOutOfOrder for a sensor
  /// stamp at or before the last accepted one of that stream, kUnavailable for
  /// a writer other than the stream's live owner (the caller drops both), and
  /// kInvalidArgument for an empty agent id.
  Status observe(Stream stream, const MessageHeader& header, const std::string& writer_id, TimestampNs receive_ns);
  /// observe() for an AgentStatus, which is also kept as the agent's last_status when accepted.
  Status observe_status(const AgentStatus& status, const std::string& writer_id, TimestampNs receive_ns);

  /// A DDS writer lost (alive = false) or regained liveliness.
  void writer_liveliness(const std::string& writer_id, bool alive, TimestampNs now_ns);

  /// Marks silent agents stale; returns the ids that became stale by this call.
  std::vector<std::string> update(TimestampNs now_ns);

  [[nodiscard]] const std::map<std::string, AgentRecord>& agents() const noexcept { return agents_; }
  /// Agents currently not stale.
  [[nodiscard]] std::size_t live_count() const noexcept;

 private:
  void mark_stale(AgentRecord& agent);

  AgentRegistryConfig config_;
  std::map<std::string, AgentRecord> agents_;
  std::map<std::string, std::string> agent_of_writer_;
};

}  // namespace cooptraj::fusion
