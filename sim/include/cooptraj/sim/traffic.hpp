#pragma once
/// @file traffic.hpp
/// Freeway traffic: car following with the Intelligent Driver Model (Treiber,
/// Hennecke, Helbing 2000), lane changes with MOBIL (Kesting, Treiber, Helbing
/// 2007), on-ramp merges, slow-downs, and the CAVs among them (CAV2 keeping a
/// set distance behind CAV1). Deterministic for a seed; time is a parameter.
///
/// Road coordinates: u = arc length along the road's reference line (its left
/// edge) [m], offset = lateral distance to the right of it [m]. A vehicle's
/// position is the centre of its box.

#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/sim/scenario.hpp"
#include "cooptraj/sim/freeway.hpp"

namespace cooptraj::sim {

/// One vehicle: its road state and its pose in the map frame.
struct Vehicle {
  ObjectId id = 0;
  std::string type = "car";     ///< VehicleTypeSpec::name, or "cav"
  ObjectClass object_class = ObjectClass::kCar;
  std::string agent_id;         ///< non-empty for a CAV
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;  ///< [m]
  Surface surface = Surface::kPaint;

  // Longitudinal (IDM)
  double u_m = 0;               ///< along the reference line (on the ramp entry: see ramp_s_m) [m]
  double speed_mps = 0;         ///< along the driving direction [m/s]
  double accel_mps2 = 0;        ///< [m/s^2]
  double desired_speed_mps = 30;
  double max_accel_mps2 = 1.5, comfortable_decel_mps2 = 2.0;

  // Lateral (lanes, MOBIL)
  int lane = 1;                 ///< lane it drives in or changes to (lanes + 1 = acceleration lane)
  double offset_m = 0;          ///< current offset right of the reference line [m]
  bool changing_lane = false;
  int from_lane = 0;            ///< lane being left while changing
  double lane_change_from_m = 0;    ///< offset at the start of the change [m]
  double lane_change_start_s = 0;   ///< [s]
  double next_decision_s = 0;       ///< [s]
  bool on_ramp_entry = false;   ///< on the ramp's entry lanelet (position from ramp_s_m)
  double ramp_s_m = 0;          ///< along the ramp centre while on the entry [m]

  // Disturbances
  double slowdown_until_s = -1;
  double slowdown_speed_mps = 0;

  // Map-frame pose of the box centre (updated every step)
  double x_m = 0, y_m = 0, z_m = 0;  ///< box centre [m]
  double yaw_rad = 0;                ///< map yaw, CCW from east [rad]
  double pitch_rad = 0;              ///< nose up > 0 [rad]
  double yaw_rate_radps = 0;         ///< [rad/s]
  double vx_mps = 0, vy_mps = 0, vz_mps = 0;  ///< map-frame velocity [m/s]
};

/// Counters of the traffic model.
struct TrafficStats {
  std::uint64_t spawned = 0;
  std::uint64_t removed = 0;
  std::uint64_t lane_changes = 0;
  std::uint64_t merges = 0;         ///< ramp vehicles that reached the main road
  std::uint64_t min_gap_violations = 0;  ///< steps where a gap fell below 0.5 m (should stay 0)
};

/// Fraction of a vehicle's length from its box centre back to its rear axle
/// (the body-frame origin of the paper's appendix).
inline constexpr double kRearAxleBehindCentre = 0.28;

/// The traffic on one freeway.
class TrafficModel {
 public:
  /// Places the agents and `spec.traffic.vehicles` vehicles around CAV1.
  /// @throws cooptraj::ConfigError when the scenario has no CAV or an agent
  ///   does not fit on the road.
  TrafficModel(const ScenarioSpec& spec, const sim::FreewayGeometry& road);

  /// Advances by `dt_s` [s].
  void step(double dt_s);

  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  [[nodiscard]] const std::vector<Vehicle>& vehicles() const noexcept { return vehicles_; }
  /// The CAV driven by agent `agent_id`; nullptr if none.
  [[nodiscard]] const Vehicle* agent(std::string_view agent_id) const;
  [[nodiscard]] const TrafficStats& stats() const noexcept { return stats_; }
  /// Ground height at reference arc length u [m].
  [[nodiscard]] double ground_z_m(double u_m) const noexcept;
  /// The road geometry.
  [[nodiscard]] const sim::FreewayGeometry& road() const noexcept { return road_; }

 private:
  struct Neighbours {
    const Vehicle* leader = nullptr;
    const Vehicle* follower = nullptr;
  };
  [[nodiscard]] Neighbours neighbours(int lane, double u_m, ObjectId self) const;
  [[nodiscard]] double gap_m(const Vehicle& rear, const Vehicle& front) const;
  [[nodiscard]] double idm_accel(const Vehicle& v, const Vehicle* leader, double gap_m) const;
  [[nodiscard]] double accel_in_lane(const Vehicle& v, int lane) const;
  [[nodiscard]] bool lane_exists(int lane, double u_m) const;
  [[nodiscard]] double lane_end_u_m(int lane) const;
  [[nodiscard]] double path_scale(double u_m, double offset_m) const;
  /// The follow instruction of a CAV that is following now; nullptr otherwise.
  [[nodiscard]] const AgentSpec* follow_spec(const Vehicle& v) const;
  [[nodiscard]] std::string_view followed_agent(const Vehicle& v) const;
  void consider_lane_change(Vehicle& v);
  void update_pose(Vehicle& v, double dt_s);
  void place_initial_traffic();
  void spawn_and_remove();
  Vehicle make_vehicle(double u_m, int lane);
  void start_slowdowns();
  [[nodiscard]] double uniform(double lo, double hi);

  ScenarioSpec spec_;
  sim::FreewayGeometry road_;
  std::mt19937_64 rng_;
  std::vector<Vehicle> vehicles_;
  std::vector<bool> slowdown_started_;
  double time_s_ = 0;
  double next_ramp_spawn_s_ = 0;
  ObjectId next_id_ = 1;
  TrafficStats stats_;
  std::string lead_agent_;  ///< the first CAV: traffic is kept around it
};

}  // namespace cooptraj::sim
