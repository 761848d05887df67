#pragma once
/// @file frame_builder.hpp
/// Turns one frame of an agent (GNSS/INS fix + boxes in the LiDAR frame) into
/// the messages it publishes: EgoState and a DetectionArray carrying the LiDAR
/// pose in the map frame at capture time, T_map_lidar = T_map_base * T_base_lidar.

#include <string>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/edge/scripted_drive.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace cooptraj::edge {

/// Who the agent is and how its LiDAR is mounted.
struct FrameBuilderConfig {
  std::string agent_id = "cav1";
  std::string lidar_frame_id = "lidar";
  Pose3D lidar_mount;                    ///< T_base_lidar: LiDAR pose in the vehicle body frame [m, rad]
  double position_sigma_m = 0.02;        ///< reported GNSS position standard deviation [m]
  FixQuality fix_quality = FixQuality::kRtkFixed;
};

/// Messages of one frame.
struct FrameMessages {
  EgoState ego;
  DetectionArray detections;
};

/// Builds the messages of each frame; keeps the per-topic sequence counters.
class FrameBuilder {
 public:
  FrameBuilder(FrameBuilderConfig config, geodesy::MapFrame map_frame);

  /// Messages of `frame` captured at `sensor_stamp_ns` and finished at
  /// `receive_stamp_ns`. Fails (kOutOfRange) when the fix cannot be placed in
  /// the map frame (e.g. outside its UTM zone band).
  Result<FrameMessages> build(const ScriptedFrame& frame, TimestampNs sensor_stamp_ns,
                              TimestampNs receive_stamp_ns);

 private:
  FrameBuilderConfig config_;
  geodesy::MapFrame map_frame_;
  Pose T_base_lidar_;
  std::uint32_t sequence_ = 0;
};

}  // namespace cooptraj::edge
