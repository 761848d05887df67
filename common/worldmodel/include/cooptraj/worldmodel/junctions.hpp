#pragma once
/// @file junctions.hpp
/// Where the lanes of a map meet: which successors a vehicle can drive into,
/// which lanelets cross, merge with or touch one another (the junction
/// lanelets), and the turn movements a trajectory makes through them (the
/// count per approach a traffic engineer asks for first). Used by the urban
/// traffic of the simulator and by `eval --map`, so both count alike.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::worldmodel {

/// Position and direction on a lanelet's centre line at arc length s (clamped to it).
struct CentrePoint {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double heading_rad = 0;  ///< of the centre-line segment there, map yaw
};
[[nodiscard]] CentrePoint centre_point(const LaneletGeometry& g, double s_m);

/// A turn through a junction, from the heading change between entering and leaving it.
enum class Turn { kStraight, kLeft, kRight, kUTurn };
[[nodiscard]] const char* turn_name(Turn turn) noexcept;
/// The turn of a heading change `delta_rad` (CCW positive, wrapped): within 30 deg straight, beyond 150 deg
/// a U-turn, else left or right.
[[nodiscard]] Turn classify_turn(double delta_rad) noexcept;

/// The junction structure of a world model's road lanelets.
class Junctions {
 public:
  /// Largest heading change where a lanelet joins its successor that a vehicle drives through [rad]:
  /// real maps link a lane's end to the opposite lane's start at some dead ends.
  static constexpr double kMaxJointTurnRad = 60.0 * 3.14159265358979323846 / 180.0;
  /// A centre line this close to another lanelet's outline conflicts with it [m]: a vehicle is wider
  /// than the line it follows, and hand-drawn lanelets that almost touch carry vehicles that do.
  static constexpr double kNearM = 0.5;
  /// Lanelet ends closer than this meet [m].
  static constexpr double kMeetM = 1.0;

  /// Analyses `world` (which must outlive this): every road lanelet against every other whose
  /// bounding box it touches.
  explicit Junctions(const WorldModel& world);

  /// Road successors joined at most kMaxJointTurnRad apart.
  [[nodiscard]] const std::vector<std::uint32_t>& drivable_successors(std::uint32_t lanelet) const {
    return drivable_successors_[lanelet];
  }
  /// The lanelets that cross, merge with or touch `lanelet` without a drivable joint or a fork between them.
  [[nodiscard]] const std::vector<std::uint32_t>& conflicts(std::uint32_t lanelet) const { return conflicts_[lanelet]; }
  /// A lanelet with conflicts: part of a junction.
  [[nodiscard]] bool is_junction(std::uint32_t lanelet) const { return !conflicts_[lanelet].empty(); }
  /// |heading change| where `from`'s centre line ends and `to`'s begins (over 2 m of each) [rad].
  [[nodiscard]] double joint_turn(std::uint32_t from, std::uint32_t to) const;
  /// The turn from the end of lanelet `approach` to the start of lanelet `exit`.
  [[nodiscard]] Turn turn(std::uint32_t approach, std::uint32_t exit) const;

 private:
  const WorldModel& world_;
  std::vector<std::vector<std::uint32_t>> drivable_successors_;
  std::vector<std::vector<std::uint32_t>> conflicts_;
};

/// One passage of a trajectory through a junction.
struct JunctionPassage {
  std::size_t first = 0, last = 0;  ///< the trajectory points on junction lanelets, [first, last]
  std::uint32_t approach = 0;       ///< lanelet index before the junction
  std::uint32_t exit = 0;           ///< lanelet index after it
  Turn turn = Turn::kStraight;
};

/// A trajectory point: map position and heading (NaN: unknown).
struct TrajectoryPoint {
  double x_m = 0, y_m = 0, heading_rad = 0;
};

/// The junction passages of one trajectory, in order: each maximal run of points on junction lanelets
/// between a point on a road lanelet outside junctions (the approach) and the next one (the exit). Points
/// off the road are passed over; a trajectory that begins or ends inside a junction has no passage there.
[[nodiscard]] std::vector<JunctionPassage> junction_passages(const WorldModel& world, const Junctions& junctions,
                                                             std::span<const TrajectoryPoint> points);

}  // namespace cooptraj::worldmodel
