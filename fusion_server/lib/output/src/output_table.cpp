#include "cooptraj/output/output_table.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <nlohmann/json.hpp>
#include <string>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::output {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

const std::vector<std::string> kColumns = {
    "ID", "Time", "distance_sv", "pos_x_sv_f", "pos_y_sv_f", "pos_x_sv_m", "pos_y_sv_m", "heading_sv_m",
    "dim_x_sv", "dim_y_sv", "dim_z_sv", "speed_sv", "acc_sv", "closest_distance_longitudinal",
    "closest_distance_lateral", "lanelet_id_sv", "lane_id_sv", "total_lanes",
    // CoopTraj extras
    "pos_z_sv_m", "vel_x_sv_m", "vel_y_sv_m", "yaw_rate_sv", "class", "score", "status", "observed_by"};

enum Column : std::size_t {
  kId, kTime, kDistance, kFrenetS, kFrenetD, kMapX, kMapY, kHeading, kDimX, kDimY, kDimZ, kSpeed, kAcc,
  kClosestLon, kClosestLat, kLanelet, kLane, kTotalLanes, kMapZ, kVelX, kVelY, kYawRate, kClass, kScore,
  kStatus, kObservedBy, kColumnCount
};

/// The paper's table is the first columns, ID .. total_lanes.
constexpr std::size_t kPaperColumnCount = kTotalLanes + 1;

/// The columns a table must have: the paper's identity, time, map-frame pose, size and speed.
/// Every other column may be absent (see read_csv for the defaults).
constexpr Column kRequired[] = {kId, kTime, kMapX, kMapY, kHeading, kDimX, kDimY, kDimZ, kSpeed};

bool required(std::size_t column) {
  for (const Column c : kRequired) {
    if (c == column) return true;
  }
  return false;
}

std::string required_list() {
  std::string out;
  for (const Column c : kRequired) out += (out.empty() ? "" : ", ") + kColumns[c];
  return out;
}

std::string fixed(double v, int decimals = 3) {
  if (!std::isfinite(v)) return {};
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  // Avoid "-0.000".
  if (std::string_view(buffer).find_first_not_of("-0.") == std::string_view::npos && buffer[0] == '-') {
    return buffer + 1;
  }
  return buffer;
}

std::string optional_fixed(const std::optional<double>& v) { return v ? fixed(*v) : std::string(); }

template <typename I>
std::string optional_int(const std::optional<I>& v) {
  return v ? std::to_string(*v) : std::string();
}

std::string join(const std::vector<std::string>& parts, char sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.remove_suffix(1);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return s;
}

