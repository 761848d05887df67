#pragma once
/// @file world_model.hpp
/// The world model: topology, a spatial index and per-point lane queries on a
/// LaneletMap, in the map frame. Pure, immutable after construction and safe
/// to query from several threads.
///
/// Definitions (the paper's appendix "Frenet coordinate definition": x_f
/// forward along the road, y_f lateral, positive to the RIGHT):
///  - centerline of a lanelet: the file's centerline if present, else the
///    midpoints of the two bounds sampled at the union of their vertices'
///    normalised arc lengths;
///  - per-lanelet Frenet (CARMA's trackPos): the point is projected onto the
///    closest centerline segment; s = centerline length before that segment +
///    the projection along it, d = distance to the segment, negative when the
///    point lies left of it (cross product). Before the first / after the last
///    segment the end segments are extended (s < 0 or s > length);
///  - lane chain: a maximal sequence of road lanelets where each is the only
///    successor of the one before and that one its only predecessor; the
///    lane-chain s (LaneQuery::s_m) is the per-lanelet s plus the centerline
///    length of the chain before the lanelet, so s is continuous for a vehicle
///    driving a lane; a FrenetRoute does the same along any successor chain;
///  - successor: B follows A when A's left and right bounds end at the points
///    where B's bounds start (same point ids, as in Lanelet2);
///  - left neighbour (same direction): B's right bound is A's left bound
///    (same line string, same direction); opposite-direction left neighbour:
///    B's left bound is A's left bound, traversed the other way;
///  - lane id (1-based) = 1 + number of same-direction left neighbours reachable
///    by repeatedly stepping left: 1 = leftmost lane in the driving direction;
///    total lanes = left ones + 1 + right ones. Only road lanelets count.
///    In the paper's lanelet figure the SV in lanelet 4 is in lane 2 of the
///    road: the second lane counted from the left in its driving direction.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::worldmodel {

/// Configuration of the world model.
struct WorldModelConfig {
  /// A point this close to a road lanelet (outside it) still counts as on
  /// the road [m]; the paper drops misdetected off-road objects with it.
  double on_road_margin_m = 0.5;
  /// Side of a spatial index cell [m]; grown automatically so the grid stays
  /// below max_grid_cells.
  double grid_cell_m = 4.0;
  std::size_t max_grid_cells = std::size_t{1} << 22;
  /// Lanelets whose heading at the point differs from the query heading by
  /// more than this lose against ones that do not, when several contain it [rad].
  double heading_tolerance_rad = 0.7853981633974483;  // 45 deg
  /// Lanelet subtypes that are road for vehicles (lanelets without subtype are road).
  std::vector<std::string> road_subtypes = {"road", "highway", "play_street", "bus_lane",
                                            "emergency_lane", "exit"};
  /// Cost of a lane change in the routing graph [m] (a successor costs its length).
  double lane_change_cost_m = 20.0;
};

/// Answer of a point query.
struct LaneQuery {
  bool on_road = false;        ///< inside a road lanelet, or within on_road_margin_m of one
  bool inside = false;         ///< inside a road lanelet (no margin)
  Id lanelet_id = kInvalidId;  ///< the lanelet the point belongs to; kInvalidId when off road
  std::uint32_t lanelet_index = 0;  ///< index into LaneletMap::lanelets (valid when lanelet_id != 0)
  int lane_id = 0;             ///< 1 = leftmost lane in the driving direction; 0 when off road
  int total_lanes = 0;         ///< lanes side by side at this lanelet; 0 when off road
  std::uint32_t lane_chain = 0;  ///< index of the lane chain (see lane_chains())
  double s_m = std::numeric_limits<double>::quiet_NaN();  ///< downtrack along the lane chain [m]
  double d_m = std::numeric_limits<double>::quiet_NaN();  ///< crosstrack, positive right [m]
  double s_lanelet_m = std::numeric_limits<double>::quiet_NaN();  ///< downtrack from the lanelet start [m]
  double distance_to_road_m = std::numeric_limits<double>::infinity();  ///< 0 inside; inf beyond the margin
  double lanelet_heading_rad = std::numeric_limits<double>::quiet_NaN();  ///< centerline direction there, map yaw
};

