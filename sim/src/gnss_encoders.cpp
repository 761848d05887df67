#include "cooptraj/sim/gnss_encoders.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <string_view>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/gnss/checksum.hpp"
#include "cooptraj/gnss/gps_time.hpp"

namespace cooptraj::sim {
namespace {

constexpr std::int64_t kNsPerDay = 86'400LL * kNsPerSecond;
constexpr double kKnotMps = 1852.0 / 3600.0;
constexpr double kPi = 3.14159265358979323846;

// ------------------------------------------------------------- helpers ----

std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_string(const char* format, ...) {
  char buf[128];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  if (n < 0) return {};
  if (static_cast<std::size_t>(n) < sizeof buf) return std::string(buf, static_cast<std::size_t>(n));
  std::string out(static_cast<std::size_t>(n) + 1, '\0');
  va_start(args, format);
  std::vsnprintf(out.data(), out.size(), format, args);
  va_end(args);
  out.resize(static_cast<std::size_t>(n));
  return out;
}

// "+ 0.0" turns -0 into 0, so an exact zero never prints as "-0.0000".
std::string fixed(double v, int decimals) { return printf_string("%.*f", decimals, v + 0.0); }

/// kInvalidArgument naming the first non-finite value.
Status check_finite(std::initializer_list<std::pair<const char*, double>> values) {
  for (const auto& [name, v] : values) {
    if (!std::isfinite(v)) return {StatusCode::kInvalidArgument, std::string(name) + " is not finite"};
  }
  return Status::ok();
}

Status check_sample(const InsSample& s) {
  if (Status st = check_finite({{"latitude", s.latitude_deg}, {"longitude", s.longitude_deg}, {"height", s.height_m},
                                {"geoid separation", s.geoid_separation_m}, {"roll", s.roll_deg},
                                {"pitch", s.pitch_deg}, {"heading", s.heading_deg},
                                {"velocity east", s.velocity_east_mps}, {"velocity north", s.velocity_north_mps},
                                {"velocity up", s.velocity_up_mps}, {"std east", s.std_east_m},
                                {"std north", s.std_north_m}, {"std up", s.std_up_m},
                                {"std velocity east", s.std_velocity_east_mps},
                                {"std velocity north", s.std_velocity_north_mps},
                                {"std velocity up", s.std_velocity_up_mps}, {"std roll", s.std_roll_deg},
                                {"std pitch", s.std_pitch_deg}, {"std heading", s.std_heading_deg},
                                {"hdop", s.hdop}, {"differential age", s.differential_age_s}});
      !st) {
    return st;
  }
  if (std::abs(s.latitude_deg) > 90.0 || std::abs(s.longitude_deg) > 180.0) {
    return {StatusCode::kOutOfRange, "latitude/longitude outside [-90, 90] x [-180, 180]"};
  }
  return Status::ok();
}

Status check_imu(const InsSample& s) {
  return check_finite({{"acceleration x", s.acceleration_mps2[0]}, {"acceleration y", s.acceleration_mps2[1]},
                       {"acceleration z", s.acceleration_mps2[2]}, {"angular rate x", s.angular_rate_dps[0]},
                       {"angular rate y", s.angular_rate_dps[1]}, {"angular rate z", s.angular_rate_dps[2]}});
}

/// GPS ns since the GPS epoch of a UTC instant.
std::int64_t gps_ns_of(TimestampNs time_ns, int gps_minus_utc_s) noexcept {
  if (gps_minus_utc_s < 0) return gnss::gps_ns_from_unix_ns(time_ns);
  return time_ns + (gps_minus_utc_s - gnss::kGpsEpochUnixSeconds) * kNsPerSecond;
}

Status check_gps_time(std::int64_t gps_ns) {
  if (gps_ns < 0) return {StatusCode::kOutOfRange, "time before the GPS epoch (1980-01-06)"};
  if (gps_ns / kNsPerSecond / gnss::kSecondsPerGpsWeek >= 10000) {
    return {StatusCode::kOutOfRange, "GPS week beyond 9999"};
  }
  return Status::ok();
}

// -------------------------------------------------------------- NovAtel ----

struct EnumName {
  int value;
  std::string_view name;
};
constexpr EnumName kTimeStatusNames[] = {
    {20, "UNKNOWN"},  {60, "APPROXIMATE"}, {80, "COARSEADJUSTING"}, {100, "COARSE"},
    {120, "COARSESTEERING"}, {130, "FREEWHEELING"}, {140, "FINEADJUSTING"}, {160, "FINE"},
    {170, "FINEBACKUPSTEERING"}, {180, "FINESTEERING"}, {200, "SATTIME"}};
constexpr EnumName kPositionTypeNames[] = {
    {0, "NONE"},         {16, "SINGLE"},        {17, "PSRDIFF"},       {19, "PROPAGATED"},
    {34, "NARROW_FLOAT"}, {50, "NARROW_INT"},   {53, "INS_PSRSP"},     {54, "INS_PSRDIFF"},
    {55, "INS_RTKFLOAT"}, {56, "INS_RTKFIXED"}};
constexpr EnumName kInsStatusNames[] = {{0, "INS_INACTIVE"}, {1, "INS_ALIGNING"}, {3, "INS_SOLUTION_GOOD"}};
constexpr EnumName kSolutionStatusNames[] = {{0, "SOL_COMPUTED"}, {1, "INSUFFICIENT_OBS"}};

template <std::size_t N>
std::string enum_text(const EnumName (&table)[N], int value) {
  for (const auto& e : table) {
    if (e.value == value) return std::string(e.name);
  }
  return std::to_string(value);  // the parser accepts numeric enums
}

/// One body field of a NovAtel log, written identically in ASCII and binary.
struct Field {
  enum class Kind : std::uint8_t { kEnum, kU32, kU16, kU8, kHexU32, kHexU8, kF64, kF32, kString4 };
  Kind kind;
  double value = 0.0;  ///< numbers and the binary value of enums
  std::string text;    ///< ASCII enum name, or the string
  int decimals = 4;    ///< ASCII decimals of kF64 / kF32
};

Field f64(double v, int decimals) { return {Field::Kind::kF64, v, {}, decimals}; }
Field f32(double v, int decimals) { return {Field::Kind::kF32, v, {}, decimals}; }
Field u32(std::uint32_t v) { return {Field::Kind::kU32, static_cast<double>(v), {}, 0}; }
Field u16(std::uint16_t v) { return {Field::Kind::kU16, static_cast<double>(v), {}, 0}; }
Field u8(std::uint8_t v) { return {Field::Kind::kU8, static_cast<double>(v), {}, 0}; }
Field hex32(std::uint32_t v) { return {Field::Kind::kHexU32, static_cast<double>(v), {}, 0}; }
Field hex8(std::uint8_t v) { return {Field::Kind::kHexU8, static_cast<double>(v), {}, 0}; }
Field enum_field(int v, std::string name) { return {Field::Kind::kEnum, static_cast<double>(v), std::move(name), 0}; }
Field string4(std::string s) { return {Field::Kind::kString4, 0.0, std::move(s), 0}; }

template <typename T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the wire is little-endian like x86-64 / aarch64 hosts
  out.insert(out.end(), b, b + sizeof(T));
}

struct LogHeader {
  std::string_view name;  ///< without the A / B suffix
  std::uint16_t id;
  GpsWeekMs time;
};

std::string ascii_log(const LogHeader& h, const std::vector<Field>& fields, const NovatelEncoderConfig& c) {
  std::string body = std::string(h.name) + "A," + c.port_name + ",0," + fixed(c.idle_time_pct, 1) + "," +
                     enum_text(kTimeStatusNames, c.time_status) + "," + std::to_string(h.time.week) + "," +
                     printf_string("%u.%03u", h.time.ms / 1000U, h.time.ms % 1000U) + "," +
                     printf_string("%08x", c.receiver_status) + ",0000," + std::to_string(c.software_build) + ";";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    if (i > 0) body += ',';
    switch (f.kind) {
      case Field::Kind::kEnum: body += f.text; break;
      case Field::Kind::kU32:
      case Field::Kind::kU16:
      case Field::Kind::kU8: body += printf_string("%.0f", f.value); break;
      case Field::Kind::kHexU32: body += printf_string("%08x", static_cast<unsigned>(f.value)); break;
      case Field::Kind::kHexU8: body += printf_string("%02x", static_cast<unsigned>(f.value)); break;
      case Field::Kind::kF64:
      case Field::Kind::kF32: body += fixed(f.value, f.decimals); break;
      case Field::Kind::kString4: body += "\"" + f.text + "\""; break;
    }
  }
  return "#" + body + printf_string("*%08x\r\n", gnss::novatel_crc32(body));
}

