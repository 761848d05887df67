#pragma once
/// @file report_data.hpp
/// What the demo's HTML report shows that has to be computed, as one JSON
/// document (`fusion_server report-data`, read by tools/report/make_report.py,
/// which only draws): the map's layers in the map frame, the rows the world
/// model calls off the road, coverage by agent with `eval`'s matching, the
/// followed CAV's distance as the platform measured it, and the ID-switch
/// repair example with post-processing's own predictions.
///
/// Times in the document are seconds since the drive's start (`t0_s`);
/// positions are metres in the map frame. Each section is an object with its
/// data, or `{"note": "..."}` saying why it could not be made.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cooptraj/common/time.hpp"
#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/output/output_table.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::report {

/// An agent of the drive (the simulator's manifest).
struct AgentInfo {
  std::string id;
  std::string kind;                       ///< "cav" or "rsu"
  std::optional<std::uint64_t> vehicle_id;  ///< its id in the vehicle truth (CAVs)
};

/// A received detection in the map frame (the server's detections.csv).
struct DetectionPoint {
  TimestampNs time_ns = 0;
  std::string agent;
  double x_m = 0, y_m = 0;
};

/// An output table and the name it is shown under.
struct NamedTable {
  std::string name;  ///< e.g. "tracks.csv"
  std::vector<output::OutputRow> rows;
};

/// Everything the computation reads; absent inputs are nullopt / null.
struct ReportInputs {
  std::optional<TimestampNs> start_ns;  ///< the drive's start; else the earliest truth or track row
  double tick_s = 0.1;                  ///< truth tick [s]
  std::vector<AgentInfo> agents;
  const worldmodel::WorldModel* world = nullptr;  ///< the drive's map in the tables' map frame
  std::string map_name;
  /// Vehicle truth as `fusion_server eval` reads it (matching), and with each
  /// agent's LiDAR returns (coverage, which vehicle is which CAV).
  std::optional<std::vector<metrics::GroundTruthRow>> truth;
  std::optional<std::vector<metrics::TruthVehicleSample>> truth_vehicles;
  std::optional<std::vector<metrics::TruthAgentSample>> truth_agents;
  std::optional<NamedTable> fused;    ///< the server's table
  std::optional<NamedTable> refined;  ///< after post-processing
  std::optional<std::vector<DetectionPoint>> detections;
  nlohmann::json postprocess;         ///< postprocess --report JSON, null when absent
};

/// Settings; the defaults are `fusion_server eval`'s as the demo runs it.
struct ReportSettings {
  std::uint32_t min_points = 20;  ///< truth with fewer LiDAR returns from every agent is don't care
  double gate_m = 2.0;            ///< eval's centre gate [m]
  double window_s = 3.0;          ///< the repair example shows this much of each piece [s]
};

/// The report's data document (see the file comment).
[[nodiscard]] nlohmann::json report_data(const ReportInputs& inputs, const ReportSettings& settings = {});

}  // namespace cooptraj::report
