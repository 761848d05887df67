// The server's /metrics text and /healthz verdict from a snapshot built here.

#include <gtest/gtest.h>

#include <string>

#include "server_metrics.hpp"

namespace cooptraj::fusion {
namespace {

ServerSnapshot snapshot() {
  ServerSnapshot s;
  AgentRecord cav1;
  cav1.agent_id = "cav1";
  cav1.streams[static_cast<std::size_t>(Stream::kDetections)].accepted = 600;
  cav1.streams[static_cast<std::size_t>(Stream::kDetections)].out_of_order = 2;
  s.agents["cav1"] = cav1;
  pipeline::AgentReport r;
  r.clock.agent_id = "cav1";
  r.clock.frames_received = 600;
  r.frames_used = 590;
  r.frames_rejected = 10;
  r.frames_rejected_by[0] = 10;
  s.pipeline_agents.push_back(r);
  s.ticks = 604;
  s.rows = 10951;
  s.tracks = 17;
  s.engine_queue_depth = 3;
  service::DurationHistogram h;
  h.observe(0.002);
  s.tick_durations = h.snapshot();
  return s;
}

bool has(const std::string& text, const std::string& line) { return text.find(line + "\n") != std::string::npos; }

TEST(ServerMetrics, ReportsFramesByAgentRejectionsTicksQueuesAndTracks) {
  const std::string t = server_metrics_text(snapshot());
  EXPECT_TRUE(has(t, "cooptraj_server_frames_received_total{agent=\"cav1\",stream=\"detections\"} 600")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_out_of_order_total{agent=\"cav1\",stream=\"detections\"} 2")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_frames_used_total{agent=\"cav1\"} 590")) << t;
  EXPECT_NE(t.find("cooptraj_server_frames_rejected_total{agent=\"cav1\",reason=\""), std::string::npos) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_agent_error{agent=\"cav1\"} 0")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_ticks_total 604")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_rows_total 10951")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_tracks 17")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_queue_depth{queue=\"engine\"} 3")) << t;
  EXPECT_TRUE(has(t, "cooptraj_server_tick_duration_seconds_count 1")) << t;
  EXPECT_TRUE(has(t, "# TYPE cooptraj_server_tick_duration_seconds histogram")) << t;
}

TEST(ServerMetrics, HealthFailsForAFailedOutputAStuckEngineOrAnAgentInError) {
  ServerSnapshot s = snapshot();
  EXPECT_TRUE(server_health(s).ok);
  s.seconds_since_tick = 7;
  EXPECT_FALSE(server_health(s).ok);
  EXPECT_NE(server_health(s).text.find("no fusion tick"), std::string::npos);
  s.agents["cav1"].stale = true;  // nobody live: an idle engine is fine
  EXPECT_TRUE(server_health(s).ok);
  s.pipeline_agents[0].frames_rejected = 600;
  EXPECT_FALSE(server_health(s).ok);
  EXPECT_NE(server_health(s).text.find("every frame rejected from cav1"), std::string::npos);
  s.output_failed = true;
  EXPECT_NE(server_health(s).text.find("output failed"), std::string::npos);
}

}  // namespace
}  // namespace cooptraj::fusion