std::vector<std::uint8_t> binary_log(const LogHeader& h, const std::vector<Field>& fields,
                                     const NovatelEncoderConfig& c) {
  std::vector<std::uint8_t> body;
  for (const Field& f : fields) {
    switch (f.kind) {
      case Field::Kind::kEnum:
      case Field::Kind::kU32:
      case Field::Kind::kHexU32: put_le(body, static_cast<std::uint32_t>(f.value)); break;
      case Field::Kind::kU16: put_le(body, static_cast<std::uint16_t>(f.value)); break;
      case Field::Kind::kU8:
      case Field::Kind::kHexU8: body.push_back(static_cast<std::uint8_t>(f.value)); break;
      case Field::Kind::kF64: put_le(body, f.value); break;
      case Field::Kind::kF32: put_le(body, static_cast<float>(f.value)); break;
      case Field::Kind::kString4:
        for (std::size_t k = 0; k < 4; ++k) body.push_back(k < f.text.size() ? static_cast<std::uint8_t>(f.text[k]) : 0);
        break;
    }
  }
  std::vector<std::uint8_t> out = {0xAA, 0x44, 0x12, 28};
  put_le(out, h.id);
  out.push_back(0x00);  // message type: binary, original message
  out.push_back(c.port_address);
  put_le(out, static_cast<std::uint16_t>(body.size()));
  put_le(out, std::uint16_t{0});  // sequence
  const double idle = std::clamp(c.idle_time_pct, 0.0, 127.5) * 2.0;  // 0.5 % units
  out.push_back(static_cast<std::uint8_t>(std::lround(idle)));
  out.push_back(static_cast<std::uint8_t>(c.time_status));
  put_le(out, static_cast<std::uint16_t>(h.time.week));
  put_le(out, h.time.ms);
  put_le(out, c.receiver_status);
  put_le(out, std::uint16_t{0});  // reserved
  put_le(out, c.software_build);
  out.insert(out.end(), body.begin(), body.end());
  put_le(out, gnss::novatel_crc32(out.data(), out.size()));
  return out;
}

