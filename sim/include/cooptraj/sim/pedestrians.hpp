#pragma once
/// @file pedestrians.hpp
/// People walking on the sidewalks of a road network. A map need not draw its
/// sidewalks (the Karlsruhe example draws a few walkway fragments, most maps
/// none), so they are found from the roads: beside the kerb side of every
/// rightmost lane (the right bound of a road lanelet without a right neighbour,
/// junction lanelets left out), `sidewalk_offset_m` beyond it, where a strip
/// 1.6 m wide lies clear of every road lanelet (0.5 m beyond the world model's
/// margin). The strips of consecutive lanelets join into paths; a path shorter
/// than 15 m is dropped. A pedestrian walks along one path at its own pace,
/// keeps to the right of its walking direction, stops now and then, and turns
/// round at a path's end; it never steps onto the road (crossings are not
/// modelled yet). Deterministic for a seed.

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/sim/scene.hpp"
#include "cooptraj/sim/traffic.hpp"
#include "cooptraj/worldmodel/junctions.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::sim {

/// A walking path: points about 1 m apart, map frame, with their arc length.
struct SidewalkPath {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> s_m;  ///< arc length at each point [m]
  [[nodiscard]] double length_m() const { return s_m.empty() ? 0.0 : s_m.back(); }
};

/// The sidewalk paths of a network (see the file comment); `offset_m` from the kerb line to a path [m].
[[nodiscard]] std::vector<SidewalkPath> find_sidewalks(const worldmodel::WorldModel& world,
                                                       const worldmodel::Junctions& junctions, double offset_m);

struct PedestrianSpec {
  int count = 0;
  double speed_mps = 1.35;        ///< mean walking speed (each draws its own, +-15 %) [m/s]
  double sidewalk_offset_m = 2.0; ///< kerb line to the middle of the walking strip [m]
};

/// One walker.
struct Pedestrian {
  ObjectId id = 0;
  std::size_t path = 0;
  double along_m = 0;        ///< arc length on its path [m]
  int direction = 1;         ///< +1 along the path's order, -1 against it
  double speed_mps = 0, desired_speed_mps = 1.35, accel_mps2 = 0;
  double keep_right_m = 0.35;  ///< right of its walking direction from the path [m]
  double pause_until_s = 0;    ///< standing until then [s]
  double height_m = 1.75;
  double x_m = 0, y_m = 0, yaw_rad = 0, yaw_rate_radps = 0, vx_mps = 0, vy_mps = 0;
};

class Pedestrians {
 public:
  /// Places `spec.count` walkers at random on the sidewalks (none when the network has none), with ids
  /// from `first_id` on. `world` must outlive this.
  Pedestrians(const worldmodel::WorldModel& world, const worldmodel::Junctions& junctions, const PedestrianSpec& spec,
              ObjectId first_id, std::uint64_t seed);

  /// Advances to `time_s + dt_s`.
  void step(double time_s, double dt_s);

  [[nodiscard]] const std::vector<SidewalkPath>& paths() const noexcept { return paths_; }
  [[nodiscard]] const std::vector<Pedestrian>& people() const noexcept { return people_; }
  /// Appends them as bodies (class pedestrian, 0.45 m deep, 0.6 m wide, on flat ground).
  void append_bodies(std::vector<Vehicle>& out) const;

 private:
  void place(Pedestrian& p) const;

  PedestrianSpec spec_;
  std::mt19937_64 rng_;
  std::vector<SidewalkPath> paths_;
  std::vector<Pedestrian> people_;
};

}  // namespace cooptraj::sim
