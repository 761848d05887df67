#include "cooptraj/hdmap/map_builder.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::hdmap {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

/// `increment` scaled to a time step `ratio` times as long (constant velocity and turn rate).
Pose scaled(const Pose& increment, double ratio) {
  if (std::abs(ratio - 1.0) < 1e-6) return increment;
  return pose_of(state_of(increment) * ratio);
}

Matrix6d diagonal(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << sigma_m * sigma_m, sigma_m * sigma_m, sigma_m * sigma_m, sigma_rad * sigma_rad, sigma_rad * sigma_rad,
      sigma_rad * sigma_rad;
  return d.asDiagonal();
}

/// The planar arc of a wheel odometry interval, in the body frame at its start.
Pose arc_of(const WheelOdometry& w) {
  return make_pose(w.distance_m * std::cos(0.5 * w.yaw_rad), w.distance_m * std::sin(0.5 * w.yaw_rad), 0, 0, 0, w.yaw_rad);
}

/// The rotation angle of a pose [rad].
double angle_of(const Pose& p) { return Eigen::AngleAxisd(p.linear()).angle(); }

}  // namespace

config::Problems problems(const MapBuildConfig& c) {
  config::Problems p;
  // Every setting is finite: (0, inf) and [0, inf).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto positive = [&](double v, std::string_view key) {
    config::require_in(p, key, v, config::Range{0.0, kInf, true, true});
  };
  const auto non_negative = [&](double v, std::string_view key) {
    config::require_in(p, key, v, config::Range{0.0, kInf, false, true});
  };
  positive(c.keyframe_distance_m, "keyframe_distance_m");
  non_negative(c.min_range_m, "min_range_m");
  config::require(p, c.max_range_m > c.min_range_m && std::isfinite(c.max_range_m), "max_range_m", "must be > min_range_m");
  config::require(p, c.local_map_keyframes >= 1, "local_map_keyframes", "must be >= 1");
  config::require(p, c.finished_tile_distance_m >= c.max_range_m && std::isfinite(c.finished_tile_distance_m),
                  "finished_tile_distance_m", "must be >= max_range_m (a nearer tile may still receive points)");
  positive(c.max_match_correction_m, "max_match_correction_m");
  positive(c.max_match_correction_deg, "max_match_correction_deg");
  positive(c.odometry_sigma_m, "odometry_sigma_m");
  non_negative(c.odometry_sigma_per_m, "odometry_sigma_per_m");
  positive(c.odometry_sigma_deg, "odometry_sigma_deg");
  positive(c.matchless_sigma_m, "matchless_sigma_m");
  positive(c.matchless_sigma_deg, "matchless_sigma_deg");
  positive(c.gnss_roll_pitch_sigma_deg, "gnss_roll_pitch_sigma_deg");
  positive(c.gnss_yaw_sigma_deg, "gnss_yaw_sigma_deg");
  positive(c.min_position_sigma_m, "min_position_sigma_m");
  non_negative(c.gnss_correlation_time_s, "gnss_correlation_time_s");
  non_negative(c.wheel_distance_sigma_fraction, "wheel_distance_sigma_fraction");
  positive(c.wheel_lateral_sigma_m, "wheel_lateral_sigma_m");
  positive(c.wheel_yaw_rate_sigma_deg_s, "wheel_yaw_rate_sigma_deg_s");
  const ScanMatcherConfig& m = c.matcher;
  positive(m.resolution_m, "matcher.resolution_m");
  positive(m.step_size_m, "matcher.step_size_m");
  positive(m.epsilon, "matcher.epsilon");
  config::require_in(p, "matcher.max_iterations", m.max_iterations, config::at_least(1));
  positive(m.source_voxel_m, "matcher.source_voxel_m");
  positive(m.target_voxel_m, "matcher.target_voxel_m");
  config::require(p, m.coarse_resolution_m >= m.resolution_m && std::isfinite(m.coarse_resolution_m),
                  "matcher.coarse_resolution_m", "must be >= matcher.resolution_m");
  config::require(p, c.filter.gate_false_alarm_rate > 0 && c.filter.gate_false_alarm_rate < 1,
                  "filter.gate_false_alarm_rate", "must be in (0, 1)");
  positive(c.filter.reset_after_rejected_s, "filter.reset_after_rejected_s");
  positive(c.tiles.voxel_size_m, "tiles.voxel_size_m");
  config::require(p, c.tiles.tile_size_x_m >= c.tiles.voxel_size_m && std::isfinite(c.tiles.tile_size_x_m),
                  "tiles.tile_size_x_m", "must be >= tiles.voxel_size_m");
  config::require(p, c.tiles.tile_size_y_m >= c.tiles.voxel_size_m && std::isfinite(c.tiles.tile_size_y_m),
                  "tiles.tile_size_y_m", "must be >= tiles.voxel_size_m");
  non_negative(c.dynamic.box_margin_m, "dynamic.box_margin_m");
  non_negative(c.dynamic.below_bottom_m, "dynamic.below_bottom_m");
  positive(c.range_image.azimuth_resolution_deg, "range_image.azimuth_resolution_deg");
  positive(c.range_image.elevation_resolution_deg, "range_image.elevation_resolution_deg");
  non_negative(c.range_image.margin_m, "range_image.margin_m");
  non_negative(c.range_image.margin_fraction, "range_image.margin_fraction");
  non_negative(c.range_image.hit_tolerance_m, "range_image.hit_tolerance_m");
  config::require(p, c.range_image.hit_tolerance_m <= c.range_image.margin_m, "range_image.hit_tolerance_m",
                  "must be <= range_image.margin_m");
  non_negative(c.ground_band_m, "ground_band_m");
  positive(c.max_scan_gap_s, "max_scan_gap_s");
  return p;
}

