// Sanity checks on real recordings in ../shared/data (skipped with a message
// when absent): the KITTI object frame 000000 and its labelled pedestrian; the
// Autoware ground-segmentation test cloud (road surface kept out of clusters;
// a bird's-eye PNG is written into the build folder for a human to look at).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/detection/detector.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/metrics/kitti_detection.hpp"
#include "cooptraj/tracking/kitti.hpp"

namespace cooptraj::detection {
namespace {

std::filesystem::path shared(const std::filesystem::path& rel) {
  return std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / rel;
}

/// Draws a bird's-eye view (0.1 m per pixel, sensor at the centre, x up): ground
/// grey, clustered points coloured per cluster, other points white, boxes yellow.
void write_bev(const std::filesystem::path& path, const lidar::PointCloud& cloud, const Detector& d,
               const std::vector<DetectedBox>& boxes, double half_m) {
  const int px = static_cast<int>(2 * half_m * 10);
  cv::Mat img(px, px, CV_8UC3, cv::Scalar(0, 0, 0));
  auto to_px = [&](double x, double y) {
    return cv::Point(static_cast<int>((half_m - y) * 10), static_cast<int>((half_m - x) * 10));
  };
  auto put = [&](const lidar::LidarPoint& p, const cv::Vec3b& c) {
    const cv::Point q = to_px(p.x_m, p.y_m);
    if (q.x >= 0 && q.y >= 0 && q.x < px && q.y < px) img.at<cv::Vec3b>(q) = c;
  };
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.x_m) && std::isfinite(p.y_m)) put(p, {255, 255, 255});
  }
  for (const auto i : d.last_ground()) put(cloud.points[i], {90, 90, 90});
  for (std::size_t c = 0; c < d.last_clusters().size(); ++c) {
    const cv::Vec3b col(static_cast<unsigned char>(80 + (c * 67) % 176), static_cast<unsigned char>(80 + (c * 131) % 176),
                        static_cast<unsigned char>(80 + (c * 29) % 176));
    for (const auto i : d.last_clusters()[c]) put(cloud.points[i], col);
  }
  for (const auto& b : boxes) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    std::vector<cv::Point> corners;
    for (const auto& [u, v] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}}) {
      const double x = b.center_x + u * b.length * c - v * b.width * s;
      const double y = b.center_y + u * b.length * s + v * b.width * c;
      corners.push_back(to_px(x, y));
    }
    cv::polylines(img, corners, true, cv::Scalar(0, 255, 255), 1);
  }
  cv::imwrite(path.string(), img);
}

/// A KITTI frame of ../shared/data: labels, calibration, scan (nullopt without the files).
struct KittiFrame {
  std::string name;
  std::vector<metrics::KittiObject> labels;
  tracking::kitti::Calibration calib;
  lidar::PointCloud cloud;
};

std::optional<KittiFrame> load_kitti_frame(const std::string& name) {
  const auto dir = shared("pointclouds/kitti_object");
  const auto label_file = dir / "label_2" / (name + ".txt");
  const auto calib_file = dir / "calib" / (name + ".txt");
  const auto bin = dir / "velodyne" / (name + ".bin");
  if (!std::filesystem::exists(label_file) || !std::filesystem::exists(calib_file) || !std::filesystem::exists(bin)) {
    return std::nullopt;
  }
  KittiFrame f;
  f.name = name;
  std::ifstream lf(label_file);
  metrics::KittiReadReport report;
  f.labels = metrics::parse_kitti_object_labels(lf, label_file.string(), report);
  std::ifstream cf(calib_file);
  auto calib = tracking::kitti::parse_calibration(cf);
  if (!calib) return std::nullopt;
  f.calib = *calib;
  f.cloud = lidar_io::read_kitti_bin_file(bin);
  return f;
}

/// The label's box in the Velodyne frame (centre, sizes, yaw).
tracking::Detection velo_box(const metrics::KittiObject& o, const tracking::kitti::Calibration& calib) {
  return tracking::kitti::to_vehicle({o.x, o.y, o.z, o.h, o.w, o.l, o.rotation_y}, calib);
}

