#pragma once
/// @file gnss_encoders.hpp
/// The simulator's GNSS/INS output: one `InsSample` (the simulated INS
/// solution at one instant) -> the bytes the paper's receivers write, the
/// exact inverse of the edge_agent parsers (cooptraj/gnss):
/// - CAV1 (Tesla, OXTS RT3000): a post-processed INS CSV export (ins_csv.hpp);
/// - CAV2 (Ford Fusion, NovAtel SPAN): INSPVAX, BESTPOS and CORRIMUDATA logs,
///   ASCII and binary (long header), CRC32 from checksum.hpp (novatel.hpp);
/// - optional NMEA 0183 GGA, RMC, HDT with checksum (nmea.hpp).
///
/// Stream framing: a serial-style log file or a UDP payload is just the
/// concatenation of the returned byte strings (what a receiver port emits):
/// ASCII logs and NMEA sentences end in "\r\n", binary logs carry none. The
/// project's `gnss::StreamDecoder` / `Framer` find every message in it.
///
/// Time: `InsSample::time_ns` is true UTC; the encoders convert to GPS time
/// with the leap-second table (gps_time.hpp) unless the config overrides the
/// offset. NovAtel headers carry GPS milliseconds, so INSPVAX / BESTPOS
/// times are quantised to 1 ms (CORRIMUDATA carries full-precision seconds
/// in its body); NMEA times to 0.01 s; the CSV to `time_decimals`.
///
/// Pure: no files, no clocks. Invalid samples (non-finite or out-of-range
/// fields, a time before the GPS epoch) return a status and write nothing.

#include <cstdint>
#include <string>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::sim {

/// One simulated GNSS/INS solution in the receivers' own conventions (OXTS /
/// NovAtel), so every field maps 1:1 to a format field.
struct InsSample {
  TimestampNs time_ns = 0;            ///< solution time, true UTC [ns since the Unix epoch]
  double latitude_deg = 0.0;          ///< WGS84 [deg], north positive
  double longitude_deg = 0.0;         ///< WGS84 [deg], east positive
  double height_m = 0.0;              ///< above the WGS84 ellipsoid [m]
  double geoid_separation_m = 0.0;    ///< ellipsoid - MSL height (NovAtel "undulation") [m]
  double roll_deg = 0.0;              ///< about the forward axis, right side down positive [deg]
  double pitch_deg = 0.0;             ///< nose up positive [deg] (OXTS, NovAtel)
  double heading_deg = 0.0;           ///< azimuth, clockwise from true north, [0, 360) [deg]
  double velocity_east_mps = 0.0;     ///< [m/s]
  double velocity_north_mps = 0.0;    ///< [m/s]
  double velocity_up_mps = 0.0;       ///< [m/s]
  /// Body acceleration, gravity removed, body frame x forward, y left, z up [m/s^2].
  double acceleration_mps2[3] = {0.0, 0.0, 0.0};
  /// Body angular rate about x forward, y left, z up (right-handed) [deg/s].
  double angular_rate_dps[3] = {0.0, 0.0, 0.0};
  double std_east_m = 0.02, std_north_m = 0.02, std_up_m = 0.04;  ///< position 1-sigma [m]
  double std_velocity_east_mps = 0.01, std_velocity_north_mps = 0.01, std_velocity_up_mps = 0.01;  ///< 1-sigma [m/s]
  double std_roll_deg = 0.03, std_pitch_deg = 0.03, std_heading_deg = 0.1;  ///< attitude 1-sigma [deg]
  /// GNSS solution behind the INS: kRtkFixed, kRtkFloat, kDgps, kSingle,
  /// kDeadReckoning (INS coasting, no GNSS) or kNone (no solution).
  FixQuality fix_quality = FixQuality::kRtkFixed;
  bool ins_aligned = true;            ///< false: INS still aligning (NovAtel INS_ALIGNING, no usable solution)
  int satellites_used = 18;           ///< satellites in the solution
  int satellites_tracked = 22;        ///< satellites tracked
  double hdop = 0.8;                  ///< horizontal dilution of precision (GGA)
  double differential_age_s = 1.0;    ///< age of the corrections [s] (BESTPOS, GGA)
};

/// NovAtel log options (header fields; defaults as a SPAN receiver logging on COM1).
struct NovatelEncoderConfig {
  std::string port_name = "COM1";         ///< ASCII header port
  std::uint8_t port_address = 0x20;       ///< binary header port (COM1 = 0x20)
  double idle_time_pct = 50.0;            ///< receiver idle time [%], 0..127.5
  int time_status = 180;                  ///< GPS reference time status (180 = FINESTEERING)
  std::uint32_t receiver_status = 0;      ///< receiver status word
  std::uint16_t software_build = 16809;   ///< receiver software build number
  int gps_minus_utc_s = -1;               ///< GPS - UTC [s]; < 0 = the leap-second table
  /// IMU data rate for CORRIMUDATA's per-sample values [Hz]; the decoder's
  /// `NovatelConfig::imu_rate_hz` must match.
  double imu_rate_hz = 100.0;
};

