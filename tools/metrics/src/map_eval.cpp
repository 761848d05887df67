#include "cooptraj/metrics/map_eval.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"
#include "csv_table.hpp"
#include "sample_stats.hpp"

namespace cooptraj::metrics {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kStaticCellM = 10.0;   // static-world grid cell [m]
constexpr double kGridMarginM = 100.0;  // the grid reaches this far beyond the road and the boxes [m]
constexpr double kBoxMarginM = 1.0;     // a cell lists the boxes within this of it [m]
constexpr std::size_t kMaxCells = 4'000'000;

double yaw_of(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

/// Square root of the mean of `sum_sq` over `n` (NaN for none).
double rms(double sum_sq, std::uint64_t n) { return n == 0 ? kNaN : std::sqrt(sum_sq / static_cast<double>(n)); }

std::optional<Pose3D> estimate_of(const hdmap::TrajectoryRow& row, TrajectoryEstimate e) {
  switch (e) {
    case TrajectoryEstimate::kFused: return row.fused;
    case TrajectoryEstimate::kGnss: return row.gnss;
    case TrajectoryEstimate::kOdometry: return row.odometry;
  }
  return std::nullopt;
}

}  // namespace

// ---------------------------------------------------------------------------------------------- readers

Result<std::vector<GroundStation>> read_ground_profile(std::istream& in, std::string_view name) {
  std::size_t skipped = 0;
  static const std::vector<detail::CsvColumn> columns{{"u_m"}, {"x_m"}, {"y_m"}, {"z_m"}};
  auto stations = detail::read_csv_table<GroundStation>(
      in, name, columns, detail::BadRow::kFail, skipped,
      [](const std::vector<std::string_view>& c, GroundStation& s) -> std::string {
        double* const fields[] = {&s.u_m, &s.x_m, &s.y_m, &s.z_m};
        for (std::size_t i = 0; i < std::size(fields); ++i) {
          if (!parse_csv_number(c[i], *fields[i])) return detail::bad_cell(columns[i].name, c[i]);
        }
        return {};
      });
  if (stations && stations->size() < 2) {
    return Status(StatusCode::kInvalidArgument,
                  std::string(name) + ": " + std::to_string(stations->size()) + " stations, at least 2 needed");
  }
  return stations;
}

// ---------------------------------------------------------------------------------------------- static world

std::optional<std::size_t> StaticWorld::Grid::cell_of(double x_m, double y_m) const {
  const double fx = std::floor((x_m - x0) / cell_m), fy = std::floor((y_m - y0) / cell_m);
  if (!(fx >= 0 && fy >= 0 && fx < static_cast<double>(nx) && fy < static_cast<double>(ny))) return std::nullopt;
  return static_cast<std::size_t>(fy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(fx);
}

std::vector<OrientedBox3D> StaticWorld::boxes_of(std::span<const ClutterSample> clutter) {
  std::vector<OrientedBox3D> boxes;
  boxes.reserve(clutter.size());
  for (const ClutterSample& c : clutter) {
    boxes.push_back({{c.x_m, c.y_m, c.length_m, c.width_m, c.heading_deg / kDegPerRad}, c.z_m, c.height_m});
  }
  return boxes;
}

StaticWorld::StaticWorld(std::vector<GroundStation> ground, std::vector<OrientedBox3D> boxes)
    : ground_(std::move(ground)) {
  if (ground_.size() < 2) throw ConfigError("static world: the ground profile needs at least two stations");
  for (const OrientedBox3D& b : boxes) {
    if (!is_valid(b)) continue;
    boxes_.push_back(b);
    box_cos_.push_back(std::cos(b.bev.yaw));
    box_sin_.push_back(std::sin(b.bev.yaw));
  }
  // The grid covers the road and the boxes with a margin; points beyond it are answered by brute force.
  double min_x = ground_.front().x_m, max_x = min_x, min_y = ground_.front().y_m, max_y = min_y;
  const auto extend = [&](double x, double y, double r) {
    min_x = std::min(min_x, x - r), max_x = std::max(max_x, x + r);
    min_y = std::min(min_y, y - r), max_y = std::max(max_y, y + r);
  };
  for (const GroundStation& s : ground_) extend(s.x_m, s.y_m, 0);
  for (const OrientedBox3D& b : boxes_) extend(b.bev.cx, b.bev.cy, 0.5 * std::hypot(b.bev.length, b.bev.width));
  min_x -= kGridMarginM, min_y -= kGridMarginM, max_x += kGridMarginM, max_y += kGridMarginM;
  grid_.cell_m = kStaticCellM;
  while ((max_x - min_x) * (max_y - min_y) / (grid_.cell_m * grid_.cell_m) > static_cast<double>(kMaxCells)) {
    grid_.cell_m *= 2;
  }
  grid_.x0 = min_x, grid_.y0 = min_y;
  grid_.nx = static_cast<long>(std::ceil((max_x - min_x) / grid_.cell_m));
  grid_.ny = static_cast<long>(std::ceil((max_y - min_y) / grid_.cell_m));
  const std::size_t cells = static_cast<std::size_t>(grid_.nx) * static_cast<std::size_t>(grid_.ny);
  station_candidates_.resize(cells);
  box_candidates_.resize(cells);

  // A station nearest to some point of a cell is within d0 + the cell's diagonal of its centre, where d0
  // is the centre's distance to its own nearest station.
  const double diagonal = grid_.cell_m * std::numbers::sqrt2;
  for (long iy = 0; iy < grid_.ny; ++iy) {
    for (long ix = 0; ix < grid_.nx; ++ix) {
      const double cx = grid_.x0 + (static_cast<double>(ix) + 0.5) * grid_.cell_m;
      const double cy = grid_.y0 + (static_cast<double>(iy) + 0.5) * grid_.cell_m;
      const auto d2 = [&](const GroundStation& s) { return (s.x_m - cx) * (s.x_m - cx) + (s.y_m - cy) * (s.y_m - cy); };
      double d0_2 = std::numeric_limits<double>::infinity();
      for (const GroundStation& s : ground_) d0_2 = std::min(d0_2, d2(s));
      const double reach = std::sqrt(d0_2) + diagonal, reach_2 = reach * reach;
      auto& list = station_candidates_[static_cast<std::size_t>(iy * grid_.nx + ix)];
      for (std::size_t i = 0; i < ground_.size(); ++i) {
        if (d2(ground_[i]) <= reach_2) list.push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
  // A box whose surface is within kBoxMarginM of a point has its bounding circle within that of the point.
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const OrientedBox2D& f = boxes_[b].bev;
    const double r = 0.5 * std::hypot(f.length, f.width) + kBoxMarginM;
    const long ix0 = static_cast<long>(std::floor((f.cx - r - grid_.x0) / grid_.cell_m));
    const long ix1 = static_cast<long>(std::floor((f.cx + r - grid_.x0) / grid_.cell_m));
    const long iy0 = static_cast<long>(std::floor((f.cy - r - grid_.y0) / grid_.cell_m));
    const long iy1 = static_cast<long>(std::floor((f.cy + r - grid_.y0) / grid_.cell_m));
    for (long iy = std::max(0L, iy0); iy <= std::min(grid_.ny - 1, iy1); ++iy) {
      for (long ix = std::max(0L, ix0); ix <= std::min(grid_.nx - 1, ix1); ++ix) {
        box_candidates_[static_cast<std::size_t>(iy * grid_.nx + ix)].push_back(static_cast<std::uint32_t>(b));
      }
    }
  }
}

std::size_t StaticWorld::nearest_station(double x_m, double y_m) const {
  const auto consider = [&](std::size_t i, std::size_t& best, double& best_d2) {
    const double dx = ground_[i].x_m - x_m, dy = ground_[i].y_m - y_m;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) best_d2 = d2, best = i;
  };
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  if (const auto cell = grid_.cell_of(x_m, y_m)) {
    for (const std::uint32_t i : station_candidates_[*cell]) consider(i, best, best_d2);
  } else {
    for (std::size_t i = 0; i < ground_.size(); ++i) consider(i, best, best_d2);
  }
  return best;
}

double StaticWorld::ground_z_m(double x_m, double y_m) const {
  const std::size_t i = nearest_station(x_m, y_m);
  // The nearest point of the segments on either side of the nearest station, interpolated along it.
  double best_d2 = std::numeric_limits<double>::infinity(), z = ground_[i].z_m;
  for (const std::size_t a : {i == 0 ? i : i - 1, i}) {
    if (a + 1 >= ground_.size()) continue;
    const GroundStation& p = ground_[a];
    const GroundStation& q = ground_[a + 1];
    const double sx = q.x_m - p.x_m, sy = q.y_m - p.y_m, len2 = sx * sx + sy * sy;
    const double t = len2 > 0 ? std::clamp(((x_m - p.x_m) * sx + (y_m - p.y_m) * sy) / len2, 0.0, 1.0) : 0.0;
    const double dx = p.x_m + t * sx - x_m, dy = p.y_m + t * sy - y_m;
    if (const double d2 = dx * dx + dy * dy; d2 < best_d2) best_d2 = d2, z = p.z_m + t * (q.z_m - p.z_m);
  }
  return z;
}

double StaticWorld::box_distance_m(std::size_t b, const Eigen::Vector3d& p) const {
  const OrientedBox3D& box = boxes_[b];
  const double dx = p.x() - box.bev.cx, dy = p.y() - box.bev.cy;
  const double c = box_cos_[b], s = box_sin_[b];
  // |local coordinate| - half extent, per axis: all <= 0 inside.
  const double ax = std::abs(c * dx + s * dy) - 0.5 * box.bev.length;
  const double ay = std::abs(-s * dx + c * dy) - 0.5 * box.bev.width;
  const double az = std::abs(p.z() - box.cz) - 0.5 * box.height;
  if (ax <= 0 && ay <= 0 && az <= 0) return -std::max({ax, ay, az});  // inside: to the nearest face
  return std::hypot(std::max(ax, 0.0), std::max(ay, 0.0), std::max(az, 0.0));
}

double StaticWorld::distance_m(const Eigen::Vector3d& p) const { return distance_m(p, ground_z_m(p.x(), p.y())); }

double StaticWorld::distance_m(const Eigen::Vector3d& p, double ground_z) const {
  double best = std::abs(p.z() - ground_z);
  const auto cell = grid_.cell_of(p.x(), p.y());
  if (cell) {
    for (const std::uint32_t b : box_candidates_[*cell]) best = std::min(best, box_distance_m(b, p));
  }
  if (cell && best <= kBoxMarginM) return best;
  // Far from everything the cell lists: any box may be nearer than the ground.
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const OrientedBox2D& f = boxes_[b].bev;
    if (std::hypot(f.cx - p.x(), f.cy - p.y()) - 0.5 * std::hypot(f.length, f.width) >= best) continue;
    best = std::min(best, box_distance_m(b, p));
  }
  return best;
}

// ---------------------------------------------------------------------------------------------- trajectory

std::string_view trajectory_estimate_name(TrajectoryEstimate e) noexcept {
  switch (e) {
    case TrajectoryEstimate::kFused: return "fused";
    case TrajectoryEstimate::kGnss: return "gnss";
    case TrajectoryEstimate::kOdometry: return "odometry";
  }
  return "fused";
}

Result<TrajectoryErrors> evaluate_trajectory(std::span<const hdmap::TrajectoryRow> rows, TrajectoryEstimate estimate,
                                             const std::vector<TruthAgentSample>& truth,
                                             std::span<const TimeInterval> outages, const MapEvalConfig& config) {
  if (truth.empty()) return Status(StatusCode::kInvalidArgument, "trajectory evaluation: no truth poses");
  const auto offset_ns = static_cast<DurationNs>(std::llround(truth.front().clock_offset_s * 1e9));
  struct Sample {
    TimestampNs true_ns = 0;
    Pose truth;
    std::optional<Pose> estimate;
    double path_m = 0;  // true path from the first sample
  };
  TrajectoryErrors e;
  std::vector<Sample> samples;
  samples.reserve(rows.size());
  for (const hdmap::TrajectoryRow& row : rows) {
    const std::optional<Pose3D> est = estimate_of(row, estimate);
    const TimestampNs true_ns = row.time_ns - offset_ns;
    const std::optional<Pose> T_true = truth_agent_pose_at(truth, true_ns);
    if (!est) ++e.missing;
    if (!T_true) {
      if (est) ++e.outside_truth;
      continue;
    }
    samples.push_back({true_ns, *T_true, est ? std::optional<Pose>(make_pose(*est)) : std::nullopt, 0.0});
  }
  std::stable_sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.true_ns < b.true_ns; });
  for (std::size_t i = 1; i < samples.size(); ++i) {
    samples[i].path_m = samples[i - 1].path_m + (samples[i].truth.translation() - samples[i - 1].truth.translation()).norm();
  }

