#include "cooptraj/pipeline/sync.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/saturating.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::pipeline {

const char* to_string(ArrivalRejection reason) noexcept {
  switch (reason) {
    case ArrivalRejection::kInvalidStamp: return "invalid_stamp";
    case ArrivalRejection::kClockJump: return "clock_jump";
    case ArrivalRejection::kFutureStamp: return "future_stamp";
    case ArrivalRejection::kDuplicate: return "duplicate";
    case ArrivalRejection::kOutOfOrder: return "out_of_order";
    case ArrivalRejection::kTooLate: return "too_late";
  }
  return "unknown";
}

Status FrameSynchronizer::reject(AgentState& agent, ArrivalRejection reason, StatusCode code, std::string message) {
  ++agent.rejected[static_cast<std::size_t>(reason)];
  return {code, std::move(message)};
}

SyncCounters SyncCounters::since(const SyncCounters& b) const {
  SyncCounters d;
  d.frames_received = frames_received - b.frames_received;
  d.frames_accepted = frames_accepted - b.frames_accepted;
  d.frames_used = frames_used - b.frames_used;
  d.late_frames_used = late_frames_used - b.late_frames_used;
  d.frames_too_late = frames_too_late - b.frames_too_late;
  d.frames_expired = frames_expired - b.frames_expired;
  d.frames_superseded = frames_superseded - b.frames_superseded;
  d.duplicates = duplicates - b.duplicates;
  d.out_of_order = out_of_order - b.out_of_order;
  d.future_stamps = future_stamps - b.future_stamps;
  d.clock_inconsistent = clock_inconsistent - b.clock_inconsistent;
  d.buffer_overflows = buffer_overflows - b.buffer_overflows;
  d.rejected_invalid = rejected_invalid - b.rejected_invalid;
  d.ticks_out_of_order = ticks_out_of_order - b.ticks_out_of_order;
  return d;
}

config::Problems problems(const SyncConfig& c) {
  config::Problems out;
  const auto positive = config::greater_than<DurationNs>(0);
  const auto non_negative = config::at_least<DurationNs>(0);
  config::require_duration_in(out, "period", c.period_ns, positive);
  config::require_duration_in(out, "latency_budget", c.latency_budget_ns, non_negative);
  config::require_duration_in(out, "max_frame_age", c.max_frame_age_ns, positive);
  config::require_duration_in(out, "max_future", c.max_future_ns, non_negative);
  config::require_in(out, "max_buffered_frames_per_agent", c.max_buffered_frames_per_agent,
                     config::at_least<std::size_t>(1));
  config::require_in(out, "max_agents", c.max_agents, config::at_least<std::size_t>(1));
  config::add_problems(out, "clock", problems(c.clock));
  return out;
}

void validate(const SyncConfig& c) { config::throw_if_problems("sync", problems(c)); }

FrameSynchronizer::FrameSynchronizer(const SyncConfig& config) : config_(config) { validate(config_); }

