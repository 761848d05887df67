#pragma once
/// @file scripted_drive.hpp
/// The built-in "scripted drive" source of the vertical slice: a CSV of ego
/// poses and already-detected boxes per LiDAR frame, published without the
/// sensor drivers and the detector (`source.kind: scripted`): the way to push
/// hand-made detections through the whole platform (tests, demos, replays of
/// another detector's output).
///
/// Format (one record per line, '#' starts a comment, blank lines ignored):
///
///     ego,<t_s>,<lat_deg>,<lon_deg>,<alt_m>,<roll_rad>,<pitch_rad>,<yaw_rad>,<speed_mps>,<yaw_rate_rps>
///     box,<t_s>,<x_m>,<y_m>,<z_m>,<length_m>,<width_m>,<height_m>,<yaw_rad>,<score>,<class>,<points>
///
/// * `t_s` is the LiDAR capture time [s] relative to the start of the drive;
///   an `ego` record opens a frame, the `box` records with the same `t_s` that
///   follow it belong to that frame.
/// * ego yaw is ENU (0 = east, counter-clockwise positive), like the paper's map frame.
/// * boxes are in the agent's LiDAR frame (x forward, y left, z up).
/// * class is one of unknown, car, truck, pedestrian, cyclist.
///
/// Bad records (wrong field count, non-numeric or NaN values, unknown class, a
/// box without its ego record, time going backwards or repeating) are skipped
/// and counted; everything good is kept.

#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::edge {

/// Ego pose of one frame, as a GNSS/INS would give it.
struct ScriptedEgo {
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
  double roll = 0, pitch = 0, yaw = 0;  ///< [rad], yaw ENU
  double speed_mps = 0;
  double yaw_rate = 0;                  ///< [rad/s]
};

/// One LiDAR frame: when, where the agent was, and what it detected.
struct ScriptedFrame {
  DurationNs t_ns = 0;              ///< capture time since the start of the drive
  ScriptedEgo ego;
  std::vector<DetectedBox> boxes;   ///< LiDAR frame
};

/// What parsing found, for the log and for tests.
struct ParseReport {
  std::size_t records = 0;             ///< non-comment lines seen
  std::size_t skipped = 0;             ///< records skipped as bad
  std::vector<std::string> problems;   ///< "name:line: reason", the first `kMaxProblems`
  static constexpr std::size_t kMaxProblems = 20;
};

/// Parses a scripted drive from `in`; `source_name` prefixes problem messages.
/// Never throws on bad content.
std::vector<ScriptedFrame> parse_scripted_drive(std::istream& in, std::string_view source_name,
                                                ParseReport& report);

}  // namespace cooptraj::edge
