// PCD v0.7 codec (ascii, binary, binary_compressed read).

#include "cooptraj/lidar/pcd.hpp"
#include "cooptraj/common/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace cooptraj::lidar {
namespace {

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  // within a binary record
};

std::vector<std::string> split(const std::string& line) {
  std::istringstream ss(line);
  std::vector<std::string> out;
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

bool to_size(const std::string& s, std::size_t& v) {
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  return ec == std::errc() && p == end;
}

double read_binary_value(const std::uint8_t* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      if (f.size == 8) { double v; std::memcpy(&v, p, 8); return v; }
      break;
    case 'U':
      if (f.size == 1) return p[0];
      if (f.size == 2) { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
      if (f.size == 8) { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      break;
    case 'I':
      if (f.size == 1) return static_cast<std::int8_t>(p[0]);
      if (f.size == 2) { std::int16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { std::int32_t v; std::memcpy(&v, p, 4); return v; }
      if (f.size == 8) { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      break;
    default: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// LZF decompression (liblzf format, as PCL's binary_compressed uses).
bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size) {
  std::size_t ip = 0;
  std::size_t op = 0;
  while (ip < in_size) {
    std::size_t ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) return false;
        len += in[ip++];
      }
      if (ip >= in_size) return false;
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op || op + len > out_size) return false;
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == out_size;
}

/// LZF's longest back reference: 3 bytes give 264 (so a block of data never
/// decompresses to more than this many times its size).
constexpr std::size_t kLzfMaxRatio = 88;

/// Reads up to `n` bytes into `out` in bounded steps, so that a header
/// promising more data than the file has never allocates the promise.
/// False when the stream ends first (`out` holds what was there).
bool read_bytes(std::istream& in, std::size_t n, std::vector<std::uint8_t>& out) {
  constexpr std::size_t kStep = std::size_t{1} << 20;
  out.clear();
  while (out.size() < n) {
    const std::size_t have = out.size();
    const std::size_t want = std::min(kStep, n - have);
    out.resize(have + want);
    in.read(reinterpret_cast<char*>(out.data() + have), static_cast<std::streamsize>(want));
    out.resize(have + static_cast<std::size_t>(in.gcount()));
    if (static_cast<std::size_t>(in.gcount()) != want) return false;
  }
  return true;
}

struct Mapping {
  int x = -1, y = -1, z = -1, intensity = -1, ring = -1, time = -1;
};

void assign(LidarPoint& p, const Mapping& m, int index, double v, TimestampNs stamp_ns) {
  if (index == m.x) p.x_m = static_cast<float>(v);
  else if (index == m.y) p.y_m = static_cast<float>(v);
  else if (index == m.z) p.z_m = static_cast<float>(v);
  else if (index == m.intensity) p.intensity = static_cast<float>(v);
  else if (index == m.ring) p.ring = std::isfinite(v) && v >= 0 && v < 65536 ? static_cast<std::uint16_t>(v) : 0;
  else if (index == m.time) p.stamp_ns = stamp_ns + (std::isfinite(v) ? static_cast<TimestampNs>(std::llround(v * 1e9)) : 0);
}

void finish_point(LidarPoint& p) {
  p.distance_m = std::sqrt(p.x_m * p.x_m + p.y_m * p.y_m + p.z_m * p.z_m);
  if (std::isfinite(p.x_m) && std::isfinite(p.y_m)) {
    float az = std::atan2(-p.y_m, p.x_m) * 180.0F / 3.14159265358979F;
    if (az < 0.0F) az += 360.0F;
    p.azimuth_deg = az;
  }
}

}  // namespace

Status write_pcd(std::ostream& out, const PointCloud& cloud, PcdEncoding encoding) {
  const std::size_t n = cloud.points.size();
  out << "# .PCD v0.7 - Point Cloud Data file format\n"
      << "# stamp_ns " << cloud.stamp_ns << "\n"
      << "VERSION 0.7\nFIELDS x y z intensity ring time\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\n"
      << "COUNT 1 1 1 1 1 1\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA "
      << (encoding == PcdEncoding::kAscii ? "ascii" : "binary") << "\n";
  if (encoding == PcdEncoding::kAscii) {
    out << std::setprecision(9);
    for (const LidarPoint& p : cloud.points) {
      const float t = static_cast<float>(static_cast<double>(p.stamp_ns - cloud.stamp_ns) * 1e-9);
      out << p.x_m << ' ' << p.y_m << ' ' << p.z_m << ' ' << p.intensity << ' ' << p.ring << ' ' << t << '\n';
    }
  } else {
    std::vector<char> buffer(n * 22);
    char* w = buffer.data();
    for (const LidarPoint& p : cloud.points) {
      const float t = static_cast<float>(static_cast<double>(p.stamp_ns - cloud.stamp_ns) * 1e-9);
      std::memcpy(w, &p.x_m, 4);
      std::memcpy(w + 4, &p.y_m, 4);
      std::memcpy(w + 8, &p.z_m, 4);
      std::memcpy(w + 12, &p.intensity, 4);
      std::memcpy(w + 16, &p.ring, 2);
      std::memcpy(w + 18, &t, 4);
      w += 22;
    }
    out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  }
  if (!out) return {StatusCode::kIoError, "writing the PCD failed"};
  return Status::ok();
}

Result<PointCloud> read_pcd(std::istream& in, PcdReadStats* stats) {
  PcdReadStats local_stats;
  PcdReadStats& st = stats != nullptr ? *stats : local_stats;
  st = {};
  std::size_t line_number = 0;
  std::vector<Field> fields;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  std::size_t width = 0, height = 1, points = 0;
  bool have_points = false;
  std::string data;
  PointCloud cloud;
  std::string line;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) erase_utf8_bom(line);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto w = split(line);
      if (w.size() == 3 && w[1] == "stamp_ns") {
        try {
          cloud.stamp_ns = std::stoll(w[2]);
        } catch (const std::exception&) {
          return Status(StatusCode::kInvalidArgument, "PCD: bad stamp_ns comment");
        }
      }
      continue;
    }
    const auto w = split(line);
    if (w.empty()) continue;  // blanks only: an empty line
    const std::string& key = w[0];
    auto sizes_of = [&](std::vector<std::size_t>& v) {
      v.clear();
      for (std::size_t i = 1; i < w.size(); ++i) {
        std::size_t x = 0;
        if (!to_size(w[i], x)) return false;
        v.push_back(x);
      }
      return true;
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      fields.clear();
      for (std::size_t i = 1; i < w.size(); ++i) fields.push_back(Field{w[i]});
    } else if (key == "SIZE") {
      if (!sizes_of(sizes)) return Status(StatusCode::kInvalidArgument, "PCD: bad SIZE line");
    } else if (key == "COUNT") {
      if (!sizes_of(counts)) return Status(StatusCode::kInvalidArgument, "PCD: bad COUNT line");
    } else if (key == "TYPE") {
      types.clear();
      for (std::size_t i = 1; i < w.size(); ++i) types.push_back(w[i].size() == 1 ? w[i][0] : '?');
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v = 0;
      if (w.size() != 2 || !to_size(w[1], v)) return Status(StatusCode::kInvalidArgument, "PCD: bad " + key + " line");
      if (key == "WIDTH") width = v;
      else if (key == "HEIGHT") height = v;
      else {
        points = v;
        have_points = true;
      }
    } else if (key == "DATA") {
      if (w.size() != 2) return Status(StatusCode::kInvalidArgument, "PCD: bad DATA line");
      data = w[1];
      break;
    } else {
      return Status(StatusCode::kInvalidArgument, "PCD: unknown header line '" + key + "'");
    }
  }
  if (data.empty()) return Status(StatusCode::kInvalidArgument, "PCD: no DATA line");
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size()) {
    return Status(StatusCode::kInvalidArgument, "PCD: FIELDS, SIZE and TYPE disagree");
  }
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size()) return Status(StatusCode::kInvalidArgument, "PCD: COUNT disagrees with FIELDS");
  if (!have_points) points = width * height;
  if (points > (std::size_t{1} << 28)) return Status(StatusCode::kOutOfRange, "PCD: too many points");
  Mapping m;
  std::size_t record = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Field& f = fields[i];
    f.size = sizes[i];
    f.type = types[i];
    f.count = counts[i];
    f.offset = record;
    if (f.count == 0 || f.count > 4096 || !(f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8) ||
        !(f.type == 'F' || f.type == 'U' || f.type == 'I')) {
      return Status(StatusCode::kInvalidArgument, "PCD: unsupported field '" + f.name + "'");
    }
    record += f.size * f.count;
    const int idx = f.count == 1 ? static_cast<int>(i) : -1;
    if (f.name == "x") m.x = idx;
    else if (f.name == "y") m.y = idx;
    else if (f.name == "z") m.z = idx;
    else if (f.name == "intensity" || f.name == "i") m.intensity = idx;
    else if (f.name == "ring" || f.name == "channel") m.ring = idx;
    else if (f.name == "time" || f.name == "t") m.time = idx;
  }
  if (m.x < 0 || m.y < 0 || m.z < 0) return Status(StatusCode::kInvalidArgument, "PCD: no x y z fields");
  // Points are allocated as their data is read (a header's POINTS is a claim, not a size).
  LidarPoint blank;
  blank.stamp_ns = cloud.stamp_ns;
  if (data == "ascii") {
    cloud.points.reserve(std::min(points, std::size_t{1} << 16));
    // One point per line: a line with the wrong number of values or a value that is no number is
    // skipped and counted (a token reader would shift every later point by the missing values).
    std::size_t values = 0;
    for (const Field& f : fields) values += f.count;
    const auto skip = [&](std::string why) {
      ++st.skipped_lines;
      if (st.problems.size() < PcdReadStats::kMaxProblems) st.problems.push_back({line_number, std::move(why)});
    };
    std::size_t kept = 0, lines = 0;
    std::vector<std::string_view> tokens;
    // Until POINTS good points: a skipped line may have been an extra one, so read on past it.
    while (kept < points && std::getline(in, line)) {
      ++line_number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      for (const char ch : line) {
        const auto u = static_cast<unsigned char>(ch);
        if ((u < 0x20 && u != '\t') || u >= 0x7F) {
          return Status(StatusCode::kInvalidArgument, "PCD: DATA ascii, but line " + std::to_string(line_number) +
                                                           " holds binary bytes (binary data under an ascii header?)");
        }
      }
      if (line.empty()) continue;
      ++lines;
      tokens.clear();
      for (std::size_t at = 0; at < line.size();) {
        at = line.find_first_not_of(" \t", at);
        if (at == std::string::npos) break;
        const std::size_t end = std::min(line.find_first_of(" \t", at), line.size());
        tokens.emplace_back(line.data() + at, end - at);
        at = end;
      }
      if (tokens.size() != values) {
        skip(std::to_string(tokens.size()) + " values, the header says " + std::to_string(values));
        continue;
      }
      LidarPoint p;
      p.stamp_ns = cloud.stamp_ns;
      bool good = true;
      std::size_t t = 0;
      for (std::size_t i = 0; i < fields.size() && good; ++i) {
        for (std::size_t c = 0; c < fields[i].count; ++c, ++t) {
          const std::string_view token = tokens[t];
          double v = std::numeric_limits<double>::quiet_NaN();
          if (token != "nan" && token != "NaN") {
            auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
            if (ec != std::errc() || ptr != token.data() + token.size()) {
              skip("'" + std::string(token) + "' is not a number");
              good = false;
              break;
            }
          }
          if (c == 0) assign(p, m, static_cast<int>(i), v, cloud.stamp_ns);
        }
      }
      if (!good) continue;
      finish_point(p);
      cloud.points.push_back(p);
      ++kept;
    }
    if (kept < points && st.skipped_lines == 0) {
      return Status(StatusCode::kTruncated, "PCD: ascii data ends at point " + std::to_string(lines) + " of " +
                                                std::to_string(points));
    }
    return cloud;
  }
  if (record > (std::size_t{1} << 40) / std::max(points, std::size_t{1})) {
    return Status(StatusCode::kOutOfRange, "PCD: too much data (points x record size)");
  }
  const std::size_t data_size = points * record;
  std::vector<std::uint8_t> bytes;
  if (data == "binary") {
    read_bytes(in, data_size, bytes);
    const std::size_t got = bytes.size();
    // Text under a binary header: digits, signs, points, blanks and line ends only.
    const std::size_t probe = std::min<std::size_t>(got, 4096);
    const bool text = probe > 0 && std::all_of(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(probe),
                                               [](std::uint8_t b) {
                                                 return (b >= '0' && b <= '9') || b == ' ' || b == '\t' || b == '\n' ||
                                                        b == '\r' || b == '.' || b == '-' || b == '+' || b == 'e' ||
                                                        b == 'E' || b == 'n' || b == 'a' || b == 'N';
                                               }) &&
                      std::find(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(probe), '\n') !=
                          bytes.begin() + static_cast<std::ptrdiff_t>(probe);
    if (text) {
      return Status(StatusCode::kInvalidArgument,
                    "PCD: DATA binary, but the data is text (ascii data under a binary header?)");
    }
    if (got != data_size) {
      return Status(StatusCode::kTruncated, "PCD: binary data has " + std::to_string(got) + " of " +
                                                std::to_string(data_size) + " bytes (POINTS x record size)");
    }
    if (in.peek() != std::char_traits<char>::eof()) {
      std::size_t extra = 0;
      while (in.get() != std::char_traits<char>::eof()) ++extra;
      if (extra > 1) {  // a trailing line end is harmless
        return Status(StatusCode::kInvalidArgument, "PCD: binary data has " + std::to_string(extra) +
                                                        " bytes more than POINTS x record size (" +
                                                        std::to_string(bytes.size()) + ")");
      }
    }
  } else if (data == "binary_compressed") {
    std::uint32_t sizes_header[2];
    in.read(reinterpret_cast<char*>(sizes_header), 8);
    if (in.gcount() != 8) return Status(StatusCode::kTruncated, "PCD: compressed header missing");
    if (sizes_header[1] != data_size) return Status(StatusCode::kInvalidArgument, "PCD: compressed size mismatch");
    if (sizes_header[0] > (1U << 30)) return Status(StatusCode::kInvalidArgument, "PCD: compressed size too large");
    std::vector<std::uint8_t> packed;
    if (!read_bytes(in, sizes_header[0], packed)) return Status(StatusCode::kTruncated, "PCD: compressed data truncated");
    if (data_size / kLzfMaxRatio > packed.size()) {
      return Status(StatusCode::kInvalidArgument, "PCD: LZF data is corrupt (too short for its size)");
    }
    bytes.resize(data_size);
    std::vector<std::uint8_t> soa(data_size);
    if (!lzf_decompress(packed.data(), packed.size(), soa.data(), soa.size())) {
      return Status(StatusCode::kInvalidArgument, "PCD: LZF data is corrupt");
    }
    // Column-major (one field after the other) to records.
    std::size_t column = 0;
    for (const Field& f : fields) {
      const std::size_t width_bytes = f.size * f.count;
      for (std::size_t k = 0; k < points; ++k) {
        std::memcpy(bytes.data() + k * record + f.offset, soa.data() + column + k * width_bytes, width_bytes);
      }
      column += width_bytes * points;
    }
  } else {
    return Status(StatusCode::kInvalidArgument, "PCD: unknown DATA '" + data + "'");
  }
  cloud.points.assign(points, blank);
  for (std::size_t k = 0; k < points; ++k) {
    LidarPoint& p = cloud.points[k];
    const std::uint8_t* rec = bytes.data() + k * record;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].count != 1) continue;
      assign(p, m, static_cast<int>(i), read_binary_value(rec + fields[i].offset, fields[i]), cloud.stamp_ns);
    }
    finish_point(p);
  }
  return cloud;
}

}  // namespace cooptraj::lidar