  double sum_h = 0, sum_3d = 0, sum_yaw = 0, sum_out_h = 0, sum_out_3d = 0, sum_clear_h = 0, sum_clear_3d = 0;
  for (const Sample& s : samples) {
    if (!s.estimate) continue;
    const Eigen::Vector3d d = s.estimate->translation() - s.truth.translation();
    const double h2 = d.head<2>().squaredNorm(), d2 = d.squaredNorm();
    const double yaw_deg = std::abs(wrap_angle(yaw_of(*s.estimate) - yaw_of(s.truth))) * kDegPerRad;
    ++e.rows;
    sum_h += h2, sum_3d += d2, sum_yaw += yaw_deg * yaw_deg;
    e.horizontal_max_m = std::isnan(e.horizontal_max_m) ? std::sqrt(h2) : std::max(e.horizontal_max_m, std::sqrt(h2));
    e.max_3d_m = std::isnan(e.max_3d_m) ? std::sqrt(d2) : std::max(e.max_3d_m, std::sqrt(d2));
    e.yaw_max_deg = std::isnan(e.yaw_max_deg) ? yaw_deg : std::max(e.yaw_max_deg, yaw_deg);
    const bool in_outage =
        std::any_of(outages.begin(), outages.end(), [&](const TimeInterval& i) { return i.contains(s.true_ns); });
    if (in_outage) {
      ++e.outage_rows, sum_out_h += h2, sum_out_3d += d2;
    } else {
      ++e.clear_rows, sum_clear_h += h2, sum_clear_3d += d2;
    }
  }
  e.horizontal_rmse_m = rms(sum_h, e.rows);
  e.rmse_3d_m = rms(sum_3d, e.rows);
  e.yaw_rmse_deg = rms(sum_yaw, e.rows);
  e.outage_horizontal_rmse_m = rms(sum_out_h, e.outage_rows);
  e.outage_rmse_3d_m = rms(sum_out_3d, e.outage_rows);
  e.clear_horizontal_rmse_m = rms(sum_clear_h, e.clear_rows);
  e.clear_rmse_3d_m = rms(sum_clear_3d, e.clear_rows);
  if (e.rows + e.missing > 0) e.coverage = static_cast<double>(e.rows) / static_cast<double>(e.rows + e.missing);

