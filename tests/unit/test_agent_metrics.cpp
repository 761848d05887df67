// A sensor agent's /metrics text and /healthz verdict from counters set here.

#include <gtest/gtest.h>

#include <string>

#include "agent_metrics.hpp"

namespace cooptraj::edge {
namespace {

TEST(AgentMetrics, ReportsTheCountersLabelledWithTheAgent) {
  AgentCounters c;
  c.lidar_packets = 90423;
  c.rotations = 600;
  c.rotations_dropped_no_pose = 2;
  c.detections_published = 598;
  c.detect_ns_total = 1'500'000'000;
  const std::string t = agent_metrics_text("cav1", snapshot(c, 3));
  EXPECT_NE(t.find("cooptraj_agent_lidar_packets_total{agent=\"cav1\"} 90423\n"), std::string::npos) << t;
  EXPECT_NE(t.find("cooptraj_agent_rotations_dropped_total{agent=\"cav1\",reason=\"no_pose\"} 2\n"), std::string::npos)
      << t;
  EXPECT_NE(t.find("cooptraj_agent_detections_published_total{agent=\"cav1\"} 598\n"), std::string::npos) << t;
  EXPECT_NE(t.find("cooptraj_agent_detect_seconds_total{agent=\"cav1\"} 1.5\n"), std::string::npos) << t;
  EXPECT_NE(t.find("cooptraj_agent_rotation_queue_depth{agent=\"cav1\"} 3\n"), std::string::npos) << t;
}

TEST(AgentMetrics, HealthFailsWhenALiveLidarFallsSilentOrNoRotationFindsAPose) {
  AgentCountersSnapshot before, now;
  before.lidar_packets = now.lidar_packets = 1000;
  EXPECT_FALSE(agent_health(before, now, 5, /*lidar_live=*/true).ok);
  EXPECT_NE(agent_health(before, now, 5, true).text.find("no LiDAR packet in the last 5 s"), std::string::npos);
  EXPECT_TRUE(agent_health(before, now, 5, /*lidar_live=*/false).ok);  // a replay that ended
  now.lidar_packets = 8000;
  now.rotations = 50;
  now.rotations_dropped_no_pose = 50;
  EXPECT_NE(agent_health(before, now, 5, true).text.find("no pose"), std::string::npos);
  now.rotations_dropped_no_pose = 10;
  EXPECT_TRUE(agent_health(before, now, 5, true).ok);
}

}  // namespace
}  // namespace cooptraj::edge