TEST(RealData, FindsTheKittiPedestrianAsAPedestrianSizedBox) {
  const auto frame = load_kitti_frame("000000");
  if (!frame) GTEST_SKIP() << "KITTI frame 000000 not found under " << shared("pointclouds/kitti_object");
  ASSERT_EQ(frame->labels.size(), 1U);
  ASSERT_EQ(frame->labels[0].type, "Pedestrian");
  const auto label = velo_box(frame->labels[0], frame->calib);
  const Eigen::Vector3d truth(label.x, label.y, label.z);
  ASSERT_NEAR(truth.x(), 8.7, 0.5) << "label conversion";

  const auto& cloud = frame->cloud;
  DetectorConfig config;
  config.ground.sensor_height_m = 1.73;  // KITTI's HDL-64E on the roof
  Detector d(config);
  const auto r = d.detect(cloud);
  write_bev(std::filesystem::path(COOPTRAJ_BINARY_DIR) / "detection_kitti_000000_bev.png", cloud, d, r.boxes, 40.0);
  const DetectedBox* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& b : r.boxes) {
    const double dist = std::hypot(b.center_x - truth.x(), b.center_y - truth.y());
    if (dist < best_d) {
      best_d = dist;
      best = &b;
    }
  }
  ASSERT_NE(best, nullptr);
  std::cout << "[ kitti    ] " << r.boxes.size() << " boxes; nearest to the pedestrian (" << truth.x() << ", "
            << truth.y() << ", " << truth.z() << "): " << to_string(best->class_label) << " at (" << best->center_x
            << ", " << best->center_y << ", " << best->center_z << ") " << best->length << " x " << best->width << " x "
            << best->height << " m, " << best->point_count << " points, score " << best->score << "\n";
  EXPECT_LT(best_d, 0.5);
  EXPECT_EQ(best->class_label, ObjectClass::kPedestrian);
  EXPECT_LE(best->length, 1.2);
  EXPECT_LE(best->width, 1.0);
  EXPECT_NEAR(best->height, label.height, 0.35);  // label height 1.89 m
}

TEST(RealData, KeepsTheRoadSurfaceOfTheAutowareCloudOutOfClusters) {
  const auto pcd = shared("pointclouds/autoware_ground_segmentation_test.pcd");
  if (!std::filesystem::exists(pcd)) GTEST_SKIP() << "not found: " << pcd;
  const auto cloud = lidar_io::read_pcd_file(pcd);
  Detector d(DetectorConfig{});
  const auto r = d.detect(cloud);
  write_bev(std::filesystem::path(COOPTRAJ_BINARY_DIR) / "detection_autoware_ground_bev.png", cloud, d, r.boxes, 40.0);

  // Reference road surface, independent of the detector: points within 0.1 m
  // of the lowest point of their 1 m cell's 3 x 3 neighbourhood, up to 30 m,
  // where that neighbourhood is not a raised platform (its lowest point within
  // 0.5 m of the lowest point of the 9 x 9 m around it).
  std::map<std::pair<int, int>, float> cell_min;
  auto cell = [](const lidar::LidarPoint& p) {
    return std::pair{static_cast<int>(std::floor(p.x_m)), static_cast<int>(std::floor(p.y_m))};
  };
  auto usable = [](const lidar::LidarPoint& p) {
    const double rr = std::hypot(p.x_m, p.y_m);
    return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && rr > 3.0 && rr < 30.0;
  };
  for (const auto& p : cloud.points) {
    if (!usable(p)) continue;
    auto [it, fresh] = cell_min.emplace(cell(p), p.z_m);
    if (!fresh) it->second = std::min(it->second, p.z_m);
  }
  std::vector<char> clustered(cloud.points.size(), 0);
  for (const auto& c : d.last_clusters()) {
    for (const auto i : c) clustered[i] = 1;
  }
  std::size_t surface = 0, surface_clustered = 0, surface_any = 0, surface_any_clustered = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    if (!usable(p)) continue;
    const auto [cx, cy] = cell(p);
    auto lowest = [&](int radius) {
      float lo = std::numeric_limits<float>::infinity();
      for (int dx = -radius; dx <= radius; ++dx) {
        for (int dy = -radius; dy <= radius; ++dy) {
          const auto it = cell_min.find({cx + dx, cy + dy});
          if (it != cell_min.end()) lo = std::min(lo, it->second);
        }
      }
      return lo;
    };
    const float lo = lowest(1);
    if (p.z_m - lo > 0.1F) continue;
    ++surface_any;
    surface_any_clustered += clustered[i];
    if (lo - lowest(4) > 0.5F) continue;
    ++surface;
    surface_clustered += clustered[i];
  }
  const double fraction = static_cast<double>(surface_clustered) / static_cast<double>(surface);
  std::cout << "[ autoware ] " << r.counters.points_in << " points, " << r.counters.points_ground << " ground, "
            << r.counters.points_obstacle << " obstacle, " << r.boxes.size() << " boxes; road-surface points in clusters: "
            << surface_clustered << " of " << surface << " (" << 100.0 * fraction << " %); with raised platforms: "
            << surface_any_clustered << " of " << surface_any << "\n";
  ASSERT_GT(surface, 5000U);
  EXPECT_LT(fraction, 0.02);
  EXPECT_GT(r.counters.points_ground, r.counters.points_obstacle);
  EXPECT_FALSE(r.boxes.empty());
}

