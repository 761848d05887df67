#pragma once
/// @file pipeline.hpp
/// The fusion server's pure core, "frames in, fused detections out":
///
///     add(frame) ... add(ego) ...              (any order, any agent)
///     tick(t):  synchronise by capture time    (sync.hpp)
///               check and project to the map   (projection.hpp)
///               bring boxes to the fusion instant with the tracks' velocities
///               late-fuse across agents        (late_fusion.hpp)
///            -> DetectionBatch at t - latency_budget, plus statistics
///
/// Motion to the fusion instant. A box is placed in the map through its
/// agent's pose at capture time (so the agent's own motion up to the capture
/// is already accounted for); the object itself moved between capture c and
/// the fusion instant F. Its velocity is not in the detection, so it comes
/// from the tracker's tracks of the previous tick (`TrackHint`): the box is
/// matched to the nearest hint predicted to c, within `track_gate_m`, and
/// moved by v * (F - c). A box with no hint stays where it was captured
/// (counted as uncompensated). The moved boxes serve the late fusion (which
/// boxes of different agents are one object); the tracker gets each kept box
/// as measured, with its capture time, and compares it with the track it
/// associates it with at that time.
///
/// EgoState. Each agent's GNSS/INS state is kept; when `ego_check` has the
/// map's UTM offset, a frame whose sensor pose is farther than
/// `max_pose_disagreement_m` (horizontally) from the agent's EgoState
/// position at capture time (extrapolated from the nearest sample with its
/// velocity) is rejected as a frame-convention error.
///
/// Bad input never throws after construction: it is rejected, counted by
/// reason and reported per tick and per agent. Time is always a parameter;
/// no threads, no clock.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/pipeline/late_fusion.hpp"
#include "cooptraj/pipeline/projection.hpp"
#include "cooptraj/pipeline/sync.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::pipeline {

/// A track of the previous tick, as the motion source for boxes (map frame).
struct TrackHint {
  double x_m = 0, y_m = 0;                    ///< position at stamp_ns [m]
  double velocity_x_mps = 0, velocity_y_mps = 0;  ///< [m/s]
  TimestampNs stamp_ns = 0;                   ///< instant of the position [ns]
};

/// Settings of the motion compensation.
struct MotionConfig {
  bool compensate = true;             ///< move boxes to the fusion instant with the hints' velocities
  double track_gate_m = 2.5;          ///< max distance box - hint at capture time [m], > 0
  double max_track_speed_mps = 70.0;  ///< hints faster than this (or non-finite) are ignored [m/s], > 0
};

/// Settings of the EgoState consistency check.
struct EgoCheckConfig {
  /// UTM (easting, northing, altitude) of the map origin [m], i.e.
  /// geodesy::MapFrame::utm_offset_m(); unset = check off. EgoState gives
  /// UTM, the frames' sensor poses give map coordinates.
  std::optional<std::array<double, 3>> map_utm_offset_m;
  double max_pose_disagreement_m = 15.0;          ///< horizontal [m], > 0
  DurationNs max_ego_gap_ns = 500 * kNsPerMs;     ///< nearest EgoState must be this close to the capture [ns], > 0
};

/// Everything the pipeline needs.
struct PipelineConfig {
  SyncConfig sync;
  ProjectionConfig projection;
  MotionConfig motion;
  FusionConfig fusion;
  EgoCheckConfig ego_check;
  /// Agent whose LiDAR frame `TickResult::T_map_reference` reports (the
  /// paper's CAV2); empty = none.
  std::string reference_agent;
};

/// Reads a `MotionConfig` (keys: compensate, track_gate, max_track_speed).
void bind(config::Node& node, MotionConfig& config);
/// Reads an `EgoCheckConfig` (keys: map_utm_offset, max_pose_disagreement, max_ego_gap).
void bind(config::Node& node, EgoCheckConfig& config);
/// Reads a `PipelineConfig` (keys: sync, projection, motion, fusion, ego_check, reference_agent).
void bind(config::Node& node, PipelineConfig& config);
/// The unusable values of each struct by YAML key (see config::Problem); a
/// PipelineConfig's are its sections' with the section's key in front ("sync.period").
[[nodiscard]] config::Problems problems(const MotionConfig& config);
[[nodiscard]] config::Problems problems(const EgoCheckConfig& config);
[[nodiscard]] config::Problems problems(const PipelineConfig& config);
/// Throws cooptraj::ConfigError "pipeline: <key>: <problem>" for the first of `problems(config)`.
void validate(const PipelineConfig& config);

/// Per-agent state, for status.
struct AgentReport {
  AgentClockStatus clock;               ///< offset estimate and clock flags
  std::uint64_t frames_used = 0;        ///< frames that reached projection
  std::uint64_t frames_rejected = 0;    ///< frames rejected by projection checks
  std::array<std::uint64_t, kFrameRejectionCount> frames_rejected_by{};  ///< the same, indexed by FrameRejection
  std::optional<FrameRejection> last_frame_rejection;  ///< reason of the latest rejected frame
  bool frame_convention_flagged = false;  ///< the agent's latest frame was rejected for its pose
  std::uint64_t boxes_rejected = 0;     ///< single boxes rejected
  std::uint64_t ego_states = 0;         ///< EgoStates accepted
  bool flagged = false;                 ///< clock.flagged || frame_convention_flagged

  /// Frames rejected, at arrival (clock.frames_rejected) or by projection checks, by reason name
  /// (to_string of ArrivalRejection / FrameRejection); reasons with no frame are left out.
  [[nodiscard]] std::map<std::string, std::uint64_t> frames_rejected_by_reason() const;
  /// Every frame rejected, at arrival or by projection.
  [[nodiscard]] std::uint64_t frames_rejected_total() const;
  /// The agent sent frames and every one was rejected (none reached the fusion).
  [[nodiscard]] bool every_frame_rejected() const {
    return clock.frames_received > 0 && frames_rejected_total() >= clock.frames_received;
  }
};

