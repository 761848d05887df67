#pragma once
/// @file server_metrics.hpp
/// What the server's /metrics and /healthz say (metrics.port): a snapshot the
/// ingest thread takes about once a second, rendered as Prometheus text.
///
/// Metrics (all prefixed cooptraj_server_):
///  - frames_received_total{agent,stream}, out_of_order_total{agent,stream},
///    duplicates_total{agent,stream}: per agent and DDS stream, from the registry;
///  - frames_used_total{agent}, frames_rejected_total{agent,reason}: the
///    pipeline's verdict per agent (arrival checks and projection);
///  - agent_stale{agent}, agent_error{agent}: 1 when stale / every frame rejected;
///  - ticks_total, ticks_skipped_total, rows_total, tracks (rows of the latest
///    tick), tick_duration_seconds (histogram of the engine's tick work);
///  - queue_depth{queue}, queue_drops_total{queue} for the engine and output queues.
/// /healthz is 503 when the output failed, no tick ran for 5 s while agents
/// are live, or an agent's every frame is rejected; else 200.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cooptraj/fusion/agent_registry.hpp"
#include "cooptraj/pipeline/pipeline.hpp"
#include "cooptraj/service/http_endpoint.hpp"
#include "cooptraj/service/metrics_text.hpp"

namespace cooptraj::fusion {

/// One moment of the server, as the ingest thread sees it.
struct ServerSnapshot {
  std::map<std::string, AgentRecord> agents;         ///< the registry
  std::vector<pipeline::AgentReport> pipeline_agents;  ///< after the newest tick written
  std::uint64_t ticks = 0, ticks_skipped = 0, rows = 0, tracks = 0;
  std::uint64_t engine_queue_depth = 0, output_queue_depth = 0;
  std::uint64_t engine_queue_drops = 0, output_queue_drops = 0;
  service::HistogramSnapshot tick_durations;
  bool output_failed = false;
  double seconds_since_tick = 0;  ///< wall time since the last tick ran [s]
};

[[nodiscard]] std::string server_metrics_text(const ServerSnapshot& s);
[[nodiscard]] service::Health server_health(const ServerSnapshot& s);

}  // namespace cooptraj::fusion
