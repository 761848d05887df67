#pragma once
/// @file urban_traffic.hpp
/// Traffic on a road network from a map: vehicles routed over the lane graph
/// (a random turn at every branch), car following with the Intelligent Driver
/// Model along the route, speed kept to what each bend allows, and junctions
/// passed in the order the vehicles would arrive: the first vehicle before a
/// junction asks for its lanelets within braking distance and gets them when no
/// lanelet crossing, merging with or touching them is occupied, promised, or
/// asked for by a vehicle arriving earlier, and when its exit has room, so
/// queues form behind the stop line and never block the junction. Every passage
/// through a junction is recorded as a turn movement (approach, exit, left /
/// straight / right / U). Deterministic for a seed; time is a parameter.
///
/// Traffic lights: the approach lanelets that refer to one of the map's
/// traffic_light regulatory elements stop at their end while it shows red, or
/// amber to a vehicle that can still stop comfortably. The heads of a junction
/// (those within 60 m of each other) share one fixed-time plan: phases of
/// green, amber and all-red, found by colouring the heads so that two whose
/// passages cross, merge or touch never share a phase; each junction's plan
/// starts at an offset drawn from the seed. On green the arrival order still
/// decides between movements that conflict (a left turn against the oncoming
/// traffic).
///
/// Cyclists are vehicles of this traffic (class cyclist, 1.8 m long, at about
/// 20 km/h, 0.8 m right of their lane's centre line): they take the junctions
/// and lights like the others, and a vehicle behind one follows it. People walk
/// on the sidewalks (pedestrians.hpp).
///
/// Not modelled yet: lane changes (so nobody overtakes a cyclist), parked cars,
/// pedestrians crossing the road.

#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/sim/pedestrians.hpp"
#include "cooptraj/sim/scenario.hpp"
#include "cooptraj/sim/scene.hpp"
#include "cooptraj/sim/traffic.hpp"
#include "cooptraj/worldmodel/junctions.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::sim {

/// The turn kinds and their names, as junctions.hpp defines them.
using worldmodel::classify_turn;
using worldmodel::Turn;
using worldmodel::turn_name;

/// One passage through a junction.
struct TurnMovement {
  ObjectId vehicle = 0;
  double entered_s = 0, left_s = 0;  ///< simulation time [s]
  worldmodel::Id approach = 0;       ///< the lanelet it came from
  worldmodel::Id exit = 0;           ///< the lanelet it left into
  Turn turn = Turn::kStraight;
};

/// A CAV in the urban traffic: a vehicle like the others (routed at random,
/// yielding at junctions) that never leaves: at a dead end it stops.
struct UrbanAgentSpec {
  std::string id;
  double length_m = 4.7, width_m = 1.85, height_m = 1.5;  ///< [m]
  double desired_speed_mps = 13.9;
  worldmodel::Id start_lanelet = 0;  ///< 0: any road lanelet away from junctions
};

/// One vehicle of the urban traffic.
struct UrbanVehicle {
  ObjectId id = 0;
  std::string agent_id;  ///< non-empty for a CAV
  ObjectClass object_class = ObjectClass::kCar;
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;  ///< [m]
  double desired_speed_mps = 13.9;
  std::vector<std::uint32_t> route;  ///< lanelet indices; route[0] holds the box centre
  /// The lanelet before route[0] (its rear may still be on it); none: UINT32_MAX.
  std::uint32_t previous = 0xFFFFFFFFU;
  std::vector<std::uint32_t> behind;  ///< the last few lanelets passed, the latest last
  double s_m = 0;                     ///< along route[0]'s centre line [m]
  double speed_mps = 0, accel_mps2 = 0;
  double lateral_offset_m = 0;  ///< right of the centre line (a cyclist keeps right) [m]
  double x_m = 0, y_m = 0, yaw_rad = 0, yaw_rate_radps = 0;  ///< box centre, map frame
  double vx_mps = 0, vy_mps = 0;
  bool waiting = false;           ///< held at a junction's stop line or a signal this step
  double hold_gap_m = 0;          ///< while waiting: from its front to where it holds [m]
  bool waiting_for_room = false;  ///< held only because its exit is full
  // Junction bookkeeping
  double arrival_s = -1;  ///< predicted arrival at the stop line of the junction it asks for (-1: none) [s]
  std::vector<std::uint32_t> requested;  ///< the junction lanelets it asks for (in route order)
  std::vector<std::uint32_t> granted;    ///< the junction lanelets promised to it, until its rear leaves each
  std::uint32_t approach = 0xFFFFFFFFU;  ///< lanelet index it entered the junction it is in from
  double entry_yaw_rad = 0, entered_s = 0;
  bool in_junction = false;
};