/// The header time of a sample, or why it has none.
Result<GpsWeekMs> header_time(const InsSample& s, const NovatelEncoderConfig& c) {
  const std::int64_t gps_ns = gps_ns_of(s.time_ns, c.gps_minus_utc_s);
  if (Status st = check_gps_time(gps_ns); !st) return st;
  return gps_week_ms(s.time_ns, c.gps_minus_utc_s);
}

// Undulation is a float32 on the wire (4 decimals in ASCII): the MSL height is
// computed from the value actually written so MSL + undulation = height.
double written_undulation(double undulation_m, bool binary) {
  return binary ? static_cast<double>(static_cast<float>(undulation_m)) : std::round(undulation_m * 1e4) / 1e4;
}

std::vector<Field> inspvax_fields(const InsSample& s, bool binary) {
  const NovatelSolutionCodes codes = novatel_ins_codes(s);
  const double und = written_undulation(s.geoid_separation_m, binary);
  return {enum_field(codes.ins_status, enum_text(kInsStatusNames, codes.ins_status)),
          enum_field(codes.position_type, enum_text(kPositionTypeNames, codes.position_type)),
          f64(s.latitude_deg, 11), f64(s.longitude_deg, 11), f64(s.height_m - und, 4), f32(und, 4),
          f64(s.velocity_north_mps, 4), f64(s.velocity_east_mps, 4), f64(s.velocity_up_mps, 4),
          f64(s.roll_deg, 9), f64(s.pitch_deg, 9), f64(wrap_degrees_360(s.heading_deg), 9),
          f32(s.std_north_m, 4), f32(s.std_east_m, 4), f32(s.std_up_m, 4),
          f32(s.std_velocity_north_mps, 4), f32(s.std_velocity_east_mps, 4), f32(s.std_velocity_up_mps, 4),
          f32(s.std_roll_deg, 4), f32(s.std_pitch_deg, 4), f32(s.std_heading_deg, 4),
          hex32(0), u16(0)};
}

