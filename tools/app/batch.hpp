#pragma once
/// @file batch.hpp
/// Offline batch processing of recorded drives, without DDS: the fusion
/// server's pipeline run as fast as the CPU allows over
///  - DDS recordings (`cooptraj-bag record`): the agents' DetectionArray and
///    EgoState samples, deserialised from their CDR;
///  - raw sensor recordings of agents: each agent's own configuration (pcap /
///    rosbag2 LiDAR, GNSS/INS logs, CAN logs), run through the edge agent's
///    detection offline (edge::process_agent_offline), agents in parallel.
/// Every message is ordered by the agent's receive stamp and the engine ticks
/// on the same data clock as the daemon with `run.clock: data` (watermark = the
/// slowest agent still sending), so the output table equals a live run's
/// within the differences of arrival timing (README: measured tolerance).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "fusion_server_app.hpp"

namespace cooptraj::fusion {

/// What a batch run reads.
struct BatchInputs {
  std::vector<std::filesystem::path> dds_bags;       ///< cooptraj-bag recordings
  std::vector<std::filesystem::path> agent_configs;  ///< edge agent configs (source.kind sensors)
  std::vector<std::string> agent_overrides;          ///< `--set` applied to every agent config
  std::size_t agent_threads = 0;                     ///< agents processed at once; 0 = all
};

/// One agent's messages, each stream in the agent's order.
struct AgentMessages {
  std::string agent_id;
  std::vector<DetectionArray> detections;
  std::vector<EgoState> ego_states;
};

/// Reads the DetectionArray and EgoState samples of a DDS recording (topics
/// of those types under any name), grouped by agent. Undecodable samples are
/// counted in `bad_samples` and skipped. Throws cooptraj::IoError naming the
/// bag when nothing of it is readable.
std::vector<AgentMessages> read_dds_recording(const std::filesystem::path& bag, std::uint64_t& bad_samples);

/// Runs the whole batch and writes the tables and summary.json like the
/// daemon (output.directory). Throws cooptraj::Error subclasses naming the
/// input for unreadable recordings or bad agent configurations.
int run_batch(const FusionServerConfig& config, const BatchInputs& inputs);

}  // namespace cooptraj::fusion
