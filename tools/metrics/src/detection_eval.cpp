#include "cooptraj/metrics/detection_eval.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "csv_table.hpp"
#include "sample_stats.hpp"

namespace cooptraj::metrics {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

bool number(std::string_view text, double& out) { return parse_csv_number(text, out); }

template <typename T>
bool integer(std::string_view text, T& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && ptr == text.data() + text.size();
}

using detail::median;

/// Linear interpolation between two samples of a time series sorted by time.
template <typename T>
std::optional<std::pair<const T*, const T*>> bracket(const std::vector<T>& series, TimestampNs t, double& w) {
  if (series.empty() || t < series.front().time_ns || t > series.back().time_ns) return std::nullopt;
  const auto it = std::lower_bound(series.begin(), series.end(), t,
                                   [](const T& s, TimestampNs v) { return s.time_ns < v; });
  if (it == series.begin()) {
    w = 0;
    return std::make_pair(&*it, &*it);
  }
  const T& b = *it;
  const T& a = *(it - 1);
  w = b.time_ns == a.time_ns ? 0.0 : static_cast<double>(t - a.time_ns) / static_cast<double>(b.time_ns - a.time_ns);
  return std::make_pair(&a, &b);
}

struct VehicleAt {
  Eigen::Vector3d centre;
  double heading_deg = 0;
  const TruthVehicleSample* nearest = nullptr;
};

std::optional<VehicleAt> vehicle_at(const std::vector<TruthVehicleSample>& series, TimestampNs t) {
  double w = 0;
  const auto ab = bracket(series, t, w);
  if (!ab) return std::nullopt;
  const auto& [a, b] = *ab;
  VehicleAt v;
  v.centre = Eigen::Vector3d(a->x_m + w * (b->x_m - a->x_m), a->y_m + w * (b->y_m - a->y_m), a->z_m + w * (b->z_m - a->z_m));
  v.heading_deg = a->heading_deg + w * wrap_degrees(b->heading_deg - a->heading_deg);
  v.nearest = w < 0.5 ? a : b;
  return v;
}


struct Candidate {
  std::uint64_t id = 0;
  Eigen::Vector3d p_lidar;
  double yaw_lidar_deg = 0;
  double length_m = 0, width_m = 0;
  bool must = false;  // false: don't care
  double range_m = 0;
};

int bin_of(const std::vector<double>& edges, double range_m) {
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (range_m >= edges[i] && range_m < edges[i + 1]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

std::optional<Pose> truth_agent_pose_at(const std::vector<TruthAgentSample>& series, TimestampNs t) {
  double w = 0;
  const auto ab = bracket(series, t, w);
  if (!ab) return std::nullopt;
  const auto& [a, b] = *ab;
  const auto lerp = [w](double p, double q) { return p + w * (q - p); };
  return make_pose(lerp(a->x_m, b->x_m), lerp(a->y_m, b->y_m), lerp(a->z_m, b->z_m), lerp(a->roll_deg, b->roll_deg) * kDegToRad,
                   lerp(a->pitch_deg, b->pitch_deg) * kDegToRad,
                   (a->heading_deg + w * wrap_degrees(b->heading_deg - a->heading_deg)) * kDegToRad);
}

Result<std::vector<TruthVehicleSample>> read_truth_vehicles(std::istream& in, std::string_view name, std::size_t& skipped) {
  return detail::read_csv_table<TruthVehicleSample>(
      in, name,
      {{"id"}, {"time"}, {"x_m"}, {"y_m"}, {"z_m"}, {"heading_deg"}, {"length"}, {"width"}, {"height"}, {"visible_by"},
       {"agent"}},
      detail::BadRow::kSkip, skipped, [](const std::vector<std::string_view>& c, TruthVehicleSample& v) -> std::string {
        if (!integer(c[0], v.id) || !parse_csv_time(c[1], v.time_ns) || !number(c[2], v.x_m) ||
            !number(c[3], v.y_m) || !number(c[4], v.z_m) || !number(c[5], v.heading_deg) || !number(c[6], v.length_m) ||
            !number(c[7], v.width_m) || !number(c[8], v.height_m)) {
          return "bad number";
        }
        std::string_view visible = c[9];
        while (!visible.empty()) {
          const std::size_t semi = visible.find(';');
          const std::string_view item = visible.substr(0, semi);
          const std::size_t colon = item.find(':');
          std::uint32_t n = 0;
          if (colon == std::string_view::npos || !integer(item.substr(colon + 1), n)) return detail::bad_cell("visible_by", c[9]);
          v.points_by_agent.emplace(std::string(item.substr(0, colon)), n);
          visible = semi == std::string_view::npos ? std::string_view{} : visible.substr(semi + 1);
        }
        v.agent = std::string(c[10]);
        return {};
      });
}

namespace {

const std::vector<detail::CsvColumn> kTruthAgentColumns{{"agent"},    {"time"},      {"x_m"},         {"y_m"},
                                                        {"z_m"},      {"roll_deg"},  {"pitch_deg"},   {"heading_deg"},
                                                        {"clock_offset_s"}};

std::string truth_agent_row(const std::vector<std::string_view>& c, TruthAgentSample& a) {
  a.agent = std::string(c[0]);
  if (a.agent.empty()) return "empty agent";
  if (!parse_csv_time(c[1], a.time_ns)) return detail::bad_cell("time", c[1]);
  double* const fields[] = {&a.x_m, &a.y_m, &a.z_m, &a.roll_deg, &a.pitch_deg, &a.heading_deg, &a.clock_offset_s};
  for (std::size_t i = 0; i < std::size(fields); ++i) {
    if (!number(c[i + 2], *fields[i])) return detail::bad_cell(kTruthAgentColumns[i + 2].name, c[i + 2]);
  }
  return {};
}

// The box columns are optional for the lenient reader (detect-eval needs only the position) and required
// by the strict one (map eval measures distances to the box surfaces).
std::vector<detail::CsvColumn> clutter_columns(bool box_required) {
  return {{"id"}, {"kind"}, {"x_m"}, {"y_m"}, {"z_m", box_required}, {"heading_deg", box_required},
          {"length", box_required}, {"width", box_required}, {"height", box_required}};
}

std::string clutter_row(const std::vector<std::string_view>& c, ClutterSample& s, bool box_required) {
  static const std::vector<detail::CsvColumn> names = clutter_columns(true);
  s.kind = std::string(c[1]);
  if (!integer(c[0], s.id)) return detail::bad_cell("id", c[0]);
  double* const fields[] = {&s.x_m, &s.y_m, &s.z_m, &s.heading_deg, &s.length_m, &s.width_m, &s.height_m};
  for (std::size_t i = 0; i < std::size(fields); ++i) {
    const std::string_view text = c[i + 2];
    if (i >= 2 && !box_required && text.empty()) continue;  // an optional box column that is absent
    if (!number(text, *fields[i])) return detail::bad_cell(names[i + 2].name, text);
  }
  if (s.length_m < 0 || s.width_m < 0 || s.height_m < 0) return "negative box size";
  return {};
}

}  // namespace

Result<std::vector<TruthAgentSample>> read_truth_agents(std::istream& in, std::string_view name, std::size_t& skipped) {
  return detail::read_csv_table<TruthAgentSample>(in, name, kTruthAgentColumns, detail::BadRow::kSkip, skipped,
                                                  truth_agent_row);
}

Result<std::vector<TruthAgentSample>> read_truth_agents_strict(std::istream& in, std::string_view name) {
  std::size_t skipped = 0;
  return detail::read_csv_table<TruthAgentSample>(in, name, kTruthAgentColumns, detail::BadRow::kFail, skipped,
                                                  truth_agent_row);
}

Result<std::vector<ClutterSample>> read_clutter(std::istream& in, std::string_view name, std::size_t& skipped) {
  return detail::read_csv_table<ClutterSample>(
      in, name, clutter_columns(false), detail::BadRow::kSkip, skipped,
      [](const std::vector<std::string_view>& c, ClutterSample& s) { return clutter_row(c, s, false); });
}

Result<std::vector<ClutterSample>> read_clutter_strict(std::istream& in, std::string_view name) {
  std::size_t skipped = 0;
  return detail::read_csv_table<ClutterSample>(
      in, name, clutter_columns(true), detail::BadRow::kFail, skipped,
      [](const std::vector<std::string_view>& c, ClutterSample& s) { return clutter_row(c, s, true); });
}

Result<std::vector<DetectionSample>> read_detections(std::istream& in, std::string_view name, std::size_t& skipped) {
  return detail::read_csv_table<DetectionSample>(
      in, name,
      {{"frame"}, {"time"}, {"x"}, {"y"}, {"z"}, {"length"}, {"width"}, {"height"}, {"yaw"}, {"score"}, {"label"},
       {"points"}},
      detail::BadRow::kSkip, skipped, [](const std::vector<std::string_view>& c, DetectionSample& d) -> std::string {
        d.label = std::string(c[10]);
        const bool ok = integer(c[0], d.frame) && parse_csv_time(c[1], d.time_ns) && number(c[2], d.x_m) &&
                        number(c[3], d.y_m) && number(c[4], d.z_m) && number(c[5], d.length_m) &&
                        number(c[6], d.width_m) && number(c[7], d.height_m) && number(c[8], d.yaw_rad) &&
                        number(c[9], d.score) && integer(c[11], d.points);
        return ok ? std::string{} : std::string("bad number");
      });
}

Result<DetectionEvalResult> evaluate_detections(const std::vector<TruthVehicleSample>& vehicles,
                                                const std::vector<TruthAgentSample>& agents,
                                                const std::vector<ClutterSample>& clutter,
                                                const std::vector<DetectionSample>& detections,
                                                const DetectionEvalConfig& config) {
  std::vector<TruthAgentSample> me;
  for (const TruthAgentSample& a : agents) {
    if (a.agent == config.agent) me.push_back(a);
  }
  if (me.empty()) return Status(StatusCode::kInvalidArgument, "no truth rows for agent '" + config.agent + "'");
  std::sort(me.begin(), me.end(), [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  const auto offset_ns = static_cast<DurationNs>(std::llround(me.front().clock_offset_s * 1e9));
  std::map<std::uint64_t, std::vector<TruthVehicleSample>> by_id;
  for (const TruthVehicleSample& v : vehicles) {
    if (v.agent != config.agent) by_id[v.id].push_back(v);
  }
  for (auto& [id, series] : by_id) {
    std::sort(series.begin(), series.end(), [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  }
  const Pose T_base_lidar = make_pose(config.lidar_mount);
  const std::size_t nbins = config.range_bins_m.size() > 1 ? config.range_bins_m.size() - 1 : 0;
  struct Acc {
    DetectionRangeBin m;
    std::vector<double> centre, heading, length, width;
  };
  std::vector<Acc> acc(nbins);
  Acc total;

  // Frames in order of their stamp.
  std::map<std::pair<TimestampNs, std::uint64_t>, std::vector<const DetectionSample*>> frames;
  for (const DetectionSample& d : detections) frames[{d.time_ns, d.frame}].push_back(&d);

  DetectionEvalResult result;
  for (const auto& [key, boxes] : frames) {
    const TimestampNs t = key.first - offset_ns;
    const std::optional<Pose> base = truth_agent_pose_at(me, t);
    if (!base) {
      ++result.frames_without_pose;
      continue;
    }
    ++result.frames;
    std::vector<Candidate> truth;
    for (const auto& [id, series] : by_id) {
      const auto v0 = vehicle_at(series, t);
      if (!v0) continue;
      const Pose T_lidar_map0 = (*base * T_base_lidar).inverse();
      const Eigen::Vector3d p0 = T_lidar_map0 * v0->centre;
      double azimuth = std::atan2(-p0.y(), p0.x()) / kDegToRad;  // Velodyne: clockwise from +x
      azimuth = std::fmod(azimuth - config.scan_phase_deg + 720.0, 360.0);
      const TimestampNs swept = t + static_cast<DurationNs>(azimuth / 360.0 * config.rotation_period_s * 1e9);
      const auto v = vehicle_at(series, swept);
      const auto b = truth_agent_pose_at(me, swept);
      if (!v || !b) continue;
      const Pose T_map_lidar = *b * T_base_lidar;
      Candidate c;
      c.id = id;
      c.p_lidar = T_map_lidar.inverse() * v->centre;
      const double lidar_yaw_deg = rpy_from_rotation(T_map_lidar.linear()).yaw / kDegToRad;
      c.yaw_lidar_deg = wrap_degrees(v->heading_deg - lidar_yaw_deg);
      c.length_m = v->nearest->length_m;
      c.width_m = v->nearest->width_m;
      const auto seen = v->nearest->points_by_agent.find(config.agent);
      const std::uint32_t points = seen == v->nearest->points_by_agent.end() ? 0 : seen->second;
      if (points == 0) continue;
      c.must = points >= config.min_points;
      c.range_m = std::hypot(c.p_lidar.x(), c.p_lidar.y());
      truth.push_back(c);
    }
    // One-to-one matching, nearest centres first.
    struct Pair {
      double d;
      std::size_t det, tru;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      for (std::size_t j = 0; j < truth.size(); ++j) {
        const double d = std::hypot(boxes[i]->x_m - truth[j].p_lidar.x(), boxes[i]->y_m - truth[j].p_lidar.y());
        if (d <= config.match_distance_m) pairs.push_back({d, i, j});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
      return a.d != b.d ? a.d < b.d : (a.det != b.det ? a.det < b.det : a.tru < b.tru);
    });
    std::vector<int> det_match(boxes.size(), -1), tru_match(truth.size(), -1);
    for (const Pair& p : pairs) {
      if (det_match[p.det] >= 0 || tru_match[p.tru] >= 0) continue;
      det_match[p.det] = static_cast<int>(p.tru);
      tru_match[p.tru] = static_cast<int>(p.det);
    }
    const auto record = [&](Acc& a, const Candidate& c, const DetectionSample* d) {
      ++a.m.truth;
      if (d == nullptr) return;
      ++a.m.found;
      ++a.m.detections;
      a.centre.push_back(std::hypot(d->x_m - c.p_lidar.x(), d->y_m - c.p_lidar.y()));
      const double e = std::abs(wrap_degrees(d->yaw_rad / kDegToRad - c.yaw_lidar_deg));
      a.heading.push_back(std::min(e, 180.0 - e));
      a.length.push_back(std::abs(d->length_m - c.length_m));
      a.width.push_back(std::abs(d->width_m - c.width_m));
    };
    const double last_edge = nbins > 0 ? config.range_bins_m.back() : 0;
    for (std::size_t j = 0; j < truth.size(); ++j) {
      const Candidate& c = truth[j];
      if (!c.must) continue;
      const int bin = bin_of(config.range_bins_m, c.range_m);
      if (bin < 0) continue;
      const DetectionSample* d = tru_match[j] >= 0 ? boxes[static_cast<std::size_t>(tru_match[j])] : nullptr;
      record(acc[static_cast<std::size_t>(bin)], c, d);
      record(total, c, d);
    }
    const Pose T_map_lidar = *base * T_base_lidar;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (det_match[i] >= 0) continue;
      const double range = std::hypot(boxes[i]->x_m, boxes[i]->y_m);
      const int bin = bin_of(config.range_bins_m, range);
      if (bin < 0 || range >= last_edge) continue;
      const Eigen::Vector3d p_map = T_map_lidar * Eigen::Vector3d(boxes[i]->x_m, boxes[i]->y_m, boxes[i]->z_m);
      bool on_clutter = false;
      for (const ClutterSample& s : clutter) {
        if (std::hypot(s.x_m - p_map.x(), s.y_m - p_map.y()) <= config.match_distance_m + 2.0) on_clutter = true;
      }
      for (Acc* a : {&acc[static_cast<std::size_t>(bin)], &total}) {
        ++a->m.detections;
        ++a->m.false_positives;
        if (on_clutter) ++a->m.clutter_detections;
      }
    }
  }
  const auto finish = [](Acc& a) {
    DetectionRangeBin m = a.m;
    m.recall = m.truth > 0 ? static_cast<double>(m.found) / static_cast<double>(m.truth) : 0.0;
    m.precision = m.detections > 0 ? static_cast<double>(m.detections - m.false_positives) / static_cast<double>(m.detections)
                                   : 0.0;
    m.median_centre_error_m = median(a.centre);
    m.median_heading_error_deg = median(a.heading);
    m.median_length_error_m = median(a.length);
    m.median_width_error_m = median(a.width);
    return m;
  };
  for (std::size_t b = 0; b < nbins; ++b) {
    acc[b].m.from_m = config.range_bins_m[b];
    acc[b].m.to_m = config.range_bins_m[b + 1];
    result.bins.push_back(finish(acc[b]));
  }
  total.m.from_m = nbins > 0 ? config.range_bins_m.front() : 0;
  total.m.to_m = nbins > 0 ? config.range_bins_m.back() : 0;
  result.overall = finish(total);
  return result;
}

}  // namespace cooptraj::metrics