  // Relative error over relative_distance_m of true path (KITTI odometry's translation error).
  double sum_rel = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < samples.size() && samples[j].path_m - samples[i].path_m < config.relative_distance_m) ++j;
    if (j >= samples.size()) break;
    if (!samples[i].estimate || !samples[j].estimate) continue;
    const Pose rel_est = samples[i].estimate->inverse() * *samples[j].estimate;
    const Pose rel_true = samples[i].truth.inverse() * samples[j].truth;
    const double error_m = (rel_est.inverse() * rel_true).translation().norm();
    const double pct = 100.0 * error_m / (samples[j].path_m - samples[i].path_m);
    ++e.relative_pairs;
    sum_rel += pct;
    e.relative_max_pct = std::isnan(e.relative_max_pct) ? pct : std::max(e.relative_max_pct, pct);
  }
  if (e.relative_pairs > 0) e.relative_mean_pct = sum_rel / static_cast<double>(e.relative_pairs);
  return e;
}

// ---------------------------------------------------------------------------------------------- the map

MapAccuracy evaluate_map_accuracy(std::span<const hdmap::MapPoint> points, const StaticWorld& world,
                                  const MapEvalConfig& config) {
  MapAccuracy m;
  m.points = points.size();
  if (points.empty()) return m;
  std::vector<double> d;
  d.reserve(points.size());
  double sum = 0;
  for (const hdmap::MapPoint& p : points) {
    const double v = world.distance_m(Eigen::Vector3d(p.x, p.y, p.z));
    d.push_back(v);
    sum += v;
    if (v <= config.surface_tolerance_m) ++m.within_tolerance;
  }
  m.within_tolerance_share = static_cast<double>(m.within_tolerance) / static_cast<double>(m.points);
  m.mean_m = sum / static_cast<double>(m.points);
  m.p95_m = detail::quantile_nearest_rank(d, 0.95);
  m.median_m = detail::median(std::move(d));
  return m;
}