/// NovAtel position type / INS status values the encoders write.
struct NovatelSolutionCodes {
  int ins_status = 3;       ///< INS_SOLUTION_GOOD
  int position_type = 56;   ///< INS_RTKFIXED (INSPVAX) or NARROW_INT (BESTPOS)
  int solution_status = 0;  ///< SOL_COMPUTED
};
/// Codes of an INS solution (INSPVAX): INS_RTKFIXED 56, INS_RTKFLOAT 55,
/// INS_PSRDIFF 54, INS_PSRSP 53, PROPAGATED 19, NONE 0; INS status
/// INS_SOLUTION_GOOD or INS_ALIGNING.
[[nodiscard]] NovatelSolutionCodes novatel_ins_codes(const InsSample& sample) noexcept;
/// Codes of a GNSS-only solution (BESTPOS): NARROW_INT 50, NARROW_FLOAT 34,
/// PSRDIFF 17, SINGLE 16, PROPAGATED 19, NONE 0 (with INSUFFICIENT_OBS).
[[nodiscard]] NovatelSolutionCodes novatel_gnss_codes(const InsSample& sample) noexcept;

/// GPS week and milliseconds of week of a UTC instant, rounded to 1 ms.
struct GpsWeekMs {
  int week = 0;
  std::uint32_t ms = 0;
};
/// `time_ns` (UTC) -> GPS week / ms; `gps_minus_utc_s` < 0 uses the table.
[[nodiscard]] GpsWeekMs gps_week_ms(TimestampNs time_ns, int gps_minus_utc_s = -1) noexcept;

/// "#INSPVAXA,...;...*crc\r\n". Errors: kInvalidArgument (non-finite field),
/// kOutOfRange (latitude/longitude, time before the GPS epoch).
[[nodiscard]] Result<std::string> encode_inspvax_ascii(const InsSample& sample, const NovatelEncoderConfig& config = {});
/// Binary INSPVAX (id 1465): 28-byte header + 126-byte body + CRC32.
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_inspvax_binary(const InsSample& sample,
                                                                      const NovatelEncoderConfig& config = {});
/// "#BESTPOSA,...;...*crc\r\n" (GNSS position at the antenna = the sample's position).
[[nodiscard]] Result<std::string> encode_bestpos_ascii(const InsSample& sample, const NovatelEncoderConfig& config = {});
/// Binary BESTPOS (id 42): 28 + 72 + 4 bytes.
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_bestpos_binary(const InsSample& sample,
                                                                      const NovatelEncoderConfig& config = {});
/// "#CORRIMUDATAA,...*crc\r\n": angular rates and accelerations per IMU sample
/// (IMU frame x right, y forward, z up), divided by `config.imu_rate_hz`.
[[nodiscard]] Result<std::string> encode_corrimudata_ascii(const InsSample& sample,
                                                           const NovatelEncoderConfig& config = {});
/// Binary CORRIMUDATA (id 812): 28 + 60 + 4 bytes.
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_corrimudata_binary(const InsSample& sample,
                                                                          const NovatelEncoderConfig& config = {});

/// NMEA options.
struct NmeaEncoderConfig {
  std::string talker = "GP";     ///< two-letter talker id ("GP", "GN")
  int minute_decimals = 7;       ///< decimals of the latitude/longitude minutes (7 = 0.2 mm)
};
/// "$GPGGA,...*hh\r\n" (altitude MSL + geoid separation; quality 4 RTK fixed, 5 float, 2 DGPS, 1 single, 6 DR, 0 none).
[[nodiscard]] Result<std::string> encode_gga(const InsSample& sample, const NmeaEncoderConfig& config = {});
/// "$GPRMC,...*hh\r\n" with date, speed over ground [knots], track [deg] and FAA mode (R, F, D, A, E, N).
[[nodiscard]] Result<std::string> encode_rmc(const InsSample& sample, const NmeaEncoderConfig& config = {});
/// "$GPHDT,heading,T*hh\r\n" (true heading [deg]).
[[nodiscard]] Result<std::string> encode_hdt(const InsSample& sample, const NmeaEncoderConfig& config = {});

/// INS CSV options. The header names match `gnss::InsCsvConfig`'s defaults
/// (Time, Lat, Long, Alt, Roll, Pitch, Heading, VelEast/North/Up,
/// Pos*Stdev), each with its unit in parentheses, so
/// `InsCsvReader(in, InsCsvConfig{})` reads position, attitude, velocity and
/// standard deviations as they are. The extra columns (Week, GpsSecondsOfWeek,
/// FixQuality, accelerations AccelX/Y/Z [m/s^2] and angular rates
/// AngRateX/Y/Z [deg/s] in the OXTS body frame X forward, Y right, Z down,
/// velocity / attitude sigmas, NumSats) are ignored by the default map; `FixQuality` holds
/// `cooptraj::FixQuality` numbers (the reader's fix_quality column:
/// `--ins-column fix_quality=FixQuality`; without it the reader assumes RTK fixed).
struct InsCsvEncoderConfig {
  char delimiter = ',';
  int time_decimals = 6;   ///< decimals of the GPS seconds (6 = µs; 9 = exact ns)
  int gps_minus_utc_s = -1;  ///< GPS - UTC [s]; < 0 = the leap-second table (the reader uses the table)
};
/// The header line ("Time (s),Lat (deg),...\n").
[[nodiscard]] std::string ins_csv_header(const InsCsvEncoderConfig& config = {});
/// One data row ("1384000000.000000,42.3,...\n"); time = GPS seconds since the GPS epoch.
[[nodiscard]] Result<std::string> encode_ins_csv_row(const InsSample& sample, const InsCsvEncoderConfig& config = {});

}  // namespace cooptraj::sim