std::vector<Field> bestpos_fields(const InsSample& s, bool binary) {
  const NovatelSolutionCodes codes = novatel_gnss_codes(s);
  const double und = written_undulation(s.geoid_separation_m, binary);
  const auto sats = static_cast<std::uint8_t>(std::clamp(s.satellites_used, 0, 255));
  const auto tracked = static_cast<std::uint8_t>(std::clamp(s.satellites_tracked, 0, 255));
  const bool differential = s.fix_quality == FixQuality::kDgps || s.fix_quality == FixQuality::kRtkFloat ||
                            s.fix_quality == FixQuality::kRtkFixed;
  return {enum_field(codes.solution_status, enum_text(kSolutionStatusNames, codes.solution_status)),
          enum_field(codes.position_type, enum_text(kPositionTypeNames, codes.position_type)),
          f64(s.latitude_deg, 11), f64(s.longitude_deg, 11), f64(s.height_m - und, 4), f32(und, 4),
          enum_field(61, "WGS84"),
          f32(s.std_north_m, 4), f32(s.std_east_m, 4), f32(s.std_up_m, 4),
          string4(differential ? "0" : ""), f32(differential ? s.differential_age_s : 0.0, 3), f32(0.0, 3),
          u8(tracked), u8(sats), u8(sats), u8(sats), hex8(0), hex8(0), hex8(0), hex8(0x33)};
}

Result<std::vector<Field>> corrimudata_fields(const InsSample& s, const NovatelEncoderConfig& c) {
  if (Status st = check_imu(s); !st) return st;
  if (!(c.imu_rate_hz > 0.0) || !std::isfinite(c.imu_rate_hz)) {
    return Status(StatusCode::kInvalidArgument, "imu_rate_hz must be > 0");
  }
  const std::int64_t gps_ns = gps_ns_of(s.time_ns, c.gps_minus_utc_s);
  if (Status st = check_gps_time(gps_ns); !st) return st;
  const std::int64_t week = gps_ns / (gnss::kSecondsPerGpsWeek * kNsPerSecond);
  const std::int64_t ns_of_week = gps_ns - week * gnss::kSecondsPerGpsWeek * kNsPerSecond;
  const double per_sample = 1.0 / c.imu_rate_hz;
  const double deg = kPi / 180.0;
  // Body x forward, y left, z up -> IMU frame x right, y forward, z up.
  return std::vector<Field>{u32(static_cast<std::uint32_t>(week)), f64(static_cast<double>(ns_of_week) * 1e-9, 9),
                            f64(-s.angular_rate_dps[1] * deg * per_sample, 12),  // pitch rate, about x right
                            f64(s.angular_rate_dps[0] * deg * per_sample, 12),   // roll rate, about y forward
                            f64(s.angular_rate_dps[2] * deg * per_sample, 12),   // yaw rate, about z up
                            f64(-s.acceleration_mps2[1] * per_sample, 12),        // lateral (right)
                            f64(s.acceleration_mps2[0] * per_sample, 12),         // longitudinal
                            f64(s.acceleration_mps2[2] * per_sample, 12)};        // vertical
}

