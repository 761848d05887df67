#pragma once
/// @file world_model_road.hpp
/// The engine's road model over the Lanelet2 world model: lanelet, lane and
/// lane count from the containing lanelet, s along the lane chain, d positive
/// to the right, and SV-to-CAV offsets measured along the CAV's lane.

#include "cooptraj/engine/road_model.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::engine {

class WorldModelRoad final : public RoadModel {
 public:
  /// `model` must outlive this object.
  explicit WorldModelRoad(const worldmodel::WorldModel& model) : model_(model) {}

  [[nodiscard]] std::optional<RoadPosition> locate(double x_m, double y_m, double heading_rad) const override;
  [[nodiscard]] std::optional<RoadOffset> offset_from(const RoadPosition& reference, double ref_x_m, double ref_y_m,
                                                      const RoadPosition& object, double x_m,
                                                      double y_m) const override;

 private:
  const worldmodel::WorldModel& model_;
};

}  // namespace cooptraj::engine
