#pragma once
/// @file fusion_server_app.hpp
/// The fusion server daemon. Threads:
///  - DDS listener threads convert samples and enqueue them (dds::Subscriber);
///  - the ingest thread (main) takes them, keeps the agent registry (liveliness,
///    stale agents, out-of-order and duplicate stamps) and hands frames on;
///  - the engine thread runs the fusion engine at the fixed cadence (time sync,
///    projection, late fusion, tracking, world model, output rows);
///  - the output thread writes the tables (CSV, JSON lines, rotated, flushed
///    per tick) and publishes TrackArray and the server's AgentStatus.
/// Stages are joined by bounded queues whose drops are counted.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cooptraj/app/app.hpp"
#include "cooptraj/dds/dds.hpp"
#include "cooptraj/engine/fusion_engine.hpp"
#include "cooptraj/engine/world_model_road.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"
#include "cooptraj/worldmodel/world_model.hpp"
#include "cooptraj/fusion/agent_registry.hpp"
#include "rotating_file.hpp"

namespace cooptraj::fusion {

struct OutputSection {
  std::filesystem::path directory = "out";  ///< the default relative to the working directory
  bool tracks_csv = true;                   ///< tracks.csv: the paper's output table
  bool tracks_jsonl = true;                 ///< tracks.jsonl: the same rows as JSON lines
  bool detections_csv = true;               ///< detections.csv: every received box in the map frame
  bool publish_tracks = true;               ///< TrackArray on cooptraj/tracks (reliable)
  std::uint64_t rotate_bytes = 0;           ///< start a new part at this size [bytes]; 0 = never
  DurationNs rotate_age_ns = 0;             ///< start a new part after this much data time [ns]; 0 = never
};
void bind(config::Node& node, OutputSection& section);

/// DDS QoS profile per endpoint of the server (`qos:`): sensor_stream | reliable | reliable_keep_all.
/// A reliable reader does not match a best-effort (sensor_stream) writer: readers as the agents write.
struct QosSection {
  std::string detections = "reliable";    ///< reader of cooptraj/detections
  std::string ego_state = "reliable";     ///< reader of cooptraj/ego_state
  std::string agent_status = "reliable";  ///< reader of cooptraj/agent_status and the server's own writer
  std::string tracks = "reliable";        ///< writer of cooptraj/tracks
};
void bind(config::Node& node, QosSection& section);

struct RunSection {
  DurationNs duration_ns = 0;         ///< stop after this long; 0 = until SIGINT/SIGTERM
  /// Stop once every agent seen went stale and this long passed with no data; 0 = never.
  DurationNs exit_when_idle_ns = 0;
  std::size_t queue_capacity = 1000;  ///< samples buffered per stage before the oldest is dropped
  /// live: ticks follow this machine's clock, receive time = arrival.
  /// data: ticks follow the agents' own receive stamps (replays faster than real time).
  enum class Clock : std::uint8_t { kLive, kData };
  Clock clock = Clock::kLive;         ///< live | data (kRunClockNames)
  DurationNs status_period_ns = kNsPerSecond;  ///< server AgentStatus period
  std::size_t conversion_threads = 2;  ///< threads for the per-agent conversion of each tick (1 = on the engine thread)
};
void bind(config::Node& node, RunSection& section);

/// The spellings of `run.clock`.
inline constexpr std::array<config::EnumName<RunSection::Clock>, 2> kRunClockNames{{
    {"live", RunSection::Clock::kLive},
    {"data", RunSection::Clock::kData},
}};

struct WorldSection {
  std::filesystem::path map;  ///< Lanelet2 OSM (.osm) or OpenDRIVE (.xodr) map, relative to the config file; empty = none
  bool lenient = false;       ///< load what is valid of a damaged OSM map, listing the problems
  /// OpenDRIVE: how the file's plane is placed in the map frame (map_placement).
  worldmodel::opendrive::Placement placement = worldmodel::opendrive::Placement::kAuto;
  double chord_tolerance_m = 0.02;  ///< OpenDRIVE: max lane border deviation of the lanelet bounds [m]
};
void bind(config::Node& node, WorldSection& section);

/// The live view (viz_server.hpp): a Foxglove WebSocket server and its browser page.
struct VizSection {
  int port = 0;                       ///< TCP port; 0 = no live view
  std::string address = "127.0.0.1";  ///< interface to listen on ("0.0.0.0" = every one)
};
void bind(config::Node& node, VizSection& section);

/// Whole configuration of fusion_server (see deploy/config/fusion_server.yaml).
struct FusionServerConfig {
  std::string id = "server";
  app::DdsSection dds;
  app::MapFrameSection map_frame;
  DurationNs stale_after_ns = kNsPerSecond;  ///< agents.stale_after
  engine::EngineConfig engine;
  WorldSection world;
  OutputSection output;
  VizSection viz;
  app::MetricsSection metrics;  ///< /healthz and /metrics (server_metrics.hpp)
  QosSection qos;
  RunSection run;
  log::LogConfig log;
};
void bind(config::Node& node, FusionServerConfig& config);

/// Runs until a stop signal, the configured duration, or idleness.
int run_fusion_server(const FusionServerConfig& config);

// ---- parts the daemon and the batch mode (batch.hpp) share ----------------

/// Counters of a run (atomics: the daemon's threads update them).
struct ServerCounters {
  std::atomic<std::uint64_t> engine_queue_drops{0};
  std::atomic<std::uint64_t> output_queue_drops{0};
  std::atomic<std::uint64_t> frames_rejected{0};
  std::atomic<std::uint64_t> ego_rejected{0};
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> rows{0};
  std::atomic<std::uint64_t> boxes_dropped{0};
  std::atomic<std::uint64_t> ticks_skipped{0};  ///< ticks jumped over when the clock leapt ahead
  std::atomic<std::int64_t> last_tick_latency_ns{0};  ///< wall time of the latest tick's processing
};

/// The engine catches up at most this many ticks after a clock jump (10 s at 10 Hz).
inline constexpr std::int64_t kMaxCatchUpTicks = 100;

/// How far past the newest data the last ticks run at the end of the data, so
/// that the frames still buffered for the latency budget are fused [ns].
[[nodiscard]] inline DurationNs flush_horizon_ns(const engine::EngineConfig& engine) {
  return engine.pipeline.sync.latency_budget_ns + engine.pipeline.sync.period_ns;
}

/// The world model and its road adapter, when a map is configured.
struct World {
  std::unique_ptr<worldmodel::WorldModel> model;
  std::unique_ptr<engine::WorldModelRoad> road;
};

/// Loads world.map; an empty World without a map.
/// Throws cooptraj::IoError naming the file when it cannot be read.
World load_world(const WorldSection& section, const geodesy::MapFrameConfig& frame, spdlog::logger& logger);

/// The map frame, the world model and the fusion engine of a run, built from
/// the configuration (per-agent conversion on run.conversion_threads).
struct ServerEngine {
  /// Throws cooptraj::IoError naming world.map when it cannot be read.
  ServerEngine(const FusionServerConfig& config, spdlog::logger& logger);
  geodesy::MapFrame map_frame;
  World world;
  engine::FusionEngine engine;  ///< refers to map_frame and world: declared after them
};

/// summary.json: per agent (streams, clock, flags) and totals of the run.
[[nodiscard]] nlohmann::json summary_json(const AgentRegistry& registry, const ServerCounters& counters,
                                          const std::vector<dds::ReaderStats>& reader_stats,
                                          const engine::FusionEngine& engine);

}  // namespace cooptraj::fusion
