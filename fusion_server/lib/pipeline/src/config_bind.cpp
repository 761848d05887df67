// YAML bindings of the pipeline's config structs (found by ADL from
// config::load_file / from_yaml). Durations are written with a unit ("150ms").

#include "cooptraj/config/config.hpp"
#include "cooptraj/pipeline/clock_offset.hpp"
#include "cooptraj/pipeline/late_fusion.hpp"
#include "cooptraj/pipeline/pipeline.hpp"
#include "cooptraj/pipeline/projection.hpp"
#include "cooptraj/pipeline/sync.hpp"

namespace cooptraj::pipeline {

void bind(config::Node& n, ClockOffsetConfig& c) {
  n.optional("window", c.window);
  n.optional("min_samples", c.min_samples);
  n.optional_duration("max_abs_offset", c.max_abs_offset_ns);
  n.optional_duration("jump_threshold", c.jump_threshold_ns);
  n.optional("jump_confirm_samples", c.jump_confirm_samples);
  n.check(problems(c));
}

void bind(config::Node& n, SyncConfig& c) {
  n.optional_duration("period", c.period_ns);
  n.optional_duration("latency_budget", c.latency_budget_ns);
  n.optional_duration("max_frame_age", c.max_frame_age_ns);
  n.optional_duration("max_future", c.max_future_ns);
  n.optional("max_buffered_frames_per_agent", c.max_buffered_frames_per_agent);
  n.optional("max_agents", c.max_agents);
  n.optional("clock", c.clock);
  n.check(problems(c));
}

void bind(config::Node& n, ProjectionConfig& c) {
  n.optional("min_box_size", c.min_box_size_m);
  n.optional("max_box_length", c.max_box_length_m);
  n.optional("max_box_width", c.max_box_width_m);
  n.optional("max_box_height", c.max_box_height_m);
  n.optional("max_range", c.max_range_m);
  n.optional("map_center", c.map_center_m);
  n.optional("max_map_radius", c.max_map_radius_m);
  n.optional("max_agent_speed", c.max_agent_speed_mps);
  n.check(problems(c));
}

void bind(config::Node& n, FusionConfig& c) {
  n.optional("iou_threshold", c.iou_threshold);
  n.optional("iou", c.iou, config::EnumNames<IouKind>{{"bev", IouKind::kBev}, {"3d", IouKind::k3d}});
  n.optional("merge", c.merge,
             config::EnumNames<MergeStrategy>{{"keep_higher_confidence", MergeStrategy::kKeepHigherConfidence},
                                              {"covariance_weighted", MergeStrategy::kCovarianceWeighted}});
  n.optional("require_same_class", c.require_same_class);
  n.optional("grid_cell", c.grid_cell_m);
  n.optional("default_position_sigma", c.default_position_sigma_m);
  n.optional("candidate_search", c.candidate_search,
             config::EnumNames<CandidateSearch>{{"grid", CandidateSearch::kGrid}, {"all_pairs", CandidateSearch::kAllPairs}});
  n.check(problems(c));
}

void bind(config::Node& n, MotionConfig& c) {
  n.optional("compensate", c.compensate);
  n.optional("track_gate", c.track_gate_m);
  n.optional("max_track_speed", c.max_track_speed_mps);
  n.check(problems(c));
}

void bind(config::Node& n, EgoCheckConfig& c) {
  n.optional("map_utm_offset", c.map_utm_offset_m);
  n.optional("max_pose_disagreement", c.max_pose_disagreement_m);
  n.optional_duration("max_ego_gap", c.max_ego_gap_ns);
  n.check(problems(c));
}

void bind(config::Node& n, PipelineConfig& c) {
  n.optional("sync", c.sync);
  n.optional("projection", c.projection);
  n.optional("motion", c.motion);
  n.optional("fusion", c.fusion);
  n.optional("ego_check", c.ego_check);
  n.optional("reference_agent", c.reference_agent);
  n.check(problems(c));
}

}  // namespace cooptraj::pipeline
