#pragma once
/// @file road_frame_loader.hpp
/// The `--map` seam of `fusion_server postprocess`: a Lanelet2 map file to the
/// post-processing road frame, through the world model.

#include <filesystem>
#include <memory>
#include <optional>

#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/postprocess/road_frame.hpp"

namespace cooptraj::fusion {

/// Loads the map (Lanelet2 .osm or OpenDRIVE .xodr) into `frame` (the map frame the table was
/// written in; nullopt = the map's own frame) and returns its road frame (map
/// frame -> Frenet, lanelet, lane). Throws cooptraj::Error subclasses naming
/// the file when it cannot be read, parsed or projected.
std::unique_ptr<postprocess::RoadFrame> load_road_frame(const std::filesystem::path& map,
                                                        const std::optional<geodesy::MapFrameConfig>& frame = {});

}  // namespace cooptraj::fusion
