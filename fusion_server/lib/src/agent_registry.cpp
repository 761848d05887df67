#include "cooptraj/fusion/agent_registry.hpp"

namespace cooptraj::fusion {

const char* to_string(Stream s) noexcept {
  switch (s) {
    case Stream::kDetections: return "detections";
    case Stream::kEgoState: return "ego_state";
    case Stream::kVehicleState: return "vehicle_state";
    case Stream::kStatus: return "status";
  }
  return "unknown";
}

AgentRegistry::AgentRegistry(AgentRegistryConfig config) : config_(config) {}

Status AgentRegistry::observe(Stream stream, const MessageHeader& header, const std::string& writer_id,
                              TimestampNs receive_ns) {
  if (header.agent_id.empty()) return {StatusCode::kInvalidArgument, "sample without agent id"};
  auto [it, inserted] = agents_.try_emplace(header.agent_id);
  AgentRecord& agent = it->second;
  if (inserted) {
    agent.agent_id = header.agent_id;
    agent.first_seen_ns = receive_ns;
  }
  StreamCounters& counters = agent.streams[static_cast<std::size_t>(stream)];
  bool new_owner = false;
  if (!writer_id.empty() && writer_id != counters.owner_writer) {
    const bool owner_gone = counters.owner_writer.empty() || agent.lost_writers.contains(counters.owner_writer) ||
                            receive_ns - counters.owner_last_ns > config_.stale_after_ns;
    if (!owner_gone) {
      ++counters.other_writer;
      agent.id_conflict = true;
      return {StatusCode::kUnavailable, std::string(to_string(stream)) + " of agent '" + header.agent_id +
                                            "' from a second writer while its first is alive (two agents with one id?)"};
    }
    if (!counters.owner_writer.empty()) ++counters.owner_changes;
    counters.owner_writer = writer_id;
    new_owner = true;
  }
  if (!writer_id.empty()) {
    counters.owner_last_ns = receive_ns;
    agent.writer_ids.insert(writer_id);
    agent.lost_writers.erase(writer_id);
    agent_of_writer_[writer_id] = header.agent_id;
  }
  agent.last_seen_ns = std::max(agent.last_seen_ns, receive_ns);
  if (agent.stale) {
    agent.stale = false;
    ++agent.returns;
  }

  // A new owner's clock starts its own sequence of stamps.
  const bool compare_stamps = counters.accepted > 0 && !new_owner;
  if (compare_stamps && header.sensor_stamp_ns == counters.last_sensor_stamp_ns) {
    ++counters.duplicates;
    return {StatusCode::kOutOfOrder, "duplicate " + std::string(to_string(stream)) + " stamp from " + header.agent_id};
  }
  if (compare_stamps && header.sensor_stamp_ns < counters.last_sensor_stamp_ns) {
    ++counters.out_of_order;
    return {StatusCode::kOutOfOrder,
            "out-of-order " + std::string(to_string(stream)) + " stamp from " + header.agent_id};
  }
  ++counters.accepted;
  counters.last_sensor_stamp_ns = header.sensor_stamp_ns;
  agent.last_transport_delay_ns = receive_ns - header.sensor_stamp_ns;
  return Status::ok();
}

Status AgentRegistry::observe_status(const AgentStatus& status, const std::string& writer_id, TimestampNs receive_ns) {
  Status s = observe(Stream::kStatus, status.header, writer_id, receive_ns);
  if (s) agents_.at(status.header.agent_id).last_status = status;
  return s;
}

void AgentRegistry::writer_liveliness(const std::string& writer_id, bool alive, TimestampNs /*now_ns*/) {
  auto w = agent_of_writer_.find(writer_id);
  if (w == agent_of_writer_.end()) return;  // a writer that never sent anything
  AgentRecord& agent = agents_.at(w->second);
  if (alive) {
    agent.lost_writers.erase(writer_id);
    return;
  }
  agent.lost_writers.insert(writer_id);
  if (!agent.stale && agent.lost_writers.size() == agent.writer_ids.size()) mark_stale(agent);
}

std::vector<std::string> AgentRegistry::update(TimestampNs now_ns) {
  std::vector<std::string> newly_stale;
  for (auto& [id, agent] : agents_) {
    if (!agent.stale && now_ns - agent.last_seen_ns > config_.stale_after_ns) {
      mark_stale(agent);
      newly_stale.push_back(id);
    }
  }
  return newly_stale;
}

std::size_t AgentRegistry::live_count() const noexcept {
  std::size_t n = 0;
  for (const auto& [id, agent] : agents_) n += agent.stale ? 0 : 1;
  return n;
}

void AgentRegistry::mark_stale(AgentRecord& agent) {
  agent.stale = true;
  ++agent.stale_transitions;
}

}  // namespace cooptraj::fusion