const char* const kKittiDevFrames[] = {"000000", "000003", "000004", "000005", "000006", "000007", "000008", "000009",
                                       "000010", "000011", "000012", "000013", "000014", "000015", "000016"};

// The detector with its defaults on every KITTI dev frame, scored by the
// evaluator of `detect-eval --kitti`. The floors sit below what the detector
// reaches (README); they catch a regression, they are not the goals.
TEST(RealData, DetectsTheVehiclesOfTheKittiDevFrames) {
  std::vector<metrics::KittiDetectionFrame> frames;
  Detector d(DetectorConfig{});
  for (const char* name : kKittiDevFrames) {
    auto f = load_kitti_frame(name);
    if (!f) GTEST_SKIP() << "KITTI frame " << name << " not found under " << shared("pointclouds/kitti_object");
    metrics::KittiDetectionFrame k;
    k.name = name;
    k.labels = f->labels;
    k.calib = f->calib;
    for (const auto& p : f->cloud.points) k.points.emplace_back(p.x_m, p.y_m, p.z_m);
    for (const auto& b : d.detect(f->cloud).boxes) {
      metrics::DetectionSample s;
      s.x_m = b.center_x;
      s.y_m = b.center_y;
      s.z_m = b.center_z;
      s.length_m = b.length;
      s.width_m = b.width;
      s.height_m = b.height;
      s.yaw_rad = b.yaw;
      s.score = b.score;
      s.label = to_string(b.class_label);
      k.detections.push_back(s);
    }
    frames.push_back(std::move(k));
  }
  const auto r = metrics::evaluate_kitti_detections(frames, metrics::KittiDetectionEvalConfig{});
  ASSERT_TRUE(r) << r.status().message();
  for (const auto& g : r->groups) {
    std::cout << "[ kitti    ] " << g.name << ": " << g.labels << " labels, recall " << g.by_iou[0].recall
              << " precision " << g.by_iou[0].precision << " AP40 " << g.by_iou[0].ap40 << " at BEV IoU 0.5; loose recall "
              << g.loose_recall << ", median centre error " << g.median_centre_error_m << " m\n";
  }
  const auto& v = r->groups[0];
  ASSERT_EQ(v.name, "vehicles");
  EXPECT_EQ(v.labels, 21U);
  // Floors one label below what the defaults reach (0.810 / 0.548 / 0.952;
  // pedestrians and cyclists 0.500, loose 0.750): a change that loses
  // vehicles or people on real scans fails here.
  EXPECT_GE(v.by_iou[0].recall, 0.76);
  EXPECT_GE(v.by_iou[0].precision, 0.51);
  EXPECT_GE(v.loose_recall, 0.9);
  EXPECT_LE(v.median_centre_error_m, 0.3);
  const auto& p = r->groups[1];
  EXPECT_EQ(p.labels, 12U);
  EXPECT_GE(p.by_iou[0].recall, 0.4);
  EXPECT_GE(p.loose_recall, 0.66);  // the two people side by side in 000015 are two pedestrians
}

