#include "cooptraj/gnss/novatel.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "cooptraj/gnss/checksum.hpp"
#include "cooptraj/gnss/gps_time.hpp"

namespace cooptraj::gnss {
namespace {

// ---------------------------------------------------------------- enums ----
struct EnumName {
  std::string_view name;
  int value;
};

constexpr EnumName kSolutionStatus[] = {
    {"SOL_COMPUTED", 0}, {"INSUFFICIENT_OBS", 1}, {"NO_CONVERGENCE", 2}, {"SINGULARITY", 3},
    {"COV_TRACE", 4},    {"TEST_DIST", 5},        {"COLD_START", 6},     {"V_H_LIMIT", 7},
    {"VARIANCE", 8},     {"RESIDUALS", 9},        {"INTEGRITY_WARNING", 13}, {"PENDING", 18},
    {"INVALID_FIX", 19}, {"UNAUTHORIZED", 20},    {"INVALID_RATE", 22}};
constexpr EnumName kPositionType[] = {
    {"NONE", 0},          {"FIXEDPOS", 1},       {"FIXEDHEIGHT", 2},      {"DOPPLER_VELOCITY", 8},
    {"SINGLE", 16},       {"PSRDIFF", 17},       {"WAAS", 18},            {"PROPAGATED", 19},
    {"L1_FLOAT", 32},     {"IONOFREE_FLOAT", 33}, {"NARROW_FLOAT", 34},   {"L1_INT", 48},
    {"WIDE_INT", 49},     {"NARROW_INT", 50},    {"RTK_DIRECT_INS", 51},  {"INS_SBAS", 52},
    {"INS_PSRSP", 53},    {"INS_PSRDIFF", 54},   {"INS_RTKFLOAT", 55},    {"INS_RTKFIXED", 56},
    {"PPP_CONVERGING", 68}, {"PPP", 69},         {"OPERATIONAL", 70},     {"WARNING", 71},
    {"OUT_OF_BOUNDS", 72}, {"INS_PPP_CONVERGING", 73}, {"INS_PPP", 74},   {"PPP_BASIC_CONVERGING", 77},
    {"PPP_BASIC", 78},    {"INS_PPP_BASIC_CONVERGING", 79}, {"INS_PPP_BASIC", 80}};
constexpr EnumName kInsStatus[] = {
    {"INS_INACTIVE", 0},  {"INS_ALIGNING", 1},   {"INS_HIGH_VARIANCE", 2}, {"INS_SOLUTION_GOOD", 3},
    {"INS_SOLUTION_FREE", 6}, {"INS_ALIGNMENT_COMPLETE", 7}, {"DETERMINING_ORIENTATION", 8},
    {"WAITING_INITIALPOS", 9}, {"WAITING_AZIMUTH", 10}, {"INITIALIZING_BIASES", 11},
    {"MOTION_DETECT", 12}, {"WAITING_ALIGNMENTORIENTATION", 14}};
constexpr EnumName kClockStatus[] = {{"VALID", 0}, {"CONVERGING", 1}, {"ITERATING", 2}, {"INVALID", 3}};
constexpr EnumName kUtcStatus[] = {{"INVALID", 0}, {"VALID", 1}, {"WARNING", 2}};
constexpr EnumName kDatum[] = {{"WGS84", 61}, {"USER", 63}};
constexpr EnumName kTimeStatus[] = {
    {"UNKNOWN", 20},  {"APPROXIMATE", 60}, {"COARSEADJUSTING", 80}, {"COARSE", 100},
    {"COARSESTEERING", 120}, {"FREEWHEELING", 130}, {"FINEADJUSTING", 140}, {"FINE", 160},
    {"FINEBACKUPSTEERING", 170}, {"FINESTEERING", 180}, {"SATTIME", 200}};

template <std::size_t N>
std::optional<int> lookup(const EnumName (&table)[N], std::string_view name) noexcept {
  for (const auto& e : table) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

bool ins_usable(int ins_status) noexcept {
  return ins_status == 2 || ins_status == 3 || ins_status == 6 || ins_status == 7;
}

// --------------------------------------------------------------- layouts ---
// One char per field, in log order (identical in ASCII and binary):
//  S solution status, P position/velocity type, N INS status, C clock status,
//  U UTC status, D datum (u32 enums); I u32, H u16, B u8, x u8 hex, X u32 hex,
//  d f64, f f32, s char[4] string.
struct Layout {
  std::uint16_t id;
  std::string_view name;
  std::string_view fields;
};

constexpr Layout kLayouts[] = {
    {42, "BESTPOS", "SPdddfDfffsffBBBBBxxx"},
    {99, "BESTVEL", "SPffdddf"},
    {507, "INSPVA", "IddddddddddN"},
    {508, "INSPVAS", "IddddddddddN"},
    {1465, "INSPVAX", "NPdddfddddddfffffffffXH"},
    {812, "CORRIMUDATA", "Iddddddd"},
    {813, "CORRIMUDATAS", "Iddddddd"},
    {264, "INSCOV", "Idddddddddddddddddddddddddddd"},
    {320, "INSCOVS", "Idddddddddddddddddddddddddddd"},
    {101, "TIME", "CdddIBBBBIU"},
};

// Known ids of logs we do not decode, so unsupported logs are counted by name.
constexpr std::pair<std::uint16_t, std::string_view> kOtherNames[] = {
    {8, "IONUTC"},    {37, "VERSION"},  {43, "RANGE"},    {47, "PSRPOS"},     {93, "RXSTATUS"},
    {140, "RANGECMP"}, {241, "BESTXYZ"}, {263, "INSATT"}, {265, "INSPOS"},   {266, "INSSPD"},
    {267, "INSVEL"},  {268, "RAWIMU"},  {325, "RAWIMUS"}, {726, "BESTUTM"},  {971, "HEADING"},
    {1163, "PSRDOP2"}, {1335, "HEADING2"}, {1462, "RAWIMUSX"}};

constexpr std::size_t layout_size(std::string_view fields) {
  std::size_t n = 0;
  for (const char c : fields) n += c == 'd' ? 8 : c == 'H' ? 2 : (c == 'B' || c == 'x') ? 1 : 4;
  return n;
}
// Body sizes from the OEM7 reference.
static_assert(layout_size(kLayouts[0].fields) == 72);   // BESTPOS
static_assert(layout_size(kLayouts[1].fields) == 44);   // BESTVEL
static_assert(layout_size(kLayouts[2].fields) == 88);   // INSPVA
static_assert(layout_size(kLayouts[4].fields) == 126);  // INSPVAX
static_assert(layout_size(kLayouts[5].fields) == 60);   // CORRIMUDATA
static_assert(layout_size(kLayouts[7].fields) == 228);  // INSCOV
static_assert(layout_size(kLayouts[9].fields) == 44);   // TIME

const Layout* layout_by_id(std::uint16_t id) noexcept {
  for (const auto& l : kLayouts) {
    if (l.id == id) return &l;
  }
  return nullptr;
}
const Layout* layout_by_name(std::string_view name) noexcept {
  for (const auto& l : kLayouts) {
    if (l.name == name) return &l;
  }
  return nullptr;
}

std::size_t field_size(char c) noexcept {
  switch (c) {
    case 'd': return 8;
    case 'H': return 2;
    case 'B':
    case 'x': return 1;
    default: return 4;  // S P N C U D I X f s
  }
}

std::size_t layout_bytes(const Layout& l) noexcept {
  std::size_t n = 0;
  for (const char c : l.fields) n += field_size(c);
  return n;
}

template <typename T>
T read_le(const std::uint8_t* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof(T));  // x86-64 and aarch64 hosts are little-endian like the wire
  return v;
}

// Binary body -> one double per field (strings -> NaN).
std::vector<double> values_from_binary(const Layout& layout, const std::uint8_t* body) {
  std::vector<double> v;
  v.reserve(layout.fields.size());
  std::size_t off = 0;
  for (const char c : layout.fields) {
    switch (c) {
      case 'd': v.push_back(read_le<double>(body + off)); break;
      case 'f': v.push_back(static_cast<double>(read_le<float>(body + off))); break;
      case 'H': v.push_back(read_le<std::uint16_t>(body + off)); break;
      case 'B':
      case 'x': v.push_back(body[off]); break;
      case 's': v.push_back(kNaN); break;
      default: v.push_back(static_cast<double>(read_le<std::uint32_t>(body + off))); break;
    }
    off += field_size(c);
  }
  return v;
}

bool parse_double(std::string_view s, double& out) noexcept {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_uint(std::string_view s, int base, std::uint64_t& out) noexcept {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Splits at ',' outside double quotes.
std::vector<std::string_view> split_fields(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t begin = 0;
  bool quoted = false;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || (s[i] == ',' && !quoted)) {
      out.push_back(s.substr(begin, i - begin));
      begin = i + 1;
    } else if (s[i] == '"') {
      quoted = !quoted;
    }
  }
  return out;
}

Status malformed(std::string_view log, std::size_t index, std::string_view text) {
  return {StatusCode::kInvalidArgument,
          std::string(log) + " field " + std::to_string(index) + " malformed: '" + std::string(text.substr(0, 32)) + "'"};
}

Result<std::vector<double>> values_from_ascii(const Layout& layout, const std::vector<std::string_view>& fields) {
  if (fields.size() < layout.fields.size()) {
    return Status(StatusCode::kTruncated, std::string(layout.name) + " has " + std::to_string(fields.size()) +
                                              " fields, needs " + std::to_string(layout.fields.size()));
  }
  std::vector<double> v;
  v.reserve(layout.fields.size());
  for (std::size_t i = 0; i < layout.fields.size(); ++i) {
    const std::string_view f = fields[i];
    const char c = layout.fields[i];
    double d = 0;
    std::uint64_t u = 0;
    std::optional<int> e;
    switch (c) {
      case 'd':
      case 'f':
        if (!parse_double(f, d)) return malformed(layout.name, i, f);
        v.push_back(d);
        break;
      case 'x':
      case 'X':
        if (!parse_uint(f, 16, u)) return malformed(layout.name, i, f);
        v.push_back(static_cast<double>(u));
        break;
      case 'I':
      case 'H':
      case 'B':
        if (!parse_uint(f, 10, u)) return malformed(layout.name, i, f);
        v.push_back(static_cast<double>(u));
        break;
      case 's': v.push_back(kNaN); break;
      default: {
        switch (c) {
          case 'S': e = lookup(kSolutionStatus, f); break;
          case 'P': e = lookup(kPositionType, f); break;
          case 'N': e = lookup(kInsStatus, f); break;
          case 'C': e = lookup(kClockStatus, f); break;
          case 'U': e = lookup(kUtcStatus, f); break;
          case 'D': e = lookup(kDatum, f); break;
          default: break;
        }
        if (!e && parse_uint(f, 10, u) && u < 1000) e = static_cast<int>(u);
        if (!e) return malformed(layout.name, i, f);
        v.push_back(*e);
        break;
      }
    }
  }
  return v;
}

// ------------------------------------------------------------ builders -----
void set_diag(Covariance3& c, double a, double b, double d) {
  c = {a, 0, 0, 0, b, 0, 0, 0, d};
}

struct Context {
  const NovatelHeader& header;
  const NovatelConfig& config;
};

// Header time as sensor time, when the time status allows it.
void set_header_time(GnssSample& s, const Context& ctx, double offset_s = 0.0) {
  if (ctx.header.time_status >= ctx.config.min_time_status && valid_gps_week_seconds(ctx.header.week, ctx.header.seconds)) {
    s.has_sensor_time = true;
    s.sensor_stamp_ns = unix_ns_from_gps(ctx.header.week, ctx.header.seconds, ctx.config.gps_minus_utc_s) -
                        from_seconds(offset_s);
  }
}

void set_body_time(GnssSample& s, const Context& ctx, double week, double seconds) {
  if (week >= 0 && week < 10000 && valid_gps_week_seconds(static_cast<int>(week), seconds)) {
    s.has_sensor_time = true;
    s.sensor_stamp_ns = unix_ns_from_gps(static_cast<int>(week), seconds, ctx.config.gps_minus_utc_s);
  }
}

/// An enum or count field as int; -1 (no known value) when it is not a small non-negative
/// number (a binary log's uint32 can hold anything, beyond int's range included).
int small_int(double d) { return d >= 0 && d < 1e6 ? static_cast<int>(d) : -1; }

bool finite_all(const std::vector<double>& v, std::initializer_list<std::size_t> idx) {
  for (const std::size_t i : idx) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

Status non_finite(std::string_view log) {
  return {StatusCode::kInvalidArgument, std::string(log) + " has a non-finite value"};
}

bool plausible_position(double lat, double lon) { return std::abs(lat) <= 90.0 && std::abs(lon) <= 360.0; }

void set_attitude(GnssSample& s, double roll_deg, double pitch_deg, double azimuth_deg) {
  s.roll_rad = deg_to_rad(roll_deg);
  s.pitch_rad = -deg_to_rad(pitch_deg);  // NovAtel pitch: nose up > 0, about the right axis
  s.yaw_rad = enu_yaw_from_azimuth_deg(azimuth_deg);
  s.content |= content::kAttitude;
}

Result<GnssSample> build(const Layout& layout, const std::vector<double>& v, const Context& ctx) {
  GnssSample s;
  const std::string_view name = layout.name;
  s.message = std::string(name);
  if (name == "BESTPOS") {
    if (!finite_all(v, {2, 3, 4, 5, 7, 8, 9})) return non_finite(name);
    if (!plausible_position(v[2], v[3])) return Status(StatusCode::kOutOfRange, "BESTPOS latitude/longitude out of range");
    s.latitude_deg = v[2];
    s.longitude_deg = v[3];
    s.altitude_msl_m = v[4];
    s.geoid_separation_m = v[5];
    s.height_m = v[4] + v[5];
    set_diag(s.position_covariance_enu_m2, v[8] * v[8], v[7] * v[7], v[9] * v[9]);
    s.fix_quality = v[0] == 0 ? novatel_fix_quality(small_int(v[1])) : FixQuality::kNone;
    s.satellites_used = small_int(v[14]);
    s.content = content::kPosition | content::kPositionCovariance;
    set_header_time(s, ctx);
  } else if (name == "BESTVEL") {
    if (!finite_all(v, {2, 4, 5, 6})) return non_finite(name);
    const double track = deg_to_rad(v[5]);
    s.velocity_east_mps = v[4] * std::sin(track);
    s.velocity_north_mps = v[4] * std::cos(track);
    s.velocity_up_mps = v[6];
    // DOPPLER_VELOCITY (8) is the usual velocity type: the velocity is valid although no position type says so.
    const int vel_type = small_int(v[1]);
    s.fix_quality = v[0] != 0 ? FixQuality::kNone : vel_type == 8 ? FixQuality::kSingle : novatel_fix_quality(vel_type);
    s.content = content::kVelocity;
    // The velocity is valid `latency` seconds before the log time (OEM7 BESTVEL).
    set_header_time(s, ctx, v[2]);
  } else if (name == "INSPVA" || name == "INSPVAS") {
    if (!finite_all(v, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10})) return non_finite(name);
    if (!plausible_position(v[2], v[3])) return Status(StatusCode::kOutOfRange, "INSPVA latitude/longitude out of range");
    s.message = "INSPVA";
    s.latitude_deg = v[2];
    s.longitude_deg = v[3];
    s.height_m = v[4];
    s.velocity_north_mps = v[5];
    s.velocity_east_mps = v[6];
    s.velocity_up_mps = v[7];
    set_attitude(s, v[8], v[9], v[10]);
    s.content |= content::kPosition | content::kVelocity;
    s.fix_quality = ins_usable(small_int(v[11])) ? FixQuality::kDeadReckoning : FixQuality::kNone;
    set_body_time(s, ctx, v[0], v[1]);
  } else if (name == "INSPVAX") {
    if (!finite_all(v, {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20})) return non_finite(name);
    if (!plausible_position(v[2], v[3])) return Status(StatusCode::kOutOfRange, "INSPVAX latitude/longitude out of range");
    s.latitude_deg = v[2];
    s.longitude_deg = v[3];
    s.altitude_msl_m = v[4];
    s.geoid_separation_m = v[5];
    s.height_m = v[4] + v[5];
    s.velocity_north_mps = v[6];
    s.velocity_east_mps = v[7];
    s.velocity_up_mps = v[8];
    set_attitude(s, v[9], v[10], v[11]);
    set_diag(s.position_covariance_enu_m2, v[13] * v[13], v[12] * v[12], v[14] * v[14]);
    set_diag(s.velocity_covariance_enu, v[16] * v[16], v[15] * v[15], v[17] * v[17]);
    const double r = deg_to_rad(v[18]), p = deg_to_rad(v[19]), y = deg_to_rad(v[20]);
    set_diag(s.attitude_covariance_rad2, r * r, p * p, y * y);
    s.content |= content::kPosition | content::kVelocity | content::kPositionCovariance |
                 content::kVelocityCovariance | content::kAttitudeCovariance;
    s.fix_quality = ins_usable(small_int(v[0])) ? novatel_fix_quality(small_int(v[1])) : FixQuality::kNone;
    set_header_time(s, ctx);
  } else if (name == "CORRIMUDATA" || name == "CORRIMUDATAS") {
    if (!finite_all(v, {1, 2, 3, 4, 5, 6, 7})) return non_finite(name);
    s.message = "CORRIMUDATA";
    const double hz = ctx.config.imu_rate_hz;
    // IMU frame x right, y forward, z up -> body x forward, y left, z up.
    s.angular_rate_rps[0] = v[3] * hz;   // roll rate, about forward
    s.angular_rate_rps[1] = -v[2] * hz;  // pitch rate about right -> about left
    s.angular_rate_rps[2] = v[4] * hz;   // yaw rate about up
    s.acceleration_mps2[0] = v[6] * hz;  // longitudinal
    s.acceleration_mps2[1] = -v[5] * hz; // lateral (right) -> left
    s.acceleration_mps2[2] = v[7] * hz;
    s.content = content::kAngularRate | content::kAcceleration;
    set_body_time(s, ctx, v[0], v[1]);
  } else if (name == "INSCOV" || name == "INSCOVS") {
    for (std::size_t i = 1; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) return non_finite(name);
    }
    s.message = "INSCOV";
    for (std::size_t i = 0; i < 9; ++i) {
      s.position_covariance_enu_m2[i] = v[2 + i];
      s.velocity_covariance_enu[i] = v[20 + i];
    }
    // Attitude covariance about (x right, y forward, z up) [deg^2] -> (roll=y fwd,
    // pitch=-x, yaw=z) [rad^2]: C' = M C M^T with M rows (y, -x, z).
    const double k = deg_to_rad(1.0) * deg_to_rad(1.0);
    const int src[3] = {1, 0, 2};
    const double sign[3] = {1.0, -1.0, 1.0};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        s.attitude_covariance_rad2[static_cast<std::size_t>(r * 3 + c)] =
            sign[r] * sign[c] * v[static_cast<std::size_t>(11 + src[r] * 3 + src[c])] * k;
      }
    }
    s.content = content::kPositionCovariance | content::kVelocityCovariance | content::kAttitudeCovariance;
    set_body_time(s, ctx, v[0], v[1]);
  } else if (name == "TIME") {
    if (!finite_all(v, {1, 3})) return non_finite(name);
    if (v[10] == 1 && std::abs(v[3]) < 100) {  // UTC status VALID
      s.gps_minus_utc_s = -std::round(v[3]);
      s.content = content::kUtcOffset;
    }
    set_header_time(s, ctx);
  }
  s.fix_quality = (s.content & content::kPosition) || (s.content & content::kVelocity) ? s.fix_quality : FixQuality::kNone;
  return s;
}