bool parse_double(std::string_view text, double& out) {
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

template <typename I>
bool parse_int(std::string_view text, I& out) {
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

class RowParser {
 public:
  RowParser(std::string_view source, ReadReport& report) : source_(source), report_(report) {}

  /// Maps header names to column indices; error names a missing required column.
  Status header(const std::vector<std::string>& names) {
    index_.assign(kColumnCount, SIZE_MAX);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& name = names[i];
      bool known = false;
      for (std::size_t c = 0; c < kColumns.size(); ++c) {
        if (name == kColumns[c]) {
          if (index_[c] != SIZE_MAX) {
            return {StatusCode::kInvalidArgument, std::string(source_) + ":1: column '" + std::string(name) + "' appears twice"};
          }
          index_[c] = i;
          known = true;
        }
      }
      if (!known) extra_.emplace_back(i, std::string(name));
    }
    for (std::size_t c = 0; c < kColumnCount; ++c) {
      if (index_[c] != SIZE_MAX) continue;
      if (required(c)) {
        return {StatusCode::kInvalidArgument, std::string(source_) + ":1: missing column '" + kColumns[c] +
                                                  "' (required: " + required_list() + ")"};
      }
      report_.defaulted_columns.push_back(kColumns[c]);
    }
    width_ = names.size();
    for (const auto& [i, name] : extra_) report_.extra_columns.push_back(name);
    return Status::ok();
  }

  /// One row from its cells in header order (CSV: split; JSON lines: one per key).
  std::optional<OutputRow> row(const std::vector<std::string>& cells, std::size_t line_number) {
    line_ = line_number;
    if (cells.size() != width_) {
      return skip("has " + std::to_string(cells.size()) + " cells, expected " + std::to_string(width_));
    }
    cells_ = &cells;
    OutputRow r;
    bool ok = parse_int(cell(kId), r.id) && parse_csv_time(cell(kTime), r.time_ns) && optional(kDistance, r.distance_sv) &&
              optional(kFrenetS, r.pos_x_sv_f) && optional(kFrenetD, r.pos_y_sv_f) && number(kMapX, r.pos_x_sv_m) &&
              number(kMapY, r.pos_y_sv_m) && number(kHeading, r.heading_sv_m_deg) && number(kDimX, r.dim_x_sv) &&
              number(kDimY, r.dim_y_sv) && number(kDimZ, r.dim_z_sv) && number(kSpeed, r.speed_sv) &&
              optional(kAcc, r.acc_sv) && optional(kClosestLon, r.closest_distance_longitudinal) &&
              optional(kClosestLat, r.closest_distance_lateral) && optional_integer(kLanelet, r.lanelet_id_sv) &&
              optional_integer(kLane, r.lane_id_sv) && optional_integer(kTotalLanes, r.total_lanes) &&
              number_or(kMapZ, r.pos_z_sv_m, 0.0) &&
              number_or(kVelX, r.vel_x_sv_m, r.speed_sv * std::cos(r.heading_sv_m_deg * kRadPerDeg)) &&
              number_or(kVelY, r.vel_y_sv_m, r.speed_sv * std::sin(r.heading_sv_m_deg * kRadPerDeg)) &&
              number_or(kYawRate, r.yaw_rate_sv_deg, 0.0) && number_or(kScore, r.score, 1.0);
    if (!ok) return skip("column '" + kColumns[failed_] + "' has '" + std::string(cell(failed_)) + "'");
    if (!present(kClass)) {
      r.object_class = ObjectClass::kUnknown;
    } else if (!parse_object_class(cell(kClass), r.object_class)) {
      return skip("unknown class '" + std::string(cell(kClass)) + "'");
    }
    if (!present(kStatus)) {
      r.status = TrackStatus::kConfirmed;
    } else if (!parse_track_status(cell(kStatus), r.status)) {
      return skip("unknown status '" + std::string(cell(kStatus)) + "'");
    }
    if (!cell(kObservedBy).empty()) {
      for (std::string& part : split_csv(cell(kObservedBy), '|')) r.observed_by.push_back(std::move(part));
    }
    for (const auto& [i, name] : extra_) r.extra[name] = cells[i];
    ++report_.rows;
    return r;
  }

 private:
  /// The column's cell; empty for a column the table does not have.
  std::string_view cell(std::size_t column) {
    failed_ = column;
    return present(column) ? std::string_view((*cells_)[index_[column]]) : std::string_view();
  }
  [[nodiscard]] bool present(std::size_t column) const { return index_[column] != SIZE_MAX; }
  bool number(std::size_t column, double& out) { return parse_double(cell(column), out); }
  /// A number column that may be absent from the table: `fallback` then.
  bool number_or(std::size_t column, double& out, double fallback) {
    if (present(column)) return number(column, out);
    out = fallback;
    return true;
  }
  bool optional(std::size_t column, std::optional<double>& out) {
    const auto text = cell(column);
    if (text.empty()) return true;
    double v = 0;
    if (!parse_double(text, v)) return false;
    out = v;
    return true;
  }
  template <typename I>
  bool optional_integer(std::size_t column, std::optional<I>& out) {
    const auto text = cell(column);
    if (text.empty()) return true;
    I v{};
    if (!parse_int(text, v)) return false;
    out = v;
    return true;
  }
  std::optional<OutputRow> skip(const std::string& reason) {
    ++report_.skipped;
    if (report_.problems.size() < ReadReport::kMaxProblems) {
      report_.problems.push_back(std::string(source_) + ":" + std::to_string(line_) + ": row " + reason);
    }
    return std::nullopt;
  }

  std::string_view source_;
  ReadReport& report_;
  std::vector<std::size_t> index_;
  std::vector<std::pair<std::size_t, std::string>> extra_;
  std::size_t width_ = 0;
  std::size_t line_ = 0;
  std::size_t failed_ = 0;
  const std::vector<std::string>* cells_ = nullptr;
};

}  // namespace

const std::vector<std::string>& column_names() { return kColumns; }

const char* to_string(TrackStatus status) noexcept {
  switch (status) {
    case TrackStatus::kTentative: return "tentative";
    case TrackStatus::kConfirmed: return "confirmed";
    case TrackStatus::kCoasting: return "coasting";
  }
  return "confirmed";
}

