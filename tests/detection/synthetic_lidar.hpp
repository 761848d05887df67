#pragma once
// A small ray caster for the detection tests and benchmark: a spinning LiDAR
// (VLP-32C beam layout by default) at the origin of the LiDAR frame sees
// oriented boxes standing on a ground surface z = ground(x, y). Only what a
// ray hits first is returned (visible faces only), with seeded range noise.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection::testing {

/// An object: an oriented box standing on `bottom_z_m` (LiDAR frame).
struct SceneBox {
  double center_x_m = 0, center_y_m = 0;
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;
  double yaw_rad = 0;
  double bottom_z_m = -1.9;
};

/// Ground height under (x, y) in the LiDAR frame [m].
using GroundFn = std::function<double(double, double)>;

/// Flat ground `height_m` below the sensor.
inline GroundFn flat_ground(double sensor_height_m) {
  return [h = sensor_height_m](double, double) { return -h; };
}

/// The beams and sampling of the simulated sensor.
struct ScanPattern {
  std::vector<double> elevations_deg;
  double azimuth_step_deg = 0.2;  ///< 600 rpm VLP-32C
  double max_range_m = 100.0;
  double range_noise_m = 0.02;    ///< sigma of the range noise
};

/// The VLP-32C's 32 beam elevations.
inline ScanPattern vlp32c_pattern() {
  ScanPattern p;
  p.elevations_deg = {-25.0,  -15.639, -11.31, -8.843, -7.254, -6.148, -5.333, -4.667, -4.0,  -3.667, -3.333,
                      -3.0,   -2.667,  -2.333, -2.0,   -1.667, -1.333, -1.0,   -0.667, -0.333, 0.0,    0.333,
                      0.667,  1.0,     1.333,  1.667,  2.333,  3.333,  4.667,  7.0,    10.333, 15.0};
  return p;
}

/// Ray / oriented-box intersection: the entry distance along unit `d`, or +inf.
inline double hit_box(const SceneBox& b, double dx, double dy, double dz) {
  const double c = std::cos(b.yaw_rad);
  const double s = std::sin(b.yaw_rad);
  // Ray origin (0,0,0) and direction in the box frame.
  const double ox = -(b.center_x_m * c + b.center_y_m * s);
  const double oy = -(-b.center_x_m * s + b.center_y_m * c);
  const double oz = -(b.bottom_z_m + b.height_m / 2);
  const double rx = dx * c + dy * s;
  const double ry = -dx * s + dy * c;
  const double rz = dz;
  double t0 = 0.0;
  double t1 = std::numeric_limits<double>::infinity();
  const double o[3] = {ox, oy, oz};
  const double r[3] = {rx, ry, rz};
  const double half[3] = {b.length_m / 2, b.width_m / 2, b.height_m / 2};
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(r[k]) < 1e-12) {
      if (std::fabs(o[k]) > half[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (-half[k] - o[k]) / r[k];
    double e = (half[k] - o[k]) / r[k];
    if (a > e) std::swap(a, e);
    t0 = std::max(t0, a);
    t1 = std::min(t1, e);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 0 ? t0 : std::numeric_limits<double>::infinity();
}

/// The first ground crossing along unit `d` before `t_max`, or +inf.
inline double hit_ground(const GroundFn& ground, double dx, double dy, double dz, double t_max) {
  auto below = [&](double t) { return t * dz <= ground(t * dx, t * dy); };
  double t_prev = 0.3;
  if (below(t_prev)) return std::numeric_limits<double>::infinity();  // the sensor is under the ground
  for (double t = t_prev; t < t_max;) {
    const double step = 0.05 + 0.02 * t;
    const double t_next = std::min(t + step, t_max);
    if (below(t_next)) {
      double lo = t;
      double hi = t_next;
      for (int i = 0; i < 20; ++i) {
        const double mid = (lo + hi) / 2;
        (below(mid) ? hi : lo) = mid;
      }
      return hi;
    }
    if (t_next >= t_max) break;
    t = t_next;
  }
  return std::numeric_limits<double>::infinity();
}

/// What a scan returns besides the cloud: per point, the index of the box it
/// hit, or -1 for the ground.
struct ScanTruth {
  std::vector<int> object;
};

/// One rotation of `pattern` over `boxes` on `ground`; noise seeded by `seed`.
/// `azimuth_min_deg` / `azimuth_max_deg` limit the rotation (counter-clockwise from +x).
inline lidar::PointCloud scan(const std::vector<SceneBox>& boxes, const GroundFn& ground, const ScanPattern& pattern,
                              std::uint32_t seed, ScanTruth* truth = nullptr, double azimuth_min_deg = -180.0,
                              double azimuth_max_deg = 180.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, pattern.range_noise_m);
  lidar::PointCloud cloud;
  cloud.stamp_ns = 1'700'000'000'000'000'000;
  if (truth != nullptr) truth->object.clear();
  const double deg = std::numbers::pi / 180.0;
  for (double az = azimuth_min_deg; az < azimuth_max_deg; az += pattern.azimuth_step_deg) {
    for (std::size_t ring = 0; ring < pattern.elevations_deg.size(); ++ring) {
      const double el = pattern.elevations_deg[ring] * deg;
      const double dx = std::cos(el) * std::cos(az * deg);
      const double dy = std::cos(el) * std::sin(az * deg);
      const double dz = std::sin(el);
      double best = pattern.max_range_m;
      int what = -2;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const double t = hit_box(boxes[b], dx, dy, dz);
        if (t < best) {
          best = t;
          what = static_cast<int>(b);
        }
      }
      if (ground) {
        const double tg = hit_ground(ground, dx, dy, dz, best);
        if (tg < best) {
          best = tg;
          what = -1;
        }
      }
      if (what == -2) continue;
      const double r = best + noise(rng);
      lidar::LidarPoint p;
      p.x_m = static_cast<float>(r * dx);
      p.y_m = static_cast<float>(r * dy);
      p.z_m = static_cast<float>(r * dz);
      p.distance_m = static_cast<float>(r);
      p.ring = static_cast<std::uint16_t>(ring);
      cloud.points.push_back(p);
      if (truth != nullptr) truth->object.push_back(what);
    }
  }
  return cloud;
}

/// The smaller angle between two headings modulo pi [rad, 0..pi/2].
inline double heading_error_mod_pi(double a, double b) {
  double d = std::fmod(std::fabs(a - b), std::numbers::pi);
  return std::min(d, std::numbers::pi - d);
}

}  // namespace cooptraj::detection::testing
