#pragma once
/// @file scenario.hpp
/// A simulated drive, as a scenario YAML file describes it: the road, the
/// traffic, the agents (CAVs and roadside units), the off-road clutter and the
/// sensor imperfections. Every field has a default; the built-in default
/// scenario (deploy/sim/scenarios/default.yaml) is the paper's experiment.
///
/// Frames: the map frame is local ENU at `origin` (x east, y north, z up) [m].
/// A vehicle's body frame is the paper's appendix frame: x forward, y left,
/// z up, origin at the centre of the rear axle on the ground.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/sim/scene.hpp"
#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::sim {

/// Geographic origin of the map frame.
struct OriginSpec {
  double latitude_deg = 34.0689;
  double longitude_deg = -118.4452;
  double altitude_m = 100.0;  ///< ellipsoidal height of the map origin [m]
};

/// The default road: 3.0 km of three-lane freeway (1.2 km straight, a 400 m
/// left curve of radius 800 m, 1.4 km straight) heading 17 deg north of east,
/// an on-ramp merging into the right lane 450-780 m from the start.
[[nodiscard]] sim::FreewaySpec default_freeway_spec();

/// The freeway (see freeway.hpp for the geometry) and its profile.
struct RoadSpec {
  /// A road network map (Lanelet2 .osm or OpenDRIVE .xodr, relative to the scenario file): when set, the
  /// traffic drives on it (`urban`) instead of on the generated freeway, and the freeway keys are unused.
  std::filesystem::path network;
  sim::FreewaySpec freeway = default_freeway_spec();  ///< lanes, widths, straights, curve, ramp
  double grade = 0.01;              ///< rise per metre along the road (uphill > 0) [m/m]
  double shoulder_width_m = 3.0;    ///< paved shoulder beyond each edge line [m]
};

/// A kind of surrounding vehicle; sizes are drawn uniformly in the ranges.
struct VehicleTypeSpec {
  std::string name = "car";
  ObjectClass object_class = ObjectClass::kCar;
  double weight = 1.0;                             ///< relative share of the traffic
  double length_min_m = 4.0, length_max_m = 5.0;   ///< [m]
  double width_min_m = 1.7, width_max_m = 1.9;     ///< [m]
  double height_min_m = 1.4, height_max_m = 1.6;   ///< [m]
  double max_accel_mps2 = 1.5;                     ///< IDM a [m/s^2]
  double comfortable_decel_mps2 = 2.0;             ///< IDM b [m/s^2]
  double desired_speed_factor = 1.0;               ///< scales the drawn desired speed (trucks drive slower)
};

/// Intelligent Driver Model and MOBIL lane-change parameters.
struct DriverSpec {
  double time_headway_s = 1.4;        ///< IDM T [s]
  double min_gap_m = 2.0;             ///< IDM s0 [m]
  double accel_exponent = 4.0;        ///< IDM delta
  double politeness = 0.3;            ///< MOBIL p
  double lane_change_threshold_mps2 = 0.2;  ///< MOBIL a_thr [m/s^2]
  double safe_decel_mps2 = 4.0;       ///< MOBIL b_safe [m/s^2]
  double keep_right_bias_mps2 = 0.05; ///< MOBIL bias towards the right lanes [m/s^2]
  double lane_change_duration_s = 4.0;  ///< lateral move from one lane centre to the next [s]
  double decision_interval_s = 1.0;   ///< how often a driver considers a lane change [s]
};

/// A vehicle that slows down for a while (a traffic disturbance).
struct SlowdownSpec {
  double at_s = 20;             ///< start, seconds into the run [s]
  double duration_s = 8;        ///< [s]
  double target_speed_mps = 15; ///< desired speed meanwhile [m/s]
  int lane = 1;                 ///< the vehicle nearest ahead of CAV1 in this lane at `at_s` slows down
  double ahead_m = 80;          ///< ... at least this far ahead of CAV1 [m]
};

/// The surrounding traffic.
struct TrafficSpec {
  int vehicles = 60;                          ///< vehicles on the main road at the start
  double window_behind_m = 400;               ///< they are placed from this far behind CAV1 ... [m]
  double window_ahead_m = 900;                ///< ... to this far ahead [m]
  double desired_speed_min_mps = 24;          ///< [m/s]
  double desired_speed_max_mps = 33;          ///< [m/s]
  double ramp_interval_s = 6;                 ///< one vehicle enters from the on-ramp this often (0 = none) [s]
  double ramp_speed_mps = 18;                 ///< its speed when it appears on the ramp [m/s]
  std::vector<VehicleTypeSpec> types;         ///< empty = cars, SUVs, vans, trucks (defaults)
  DriverSpec driver;
  std::vector<SlowdownSpec> slowdowns;        ///< empty = none
};

