#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/common/text.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <sstream>
#include <string>

#include <fmt/format.h>

namespace cooptraj::hdmap {

static_assert(std::endian::native == std::endian::little, "PCD binary data is written in the host's byte order");

std::string pcd_header(std::uint64_t points) {
  return fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
      "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA binary\n",
      points, points);
}

Status write_pcd_points(std::ostream& out, std::span<const MapPoint> points) {
  std::vector<char> bytes(points.size() * 16);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::array<float, 4> v{points[i].x, points[i].y, points[i].z, points[i].intensity};
    std::memcpy(bytes.data() + 16 * i, v.data(), 16);
  }
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) return {StatusCode::kIoError, "cannot write PCD points"};
  return Status::ok();
}

Status write_pcd(std::ostream& out, std::span<const MapPoint> points) {
  out << pcd_header(points.size());
  if (!out) return {StatusCode::kIoError, "cannot write PCD header"};
  return write_pcd_points(out, points);
}

Result<std::vector<MapPoint>> read_pcd(std::istream& in) {
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::uint64_t points = 0;
  std::string data, line;
  for (bool first = true; data.empty() && std::getline(in, line); first = false) {
    if (first) erase_utf8_bom(line);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "FIELDS") {
      for (std::string w; words >> w;) fields.push_back(w);
    } else if (key == "SIZE") {
      for (int v = 0; words >> v;) sizes.push_back(v);
    } else if (key == "TYPE") {
      for (char c = 0; words >> c;) types.push_back(c);
    } else if (key == "COUNT") {
      for (int v = 0; words >> v;) counts.push_back(v);
    } else if (key == "POINTS") {
      if (!(words >> points)) return Status{StatusCode::kInvalidArgument, "PCD: bad POINTS line '" + line + "'"};
    } else if (key == "DATA") {
      words >> data;
    }
  }
  if (data.empty()) return Status{StatusCode::kTruncated, "PCD: no DATA line"};
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size()) {
    return Status{StatusCode::kInvalidArgument, "PCD: FIELDS, SIZE, TYPE and COUNT disagree"};
  }
  // Offset (in floats, binary) or column of x, y, z, intensity.
  std::array<int, 4> at{-1, -1, -1, -1};
  int offset = 0, record = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (!(sizes[i] == 1 || sizes[i] == 2 || sizes[i] == 4 || sizes[i] == 8) || counts[i] < 1 || counts[i] > 4096) {
      return Status{StatusCode::kInvalidArgument, "PCD: field " + fields[i] + " has an unsupported SIZE or COUNT"};
    }
  }
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::array<const char*, 4> names{"x", "y", "z", "intensity"};
    for (int k = 0; k < 4; ++k) {
      if (fields[i] == names[static_cast<std::size_t>(k)]) {
        if (types[i] != 'F' || sizes[i] != 4 || counts[i] != 1) {
          return Status{StatusCode::kInvalidArgument, "PCD: field " + fields[i] + " is not one float32"};
        }
        at[static_cast<std::size_t>(k)] = data == "binary" ? record : offset;
      }
    }
    offset += counts[i];
    record += sizes[i] * counts[i];
  }
  for (int a : at) {
    if (a < 0) return Status{StatusCode::kInvalidArgument, "PCD: needs fields x y z intensity"};
  }
  std::vector<MapPoint> out;
  out.reserve(std::min<std::uint64_t>(points, 1U << 16));  // POINTS is a claim: grow with the data
  if (data == "binary") {
    std::vector<char> buffer(static_cast<std::size_t>(record));
    for (std::uint64_t n = 0; n < points; ++n) {
      if (!in.read(buffer.data(), record)) return Status{StatusCode::kTruncated, fmt::format("PCD: {} of {} points", n, points)};
      std::array<float, 4> v{};
      for (std::size_t k = 0; k < 4; ++k) std::memcpy(&v[k], buffer.data() + at[k], 4);
      out.push_back({v[0], v[1], v[2], v[3]});
    }
  } else if (data == "ascii") {
    std::vector<double> row(static_cast<std::size_t>(offset));
    for (std::uint64_t n = 0; n < points; ++n) {
      for (double& v : row) {
        if (!(in >> v)) return Status{StatusCode::kTruncated, fmt::format("PCD: {} of {} points", n, points)};
      }
      out.push_back({static_cast<float>(row[static_cast<std::size_t>(at[0])]), static_cast<float>(row[static_cast<std::size_t>(at[1])]),
                     static_cast<float>(row[static_cast<std::size_t>(at[2])]), static_cast<float>(row[static_cast<std::size_t>(at[3])])});
    }
  } else {
    return Status{StatusCode::kInvalidArgument, "PCD: DATA " + data + " is not supported"};
  }
  return out;
}

}  // namespace cooptraj::hdmap