DynamicRemnants evaluate_dynamic_remnants(std::span<const hdmap::MapPoint> points,
                                          std::span<const GroundTruthRow> vehicles, const StaticWorld& world,
                                          std::uint64_t self_id, const MapEvalConfig& config) {
  DynamicRemnants r;
  if (points.empty()) return r;
  // Only points above the road surface can be remnants: index those in a hash grid of 2 m cells.
  constexpr double kCellM = 2.0;
  const auto key = [](long ix, long iy) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
  };
  const auto cell = [&](double v) { return static_cast<long>(std::floor(v / kCellM)); };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const hdmap::MapPoint& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (p.z - world.ground_z_m(p.x, p.y) < config.road_surface_margin_m) continue;
    grid[key(cell(p.x), cell(p.y))].push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<std::uint8_t> inside(points.size(), 0);  // bit 0: some moving box, bit 1: the agent's own
  for (const GroundTruthRow& v : vehicles) {
    if (!(v.speed_mps > config.moving_speed_mps)) continue;
    ++r.moving_boxes;
    const OrientedBox3D box{{v.x_m, v.y_m, v.length_m, v.width_m, v.heading_deg / kDegPerRad}, v.z_m, v.height_m};
    const double radius = 0.5 * std::hypot(v.length_m, v.width_m);
    const std::uint8_t mark = v.id == self_id && self_id != 0 ? 3 : 1;
    for (long iy = cell(v.y_m - radius); iy <= cell(v.y_m + radius); ++iy) {
      for (long ix = cell(v.x_m - radius); ix <= cell(v.x_m + radius); ++ix) {
        const auto it = grid.find(key(ix, iy));
        if (it == grid.end()) continue;
        for (const std::uint32_t i : it->second) {
          if ((inside[i] & mark) == mark) continue;
          if (contains(box, Eigen::Vector3d(points[i].x, points[i].y, points[i].z))) inside[i] |= mark;
        }
      }
    }
  }
  for (const std::uint8_t f : inside) {
    if (f & 1) ++r.points;
    if (f & 2) ++r.self_points;
  }
  r.share = static_cast<double>(r.points) / static_cast<double>(points.size());
  return r;
}