template <typename Encoded, bool kBinary>
Result<Encoded> encode_log(std::string_view name, std::uint16_t id, const InsSample& s, const NovatelEncoderConfig& c,
                           std::vector<Field> (*make_fields)(const InsSample&, bool)) {
  if (Status st = check_sample(s); !st) return st;
  const auto t = header_time(s, c);
  if (!t) return t.status();
  const std::vector<Field> fields = make_fields(s, kBinary);
  if constexpr (kBinary) {
    return binary_log({name, id, *t}, fields, c);
  } else {
    return ascii_log({name, id, *t}, fields, c);
  }
}

// ----------------------------------------------------------------- NMEA ----

/// "ddmm.mmmmmmm" / "dddmm.mmmmmmm" of |deg|, rounded in integer units so the
/// minutes never print as 60.
std::string nmea_angle(double deg, int degree_digits, int decimals) {
  const double unit = std::pow(10.0, decimals);
  const auto total = static_cast<long long>(std::llround(std::abs(deg) * 60.0 * unit));
  const auto per_degree = static_cast<long long>(60.0 * unit);
  const long long d = total / per_degree;
  const long long rem = total % per_degree;
  const auto u = static_cast<long long>(unit);
  if (decimals <= 0) return printf_string("%0*lld%02lld", degree_digits, d, rem);
  return printf_string("%0*lld%02lld.%0*lld", degree_digits, d, rem / u, decimals, rem % u);
}

struct UtcParts {
  std::int64_t days = 0;       ///< since 1970-01-01
  std::int64_t cs_of_day = 0;  ///< centiseconds since midnight
};

UtcParts utc_parts(TimestampNs t) {
  constexpr std::int64_t kNsPerCs = 10'000'000;
  std::int64_t cs = t >= 0 ? (t + kNsPerCs / 2) / kNsPerCs : -((-t + kNsPerCs / 2) / kNsPerCs);
  constexpr std::int64_t kCsPerDay = kNsPerDay / kNsPerCs;
  std::int64_t days = cs >= 0 ? cs / kCsPerDay : -((-cs + kCsPerDay - 1) / kCsPerDay);
  return {days, cs - days * kCsPerDay};
}

std::string nmea_time(const UtcParts& p) {
  const std::int64_t s = p.cs_of_day / 100;
  return printf_string("%02lld%02lld%02lld.%02lld", static_cast<long long>(s / 3600), static_cast<long long>(s / 60 % 60),
                       static_cast<long long>(s % 60), static_cast<long long>(p.cs_of_day % 100));
}

/// Civil date of days since 1970-01-01 (Howard Hinnant's civil_from_days).
void civil_from_days(std::int64_t z, int& y, unsigned& m, unsigned& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y = static_cast<int>(static_cast<std::int64_t>(yoe) + era * 400) + (m <= 2 ? 1 : 0);
}

std::string nmea_sentence(const std::string& body) {
  return "$" + body + printf_string("*%02X\r\n", gnss::nmea_checksum(body));
}

Status check_talker(const NmeaEncoderConfig& c) {
  if (c.talker.size() != 2) return {StatusCode::kInvalidArgument, "NMEA talker must have 2 characters"};
  if (c.minute_decimals < 0 || c.minute_decimals > 9) return {StatusCode::kInvalidArgument, "minute_decimals not in 0..9"};
  return Status::ok();
}

bool has_fix(const InsSample& s) { return s.fix_quality != FixQuality::kNone; }