void bind(config::Node& n, ScanMatcherConfig& c) {
  n.optional("resolution_m", c.resolution_m);
  n.optional("step_size_m", c.step_size_m);
  n.optional("epsilon", c.epsilon);
  n.optional("max_iterations", c.max_iterations);
  n.optional("source_voxel_m", c.source_voxel_m);
  n.optional("target_voxel_m", c.target_voxel_m);
  n.optional("min_source_points", c.min_source_points);
  n.optional("coarse_resolution_m", c.coarse_resolution_m);
}

void bind(config::Node& n, PoseFilterConfig& c) {
  n.optional("gate_false_alarm_rate", c.gate_false_alarm_rate);
  n.optional("reset_after_rejected_s", c.reset_after_rejected_s);
}

void bind(config::Node& n, TileMapConfig& c) {
  n.optional("voxel_size_m", c.voxel_size_m);
  n.optional("tile_size_x_m", c.tile_size_x_m);
  n.optional("tile_size_y_m", c.tile_size_y_m);
}

void bind(config::Node& n, DynamicFilterConfig& c) {
  n.optional("box_margin_m", c.box_margin_m);
  n.optional("below_bottom_m", c.below_bottom_m);
}

void bind(config::Node& n, RangeImageConfig& c) {
  n.optional("azimuth_resolution_deg", c.azimuth_resolution_deg);
  n.optional("elevation_resolution_deg", c.elevation_resolution_deg);
  n.optional("margin_m", c.margin_m);
  n.optional("margin_fraction", c.margin_fraction);
  n.optional("hit_tolerance_m", c.hit_tolerance_m);
}

void bind(config::Node& n, FreeSpaceRule& c) { n.optional("min_seen_through", c.min_seen_through); }

void bind(config::Node& n, MapBuildConfig& c) {
  n.optional("keyframe_distance_m", c.keyframe_distance_m);
  n.optional("min_range_m", c.min_range_m);
  n.optional("max_range_m", c.max_range_m);
  n.optional("local_map_keyframes", c.local_map_keyframes);
  n.optional("finished_tile_distance_m", c.finished_tile_distance_m);
  n.optional("max_match_correction_m", c.max_match_correction_m);
  n.optional("max_match_correction_deg", c.max_match_correction_deg);
  n.optional("odometry_sigma_m", c.odometry_sigma_m);
  n.optional("odometry_sigma_per_m", c.odometry_sigma_per_m);
  n.optional("odometry_sigma_deg", c.odometry_sigma_deg);
  n.optional("matchless_sigma_m", c.matchless_sigma_m);
  n.optional("matchless_sigma_deg", c.matchless_sigma_deg);
  n.optional("gnss_roll_pitch_sigma_deg", c.gnss_roll_pitch_sigma_deg);
  n.optional("gnss_yaw_sigma_deg", c.gnss_yaw_sigma_deg);
  n.optional("min_position_sigma_m", c.min_position_sigma_m);
  n.optional("gnss_correlation_time_s", c.gnss_correlation_time_s);
  n.optional("wheel_distance_sigma_fraction", c.wheel_distance_sigma_fraction);
  n.optional("wheel_lateral_sigma_m", c.wheel_lateral_sigma_m);
  n.optional("wheel_yaw_rate_sigma_deg_s", c.wheel_yaw_rate_sigma_deg_s);
  n.optional("matcher", c.matcher);
  n.optional("filter", c.filter);
  n.optional("tiles", c.tiles);
  n.optional("dynamic", c.dynamic);
  n.optional("range_image", c.range_image);
  n.optional("free_space", c.free_space);
  n.optional("ground_band_m", c.ground_band_m);
  n.optional("max_scan_gap_s", c.max_scan_gap_s);
  n.check(problems(c));
}

