#pragma once
/// @file sensor_agent.hpp
/// The edge agent on real sensors (`source.kind: sensors`): LiDAR (pcap replay
/// or UDP), GNSS/INS (INS CSV, NovAtel, NMEA from file / pcap / UDP / TCP /
/// serial) or a fixed surveyed pose, and CAN (candump log or SocketCAN), run
/// through the detector and published over DDS.
///
/// Threads: one receive thread per source, one detection thread, and the
/// calling thread for the AgentStatus heartbeat. Rotations wait in a bounded
/// queue; when detection falls behind, whole rotations are dropped and
/// counted. Replays (pcap, files) share one timeline: the first stamp of the
/// recording maps to the start instant, and `source.speed` scales it
/// (0 = as fast as possible, lossless).

#include <filesystem>

#include "edge_agent_app.hpp"

namespace cooptraj::edge {

/// Runs the sensor agent until the replay ends (and linger passed) or a stop
/// signal. Throws cooptraj::Error subclasses naming the file or key for
/// start-up failures (missing recording, bad DBC, unknown signal, ...).
int run_sensor_agent(const EdgeAgentConfig& config, const std::filesystem::path& config_dir);

}  // namespace cooptraj::edge
