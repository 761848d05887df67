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
  const auto non_negative = config::at_least(0.0);
  n.optional("acceleration", p.acceleration, non_negative);
  n.optional("jerk", p.jerk, non_negative);
  n.optional("vertical_acceleration", p.vertical_acceleration, non_negative);
  n.optional("yaw", p.yaw, non_negative);
  n.optional("yaw_acceleration", p.yaw_acceleration, non_negative);
  n.optional("dimension", p.dimension, non_negative);
}

void bind(config::Node& n, TrackerConfig& c) {
  const auto positive = config::greater_than(0.0);
  n.optional("motion_model", c.motion_model, config::EnumNames<MotionModel>(enum_names(kMotionModelNames)));
  n.optional("process_noise", c.process_noise);
  n.optional("position_std_m", c.position_std_m, positive);
  n.optional("vertical_std_m", c.vertical_std_m, positive);
  n.optional("yaw_std_rad", c.yaw_std_rad, positive);
  n.optional("dimension_std_m", c.dimension_std_m, positive);
  n.optional("initial_velocity_std_mps", c.initial_velocity_std_mps, positive);
  n.optional("initial_acceleration_std_mps2", c.initial_acceleration_std_mps2, positive);
  n.optional("initial_yaw_rate_std_rps", c.initial_yaw_rate_std_rps, positive);
  n.optional("association_cost", c.association_cost,
             config::EnumNames<AssociationCost>(enum_names(kAssociationCostNames)));
  n.optional("association_solver", c.association_solver,
             config::EnumNames<AssociationSolver>(enum_names(kAssociationSolverNames)));
  n.optional("euclidean_bev", c.euclidean_bev);
  n.optional("max_distance_m", c.max_distance_m, positive);
  n.optional("max_mahalanobis_sq", c.max_mahalanobis_sq, positive);
  n.optional("min_iou", c.min_iou, config::Range{0.0, 1.0, false, true});
  n.optional("gate_by_class", c.gate_by_class);
  n.optional("vehicle_classes_compatible", c.vehicle_classes_compatible);
  n.optional("fragments_of_fast_tracks", c.fragments_of_fast_tracks);
  n.optional("anchor_partial_views", c.anchor_partial_views);
  n.optional("vehicle_min_speed_mps", c.vehicle_min_speed_mps, config::at_least(0.0));
  n.optional("vehicle_min_length_m", c.vehicle_min_length_m, config::at_least(0.0));
  n.optional("vehicle_min_width_m", c.vehicle_min_width_m, config::at_least(0.0));
  n.optional("vehicle_max_width_m", c.vehicle_max_width_m, config::at_least(0.0));
  n.optional("car_max_width_m", c.car_max_width_m, config::at_least(0.0));
  n.optional("max_face_width_m", c.max_face_width_m, config::at_least(0.0));
  n.optional("min_detection_score", c.min_detection_score);
  n.optional("min_birth_score", c.min_birth_score);
  n.optional("birth_exclusion_m", c.birth_exclusion_m, config::at_least(0.0));
  n.optional("birth_exclusion_box_m", c.birth_exclusion_box_m, config::at_least(0.0));
  n.optional("duplicate_distance_m", c.duplicate_distance_m, config::at_least(0.0));
  n.optional("duplicate_speed_mps", c.duplicate_speed_mps, config::at_least(0.0));
  n.optional("duplicate_batches", c.duplicate_batches, config::at_least(0));
  n.optional("max_dimension_m", c.max_dimension_m, positive);
  n.optional("max_abs_coordinate_m", c.max_abs_coordinate_m, positive);
  n.optional("min_hits_to_confirm", c.min_hits_to_confirm, config::Range<std::uint32_t>{1, 1000});
  n.optional("startup_confirm_batches", c.startup_confirm_batches, config::Range<std::uint32_t>{0, 1000000});
  n.optional_duration("max_coast", c.max_coast_ns);
  n.optional_duration("max_tentative_coast", c.max_tentative_coast_ns);
  n.optional("resolve_heading_with_velocity", c.resolve_heading_with_velocity);
  n.optional("heading_flip_min_speed_mps", c.heading_flip_min_speed_mps, config::at_least(0.0));
  n.optional("score_smoothing", c.score_smoothing, config::Range{0.0, 1.0, true, false});
  n.check(problems(c));
}

}  // namespace cooptraj::tracking
