// The server's /metrics and /healthz (see server_metrics.hpp).

#include "server_metrics.hpp"

#include <cstdio>

namespace cooptraj::fusion {

namespace {

double d(std::uint64_t v) { return static_cast<double>(v); }

}  // namespace

std::string server_metrics_text(const ServerSnapshot& s) {
  service::MetricsText m;
  const auto per_stream = [&](const char* name, const char* help, std::uint64_t StreamCounters::*field) {
    m.family(name, "counter", help);
    for (const auto& [id, a] : s.agents) {
      for (std::size_t k = 0; k < kStreamCount; ++k) {
        m.sample({{"agent", id}, {"stream", to_string(static_cast<Stream>(k))}}, d(a.streams[k].*field));
      }
    }
  };
  per_stream("cooptraj_server_frames_received_total", "Samples accepted per agent and DDS stream",
             &StreamCounters::accepted);
  per_stream("cooptraj_server_out_of_order_total", "Samples dropped for a sensor stamp older than the last",
             &StreamCounters::out_of_order);
  per_stream("cooptraj_server_duplicates_total", "Samples dropped for a repeated sensor stamp",
             &StreamCounters::duplicates);
  m.family("cooptraj_server_agent_stale", "gauge", "1 while the agent is silent longer than agents.stale_after");
  for (const auto& [id, a] : s.agents) m.sample({{"agent", id}}, a.stale ? 1 : 0);

  m.family("cooptraj_server_frames_used_total", "counter", "Detection frames that reached the fusion, per agent");
  for (const auto& a : s.pipeline_agents) m.sample({{"agent", a.clock.agent_id}}, d(a.frames_used));
  m.family("cooptraj_server_frames_rejected_total", "counter", "Detection frames rejected, per agent and reason");
  for (const auto& a : s.pipeline_agents) {
    for (const auto& [reason, n] : a.frames_rejected_by_reason()) {
      m.sample({{"agent", a.clock.agent_id}, {"reason", reason}}, d(n));
    }
  }
  m.family("cooptraj_server_agent_error", "gauge", "1 when every frame of the agent was rejected");
  for (const auto& a : s.pipeline_agents) m.sample({{"agent", a.clock.agent_id}}, a.every_frame_rejected() ? 1 : 0);

  m.family("cooptraj_server_ticks_total", "counter", "Fusion ticks run");
  m.sample({}, d(s.ticks));
  m.family("cooptraj_server_ticks_skipped_total", "counter", "Ticks jumped over when the clock leapt ahead");
  m.sample({}, d(s.ticks_skipped));
  m.family("cooptraj_server_rows_total", "counter", "Rows of the output table written");
  m.sample({}, d(s.rows));
  m.family("cooptraj_server_tracks", "gauge", "Rows (tracked objects) of the latest tick");
  m.sample({}, d(s.tracks));
  m.histogram("cooptraj_server_tick_duration_seconds", "Wall time of the engine's work per tick", s.tick_durations);
  m.family("cooptraj_server_queue_depth", "gauge", "Items waiting in a stage queue");
  m.sample({{"queue", "engine"}}, d(s.engine_queue_depth));
  m.sample({{"queue", "output"}}, d(s.output_queue_depth));
  m.family("cooptraj_server_queue_drops_total", "counter", "Items dropped because a stage queue was full");
  m.sample({{"queue", "engine"}}, d(s.engine_queue_drops));
  m.sample({{"queue", "output"}}, d(s.output_queue_drops));
  return m.text();
}

service::Health server_health(const ServerSnapshot& s) {
  if (s.output_failed) return {false, "output failed (see the log)"};
  bool live = false;
  for (const auto& [id, a] : s.agents) live = live || !a.stale;
  if (live && s.seconds_since_tick > 5.0) {
    char text[64];
    std::snprintf(text, sizeof text, "no fusion tick for %.1f s while agents are live", s.seconds_since_tick);
    return {false, text};
  }
  std::string errors;
  for (const auto& a : s.pipeline_agents) {
    if (a.every_frame_rejected()) errors += (errors.empty() ? "" : ", ") + a.clock.agent_id;
  }
  if (!errors.empty()) return {false, "every frame rejected from " + errors};
  return {};
}

}  // namespace cooptraj::fusion
