#include "cooptraj/gnss/nmea.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "cooptraj/gnss/checksum.hpp"
#include "cooptraj/gnss/gps_time.hpp"

namespace cooptraj::gnss {
namespace {

constexpr std::int64_t kNsPerDay = 86'400LL * kNsPerSecond;
constexpr double kKnotToMps = 1852.0 / 3600.0;

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool to_double(std::string_view s, double& out) noexcept {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

bool to_int(std::string_view s, int& out) noexcept {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

Status bad(std::string_view type, std::string_view what, std::string_view field) {
  return {StatusCode::kInvalidArgument,
          std::string(type) + " " + std::string(what) + ": '" + std::string(field.substr(0, 24)) + "'"};
}

// "hhmmss.sss" -> ns of day.
bool parse_time_of_day(std::string_view s, std::int64_t& ns) noexcept {
  if (s.size() < 6) return false;
  int hh = 0, mm = 0;
  double ss = 0;
  if (!to_int(s.substr(0, 2), hh) || !to_int(s.substr(2, 2), mm) || !to_double(s.substr(4), ss)) return false;
  if (hh < 0 || hh > 23 || mm < 0 || mm > 59 || ss < 0 || ss >= 61.0) return false;
  ns = (static_cast<std::int64_t>(hh) * 3600 + mm * 60) * kNsPerSecond + from_seconds(ss);
  return true;
}

// "ddmm.mmmm" + hemisphere -> degrees.
bool parse_angle(std::string_view value, std::string_view hemisphere, int degree_digits, double& deg) noexcept {
  if (value.size() < static_cast<std::size_t>(degree_digits) + 2) return false;
  int d = 0;
  double m = 0;
  if (!to_int(value.substr(0, static_cast<std::size_t>(degree_digits)), d) ||
      !to_double(value.substr(static_cast<std::size_t>(degree_digits)), m)) {
    return false;
  }
  if (d < 0 || m < 0 || m >= 60.0) return false;
  deg = d + m / 60.0;
  if (hemisphere == "S" || hemisphere == "W") {
    deg = -deg;
  } else if (hemisphere != "N" && hemisphere != "E") {
    return false;
  }
  return degree_digits == 2 ? std::abs(deg) <= 90.0 : std::abs(deg) <= 180.0;
}

// Sensor time from a time of day and the context's date (midnight rollover).
void stamp_from_time_of_day(GnssSample& s, std::int64_t ns_of_day, NmeaContext& ctx) {
  if (!ctx.has_date) return;
  // The date came with an earlier time of day; a time much earlier than it means
  // midnight has passed, much later means the date came just after midnight.
  std::int64_t day = ctx.day_unix;
  if (ns_of_day + kNsPerDay / 2 < ctx.last_ns_of_day) {
    day += 1;
  } else if (ns_of_day > ctx.last_ns_of_day + kNsPerDay / 2) {
    day -= 1;
  }
  s.has_sensor_time = true;
  s.sensor_stamp_ns = day * kNsPerDay + ns_of_day;
}

void set_date(NmeaContext& ctx, std::int64_t day_unix, std::int64_t ns_of_day) {
  ctx.has_date = true;
  ctx.day_unix = day_unix;
  ctx.last_ns_of_day = ns_of_day;
}

FixQuality gga_quality(int q) noexcept {
  switch (q) {
    case 1: return FixQuality::kSingle;
    case 2:
    case 3: return FixQuality::kDgps;
    case 4: return FixQuality::kRtkFixed;
    case 5: return FixQuality::kRtkFloat;
    case 6: return FixQuality::kDeadReckoning;
    default: return FixQuality::kNone;
  }
}

// RMC / VTG / GNS FAA mode letter.
FixQuality faa_quality(std::string_view mode, FixQuality otherwise) noexcept {
  if (mode.empty()) return otherwise;
  switch (mode.front()) {
    case 'A': return FixQuality::kSingle;
    case 'D': return FixQuality::kDgps;
    case 'R': return FixQuality::kRtkFixed;
    case 'F': return FixQuality::kRtkFloat;
    case 'E': return FixQuality::kDeadReckoning;
    case 'P': return FixQuality::kSingle;
    default: return FixQuality::kNone;  // N, S, M, V
  }
}

void set_ground_velocity(GnssSample& s, double speed_knots, double track_deg) {
  const double v = speed_knots * kKnotToMps;
  const double t = deg_to_rad(track_deg);
  s.velocity_east_mps = v * std::sin(t);
  s.velocity_north_mps = v * std::cos(t);
  s.velocity_up_mps = kNaN;
  s.content |= content::kVelocity;
}

Result<GnssSample> parse_gga(const std::vector<std::string_view>& f, NmeaContext& ctx) {
  if (f.size() < 15) return Status(StatusCode::kTruncated, "GGA has " + std::to_string(f.size()) + " of 15 fields");
  GnssSample s;
  s.message = "GGA";
  int quality = 0;
  if (!to_int(f[6], quality)) return bad("GGA", "quality", f[6]);
  s.fix_quality = gga_quality(quality);
  std::int64_t tod = 0;
  if (!f[1].empty()) {
    if (!parse_time_of_day(f[1], tod)) return bad("GGA", "time", f[1]);
    stamp_from_time_of_day(s, tod, ctx);
  }
  if (!f[2].empty() || !f[4].empty()) {
    if (!parse_angle(f[2], f[3], 2, s.latitude_deg)) return bad("GGA", "latitude", f[2]);
    if (!parse_angle(f[4], f[5], 3, s.longitude_deg)) return bad("GGA", "longitude", f[4]);
    if (!f[9].empty()) {
      if (!to_double(f[9], s.altitude_msl_m)) return bad("GGA", "altitude", f[9]);
      if (!f[11].empty()) {
        if (!to_double(f[11], s.geoid_separation_m)) return bad("GGA", "geoid separation", f[11]);
        s.height_m = s.altitude_msl_m + s.geoid_separation_m;
      }
    }
    s.content |= content::kPosition;
  } else {
    s.fix_quality = FixQuality::kNone;
  }
  int sats = 0;
  if (to_int(f[7], sats)) {
    s.satellites_used = sats;
    // A fix claimed with zero satellites in use (SiRF-II start-up) is no fix; gpsd agrees.
    if (sats == 0) s.fix_quality = FixQuality::kNone;
  }
  double hdop = 0;
  if (to_double(f[8], hdop)) s.hdop = hdop;
  return s;
}

Result<GnssSample> parse_rmc(const std::vector<std::string_view>& f, NmeaContext& ctx, const NmeaConfig& config) {
  if (f.size() < 10) return Status(StatusCode::kTruncated, "RMC has " + std::to_string(f.size()) + " of 12 fields");
  GnssSample s;
  s.message = "RMC";
  std::int64_t tod = 0;
  const bool has_time = !f[1].empty();
  if (has_time && !parse_time_of_day(f[1], tod)) return bad("RMC", "time", f[1]);
  if (!f[9].empty()) {
    int dd = 0, mm = 0, yy = 0;
    if (f[9].size() != 6 || !to_int(f[9].substr(0, 2), dd) || !to_int(f[9].substr(2, 2), mm) ||
        !to_int(f[9].substr(4, 2), yy) || dd < 1 || dd > 31 || mm < 1 || mm > 12) {
      return bad("RMC", "date", f[9]);
    }
    const int year = yy < config.century_pivot ? 2000 + yy : 1900 + yy;
    if (has_time) {
      set_date(ctx, days_from_civil(year, static_cast<unsigned>(mm), static_cast<unsigned>(dd)), tod);
      s.content |= content::kDate;
    }
  }
  if (has_time) stamp_from_time_of_day(s, tod, ctx);
  const bool valid = f[2] == "A";
  if (!f[3].empty() || !f[5].empty()) {
    if (!parse_angle(f[3], f[4], 2, s.latitude_deg)) return bad("RMC", "latitude", f[3]);
    if (!parse_angle(f[5], f[6], 3, s.longitude_deg)) return bad("RMC", "longitude", f[5]);
    s.content |= content::kPosition;
  }
  double speed = 0, track = 0;
  if (to_double(f[7], speed) && to_double(f[8], track)) set_ground_velocity(s, speed, track);
  const std::string_view mode = f.size() > 12 ? f[12] : std::string_view{};
  s.fix_quality = valid ? faa_quality(mode, FixQuality::kSingle) : FixQuality::kNone;
  return s;
}

Result<GnssSample> parse_vtg(const std::vector<std::string_view>& f) {
  if (f.size() < 9) return Status(StatusCode::kTruncated, "VTG has " + std::to_string(f.size()) + " of 9 fields");
  GnssSample s;
  s.message = "VTG";
  const std::string_view mode = f.size() > 9 ? f[9] : std::string_view{};
  s.fix_quality = faa_quality(mode, FixQuality::kSingle);
  double track = 0, knots = 0, kmh = 0;
  const bool has_speed = to_double(f[5], knots) || (to_double(f[7], kmh) && ((knots = kmh / 1.852), true));
  if (has_speed && to_double(f[1], track) && s.fix_quality != FixQuality::kNone) set_ground_velocity(s, knots, track);
  return s;
}

Result<GnssSample> parse_hdt(const std::vector<std::string_view>& f) {
  if (f.size() < 2) return Status(StatusCode::kTruncated, "HDT has too few fields");
  GnssSample s;
  s.message = "HDT";
  double heading = 0;
  if (!f[1].empty()) {
    if (!to_double(f[1], heading)) return bad("HDT", "heading", f[1]);
    s.yaw_rad = enu_yaw_from_azimuth_deg(heading);
    s.content |= content::kHeading;
  }
  return s;
}

Result<GnssSample> parse_gst(const std::vector<std::string_view>& f, NmeaContext& ctx) {
  if (f.size() < 9) return Status(StatusCode::kTruncated, "GST has " + std::to_string(f.size()) + " of 9 fields");
  GnssSample s;
  s.message = "GST";
  std::int64_t tod = 0;
  if (!f[1].empty()) {
    if (!parse_time_of_day(f[1], tod)) return bad("GST", "time", f[1]);
    stamp_from_time_of_day(s, tod, ctx);
  }
  double major = 0, minor = 0, orient = 0, lat_sd = 0, lon_sd = 0, alt_sd = 0;
  const bool has_ellipse = to_double(f[3], major) && to_double(f[4], minor) && to_double(f[5], orient);
  const bool has_axes = to_double(f[6], lat_sd) && to_double(f[7], lon_sd);
  const bool has_alt = to_double(f[8], alt_sd);
  if (!has_axes && !has_ellipse) return s;
  Covariance3 c{};
  if (has_ellipse && major > 0) {
    // Semi-major axis along azimuth `orient` (clockwise from north): unit (sin, cos) in EN.
    const double t = deg_to_rad(orient);
    const double ue = std::sin(t), un = std::cos(t);
    const double a2 = major * major, b2 = minor * minor;
    c[0] = a2 * ue * ue + b2 * un * un;
    c[4] = a2 * un * un + b2 * ue * ue;
    c[1] = c[3] = (a2 - b2) * ue * un;
  } else {
    c[0] = lon_sd * lon_sd;
    c[4] = lat_sd * lat_sd;
  }
  c[8] = has_alt ? alt_sd * alt_sd : kNaN;
  s.position_covariance_enu_m2 = c;
  s.content |= content::kPositionCovariance;
  return s;
}

Result<GnssSample> parse_zda(const std::vector<std::string_view>& f, NmeaContext& ctx) {
  if (f.size() < 5) return Status(StatusCode::kTruncated, "ZDA has too few fields");
  GnssSample s;
  s.message = "ZDA";
  std::int64_t tod = 0;
  int dd = 0, mm = 0, yyyy = 0;
  if (f[1].empty() || f[2].empty()) return s;
  if (!parse_time_of_day(f[1], tod)) return bad("ZDA", "time", f[1]);
  if (!to_int(f[2], dd) || !to_int(f[3], mm) || !to_int(f[4], yyyy) || dd < 1 || dd > 31 || mm < 1 || mm > 12 ||
      yyyy < 1980 || yyyy > 2200) {
    return bad("ZDA", "date", f[2]);
  }
  set_date(ctx, days_from_civil(yyyy, static_cast<unsigned>(mm), static_cast<unsigned>(dd)), tod);
  s.content |= content::kDate;
  stamp_from_time_of_day(s, tod, ctx);
  return s;
}

}  // namespace

Result<GnssSample> parse_nmea(std::string_view sentence, NmeaContext& context, const NmeaConfig& config) {
  while (!sentence.empty() && (sentence.back() == '\r' || sentence.back() == '\n')) sentence.remove_suffix(1);
  if (sentence.size() < 7 || sentence.front() != '$') return Status(StatusCode::kInvalidArgument, "not an NMEA sentence");
  std::string_view body = sentence.substr(1);
  if (const auto star = body.rfind('*'); star != std::string_view::npos) {
    if (body.size() != star + 3) return Status(StatusCode::kInvalidArgument, "NMEA checksum field malformed");
    const int hi = hex_value(body[star + 1]), lo = hex_value(body[star + 2]);
    if (hi < 0 || lo < 0) return Status(StatusCode::kInvalidArgument, "NMEA checksum field malformed");
    body = body.substr(0, star);
    if (nmea_checksum(body) != static_cast<std::uint8_t>(hi * 16 + lo)) {
      return Status(StatusCode::kInvalidArgument, "NMEA checksum mismatch");
    }
  } else if (config.require_checksum) {
    return Status(StatusCode::kInvalidArgument, "NMEA sentence without checksum");
  }
  std::vector<std::string_view> f;
  std::size_t begin = 0;
  for (std::size_t i = 0; i <= body.size(); ++i) {
    if (i == body.size() || body[i] == ',') {
      f.push_back(body.substr(begin, i - begin));
      begin = i + 1;
    }
  }
  const std::string_view address = f[0];
  if (address.size() < 5 || address.front() == 'P') {
    return Status(StatusCode::kNotFound, "unsupported NMEA sentence " + std::string(address.substr(0, 8)));
  }
  const std::string_view type = address.substr(address.size() - 3);
  Result<GnssSample> r = Status(StatusCode::kNotFound, "unsupported NMEA sentence " + std::string(type));
  if (type == "GGA") {
    r = parse_gga(f, context);
  } else if (type == "RMC") {
    r = parse_rmc(f, context, config);
  } else if (type == "VTG") {
    r = parse_vtg(f);
  } else if (type == "HDT") {
    r = parse_hdt(f);
  } else if (type == "GST") {
    r = parse_gst(f, context);
  } else if (type == "ZDA") {
    r = parse_zda(f, context);
  }
  if (r) r->protocol = Protocol::kNmea;
  return r;
}

}  // namespace cooptraj::gnss
