#include "cooptraj/pipeline/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/saturating.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::pipeline {
namespace {

constexpr std::size_t kEgoHistory = 32;

bool finite(const EgoState& e) {
  return std::isfinite(e.utm_x) && std::isfinite(e.utm_y) && std::isfinite(e.utm_z) && std::isfinite(e.roll) &&
         std::isfinite(e.pitch) && std::isfinite(e.yaw) && std::isfinite(e.velocity_east) &&
         std::isfinite(e.velocity_north) && std::isfinite(e.velocity_up) && std::isfinite(e.yaw_rate);
}

std::int64_t cell_of(double v_m, double cell_m) {
  return static_cast<std::int64_t>(std::clamp(std::floor(v_m / cell_m), -1e15, 1e15));
}

/// 16 bits per axis (wrapping): a shared key only adds candidates.
std::uint64_t cell_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint16_t>(ix)) << 16U) |
         static_cast<std::uint64_t>(static_cast<std::uint16_t>(iy));
}

}  // namespace

config::Problems problems(const MotionConfig& c) {
  config::Problems out;
  const config::Range<double> positive{0.0, std::numeric_limits<double>::infinity(), true, true};  // finite, > 0
  config::require_in(out, "track_gate", c.track_gate_m, positive);
  config::require_in(out, "max_track_speed", c.max_track_speed_mps, positive);
  return out;
}

config::Problems problems(const EgoCheckConfig& c) {
  config::Problems out;
  if (c.map_utm_offset_m) {
    config::require(out, std::all_of(c.map_utm_offset_m->begin(), c.map_utm_offset_m->end(),
                                     [](double v) { return std::isfinite(v); }),
                    "map_utm_offset", "must be finite");
  }
  config::require_in(out, "max_pose_disagreement", c.max_pose_disagreement_m, config::greater_than(0.0));
  config::require_duration_in(out, "max_ego_gap", c.max_ego_gap_ns, config::greater_than<DurationNs>(0));
  return out;
}

config::Problems problems(const PipelineConfig& c) {
  config::Problems out;
  config::add_problems(out, "sync", problems(c.sync));
  config::add_problems(out, "projection", problems(c.projection));
  config::add_problems(out, "motion", problems(c.motion));
  config::add_problems(out, "fusion", problems(c.fusion));
  config::add_problems(out, "ego_check", problems(c.ego_check));
  return out;
}

void validate(const PipelineConfig& c) { config::throw_if_problems("pipeline", problems(c)); }

FusionPipeline::FusionPipeline(const PipelineConfig& config)
    : config_((validate(config), config)), sync_(config_.sync), fusion_(config_.fusion) {}

std::uint32_t FusionPipeline::intern(const std::string& agent_id) {
  auto it = agent_index_.find(agent_id);
  if (it != agent_index_.end()) return it->second;
  const auto index = static_cast<std::uint32_t>(agent_ids_.size());
  agent_index_.emplace(agent_id, index);
  agent_ids_.push_back(agent_id);
  runtime_.emplace_back();
  return index;
}

Status FusionPipeline::add(DetectionArray frame, TimestampNs receive_ns) {
  const Status s = sync_.add_frame(std::move(frame), receive_ns);
  totals_.sync = sync_.counters();
  return s;
}

Status FusionPipeline::add(const EgoState& ego, TimestampNs receive_ns) {
  (void)receive_ns;  // matched by its sensor stamp, like the frames
  ++totals_.ego_received;
  if (ego.header.agent_id.empty() || !finite(ego)) {
    ++totals_.ego_rejected;
    return {StatusCode::kInvalidArgument, "ego state without agent id or with a non-finite field"};
  }
  if (agent_index_.size() >= config_.sync.max_agents && !agent_index_.contains(ego.header.agent_id)) {
    ++totals_.ego_rejected;
    return {StatusCode::kInvalidArgument, "too many agents; ego state rejected"};
  }
  AgentRuntime& agent = runtime_[intern(ego.header.agent_id)];
  if (!agent.ego.empty() && ego.header.sensor_stamp_ns <= agent.ego.back().header.sensor_stamp_ns) {
    ++totals_.ego_rejected;
    return {StatusCode::kOutOfOrder, "ego state of '" + ego.header.agent_id + "' is not newer than the last"};
  }
  agent.ego.push_back(ego);
  if (agent.ego.size() > kEgoHistory) agent.ego.erase(agent.ego.begin());
  ++agent.ego_states;
  return Status::ok();
}

