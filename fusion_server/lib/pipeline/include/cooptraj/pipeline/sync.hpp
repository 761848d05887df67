#pragma once
/// @file sync.hpp
/// Time synchronisation of the late fusion (paper sec. "Project objects into
/// one common coordinate": the boxes are "temporally synchronized according
/// to the timestamp of the LiDAR frames"). Frames are matched by their LiDAR
/// capture time (`header.sensor_stamp_ns`), never by arrival.
///
/// Timing model. The server ticks at a fixed cadence (`period_ns`, 10 Hz by
/// default) on its own receive clock. A tick at server time `tick_ns` fuses
/// at the instant
///
///     fusion_ns = tick_ns - latency_budget_ns
///
/// so that frames captured up to `fusion_ns` have had `latency_budget_ns` to
/// arrive. For each agent a tick takes the most recent buffered frame whose
/// capture time c satisfies
///
///     fusion_ns - max_frame_age_ns < c <= fusion_ns          (the horizon)
///
/// Older buffered frames of that agent are "superseded" (dropped, counted);
/// frames with c > fusion_ns stay buffered for a later tick; buffered frames
/// with c <= fusion_ns - max_frame_age_ns have "expired" (dropped, counted). Every
/// frame is used at most once. A used frame is "late" when its capture time
/// is not after the previous tick's fusion instant (it missed the tick that
/// should have carried it, but is still inside the horizon).
/// Accounting: frames_received = frames_accepted + every arrival rejection;
/// frames_accepted = frames_used + frames_superseded + frames_expired +
/// buffer_overflows + frames still buffered.
///
/// Per agent, a frame is rejected (and counted) at arrival when its capture
/// time equals (duplicate) or precedes (out of order) the newest frame
/// accepted from that agent, lies already beyond the horizon of the latest
/// tick (too late), lies more than `max_future_ns` after its arrival (future
/// stamp: the agent's clock is ahead), is so far from its arrival that
/// receive - capture overflows (invalid), or is `kEarly` for the agent's clock
/// offset estimate (its capture stamp jumped forward; see clock_offset.hpp).
/// A confirmed clock jump resets the agent's ordering, so an agent whose
/// clock stepped back recovers. Agents may join at any time, stall and
/// return. No agent's problem affects another agent's frames.
/// Pure: time is always a parameter; no threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/config/problems.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/pipeline/clock_offset.hpp"

namespace cooptraj::pipeline {

/// Settings of the frame synchroniser.
struct SyncConfig {
  DurationNs period_ns = 100 * kNsPerMs;          ///< fusion cadence (10 Hz) [ns], > 0
  DurationNs latency_budget_ns = 150 * kNsPerMs;  ///< fusion instant = tick - budget [ns], >= 0
  DurationNs max_frame_age_ns = 300 * kNsPerMs;   ///< horizon before the fusion instant [ns], > 0
  DurationNs max_future_ns = 50 * kNsPerMs;       ///< capture may lead arrival by at most this [ns], >= 0
  std::size_t max_buffered_frames_per_agent = 32;  ///< oldest dropped beyond this [-], >= 1
  std::size_t max_agents = 4096;                   ///< frames of further agents are rejected [-], >= 1
  ClockOffsetConfig clock;                         ///< per-agent clock-offset estimate
};

/// Reads a `SyncConfig` (keys: period, latency_budget, max_frame_age,
/// max_future, max_buffered_frames_per_agent, max_agents, clock).
void bind(config::Node& node, SyncConfig& config);

/// The unusable values of `config` by YAML key ("period", "clock.window"; see config::Problem).
[[nodiscard]] config::Problems problems(const SyncConfig& config);
/// Throws cooptraj::ConfigError "sync: <key>: <problem>" for the first of `problems(config)`.
void validate(const SyncConfig& config);

/// Why a frame of a known agent was rejected at arrival (see the file comment).
enum class ArrivalRejection : std::uint8_t {
  kInvalidStamp = 0,  ///< receive - capture overflows
  kClockJump,         ///< capture stamp jumped forward against the agent's clock offset
  kFutureStamp,       ///< capture more than max_future after arrival
  kDuplicate,         ///< capture time equal to an accepted frame's
  kOutOfOrder,        ///< capture time before the agent's newest
  kTooLate,           ///< beyond the horizon of the latest tick
};
inline constexpr std::size_t kArrivalRejectionCount = 6;
/// "invalid_stamp", "clock_jump", "future_stamp", "duplicate", "out_of_order", "too_late".
const char* to_string(ArrivalRejection reason) noexcept;

/// Frame counters of the synchroniser (cumulative, or per tick as a difference).
struct SyncCounters {
  std::uint64_t frames_received = 0;       ///< every add_frame call
  std::uint64_t frames_accepted = 0;       ///< buffered for a tick
  std::uint64_t frames_used = 0;           ///< handed to a tick
  std::uint64_t late_frames_used = 0;      ///< of those, late but within the horizon
  std::uint64_t frames_too_late = 0;       ///< beyond the horizon of the latest tick at arrival
  std::uint64_t frames_expired = 0;        ///< buffered, but aged out of the horizon before a tick took them
  std::uint64_t frames_superseded = 0;     ///< a newer frame of the agent was used in the same tick
  std::uint64_t duplicates = 0;            ///< capture time equal to the agent's newest
  std::uint64_t out_of_order = 0;          ///< capture time before the agent's newest
  std::uint64_t future_stamps = 0;         ///< capture more than max_future after arrival
  std::uint64_t clock_inconsistent = 0;    ///< capture stamp jumped forward against the agent's offset
  std::uint64_t buffer_overflows = 0;      ///< oldest buffered frame dropped for space
  std::uint64_t rejected_invalid = 0;      ///< empty agent id, or too many agents
  std::uint64_t ticks_out_of_order = 0;    ///< tick() called with a time not after the previous one