/// The traffic on a road network (road.network): see urban_traffic.hpp.
struct UrbanTrafficSpec {
  int vehicles = 40;                     ///< kept on the network (a vehicle leaving it is replaced)
  double desired_speed_mps = 13.9;       ///< mean desired speed (50 km/h) [m/s]
  double desired_speed_spread = 0.10;    ///< relative standard deviation of the desired speed
  double max_lateral_accel_mps2 = 2.0;   ///< in bends: v <= sqrt(a_lat / curvature) [m/s^2]
  double max_accel_mps2 = 1.5;           ///< IDM a [m/s^2]
  double comfortable_decel_mps2 = 2.0;   ///< IDM b [m/s^2]
  double time_headway_s = 1.2;           ///< IDM T [s]
  double min_gap_m = 2.0;                ///< IDM s0 [m]
  double spawn_gap_m = 20.0;             ///< free distance around a spawned vehicle [m]
  /// The map's traffic lights (Lanelet2 traffic_light regulatory elements) run fixed-time plans:
  /// each junction's heads in phases of green, amber and all-red, conflicting movements never
  /// green together. false: every junction is passed in arrival order.
  bool signals = true;
  double signal_green_s = 20.0;          ///< green per phase [s]
  double signal_amber_s = 3.0;           ///< amber after each green [s]
  double signal_all_red_s = 2.0;         ///< all heads red between phases (the junction clears) [s]
  /// Cyclists riding in the traffic (a vehicle of class cyclist, kept to the right of its lane), kept on the
  /// network like the vehicles; they count apart from `vehicles`.
  int cyclists = 6;
  double cyclist_speed_mps = 5.5;        ///< mean desired speed (20 km/h, +-15 %) [m/s]
  /// People walking on the sidewalks (pedestrians.hpp: found beside the kerb of every rightmost lane).
  int pedestrians = 24;
  double pedestrian_speed_mps = 1.35;    ///< mean walking speed (+-15 %) [m/s]
  double sidewalk_offset_m = 2.0;        ///< kerb line to the middle of a sidewalk [m]
  std::uint64_t seed = 1;                ///< the scenario's seed when run by cooptraj-sim
};

/// Where a LiDAR sits and how it behaves.
struct LidarSpec {
  Pose3D mount{.x = 1.2, .z = 1.9};  ///< T_base_lidar: in the body frame [m, rad] (an RSU: z = pole height)
  double rpm = 600;                    ///< [rev/min]
  double phase_ms = 0;                 ///< rotation start after each 100 ms of the agent clock [ms]
  double max_range_m = 200;            ///< [m]
  double range_noise_sigma_m = 0.03;   ///< [m]
  double drop_probability = 0.02;      ///< random ray drop
  double latency_ms = 2.0;             ///< packet arrival after its last firing (host clock) [ms]
  std::uint16_t udp_port = 2368;       ///< destination port (pcap and live)
};

/// A stretch of a drive [start_s, end_s), in seconds into the run.
struct IntervalSpec {
  double start_s = 0;  ///< [s]
  double end_s = 0;    ///< [s]
  [[nodiscard]] bool contains(double run_s) const noexcept { return run_s >= start_s && run_s < end_s; }
};

/// A multipath jump: the reported position is off by `offset` from `at_s` for
/// `duration_s`, with the receiver still claiming its usual accuracy.
struct MultipathJumpSpec {
  double at_s = 0;                           ///< start, seconds into the run [s]
  double duration_s = 1;                     ///< [s]
  double east_m = 0, north_m = 0, up_m = 0;  ///< offset of the reported position, map frame [m]
};

/// How an agent's GNSS/INS degrades (for mapping and fusion tests). Every part
/// is off by default, and then the output is that of an undegraded receiver.
struct GnssDegradationSpec {
  std::vector<IntervalSpec> outages;         ///< no GNSS/INS output at all in these intervals
  std::vector<IntervalSpec> rtk_float;       ///< RTK float (noise `rtk_float_sigma_m`, fix quality float) in these
  double rtk_float_sigma_m = 0.3;            ///< position noise while RTK float [m]
  std::vector<MultipathJumpSpec> multipath;  ///< position jumps the receiver does not report
  /// True when run second `run_s` lies in an outage.
  [[nodiscard]] bool in_outage(double run_s) const noexcept;
};

