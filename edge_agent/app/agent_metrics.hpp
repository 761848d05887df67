#pragma once
/// @file agent_metrics.hpp
/// What a sensor agent's /metrics and /healthz say (metrics.port): its
/// counters as Prometheus text (cooptraj_agent_*, labelled with the agent id),
/// and its health from how they moved over the last seconds.

#include <cstdint>
#include <string>

#include "agent_state.hpp"
#include "cooptraj/service/http_endpoint.hpp"

namespace cooptraj::edge {

/// The counters at one instant, copied from the atomics.
struct AgentCountersSnapshot {
  std::uint64_t lidar_packets = 0, lidar_bad_packets = 0, lidar_kernel_drops = 0, rotations = 0;
  std::uint64_t rotations_dropped_queue = 0, rotations_dropped_no_pose = 0, detections_published = 0;
  std::uint64_t publish_failures = 0, gnss_samples = 0, gnss_bad = 0, ego_published = 0, can_frames = 0;
  std::uint64_t can_bad = 0, vehicle_published = 0;
  double detect_seconds_total = 0;
  std::uint64_t rotation_queue_depth = 0;
};
[[nodiscard]] AgentCountersSnapshot snapshot(const AgentCounters& c, std::uint64_t rotation_queue_depth);

[[nodiscard]] std::string agent_metrics_text(const std::string& agent_id, const AgentCountersSnapshot& now);

/// Health from two snapshots `seconds` apart: not ok when a live LiDAR sent no
/// packet, or every rotation went for lack of a pose, in that time.
[[nodiscard]] service::Health agent_health(const AgentCountersSnapshot& before, const AgentCountersSnapshot& now,
                                           double seconds, bool lidar_live);

}  // namespace cooptraj::edge
