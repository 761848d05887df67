#pragma once
/// @file novatel.hpp
/// NovAtel OEM6/OEM7 logs, ASCII ("#NAMEA,...;...*crc", short "%NAMESA,...")
/// and binary (long header 0xAA 0x44 0x12, short header 0xAA 0x44 0x13), per
/// the OEM7 Commands and Logs Reference. Decoded: BESTPOS, BESTVEL, INSPVA(S),
/// INSPVAX, CORRIMUDATA(S), INSCOV(S), TIME. Other valid logs are reported as
/// kNotFound ("unsupported") so they are counted, not treated as errors.
///
/// Conversions into `GnssSample` conventions (sample.hpp):
/// - azimuth (clockwise from north, deg) -> ENU yaw = pi/2 - azimuth;
/// - NovAtel roll is right-handed about the vehicle's forward axis (right side
///   down > 0): kept; NovAtel pitch is right-handed about the right axis (nose
///   up > 0): negated, since our pitch is about the left axis;
/// - CORRIMUDATA rates are per IMU sample (rad/sample, m/s/sample) in the
///   IMU frame x right, y forward, z up: multiplied by `imu_rate_hz` and
///   rotated into x forward, y left, z up;
/// - BESTPOS / INSPVAX height is above MSL with an undulation: ellipsoid height =
///   MSL height + undulation; INSPVA height is ellipsoidal;
/// - INSCOV attitude covariance (deg^2 about the x right, y forward, z up axes)
///   is reordered to roll, pitch, yaw and converted to rad^2;
/// - GPS week + seconds -> Unix UTC with the leap-second table (gps_time.hpp),
///   only when the header's time status is at least `min_time_status`.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "cooptraj/common/status.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {

/// NovAtel GPS reference time status values (OEM7 table "GPS Reference Time Status").
namespace novatel_time_status {
inline constexpr int kUnknown = 20;
inline constexpr int kApproximate = 60;
inline constexpr int kCoarse = 100;
inline constexpr int kFineSteering = 180;
}  // namespace novatel_time_status

/// Options of the NovAtel parser.
struct NovatelConfig {
  /// Lowest time status whose week/seconds are trusted as sensor time; below
  /// it the sample carries no sensor time. Default COARSE (100).
  int min_time_status = novatel_time_status::kCoarse;
  /// IMU data rate used to scale CORRIMUDATA per-sample values [Hz]
  /// (e.g. 100 for SPAN CPT/ IGM-A1, 125 for HG1700, 200 for ADIS16488).
  double imu_rate_hz = 100.0;
  /// GPS - UTC [s] to use instead of the table (e.g. from a TIME log); nullopt = table.
  std::optional<int> gps_minus_utc_s;
};

/// Header fields common to both encodings.
struct NovatelHeader {
  std::string name;            ///< log name without the A / B / SA suffix, e.g. "BESTPOS"
  std::uint16_t message_id = 0;///< binary message id (0 for ASCII of an unknown name)
  int time_status = 0;         ///< numeric time status (ASCII names are mapped)
  int week = 0;                ///< GPS week
  double seconds = 0;          ///< GPS seconds of week
  bool is_response = false;    ///< a command response, not a log
};

/// Name of a known message id ("BESTPOS" for 42); empty when unknown.
[[nodiscard]] std::string_view novatel_message_name(std::uint16_t message_id) noexcept;
/// FixQuality of a NovAtel position / velocity type value (OEM7 table "Position or Velocity Type").
[[nodiscard]] FixQuality novatel_fix_quality(int position_type) noexcept;
/// Numeric time status of its ASCII name ("FINESTEERING" -> 180), nullopt if unknown.
[[nodiscard]] std::optional<int> novatel_time_status_value(std::string_view name) noexcept;

/// Decodes one complete binary log (sync bytes to CRC). The CRC is checked
/// again. kInvalidArgument: bad sync / CRC / header; kTruncated: fewer bytes
/// than the header announces or a body shorter than the log needs;
/// kNotFound: a valid but unsupported log or a command response.
[[nodiscard]] Result<GnssSample> parse_novatel_binary(std::span<const std::uint8_t> frame,
                                                      const NovatelConfig& config = {});
/// Decodes one ASCII log line ("#..." or "%..." up to the CRC, line end
/// optional). Same status codes as the binary form, plus kInvalidArgument for
/// a malformed field.
[[nodiscard]] Result<GnssSample> parse_novatel_ascii(std::string_view line, const NovatelConfig& config = {});

/// Header of a binary frame only (for statistics of unsupported logs).
[[nodiscard]] Result<NovatelHeader> parse_novatel_binary_header(std::span<const std::uint8_t> frame);

}  // namespace cooptraj::gnss