// ---------------------------------------------------------------------------------------------- the whole

Result<MapEvalResult> evaluate_map_build(const MapEvalInputs& in, const StaticWorld& world,
                                         const MapEvalConfig& config) {
  std::vector<TruthAgentSample> truth;
  for (const TruthAgentSample& a : in.truth_agents) {
    if (a.agent == in.agent) truth.push_back(a);
  }
  if (truth.empty()) return Status(StatusCode::kInvalidArgument, "no truth rows for agent '" + in.agent + "'");
  std::sort(truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  MapEvalResult r;
  r.agent = in.agent;
  r.config = config;
  r.outages = in.outages.size();
  const std::pair<TrajectoryEstimate, TrajectoryErrors*> estimates[] = {
      {TrajectoryEstimate::kFused, &r.fused}, {TrajectoryEstimate::kGnss, &r.gnss}, {TrajectoryEstimate::kOdometry, &r.odometry}};
  for (const auto& [which, target] : estimates) {
    auto e = evaluate_trajectory(in.trajectory, which, truth, in.outages, config);
    if (!e) return e.status();
    *target = *e;
  }
  r.map = evaluate_map_accuracy(in.points, world, config);
  r.remnants = evaluate_dynamic_remnants(in.points, in.vehicles, world, in.self_vehicle_id, config);
  return r;
}

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const TrajectoryErrors& e) {
  return {{"rows", e.rows},
          {"missing", e.missing},
          {"outside_truth", e.outside_truth},
          {"coverage", num(e.coverage)},
          {"horizontal_rmse_m", num(e.horizontal_rmse_m)},
          {"horizontal_max_m", num(e.horizontal_max_m)},
          {"rmse_3d_m", num(e.rmse_3d_m)},
          {"max_3d_m", num(e.max_3d_m)},
          {"yaw_rmse_deg", num(e.yaw_rmse_deg)},
          {"yaw_max_deg", num(e.yaw_max_deg)},
          {"relative_pairs", e.relative_pairs},
          {"relative_mean_pct", num(e.relative_mean_pct)},
          {"relative_max_pct", num(e.relative_max_pct)},
          {"outage_rows", e.outage_rows},
          {"outage_horizontal_rmse_m", num(e.outage_horizontal_rmse_m)},
          {"outage_rmse_3d_m", num(e.outage_rmse_3d_m)},
          {"clear_rows", e.clear_rows},
          {"clear_horizontal_rmse_m", num(e.clear_horizontal_rmse_m)},
          {"clear_rmse_3d_m", num(e.clear_rmse_3d_m)}};
}

}  // namespace