std::string_view strip_log_suffix(std::string_view name, bool short_form) {
  // "BESTPOSA" -> "BESTPOS", "INSPVASA" -> "INSPVAS" (short logs keep their S), "BESTPOSA_1" -> "BESTPOS".
  if (const auto u = name.find('_'); u != std::string_view::npos) name = name.substr(0, u);
  (void)short_form;
  if (!name.empty() && (name.back() == 'A' || name.back() == 'B')) name.remove_suffix(1);
  return name;
}

}  // namespace

std::string_view novatel_message_name(std::uint16_t message_id) noexcept {
  if (const Layout* l = layout_by_id(message_id)) return l->name;
  for (const auto& [id, name] : kOtherNames) {
    if (id == message_id) return name;
  }
  return {};
}

std::optional<int> novatel_time_status_value(std::string_view name) noexcept { return lookup(kTimeStatus, name); }

FixQuality novatel_fix_quality(int t) noexcept {
  switch (t) {
    case 1: case 2: case 16: case 53: case 70: case 71: case 72:
      return FixQuality::kSingle;
    case 17: case 18: case 52: case 54: case 68: case 73: case 77: case 79:
      return FixQuality::kDgps;
    case 19:
      return FixQuality::kDeadReckoning;
    case 32: case 33: case 34: case 55: case 69: case 74: case 78: case 80:
      return FixQuality::kRtkFloat;
    case 48: case 49: case 50: case 51: case 56:
      return FixQuality::kRtkFixed;
    default:
      return FixQuality::kNone;  // NONE, DOPPLER_VELOCITY, unknown
  }
}

