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

/// A surrounding vehicle relative to the reference CAV, in Frenet terms.
struct RoadOffset {
  double longitudinal_m = 0;  ///< s_sv - s_cav (SV ahead > 0) [m]
  double lateral_m = 0;       ///< d_sv - d_cav (SV to the right > 0) [m]
};

class RoadModel {
 public:
  virtual ~RoadModel() = default;
  /// The road position of (x, y) for an object heading `heading_rad` (used to
  /// pick among overlapping lanelets); nullopt when no lanelet is near.
  [[nodiscard]] virtual std::optional<RoadPosition> locate(double x_m, double y_m, double heading_rad) const = 0;
  /// Where (x, y) is relative to the reference CAV at (ref_x, ref_y): by
  /// default the difference of both positions' s and d; a lane map measures
  /// both along the CAV's own lane so that the numbers compare across lanes.
  [[nodiscard]] virtual std::optional<RoadOffset> offset_from(const RoadPosition& reference, double ref_x_m,
                                                              double ref_y_m, const RoadPosition& object,
                                                              double x_m, double y_m) const {
    (void)ref_x_m;
    (void)ref_y_m;
    (void)x_m;
    (void)y_m;
    return RoadOffset{object.s_m - reference.s_m, object.d_m - reference.d_m};
  }
};

}  // namespace cooptraj::engine
