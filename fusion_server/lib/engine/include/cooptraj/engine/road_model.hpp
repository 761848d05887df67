#pragma once
/// @file road_model.hpp
/// What the fusion engine asks of a road map: where a map-frame point is in
/// road terms. Implemented over the Lanelet2 world model; tests use analytic
/// roads. Keeping this seam small keeps the engine independent of map formats.

#include <cstdint>
#include <optional>

namespace cooptraj::engine {

/// A map-frame point in road terms.
struct RoadPosition {
  std::int64_t lanelet_id = 0;  ///< lanelet holding the point
  std::int32_t lane_id = 0;     ///< 1 = leftmost lane in the driving direction
  std::int32_t total_lanes = 0; ///< lanes at the point, same direction
  double s_m = 0;               ///< Frenet downtrack, continuous along the lane's route [m]
  double d_m = 0;               ///< Frenet crosstrack, positive to the right [m]
  double road_heading_rad = 0;  ///< direction of travel of the lane at the point [rad], ENU
  bool on_road = false;         ///< inside the road surface (with the model's margin)
};

class RoadModel {
 public:
  virtual ~RoadModel() = default;
  /// The road position of (x, y) for an object heading `heading_rad` (used to
  /// pick among overlapping lanelets); nullopt when no lanelet is near.
  [[nodiscard]] virtual std::optional<RoadPosition> locate(double x_m, double y_m, double heading_rad) const = 0;
};

}  // namespace cooptraj::engine