std::optional<FrameRejection> FusionPipeline::check_frame(AgentRuntime& agent, const DetectionArray& frame) {
  const Pose3D& pose = frame.sensor_pose;
  if (auto reason = check_sensor_pose(pose, config_.projection)) return reason;
  const TimestampNs capture_ns = frame.header.sensor_stamp_ns;
  // Pose jump against the previous frame; the reference moves on either way,
  // so one bad frame costs one frame, not the agent.
  std::optional<FrameRejection> jump;
  if (agent.last_pose && capture_ns > agent.last_pose_ns) {
    const double dist_m = std::hypot(pose.x - agent.last_pose->x, pose.y - agent.last_pose->y, pose.z - agent.last_pose->z);
    if (dist_m > config_.projection.max_agent_speed_mps * to_seconds(saturating_sub(capture_ns, agent.last_pose_ns))) {
      jump = FrameRejection::kPoseJump;
    }
  }
  agent.last_pose = pose;
  agent.last_pose_ns = capture_ns;
  if (jump) return jump;

  if (config_.ego_check.map_utm_offset_m && !agent.ego.empty()) {
    const EgoState* nearest = nullptr;
    DurationNs best = std::numeric_limits<DurationNs>::max();
    for (const EgoState& e : agent.ego) {
      const DurationNs d = saturating_sub(e.header.sensor_stamp_ns, capture_ns);
      const DurationNs gap = d == std::numeric_limits<DurationNs>::min() ? std::numeric_limits<DurationNs>::max()
                                                                        : (d < 0 ? -d : d);
      if (gap < best) {
        best = gap;
        nearest = &e;
      }
    }
    if (nearest && best <= config_.ego_check.max_ego_gap_ns) {
      const auto& offset = *config_.ego_check.map_utm_offset_m;
      const double dt_s = to_seconds(saturating_sub(capture_ns, nearest->header.sensor_stamp_ns));
      // ENU velocity used as map velocity: the grid convergence rotates it by
      // < 3 deg, < 0.1 m over the gap allowed here at highway speed.
      const double ex = nearest->utm_x - offset[0] + nearest->velocity_east * dt_s;
      const double ey = nearest->utm_y - offset[1] + nearest->velocity_north * dt_s;
      if (std::hypot(pose.x - ex, pose.y - ey) > config_.ego_check.max_pose_disagreement_m) {
        return FrameRejection::kPoseDisagreesWithEgo;
      }
    }
  }
  return std::nullopt;
}