bool parse_track_status(std::string_view name, TrackStatus& out) noexcept {
  for (const TrackStatus s : {TrackStatus::kTentative, TrackStatus::kConfirmed, TrackStatus::kCoasting}) {
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

std::string csv_header(const std::vector<std::string>& extra_columns) {
  std::string out = join(kColumns, ',');
  for (const auto& c : extra_columns) out += "," + csv_field(c);
  return out;
}

namespace {

/// The known columns' cells of `r`, in column order.
std::vector<std::string> known_cells(const OutputRow& r) {
  std::vector<std::string> cells(kColumnCount);
  cells[kId] = std::to_string(r.id);
  cells[kTime] = csv_time(r.time_ns);
  cells[kDistance] = optional_fixed(r.distance_sv);
  cells[kFrenetS] = optional_fixed(r.pos_x_sv_f);
  cells[kFrenetD] = optional_fixed(r.pos_y_sv_f);
  cells[kMapX] = fixed(r.pos_x_sv_m);
  cells[kMapY] = fixed(r.pos_y_sv_m);
  cells[kHeading] = fixed(r.heading_sv_m_deg);
  cells[kDimX] = fixed(r.dim_x_sv);
  cells[kDimY] = fixed(r.dim_y_sv);
  cells[kDimZ] = fixed(r.dim_z_sv);
  cells[kSpeed] = fixed(r.speed_sv);
  cells[kAcc] = optional_fixed(r.acc_sv);
  cells[kClosestLon] = optional_fixed(r.closest_distance_longitudinal);
  cells[kClosestLat] = optional_fixed(r.closest_distance_lateral);
  cells[kLanelet] = optional_int(r.lanelet_id_sv);
  cells[kLane] = optional_int(r.lane_id_sv);
  cells[kTotalLanes] = optional_int(r.total_lanes);
  cells[kMapZ] = fixed(r.pos_z_sv_m);
  cells[kVelX] = fixed(r.vel_x_sv_m);
  cells[kVelY] = fixed(r.vel_y_sv_m);
  cells[kYawRate] = fixed(r.yaw_rate_sv_deg);
  cells[kClass] = cooptraj::to_string(r.object_class);
  cells[kScore] = fixed(r.score);
  cells[kStatus] = to_string(r.status);
  cells[kObservedBy] = csv_field(join(r.observed_by, '|'));
  return cells;
}

}  // namespace

std::string paper_csv_header() {
  return join(std::vector<std::string>(kColumns.begin(), kColumns.begin() + kPaperColumnCount), ',');
}

std::string paper_csv_row(const OutputRow& r) {
  std::vector<std::string> cells = known_cells(r);
  cells.resize(kPaperColumnCount);
  return join(cells, ',');
}

std::string csv_row(const OutputRow& r, const std::vector<std::string>& extra_columns) {
  std::string out = join(known_cells(r), ',');
  for (const auto& c : extra_columns) {
    const auto it = r.extra.find(c);
    out += ',';
    if (it != r.extra.end()) out += csv_field(it->second);
  }
  return out;
}

std::string json_row(const OutputRow& r) {
  auto opt = [](const auto& v) -> nlohmann::json { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::ordered_json j;
  j["ID"] = r.id;
  j["Time"] = static_cast<double>(r.time_ns) * 1e-9;
  j["time_ns"] = r.time_ns;
  j["distance_sv"] = opt(r.distance_sv);
  j["pos_x_sv_f"] = opt(r.pos_x_sv_f);
  j["pos_y_sv_f"] = opt(r.pos_y_sv_f);
  j["pos_x_sv_m"] = num(r.pos_x_sv_m);
  j["pos_y_sv_m"] = num(r.pos_y_sv_m);
  j["heading_sv_m"] = num(r.heading_sv_m_deg);
  j["dim_x_sv"] = num(r.dim_x_sv);
  j["dim_y_sv"] = num(r.dim_y_sv);
  j["dim_z_sv"] = num(r.dim_z_sv);
  j["speed_sv"] = num(r.speed_sv);
  j["acc_sv"] = opt(r.acc_sv);
  j["closest_distance_longitudinal"] = opt(r.closest_distance_longitudinal);
  j["closest_distance_lateral"] = opt(r.closest_distance_lateral);
  j["lanelet_id_sv"] = opt(r.lanelet_id_sv);
  j["lane_id_sv"] = opt(r.lane_id_sv);
  j["total_lanes"] = opt(r.total_lanes);
  j["pos_z_sv_m"] = num(r.pos_z_sv_m);
  j["vel_x_sv_m"] = num(r.vel_x_sv_m);
  j["vel_y_sv_m"] = num(r.vel_y_sv_m);
  j["yaw_rate_sv"] = num(r.yaw_rate_sv_deg);
  j["class"] = cooptraj::to_string(r.object_class);
  j["score"] = num(r.score);
  j["status"] = to_string(r.status);
  j["observed_by"] = r.observed_by;
  for (const auto& [k, v] : r.extra) j[k] = v;
  // Text read from a CSV need not be UTF-8: invalid bytes are written as U+FFFD, not thrown.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {

/// A JSON value as the CSV cell it would be: null -> empty, arrays joined with '|'.
std::string cell_text(const nlohmann::json& v) {
  if (v.is_null()) return {};
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());
  if (v.is_number_float()) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", v.get<double>());
    return buffer;
  }
  if (v.is_array()) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : "|") + cell_text(e);
    return out;
  }
  return v.dump();
}