Matrix6d fix_covariance(const Covariance3& position, const MapBuildConfig& config) {
  Matrix6d c = Matrix6d::Zero();
  const double floor = config.min_position_sigma_m * config.min_position_sigma_m;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c(r, k) = position[static_cast<std::size_t>(3 * r + k)];
    c(r, r) = std::max(c(r, r), floor);
  }
  const double rp = config.gnss_roll_pitch_sigma_deg * kRadPerDeg, y = config.gnss_yaw_sigma_deg * kRadPerDeg;
  c(3, 3) = c(4, 4) = rp * rp;
  c(5, 5) = y * y;
  return c;
}

MapBuilder::MapBuilder(const MapBuildConfig& config, const Pose& T_base_sensor, bool gnss_expected)
    : config_(config),
      T_base_sensor_(T_base_sensor),
      gnss_expected_(gnss_expected),
      matcher_(config.matcher),
      filter_(config.filter),
      keyframes_(config.keyframe_distance_m),
      tiles_(config.tiles, config.free_space) {
  config::throw_if_problems("map build", problems(config));
}

std::optional<ScanOutput> MapBuilder::add_scan(ScanInput scan) {
  ++counts_.scans;
  if (!filter_.initialised() && gnss_expected_ && !scan.gnss) {
    ++counts_.skipped_before_first_fix;
    return std::nullopt;
  }
  if (previous_stamp_ns_) {
    // A stamp at or before the previous one, or a jump beyond max_scan_gap_s, is a corrupt packet's stamp or a
    // gap in the recording: the scan is left out. When the next scan follows it closely, the jump was a real gap:
    // the timeline continues from there, with no motion assumed across it.
    const DurationNs dt_ns = scan.stamp_ns - *previous_stamp_ns_;
    const auto max_gap_ns = static_cast<DurationNs>(config_.max_scan_gap_s * 1e9);
    if (dt_ns <= 0 || dt_ns > max_gap_ns) {
      const bool continues_jump = jump_stamp_ns_ && scan.stamp_ns > *jump_stamp_ns_ &&
                                  scan.stamp_ns - *jump_stamp_ns_ <= max_gap_ns;
      if (!continues_jump) {
        ++counts_.time_jumps;
        jump_stamp_ns_ = scan.stamp_ns;
        return std::nullopt;
      }
      ++counts_.gaps_bridged;
      increment_ = Pose::Identity();
      increment_dt_s_ = 0;
      if (scan.gnss) {  // the vehicle moved in the gap: start again at the fix, as at the first scan
        filter_ = PoseFilter(config_.filter);
        previous_T_map_body_.reset();
        previous_stamp_ns_.reset();
      } else {  // no measurement of the gap: matching goes on from the pose before it
        previous_stamp_ns_ = *jump_stamp_ns_;
      }
    }
    jump_stamp_ns_.reset();
  }
  // 1. Range and the detector's boxes.
  counts_.points_in += scan.points.size();
  const double min_sq = config_.min_range_m * config_.min_range_m, max_sq = config_.max_range_m * config_.max_range_m;
  std::erase_if(scan.points, [&](const MapPoint& q) {
    const double r2 = double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z;
    const bool out = !(r2 >= min_sq && r2 <= max_sq);
    counts_.out_of_range += out ? 1 : 0;
    return out;
  });
  counts_.dynamic += remove_points_in_boxes(scan.points, scan.boxes, config_.dynamic);

  ScanOutput out;
  out.row.time_ns = scan.stamp_ns;
  const Pose T_sensor_base = T_base_sensor_.inverse();
  if (!filter_.initialised()) {
    // The first scan places the map: at its fix, or (no GNSS) at the origin.
    if (scan.gnss) {
      filter_.initialise(make_pose(scan.gnss->T_map_body), scan.gnss->covariance);
      out.gnss.accepted = true;
      ++counts_.gnss_accepted;
    } else {
      filter_.initialise(start_T_map_body_.value_or(Pose::Identity()), Matrix6d::Identity() * 1e-6);
      ++counts_.without_gnss;
    }
    out.row.source = scan.gnss ? PoseSource::kFused : PoseSource::kOdometryOnly;
  } else {
    // 2. NDT against the local map from the measured motion (GNSS/INS, else CAN), else constant velocity.
    const double dt_s = to_seconds(scan.stamp_ns - *previous_stamp_ns_);
    const Pose constant_velocity = increment_dt_s_ > 0 ? scaled(increment_, dt_s / increment_dt_s_) : Pose::Identity();
    const std::optional<Pose> wheel = scan.wheel ? std::optional(arc_of(*scan.wheel)) : std::nullopt;
    if (wheel) ++counts_.with_wheel_odometry;
    const Pose motion = scan.motion_hint ? *scan.motion_hint : wheel ? *wheel : constant_velocity;
    const Pose guess_body = *previous_T_map_body_ * motion;
    out.match = matcher_.align(scan.points, guess_body * T_base_sensor_,
                               /*coarse_first=*/!scan.motion_hint && !wheel);
    const Pose T_map_body_ndt = out.match.T_map_sensor * T_sensor_base;
    const Pose correction = guess_body.inverse() * T_map_body_ndt;
    out.matched = out.match.converged && correction.translation().norm() <= config_.max_match_correction_m &&
                  angle_of(correction) <= config_.max_match_correction_deg * kRadPerDeg;
    // 3. Predict with the odometry, update with the fix.
    Pose increment;
    Matrix6d q;
    if (out.matched) {
      ++counts_.matched;
      increment = previous_T_map_body_->inverse() * T_map_body_ndt;
      const double sigma = config_.odometry_sigma_m + config_.odometry_sigma_per_m * increment.translation().norm();
      q = diagonal(sigma, config_.odometry_sigma_deg * kRadPerDeg);
    } else {
      ++counts_.match_failed;
      increment = motion;
      q = diagonal(config_.matchless_sigma_m, config_.matchless_sigma_deg * kRadPerDeg);
    }
    if (wheel) {  // x, y, yaw: the variance-weighted mean of the two measurements of one increment
      const double yaw_sigma = config_.wheel_yaw_rate_sigma_deg_s * kRadPerDeg * dt_s;
      const std::array<std::pair<int, double>, 3> axes{
          {{0, std::max(config_.wheel_distance_sigma_fraction * std::abs(scan.wheel->distance_m), 1e-3)},
           {1, config_.wheel_lateral_sigma_m},
           {5, std::max(yaw_sigma, 1e-6)}}};
      Vector6d a = state_of(increment);
      const Vector6d b = state_of(*wheel);
      for (const auto& [i, sigma] : axes) {
        const double wa = 1.0 / q(i, i), wb = 1.0 / (sigma * sigma);
        a[i] = (wa * a[i] + wb * b[i]) / (wa + wb);
        q(i, i) = 1.0 / (wa + wb);
      }
      increment = pose_of(a);
    }
    filter_.predict(increment, q);
    increment_ = increment;  // the motion model follows the odometry, never a GNSS correction or reset
    increment_dt_s_ = dt_s;
    odometry_T_map_body_ = odometry_T_map_body_ * increment;
    if (scan.gnss) {
      const std::uint64_t resets = filter_.resets();
      const double inflation = std::max(1.0, config_.gnss_correlation_time_s / std::max(dt_s, 1e-3));
      out.gnss = filter_.update(make_pose(scan.gnss->T_map_body), scan.gnss->covariance * inflation, scan.stamp_ns);
      counts_.gnss_resets += filter_.resets() - resets;
      ++(out.gnss.accepted ? counts_.gnss_accepted : counts_.gnss_rejected);
      out.row.source = !out.gnss.accepted ? PoseSource::kGnssRejected
                       : out.matched      ? PoseSource::kFused
                                          : PoseSource::kGnssOnly;
    } else {
      ++counts_.without_gnss;
      out.row.source = PoseSource::kOdometryOnly;
    }
  }
  const Pose T_map_body = filter_.pose();
  if (!previous_T_map_body_) odometry_T_map_body_ = T_map_body;
  if (previous_T_map_body_) counts_.travelled_m += increment_.translation().norm();
  previous_T_map_body_ = T_map_body;
  previous_stamp_ns_ = scan.stamp_ns;
  out.row.fused = to_pose3d(T_map_body);
  out.row.odometry = to_pose3d(odometry_T_map_body_);
  if (scan.gnss) out.row.gnss = scan.gnss->T_map_body;

  // 4. Keyframes.
  if (keyframes_.offer(T_map_body)) {
    out.keyframe = true;
    out.map_points = scan.points.size();
    add_keyframe(scan.points, T_map_body * T_base_sensor_);
  }
  return out;
}