/// GNSS/INS output of an agent.
struct GnssSpec {
  enum class Format : std::uint8_t { kInsCsv, kNovatel, kNmea };
  Format format = Format::kInsCsv;
  double rate_hz = 50;                  ///< samples per second
  double position_sigma_m = 0.02;       ///< RTK fixed noise [m]
  double heading_sigma_deg = 0.1;       ///< [deg]
  double float_from_s = -1;             ///< degraded (RTK float) from this second of the run, < 0 = never [s]
  double float_until_s = -1;            ///< ... until this second [s]
  double float_position_sigma_m = 0.3;  ///< noise while degraded [m]
  GnssDegradationSpec degradation;      ///< outages, RTK float intervals, multipath jumps (default: none)
  std::uint16_t udp_port = 3001;        ///< live streaming port
};

/// CAN output of an agent.
struct CanSpec {
  bool enabled = true;
  std::filesystem::path dbc;      ///< DBC file, relative to the scenario file (empty = no CAN)
  std::filesystem::path mapping;  ///< signal mapping (vehicle_state + sim_can sections), relative to the scenario file
  std::string interface = "can0";
  double rate_hz = 50;        ///< frames of each message per second
  std::uint16_t udp_port = 0;  ///< --live: cannelloni datagrams to this port; 0 = none (can.log only)
};

/// One CAV or roadside unit.
struct AgentSpec {
  std::string id = "cav1";
  AgentKind kind = AgentKind::kCav;
  // CAV
  int lane = 2;                      ///< start lane (1 = leftmost)
  double start_u_m = 150;            ///< start along the road's reference line [m]
  double desired_speed_mps = 27;     ///< [m/s]
  double length_m = 4.7, width_m = 1.9, height_m = 1.5;  ///< body [m]
  std::string follow;                ///< agent id to follow (same lane, `follow_gap_m` behind); empty = drive freely
  double follow_gap_m = 40;          ///< [m]
  double follow_until_s = 1e9;       ///< follow until this second of the run, then drive freely [s]
  // RSU
  double rsu_u_m = 560;              ///< position along the reference line [m]
  double rsu_offset_m = 24;          ///< to the right of the reference line [m]
  double rsu_yaw_deg = 0;            ///< body yaw relative to the road direction (on a network: map heading) [deg]; the pole height is lidar.mount.z
  double rsu_x_m = 0, rsu_y_m = 0;   ///< on a road network (road.network): position in the map frame [m]
  worldmodel::Id start_lanelet = 0;  ///< CAV on a road network: the lanelet it starts on; 0 = any
  // both
  double clock_offset_ms = 0;        ///< agent clock minus true time [ms]
  LidarSpec lidar;
  GnssSpec gnss;
  CanSpec can;
};

/// Off-road objects a detector will mistake for vehicles.
struct ClutterSpec {
  int trees = 40;
  int buildings = 10;
  int sign_posts = 14;
  int barriers = 12;
  int bins = 8;
  double min_offset_m = 1.5;   ///< beyond the shoulder [m]
  double max_offset_m = 45;    ///< [m]
};

/// A whole scenario.
struct ScenarioSpec {
  std::string name = "default";
  std::uint64_t seed = 1;
  double duration_s = 60;                 ///< default run length [s]
  TimestampNs start_time_ns = 1'780'333'200'000'000'000;  ///< 2026-06-01T17:00:00Z
  double step_s = 0.01;                   ///< traffic integration step [s]
  OriginSpec origin;
  RoadSpec road;
  TrafficSpec traffic;
  UrbanTrafficSpec urban;                 ///< the traffic on road.network (its seed is the scenario's)
  std::vector<AgentSpec> agents;          ///< empty = cav1, cav2, rsu (defaults)
  ClutterSpec clutter;
};

/// The built-in vehicle types (car, SUV, van, truck).
[[nodiscard]] std::vector<VehicleTypeSpec> default_vehicle_types();
/// The default agents: CAV1 (INS CSV, Tesla DBC), CAV2 (NovAtel, Ford DBC)
/// following it 40 m behind, an RSU on a 5 m pole at the merge; their DBC and
/// mapping files (in deploy/sim) resolved against the scenario folder `base_dir`.
[[nodiscard]] std::vector<AgentSpec> default_agents(const std::filesystem::path& base_dir);

/// Reads a scenario file; relative DBC paths are resolved against its folder.
/// Throws ConfigError naming the file, line and key on any problem, including
/// inconsistent values (e.g. an agent following an unknown agent).
[[nodiscard]] ScenarioSpec load_scenario(const std::filesystem::path& path,
                                         const std::vector<std::string>& overrides = {});
/// The same from text (`source_name` in messages; relative paths against `base_dir`).
[[nodiscard]] ScenarioSpec parse_scenario(std::string_view yaml, std::string_view source_name,
                                          const std::filesystem::path& base_dir = {});

}  // namespace cooptraj::sim
