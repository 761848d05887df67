#include "cooptraj/engine/world_model_road.hpp"

#include <cmath>

namespace cooptraj::engine {

std::optional<RoadPosition> WorldModelRoad::locate(double x_m, double y_m, double heading_rad) const {
  const worldmodel::LaneQuery q = model_.query(x_m, y_m, heading_rad);
  if (q.lanelet_id == worldmodel::kInvalidId || !std::isfinite(q.s_m) || !std::isfinite(q.d_m)) return std::nullopt;
  RoadPosition p;
  p.lanelet_id = q.lanelet_id;
  p.lane_id = q.lane_id;
  p.total_lanes = q.total_lanes;
  p.s_m = q.s_m;
  p.d_m = q.d_m;
  p.road_heading_rad = q.lanelet_heading_rad;
  p.on_road = q.on_road;
  return p;
}

std::optional<RoadOffset> WorldModelRoad::offset_from(const RoadPosition& reference, double ref_x_m, double ref_y_m,
                                                      const RoadPosition& /*object*/, double x_m, double y_m) const {
  const auto index = model_.map().lanelet_index(reference.lanelet_id);
  if (!index) return std::nullopt;
  const worldmodel::RelativeFrenet rel =
      model_.relative_frenet(model_.lane_route(*index), x_m, y_m, ref_x_m, ref_y_m);
  if (!std::isfinite(rel.longitudinal_m) || !std::isfinite(rel.lateral_m)) return std::nullopt;
  return RoadOffset{rel.longitudinal_m, rel.lateral_m};
}

}  // namespace cooptraj::engine