void MapBuilder::add_keyframe(const std::vector<MapPoint>& points, const Pose& T_map_sensor) {
  ++counts_.keyframes;
  if (config_.free_space.min_seen_through > 0) {  // what the map holds, against this scan, before it joins
    const RangeImage image(points, config_.range_image);
    const Pose T_sensor_map = T_map_sensor.inverse();
    const Eigen::Matrix3f R = T_sensor_map.linear().cast<float>();
    const Eigen::Vector3f origin = T_map_sensor.translation().cast<float>();  // T_sensor_map p = R (p - origin)
    // The ground plane under the body, in the sensor frame: z = -(mount height); points below the band are not asked.
    const float ground_z = static_cast<float>(-T_base_sensor_.translation().z() + config_.ground_band_m);
    const auto max_sq = static_cast<float>(config_.max_range_m * config_.max_range_m);
    tiles_.vote(T_map_sensor.translation().x(), T_map_sensor.translation().y(), config_.max_range_m,
                [&](float x, float y, float z) {
                  const Eigen::Vector3f d = Eigen::Vector3f(x, y, z) - origin;
                  if (d.squaredNorm() > max_sq) return FreeSpace::kUnknown;  // the tile is near, the voxel not
                  const Eigen::Vector3f q = R * d;
                  return q.z() < ground_z ? FreeSpace::kUnknown : image.classify(q.x(), q.y(), q.z());
                });
  }
  std::vector<MapPoint> in_map;
  in_map.reserve(points.size());
  const Eigen::Matrix3f R = T_map_sensor.linear().cast<float>();
  const Eigen::Vector3d t = T_map_sensor.translation();
  for (const MapPoint& p : points) {
    const Eigen::Vector3f q = R * Eigen::Vector3f(p.x, p.y, p.z);
    // Added in double: map coordinates reach kilometres, where float steps are ~0.1 mm.
    in_map.push_back({static_cast<float>(q.x() + t.x()), static_cast<float>(q.y() + t.y()),
                      static_cast<float>(q.z() + t.z()), p.intensity});
  }
  tiles_.add(in_map);
  local_map_.push_back(ScanMatcher::downsample(in_map, config_.matcher.target_voxel_m));
  while (local_map_.size() > config_.local_map_keyframes) local_map_.pop_front();
  std::vector<MapPoint> target;
  for (const auto& k : local_map_) target.insert(target.end(), k.begin(), k.end());
  matcher_.set_target(target);
}

std::optional<std::pair<Pose, double>> MapBuilder::last_sensor_motion() const {
  if (!(increment_dt_s_ > 0)) return std::nullopt;
  return std::pair{T_base_sensor_.inverse() * increment_ * T_base_sensor_, increment_dt_s_};
}

std::vector<Tile> MapBuilder::take_finished_tiles() {
  if (!previous_T_map_body_) return {};
  const Eigen::Vector3d p = previous_T_map_body_->translation();
  return tiles_.take_tiles_beyond(p.x(), p.y(), config_.finished_tile_distance_m);
}

std::vector<Tile> MapBuilder::take_all_tiles() { return tiles_.take_all(); }

MapBuildCounts MapBuilder::counts() const noexcept {
  MapBuildCounts c = counts_;
  c.seen_through_voxels = tiles_.seen_through_voxels();
  c.seen_through_points = tiles_.seen_through_points();
  return c;
}

}  // namespace cooptraj::hdmap
