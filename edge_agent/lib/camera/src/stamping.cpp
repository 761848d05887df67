#include "cooptraj/camera/stamping.hpp"
#include "cooptraj/common/text.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace cooptraj::camera {

std::optional<TimestampNs> sensor_stamp_from_position(double position_ms, TimestampNs base_ns) noexcept {
  if (!std::isfinite(position_ms) || position_ms < 0.0 || position_ms > 1e12) return std::nullopt;
  return base_ns + from_milliseconds(position_ms);
}

std::string sidecar_header() { return "frame_index,sensor_stamp_ns,receive_stamp_ns"; }

std::string sidecar_row(const SidecarRow& row) {
  std::string out = std::to_string(row.frame_index);
  out += ',';
  if (row.sensor_stamp_ns) out += std::to_string(*row.sensor_stamp_ns);
  out += ',';
  out += std::to_string(row.receive_stamp_ns);
  return out;
}

namespace {
template <typename T>
bool parse_number(std::string_view text, T& out) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}
}  // namespace

Result<SidecarRow> parse_sidecar_row(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  const std::size_t c1 = line.find(',');
  const std::size_t c2 = c1 == std::string_view::npos ? c1 : line.find(',', c1 + 1);
  if (c2 == std::string_view::npos || line.find(',', c2 + 1) != std::string_view::npos) {
    return Status{StatusCode::kInvalidArgument, "expected 3 comma-separated fields"};
  }
  SidecarRow row;
  if (!parse_number(line.substr(0, c1), row.frame_index)) {
    return Status{StatusCode::kInvalidArgument, "frame_index is not an unsigned integer"};
  }
  const std::string_view sensor = line.substr(c1 + 1, c2 - c1 - 1);
  if (!sensor.empty()) {
    TimestampNs t = 0;
    if (!parse_number(sensor, t)) return Status{StatusCode::kInvalidArgument, "sensor_stamp_ns is not an integer"};
    row.sensor_stamp_ns = t;
  }
  if (!parse_number(line.substr(c2 + 1), row.receive_stamp_ns)) {
    return Status{StatusCode::kInvalidArgument, "receive_stamp_ns is not an integer"};
  }
  return row;
}

Sidecar read_sidecar(std::istream& input) {
  Sidecar out;
  std::string line;
  bool first = true;
  while (std::getline(input, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first) erase_utf8_bom(line);
    if (first) {
      first = false;
      if (line == sidecar_header()) {
        out.header_ok = true;
        continue;
      }
    }
    if (line.empty()) continue;
    Result<SidecarRow> row = parse_sidecar_row(line);
    if (row) {
      out.rows.push_back(*row);
    } else {
      ++out.rejected_lines;
    }
  }
  return out;
}

std::string sidecar_path_for(std::string_view video_path) { return std::string(video_path) + ".stamps.csv"; }

}  // namespace cooptraj::camera
