// YAML binding of TrackerConfig (config module, found by ADL).

#include <array>
#include <cstddef>
#include <string_view>
#include <utility>
#include <vector>

#include "cooptraj/config/config.hpp"
#include "cooptraj/tracking/tracker.hpp"

namespace cooptraj::tracking {
namespace {

template <typename E, std::size_t N>
std::vector<config::EnumName<E>> enum_names(const std::array<std::pair<std::string_view, E>, N>& table) {
  std::vector<config::EnumName<E>> out;
  for (const auto& [name, value] : table) out.push_back({name, value});
  return out;
}

}  // namespace

void bind(config::Node& n, ProcessNoise& p) {
  n.optional("acceleration", p.acceleration);
  n.optional("jerk", p.jerk);
  n.optional("vertical_acceleration", p.vertical_acceleration);
  n.optional("yaw", p.yaw);
  n.optional("yaw_acceleration", p.yaw_acceleration);
  n.optional("dimension", p.dimension);
}

void bind(config::Node& n, TrackerConfig& c) {
  n.optional("motion_model", c.motion_model, config::EnumNames<MotionModel>(enum_names(kMotionModelNames)));
  n.optional("process_noise", c.process_noise);
  n.optional("position_std_m", c.position_std_m);
  n.optional("vertical_std_m", c.vertical_std_m);
  n.optional("yaw_std_rad", c.yaw_std_rad);
  n.optional("dimension_std_m", c.dimension_std_m);
  n.optional("initial_velocity_std_mps", c.initial_velocity_std_mps);
  n.optional("initial_acceleration_std_mps2", c.initial_acceleration_std_mps2);
  n.optional("initial_yaw_rate_std_rps", c.initial_yaw_rate_std_rps);
  n.optional("association_cost", c.association_cost,
             config::EnumNames<AssociationCost>(enum_names(kAssociationCostNames)));
  n.optional("association_solver", c.association_solver,
             config::EnumNames<AssociationSolver>(enum_names(kAssociationSolverNames)));
  n.optional("euclidean_bev", c.euclidean_bev);
  n.optional("max_distance_m", c.max_distance_m);
  n.optional("lateral_gate_m", c.lateral_gate_m);
  n.optional("lateral_gate_speed_mps", c.lateral_gate_speed_mps);
  n.optional("max_mahalanobis_sq", c.max_mahalanobis_sq);
  n.optional("min_iou", c.min_iou);
  n.optional("gate_by_class", c.gate_by_class);
  n.optional("vehicle_classes_compatible", c.vehicle_classes_compatible);
  n.optional("fragments_of_fast_tracks", c.fragments_of_fast_tracks);
  n.optional("anchor_partial_views", c.anchor_partial_views);
  n.optional("vehicle_min_speed_mps", c.vehicle_min_speed_mps);
  n.optional("road_vehicle_min_speed_mps", c.road_vehicle_min_speed_mps);
  n.optional("vehicle_min_length_m", c.vehicle_min_length_m);
  n.optional("vehicle_min_width_m", c.vehicle_min_width_m);
  n.optional("vehicle_max_width_m", c.vehicle_max_width_m);
  n.optional("car_max_width_m", c.car_max_width_m);
  n.optional("max_face_width_m", c.max_face_width_m);
  n.optional("grown_dimension_std_m", c.grown_dimension_std_m);
  n.optional("truck_min_width_m", c.truck_min_width_m);
  n.optional("truck_typical_length_m", c.truck_typical_length_m);
  n.optional("min_detection_score", c.min_detection_score);
  n.optional("min_birth_score", c.min_birth_score);
  n.optional("birth_exclusion_m", c.birth_exclusion_m);
  n.optional("birth_exclusion_box_m", c.birth_exclusion_box_m);
  n.optional("duplicate_distance_m", c.duplicate_distance_m);
  n.optional("duplicate_speed_mps", c.duplicate_speed_mps);
  n.optional("duplicate_batches", c.duplicate_batches);
  n.optional("max_dimension_m", c.max_dimension_m);
  n.optional("max_abs_coordinate_m", c.max_abs_coordinate_m);
  n.optional("min_hits_to_confirm", c.min_hits_to_confirm);
  n.optional("startup_confirm_batches", c.startup_confirm_batches);
  n.optional_duration("max_coast", c.max_coast_ns);
  n.optional_duration("max_tentative_coast", c.max_tentative_coast_ns);
  n.optional("resolve_heading_with_velocity", c.resolve_heading_with_velocity);
  n.optional("heading_flip_min_speed_mps", c.heading_flip_min_speed_mps);
  n.optional("score_smoothing", c.score_smoothing);
  n.optional_duration("coast_score_half_life", c.coast_score_half_life_ns);
  n.check(problems(c));
}

}  // namespace cooptraj::tracking