Status FrameSynchronizer::add_frame(DetectionArray frame, TimestampNs receive_ns) {
  ++counters_.frames_received;
  if (frame.header.agent_id.empty()) {
    ++counters_.rejected_invalid;
    return {StatusCode::kInvalidArgument, "frame without agent id"};
  }
  auto it = agents_.find(frame.header.agent_id);
  if (it == agents_.end()) {
    if (agents_.size() >= config_.max_agents) {
      ++counters_.rejected_invalid;
      return {StatusCode::kInvalidArgument, "too many agents; frame of '" + frame.header.agent_id + "' rejected"};
    }
    it = agents_.emplace(frame.header.agent_id, AgentState(config_.clock)).first;
  }
  AgentState& agent = it->second;
  ++agent.frames_received;
  const TimestampNs capture_ns = frame.header.sensor_stamp_ns;
  agent.last_receive_ns = receive_ns;
  DurationNs sample_ns = 0;  // receive - capture
  if (__builtin_sub_overflow(receive_ns, capture_ns, &sample_ns)) {
    ++counters_.rejected_invalid;
    return reject(agent, ArrivalRejection::kInvalidStamp, StatusCode::kInvalidArgument,
                  "capture stamp of '" + frame.header.agent_id + "' is absurd");
  }

  // The clock estimate sees every frame first, so that a jump can be confirmed
  // even while the jumped frames are being rejected below.
  const OffsetVerdict verdict = agent.clock.add(sample_ns);
  if (verdict == OffsetVerdict::kJumpConfirmed) agent.newest_capture_ns.reset();
  if (verdict == OffsetVerdict::kEarly) {
    ++counters_.clock_inconsistent;
    return reject(agent, ArrivalRejection::kClockJump, StatusCode::kOutOfOrder,
                  "capture stamp of '" + frame.header.agent_id + "' jumped ahead of its clock offset");
  }
  if (sample_ns < -config_.max_future_ns) {  // capture later than arrival + max_future
    ++counters_.future_stamps;
    return reject(agent, ArrivalRejection::kFutureStamp, StatusCode::kOutOfRange,
                  "capture stamp of '" + frame.header.agent_id + "' lies " + std::to_string(-sample_ns / kNsPerMs) +
                      " ms after its arrival (sync.max_future " + std::to_string(config_.max_future_ns / kNsPerMs) +
                      " ms)");
  }
  if (agent.newest_capture_ns) {
    if (capture_ns == *agent.newest_capture_ns) {
      ++counters_.duplicates;
      return reject(agent, ArrivalRejection::kDuplicate, StatusCode::kOutOfOrder,
                    "duplicate frame of '" + frame.header.agent_id + "'");
    }
    if (capture_ns < *agent.newest_capture_ns) {
      ++counters_.out_of_order;
      return reject(agent, ArrivalRejection::kOutOfOrder, StatusCode::kOutOfOrder,
                    "out-of-order frame of '" + frame.header.agent_id + "'");
    }
  }
  if (last_fusion_ns_ && capture_ns <= saturating_sub(*last_fusion_ns_, config_.max_frame_age_ns)) {
    ++counters_.frames_too_late;
    return reject(agent, ArrivalRejection::kTooLate, StatusCode::kOutOfRange,
                  "frame of '" + frame.header.agent_id + "' is beyond the fusion horizon");
  }
  // Sorted insert: after a confirmed jump back the buffer may hold newer stamps.
  auto pos = std::lower_bound(agent.frames.begin(), agent.frames.end(), capture_ns,
                              [](const Buffered& b, TimestampNs t) { return b.frame.header.sensor_stamp_ns < t; });
  if (pos != agent.frames.end() && pos->frame.header.sensor_stamp_ns == capture_ns) {
    ++counters_.duplicates;
    return reject(agent, ArrivalRejection::kDuplicate, StatusCode::kOutOfOrder,
                  "duplicate frame of '" + frame.header.agent_id + "'");
  }
  agent.frames.insert(pos, Buffered{std::move(frame), receive_ns});
  if (!agent.newest_capture_ns || capture_ns > *agent.newest_capture_ns) agent.newest_capture_ns = capture_ns;
  if (agent.frames.size() > config_.max_buffered_frames_per_agent) {
    agent.frames.erase(agent.frames.begin());
    ++counters_.buffer_overflows;
  }
  ++counters_.frames_accepted;
  return Status::ok();
}

SyncedTick FrameSynchronizer::frames_for_tick(TimestampNs tick_ns) {
  SyncedTick out;
  out.tick_ns = tick_ns;
  out.fusion_ns = saturating_sub(tick_ns, config_.latency_budget_ns);
  if (last_tick_ns_ && tick_ns <= *last_tick_ns_) {
    ++counters_.ticks_out_of_order;
    return out;
  }
  const std::optional<TimestampNs> previous_fusion_ns = last_fusion_ns_;
  const TimestampNs oldest_ok_ns = saturating_sub(out.fusion_ns, config_.max_frame_age_ns);  // exclusive
  for (auto& [id, agent] : agents_) {
    auto& frames = agent.frames;
    // [begin, first_in) too late; [first_in, first_future) inside the horizon.
    const auto first_in = std::find_if(frames.begin(), frames.end(), [&](const Buffered& b) {
      return b.frame.header.sensor_stamp_ns > oldest_ok_ns;
    });
    const auto first_future = std::find_if(first_in, frames.end(), [&](const Buffered& b) {
      return b.frame.header.sensor_stamp_ns > out.fusion_ns;
    });
    counters_.frames_expired += static_cast<std::uint64_t>(first_in - frames.begin());
    if (first_future != first_in) {
      counters_.frames_superseded += static_cast<std::uint64_t>(first_future - first_in - 1);
      Buffered& chosen = *(first_future - 1);
      SyncedFrame synced;
      synced.late = previous_fusion_ns && chosen.frame.header.sensor_stamp_ns <= *previous_fusion_ns;
      synced.receive_ns = chosen.receive_ns;
      synced.frame = std::move(chosen.frame);
      ++counters_.frames_used;
      if (synced.late) ++counters_.late_frames_used;
      out.frames.push_back(std::move(synced));
    }
    frames.erase(frames.begin(), first_future);
  }
  last_tick_ns_ = tick_ns;
  last_fusion_ns_ = out.fusion_ns;
  return out;
}

std::vector<AgentClockStatus> FrameSynchronizer::agent_status() const {
  std::vector<AgentClockStatus> out;
  out.reserve(agents_.size());
  for (const auto& [id, agent] : agents_) {
    AgentClockStatus s;
    s.agent_id = id;
    s.receive_delay_ns = agent.clock.offset_ns();
    s.offset_suspicious = agent.clock.offset_suspicious();
    s.clock_unsettled = agent.clock.unsettled();
    s.clock_jumps = agent.clock.jumps();
    s.flagged = s.offset_suspicious || s.clock_unsettled || s.clock_jumps > 0;
    s.newest_capture_ns = agent.newest_capture_ns;
    s.last_receive_ns = agent.last_receive_ns;
    s.buffered_frames = agent.frames.size();
    s.frames_received = agent.frames_received;
    s.frames_rejected = agent.rejected;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace cooptraj::pipeline