void FusionPipeline::compensate_motion(TimestampNs fusion_ns, std::span<const TrackHint> tracks, TickStats& stats) {
  if (!config_.motion.compensate || tracks.empty()) {
    stats.boxes_uncompensated += boxes_.size();
    return;
  }
  const double gate = config_.motion.track_gate_m;
  // Usable hints and their fastest speed bound the search radius.
  double v_max = 0;
  DurationNs max_dt = 0;
  for (const MapBox& b : boxes_) max_dt = std::max(max_dt, saturating_sub(fusion_ns, b.capture_ns));
  std::vector<std::uint32_t> usable;
  usable.reserve(tracks.size());
  std::vector<std::array<double, 2>> at_fusion(tracks.size());
  for (std::uint32_t i = 0; i < tracks.size(); ++i) {
    const TrackHint& h = tracks[i];
    const double speed = std::hypot(h.velocity_x_mps, h.velocity_y_mps);
    if (!std::isfinite(h.x_m) || !std::isfinite(h.y_m) || !std::isfinite(speed) ||
        speed > config_.motion.max_track_speed_mps) {
      continue;
    }
    const double dt_s = to_seconds(saturating_sub(fusion_ns, h.stamp_ns));
    at_fusion[i] = {h.x_m + h.velocity_x_mps * dt_s, h.y_m + h.velocity_y_mps * dt_s};
    if (!std::isfinite(at_fusion[i][0]) || !std::isfinite(at_fusion[i][1])) continue;
    usable.push_back(i);
    v_max = std::max(v_max, speed);
  }
  // A box at capture c matches hint h when |b - (p_h + v_h (c - t_h))| <= gate,
  // i.e. |b + v_h (F - c) - q_h| <= gate with q_h the hint at F: every match lies
  // within gate + v_max (F - c) of b, which one cell of this size covers.
  const double cell = gate + v_max * to_seconds(std::max<DurationNs>(max_dt, 0)) + 1e-6;
  hint_keys_.clear();
  hint_keys_.reserve(usable.size());
  for (const std::uint32_t i : usable) {
    hint_keys_.push_back((cell_key(cell_of(at_fusion[i][0], cell), cell_of(at_fusion[i][1], cell)) << 32U) | i);
  }
  std::sort(hint_keys_.begin(), hint_keys_.end());

  // Boxes in chunks (in parallel when the app provides threads); each box only reads the hints.
  constexpr std::size_t kChunk = 512;
  const std::size_t chunks = (boxes_.size() + kChunk - 1) / kChunk;
  std::vector<std::size_t> compensated(chunks, 0);
  run_parallel(chunks, [&](std::size_t chunk) {
    const std::size_t end = std::min(boxes_.size(), (chunk + 1) * kChunk);
    for (std::size_t b = chunk * kChunk; b < end; ++b) {
      MapBox& m = boxes_[b];
      const double dt_s = to_seconds(saturating_sub(fusion_ns, m.capture_ns));
      const std::int64_t cx = cell_of(m.box.center_x, cell);
      const std::int64_t cy = cell_of(m.box.center_y, cell);
      double best_d2 = gate * gate;
      std::optional<std::uint32_t> best;
      for (std::int64_t ix = cx - 1; ix <= cx + 1; ++ix) {
        for (std::int64_t iy = cy - 1; iy <= cy + 1; ++iy) {
          const std::uint64_t lo = cell_key(ix, iy) << 32U;
          for (auto it = std::lower_bound(hint_keys_.begin(), hint_keys_.end(), lo);
               it != hint_keys_.end() && (*it & 0xFFFFFFFF00000000ULL) == lo; ++it) {
            const auto i = static_cast<std::uint32_t>(*it & 0xFFFFFFFFULL);
            const TrackHint& h = tracks[i];
            const double px = m.box.center_x + h.velocity_x_mps * dt_s - at_fusion[i][0];
            const double py = m.box.center_y + h.velocity_y_mps * dt_s - at_fusion[i][1];
            const double d2 = px * px + py * py;
            if (d2 < best_d2 || (d2 == best_d2 && best && i < *best)) {
              best_d2 = d2;
              best = i;
            }
          }
        }
      }
      if (best) {
        m.box.center_x += tracks[*best].velocity_x_mps * dt_s;
        m.box.center_y += tracks[*best].velocity_y_mps * dt_s;
        ++compensated[chunk];
      }
    }
  });
  std::size_t moved = 0;
  for (const std::size_t c : compensated) moved += c;
  stats.boxes_compensated += moved;
  stats.boxes_uncompensated += boxes_.size() - moved;
}

void FusionPipeline::run_parallel(std::size_t count, const std::function<void(std::size_t)>& body) const {
  if (parallel_for_ && count > 1) {
    parallel_for_(count, body);
    return;
  }
  for (std::size_t i = 0; i < count; ++i) body(i);
}

TickResult FusionPipeline::tick(TimestampNs tick_ns, std::span<const TrackHint> tracks) {
  TickResult result;
  TickStats& stats = result.stats;
  SyncedTick synced = sync_.frames_for_tick(tick_ns);
  stats.tick_ns = synced.tick_ns;
  stats.fusion_ns = synced.fusion_ns;

  boxes_.clear();
  std::vector<const DetectionArray*> accepted;
  std::vector<std::uint32_t> accepted_index;
  for (const SyncedFrame& sf : synced.frames) {
    const DetectionArray& frame = sf.frame;
    const std::uint32_t index = intern(frame.header.agent_id);
    AgentRuntime& agent = runtime_[index];
    stats.boxes_in += frame.boxes.size();
    if (const auto reason = check_frame(agent, frame)) {
      ++stats.rejected[*reason];
      stats.rejected.boxes_in_rejected_frames += frame.boxes.size();
      ++agent.frames_rejected;
      ++agent.frames_rejected_by[static_cast<std::size_t>(*reason)];
      agent.last_frame_rejection = reason;
      agent.frame_convention_flagged = true;
      continue;
    }
    agent.frame_convention_flagged = false;
    ++agent.frames_used;
    accepted.push_back(&frame);
    accepted_index.push_back(index);
    if (frame.header.agent_id == config_.reference_agent) reference_pose_ = frame.sensor_pose;
  }
  // Each agent's frame into the map frame, in parallel; merged in frame order.
  frame_boxes_.resize(std::max(frame_boxes_.size(), accepted.size()));
  frame_rejected_.assign(accepted.size(), RejectionCounts{});
  run_parallel(accepted.size(), [&](std::size_t i) {
    frame_boxes_[i].clear();
    (void)project_frame(*accepted[i], accepted_index[i], config_.projection, frame_boxes_[i],
                        frame_rejected_[i]);  // pose already checked
  });
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    boxes_.insert(boxes_.end(), frame_boxes_[i].begin(), frame_boxes_[i].end());
    stats.rejected.add(frame_rejected_[i]);
    runtime_[accepted_index[i]].boxes_rejected += frame_rejected_[i].total_boxes();
  }
  compensate_motion(synced.fusion_ns, tracks, stats);
  result.batch = fusion_.fuse(boxes_, agent_ids_, synced.fusion_ns);
  stats.fusion = fusion_.last_stats();
  result.T_map_reference = reference_pose_;

  totals_.sync = sync_.counters();
  stats.sync = totals_.sync.since(sync_at_last_tick_);
  sync_at_last_tick_ = totals_.sync;
  totals_.rejected.add(stats.rejected);
  ++totals_.ticks;
  totals_.detections_out += result.batch.detections.size();
  stats.agents = agents();
  for (const AgentReport& a : stats.agents) {
    if (a.flagged) stats.agents_flagged.push_back(a.clock.agent_id);
  }
  return result;
}

