#pragma once
/// @file types.hpp
/// What the tracker consumes and produces: map-frame detections (already
/// fused across agents and brought to one instant) and tracks. Shared by the
/// late-fusion stage (producer of DetectionBatch), the tracker, the output
/// table and the evaluation tools.

#include <cstdint>
#include <string>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::tracking {

/// One box in the map frame at the batch's instant.
struct Detection {
  double x = 0, y = 0, z = 0;                ///< centre [m], map frame
  double length = 0, width = 0, height = 0;  ///< [m]
  double yaw = 0;                            ///< heading of the length axis [rad], ENU
  float score = 0;                           ///< confidence in [0, 1]
  ObjectClass object_class = ObjectClass::kUnknown;
  Covariance3 position_covariance{};         ///< [m^2]; all zero = unknown (tracker uses its default)
  std::vector<std::string> observed_by;      ///< agents whose boxes produced this detection
  /// Where the sensor that saw the box stood (map frame): the box's faces
  /// towards it were measured, the far ones are a guess (partial view).
  bool has_sensor = false;
  double sensor_x = 0, sensor_y = 0;         ///< [m]
  /// The extents the sensor's returns spanned along the box's length and
  /// width axes; 0 = not given (the whole box was measured). A longer box
  /// was grown away from the sensor (has_sensor) to a typical size: only its
  /// faces towards the sensor are measurements [m].
  double visible_length = 0, visible_width = 0;
  /// The box was measured at the batch stamp + this (a box the fusion stage
  /// could not bring to the batch instant); the tracker compares it with
  /// the track predicted that much earlier [ns].
  DurationNs capture_offset_ns = 0;
};

/// All detections of one fusion instant.
struct DetectionBatch {
  TimestampNs stamp_ns = 0;  ///< the instant every detection refers to
  std::vector<Detection> detections;
};

/// One tracked object at the tracker's current time.
struct Track {
  std::uint64_t id = 0;       ///< unique in a tracker's life, never reused, starts at 1
  TrackStatus status = TrackStatus::kTentative;
  ObjectClass object_class = ObjectClass::kUnknown;
  double score = 0;           ///< track confidence in [0, 1] (used for sAMOTA thresholds)
  double x = 0, y = 0, z = 0;                 ///< [m], map frame
  double velocity_x = 0, velocity_y = 0;      ///< [m/s]
  double acceleration_x = 0, acceleration_y = 0;  ///< [m/s^2]
  double speed = 0;                           ///< [m/s]
  double acceleration = 0;                    ///< along the heading [m/s^2]
  double heading = 0;                         ///< [rad], ENU, (-pi, pi]
  double yaw_rate = 0;                        ///< [rad/s]
  double length = 0, width = 0, height = 0;   ///< smoothed [m]
  Covariance3 position_covariance{};          ///< [m^2]
  std::uint32_t hits = 0;                     ///< updates with a detection
  std::uint32_t age_frames = 0;               ///< batches since birth
  DurationNs time_since_update_ns = 0;        ///< 0 when updated in the latest batch
  int detection_index = -1;                   ///< index in the latest batch it was associated with, -1 = none
  std::vector<std::string> observed_by;       ///< agents of the associated detection in the latest batch
  // Added by the tracker module (fields above are the shared contract).
  std::vector<std::string> observed_by_all;   ///< every agent that ever contributed a detection
  double velocity_z = 0;                      ///< [m/s]
  float last_detection_score = 0;             ///< score of the latest associated detection (raw, unclamped)
  TimestampNs birth_stamp_ns = 0;             ///< batch stamp of the first detection
  bool ever_confirmed = false;                ///< reached kConfirmed at least once
  std::uint32_t heading_flips = 0;            ///< times the heading was turned by pi to match the velocity
};

}  // namespace cooptraj::tracking