std::string position_fields(const InsSample& s, const NmeaEncoderConfig& c) {
  if (!has_fix(s)) return ",,,";
  return nmea_angle(s.latitude_deg, 2, c.minute_decimals) + (s.latitude_deg < 0 ? ",S," : ",N,") +
         nmea_angle(s.longitude_deg, 3, c.minute_decimals) + (s.longitude_deg < 0 ? ",W" : ",E");
}

// ----------------------------------------------------------------- CSV -----

std::string ns_decimal(std::int64_t ns, int decimals) {
  // ns >= 0 (checked by the caller); round to `decimals` digits.
  std::int64_t q = 1;
  for (int i = decimals; i < 9; ++i) q *= 10;
  const std::int64_t r = (ns + q / 2) / q;
  std::int64_t p = 1;
  for (int i = 0; i < decimals; ++i) p *= 10;
  if (decimals == 0) return std::to_string(r);
  return printf_string("%lld.%0*lld", static_cast<long long>(r / p), decimals, static_cast<long long>(r % p));
}

}  // namespace

// ---------------------------------------------------------------- public ---

NovatelSolutionCodes novatel_ins_codes(const InsSample& s) noexcept {
  NovatelSolutionCodes c;
  c.ins_status = s.ins_aligned ? 3 : 1;
  switch (s.fix_quality) {
    case FixQuality::kRtkFixed: c.position_type = 56; break;
    case FixQuality::kRtkFloat: c.position_type = 55; break;
    case FixQuality::kDgps: c.position_type = 54; break;
    case FixQuality::kSingle: c.position_type = 53; break;
    case FixQuality::kDeadReckoning: c.position_type = 19; break;
    case FixQuality::kNone: c.position_type = 0; break;
  }
  return c;
}

NovatelSolutionCodes novatel_gnss_codes(const InsSample& s) noexcept {
  NovatelSolutionCodes c;
  switch (s.fix_quality) {
    case FixQuality::kRtkFixed: c.position_type = 50; break;
    case FixQuality::kRtkFloat: c.position_type = 34; break;
    case FixQuality::kDgps: c.position_type = 17; break;
    case FixQuality::kSingle: c.position_type = 16; break;
    case FixQuality::kDeadReckoning: c.position_type = 19; break;
    case FixQuality::kNone:
      c.position_type = 0;
      c.solution_status = 1;  // INSUFFICIENT_OBS
      break;
  }
  return c;
}

GpsWeekMs gps_week_ms(TimestampNs time_ns, int gps_minus_utc_s) noexcept {
  const std::int64_t gps_ns = gps_ns_of(time_ns, gps_minus_utc_s);
  if (gps_ns < 0) return {};
  const std::int64_t ms = (gps_ns + kNsPerMs / 2) / kNsPerMs;
  constexpr std::int64_t kMsPerWeek = gnss::kSecondsPerGpsWeek * 1000;
  return {static_cast<int>(ms / kMsPerWeek), static_cast<std::uint32_t>(ms % kMsPerWeek)};
}

Result<std::string> encode_inspvax_ascii(const InsSample& s, const NovatelEncoderConfig& c) {
  return encode_log<std::string, false>("INSPVAX", 1465, s, c, inspvax_fields);
}
Result<std::vector<std::uint8_t>> encode_inspvax_binary(const InsSample& s, const NovatelEncoderConfig& c) {
  return encode_log<std::vector<std::uint8_t>, true>("INSPVAX", 1465, s, c, inspvax_fields);
}
Result<std::string> encode_bestpos_ascii(const InsSample& s, const NovatelEncoderConfig& c) {
  return encode_log<std::string, false>("BESTPOS", 42, s, c, bestpos_fields);
}
Result<std::vector<std::uint8_t>> encode_bestpos_binary(const InsSample& s, const NovatelEncoderConfig& c) {
  return encode_log<std::vector<std::uint8_t>, true>("BESTPOS", 42, s, c, bestpos_fields);
}