Result<NovatelHeader> parse_novatel_binary_header(std::span<const std::uint8_t> f) {
  if (f.size() < 3 || f[0] != 0xAA || f[1] != 0x44 || (f[2] != 0x12 && f[2] != 0x13)) {
    return Status(StatusCode::kInvalidArgument, "not a NovAtel binary message (sync)");
  }
  NovatelHeader h;
  std::size_t total = 0;
  if (f[2] == 0x12) {
    if (f.size() < 28) return Status(StatusCode::kTruncated, "NovAtel binary header cut off");
    const std::size_t header_len = f[3];
    if (header_len < 28) return Status(StatusCode::kInvalidArgument, "NovAtel header length < 28");
    h.message_id = read_le<std::uint16_t>(f.data() + 4);
    h.is_response = (f[6] & 0x80U) != 0;
    const std::size_t body_len = read_le<std::uint16_t>(f.data() + 8);
    h.time_status = f[13];
    h.week = read_le<std::uint16_t>(f.data() + 14);
    h.seconds = read_le<std::uint32_t>(f.data() + 16) * 1e-3;
    total = header_len + body_len + 4;
  } else {
    if (f.size() < 12) return Status(StatusCode::kTruncated, "NovAtel short binary header cut off");
    h.message_id = read_le<std::uint16_t>(f.data() + 4);
    h.time_status = novatel_time_status::kFineSteering;  // short headers carry no status
    h.week = read_le<std::uint16_t>(f.data() + 6);
    h.seconds = read_le<std::uint32_t>(f.data() + 8) * 1e-3;
    total = 12 + static_cast<std::size_t>(f[3]) + 4;
  }
  if (f.size() < total) {
    return Status(StatusCode::kTruncated, "NovAtel binary message has " + std::to_string(f.size()) + " of " +
                                              std::to_string(total) + " bytes");
  }
  if (read_le<std::uint32_t>(f.data() + total - 4) != novatel_crc32(f.data(), total - 4)) {
    return Status(StatusCode::kInvalidArgument, "NovAtel binary CRC mismatch");
  }
  h.name = std::string(novatel_message_name(h.message_id));
  if (h.name.empty()) h.name = "id" + std::to_string(h.message_id);
  return h;
}

