#pragma once
/// @file world.hpp
/// The simulated world around the traffic: the static off-road clutter, the
/// poses of the agents' bodies and sensors, the scene a sensor sees at one
/// instant and the ground-truth rows (truth_vehicles.csv, truth_agents.csv).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/sim/scenario.hpp"
#include "cooptraj/sim/scene.hpp"
#include "cooptraj/sim/traffic.hpp"
#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::sim {

/// A static clutter object and what it is.
struct ClutterObject {
  SceneBox box;
  std::string kind;  ///< "tree", "building", "sign_post", "barrier", "bin"
};

/// Places `spec.clutter` beside the road: beyond the shoulders, never on the
/// road, the ramp or its surroundings. Deterministic for `seed`.
[[nodiscard]] std::vector<ClutterObject> place_clutter(const ScenarioSpec& spec, const sim::FreewayGeometry& road,
                                                       std::uint64_t seed);

/// The pose of an agent's body (rear axle on the ground, x forward) at the
/// traffic model's current time, with its velocities.
struct AgentPose {
  RigidMotion T_map_base;     ///< body motion (time_ns filled by the caller)
  double speed_mps = 0;       ///< [m/s]
  double accel_mps2 = 0;      ///< along the body x axis [m/s^2]
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;  ///< map frame (yaw CCW from east) [rad]
};

/// Body pose of CAV `v` (rear axle = box centre moved back by kRearAxleBehindCentre of its length, on the ground).
[[nodiscard]] AgentPose cav_pose(const Vehicle& v);
/// Body pose of a roadside unit: fixed, on the ground at its surveyed point.
[[nodiscard]] AgentPose rsu_pose(const AgentSpec& rsu, const sim::FreewayGeometry& road, double ground_z_m);
/// The same on a road network: at (rsu_x_m, rsu_y_m), heading rsu_yaw_deg, both in the map frame.
[[nodiscard]] AgentPose rsu_pose(const AgentSpec& rsu, double ground_z_m);

/// The LiDAR's motion: T_map_lidar = T_map_base * T_base_lidar, velocity of
/// the sensor point (lever arm included).
[[nodiscard]] RigidMotion lidar_motion(const AgentPose& body, const Pose3D& T_base_lidar);

/// Everything at the traffic model's current time `time_ns`: vehicles (the
/// agents' own bodies included) and clutter; the ground plane through the
/// road at reference arc length `near_u_m` (where the sensor is).
[[nodiscard]] SceneSnapshot make_snapshot(const TrafficModel& traffic, const std::vector<ClutterObject>& clutter,
                                          TimestampNs time_ns, double near_u_m);
/// A cyclist as the LiDAR sees it, in parts with the body's id and motion: two wheels (0.38 of the
/// length across, 5 cm thick), the frame with the rider's legs, the handlebar across the whole width and
/// the rider's body over the saddle up to the full height; `body` is the whole box (the truth's).
void append_bicycle_and_rider(const SceneBox& body, std::vector<SceneBox>& out);
/// The same from any traffic's vehicles and a given ground plane; a cyclist in parts (append_bicycle_and_rider).
[[nodiscard]] SceneSnapshot make_snapshot(const std::vector<Vehicle>& vehicles, const std::vector<ClutterObject>& clutter,
                                          TimestampNs time_ns, const GroundPlane& ground);

/// One row of truth_vehicles.csv (see the README's ground-truth section).
struct TruthVehicleRow {
  ObjectId id = 0;
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0;  ///< box centre, map frame [m]
  double heading_deg = 0;            ///< map yaw CCW from east, (-180, 180] [deg]
  double speed_mps = 0, accel_mps2 = 0;
  double length_m = 0, width_m = 0, height_m = 0;
  worldmodel::Id lanelet_id = 0;     ///< 0 when off the map
  int lane_id = 0, total_lanes = 0;
  double s_m = 0, d_m = 0;           ///< lane-chain Frenet (world model definition), d positive right [m]
  std::string visible_by;            ///< "cav1:120;rsu:35" (agents with at least one return, in agent order)
  ObjectClass object_class = ObjectClass::kCar;
  std::string agent;                 ///< the agent this vehicle is, empty for surrounding traffic
  std::string ref_id;                ///< the reference CAV (the scenario's first CAV)
  double ref_x_m = 0, ref_y_m = 0;   ///< its position (rear axle) at this tick, map frame [m]
};

/// Fills the map-derived columns of `row` from the world model.
void fill_lane_columns(const worldmodel::WorldModel& world, TruthVehicleRow& row, double yaw_rad);

/// "id,time,x_m,...,visible_by,class,agent,ref_id,ref_x_m,ref_y_m" (no newline).
[[nodiscard]] std::string truth_vehicles_header();
[[nodiscard]] std::string truth_vehicles_csv(const TruthVehicleRow& row);

/// One row of truth_agents.csv.
struct TruthAgentRow {
  std::string agent;
  TimestampNs time_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0;  ///< body origin (rear axle on the ground; RSU: pole foot) [m]
  double roll_deg = 0, pitch_deg = 0, heading_deg = 0;  ///< map frame, heading CCW from east [deg]
  double speed_mps = 0;
  double clock_offset_s = 0;         ///< agent clock minus true time [s]
};
[[nodiscard]] std::string truth_agents_header();
[[nodiscard]] std::string truth_agents_csv(const TruthAgentRow& row);

/// Seconds with 6 decimals from nanoseconds ("1780333200.100000").
[[nodiscard]] std::string seconds_text(TimestampNs time_ns);

}  // namespace cooptraj::sim