/// What a signal head shows.
enum class SignalState : std::uint8_t { kGreen, kAmber, kRed };
[[nodiscard]] const char* signal_state_name(SignalState state) noexcept;

/// A signal head: one traffic_light regulatory element of the map and the
/// approach lanelets that refer to it (the stop line is each one's end).
struct UrbanSignal {
  worldmodel::Id regulatory_element = 0;
  std::vector<std::uint32_t> approaches;  ///< lanelet indices
  std::size_t plan = 0;                   ///< its junction's plan (index into signal_plans())
  std::size_t phase = 0;                  ///< its phase in that plan
};

/// A junction's fixed-time plan: `phases` x (green + amber + all-red), starting at `offset_s`.
struct SignalPlan {
  std::size_t phases = 1;
  double offset_s = 0;  ///< [s]
};

/// Counters.
struct UrbanTrafficStats {
  std::uint64_t spawned = 0;
  std::uint64_t unplaced = 0;  ///< of UrbanTrafficSpec::vehicles, found no free place at the start
  std::uint64_t unplaced_cyclists = 0;  ///< of UrbanTrafficSpec::cyclists, the same
  std::uint64_t removed = 0;   ///< reached a lanelet without successors
  std::uint64_t junction_passages = 0;
  std::uint64_t waits = 0;               ///< steps a vehicle was held at a stop line
  std::uint64_t min_gap_violations = 0;  ///< steps where a gap along a route fell below 0.5 m (should stay 0)
  std::uint64_t signal_waits = 0;        ///< steps a vehicle was held at a red or amber signal
  /// Vehicles that entered a junction past a head red for longer than the all-red time (should stay 0:
  /// one let in on green or amber clears the stop line by then).
  std::uint64_t red_entries = 0;
};

class UrbanTraffic {
 public:
  /// Places `spec.vehicles` vehicles on the road lanelets of `world` (which
  /// must outlive this). Throws ConfigError when the map has no road lanelet
  /// with a successor.
  UrbanTraffic(const worldmodel::WorldModel& world, const UrbanTrafficSpec& spec,
               const std::vector<UrbanAgentSpec>& agents = {});

  /// Advances by `dt_s`.
  void step(double dt_s);

  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  [[nodiscard]] const std::vector<UrbanVehicle>& vehicles() const noexcept { return vehicles_; }
  [[nodiscard]] const std::vector<TurnMovement>& movements() const noexcept { return movements_; }
  [[nodiscard]] const UrbanTrafficStats& stats() const noexcept { return stats_; }
  /// The map's junction structure (which lanelets cross, merge or touch).
  [[nodiscard]] const worldmodel::Junctions& junctions() const noexcept { return junctions_; }
  [[nodiscard]] bool is_junction(std::uint32_t lanelet) const { return junctions_.is_junction(lanelet); }
  [[nodiscard]] const std::vector<std::uint32_t>& conflicts(std::uint32_t lanelet) const {
    return junctions_.conflicts(lanelet);
  }
  /// The people on the sidewalks.
  [[nodiscard]] const Pedestrians& pedestrians() const noexcept { return *pedestrians_; }
  /// The vehicles (cyclists included) and then the pedestrians as the freeway model's Vehicle (pose, size,
  /// class, agent), on flat ground (z = 0), for the sensors and the truth; updated by every step.
  [[nodiscard]] const std::vector<Vehicle>& bodies() const noexcept { return bodies_; }
  /// The agent's vehicle, or nullptr.
  [[nodiscard]] const Vehicle* agent(const std::string& id) const;

