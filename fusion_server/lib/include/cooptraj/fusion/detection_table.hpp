#pragma once
/// @file detection_table.hpp
/// The server's `detections.csv` (output.detections_csv): every received box
/// projected into the map frame, one CSV row per box, as it arrived, before
/// synchronisation and fusion. Each agent's boxes go from its LiDAR frame to
/// the map frame through the LiDAR pose it sent with the frame (T_map_lidar at
/// capture time). The live view's /detections channel shows the same boxes.

#include <string>
#include <vector>

#include "cooptraj/common/messages.hpp"

namespace cooptraj::fusion {

/// One box in the map frame.
struct MapDetection {
  TimestampNs sensor_stamp_ns = 0;
  std::string agent_id;
  std::uint32_t sequence_number = 0;
  std::uint32_t box_index = 0;
  DetectedBox box;  ///< map frame
};

/// The boxes of `detections` in the map frame. Boxes with a non-finite field
/// are dropped and counted in `dropped`.
std::vector<MapDetection> project_to_map(const DetectionArray& detections, std::size_t& dropped);

/// Header line of the detections CSV (no newline).
std::string detection_csv_header();
/// One CSV row (no newline): time_s,agent_id,sequence,box,x_m,y_m,z_m,length_m,
/// width_m,height_m,heading_deg,score,class,points. Heading is the map-frame
/// azimuth of the length axis in degrees, ENU (0 = east, counter-clockwise).
std::string detection_csv_row(const MapDetection& detection);

}  // namespace cooptraj::fusion
