#include "cooptraj/gnss/ins_csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>
#include <tuple>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/gps_time.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::gnss {
namespace {

enum Field : int {
  kTime, kWeek, kLat, kLon, kAlt, kRoll, kPitch, kHeading, kVe, kVn, kVu, kVd, kFix, kSdE, kSdN, kSdU, kFieldCount
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (std::isspace(static_cast<unsigned char>(s.front())) || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (std::isspace(static_cast<unsigned char>(s.back())) || s.back() == '"')) s.remove_suffix(1);
  return s;
}

bool to_int64(std::string_view s, std::int64_t& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Decimal seconds ("1700000000.25", "-3.5", "12") -> ns, exact: a double
// cannot hold Unix time to the nanosecond.
bool to_ns(std::string_view s, std::int64_t& ns) {
  if (s.empty()) return false;
  bool negative = false;
  if (s.front() == '-' || s.front() == '+') {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  const auto dot = s.find('.');
  const std::string_view whole = s.substr(0, dot);
  std::string_view frac = dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  std::int64_t w = 0;
  if (!whole.empty()) {
    const auto r = std::from_chars(whole.data(), whole.data() + whole.size(), w);
    if (r.ec != std::errc() || r.ptr != whole.data() + whole.size() || w > 9'000'000'000LL) return false;
  } else if (frac.empty()) {
    return false;
  }
  std::int64_t f = 0;
  int digits = 0;
  for (const char c : frac) {
    if (c < '0' || c > '9') return false;
    if (digits < 9) {
      f = f * 10 + (c - '0');
      ++digits;
    }
  }
  for (; digits < 9; ++digits) f *= 10;
  ns = w * kNsPerSecond + f;
  if (negative) ns = -ns;
  return true;
}

}  // namespace

std::string normalize_csv_header(std::string_view cell) {
  cell = trim(cell);
  // Drop a trailing unit: "Lat (deg)" -> "Lat", "Vel [m/s]" -> "Vel".
  if (!cell.empty() && (cell.back() == ')' || cell.back() == ']')) {
    const char open = cell.back() == ')' ? '(' : '[';
    if (const auto p = cell.rfind(open); p != std::string_view::npos && p > 0) cell = trim(cell.substr(0, p));
  }
  std::string out(cell);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Result<InsCsvColumns> InsCsvColumns::find(const std::vector<std::string>& header, const InsCsvConfig& config) {
  InsCsvColumns c;
  c.index_.assign(kFieldCount, -1);
  const std::pair<Field, const std::string*> names[] = {
      {kTime, &config.time},       {kWeek, &config.week},          {kLat, &config.latitude},
      {kLon, &config.longitude},   {kAlt, &config.altitude},       {kRoll, &config.roll},
      {kPitch, &config.pitch},     {kHeading, &config.heading},    {kVe, &config.velocity_east},
      {kVn, &config.velocity_north}, {kVu, &config.velocity_up},   {kVd, &config.velocity_down},
      {kFix, &config.fix_quality}, {kSdE, &config.std_east},       {kSdN, &config.std_north},
      {kSdU, &config.std_up}};
  for (const auto& [field, name] : names) {
    if (name->empty()) continue;
    const std::string want = normalize_csv_header(*name);
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (normalize_csv_header(header[i]) == want) {
        c.index_[field] = static_cast<int>(i);
        break;
      }
    }
  }
  const std::tuple<Field, const std::string*, const char*> required[] = {
      {kTime, &config.time, "time"},
      {kLat, &config.latitude, "latitude"},
      {kLon, &config.longitude, "longitude"},
      {kAlt, &config.altitude, "altitude"},
      {kWeek, &config.week, "week"}};
  for (const auto& [field, name, what] : required) {
    if (field == kWeek && config.time_format != InsCsvConfig::TimeFormat::kGpsWeekSeconds) continue;
    if (c.index_[field] < 0) {
      return Status(StatusCode::kInvalidArgument, std::string(what) + " column '" + *name +
                                                      "' not in the header (columns: " +
                                                      std::to_string(header.size()) + ")");
    }
  }
  return c;
}

Result<GnssSample> InsCsvColumns::parse(const std::vector<std::string>& cells, const InsCsvConfig& config) const {
  auto fail = [](const std::string& why) { return Result<GnssSample>(Status(StatusCode::kInvalidArgument, why)); };
  auto cell = [&](Field f) -> std::string_view {
    const int i = index_[f];
    return i >= 0 && static_cast<std::size_t>(i) < cells.size() ? cells[static_cast<std::size_t>(i)] : std::string_view{};
  };
  auto number = [&](Field f, double& out) { return parse_csv_number(cell(f), out); };
  const double angle_scale = config.angle_unit == InsCsvConfig::AngleUnit::kDegrees ? deg_to_rad(1.0) : 1.0;

  GnssSample s;
  s.message = "csv";
  s.protocol = Protocol::kInsCsv;
  // Time
  switch (config.time_format) {
    case InsCsvConfig::TimeFormat::kUnixSeconds: {
      if (!to_ns(cell(kTime), s.sensor_stamp_ns)) return fail("time '" + std::string(cell(kTime)) + "' is not a number");
      break;
    }
    case InsCsvConfig::TimeFormat::kUnixNanoseconds: {
      std::int64_t t = 0;
      if (!to_int64(cell(kTime), t)) return fail("time '" + std::string(cell(kTime)) + "' is not an integer");
      s.sensor_stamp_ns = t;
      break;
    }
    case InsCsvConfig::TimeFormat::kGpsSeconds: {
      std::int64_t gps_ns = 0;
      if (!to_ns(cell(kTime), gps_ns) || gps_ns < 0) {
        return fail("GPS time '" + std::string(cell(kTime)) + "' is not a number >= 0");
      }
      s.sensor_stamp_ns = unix_ns_from_gps_ns(gps_ns);
      break;
    }
    case InsCsvConfig::TimeFormat::kGpsWeekSeconds: {
      double t = 0, w = 0;
      if (!number(kTime, t) || !number(kWeek, w) || !valid_gps_week_seconds(static_cast<int>(w), t)) {
        return fail("GPS week/seconds invalid");
      }
      s.sensor_stamp_ns = unix_ns_from_gps(static_cast<int>(w), t);
      break;
    }
  }
  s.has_sensor_time = true;
  // Position
  double alt = 0;
  if (!number(kLat, s.latitude_deg) || !number(kLon, s.longitude_deg) || !number(kAlt, alt)) {
    return fail("latitude/longitude/altitude missing or not a number");
  }
  if (std::abs(s.latitude_deg) > 90.0 || std::abs(s.longitude_deg) > 360.0) return fail("latitude/longitude out of range");
  if (config.altitude_is_ellipsoidal) {
    s.height_m = alt;
  } else {
    s.altitude_msl_m = alt;
  }
  s.content |= content::kPosition;
  // Attitude
  double roll = 0, pitch = 0, heading = 0;
  const bool has_roll = number(kRoll, roll), has_pitch = number(kPitch, pitch), has_heading = number(kHeading, heading);
  if (has_heading) {
    s.yaw_rad = config.heading_convention == InsCsvConfig::HeadingConvention::kAzimuth
                    ? enu_yaw_from_azimuth_deg(rad_to_deg(heading * angle_scale))
                    : std::remainder(heading * angle_scale, 2.0 * 3.14159265358979323846);
    s.content |= content::kHeading;
    if (has_roll && has_pitch) {
      s.roll_rad = roll * angle_scale;
      s.pitch_rad = config.pitch_convention == InsCsvConfig::PitchConvention::kNoseUpPositive ? -pitch * angle_scale
                                                                                               : pitch * angle_scale;
      s.content |= content::kAttitude;
    }
  }
  // Velocity
  double ve = 0, vn = 0, vu = 0;
  if (number(kVe, ve) && number(kVn, vn)) {
    s.velocity_east_mps = ve;
    s.velocity_north_mps = vn;
    if (number(kVu, vu)) {
      s.velocity_up_mps = vu;
    } else if (number(kVd, vu)) {
      s.velocity_up_mps = -vu;
    }
    s.content |= content::kVelocity;
  }
  // Quality and covariance
  s.fix_quality = config.default_fix_quality;
  if (index_[kFix] >= 0) {
    double q = 0;
    if (!number(kFix, q) || q < 0 || q > 5 || q != std::floor(q)) return fail("fix quality not an integer 0..5");
    s.fix_quality = static_cast<FixQuality>(static_cast<int>(q));
  }
  double se = 0, sn = 0, su = 0;
  if (number(kSdE, se) && number(kSdN, sn)) {
    const double up = number(kSdU, su) ? su * su : kNaN;
    s.position_covariance_enu_m2 = {se * se, 0, 0, 0, sn * sn, 0, 0, 0, up};
    s.content |= content::kPositionCovariance;
  }
  return s;
}

bool is_ins_csv_header(const std::vector<std::string>& cells) {
  for (const std::string& c : cells) {
    double v = 0;
    if (parse_csv_number(trim(c), v)) return false;
  }
  return true;
}

InsCsvReader::InsCsvReader(std::istream& in, InsCsvConfig config, std::string source_name)
    : in_(in), config_(std::move(config)), source_name_(std::move(source_name)) {
  if (config_.header.empty()) {
    std::string line;
    while (read_csv_record(in_, line, &line_number_, config_.delimiter)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (!trim(line).empty()) break;
    }
    if (trim(line).empty()) throw IoError(source_name_ + ": no CSV header line");
    erase_utf8_bom(line);
    header_ = split_csv(line, config_.delimiter);
  } else {
    header_ = config_.header;
  }
  Result<InsCsvColumns> columns = InsCsvColumns::find(header_, config_);
  if (!columns) throw ConfigError(source_name_ + ": " + columns.status().message());
  columns_ = std::move(*columns);
}

std::optional<Result<GnssSample>> InsCsvReader::next() {
  std::string line;
  while (read_csv_record(in_, line, &line_number_, config_.delimiter)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    std::vector<std::string> cells = split_csv(line, config_.delimiter);
    auto fail = [&](const std::string& why) {
      ++stats_.malformed;
      return Result<GnssSample>(Status(StatusCode::kInvalidArgument,
                                       source_name_ + ":" + std::to_string(line_number_) + ": " + why));
    };
    if (is_ins_csv_header(cells)) {  // a header again (tables concatenated, a changed export)
      Result<InsCsvColumns> columns = InsCsvColumns::find(cells, config_);
      if (!columns) return fail(columns.status().message());
      columns_ = std::move(*columns);
      header_ = std::move(cells);
      continue;
    }
    ++stats_.rows;
    Result<GnssSample> r = columns_.parse(cells, config_);
    if (!r) return fail(r.status().message());
    ++stats_.decoded;
    return r;
  }
  return std::nullopt;
}

InsCsvLineDecoder::InsCsvLineDecoder(InsCsvConfig config, std::size_t max_line_bytes)
    : config_(std::move(config)), max_line_bytes_(max_line_bytes) {
  if (!config_.header.empty()) {
    Result<InsCsvColumns> columns = InsCsvColumns::find(config_.header, config_);
    if (!columns) throw ConfigError("ins csv header: " + columns.status().message());
    columns_ = std::move(*columns);
  }
}

void InsCsvLineDecoder::push(std::span<const std::uint8_t> bytes, std::vector<Result<GnssSample>>& out) {
  for (const std::uint8_t b : bytes) {
    if (b == '\n') {
      ++line_number_;
      if (!dropping_) line(pending_, out);
      pending_.clear();
      dropping_ = false;
    } else if (!dropping_) {
      if (pending_.size() >= max_line_bytes_) {
        ++stats_.oversize;
        pending_.clear();
        dropping_ = true;
      } else {
        pending_.push_back(static_cast<char>(b));
      }
    }
  }
}

void InsCsvLineDecoder::finish(std::vector<Result<GnssSample>>& out) {
  if (!dropping_ && !pending_.empty()) {
    ++line_number_;
    line(pending_, out);
  }
  pending_.clear();
  dropping_ = false;
}

void InsCsvLineDecoder::line(std::string_view text, std::vector<Result<GnssSample>>& out) {
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  text = strip_utf8_bom(text);
  if (trim(text).empty()) return;
  ++stats_.lines;
  std::vector<std::string> cells = split_csv(text, config_.delimiter);
  auto fail = [&](StatusCode code, const std::string& why) {
    out.emplace_back(Status(code, "line " + std::to_string(line_number_) + ": " + why));
  };
  if (is_ins_csv_header(cells)) {
    Result<InsCsvColumns> columns = InsCsvColumns::find(cells, config_);
    if (!columns) {
      ++stats_.malformed;
      fail(StatusCode::kInvalidArgument, columns.status().message());
      return;
    }
    ++stats_.headers;
    columns_ = std::move(*columns);
    return;
  }
  if (!columns_) {
    ++stats_.before_header;
    fail(StatusCode::kUnavailable, "a data row before any header (set gnss.ins_header to the stream's columns)");
    return;
  }
  Result<GnssSample> r = columns_->parse(cells, config_);
  if (!r) {
    ++stats_.malformed;
    fail(StatusCode::kInvalidArgument, r.status().message());
    return;
  }
  ++stats_.decoded;
  out.push_back(std::move(r));
}

std::string* ins_csv_column(InsCsvConfig& c, std::string_view field) {
  const std::pair<std::string_view, std::string*> fields[] = {
      {"time", &c.time},         {"week", &c.week},           {"latitude", &c.latitude},
      {"longitude", &c.longitude}, {"altitude", &c.altitude}, {"roll", &c.roll},
      {"pitch", &c.pitch},       {"heading", &c.heading},     {"velocity_east", &c.velocity_east},
      {"velocity_north", &c.velocity_north}, {"velocity_up", &c.velocity_up}, {"velocity_down", &c.velocity_down},
      {"fix_quality", &c.fix_quality}, {"std_east", &c.std_east}, {"std_north", &c.std_north},
      {"std_up", &c.std_up}};
  for (const auto& [name, member] : fields) {
    if (name == field) return member;
  }
  return nullptr;
}

std::string_view ins_csv_fields() {
  return "time week latitude longitude altitude roll pitch heading velocity_east velocity_north velocity_up "
         "velocity_down fix_quality std_east std_north std_up";
}

}  // namespace cooptraj::gnss
