#include "cooptraj/hdmap/trajectory_file.hpp"

#include <array>
#include <map>
#include <numbers>
#include <string>

#include <fmt/format.h>

#include "cooptraj/common/csv.hpp"

namespace cooptraj::hdmap {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

constexpr std::array<std::pair<PoseSource, std::string_view>, 4> kSourceNames{{
    {PoseSource::kFused, "fused"},
    {PoseSource::kOdometryOnly, "odometry_only"},
    {PoseSource::kGnssRejected, "gnss_rejected"},
    {PoseSource::kGnssOnly, "gnss_only"},
}};

/// The six pose columns of one estimate, with its prefix ("", "gnss_", "odom_").
std::array<std::string, 6> pose_columns(std::string_view prefix) {
  std::array<std::string, 6> c;
  const std::array<std::string_view, 6> names{"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"};
  for (std::size_t i = 0; i < 6; ++i) c[i] = std::string(prefix) + std::string(names[i]);
  return c;
}

std::string pose_cells(const std::optional<Pose3D>& p) {
  if (!p) return ",,,,,";
  return fmt::format("{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f}", p->x, p->y, p->z, p->roll * kDegPerRad,
                     p->pitch * kDegPerRad, p->yaw * kDegPerRad);
}

}  // namespace

std::string_view pose_source_name(PoseSource source) noexcept {
  for (const auto& [s, name] : kSourceNames) {
    if (s == source) return name;
  }
  return "fused";
}

std::string trajectory_csv_header() {
  std::string h = "time";
  for (std::string_view prefix : {"", "source", "gnss_", "odom_"}) {
    if (prefix == "source") {
      h += ",source";
      continue;
    }
    for (const std::string& c : pose_columns(prefix)) h += "," + c;
  }
  return h;
}

std::string trajectory_csv_row(const TrajectoryRow& row) {
  return csv_time(row.time_ns) + "," + pose_cells(row.fused) + "," + std::string(pose_source_name(row.source)) + "," +
         pose_cells(row.gnss) + "," + pose_cells(row.odometry);
}

Result<std::vector<TrajectoryRow>> read_trajectory_csv(std::istream& in, std::string_view name) {
  std::string record;
  std::size_t line = 0;
  if (!read_csv_record(in, record, &line)) {
    return Status{StatusCode::kInvalidArgument, fmt::format("{}: empty, no header", name)};
  }
  std::map<std::string, std::size_t, std::less<>> column;
  const std::vector<std::string> header = split_csv(record);
  for (std::size_t i = 0; i < header.size(); ++i) column.emplace(header[i], i);
  for (std::string_view required : {"time", "x_m", "y_m", "z_m", "yaw_deg"}) {
    if (!column.contains(required)) {
      return Status{StatusCode::kInvalidArgument, fmt::format("{}: missing column '{}'", name, required)};
    }
  }
  const auto index_of = [&](const std::string& c) -> std::optional<std::size_t> {
    const auto it = column.find(c);
    return it == column.end() ? std::nullopt : std::optional(it->second);
  };
  std::array<std::array<std::optional<std::size_t>, 6>, 3> at;  // fused, gnss, odometry
  const std::array<std::string_view, 3> prefixes{"", "gnss_", "odom_"};
  for (std::size_t e = 0; e < 3; ++e) {
    const auto names = pose_columns(prefixes[e]);
    for (std::size_t k = 0; k < 6; ++k) at[e][k] = index_of(names[k]);
  }
  const std::optional<std::size_t> source_at = index_of("source");

  std::vector<TrajectoryRow> rows;
  while (read_csv_record(in, record, &line)) {
    if (record.empty() || record[0] == '#') continue;
    const std::vector<std::string> f = split_csv(record);
    const auto bad = [&](std::string_view what) {
      return Status{StatusCode::kInvalidArgument, fmt::format("{}:{}: {}", name, line, what)};
    };
    const auto cell = [&](std::optional<std::size_t> i) -> std::string_view {
      return i && *i < f.size() ? std::string_view(f[*i]) : std::string_view();
    };
    TrajectoryRow row;
    if (!parse_csv_time(cell(column.at("time")), row.time_ns)) return bad("bad time");
    // One estimate: all of its present cells empty = none; otherwise every present cell a number.
    const auto read_pose = [&](std::size_t e, std::optional<Pose3D>& out) -> bool {
      std::array<double, 6> v{};
      bool any = false, all = true;
      for (std::size_t k = 0; k < 6; ++k) {
        const std::string_view c = cell(at[e][k]);
        if (c.empty()) {
          all = all && !at[e][k];  // an absent column is 0, an empty present cell is "no value"
          continue;
        }
        any = true;
        if (!parse_csv_number(c, v[k])) return false;
      }
      if (!any) return true;
      if (!all) return false;
      out = Pose3D{v[0], v[1], v[2], v[3] / kDegPerRad, v[4] / kDegPerRad, v[5] / kDegPerRad};
      return true;
    };
    std::optional<Pose3D> fused;
    if (!read_pose(0, fused) || !fused) return bad("bad or missing fused pose");
    row.fused = *fused;
    if (!read_pose(1, row.gnss)) return bad("bad gnss pose");
    if (!read_pose(2, row.odometry)) return bad("bad odometry pose");
    if (const std::string_view s = cell(source_at); !s.empty()) {
      bool known = false;
      for (const auto& [source, source_name] : kSourceNames) {
        if (s == source_name) {
          row.source = source;
          known = true;
        }
      }
      if (!known) return bad(fmt::format("unknown source '{}'", s));
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace cooptraj::hdmap