Result<std::string> encode_corrimudata_ascii(const InsSample& s, const NovatelEncoderConfig& c) {
  auto fields = corrimudata_fields(s, c);
  if (!fields) return fields.status();
  return ascii_log({"CORRIMUDATA", 812, gps_week_ms(s.time_ns, c.gps_minus_utc_s)}, *fields, c);
}
Result<std::vector<std::uint8_t>> encode_corrimudata_binary(const InsSample& s, const NovatelEncoderConfig& c) {
  auto fields = corrimudata_fields(s, c);
  if (!fields) return fields.status();
  return binary_log({"CORRIMUDATA", 812, gps_week_ms(s.time_ns, c.gps_minus_utc_s)}, *fields, c);
}

Result<std::string> encode_gga(const InsSample& s, const NmeaEncoderConfig& c) {
  if (Status st = check_sample(s); !st) return st;
  if (Status st = check_talker(c); !st) return st;
  int quality = 0;
  switch (s.fix_quality) {
    case FixQuality::kNone: quality = 0; break;
    case FixQuality::kSingle: quality = 1; break;
    case FixQuality::kDgps: quality = 2; break;
    case FixQuality::kRtkFixed: quality = 4; break;
    case FixQuality::kRtkFloat: quality = 5; break;
    case FixQuality::kDeadReckoning: quality = 6; break;
  }
  const bool differential = quality == 2 || quality == 4 || quality == 5;
  const double sep = std::round(s.geoid_separation_m * 1e4) / 1e4;  // as written: MSL + sep = height
  std::string body = c.talker + "GGA," + nmea_time(utc_parts(s.time_ns)) + "," + position_fields(s, c) + "," +
                     std::to_string(quality) + "," + printf_string("%02d", std::clamp(s.satellites_used, 0, 99)) + "," +
                     fixed(s.hdop, 1) + ",";
  if (has_fix(s)) {
    body += fixed(s.height_m - sep, 4) + ",M," + fixed(sep, 4) + ",M,";
  } else {
    body += ",M,,M,";
  }
  body += differential ? fixed(s.differential_age_s, 1) + ",0000" : ",";
  return nmea_sentence(body);
}

Result<std::string> encode_rmc(const InsSample& s, const NmeaEncoderConfig& c) {
  if (Status st = check_sample(s); !st) return st;
  if (Status st = check_talker(c); !st) return st;
  const UtcParts p = utc_parts(s.time_ns);
  int y = 0;
  unsigned m = 0, d = 0;
  civil_from_days(p.days, y, m, d);
  char mode = 'N';
  switch (s.fix_quality) {
    case FixQuality::kNone: mode = 'N'; break;
    case FixQuality::kSingle: mode = 'A'; break;
    case FixQuality::kDgps: mode = 'D'; break;
    case FixQuality::kRtkFixed: mode = 'R'; break;
    case FixQuality::kRtkFloat: mode = 'F'; break;
    case FixQuality::kDeadReckoning: mode = 'E'; break;
  }
  const double speed_kn = std::hypot(s.velocity_east_mps, s.velocity_north_mps) / kKnotMps;
  const double track_deg = wrap_degrees_360(std::atan2(s.velocity_east_mps, s.velocity_north_mps) * 180.0 / kPi);
  std::string body = c.talker + "RMC," + nmea_time(p) + (has_fix(s) ? ",A," : ",V,") + position_fields(s, c) + ",";
  body += has_fix(s) ? fixed(speed_kn, 3) + "," + fixed(track_deg, 3) : ",";
  body += printf_string(",%02u%02u%02d,,,", d, m, ((y % 100) + 100) % 100);
  body += mode;
  return nmea_sentence(body);
}

Result<std::string> encode_hdt(const InsSample& s, const NmeaEncoderConfig& c) {
  if (Status st = check_finite({{"heading", s.heading_deg}}); !st) return st;
  if (Status st = check_talker(c); !st) return st;
  return nmea_sentence(c.talker + "HDT," + fixed(wrap_degrees_360(s.heading_deg), 3) + ",T");
}

