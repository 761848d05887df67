#pragma once
/// @file csv.hpp
/// The project's one CSV reader and field writer (RFC 4180), for every table
/// CoopTraj reads or writes: the paper's output table, ground truth, detections,
/// INS exports, scripted drives, point lists.
///
/// Reading: a field in double quotes may hold the delimiter, line breaks and
/// `""` for one quote; unquoted fields are trimmed of spaces and tabs (and the
/// `\r` of CRLF files); text after a closing quote up to the delimiter is kept
/// (lenient, as most readers are). Writing: a field is quoted when it holds the
/// delimiter, a quote, a line break or surrounding spaces.

#include <cstddef>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj {

/// Reads one CSV record into `record`: one line, or several while a quoted field
/// (one whose first character is a quote) is still open, joined with '\n'. A
/// stray quote inside a plain field is text and opens nothing. Adds the number
/// of lines read to `*lines` when given. A UTF-8 byte-order mark at the start of
/// a record is dropped. False at the end of the stream.
bool read_csv_record(std::istream& in, std::string& record, std::size_t* lines = nullptr, char delimiter = ',');

/// The fields of one record (see the file comment). An empty record is one empty field.
[[nodiscard]] std::vector<std::string> split_csv(std::string_view record, char delimiter = ',');

/// `field` as written into a record: quoted (quotes doubled) when it must be.
[[nodiscard]] std::string csv_field(std::string_view field, char delimiter = ',');

/// A time cell: seconds with up to 9 decimals, to the nanosecond exactly
/// ("12.5" -> 12'500'000'000; optional sign; leading/trailing blanks ignored).
/// False on anything else: more decimals, exponents, empty, overflow.
[[nodiscard]] bool parse_csv_time(std::string_view field, TimestampNs& time_ns);

/// The time cell of `time_ns`: seconds with 9 decimals ("1700000000.123456789", "-0.000000001").
[[nodiscard]] std::string csv_time(TimestampNs time_ns);

/// A finite number in a CSV field: decimal or exponent form, optional leading '+',
/// the whole field (no trailing text). False for anything else, NaN and inf included.
[[nodiscard]] bool parse_csv_number(std::string_view field, double& value);

}  // namespace cooptraj