/// The frames of `now` minus those of `before` (the same agent earlier), for a
/// status period: received, rejected by reason, used. Other fields are `now`'s.
[[nodiscard]] AgentReport frames_since(const AgentReport& now, const AgentReport& before);

/// Cumulative counters of a pipeline.
struct PipelineTotals {
  SyncCounters sync;
  RejectionCounts rejected;
  std::uint64_t ego_received = 0;
  std::uint64_t ego_rejected = 0;  ///< no agent id, non-finite field, out of order
  std::uint64_t ticks = 0;
  std::uint64_t detections_out = 0;
};

/// What one tick did.
struct TickStats {
  TimestampNs tick_ns = 0;
  TimestampNs fusion_ns = 0;
  SyncCounters sync;               ///< frame events since the previous tick, this tick included
  RejectionCounts rejected;        ///< frames and boxes rejected in this tick
  std::size_t boxes_in = 0;        ///< boxes in the frames used
  std::size_t boxes_compensated = 0;    ///< moved to the fusion instant with a hint's velocity
  std::size_t boxes_uncompensated = 0;  ///< no hint: left at the capture position
  FusionStats fusion;              ///< the late fusion of this tick
  std::vector<std::string> agents_flagged;  ///< agents with a clock or frame-convention flag
  std::vector<AgentReport> agents;          ///< every agent's state after this tick (clock offset, flags, counts)
};

/// The result of one tick.
struct TickResult {
  tracking::DetectionBatch batch;  ///< map frame, stamp = fusion instant
  TickStats stats;
  /// Sensor pose (T_map_lidar) of `reference_agent` at the capture time of
  /// its newest frame used so far; with `express_in_frame` it expresses the
  /// batch in that agent's frame (the paper's CAV2 coordinate).
  std::optional<Pose3D> T_map_reference;
};

/// Runs body(i) for every i in [0, count), possibly on several threads, and
/// returns when all are done (the app's thread pool: app::ParallelFor).
using ParallelFor = std::function<void(std::size_t count, const std::function<void(std::size_t)>& body)>;

/// The pure fusion pipeline (see file comment).
class FusionPipeline {
 public:
  /// Lets the per-agent work of a tick (projecting each frame's boxes into the
  /// map frame, moving them to the fusion instant) run through
  /// `parallel_for`; the results are the same as sequential. Empty (the
  /// default) = sequential.
  void set_parallel_for(ParallelFor parallel_for) { parallel_for_ = std::move(parallel_for); }

  /// @throws cooptraj::ConfigError for an invalid config.
  explicit FusionPipeline(const PipelineConfig& config);

  /// Offers a frame that arrived at server time `receive_ns` (see sync.hpp
  /// for what is rejected). Never throws.
  Status add(DetectionArray frame, TimestampNs receive_ns);
  /// Offers an agent's GNSS/INS state. Non-finite fields, an empty agent id
  /// or a stamp not after the agent's newest are rejected and counted.
  Status add(const EgoState& ego, TimestampNs receive_ns);

  /// Fuses at server time `tick_ns` (fusion instant tick_ns -
  /// latency_budget_ns). `tracks`: the tracker's tracks of the previous tick
  /// as motion hints (may be empty).
  TickResult tick(TimestampNs tick_ns, std::span<const TrackHint> tracks = {});

  /// Per-agent status, ordered by agent id.
  [[nodiscard]] std::vector<AgentReport> agents() const;
  [[nodiscard]] const PipelineTotals& totals() const noexcept { return totals_; }
  [[nodiscard]] const PipelineConfig& config() const noexcept { return config_; }

 private:
  struct AgentRuntime {
    std::uint64_t frames_used = 0;
    std::uint64_t frames_rejected = 0;
    std::array<std::uint64_t, kFrameRejectionCount> frames_rejected_by{};
    std::uint64_t boxes_rejected = 0;
    std::optional<FrameRejection> last_frame_rejection;
    bool frame_convention_flagged = false;
    std::optional<Pose3D> last_pose;
    TimestampNs last_pose_ns = 0;
    std::vector<EgoState> ego;  ///< ascending sensor stamp, at most kEgoHistory
    std::uint64_t ego_states = 0;
  };
  std::uint32_t intern(const std::string& agent_id);
  std::optional<FrameRejection> check_frame(AgentRuntime& agent, const DetectionArray& frame);
  void compensate_motion(TimestampNs fusion_ns, std::span<const TrackHint> tracks, TickStats& stats);

  void run_parallel(std::size_t count, const std::function<void(std::size_t)>& body) const;

  PipelineConfig config_;
  ParallelFor parallel_for_;
  std::vector<std::vector<MapBox>> frame_boxes_;   ///< per accepted frame of a tick
  std::vector<RejectionCounts> frame_rejected_;    ///< per accepted frame of a tick
  FrameSynchronizer sync_;
  LateFusion fusion_;
  std::map<std::string, std::uint32_t, std::less<>> agent_index_;
  std::vector<std::string> agent_ids_;     ///< by index
  std::vector<AgentRuntime> runtime_;      ///< by index
  std::optional<Pose3D> reference_pose_;
  PipelineTotals totals_;
  SyncCounters sync_at_last_tick_;
  // Scratch, reused between ticks.
  std::vector<MapBox> boxes_;
  std::vector<std::uint64_t> hint_keys_;
};

}  // namespace cooptraj::pipeline