// Ground segmentation keeps the objects: of the points more than 0.2 m above
// the foot of a labelled box, at least 99 % stay out of the ground. The foot
// is the box's bottom, or the road around the box where that lies higher (the
// 5th percentile of the returns within 3 m outside its footprint): a label
// whose bottom lies below the road (000016's truck: 0.4 m) would count the
// road under it as the object's. Both are printed; against the bottom alone
// at least 98.5 %.
TEST(RealData, GroundSegmentationKeepsThePointsOfTheKittiObjects) {
  std::size_t inside = 0, ground = 0, inside_road = 0, ground_road = 0;
  Detector d(DetectorConfig{});
  std::vector<double> around;
  for (const char* name : kKittiDevFrames) {
    auto f = load_kitti_frame(name);
    if (!f) GTEST_SKIP() << "KITTI frame " << name << " not found under " << shared("pointclouds/kitti_object");
    (void)d.detect(f->cloud);
    std::vector<char> is_ground(f->cloud.points.size(), 0);
    for (const auto i : d.last_ground()) is_ground[i] = 1;
    for (const auto& o : f->labels) {
      if (o.type == "DontCare") continue;
      const auto b = velo_box(o, f->calib);
      const double c = std::cos(b.yaw), s = std::sin(b.yaw);
      const double bottom = b.z - 0.5 * b.height;
      around.clear();
      for (const auto& q : f->cloud.points) {
        const double du = std::abs(c * (q.x_m - b.x) + s * (q.y_m - b.y));
        const double dv = std::abs(-s * (q.x_m - b.x) + c * (q.y_m - b.y));
        const bool in_footprint = du <= 0.5 * b.length && dv <= 0.5 * b.width;
        if (!in_footprint && du <= 0.5 * b.length + 3 && dv <= 0.5 * b.width + 3) around.push_back(q.z_m);
      }
      double road = bottom;
      if (around.size() >= 20) {
        const auto p5 = around.begin() + static_cast<std::ptrdiff_t>(0.05 * static_cast<double>(around.size() - 1));
        std::nth_element(around.begin(), p5, around.end());
        road = std::max(bottom, *p5);
      }
      for (std::size_t i = 0; i < f->cloud.points.size(); ++i) {
        const auto& q = f->cloud.points[i];
        const double dx = q.x_m - b.x, dy = q.y_m - b.y;
        if (std::abs(c * dx + s * dy) > 0.5 * b.length || std::abs(-s * dx + c * dy) > 0.5 * b.width) continue;
        if (q.z_m > b.z + 0.5 * b.height) continue;
        if (q.z_m >= bottom + 0.2) {
          ++inside;
          ground += is_ground[i];
        }
        if (q.z_m >= road + 0.2) {
          ++inside_road;
          ground_road += is_ground[i];
        }
      }
    }
  }
  ASSERT_GT(inside, 20000U);
  ASSERT_GT(inside_road, 20000U);
  const double kept = 1.0 - static_cast<double>(ground) / static_cast<double>(inside);
  const double kept_road = 1.0 - static_cast<double>(ground_road) / static_cast<double>(inside_road);
  std::cout << "[ kitti    ] " << inside << " points inside labelled boxes (0.2 m above their bottom), " << 100 * kept
            << " % kept out of the ground; " << inside_road << " 0.2 m above the box's foot (its bottom or the road "
            << "around it), " << 100 * kept_road << " % kept\n";
  EXPECT_GE(kept, 0.985);
  EXPECT_GE(kept_road, 0.99);
}

}  // namespace
}  // namespace cooptraj::detection
