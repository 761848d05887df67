// Fusion pipeline benchmarks: one tick of the fusion server's pure core.
//
// Cases (stable names, read by cooptraj_bench_summary; one item = one tick):
//   fusion_tick_100x50                        100 agents x 50 boxes: add 100 frames, tick (sync,
//                                             projection, motion from 2500 track hints, late
//                                             fusion with the uniform-grid index, keep higher)
//   fusion_tick_100x50__baseline_all_pairs    the same tick with all-pairs IoU candidate search
//   fusion_tick_100x50_weighted               the same tick with the covariance-weighted merge
//   fusion_tick_100x50_2threads               the grid tick with the per-agent conversion on 2 threads
//                                             (wall time; baseline: the same on one thread)
//
// Scene (drawn once from a fixed seed, before timing): 2500 vehicles on a
// 1 km x 1 km area moving at 5-30 m/s; 100 agents placed at random, each
// reporting its 50 nearest vehicles in its LiDAR frame with range-dependent
// noise; neighbouring agents share vehicles, so the fusion has real merges.
// Each iteration is a fresh 100 ms tick: the frames get new capture stamps
// (spread over 60 ms, as unsynchronised LiDARs are) and are copied in, as
// the DDS layer would hand them over. Counters (computed in the loop, same
// for a case and its baseline) show that both sides do the same work.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cooptraj/app/parallel.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/pipeline/pipeline.hpp"

namespace {

using cooptraj::DetectedBox;
using cooptraj::DetectionArray;
using cooptraj::kNsPerMs;
using cooptraj::TimestampNs;
using namespace cooptraj::pipeline;

constexpr std::uint64_t kSceneSeed = 0xf051'0100;
constexpr int kAgents = 100;
constexpr int kBoxesPerAgent = 50;
constexpr int kVehicles = 2500;
constexpr double kSide = 1000.0;  // [m]
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;

struct Scene {
  std::vector<DetectionArray> frames;  ///< one per agent, stamps relative to 0
  std::vector<TrackHint> hints;        ///< one per vehicle, at stamp 0
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    std::mt19937_64 rng(kSceneSeed);
    std::uniform_real_distribution<double> pos(0.0, kSide);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    struct Vehicle {
      double x, y, yaw, speed, length, width;
    };
    std::vector<Vehicle> vehicles;
    for (int i = 0; i < kVehicles; ++i) {
      vehicles.push_back({pos(rng), pos(rng), (unit(rng) * 2 - 1) * std::numbers::pi, 5 + 25 * unit(rng),
                          3.8 + 1.4 * unit(rng), 1.7 + 0.4 * unit(rng)});
      const Vehicle& v = vehicles.back();
      out.hints.push_back({v.x, v.y, v.speed * std::cos(v.yaw), v.speed * std::sin(v.yaw), 0});
    }
    for (int a = 0; a < kAgents; ++a) {
      DetectionArray f;
      f.header.agent_id = "agent" + std::to_string(a);
      f.header.sensor_stamp_ns = static_cast<TimestampNs>(unit(rng) * 60.0) * kNsPerMs;  // offset in the tick
      f.sensor_pose = {pos(rng), pos(rng), 1.8, 0.01 * gauss(rng), 0.01 * gauss(rng), (unit(rng) * 2 - 1) * 3.14};
      const cooptraj::Pose T_lidar_map = cooptraj::make_pose(f.sensor_pose).inverse();
      std::vector<std::pair<double, int>> by_range;
      for (int i = 0; i < kVehicles; ++i) {
        by_range.emplace_back(std::hypot(vehicles[i].x - f.sensor_pose.x, vehicles[i].y - f.sensor_pose.y), i);
      }
      std::partial_sort(by_range.begin(), by_range.begin() + kBoxesPerAgent, by_range.end());
      for (int k = 0; k < kBoxesPerAgent; ++k) {
        const Vehicle& v = vehicles[static_cast<std::size_t>(by_range[static_cast<std::size_t>(k)].second)];
        const double range = by_range[static_cast<std::size_t>(k)].first;
        const double sigma = 0.1 + 0.01 * range;
        DetectedBox m;
        m.center_x = v.x + sigma * gauss(rng);
        m.center_y = v.y + sigma * gauss(rng);
        m.center_z = 0.8;
        m.length = v.length;
        m.width = v.width;
        m.height = 1.5;
        m.yaw = v.yaw + 0.05 * gauss(rng);
        m.score = static_cast<float>(std::clamp(0.95 - 0.004 * range + 0.05 * gauss(rng), 0.05, 1.0));
        m.class_label = cooptraj::ObjectClass::kCar;
        m.position_covariance = {sigma * sigma, 0, 0, 0, sigma * sigma, 0, 0, 0, 0.04};
        f.boxes.push_back(cooptraj::transform_box(T_lidar_map, m));
      }
      out.frames.push_back(std::move(f));
    }
    return out;
  }();
  return s;
}

