#pragma once
/// @file agent_outputs.hpp
/// Where the sensor agent's messages go: its DDS writers (the edge agent) or
/// memory (offline processing of a recording, e.g. cooptraj-tools batch).

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sensor_agent.hpp"

namespace cooptraj::edge {

/// The agent's DDS writers (detections, ego state, vehicle state, status, camera
/// images with a camera section) on the participant of `config.dds`. Create it
/// after every source opened: errors before anything is published.
std::unique_ptr<AgentOutput> make_dds_output(const EdgeAgentConfig& config);

/// Collects what an offline run publishes.
class MemoryAgentOutput final : public AgentOutput {
 public:
  explicit MemoryAgentOutput(std::string agent_id) { recording_.agent_id = std::move(agent_id); }
  Status detections(const DetectionArray& m, TimestampNs) override { return keep(recording_.detections, m); }
  Status ego_state(const EgoState& m, TimestampNs) override { return keep(recording_.ego_states, m); }
  Status vehicle_state(const VehicleState& m, TimestampNs) override { return keep(recording_.vehicle_states, m); }
  Status status(const AgentStatus&, TimestampNs) override { return Status::ok(); }
  Status image(const CompressedImage&, TimestampNs) override { return Status::ok(); }
  [[nodiscard]] std::size_t matched_readers() const override { return 1; }
  [[nodiscard]] std::string describe() const override { return "memory (offline)"; }
  AgentRecording take() {
    std::lock_guard lock(mutex_);
    return std::move(recording_);
  }

 private:
  template <typename T>
  Status keep(std::vector<T>& to, const T& message) {
    std::lock_guard lock(mutex_);
    to.push_back(message);
    return Status::ok();
  }
  std::mutex mutex_;
  AgentRecording recording_;
};

}  // namespace cooptraj::edge
