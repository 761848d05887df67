// DetectorConfig validation, the counters' sum and the YAML bindings.

#include <cmath>
#include <string>

#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/types.hpp"

namespace cooptraj::detection {
DetectionCounters& DetectionCounters::operator+=(const DetectionCounters& o) {
  points_in += o.points_in;
  points_non_finite += o.points_non_finite;
  points_outside_roi += o.points_outside_roi;
  points_self_vehicle += o.points_self_vehicle;
  points_ground += o.points_ground;
  points_above_objects += o.points_above_objects;
  points_obstacle += o.points_obstacle;
  clusters += o.clusters;
  clusters_too_few_points += o.clusters_too_few_points;
  clusters_split_at_seam += o.clusters_split_at_seam;
  clusters_split += o.clusters_split;
  clusters_split_side_by_side += o.clusters_split_side_by_side;
  boxes_split_fragments += o.boxes_split_fragments;
  boxes_seam_twins += o.boxes_seam_twins;
  clusters_too_many_points += o.clusters_too_many_points;
  clusters_oversized += o.clusters_oversized;
  clusters_bad_indices += o.clusters_bad_indices;
  boxes_low_score += o.boxes_low_score;
  boxes_unknown_dropped += o.boxes_unknown_dropped;
  boxes_overlap_suppressed += o.boxes_overlap_suppressed;
  boxes += o.boxes;
  return *this;
}

config::Problems problems(const RoiConfig& r) {
  config::Problems out;
  config::require_in(out, "min_range_m", r.min_range_m, config::at_least(0.0));
  config::require(out, r.min_range_m >= 0 && r.max_range_m > r.min_range_m && r.max_range_m <= 500, "max_range_m",
                  "need 0 <= min_range_m < max_range_m <= 500");
  config::require(out, r.max_z_m > r.min_z_m, "max_z_m", "need min_z_m < max_z_m");
  config::require(out,
                  !r.remove_self_vehicle || (r.self_max_x_m > r.self_min_x_m && r.self_max_y_m > r.self_min_y_m &&
                                             r.self_max_z_m > r.self_min_z_m),
                  "", "the self-vehicle box (self_*) needs min < max on every axis");
  return out;
}

config::Problems problems(const GroundConfig& g) {
  config::Problems out;
  const auto require = [&out](bool ok, const char* key, const char* what) { config::require(out, ok, key, what); };
  require(g.sensor_height_m > -100 && g.sensor_height_m < 100, "sensor_height_m", "must be within +-100 m");
  require(g.sector_count >= 4 && g.sector_count <= 7200, "sector_count", "must be in [4, 7200]");
  require(g.bin_length_m >= 0.05, "bin_length_m", "must be >= 0.05 m");
  require(g.ground_threshold_m > 0, "ground_threshold_m", "must be > 0");
  require(g.max_slope_rad >= 0 && g.max_slope_rad < 1.4, "max_slope_rad", "must be in [0, 1.4)");
  require(g.max_step_m >= 0, "max_step_m", "must be >= 0");
  require(g.obstacle_spread_m > 0, "obstacle_spread_m", "must be > 0");
  config::require_in(out, "max_obstacle_height_m", g.max_obstacle_height_m, config::greater_than(0.0));
  require(g.max_obstacle_height_m > g.ground_threshold_m, "max_obstacle_height_m", "must be above ground_threshold_m");
  return out;
}

config::Problems problems(const ClusterConfig& k) {
  config::Problems out;
  const auto require = [&out](bool ok, const char* key, const char* what) { config::require(out, ok, key, what); };
  const auto positive = config::greater_than(0.0);
  const auto non_negative = config::at_least(0.0);
  config::require_in(out, "cell_size_m", k.cell_size_m, config::at_least(0.02));
  config::require_in(out, "base_distance_m", k.base_distance_m, positive);
  config::require_in(out, "distance_per_range", k.distance_per_range, non_negative);
  require(k.base_distance_m > 0 && k.distance_per_range >= 0 && k.max_distance_m >= k.base_distance_m &&
              k.max_distance_m <= 50 * k.cell_size_m,
          "max_distance_m", "need 0 < base_distance_m <= max_distance_m <= 50 cells, distance_per_range >= 0");
  config::require_in(out, "radial_base_distance_m", k.radial_base_distance_m, positive);
  config::require_in(out, "radial_distance_per_range", k.radial_distance_per_range, non_negative);
  require(k.radial_base_distance_m > 0 && k.radial_distance_per_range >= 0 &&
              k.radial_max_distance_m >= k.radial_base_distance_m && k.radial_max_distance_m <= 50 * k.cell_size_m,
          "radial_max_distance_m",
          "need 0 < radial_base_distance_m <= radial_max_distance_m <= 50 cells, radial_distance_per_range >= 0");
  require(k.radial_height_tolerance_m >= 0, "radial_height_tolerance_m", "must be >= 0");
  require(k.pcl_tolerance_m > 0, "pcl_tolerance_m", "must be > 0");
  require(k.split_levels <= 4, "split_levels", "must be <= 4");
  require(k.split_scale > 0 && k.split_scale < 1, "split_scale", "must be in (0, 1)");
  config::require_in(out, "split_min_vehicle_length_m", k.split_min_vehicle_length_m, non_negative);
  config::require_in(out, "side_by_side_valley_ratio", k.side_by_side_valley_ratio, config::Range{0.0, 1.0});
  config::require_in(out, "side_by_side_head_drop_m", k.side_by_side_head_drop_m, non_negative);
  config::require_in(out, "min_points", k.min_points, config::at_least<std::size_t>(1));
  require(k.min_points >= 1 && k.max_points >= k.min_points, "max_points", "need 1 <= min_points <= max_points");
  return out;
}

config::Problems problems(const ClassSize& c) {
  config::Problems out;
  const auto non_negative = config::at_least(0.0);
  config::require_in(out, "min_length_m", c.min_length_m, non_negative);
  config::require_in(out, "min_height_m", c.min_height_m, non_negative);
  config::require(out, c.min_length_m >= 0 && c.max_length_m > c.min_length_m, "max_length_m",
                  "need 0 <= min_length_m < max_length_m");
  config::require(out, c.max_width_m > 0, "max_width_m", "must be > 0");
  config::require(out, c.min_height_m >= 0 && c.max_height_m > c.min_height_m, "max_height_m",
                  "need 0 <= min_height_m < max_height_m");
  config::require(out, c.typical_length_m >= 0 && c.typical_width_m >= 0, "typical_length_m",
                  "typical sizes must be >= 0");
  config::require_in(out, "typical_width_m", c.typical_width_m, non_negative);
  return out;
}

config::Problems problems(const BoxFitConfig& b) {
  config::Problems out;
  const auto require = [&out](bool ok, const char* key, const char* what) { config::require(out, ok, key, what); };
  require(b.leg_support_distance_m > 0, "leg_support_distance_m", "must be > 0");
  config::require_in(out, "face_sector_m", b.face_sector_m, config::Range{0.01, 1.0});
  config::require_in(out, "face_min_length_m", b.face_min_length_m, config::Range{0.1, 5.0});
  config::require_in(out, "face_max_rms_m", b.face_max_rms_m, config::Range{0.0, 1.0});
  config::require_in(out, "face_min_points", b.face_min_points, config::Range{3.0, 64.0});
  config::require_in(out, "face_override_deg", b.face_override_deg, config::Range{0.0, 45.0});
  require(b.lshape_angle_step_rad >= 1e-4 && b.lshape_angle_step_rad <= 0.2, "lshape_angle_step_rad",
          "must be in [1e-4, 0.2]");
  require(b.lshape_min_distance_m > 0, "lshape_min_distance_m", "must be > 0");
  config::require_in(out, "occlusion_margin_m", b.occlusion_margin_m, config::at_least(0.0));
  config::require_in(out, "occlusion_sector_deg", b.occlusion_sector_deg, config::Range{0.01, 10.0});
  require(b.max_ground_gap_m >= 0, "max_ground_gap_m", "must be >= 0");
  require(b.max_footprint_m > 0, "max_footprint_m", "must be > 0");
  require(b.edge_tolerance_m > 0, "edge_tolerance_m", "must be > 0");
  config::add_problems(out, "pedestrian", problems(b.pedestrian));
  config::add_problems(out, "cyclist", problems(b.cyclist));
  config::require_in(out, "min_vehicle_spread_m", b.min_vehicle_spread_m, config::at_least(0.0));
  config::require_in(out, "max_vehicle_surface_scatter", b.max_vehicle_surface_scatter, config::Range{0.0, 1.0 / 3.0});
  config::require_in(out, "surface_scatter_radius_m", b.surface_scatter_radius_m, config::Range{0.05, 2.0});
  config::require_in(out, "min_tall_vehicle_fill", b.min_tall_vehicle_fill, config::Range{0.0, 1.0});
  config::require_in(out, "tall_vehicle_height_m", b.tall_vehicle_height_m, config::Range{1.0, 5.0});
  config::add_problems(out, "car", problems(b.car));
  config::add_problems(out, "van", problems(b.van));
  config::add_problems(out, "truck", problems(b.truck));
  require(b.score_points_scale > 0, "score_points_scale", "must be > 0");
  require(b.score_half_range_m > 0, "score_half_range_m", "must be > 0");
  require(b.unknown_class_score_factor >= 0 && b.unknown_class_score_factor <= 1, "unknown_class_score_factor",
          "must be in [0, 1]");
  require(b.sigma_base_m >= 0, "sigma_base_m", "must be >= 0");
  require(b.sigma_radial_per_range >= 0, "sigma_radial_per_range", "must be >= 0");
  require(b.sigma_tangential_per_range >= 0, "sigma_tangential_per_range", "must be >= 0");
  require(b.sigma_z_m >= 0, "sigma_z_m", "must be >= 0");
  return out;
}

config::Problems problems(const DetectorConfig& c) {
  config::Problems out;
  config::add_problems(out, "roi", problems(c.roi));
  config::add_problems(out, "ground", problems(c.ground));
  config::add_problems(out, "cluster", problems(c.cluster));
  // The grid spans the ROI: a rule across sections.
  config::require(out, c.roi.max_range_m / c.cluster.cell_size_m <= 2048, "cluster.cell_size_m",
                  "must give at most 4096 cells across the ROI (roi.max_range_m / cell_size_m <= 2048)");
  config::add_problems(out, "box", problems(c.box));
  config::require_in(out, "max_overlap_of_smaller", c.max_overlap_of_smaller, config::Range{0.0, 1.0});
  config::require_duration_in(out, "seam_gap", c.seam_gap_ns, config::at_least<DurationNs>(0));
  config::require_in(out, "seam_twin_speed_mps", c.seam_twin_speed_mps, config::at_least(0.0));
  config::require(out, c.min_score >= 0 && c.min_score <= 1, "min_score", "must be in [0, 1]");
  return out;
}

void validate(const DetectorConfig& c) { config::throw_if_problems("detector config", problems(c)); }

// ------------------------------------------------------------------ YAML --

void bind(config::Node& n, RoiConfig& c) {
  n.optional("min_range_m", c.min_range_m);
  n.optional("max_range_m", c.max_range_m);
  n.optional("min_z_m", c.min_z_m);
  n.optional("max_z_m", c.max_z_m);
  n.optional("remove_self_vehicle", c.remove_self_vehicle);
  n.optional("self_min_x_m", c.self_min_x_m);
  n.optional("self_max_x_m", c.self_max_x_m);
  n.optional("self_min_y_m", c.self_min_y_m);
  n.optional("self_max_y_m", c.self_max_y_m);
  n.optional("self_min_z_m", c.self_min_z_m);
  n.optional("self_max_z_m", c.self_max_z_m);
  n.check(problems(c));
}

void bind(config::Node& n, GroundConfig& c) {
  n.optional("sensor_height_m", c.sensor_height_m);
  n.optional("sector_count", c.sector_count);
  n.optional("bin_length_m", c.bin_length_m);
  n.optional("ground_threshold_m", c.ground_threshold_m);
  n.optional("max_slope_rad", c.max_slope_rad);
  n.optional("max_step_m", c.max_step_m);
  n.optional("obstacle_spread_m", c.obstacle_spread_m);
  n.optional("max_obstacle_height_m", c.max_obstacle_height_m);
  n.check(problems(c));
}

void bind(config::Node& n, ClusterConfig& c) {
  n.optional("backend", c.backend,
             config::EnumNames<ClusterBackend>{{"grid", ClusterBackend::kGrid},
                                               {"pcl_euclidean", ClusterBackend::kPclEuclidean}});
  n.optional("cell_size_m", c.cell_size_m);
  n.optional("base_distance_m", c.base_distance_m);
  n.optional("distance_per_range", c.distance_per_range);
  n.optional("max_distance_m", c.max_distance_m);
  n.optional("radial_base_distance_m", c.radial_base_distance_m);
  n.optional("radial_distance_per_range", c.radial_distance_per_range);
  n.optional("radial_max_distance_m", c.radial_max_distance_m);
  n.optional("radial_height_tolerance_m", c.radial_height_tolerance_m);
  n.optional("pcl_tolerance_m", c.pcl_tolerance_m);
  n.optional("split_levels", c.split_levels);
  n.optional("split_scale", c.split_scale);
  n.optional("split_min_vehicle_length_m", c.split_min_vehicle_length_m);
  n.optional("split_side_by_side", c.split_side_by_side);
  n.optional("side_by_side_valley_ratio", c.side_by_side_valley_ratio);
  n.optional("side_by_side_head_drop_m", c.side_by_side_head_drop_m);
  n.optional("min_points", c.min_points);
  n.optional("max_points", c.max_points);
  n.check(problems(c));
}

void bind(config::Node& n, ClassSize& c) {
  n.optional("min_length_m", c.min_length_m);
  n.optional("max_length_m", c.max_length_m);
  n.optional("max_width_m", c.max_width_m);
  n.optional("min_height_m", c.min_height_m);
  n.optional("max_height_m", c.max_height_m);
  n.optional("typical_length_m", c.typical_length_m);
  n.optional("typical_width_m", c.typical_width_m);
  n.check(problems(c));
}

void bind(config::Node& n, BoxFitConfig& c) {
  n.optional("heading", c.heading,
             config::EnumNames<HeadingMethod>{{"three_point", HeadingMethod::kThreePoint},
                                              {"l_shape", HeadingMethod::kLShape},
                                              {"min_area_rect", HeadingMethod::kMinAreaRect}});
  n.optional("leg_support_distance_m", c.leg_support_distance_m);
  n.optional("face_sector_m", c.face_sector_m);
  n.optional("face_min_length_m", c.face_min_length_m);
  n.optional("face_max_rms_m", c.face_max_rms_m);
  n.optional("face_min_points", c.face_min_points);
  n.optional("face_override_deg", c.face_override_deg);
  n.optional("lshape_angle_step_rad", c.lshape_angle_step_rad);
  n.optional("lshape_min_distance_m", c.lshape_min_distance_m);
  n.optional("expand_partial_views", c.expand_partial_views);
  n.optional("expand_only_if_hidden", c.expand_only_if_hidden);
  n.optional("occlusion_margin_m", c.occlusion_margin_m);
  n.optional("occlusion_sector_deg", c.occlusion_sector_deg);
  n.optional("max_ground_gap_m", c.max_ground_gap_m);
  n.optional("max_footprint_m", c.max_footprint_m);
  n.optional("edge_tolerance_m", c.edge_tolerance_m);
  n.optional("pedestrian", c.pedestrian);
  n.optional("cyclist", c.cyclist);
  n.optional("min_vehicle_spread_m", c.min_vehicle_spread_m);
  n.optional("max_vehicle_surface_scatter", c.max_vehicle_surface_scatter);
  n.optional("surface_scatter_radius_m", c.surface_scatter_radius_m);
  n.optional("min_tall_vehicle_fill", c.min_tall_vehicle_fill);
  n.optional("tall_vehicle_height_m", c.tall_vehicle_height_m);
  n.optional("car", c.car);
  n.optional("van", c.van);
  n.optional("truck", c.truck);
  n.optional("score_points_scale", c.score_points_scale);
  n.optional("score_half_range_m", c.score_half_range_m);
  n.optional("unknown_class_score_factor", c.unknown_class_score_factor);
  n.optional("sigma_base_m", c.sigma_base_m);
  n.optional("sigma_radial_per_range", c.sigma_radial_per_range);
  n.optional("sigma_tangential_per_range", c.sigma_tangential_per_range);
  n.optional("sigma_z_m", c.sigma_z_m);
  n.check(problems(c));
}

void bind(config::Node& n, DetectorConfig& c) {
  n.optional("roi", c.roi);
  n.optional("ground", c.ground);
  n.optional("cluster", c.cluster);
  n.optional("box", c.box);
  n.optional("keep_unknown", c.keep_unknown);
  n.optional("max_overlap_of_smaller", c.max_overlap_of_smaller);
  n.optional_duration("seam_gap", c.seam_gap_ns);
  n.optional("seam_twin_speed_mps", c.seam_twin_speed_mps);
  n.optional("min_score", c.min_score);
  n.check(problems(c));
}

}  // namespace cooptraj::detection