std::string ins_csv_header(const InsCsvEncoderConfig& c) {
  static constexpr std::string_view kColumns[] = {
      "Time (s)",          "Week",               "GpsSecondsOfWeek (s)", "Lat (deg)",
      "Long (deg)",        "Alt (m)",            "Roll (deg)",           "Pitch (deg)",
      "Heading (deg)",     "VelEast (m/s)",      "VelNorth (m/s)",       "VelUp (m/s)",
      "AccelX (m/s^2)",    "AccelY (m/s^2)",     "AccelZ (m/s^2)",       "AngRateX (deg/s)",
      "AngRateY (deg/s)",  "AngRateZ (deg/s)",   "PosEastStdev (m)",     "PosNorthStdev (m)",
      "PosUpStdev (m)",    "VelEastStdev (m/s)", "VelNorthStdev (m/s)",  "VelUpStdev (m/s)",
      "RollStdev (deg)",   "PitchStdev (deg)",   "HeadingStdev (deg)",   "FixQuality",
      "NumSats"};
  std::string out;
  for (std::size_t i = 0; i < std::size(kColumns); ++i) {
    if (i > 0) out += c.delimiter;
    out += kColumns[i];
  }
  return out + "\n";
}

Result<std::string> encode_ins_csv_row(const InsSample& s, const InsCsvEncoderConfig& c) {
  if (Status st = check_sample(s); !st) return st;
  if (Status st = check_imu(s); !st) return st;
  if (c.time_decimals < 0 || c.time_decimals > 9) return Status(StatusCode::kInvalidArgument, "time_decimals not in 0..9");
  const std::int64_t gps_ns = gps_ns_of(s.time_ns, c.gps_minus_utc_s);
  if (Status st = check_gps_time(gps_ns); !st) return st;
  const std::int64_t week_ns = gnss::kSecondsPerGpsWeek * kNsPerSecond;
  const std::int64_t week = gps_ns / week_ns;
  const char sep = c.delimiter;
  std::string row = ns_decimal(gps_ns, c.time_decimals);
  auto add = [&](const std::string& cell) {
    row += sep;
    row += cell;
  };
  add(std::to_string(week));
  add(ns_decimal(gps_ns - week * week_ns, c.time_decimals));
  add(fixed(s.latitude_deg, 9));
  add(fixed(s.longitude_deg, 9));
  add(fixed(s.height_m, 4));
  add(fixed(s.roll_deg, 6));
  add(fixed(s.pitch_deg, 6));
  add(fixed(wrap_degrees_360(s.heading_deg), 6));
  add(fixed(s.velocity_east_mps, 4));
  add(fixed(s.velocity_north_mps, 4));
  add(fixed(s.velocity_up_mps, 4));
  // OXTS body axes: X forward, Y right, Z down.
  add(fixed(s.acceleration_mps2[0], 4));
  add(fixed(-s.acceleration_mps2[1], 4));
  add(fixed(-s.acceleration_mps2[2], 4));
  add(fixed(s.angular_rate_dps[0], 4));
  add(fixed(-s.angular_rate_dps[1], 4));
  add(fixed(-s.angular_rate_dps[2], 4));
  add(fixed(s.std_east_m, 4));
  add(fixed(s.std_north_m, 4));
  add(fixed(s.std_up_m, 4));
  add(fixed(s.std_velocity_east_mps, 4));
  add(fixed(s.std_velocity_north_mps, 4));
  add(fixed(s.std_velocity_up_mps, 4));
  add(fixed(s.std_roll_deg, 4));
  add(fixed(s.std_pitch_deg, 4));
  add(fixed(s.std_heading_deg, 4));
  add(std::to_string(static_cast<int>(s.fix_quality)));
  add(std::to_string(s.satellites_used));
  return row + "\n";
}

}  // namespace cooptraj::sim