  /// Field-wise this - before.
  [[nodiscard]] SyncCounters since(const SyncCounters& before) const;
  bool operator==(const SyncCounters&) const = default;
};

/// Clock and stream state of one agent, for status.
struct AgentClockStatus {
  std::string agent_id;
  /// median(receive - capture) [ns]: latency plus the agent clock's offset from ours; empty before any frame
  std::optional<DurationNs> receive_delay_ns;
  bool offset_suspicious = false;             ///< |offset| > clock.max_abs_offset_ns
  bool clock_unsettled = false;               ///< recent samples disagree with the median
  std::uint64_t clock_jumps = 0;              ///< confirmed clock jumps [-]
  bool flagged = false;                       ///< suspicious || unsettled || jumped at least once
  std::optional<TimestampNs> newest_capture_ns;  ///< newest accepted capture time [ns]
  std::optional<TimestampNs> last_receive_ns;    ///< server time of the newest frame [ns]
  std::size_t buffered_frames = 0;
  std::uint64_t frames_received = 0;  ///< every frame of the agent offered
  std::array<std::uint64_t, kArrivalRejectionCount> frames_rejected{};  ///< at arrival, indexed by ArrivalRejection
};

/// One frame chosen for a tick.
struct SyncedFrame {
  DetectionArray frame;
  TimestampNs receive_ns = 0;  ///< server receive time [ns]
  bool late = false;           ///< capture time <= the previous tick's fusion instant
};

/// What one tick fuses.
struct SyncedTick {
  TimestampNs tick_ns = 0;    ///< server time of the tick [ns]
  TimestampNs fusion_ns = 0;  ///< tick_ns - latency_budget_ns [ns]
  std::vector<SyncedFrame> frames;  ///< at most one per agent, ordered by agent id
};

/// The first multiple of `period_ns` (> 0) at or after `t_ns` [ns]: the
/// fusion cadence grid, shared by the synchronizer and the tick schedule.
[[nodiscard]] inline TimestampNs grid_tick_at_or_after(TimestampNs t_ns, DurationNs period_ns) noexcept {
  TimestampNs q = t_ns / period_ns;  // truncates toward zero
  if (q * period_ns < t_ns) ++q;
  return q * period_ns;
}

/// Buffers frames per agent and hands each tick its frames (see file comment).
class FrameSynchronizer {
 public:
  /// @throws cooptraj::ConfigError for an invalid config (see validate).
  explicit FrameSynchronizer(const SyncConfig& config);

  /// Offers one frame that arrived at server time `receive_ns`. Ok when
  /// buffered; otherwise kInvalidArgument (no agent id, too many agents),
  /// kOutOfOrder (duplicate, out of order, clock jumped forward), kOutOfRange
  /// (too late, future stamp). Every outcome is counted.
  Status add_frame(DetectionArray frame, TimestampNs receive_ns);

  /// The frames of the tick at server time `tick_ns` (see file comment).
  /// A `tick_ns` not after the previous tick's gives no frames and is counted.
  SyncedTick frames_for_tick(TimestampNs tick_ns);

  /// Cumulative counters.
  [[nodiscard]] const SyncCounters& counters() const noexcept { return counters_; }
  /// One entry per agent ever seen, ordered by agent id.
  [[nodiscard]] std::vector<AgentClockStatus> agent_status() const;
  /// Server time of the first tick at or after `t_ns` on the cadence grid
  /// (multiples of period_ns since the epoch) [ns].
  [[nodiscard]] TimestampNs next_tick_at_or_after(TimestampNs t_ns) const {
    return grid_tick_at_or_after(t_ns, config_.period_ns);
  }
  [[nodiscard]] const SyncConfig& config() const noexcept { return config_; }

 private:
  struct Buffered {
    DetectionArray frame;
    TimestampNs receive_ns = 0;
  };
  struct AgentState {
    explicit AgentState(const ClockOffsetConfig& c) : clock(c) {}
    ClockOffsetEstimator clock;
    std::vector<Buffered> frames;  ///< ascending capture time
    std::optional<TimestampNs> newest_capture_ns;
    std::optional<TimestampNs> last_receive_ns;
    std::uint64_t frames_received = 0;
    std::array<std::uint64_t, kArrivalRejectionCount> rejected{};
  };
  /// Counts `reason` for `agent` and returns the rejection.
  static Status reject(AgentState& agent, ArrivalRejection reason, StatusCode code, std::string message);

  SyncConfig config_;
  std::map<std::string, AgentState, std::less<>> agents_;
  std::optional<TimestampNs> last_tick_ns_;
  std::optional<TimestampNs> last_fusion_ns_;
  SyncCounters counters_;
};

}  // namespace cooptraj::pipeline
