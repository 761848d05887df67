// LiDAR simulator benchmarks.
//
// Cases (stable names; one item = one VLP-32C rotation = 100 ms of packets at
// 600 rpm, ~151 packets, 57,900 laser shots, in ms):
//   simulate_rotation_freeway              a freeway scene: 8 lanes, 60 vehicles
//                                          (10 % trucks) and 100 clutter boxes
//                                          (median barrier, posts, signs, trees)
//                                          within 200 m; the lidar drives at 30 m/s
//   simulate_rotation_freeway_coarse_index the same with 90 deg index buckets: each
//                                          ray walks a quarter of the scene (shows
//                                          what the azimuth index saves)
// Counters: returns and box tests per shot (index efficiency).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/sim/lidar_sim.hpp"

namespace {

using namespace cooptraj;
using namespace cooptraj::sim;

constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;
constexpr DurationNs kRotationNs = 100'000'000;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

SceneBox box(ObjectId id, double x, double y, double yaw, double l, double w, double h, Surface s) {
  SceneBox b;
  b.id = id;
  b.centre_m = Eigen::Vector3d(x, y, 0.5 * h);
  b.yaw_rad = yaw;
  b.length_m = l;
  b.width_m = w;
  b.height_m = h;
  b.surface = s;
  b.is_vehicle = id < kClutterIdBase;
  return b;
}

/// Freeway along x: lanes 3.7 m wide at y = +-1.85 .. +-12.95, eastbound y < 0.
SceneSnapshot freeway(TimestampNs t_ns) {
  std::mt19937_64 rng(2026);
  SceneSnapshot s;
  s.time_ns = t_ns;
  s.boxes.push_back(box(1, 0.0, -5.55, 0.0, 4.5, 1.8, 1.5, Surface::kPaint));  // the agent
  for (ObjectId id = 2; id < 62; ++id) {
    const int lane = static_cast<int>(rng() % 8);  // 0..3 eastbound, 4..7 westbound
    const bool east = lane < 4;
    const double y = east ? -(1.85 + 3.7 * lane) : 1.85 + 3.7 * (lane - 4);
    double x = uniform(rng, -190.0, 190.0);
    if (std::fabs(x) < 8.0 && std::fabs(y + 5.55) < 2.0) x += 16.0;  // not on the agent
    const bool truck = rng() % 10 == 0;
    SceneBox b = truck ? box(id, x, y, east ? 0.0 : std::numbers::pi, 16.0, 2.5, 4.0, Surface::kMetal)
                       : box(id, x, y, east ? 0.0 : std::numbers::pi, 4.5, 1.8, 1.5, Surface::kPaint);
    b.velocity_mps = Eigen::Vector3d(east ? uniform(rng, 25, 35) : -uniform(rng, 25, 35), 0.0, 0.0);
    s.boxes.push_back(b);
  }
  ObjectId c = kClutterIdBase;
  for (int i = 0; i < 40; ++i)
    s.boxes.push_back(box(c++, -195.0 + 10.0 * i, 0.0, 0.0, 9.8, 0.5, 0.9, Surface::kConcrete));
  for (int i = 0; i < 30; ++i) {
    const double side = i % 2 == 0 ? 1.0 : -1.0;
    s.boxes.push_back(box(c++, -190.0 + 13.0 * i, side * 16.5, 0.0, 0.2, 0.2, 3.0, Surface::kMetal));
  }
  for (int i = 0; i < 5; ++i)
    s.boxes.push_back(box(c++, -150.0 + 75.0 * i, -17.0, 0.0, 0.1, 3.0, 2.0, Surface::kPlate));
  for (int i = 0; i < 25; ++i) {
    const double side = i % 2 == 0 ? 1.0 : -1.0;
    s.boxes.push_back(box(c++, uniform(rng, -190.0, 190.0), side * uniform(rng, 22.0, 40.0), 0.0, 3.0, 3.0, 6.0,
                          Surface::kVegetation));
  }
  return s;
}

void run(benchmark::State& state, double bucket_deg) {
  LidarSimConfig config;
  config.index_bucket_deg = bucket_deg;
  LidarSimulator sim(config, lidar::default_calibration(lidar::VelodyneModel::kVlp32c), 1);
  SceneSnapshot scene = freeway(kT0);
  RigidMotion motion;
  motion.T_map_body.translation() = Eigen::Vector3d(0.0, -5.55, 1.9);
  motion.velocity_mps = Eigen::Vector3d(30.0, 0.0, 0.0);
  TimestampNs t = kT0;
  std::uint64_t returns = 0, rays = 0, box_tests = 0;
  for (auto _ : state) {
    // A fresh snapshot every 100 ms, as the traffic model hands it over.
    scene.time_ns = t;
    motion.time_ns = t;
    const RotationOutput out = sim.simulate(scene, motion, t, t + kRotationNs, 0, 1);
    benchmark::DoNotOptimize(out.packets.data());
    returns += out.stats.returns;
    rays += out.stats.rays;
    box_tests += out.stats.box_tests;
    t += kRotationNs;
  }
  state.counters["returns"] = benchmark::Counter(static_cast<double>(returns), benchmark::Counter::kAvgIterations);
  state.counters["box_tests_per_shot"] =
      static_cast<double>(box_tests) / static_cast<double>(std::max<std::uint64_t>(rays, 1));
}

void simulate_rotation_freeway(benchmark::State& state) { run(state, 0.5); }
void simulate_rotation_freeway_coarse_index(benchmark::State& state) { run(state, 90.0); }

}  // namespace

BENCHMARK(simulate_rotation_freeway)->Unit(benchmark::kMillisecond);
BENCHMARK(simulate_rotation_freeway_coarse_index)->Unit(benchmark::kMillisecond);
