#pragma once
/// @file sample.hpp
/// `GnssSample`: one decoded GNSS/INS message in CoopTraj's conventions, the
/// common output of every parser (NovAtel, NMEA, INS CSV, ROS bags).
///
/// Conventions (whatever the device uses, the parsers convert to these):
/// - position: WGS84 latitude/longitude [deg], height above the ellipsoid [m];
/// - velocity: local east/north/up [m/s];
/// - attitude: body frame x forward, y left, z up, in local ENU;
///   R_enu_body = Rz(yaw)·Ry(pitch)·Rx(roll) (README "Frames"), so roll > 0 =
///   right side down, pitch > 0 = nose DOWN (right-handed about y left), yaw
///   0 = east, counter-clockwise [rad];
/// - covariances: ENU [m^2], [(m/s)^2], roll/pitch/yaw [rad^2];
/// - time: int64 ns since the Unix epoch (UTC), GPS time already corrected for
///   leap seconds.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::gnss {

/// Wire protocol a sample came from.
enum class Protocol : std::uint8_t { kNovatelAscii, kNovatelBinary, kNmea, kInsCsv, kRosbag, kOxtsNcom };

/// "novatel-ascii", "novatel-binary", "nmea", "ins-csv", "rosbag", "oxts-ncom".
const char* to_string(Protocol protocol) noexcept;

/// Bit flags: which field groups of a `GnssSample` are valid.
namespace content {
inline constexpr std::uint32_t kPosition = 1U << 0;            ///< latitude/longitude/height
inline constexpr std::uint32_t kVelocity = 1U << 1;            ///< velocity_east/north/up
inline constexpr std::uint32_t kAttitude = 1U << 2;            ///< roll/pitch/yaw
inline constexpr std::uint32_t kHeading = 1U << 3;             ///< yaw only (HDT, dual antenna)
inline constexpr std::uint32_t kPositionCovariance = 1U << 4;  ///< position_covariance_enu_m2
inline constexpr std::uint32_t kVelocityCovariance = 1U << 5;  ///< velocity_covariance_enu
inline constexpr std::uint32_t kAttitudeCovariance = 1U << 6;  ///< attitude_covariance_rad2
inline constexpr std::uint32_t kAngularRate = 1U << 7;         ///< angular_rate_rps
inline constexpr std::uint32_t kAcceleration = 1U << 8;        ///< acceleration_mps2
inline constexpr std::uint32_t kUtcOffset = 1U << 9;           ///< gps_minus_utc_s (NovAtel TIME)
inline constexpr std::uint32_t kDate = 1U << 10;               ///< carries a calendar date (RMC, ZDA)
}  // namespace content

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One decoded message. Fields not flagged in `content` hold NaN / defaults.
struct GnssSample {
  std::string message;  ///< message name without talker / format suffix: "BESTPOS", "INSPVAX", "GGA", "NavSatFix", "csv"
  Protocol protocol = Protocol::kNmea;
  std::uint32_t content = 0;  ///< `content::` flags

  bool has_sensor_time = false;     ///< the device stamped the message (and its clock was usable)
  TimestampNs sensor_stamp_ns = 0;  ///< device time as Unix UTC [ns]; valid when has_sensor_time
  bool has_receive_time = false;    ///< the source knows when the bytes arrived
  TimestampNs receive_stamp_ns = 0; ///< arrival (live) or capture (pcap, bag record) time [ns]

  double latitude_deg = kNaN;
  double longitude_deg = kNaN;
  double height_m = kNaN;             ///< above the WGS84 ellipsoid [m]; NaN when only MSL is known
  double altitude_msl_m = kNaN;       ///< above mean sea level [m] as reported, NaN if not reported
  double geoid_separation_m = kNaN;   ///< ellipsoid height - MSL height [m], NaN if unknown

  double velocity_east_mps = kNaN, velocity_north_mps = kNaN, velocity_up_mps = kNaN;
  double roll_rad = kNaN, pitch_rad = kNaN, yaw_rad = kNaN;  ///< see file comment

  Covariance3 position_covariance_enu_m2{};   ///< row-major ENU
  Covariance3 velocity_covariance_enu{};      ///< row-major ENU [(m/s)^2]
  Covariance3 attitude_covariance_rad2{};     ///< row-major roll/pitch/yaw

  double angular_rate_rps[3] = {kNaN, kNaN, kNaN};   ///< body x (fwd), y (left), z (up) [rad/s]
  double acceleration_mps2[3] = {kNaN, kNaN, kNaN};  ///< body x, y, z [m/s^2]

  FixQuality fix_quality = FixQuality::kNone;
  int satellites_used = -1;           ///< -1 = not reported
  double hdop = kNaN;
  double gps_minus_utc_s = kNaN;      ///< leap seconds reported by the receiver (kUtcOffset)

  [[nodiscard]] bool has(std::uint32_t flags) const noexcept { return (content & flags) == flags; }
};

/// Degrees to radians.
constexpr double deg_to_rad(double deg) { return deg * 0.017453292519943295769; }
/// Radians to degrees.
constexpr double rad_to_deg(double rad) { return rad * 57.295779513082320877; }
/// ENU yaw [rad] (0 = east, counter-clockwise) from an azimuth [deg]
/// (0 = north, clockwise), wrapped to (-pi, pi].
double enu_yaw_from_azimuth_deg(double azimuth_deg) noexcept;
/// Azimuth [deg] in [0, 360) from an ENU yaw [rad].
double azimuth_deg_from_enu_yaw(double yaw_rad) noexcept;

}  // namespace cooptraj::gnss