Result<GnssSample> parse_novatel_binary(std::span<const std::uint8_t> f, const NovatelConfig& config) {
  auto header = parse_novatel_binary_header(f);
  if (!header) return header.status();
  const NovatelHeader& h = *header;
  if (h.is_response) return Status(StatusCode::kNotFound, "NovAtel command response " + h.name);
  const Layout* layout = layout_by_id(h.message_id);
  if (!layout) return Status(StatusCode::kNotFound, "unsupported NovAtel log " + h.name);
  const std::size_t header_len = f[2] == 0x12 ? f[3] : 12;
  const std::size_t body_len = f[2] == 0x12 ? read_le<std::uint16_t>(f.data() + 8) : f[3];
  if (body_len < layout_bytes(*layout)) {
    return Status(StatusCode::kTruncated, h.name + " body has " + std::to_string(body_len) + " of " +
                                              std::to_string(layout_bytes(*layout)) + " bytes");
  }
  const std::vector<double> values = values_from_binary(*layout, f.data() + header_len);
  auto sample = build(*layout, values, Context{h, config});
  if (sample) sample->protocol = Protocol::kNovatelBinary;
  return sample;
}

Result<GnssSample> parse_novatel_ascii(std::string_view line, const NovatelConfig& config) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  if (line.empty() || (line.front() != '#' && line.front() != '%')) {
    return Status(StatusCode::kInvalidArgument, "not a NovAtel ASCII log");
  }
  const bool short_form = line.front() == '%';
  const auto star = line.rfind('*');
  if (star == std::string_view::npos || line.size() != star + 9) {
    return Status(StatusCode::kInvalidArgument, "NovAtel ASCII log without an 8-digit CRC");
  }
  std::uint64_t crc = 0;
  if (!parse_uint(line.substr(star + 1), 16, crc)) return Status(StatusCode::kInvalidArgument, "malformed NovAtel CRC");
  const std::string_view content_text = line.substr(1, star - 1);
  if (novatel_crc32(content_text) != crc) return Status(StatusCode::kInvalidArgument, "NovAtel ASCII CRC mismatch");
  const auto semi = content_text.find(';');
  if (semi == std::string_view::npos) return Status(StatusCode::kTruncated, "NovAtel ASCII log without ';'");
  const auto head = split_fields(content_text.substr(0, semi));
  const auto body = split_fields(content_text.substr(semi + 1));

  NovatelHeader h;
  h.name = std::string(strip_log_suffix(head[0], short_form));
  if (short_form) {
    // %NAMESA,week,seconds;
    if (head.size() < 3) return Status(StatusCode::kTruncated, "NovAtel short ASCII header has too few fields");
    std::uint64_t week = 0;
    if (!parse_uint(head[1], 10, week) || !parse_double(head[2], h.seconds)) {
      return Status(StatusCode::kInvalidArgument, "NovAtel short ASCII header malformed");
    }
    h.week = static_cast<int>(std::min<std::uint64_t>(week, 100000));
    h.time_status = novatel_time_status::kFineSteering;
  } else {
    // #NAMEA,port,sequence,idle,time_status,week,seconds,receiver_status,reserved,version;
    if (head.size() < 7) return Status(StatusCode::kTruncated, "NovAtel ASCII header has too few fields");
    const auto ts = novatel_time_status_value(head[4]);
    std::uint64_t week = 0;
    if (!ts || !parse_uint(head[5], 10, week) || !parse_double(head[6], h.seconds)) {
      return Status(StatusCode::kInvalidArgument, "NovAtel ASCII header malformed");
    }
    h.time_status = *ts;
    h.week = static_cast<int>(std::min<std::uint64_t>(week, 100000));
  }
  const Layout* layout = layout_by_name(h.name);
  if (!layout) return Status(StatusCode::kNotFound, "unsupported NovAtel log " + h.name);
  h.message_id = layout->id;
  auto values = values_from_ascii(*layout, body);
  if (!values) return values.status();
  auto sample = build(*layout, *values, Context{h, config});
  if (sample) sample->protocol = Protocol::kNovatelAscii;
  return sample;
}

}  // namespace cooptraj::gnss