  /// The signal heads (none when UrbanTrafficSpec::signals is off or the map has no traffic light).
  [[nodiscard]] const std::vector<UrbanSignal>& signals() const noexcept { return signals_; }
  [[nodiscard]] const std::vector<SignalPlan>& signal_plans() const noexcept { return plans_; }
  /// What head `signal` shows at simulation time `time_s`; `since_s`: for how long it has shown it.
  [[nodiscard]] SignalState signal_state(std::size_t signal, double time_s, double* since_s = nullptr) const;
  /// The head at the end of lanelet `lanelet` (index), or -1.
  [[nodiscard]] int signal_at(std::uint32_t lanelet) const { return signal_at_[lanelet]; }

 private:
  /// Places a new vehicle (an agent's when `agent` is given; else a car or truck, or a cyclist for
  /// `kind` kCyclist); false when no free place was found.
  bool spawn(ObjectId id, const UrbanAgentSpec* agent = nullptr, ObjectClass kind = ObjectClass::kCar);
  void update_bodies();
  void extend_route(UrbanVehicle& v);
  /// Distance along v's route to the box rear of the nearest vehicle ahead, and that vehicle's speed.
  [[nodiscard]] std::pair<double, double> leader(const UrbanVehicle& v, double horizon_m) const;
  /// Largest speed v may have now so it can slow to every bend's limit within the lookahead [m/s].
  [[nodiscard]] double bend_speed(const UrbanVehicle& v) const;
  /// The junction lanelets v's route enters next (contiguous), or empty; and the distance to their start.
  [[nodiscard]] std::vector<std::uint32_t> junction_ahead(const UrbanVehicle& v, double& distance_m) const;
  enum class Entry { kFree, kConflict, kNoRoom };
  /// Whether v may enter the passage it asks for; `before`: the vehicles decided before it this step.
  [[nodiscard]] Entry may_enter(const UrbanVehicle& v, std::span<const std::size_t> before) const;
  /// A point on v's centre path `along_m` from the start of route[0] (negative: on the lanelets passed).
  [[nodiscard]] Eigen::Vector2d route_point(const UrbanVehicle& v, double along_m) const;
  void place(UrbanVehicle& v) const;
  /// Finds the heads, their junctions and phases (UrbanTrafficSpec::signals).
  void build_signals();
  /// The junction lanelets a vehicle may drive through past the stop line of a head on `approach`.
  [[nodiscard]] std::vector<std::uint32_t> passages_from(std::uint32_t approach) const;
  /// The next head on v's route whose stop line its front has not passed, or -1; `stop_gap_m`: from
  /// its front to that stop line (a head's lanelet's end, or where the junction it lies in begins).
  [[nodiscard]] int signal_ahead(const UrbanVehicle& v, double& stop_gap_m) const;
  [[nodiscard]] double length_of(std::uint32_t lanelet) const { return world_.lanelet_length_m(lanelet); }

  const worldmodel::WorldModel& world_;
  worldmodel::Junctions junctions_;
  UrbanTrafficSpec spec_;
  std::mt19937_64 rng_;
  std::vector<std::uint32_t> roads_;            ///< road lanelets with a drivable successor
  std::vector<std::uint32_t> entries_;          ///< those no lanelet drives into (spawn first here)
  std::vector<std::vector<double>> curvature_;  ///< per lanelet, every metre of its centre line [1/m]
  std::vector<UrbanVehicle> vehicles_;
  std::vector<Vehicle> bodies_;
  std::vector<TurnMovement> movements_;
  std::vector<UrbanSignal> signals_;
  std::vector<SignalPlan> plans_;
  std::vector<int> signal_at_;  ///< per lanelet: the head at its end, or -1
  UrbanTrafficStats stats_;
  std::optional<Pedestrians> pedestrians_;  ///< set by the constructor, after the vehicles (their ids follow)
  std::size_t placed_ = 0;  ///< vehicles (agents included) kept on the network: those placed at the start
  std::size_t cyclists_placed_ = 0;  ///< of those, cyclists
  ObjectId next_id_ = 1;
  double time_s_ = 0;
};

}  // namespace cooptraj::sim
