#pragma once
/// @file ins_csv.hpp
/// INS solutions as CSV (an OXTS RT3000 export as on the paper's Tesla, or any
/// GNSS/INS tool's table), from a file or streamed line by line (UDP datagrams,
/// a TCP connection, a serial port), with a configurable column map. The first
/// non-empty line is the header unless the columns are configured
/// (`InsCsvConfig::header`, for a stream joined after its header went by); a
/// later line without any number is a header again (a repeated or changed
/// one). A header cell matches a configured name case-insensitively, ignoring
/// surrounding spaces/quotes and a trailing unit in parentheses or brackets
/// ("Lat (deg)" matches "lat").

#include <cstdint>
#include <istream>
#include <optional>
#include <span>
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
  /// The header cells of data that has no header line (empty: the first line is the header).
  std::vector<std::string> header;
};

/// Where the configured fields are in one header line.
class InsCsvColumns {
 public:
  /// Finds the columns of `config` in `header`: kInvalidArgument naming the first required
  /// column (time, latitude, longitude, altitude; week for GPS week time) that is missing.
  [[nodiscard]] static Result<InsCsvColumns> find(const std::vector<std::string>& header, const InsCsvConfig& config);
  /// The sample of one data row split into `cells`, or kInvalidArgument saying what is wrong
  /// (the caller adds where the row came from).
  [[nodiscard]] Result<GnssSample> parse(const std::vector<std::string>& cells, const InsCsvConfig& config) const;

 private:
  std::vector<int> index_;  ///< column index per field, -1 = absent
};

/// True when no cell of a split line is a number: a header line (a data row has its time).
[[nodiscard]] bool is_ins_csv_header(const std::vector<std::string>& cells);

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

/// Reads one INS CSV table from a file (an std::istream).
class InsCsvReader {
 public:
  /// Reads the header line (unless `config.header` gives the columns). @throws
  /// cooptraj::ConfigError naming the column when a required column is missing,
  /// or cooptraj::IoError when the stream has no header line. `source_name`
  /// names the input in messages.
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
  InsCsvColumns columns_;
  std::uint64_t line_number_ = 0;
  InsCsvStats stats_;
};

/// Counters of an INS CSV stream.
struct InsCsvStreamStats {
  std::uint64_t lines = 0;          ///< non-empty lines, header lines included
  std::uint64_t headers = 0;        ///< header lines taken
  std::uint64_t decoded = 0;
  std::uint64_t malformed = 0;      ///< bad rows, and header lines without a required column
  std::uint64_t before_header = 0;  ///< data rows before any header (none seen, none configured)
  std::uint64_t oversize = 0;       ///< lines longer than the limit, dropped
};

/// Decodes an INS CSV arriving as bytes in any chunking (lines end with LF or CR LF).
/// Pure; not thread-safe; one per stream.
class InsCsvLineDecoder {
 public:
  /// `max_line_bytes`: a longer line is dropped up to its end and counted as oversize.
  explicit InsCsvLineDecoder(InsCsvConfig config, std::size_t max_line_bytes = 4096);

  /// Feeds bytes: the result of each complete data row (a sample, or kInvalidArgument
  /// naming the stream's line number; kUnavailable for a row before any header) is appended
  /// to `out`; a header line gives no result unless it lacks a required column.
  void push(std::span<const std::uint8_t> bytes, std::vector<Result<GnssSample>>& out);
  /// Ends the stream: a last line without a line end is decoded.
  void finish(std::vector<Result<GnssSample>>& out);

  [[nodiscard]] const InsCsvStreamStats& stats() const noexcept { return stats_; }

 private:
  void line(std::string_view text, std::vector<Result<GnssSample>>& out);

  InsCsvConfig config_;
  std::size_t max_line_bytes_;
  std::optional<InsCsvColumns> columns_;
  std::string pending_;     ///< the line so far
  bool dropping_ = false;   ///< inside an oversize line
  std::uint64_t line_number_ = 0;
  InsCsvStreamStats stats_;
};

/// Header cell normalised for matching (lower case, trimmed, unit suffix removed).
[[nodiscard]] std::string normalize_csv_header(std::string_view cell);

}  // namespace cooptraj::gnss
