#include "cooptraj/engine/fusion_engine.hpp"

#include <cmath>

#include "cooptraj/config/config.hpp"

namespace cooptraj::engine {

void bind(config::Node& node, RowBuilderConfig& c) {
  node.optional("drop_off_road", c.drop_off_road);
  node.optional("confirmed_only", c.confirmed_only);
  node.optional("person_road_margin_m", c.person_road_margin_m, config::Range{0.0, 50.0});
  node.optional("heading_from_lane_below_mps", c.heading_from_lane_below_mps, config::Range{0.0, 10.0});
}

void bind(config::Node& node, EngineConfig& c) {
  node.optional("pipeline", c.pipeline);
  node.optional("tracker", c.tracker);
  node.optional("rows", c.rows);
  node.optional("reference_agent", c.reference_agent);
  node.optional_duration("max_reference_age", c.max_reference_age_ns);
}

FusionEngine::FusionEngine(const EngineConfig& config, const geodesy::MapFrame& map_frame, const RoadModel* road)
    : config_(config), map_frame_(map_frame), road_(road), pipeline_(config.pipeline), tracker_(config.tracker) {}

Status FusionEngine::add(DetectionArray frame, TimestampNs receive_ns) {
  return pipeline_.add(std::move(frame), receive_ns);
}

Status FusionEngine::add(const EgoState& ego, TimestampNs receive_ns) {
  Status status = pipeline_.add(ego, receive_ns);
  if (!config_.reference_agent.empty() && ego.header.agent_id == config_.reference_agent) {
    const auto p = map_frame_.try_to_map({ego.latitude_deg, ego.longitude_deg, ego.altitude_m});
    if (p.is_ok() && std::isfinite(ego.velocity_east) && std::isfinite(ego.velocity_north) && std::isfinite(ego.yaw) &&
        (!reference_ || ego.header.sensor_stamp_ns > reference_->stamp_ns)) {
      reference_ = ReferenceSample{ego.header.sensor_stamp_ns, p->x(), p->y(), ego.velocity_east, ego.velocity_north,
                                   ego.yaw};
    }
  }
  return status;
}

std::optional<ReferencePose> FusionEngine::reference_at(TimestampNs t_ns) const {
  if (!reference_) return std::nullopt;
  const DurationNs age = t_ns - reference_->stamp_ns;
  if (std::abs(age) > config_.max_reference_age_ns) return std::nullopt;
  // Constant velocity over the (short) gap between its fix and the fusion instant.
  const double dt = to_seconds(age);
  return ReferencePose{reference_->x_m + reference_->vx * dt, reference_->y_m + reference_->vy * dt, reference_->yaw};
}

EngineTick FusionEngine::tick(TimestampNs tick_ns) {
  EngineTick out;
  out.tick_ns = tick_ns;
  pipeline::TickResult fused = pipeline_.tick(tick_ns, hints_);
  out.fusion_ns = fused.batch.stamp_ns;
  out.pipeline = std::move(fused.stats);

  out.tracker_status = tracker_.update(fused.batch);
  if (!out.tracker_status) ++tracker_rejections_;
  out.tracks = tracker_.tracks();

  // The tracks' velocities bring next tick's boxes to its fusion instant.
  hints_.clear();
  hints_.reserve(out.tracks.size());
  for (const auto& t : out.tracks) {
    hints_.push_back({t.x, t.y, t.velocity_x, t.velocity_y, tracker_.stamp_ns()});
  }

  const auto reference = reference_at(out.fusion_ns);
  out.reference_known = reference.has_value();
  out.rows = build_rows(out.tracks, out.fusion_ns, config_.rows, road_, reference, out.row_stats);
  return out;
}

}  // namespace cooptraj::engine
