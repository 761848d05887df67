#pragma once
/// @file viz_scene.hpp
/// What the live view shows, as Foxglove messages in JSON: tracks and
/// detections as `foxglove.SceneUpdate` cubes (with id labels), the lanelet
/// map as line strips, the channel list with JSON schemas, and the built-in
/// browser page that draws them on a canvas.

#include <map>
#include <string>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/fusion/detection_table.hpp"
#include "cooptraj/output/output_table.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"
#include "viz_server.hpp"

namespace cooptraj::fusion::viz {

/// Channel ids of the live view.
inline constexpr std::uint32_t kTracksChannel = 1;
inline constexpr std::uint32_t kDetectionsChannel = 2;
inline constexpr std::uint32_t kMapChannel = 3;
inline constexpr std::uint32_t kAgentsChannel = 4;
inline constexpr std::uint32_t kStatusChannel = 5;

/// An agent's latest pose in the map frame.
struct AgentPose {
  double x_m = 0, y_m = 0, z_m = 0;
  double yaw_rad = 0;  ///< map yaw
};

/// /tracks, /detections, /agents (foxglove.SceneUpdate), /map (latched) and /status (cooptraj.ServerStatus).
[[nodiscard]] std::vector<VizChannel> channels();

/// The tick's rows (the paper's table) as cubes in frame "map", replacing the previous tick's.
[[nodiscard]] std::string tracks_scene(const std::vector<output::OutputRow>& rows, TimestampNs stamp_ns);
/// Map-frame detection boxes since the last tick, as thin cubes.
[[nodiscard]] std::string detections_scene(const std::vector<MapDetection>& boxes, TimestampNs stamp_ns);
/// Each agent's pose as an arrow with its id.
[[nodiscard]] std::string agents_scene(const std::map<std::string, AgentPose>& agents, TimestampNs stamp_ns);
/// Every line string of the map as a line strip (road borders darker).
[[nodiscard]] std::string map_scene(const worldmodel::LaneletMap& map, TimestampNs stamp_ns);

/// The page served at "/": connects back with the Foxglove protocol and draws map and tracks.
[[nodiscard]] const std::string& page_html();

}  // namespace cooptraj::fusion::viz