void run_ticks(benchmark::State& state, CandidateSearch search, MergeStrategy merge, std::size_t threads = 1) {
  const Scene& s = scene();
  PipelineConfig config;
  config.fusion.candidate_search = search;
  config.fusion.merge = merge;
  config.sync.latency_budget_ns = 100 * kNsPerMs;
  FusionPipeline pipeline(config);
  if (threads > 1) pipeline.set_parallel_for(cooptraj::app::ParallelFor(threads));
  std::vector<TrackHint> hints = s.hints;
  std::int64_t k = 0;
  double detections = 0;
  double merged = 0;
  double iou_evaluations = 0;
  double compensated = 0;
  for (auto _ : state) {
    const TimestampNs base = kT0 + k * 100 * kNsPerMs;  // frames of this tick: base .. base + 60 ms
    for (const DetectionArray& f : s.frames) {
      DetectionArray copy = f;
      copy.header.sensor_stamp_ns += base;
      const TimestampNs receive_ns = copy.header.sensor_stamp_ns + 30 * kNsPerMs;
      (void)pipeline.add(std::move(copy), receive_ns);
    }
    for (TrackHint& h : hints) h.stamp_ns = base - 100 * kNsPerMs + 50 * kNsPerMs;  // previous tick's instant
    // Tick at base + 160 ms: fusion instant base + 60 ms takes every frame of this round.
    TickResult r = pipeline.tick(base + 160 * kNsPerMs, hints);
    benchmark::DoNotOptimize(r.batch.detections.data());
    detections += static_cast<double>(r.batch.detections.size());
    merged += static_cast<double>(r.stats.fusion.boxes_merged);
    iou_evaluations += static_cast<double>(r.stats.fusion.iou_evaluations);
    compensated += static_cast<double>(r.stats.boxes_compensated);
    ++k;
  }
  const double n = static_cast<double>(std::max<std::int64_t>(k, 1));
  state.counters["detections"] = detections / n;
  state.counters["boxes_merged"] = merged / n;
  state.counters["iou_evaluations"] = iou_evaluations / n;
  state.counters["boxes_compensated"] = compensated / n;
  state.counters["frames_used"] = static_cast<double>(pipeline.totals().sync.frames_used) / n;
  state.SetItemsProcessed(k);
}

void fusion_tick_100x50(benchmark::State& state) {
  run_ticks(state, CandidateSearch::kGrid, MergeStrategy::kKeepHigherConfidence);
}
void fusion_tick_100x50_all_pairs(benchmark::State& state) {
  run_ticks(state, CandidateSearch::kAllPairs, MergeStrategy::kKeepHigherConfidence);
}
void fusion_tick_100x50_2threads(benchmark::State& state) {
  run_ticks(state, CandidateSearch::kGrid, MergeStrategy::kKeepHigherConfidence, 2);
}
void fusion_tick_100x50_weighted(benchmark::State& state) {
  run_ticks(state, CandidateSearch::kGrid, MergeStrategy::kCovarianceWeighted);
}

}  // namespace

BENCHMARK(fusion_tick_100x50)->Name("fusion_tick_100x50")->Unit(benchmark::kMillisecond);
BENCHMARK(fusion_tick_100x50_all_pairs)->Name("fusion_tick_100x50__baseline_all_pairs")->Unit(benchmark::kMillisecond);
BENCHMARK(fusion_tick_100x50_2threads)->Name("fusion_tick_100x50_2threads")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(fusion_tick_100x50)->Name("fusion_tick_100x50_2threads__baseline_one_thread")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(fusion_tick_100x50_weighted)->Name("fusion_tick_100x50_weighted")->Unit(benchmark::kMillisecond);
