// Detection benchmarks: the full pipeline (ROI, ground, clustering, box
// fitting) per rotation.
//
// Cases (stable names, read by cooptraj_bench_summary; one item = one rotation, in ms):
//   detect_rotation_vlp32c                               the real VLP-32C sample, grid clustering
//   detect_rotation_vlp32c__baseline_pcl_euclidean       the same rotation, pcl::EuclideanClusterExtraction
//   detect_rotation_synthetic_dense                      a ray-cast full VLP-32C rotation of a street
//   detect_rotation_synthetic_dense__baseline_pcl_euclidean
//   detect_frame_kitti_hdl64e                            the real KITTI HDL-64E dev frames (~120k points), in turn
//   detect_frame_kitti_hdl64e__baseline_pcl_euclidean
//
// Input: the largest rotation decoded by the project's decoder from
// ../shared/data/lidar/vlp32c_nebula/nebula_vlp32c_converted.pcap (the sensor's
// FOV is the front half, so a rotation holds about 26k points); the case is
// skipped with an error when the file is absent. The synthetic rotation is
// 1800 azimuths x 32 beams over buildings, cars, trucks and pedestrians.
//
// Counters: points, obstacle points, boxes; on the synthetic scene `recall`
// (objects with >= 20 visible points whose centre a box of a vehicle /
// pedestrian class matches within 1.5 m); on the real rotation `match_other`
// (the share of the other backend's classified boxes this one also finds,
// within 1.5 m) since there are no labels; on the KITTI frames only points and
// boxes (their accuracy is `edge_agent detect-eval --kitti`'s, see README).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include "cooptraj/detection/detector.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "synthetic_lidar.hpp"

namespace {

using namespace cooptraj;
using namespace cooptraj::detection;

/// The largest rotation of the real VLP-32C capture; nullopt without the file.
const std::optional<lidar::PointCloud>& real_rotation() {
  static const std::optional<lidar::PointCloud> cloud = []() -> std::optional<lidar::PointCloud> {
    const auto path = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "lidar/vlp32c_nebula/nebula_vlp32c_converted.pcap";
    if (!std::filesystem::exists(path)) return std::nullopt;
    lidar_io::PcapPacketSource source(path, lidar_io::PcapSourceConfig{});
    lidar::DecoderConfig dc;
    dc.model = lidar::VelodyneModel::kVlp32c;
    lidar::VelodyneDecoder decoder(dc, lidar::default_calibration(lidar::VelodyneModel::kVlp32c));
    lidar::AssemblerConfig ac;
    ac.cut_angle_deg = 180.0;  // the sensor sends the front half (270 -> 90 deg): cut behind it
    lidar::RotationAssembler assembler(ac);
    std::vector<lidar::LidarPoint> points;
    std::vector<lidar::Rotation> done;
    while (!source.finished()) {
      auto p = source.next();
      if (!p) continue;
      points.clear();
      (void)decoder.decode(p->bytes, p->stamp_ns, points);
      assembler.add(points, done);
    }
    if (auto last = assembler.flush()) done.push_back(std::move(*last));
    const lidar::Rotation* best = nullptr;
    for (const auto& r : done) {
      if (best == nullptr || r.cloud.points.size() > best->cloud.points.size()) best = &r;
    }
    if (best == nullptr) return std::nullopt;
    return best->cloud;
  }();
  return cloud;
}

/// The KITTI object frames of ../shared/data (empty without them).
const std::vector<lidar::PointCloud>& kitti_frames() {
  static const std::vector<lidar::PointCloud> frames = [] {
    std::vector<lidar::PointCloud> out;
    const auto dir = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "pointclouds/kitti_object/velodyne";
    if (!std::filesystem::is_directory(dir)) return out;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() == ".bin") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back(lidar_io::read_kitti_bin_file(f));
    return out;
  }();
  return frames;
}

/// A synthetic street: building rows, parked and moving vehicles, pedestrians.
struct SyntheticScene {
  lidar::PointCloud cloud;
  std::vector<testing::SceneBox> objects;  ///< the ones to detect (vehicles, pedestrians)
  std::vector<std::size_t> visible;        ///< visible points per object
};

