#pragma once
/// @file fusion_engine.hpp
/// The fusion server's core, pure: agent frames in, rows of the paper's
/// output table out. One tick = time sync + projection + late fusion
/// (pipeline) -> multi-object tracking (tracker) -> road model and reference
/// CAV -> rows. The app layer owns the threads and the clock and calls
/// `add` and `tick`.

#include <optional>
#include <string>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/engine/road_model.hpp"
#include "cooptraj/engine/row_builder.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/pipeline/pipeline.hpp"
#include "cooptraj/tracking/tracker.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::engine {

struct EngineConfig {
  pipeline::PipelineConfig pipeline;
  tracking::TrackerConfig tracker;
  RowBuilderConfig rows;
  /// The CAV that distance_sv and the closest distances refer to (the
  /// paper's reference CAV); empty = none, those columns stay empty.
  std::string reference_agent;
  /// How long the reference CAV's latest ego state may be extrapolated [ns].
  DurationNs max_reference_age_ns = 500 * kNsPerMs;
};
/// Binds `pipeline`, `tracker`, `rows` (drop_off_road, confirmed_only), `reference_agent`, `max_reference_age`.
void bind(config::Node& node, EngineConfig& config);
void bind(config::Node& node, RowBuilderConfig& config);

/// Everything one tick produced.
struct EngineTick {
  TimestampNs tick_ns = 0;
  TimestampNs fusion_ns = 0;                 ///< the instant the rows describe
  std::vector<output::OutputRow> rows;
  std::vector<tracking::Track> tracks;       ///< all live tracks (tentative included)
  pipeline::TickStats pipeline;
  RowStats row_stats;
  Status tracker_status;                     ///< not ok when the tracker refused the batch (counted)
  bool reference_known = false;
};

class FusionEngine {
 public:
  /// `road` may be null (no map: the world-model columns stay empty); it must
  /// outlive the engine. Throws cooptraj::ConfigError for a bad configuration.
  FusionEngine(const EngineConfig& config, const geodesy::MapFrame& map_frame, const RoadModel* road);

  /// An agent's frame, received at `receive_ns` (the server's clock).
  Status add(DetectionArray frame, TimestampNs receive_ns);
  /// An agent's ego state; the reference CAV's positions feed the headway columns.
  Status add(const EgoState& ego, TimestampNs receive_ns);

  /// Runs the tick at server time `tick_ns` (see pipeline::SyncConfig for the
  /// cadence and latency budget).
  EngineTick tick(TimestampNs tick_ns);

  [[nodiscard]] const pipeline::FusionPipeline& pipeline() const noexcept { return pipeline_; }
  /// Runs the per-agent conversion of each tick through `parallel_for` (see
  /// pipeline::FusionPipeline::set_parallel_for).
  void set_parallel_for(pipeline::ParallelFor parallel_for) { pipeline_.set_parallel_for(std::move(parallel_for)); }
  [[nodiscard]] const tracking::Tracker& tracker() const noexcept { return tracker_; }
  [[nodiscard]] std::uint64_t tracker_rejections() const noexcept { return tracker_rejections_; }

 private:
  std::optional<ReferencePose> reference_at(TimestampNs t_ns) const;

  EngineConfig config_;
  geodesy::MapFrame map_frame_;
  const RoadModel* road_;
  pipeline::FusionPipeline pipeline_;
  tracking::Tracker tracker_;
  std::vector<pipeline::TrackHint> hints_;
  struct ReferenceSample {
    TimestampNs stamp_ns = 0;
    double x_m = 0, y_m = 0, vx = 0, vy = 0, yaw = 0;
  };
  std::optional<ReferenceSample> reference_;
  std::uint64_t tracker_rejections_ = 0;
};

}  // namespace cooptraj::engine
