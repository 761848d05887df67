// A sensor agent's /metrics and /healthz (see agent_metrics.hpp).

#include "agent_metrics.hpp"

#include <cstdio>

#include "cooptraj/service/metrics_text.hpp"

namespace cooptraj::edge {

AgentCountersSnapshot snapshot(const AgentCounters& c, std::uint64_t rotation_queue_depth) {
  AgentCountersSnapshot s;
  s.lidar_packets = c.lidar_packets;
  s.lidar_bad_packets = c.lidar_bad_packets;
  s.lidar_kernel_drops = c.lidar_kernel_drops;
  s.rotations = c.rotations;
  s.rotations_dropped_queue = c.rotations_dropped_queue;
  s.rotations_dropped_no_pose = c.rotations_dropped_no_pose;
  s.detections_published = c.detections_published;
  s.publish_failures = c.publish_failures;
  s.gnss_samples = c.gnss_samples;
  s.gnss_bad = c.gnss_bad;
  s.ego_published = c.ego_published;
  s.can_frames = c.can_frames;
  s.can_bad = c.can_bad;
  s.vehicle_published = c.vehicle_published;
  s.detect_seconds_total = static_cast<double>(c.detect_ns_total.load()) * 1e-9;
  s.rotation_queue_depth = rotation_queue_depth;
  return s;
}

std::string agent_metrics_text(const std::string& agent_id, const AgentCountersSnapshot& s) {
  service::MetricsText m;
  const service::Labels agent{{"agent", agent_id}};
  const auto counter = [&](const char* name, const char* help, std::uint64_t v) {
    m.family(name, "counter", help);
    m.sample(agent, static_cast<double>(v));
  };
  counter("cooptraj_agent_lidar_packets_total", "Velodyne packets received", s.lidar_packets);
  counter("cooptraj_agent_lidar_bad_packets_total", "Velodyne packets rejected by the decoder", s.lidar_bad_packets);
  counter("cooptraj_agent_lidar_kernel_drops_total", "UDP datagrams the kernel dropped (socket buffer full)",
          s.lidar_kernel_drops);
  counter("cooptraj_agent_rotations_total", "LiDAR rotations assembled", s.rotations);
  m.family("cooptraj_agent_rotations_dropped_total", "counter", "Rotations not detected on, by reason");
  m.sample({{"agent", agent_id}, {"reason", "queue_full"}}, static_cast<double>(s.rotations_dropped_queue));
  m.sample({{"agent", agent_id}, {"reason", "no_pose"}}, static_cast<double>(s.rotations_dropped_no_pose));
  counter("cooptraj_agent_detections_published_total", "DetectionArray frames published", s.detections_published);
  counter("cooptraj_agent_publish_failures_total", "DDS writes that failed", s.publish_failures);
  counter("cooptraj_agent_gnss_samples_total", "GNSS/INS samples decoded", s.gnss_samples);
  counter("cooptraj_agent_gnss_bad_total", "GNSS/INS samples rejected (no fix, non-finite)", s.gnss_bad);
  counter("cooptraj_agent_ego_published_total", "EgoState samples published", s.ego_published);
  counter("cooptraj_agent_can_frames_total", "CAN frames received", s.can_frames);
  counter("cooptraj_agent_can_bad_total", "CAN frames that did not decode", s.can_bad);
  counter("cooptraj_agent_vehicle_published_total", "VehicleState samples published", s.vehicle_published);
  m.family("cooptraj_agent_detect_seconds_total", "counter", "Wall time spent in detection");
  m.sample(agent, s.detect_seconds_total);
  m.family("cooptraj_agent_rotation_queue_depth", "gauge", "Rotations waiting for the detection thread");
  m.sample(agent, static_cast<double>(s.rotation_queue_depth));
  return m.text();
}

service::Health agent_health(const AgentCountersSnapshot& before, const AgentCountersSnapshot& now, double seconds,
                             bool lidar_live) {
  char text[128];
  if (lidar_live && now.lidar_packets == before.lidar_packets) {
    std::snprintf(text, sizeof text, "no LiDAR packet in the last %.0f s", seconds);
    return {false, text};
  }
  const std::uint64_t rotations = now.rotations - before.rotations;
  if (rotations > 0 && now.rotations_dropped_no_pose - before.rotations_dropped_no_pose >= rotations) {
    std::snprintf(text, sizeof text, "every rotation of the last %.0f s dropped: no pose (GNSS/INS)", seconds);
    return {false, text};
  }
  return {};
}

}  // namespace cooptraj::edge