/// The Time cell of a JSON row: exact from "time_ns" when present, else "Time" [s] to the nanosecond.
std::string time_cell(const nlohmann::json& row) {
  if (const auto ns = row.find("time_ns"); ns != row.end() && ns->is_number_integer()) {
    return csv_time(ns->get<TimestampNs>());
  }
  const auto t = row.find("Time");
  if (t == row.end()) return {};
  if (t->is_number()) return csv_time(static_cast<TimestampNs>(std::llround(t->get<double>() * 1e9)));
  return cell_text(*t);
}

}  // namespace

Result<std::vector<OutputRow>> read_jsonl(std::istream& in, std::string_view source_name, ReadReport& report) {
  RowParser parser(source_name, report);
  std::vector<std::string> header;  // from the first object's keys ("time_ns" read as Time)
  std::vector<OutputRow> rows;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) erase_utf8_bom(line);
    if (trim(line).empty()) continue;
    nlohmann::json object = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!object.is_object()) {
      if (header.empty()) {
        return Status{StatusCode::kInvalidArgument,
                      std::string(source_name) + ":" + std::to_string(number) + ": not a JSON object"};
      }
      ++report.skipped;
      if (report.problems.size() < ReadReport::kMaxProblems) {
        report.problems.push_back(std::string(source_name) + ":" + std::to_string(number) + ": row is not a JSON object");
      }
      continue;
    }
    if (header.empty()) {
      for (const auto& [key, value] : object.items()) {
        if (key != "time_ns") header.push_back(key);
      }
      if (object.contains("time_ns") && !object.contains("Time")) header.push_back("Time");
      if (Status s = parser.header(header); !s) return s;
    }
    std::vector<std::string> cells;
    cells.reserve(header.size());
    for (const std::string& key : header) {
      const auto it = object.find(key);
      cells.push_back(key == "Time" ? time_cell(object) : it == object.end() ? std::string() : cell_text(*it));
    }
    if (auto row = parser.row(cells, number)) rows.push_back(std::move(*row));
  }
  if (header.empty()) return Status{StatusCode::kInvalidArgument, std::string(source_name) + ": empty file, no rows"};
  return rows;
}

Result<std::vector<OutputRow>> read_table(std::istream& in, std::string_view source_name, ReadReport& report) {
  while (in && std::isspace(in.peek()) != 0) in.get();
  if (in.peek() == '{') return read_jsonl(in, source_name, report);
  return read_csv(in, source_name, report);
}

Result<std::vector<OutputRow>> read_csv(std::istream& in, std::string_view source_name, ReadReport& report) {
  RowParser parser(source_name, report);
  std::string line;
  std::size_t number = 0;
  if (!read_csv_record(in, line, &number)) {
    return Status{StatusCode::kInvalidArgument, std::string(source_name) + ": empty file, no header"};
  }
  if (Status s = parser.header(split_csv(line)); !s) return s;
  std::vector<OutputRow> rows;
  for (std::size_t first = number + 1; read_csv_record(in, line, &number); first = number + 1) {
    if (trim(line).empty()) continue;
    if (auto row = parser.row(split_csv(line), first)) rows.push_back(std::move(*row));
  }
  return rows;
}

}  // namespace cooptraj::output