const SyntheticScene& synthetic_scene() {
  static const SyntheticScene scene = [] {
    SyntheticScene s;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<testing::SceneBox> boxes{
        {0.0, 22.0, 120.0, 1.0, 10.0, 0.0, -1.9}, {0.0, -22.0, 120.0, 1.0, 10.0, 0.0, -1.9},
        {62.0, 0.0, 1.0, 44.0, 10.0, 0.0, -1.9},  {-62.0, 0.0, 1.0, 44.0, 10.0, 0.0, -1.9}};
    auto overlaps = [&](const testing::SceneBox& b) {
      for (const auto& o : s.objects) {
        if (std::hypot(o.center_x_m - b.center_x_m, o.center_y_m - b.center_y_m) <
            0.5 * (o.length_m + b.length_m) + 1.0)
          return true;
      }
      return std::hypot(b.center_x_m, b.center_y_m) < 5.0;
    };
    auto place = [&](double length, double width, double height, double y_lo, double y_hi, double yaw_spread,
                     int count) {
      for (int placed = 0, tries = 0; placed < count && tries < 1000; ++tries) {
        testing::SceneBox b{-55.0 + 110.0 * u(rng), y_lo + (y_hi - y_lo) * u(rng), length, width, height,
                            (u(rng) - 0.5) * yaw_spread, -1.9};
        if (overlaps(b)) continue;
        s.objects.push_back(b);
        ++placed;
      }
    };
    place(4.5, 1.8, 1.5, -10.0, 10.0, 0.3, 22);  // cars in the lanes
    place(10.0, 2.5, 3.2, -9.0, 9.0, 0.1, 3);    // trucks
    place(0.5, 0.5, 1.75, -20.0, -13.0, 3.0, 5);  // pedestrians on the sidewalks
    place(0.5, 0.5, 1.75, 13.0, 20.0, 3.0, 5);
    boxes.insert(boxes.end(), s.objects.begin(), s.objects.end());
    testing::ScanTruth truth;
    s.cloud = testing::scan(boxes, testing::flat_ground(1.9), testing::vlp32c_pattern(), 7, &truth);
    s.visible.assign(s.objects.size(), 0);
    for (const int o : truth.object) {
      if (o >= 4) ++s.visible[static_cast<std::size_t>(o - 4)];
    }
    return s;
  }();
  return scene;
}

bool matches(const DetectedBox& b, double x, double y) {
  return b.class_label != ObjectClass::kUnknown && std::hypot(b.center_x - x, b.center_y - y) < 1.5;
}

double synthetic_recall(const std::vector<DetectedBox>& boxes) {
  const auto& s = synthetic_scene();
  std::size_t n = 0, found = 0;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    if (s.visible[i] < 20) continue;
    ++n;
    for (const auto& b : boxes) {
      if (matches(b, s.objects[i].center_x_m, s.objects[i].center_y_m)) {
        ++found;
        break;
      }
    }
  }
  return n == 0 ? 0.0 : static_cast<double>(found) / static_cast<double>(n);
}

/// Share of `reference`'s classified boxes that `boxes` also holds.
double match_share(const std::vector<DetectedBox>& boxes, const std::vector<DetectedBox>& reference) {
  std::size_t n = 0, found = 0;
  for (const auto& r : reference) {
    if (r.class_label == ObjectClass::kUnknown) continue;
    ++n;
    for (const auto& b : boxes) {
      if (matches(b, r.center_x, r.center_y)) {
        ++found;
        break;
      }
    }
  }
  return n == 0 ? 1.0 : static_cast<double>(found) / static_cast<double>(n);
}

/// The settings of each input: the synthetic car-roof sensor is 1.9 m up; the
/// nebula VLP-32C test capture is a sensor about 0.3 m above a floor (its
/// lowest dense level is at z = -0.3 m), not on a vehicle.
DetectorConfig config_for(ClusterBackend backend, bool synthetic) {
  DetectorConfig c;
  c.cluster.backend = backend;
  if (!synthetic) {
    c.ground.sensor_height_m = 0.3;
    c.roi.remove_self_vehicle = false;
  }
  return c;
}