std::vector<AgentReport> FusionPipeline::agents() const {
  std::vector<AgentReport> out;
  std::vector<AgentClockStatus> clocks = sync_.agent_status();
  // Agents known only from EgoState have no clock status yet.
  const std::size_t with_clock = clocks.size();  // ordered by agent id
  for (const auto& [id, index] : agent_index_) {
    const auto end = clocks.begin() + static_cast<std::ptrdiff_t>(with_clock);
    const auto it = std::lower_bound(clocks.begin(), end, id,
                                     [](const AgentClockStatus& c, const std::string& k) { return c.agent_id < k; });
    if (it == end || it->agent_id != id) {
      AgentClockStatus c;
      c.agent_id = id;
      clocks.push_back(std::move(c));
    }
  }
  std::sort(clocks.begin(), clocks.end(), [](const auto& a, const auto& b) { return a.agent_id < b.agent_id; });
  out.reserve(clocks.size());
  for (AgentClockStatus& c : clocks) {
    AgentReport r;
    if (const auto it = agent_index_.find(c.agent_id); it != agent_index_.end()) {
      const AgentRuntime& a = runtime_[it->second];
      r.frames_used = a.frames_used;
      r.frames_rejected = a.frames_rejected;
      r.frames_rejected_by = a.frames_rejected_by;
      r.last_frame_rejection = a.last_frame_rejection;
      r.frame_convention_flagged = a.frame_convention_flagged;
      r.boxes_rejected = a.boxes_rejected;
      r.ego_states = a.ego_states;
    }
    r.flagged = c.flagged || r.frame_convention_flagged;
    r.clock = std::move(c);
    out.push_back(std::move(r));
  }
  return out;
}

std::map<std::string, std::uint64_t> AgentReport::frames_rejected_by_reason() const {
  std::map<std::string, std::uint64_t> out;
  for (std::size_t i = 0; i < kArrivalRejectionCount; ++i) {
    if (clock.frames_rejected[i] > 0) out[to_string(static_cast<ArrivalRejection>(i))] += clock.frames_rejected[i];
  }
  for (std::size_t i = 0; i < kFrameRejectionCount; ++i) {
    if (frames_rejected_by[i] > 0) out[to_string(static_cast<FrameRejection>(i))] += frames_rejected_by[i];
  }
  return out;
}

std::uint64_t AgentReport::frames_rejected_total() const {
  std::uint64_t n = frames_rejected;
  for (const std::uint64_t c : clock.frames_rejected) n += c;
  return n;
}

AgentReport frames_since(const AgentReport& now, const AgentReport& before) {
  AgentReport d = now;
  d.clock.frames_received = now.clock.frames_received - before.clock.frames_received;
  for (std::size_t i = 0; i < kArrivalRejectionCount; ++i) {
    d.clock.frames_rejected[i] = now.clock.frames_rejected[i] - before.clock.frames_rejected[i];
  }
  for (std::size_t i = 0; i < kFrameRejectionCount; ++i) {
    d.frames_rejected_by[i] = now.frames_rejected_by[i] - before.frames_rejected_by[i];
  }
  d.frames_rejected = now.frames_rejected - before.frames_rejected;
  d.frames_used = now.frames_used - before.frames_used;
  return d;
}

}  // namespace cooptraj::pipeline
