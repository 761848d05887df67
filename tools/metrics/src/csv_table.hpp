#pragma once
/// @file csv_table.hpp
/// (private to cooptraj_metrics) The one header-based table reader behind the
/// simulator-table readers (detection_eval.cpp, map_eval.cpp): finds the named
/// columns in the header line, hands each record's cells in that order to a
/// row parser, and either skips a bad row (counted) or stops at it with an
/// error naming "file:line: reason".

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::metrics::detail {

/// One column a reader looks for; an optional one that is absent reads as an empty cell.
struct CsvColumn {
  std::string name;
  bool required = true;
};

/// What to do with a malformed row.
enum class BadRow {
  kSkip,  ///< count it in `skipped` and go on
  kFail,  ///< return kInvalidArgument "name:line: reason"
};

/// Reads a CSV with a header line. `row(cells, value)` fills `value` from the
/// cells of `columns` (in that order) and returns an empty string, or the
/// reason the row is bad. Blank lines and lines starting with '#' are skipped.
/// A missing header or required column is kInvalidArgument naming the file.
template <typename T, typename F>
Result<std::vector<T>> read_csv_table(std::istream& in, std::string_view name, const std::vector<CsvColumn>& columns,
                                      BadRow policy, std::size_t& skipped, F&& row) {
  std::string line;
  std::size_t line_no = 0;
  if (!read_csv_record(in, line, &line_no)) {
    return Status(StatusCode::kInvalidArgument, std::string(name) + ": empty file, no header line");
  }
  const std::vector<std::string> header = split_csv(line);
  std::vector<int> index(columns.size(), -1);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == columns[c].name) index[c] = static_cast<int>(i);
    }
    if (index[c] < 0 && columns[c].required) {
      return Status(StatusCode::kInvalidArgument, std::string(name) + ": missing column '" + columns[c].name + "'");
    }
  }
  std::vector<T> out;
  std::vector<std::string_view> cells;
  while (read_csv_record(in, line, &line_no)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> all = split_csv(line);
    std::string reason;
    T value;
    if (all.size() != header.size()) {
      reason = "expected " + std::to_string(header.size()) + " cells, found " + std::to_string(all.size());
    } else {
      cells.clear();
      for (const int i : index) cells.push_back(i < 0 ? std::string_view{} : std::string_view(all[static_cast<std::size_t>(i)]));
      reason = row(cells, value);
    }
    if (reason.empty()) {
      out.push_back(std::move(value));
      continue;
    }
    if (policy == BadRow::kFail) {
      return Status(StatusCode::kInvalidArgument, std::string(name) + ":" + std::to_string(line_no) + ": " + reason);
    }
    ++skipped;
  }
  if (in.bad()) return Status(StatusCode::kIoError, std::string(name) + ": read error");
  return out;
}

/// "bad <column> '<text>'", the reason for a cell that does not parse.
inline std::string bad_cell(std::string_view column, std::string_view text) {
  return "bad " + std::string(column) + " '" + std::string(text) + "'";
}

}  // namespace cooptraj::metrics::detail
