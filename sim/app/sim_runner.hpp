#pragma once
/// @file sim_runner.hpp
/// The cooptraj-sim program: runs a scenario and writes what the sensors of
/// every agent emit (pcap, INS CSV / NovAtel / NMEA logs, candump logs), the
/// Lanelet2 map, the ground truth and a manifest; or streams the LiDAR and
/// GNSS packets over loopback UDP at real time (--live).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cooptraj::sim {

/// Command-line options.
struct SimOptions {
  std::filesystem::path scenario;         ///< scenario file ("default" resolved by the caller)
  double duration_s = 0;                  ///< <= 0: the scenario's
  std::optional<std::uint64_t> seed;      ///< unset: the scenario's
  std::filesystem::path out_dir;          ///< created if missing
  std::vector<std::string> overrides;     ///< "key.path=value" applied to the scenario
  bool live = false;                      ///< also stream LiDAR / GNSS over UDP at real time
  std::string live_host = "127.0.0.1";    ///< destination of the live streams
  /// --live: the drive starts this long after launch (the manifest and the map are written at once) [s]
  double live_delay_s = 0.3;
  int threads = 2;                        ///< LiDAR simulation threads (agents in parallel)
  bool quiet = false;                     ///< no progress lines
};

/// What a run did (also written to the manifest).
struct SimSummary {
  double simulated_s = 0;
  double wall_s = 0;
  std::uint64_t lidar_packets = 0;
  std::uint64_t truth_rows = 0;
  std::uint64_t ins_samples = 0;
  std::uint64_t can_frames = 0;
  std::uint64_t vehicles_seen = 0;   ///< distinct vehicles (cyclists included, pedestrians not) in the truth table
  std::uint64_t lane_changes = 0;
  std::uint64_t merges = 0;
  std::uint64_t junction_passages = 0;  ///< on a road network: vehicles through a junction
  std::uint64_t signal_heads = 0;       ///< on a road network: traffic lights running fixed-time plans
  std::uint64_t pedestrians = 0;        ///< on a road network: people on the sidewalks
  double sidewalk_m = 0;                ///< on a road network: length of the sidewalks they walk [m]
  std::uint64_t late_live_packets = 0;  ///< --live: packets sent more than 5 ms behind their schedule
};

/// Runs the simulation. Throws ConfigError / IoError naming the file on a bad
/// scenario or an output that cannot be written.
SimSummary run_simulation(const SimOptions& options);

}  // namespace cooptraj::sim