/// Frenet coordinates of a point on a lanelet or a route.
struct FrenetPoint {
  double s_m = std::numeric_limits<double>::quiet_NaN();  ///< downtrack [m]
  double d_m = std::numeric_limits<double>::quiet_NaN();  ///< crosstrack, positive right [m]
  double heading_rad = std::numeric_limits<double>::quiet_NaN();  ///< centerline direction at the foot point
  Id lanelet_id = kInvalidId;  ///< lanelet whose centerline the point was projected on
};

/// A chain of consecutive lanelets (each a successor of the one before) with a
/// continuous downtrack. Built by WorldModel::make_route / lane_route.
struct FrenetRoute {
  std::vector<std::uint32_t> lanelets;  ///< lanelet indices, in driving order
  std::vector<double> start_s_m;        ///< route s at each lanelet's start [m]
  double length_m = 0;                  ///< total centerline length [m]
};

/// Relative Frenet position of a surrounding vehicle (SV) with respect to the
/// reference CAV, both projected onto the same route.
struct RelativeFrenet {
  double longitudinal_m = std::numeric_limits<double>::quiet_NaN();  ///< s_sv - s_cav (SV ahead > 0) [m]
  double lateral_m = std::numeric_limits<double>::quiet_NaN();       ///< d_sv - d_cav (SV right > 0) [m]
};

/// An edge of the routing graph.
struct RoutingEdge {
  enum class Kind { kSuccessor, kLeft, kRight };
  std::uint32_t to = 0;  ///< lanelet index
  Kind kind = Kind::kSuccessor;
  double cost_m = 0;
};

/// Planar geometry of one lanelet, precomputed by the world model (map frame [m]).
struct LaneletGeometry {
  std::vector<Eigen::Vector2d> centre;     ///< centerline vertices, driving order
  std::vector<double> centre_s;            ///< arc length at each centre vertex [m]
  std::vector<Eigen::Vector2d> polygon;    ///< left bound then reversed right bound
  Eigen::Vector2d min{0, 0};               ///< bounding box of the polygon
  Eigen::Vector2d max{0, 0};
  bool road = false;                       ///< subtype in WorldModelConfig::road_subtypes
};

namespace detail {
class SpatialIndex;  // spatial_index.hpp, private to the library
}  // namespace detail

/// The world model over one map.
class WorldModel {
 public:
  /// Builds topology, lanes and the spatial index.
  /// @throws cooptraj::ConfigError for a non-finite or negative margin / cell size.
  explicit WorldModel(LaneletMap map, const WorldModelConfig& config = {});

  [[nodiscard]] const LaneletMap& map() const noexcept { return map_; }
  [[nodiscard]] const WorldModelConfig& config() const noexcept { return config_; }

  /// Lane query of a point in the map frame; `heading_rad` (map yaw, NaN =
  /// unknown) disambiguates overlapping lanelets. Never throws; a non-finite
  /// point is off road.
  [[nodiscard]] LaneQuery query(double x_m, double y_m,
                                double heading_rad = std::numeric_limits<double>::quiet_NaN()) const;
  /// Lane query of a box footprint: lanelet, lane and Frenet of its centre
  /// (heading = box yaw); on road when the centre or any corner is.
  [[nodiscard]] LaneQuery query_box(const OrientedBox2D& box) const;
  /// `query` without any index: every road lanelet is tested with the plain
  /// point-in-polygon, boundary distance and full centerline projection. The
  /// reference for tests and the benchmark baseline; same answers as `query`.
  [[nodiscard]] LaneQuery query_linear_scan(double x_m, double y_m,
                                            double heading_rad = std::numeric_limits<double>::quiet_NaN()) const;

  /// Per-lanelet Frenet coordinates (CARMA trackPos) of a point.
  [[nodiscard]] FrenetPoint frenet_in_lanelet(std::size_t lanelet_index, double x_m, double y_m) const;

  /// A route through consecutive lanelets (ids); kInvalidArgument when one
  /// is not a successor of the one before, kNotFound for an unknown id.
  [[nodiscard]] Result<FrenetRoute> make_route(std::span<const Id> lanelet_ids) const;
  /// The lane chain of a lanelet as a route.
  [[nodiscard]] FrenetRoute lane_route(std::size_t lanelet_index) const;
  /// Frenet coordinates along a route: the closest centerline point among the
  /// route's lanelets (ends extended only at the route's ends). NaN for an
  /// empty route or a non-finite point.
  [[nodiscard]] FrenetPoint to_frenet(const FrenetRoute& route, double x_m, double y_m) const;
  /// closest_distance_longitudinal / _lateral of the paper's table: SV minus
  /// CAV in Frenet coordinates along `route` (typically the CAV's lane_route).
  [[nodiscard]] RelativeFrenet relative_frenet(const FrenetRoute& route, double sv_x_m, double sv_y_m,
                                               double cav_x_m, double cav_y_m) const;