std::string map_eval_json(const MapEvalResult& r) {
  nlohmann::json j;
  j["agent"] = r.agent;
  j["trajectory"] = {{"relative_distance_m", num(r.config.relative_distance_m)},
                     {"gnss_outages", r.outages},
                     {"fused", to_json(r.fused)},
                     {"gnss", to_json(r.gnss)},
                     {"odometry", to_json(r.odometry)}};
  j["map"] = {{"points", r.map.points},
              {"tolerance_m", num(r.config.surface_tolerance_m)},
              {"within_tolerance", r.map.within_tolerance},
              {"within_tolerance_share", num(r.map.within_tolerance_share)},
              {"mean_distance_m", num(r.map.mean_m)},
              {"median_distance_m", num(r.map.median_m)},
              {"p95_distance_m", num(r.map.p95_m)}};
  j["dynamic_remnants"] = {{"points", r.remnants.points},
                           {"share", num(r.remnants.share)},
                           {"self_points", r.remnants.self_points},
                           {"moving_boxes", r.remnants.moving_boxes},
                           {"moving_speed_mps", num(r.config.moving_speed_mps)},
                           {"road_surface_margin_m", num(r.config.road_surface_margin_m)}};
  return j.dump(2) + "\n";
}

}  // namespace cooptraj::metrics
