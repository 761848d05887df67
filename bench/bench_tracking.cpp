// Tracker benchmarks.
//
//   tracker_kitti            one frame of the KITTI PointRCNN detections through the
//                            tracker (track-kitti configuration, Hungarian association);
//                            the time per op is the time per frame
//   tracker_kitti__baseline_greedy   the same tracker with greedy association
//   assignment_sparse/N      N tracks x N detections with realistic gating (each
//                            detection near ~1-2 tracks), component-split Hungarian
//   assignment_sparse__baseline_dense/N   the same matrices, one dense Hungarian solve
//
// The frame rate (frames/s, the issue's `tracker_kitti_fps`) is a rate, not a
// time per op, so it is also written as custom records into
// <build>/bench/extra/tracking.json (tracker_kitti_fps with its greedy baseline),
// frames per second of thread CPU time (one core).

#include <benchmark/benchmark.h>

#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

#include <nlohmann/json.hpp>

#include "cooptraj/common/assignment.hpp"
#include "cooptraj/tracking/kitti.hpp"
#include "cooptraj/tracking/tracker.hpp"

namespace {

using namespace cooptraj;
using namespace cooptraj::tracking;

/// Every KITTI sequence as vehicle-frame batches, loaded once.
const std::vector<std::vector<DetectionBatch>>& kitti_sequences() {
  static const std::vector<std::vector<DetectionBatch>> sequences = [] {
    std::vector<std::vector<DetectionBatch>> out;
    const std::filesystem::path dir = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "kitti_tracking";
    if (!std::filesystem::is_directory(dir / "pointrcnn_car")) return out;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir / "pointrcnn_car")) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& path : files) {
      std::ifstream cin(dir / "calib" / path.filename());
      Result<kitti::Calibration> calib = kitti::parse_calibration(cin);
      std::ifstream in(path);
      const kitti::PointRcnnFile file = kitti::parse_pointrcnn(in);
      if (!calib || file.detections.empty()) continue;
      int last = 0;
      for (const auto& d : file.detections) last = std::max(last, d.frame);
      std::vector<DetectionBatch> batches(static_cast<std::size_t>(last) + 1);
      for (std::size_t f = 0; f < batches.size(); ++f) {
        batches[f].stamp_ns = static_cast<TimestampNs>(f + 1) * 100 * kNsPerMs;
      }
      for (const auto& d : file.detections) {
        Detection det = kitti::to_vehicle(kitti::CameraBox{d.x, d.y, d.z, d.h, d.w, d.l, d.rotation_y}, *calib);
        det.score = static_cast<float>(1.0 / (1.0 + std::exp(-d.score)));
        det.object_class = ObjectClass::kCar;
        batches[static_cast<std::size_t>(d.frame)].detections.push_back(det);
      }
      out.push_back(std::move(batches));
    }
    return out;
  }();
  return sequences;
}

/// The track-kitti configuration (deploy/config/tracker_kitti.yaml).
TrackerConfig kitti_config() { return kitti::tuned_tracker_config(); }

/// CPU time of this thread [s]: the rate on one core, unaffected by other load on the machine.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::map<std::string, double>& fps_records() {
  static std::map<std::string, double> records;
  return records;
}

void write_fps_records() {
  const auto& r = fps_records();
  const auto ours = r.find("tracker_kitti_fps");
  const auto base = r.find("tracker_kitti_fps__greedy");
  nlohmann::ordered_json rec;
  rec["name"] = "tracker_kitti_fps";
  rec["value"] = ours != r.end() ? nlohmann::json(ours->second) : nlohmann::json(nullptr);
  rec["unit"] = "frames/s";
  rec["baseline"] = "greedy_association";
  rec["baseline_value"] = base != r.end() ? nlohmann::json(base->second) : nlohmann::json(nullptr);
  // The summary's ratio is the speed-up (> 1 when ours is faster); for a rate that is value / baseline.
  rec["ratio"] = ours != r.end() && base != r.end() ? nlohmann::json(ours->second / base->second)
                                                    : nlohmann::json(nullptr);
  std::error_code ec;
  std::filesystem::create_directories(COOPTRAJ_BENCH_EXTRA_DIR, ec);
  std::ofstream out(std::filesystem::path(COOPTRAJ_BENCH_EXTRA_DIR) / "tracking.json");
  out << nlohmann::ordered_json::array({rec}).dump(2) << "\n";
  if (!out) std::cerr << "bench_tracking: cannot write " << COOPTRAJ_BENCH_EXTRA_DIR << "/tracking.json\n";
}