DetectionResult run_once(const lidar::PointCloud& cloud, ClusterBackend backend, bool synthetic) {
  Detector d(config_for(backend, synthetic));
  return d.detect(cloud);
}

void run(benchmark::State& state, const lidar::PointCloud& cloud, ClusterBackend backend, bool synthetic) {
  Detector detector(config_for(backend, synthetic));
  DetectionResult result;
  for (auto _ : state) {
    result = detector.detect(cloud);
    benchmark::DoNotOptimize(result.boxes.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["points"] = static_cast<double>(cloud.points.size());
  state.counters["obstacle_points"] = static_cast<double>(result.counters.points_obstacle);
  state.counters["boxes"] = static_cast<double>(result.boxes.size());
  if (synthetic) {
    state.counters["recall"] = synthetic_recall(result.boxes);
  } else {
    const auto other = run_once(
        cloud, backend == ClusterBackend::kGrid ? ClusterBackend::kPclEuclidean : ClusterBackend::kGrid, false);
    state.counters["match_other"] = match_share(result.boxes, other.boxes);
  }
}

void detect_rotation_vlp32c(benchmark::State& state) {
  const auto& cloud = real_rotation();
  if (!cloud) {
    state.SkipWithError("VLP-32C sample not found under ../shared/data/lidar/vlp32c_nebula");
    return;
  }
  run(state, *cloud, ClusterBackend::kGrid, false);
}

void detect_rotation_vlp32c__baseline_pcl_euclidean(benchmark::State& state) {
  const auto& cloud = real_rotation();
  if (!cloud) {
    state.SkipWithError("VLP-32C sample not found under ../shared/data/lidar/vlp32c_nebula");
    return;
  }
  run(state, *cloud, ClusterBackend::kPclEuclidean, false);
}

void detect_rotation_synthetic_dense(benchmark::State& state) {
  run(state, synthetic_scene().cloud, ClusterBackend::kGrid, true);
}

void detect_rotation_synthetic_dense__baseline_pcl_euclidean(benchmark::State& state) {
  run(state, synthetic_scene().cloud, ClusterBackend::kPclEuclidean, true);
}

/// One KITTI frame per iteration, the frames in turn, with the default settings.
void run_kitti(benchmark::State& state, ClusterBackend backend) {
  const auto& frames = kitti_frames();
  if (frames.empty()) {
    state.SkipWithError("KITTI frames not found under ../shared/data/pointclouds/kitti_object/velodyne");
    return;
  }
  DetectorConfig config;
  config.cluster.backend = backend;
  Detector detector(config);
  std::size_t k = 0, points = 0, boxes = 0;
  for (auto _ : state) {
    const auto& cloud = frames[k++ % frames.size()];
    const DetectionResult result = detector.detect(cloud);
    benchmark::DoNotOptimize(result.boxes.data());
    points += cloud.points.size();
    boxes += result.boxes.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  const auto n = static_cast<double>(std::max<std::size_t>(1, k));
  state.counters["points"] = static_cast<double>(points) / n;
  state.counters["boxes"] = static_cast<double>(boxes) / n;
}

void detect_frame_kitti_hdl64e(benchmark::State& state) { run_kitti(state, ClusterBackend::kGrid); }

void detect_frame_kitti_hdl64e__baseline_pcl_euclidean(benchmark::State& state) {
  run_kitti(state, ClusterBackend::kPclEuclidean);
}

}  // namespace

BENCHMARK(detect_frame_kitti_hdl64e)->Unit(benchmark::kMillisecond);
BENCHMARK(detect_frame_kitti_hdl64e__baseline_pcl_euclidean)->Unit(benchmark::kMillisecond);
BENCHMARK(detect_rotation_vlp32c)->Unit(benchmark::kMillisecond);
BENCHMARK(detect_rotation_vlp32c__baseline_pcl_euclidean)->Unit(benchmark::kMillisecond);
BENCHMARK(detect_rotation_synthetic_dense)->Unit(benchmark::kMillisecond);
BENCHMARK(detect_rotation_synthetic_dense__baseline_pcl_euclidean)->Unit(benchmark::kMillisecond);
