#pragma once
/// @file ins_csv.hpp
/// Post-processed INS exports as CSV (an OXTS RT3000 export as on the paper's
/// Tesla, or any GNSS/INS tool's table) with a configurable column map. The
/// first non-empty line is the header. A header cell matches a configured name
/// case-insensitively, ignoring surrounding spaces/quotes and a trailing unit
/// in parentheses or brackets ("Lat (deg)" matches "lat").

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {

/// Column names (empty = column absent) and unit conventions of an INS CSV.
struct InsCsvConfig {
  enum class TimeFormat : std::uint8_t {
    kUnixSeconds,      ///< seconds since 1970 (UTC)
    kUnixNanoseconds,  ///< integer ns since 1970
    kGpsSeconds,       ///< seconds since the GPS epoch (leap seconds applied)
    kGpsWeekSeconds,   ///< seconds of week in `time`, week number in `week`
  };
  enum class AngleUnit : std::uint8_t { kDegrees, kRadians };
  enum class HeadingConvention : std::uint8_t {
    kAzimuth,  ///< 0 = north, clockwise (OXTS, NovAtel)
    kEnuYaw,   ///< 0 = east, counter-clockwise
  };
  enum class PitchConvention : std::uint8_t {
    kNoseUpPositive,    ///< OXTS, NovAtel, most INS exports
    kNoseDownPositive,  ///< ROS / ENU-FLU right-handed pitch
  };

  char delimiter = ',';
  std::string time = "Time";         ///< required
  std::string week;                  ///< required for kGpsWeekSeconds
  std::string latitude = "Lat";      ///< required [deg]
  std::string longitude = "Long";    ///< required [deg]
  std::string altitude = "Alt";      ///< required [m]
  std::string roll = "Roll";         ///< optional [angle_unit]
  std::string pitch = "Pitch";       ///< optional [angle_unit]
  std::string heading = "Heading";   ///< optional [angle_unit], see heading_convention
  std::string velocity_east = "VelEast";    ///< optional [m/s]
  std::string velocity_north = "VelNorth";  ///< optional [m/s]
  std::string velocity_up = "VelUp";        ///< optional [m/s]; used before velocity_down
  std::string velocity_down = "VelDown";    ///< optional [m/s], negated
  std::string fix_quality;           ///< optional integer column, values as FixQuality (0..5)
  std::string std_east = "PosEastStdev";    ///< optional 1-sigma [m]
  std::string std_north = "PosNorthStdev";  ///< optional 1-sigma [m]
  std::string std_up = "PosUpStdev";        ///< optional 1-sigma [m]
  TimeFormat time_format = TimeFormat::kGpsSeconds;
  AngleUnit angle_unit = AngleUnit::kDegrees;
  HeadingConvention heading_convention = HeadingConvention::kAzimuth;
  PitchConvention pitch_convention = PitchConvention::kNoseUpPositive;
  /// Altitude column is height above the ellipsoid (true) or MSL (false; then
  /// `height_m` stays NaN unless the file also gives an undulation).
  bool altitude_is_ellipsoidal = true;
  /// Fix quality of rows when `fix_quality` is empty (a post-processed INS
  /// solution is usually RTK-grade; set what your export is).
  FixQuality default_fix_quality = FixQuality::kRtkFixed;
};

/// The column-name member of `config` for `field` (time, week, latitude, longitude, altitude,
/// roll, pitch, heading, velocity_east, velocity_north, velocity_up, velocity_down,
/// fix_quality, std_east, std_north, std_up), or null for another name. The one map of the
/// `gnss.ins_columns` config key and decode-gnss's --ins-column option.
[[nodiscard]] std::string* ins_csv_column(InsCsvConfig& config, std::string_view field);

/// The field names ins_csv_column knows, space-separated (for error messages).
[[nodiscard]] std::string_view ins_csv_fields();

/// Counters of an INS CSV read.
struct InsCsvStats {
  std::uint64_t rows = 0;       ///< data lines read
  std::uint64_t decoded = 0;
  std::uint64_t malformed = 0;  ///< too few cells, unparsable or non-finite numbers
};

/// Reads one INS CSV from a stream.
class InsCsvReader {
 public:
  /// Reads the header line. @throws cooptraj::ConfigError naming the column
  /// when a required column is missing, or cooptraj::IoError when the stream
  /// has no header line. `source_name` names the input in messages.
  InsCsvReader(std::istream& in, InsCsvConfig config, std::string source_name = "ins csv");

  /// The next row: a sample, a per-row status (kInvalidArgument naming line
  /// and column), or nullopt at the end.
  std::optional<Result<GnssSample>> next();

  [[nodiscard]] const InsCsvStats& stats() const noexcept { return stats_; }
  /// Header cells as read.
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }

 private:
  std::istream& in_;
  InsCsvConfig config_;
  std::string source_name_;
  std::vector<std::string> header_;
  std::vector<int> index_;  ///< column index per field, -1 = absent
  std::uint64_t line_number_ = 0;
  InsCsvStats stats_;
};

/// Header cell normalised for matching (lower case, trimmed, unit suffix removed).
[[nodiscard]] std::string normalize_csv_header(std::string_view cell);

}  // namespace cooptraj::gnss