void run_kitti(benchmark::State& state, AssociationSolver solver, const char* record) {
  const auto& sequences = kitti_sequences();
  if (sequences.empty()) {
    state.SkipWithError("KITTI detections not found under COOPTRAJ_SHARED_DATA_DIR/kitti_tracking");
    return;
  }
  TrackerConfig config = kitti_config();
  config.association_solver = solver;
  std::int64_t frames = 0;
  std::size_t tracks = 0;
  const double t0 = thread_cpu_seconds();
  for (auto _ : state) {
    for (const auto& seq : sequences) {
      Tracker tracker(config);
      for (const DetectionBatch& b : seq) {
        if (!tracker.update(b)) state.SkipWithError("tracker rejected a batch");
        tracks += tracker.tracks().size();
      }
      frames += static_cast<std::int64_t>(seq.size());
    }
  }
  const double seconds = thread_cpu_seconds() - t0;
  benchmark::DoNotOptimize(tracks);
  state.SetItemsProcessed(frames);  // one op = one frame
  state.counters["fps"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  if (seconds > 0 && frames > 0) {
    fps_records()[record] = static_cast<double>(frames) / seconds;
    write_fps_records();
  }
}

void tracker_kitti(benchmark::State& state) { run_kitti(state, AssociationSolver::kHungarian, "tracker_kitti_fps"); }
void tracker_kitti_greedy(benchmark::State& state) {
  run_kitti(state, AssociationSolver::kGreedy, "tracker_kitti_fps__greedy");
}

/// n x n costs where each detection is within the gate of ~1-2 tracks (like traffic).
std::vector<CostMatrix> sparse_matrices(std::size_t n) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> pos(0.0, 25.0 * static_cast<double>(n)), jitter(-1.5, 1.5);
  std::vector<CostMatrix> out;
  for (int k = 0; k < 16; ++k) {
    std::vector<double> tracks(n), dets(n);
    for (std::size_t i = 0; i < n; ++i) {
      tracks[i] = pos(rng);
      dets[i] = tracks[i] + jitter(rng);
    }
    CostMatrix m(n, n);
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t c = 0; c < n; ++c) {
        const double d = std::abs(tracks[r] - dets[c]);
        if (d <= 3.0) m.at(r, c) = d;
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

template <Assignment (*Solve)(const CostMatrix&)>
void assignment(benchmark::State& state) {
  const auto matrices = sparse_matrices(static_cast<std::size_t>(state.range(0)));
  std::size_t i = 0, pairs = 0;
  for (auto _ : state) {
    pairs += Solve(matrices[i++ % matrices.size()]).pairs;
  }
  benchmark::DoNotOptimize(pairs);
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(tracker_kitti)->Name("tracker_kitti")->Unit(benchmark::kMicrosecond);
BENCHMARK(tracker_kitti_greedy)->Name("tracker_kitti__baseline_greedy")->Unit(benchmark::kMicrosecond);
BENCHMARK(assignment<solve_assignment>)->Name("assignment_sparse")->Arg(10)->Arg(50)->Arg(200);
BENCHMARK(assignment<solve_assignment_dense>)->Name("assignment_sparse__baseline_dense")->Arg(10)->Arg(50)->Arg(200);
