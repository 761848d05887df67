#pragma once
/// @file fusion_server_app.hpp
/// The fusion server daemon: discovers agents on the DDS domain, keeps the
/// agent registry (liveliness, stale agents, out-of-order and duplicate
/// stamps), projects every agent's boxes into the map frame and writes them.

#include <filesystem>
#include <string>

#include "cooptraj/app/app.hpp"
#include "cooptraj/fusion/agent_registry.hpp"

namespace cooptraj::fusion {

struct OutputSection {
  std::filesystem::path directory = "out";  ///< relative to the working directory
};

void bind(config::Node& node, OutputSection& section);

struct RunSection {
  DurationNs duration_ns = 0;         ///< stop after this long; 0 = until SIGINT/SIGTERM
  /// Stop once every agent seen went stale and this long passed with no data; 0 = never.
  DurationNs exit_when_idle_ns = 0;
  std::size_t queue_capacity = 1000;  ///< samples buffered per topic before the oldest is dropped
};

void bind(config::Node& node, RunSection& section);

/// Whole configuration of fusion_server (see deploy/config/fusion_server.yaml).
struct FusionServerConfig {
  std::string id = "server";
  app::DdsSection dds;
  app::MapFrameSection map_frame;
  DurationNs stale_after_ns = kNsPerSecond;  ///< agents.stale_after
  OutputSection output;
  RunSection run;
  log::LogConfig log;
};
void bind(config::Node& node, FusionServerConfig& config);

/// Runs until a stop signal, the configured duration, or idleness.
int run_fusion_server(const FusionServerConfig& config, const std::filesystem::path& config_dir);

}  // namespace cooptraj::fusion