  /// Topology (lanelet indices).
  [[nodiscard]] const std::vector<std::uint32_t>& successors(std::size_t lanelet_index) const;
  [[nodiscard]] const std::vector<std::uint32_t>& predecessors(std::size_t lanelet_index) const;
  /// Same-direction left / right neighbour, if any.
  [[nodiscard]] std::optional<std::uint32_t> left_neighbour(std::size_t lanelet_index) const;
  [[nodiscard]] std::optional<std::uint32_t> right_neighbour(std::size_t lanelet_index) const;
  /// Opposite-direction neighbour sharing the left bound, if any.
  [[nodiscard]] std::optional<std::uint32_t> opposite_left_neighbour(std::size_t lanelet_index) const;
  /// Lane id (1 = leftmost) and total lanes of a road lanelet; 0, 0 otherwise.
  [[nodiscard]] int lane_id(std::size_t lanelet_index) const;
  [[nodiscard]] int total_lanes(std::size_t lanelet_index) const;
  /// True for lanelets whose subtype is in road_subtypes.
  [[nodiscard]] bool is_road(std::size_t lanelet_index) const;
  /// Centerline length of a lanelet [m].
  [[nodiscard]] double lanelet_length_m(std::size_t lanelet_index) const;
  /// Precomputed geometry (centerline, polygon) of a lanelet.
  [[nodiscard]] const LaneletGeometry& geometry(std::size_t lanelet_index) const {
    return geometry_.at(lanelet_index);
  }

  /// Lane chains (each a list of lanelet indices in driving order).
  [[nodiscard]] const std::vector<std::vector<std::uint32_t>>& lane_chains() const noexcept {
    return chains_;
  }
  /// Routing graph edges leaving a lanelet (successors and lane changes).
  [[nodiscard]] const std::vector<RoutingEdge>& routing_edges(std::size_t lanelet_index) const;
  /// Cheapest lanelet sequence from one lanelet to another over the routing
  /// graph (Dijkstra); nullopt when unreachable.
  [[nodiscard]] std::optional<std::vector<std::uint32_t>> shortest_path(std::size_t from_index,
                                                                        std::size_t to_index) const;

 private:
  struct Candidate;
  void build_geometry();
  void build_topology();
  void build_lanes();
  bool consider(std::uint32_t index, double x, double y, double heading, bool reference, Candidate& best) const;
  LaneQuery finish(const Candidate& best, double x, double y) const;

  LaneletMap map_;
  WorldModelConfig config_;
  std::vector<LaneletGeometry> geometry_;
  std::vector<std::vector<std::uint32_t>> successors_;
  std::vector<std::vector<std::uint32_t>> predecessors_;
  std::vector<std::int64_t> left_;   ///< same-direction left neighbour or -1
  std::vector<std::int64_t> right_;  ///< same-direction right neighbour or -1
  std::vector<std::int64_t> opposite_left_;
  std::vector<int> lane_id_;
  std::vector<int> total_lanes_;
  std::vector<std::vector<std::uint32_t>> chains_;
  std::vector<std::uint32_t> chain_of_;
  std::vector<double> chain_start_s_;
  std::vector<std::vector<RoutingEdge>> edges_;
  std::vector<std::uint32_t> road_;  ///< indices of road lanelets
  std::shared_ptr<const detail::SpatialIndex> index_;  ///< grid and per-lanelet band tables
};

/// distance_sv of the paper's table: from the reference point of the
/// reference CAV (rear axle centre) to the SV's centre, map frame [m].
[[nodiscard]] inline double distance_sv(double cav_ref_x_m, double cav_ref_y_m, double sv_x_m,
                                        double sv_y_m) {
  return std::hypot(sv_x_m - cav_ref_x_m, sv_y_m - cav_ref_y_m);
}

}  // namespace cooptraj::worldmodel
