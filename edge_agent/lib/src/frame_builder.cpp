#include "cooptraj/edge/frame_builder.hpp"

#include <cmath>

namespace cooptraj::edge {

FrameBuilder::FrameBuilder(FrameBuilderConfig config, geodesy::MapFrame map_frame)
    : config_(std::move(config)), map_frame_(std::move(map_frame)), T_base_lidar_(make_pose(config_.lidar_mount)) {}

Result<FrameMessages> FrameBuilder::build(const ScriptedFrame& frame, TimestampNs sensor_stamp_ns,
                                          TimestampNs receive_stamp_ns) {
  const geodesy::GeoPoint fix{frame.ego.latitude_deg, frame.ego.longitude_deg, frame.ego.altitude_m};
  Result<Pose> T_map_base = map_frame_.body_pose_in_map(fix, frame.ego.roll, frame.ego.pitch, frame.ego.yaw);
  if (!T_map_base) return T_map_base.status();
  Result<geodesy::UtmPoint> utm = geodesy::try_to_utm(fix);
  if (!utm) return utm.status();

  MessageHeader header;
  header.agent_id = config_.agent_id;
  header.sensor_stamp_ns = sensor_stamp_ns;
  header.receive_stamp_ns = receive_stamp_ns;
  header.sequence_number = sequence_++;

  FrameMessages out;
  EgoState& ego = out.ego;
  ego.header = header;
  ego.header.frame_id = "map";
  ego.latitude_deg = fix.latitude_deg;
  ego.longitude_deg = fix.longitude_deg;
  ego.altitude_m = fix.altitude_m;
  ego.utm_x = utm->easting_m;
  ego.utm_y = utm->northing_m;
  ego.utm_z = utm->altitude_m;
  ego.utm_zone = utm->zone;
  ego.utm_north = utm->north;
  const Rpy rpy = rpy_from_rotation(T_map_base->rotation());
  ego.roll = rpy.roll;
  ego.pitch = rpy.pitch;
  ego.yaw = frame.ego.yaw;  // ENU yaw (messages.hpp); the map-frame yaw is in detections.sensor_pose
  ego.velocity_east = frame.ego.speed_mps * std::cos(frame.ego.yaw) * std::cos(frame.ego.pitch);
  ego.velocity_north = frame.ego.speed_mps * std::sin(frame.ego.yaw) * std::cos(frame.ego.pitch);
  ego.velocity_up = frame.ego.speed_mps * std::sin(frame.ego.pitch);
  ego.yaw_rate = frame.ego.yaw_rate;
  ego.fix_quality = config_.fix_quality;
  const double var = config_.position_sigma_m * config_.position_sigma_m;
  ego.position_covariance = {var, 0, 0, 0, var, 0, 0, 0, 4 * var};

  DetectionArray& det = out.detections;
  det.header = header;
  det.header.frame_id = config_.lidar_frame_id;
  det.sensor_pose = to_pose3d(*T_map_base * T_base_lidar_);
  det.boxes = frame.boxes;
  return out;
}

}  // namespace cooptraj::edge
