#pragma once
/// @file ego_state.hpp
/// Turns a stream of `GnssSample`s (position messages and the auxiliary
/// velocity / attitude / covariance / IMU messages between them) into
/// `cooptraj::EgoState`s with UTM coordinates and the map-frame pose.
///
/// Every sample with a position yields one output. Fields the position message
/// does not carry are taken from the latest auxiliary sample if it is at most
/// `max_aux_age_ns` older (by the output stamp); otherwise they stay unset and
/// the output says so (`has_velocity`, `has_attitude`).

#include <optional>
#include <string>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {

/// Which time stamps the output (`EgoState::header.sensor_stamp_ns`).
enum class StampSource : std::uint8_t {
  kSensor,   ///< device time; samples without one fall back to receive time if `fallback_to_other`
  kReceive,  ///< arrival / capture time; falls back to sensor time if `fallback_to_other`
};

/// Options of the ego-state builder.
struct EgoStateConfig {
  StampSource stamp = StampSource::kSensor;
  bool fallback_to_other = true;          ///< false: a sample without the chosen stamp is rejected
  /// Largest stamp difference of auxiliary data merged into a position [ns].
  /// Receivers send a position before the velocity of the same epoch, and
  /// NovAtel BESTVEL is stamped `latency` earlier, so the velocity merged is
  /// usually the previous epoch's: 500 ms covers logs at 2 Hz and faster.
  DurationNs max_aux_age_ns = 500 * kNsPerMs;
  bool include_no_fix = false;           ///< false: positions with FixQuality::kNone are rejected
  std::string agent_id;                  ///< copied into the header
  std::string frame_id = "map";          ///< copied into the header
};

/// One output of the builder.
struct EgoOutput {
  EgoState state;                  ///< yaw = ENU yaw (messages.hpp); header.sensor_stamp_ns = chosen stamp
  bool has_velocity = false;
  bool has_attitude = false;       ///< roll/pitch/yaw all known (INS)
  bool has_heading = false;        ///< yaw known (INS or heading message)
  bool has_map_pose = false;       ///< a map frame was given and the position maps into it
  double map_yaw_rad = kNaN;       ///< yaw in the map frame (grid convergence applied), when has_heading
  Pose T_map_body = Pose::Identity();  ///< when has_map_pose && has_attitude (roll/pitch 0 if only heading)
  std::string source_message;      ///< message that carried the position
  TimestampNs stamp_ns = 0;        ///< the chosen stamp
};

/// Counters of the builder.
struct EgoStateStats {
  std::uint64_t outputs = 0;
  std::uint64_t no_fix = 0;        ///< rejected: FixQuality::kNone
  std::uint64_t no_stamp = 0;      ///< rejected: the chosen stamp is missing and no fallback
  std::uint64_t bad_position = 0;  ///< rejected: NaN / outside UTM
};

/// Assembles ego states. Not thread-safe.
class EgoStateBuilder {
 public:
  /// `map_frame` = nullopt: UTM fields are filled, no map pose.
  explicit EgoStateBuilder(EgoStateConfig config, std::optional<geodesy::MapFrame> map_frame = std::nullopt);

  /// Adds a sample. Returns nullopt for an auxiliary sample (stored for later
  /// positions), an output for a position, or a status when a position is rejected
  /// (kOutOfRange: no fix; kUnavailable: no stamp; kInvalidArgument / kOutOfRange: position).
  std::optional<Result<EgoOutput>> add(const GnssSample& sample);

  [[nodiscard]] const EgoStateStats& stats() const noexcept { return stats_; }

 private:
  struct Aux {
    bool valid = false;
    TimestampNs stamp_ns = 0;
    GnssSample sample;
  };
  [[nodiscard]] bool fresh(const Aux& aux, TimestampNs stamp_ns) const noexcept;
  [[nodiscard]] std::optional<TimestampNs> stamp_of(const GnssSample& sample) const noexcept;

  EgoStateConfig config_;
  std::optional<geodesy::MapFrame> map_frame_;
  Aux velocity_, attitude_, heading_, covariance_, rate_;
  EgoStateStats stats_;
  std::uint32_t sequence_ = 0;
};

}  // namespace cooptraj::gnss
