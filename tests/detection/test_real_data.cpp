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
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/detection/detector.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"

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

/// The KITTI label's box centre in the velodyne frame: location (bottom centre,
/// rectified camera) -> camera -> velodyne with calib's R0_rect and Tr_velo_to_cam.
Eigen::Vector3d kitti_label_center_velo(const std::filesystem::path& calib, const std::vector<double>& label) {
  std::ifstream in(calib);
  std::string line;
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d tr = Eigen::Matrix4d::Identity();
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "R0_rect:") {
      for (int i = 0; i < 9; ++i) ss >> r0(i / 3, i % 3);
    } else if (key == "Tr_velo_to_cam:") {
      for (int i = 0; i < 12; ++i) ss >> tr(i / 4, i % 4);
    }
  }
  const double h = label[0];
  const Eigen::Vector3d loc(label[3], label[4] - h / 2, label[5]);  // centre (camera y points down)
  const Eigen::Vector3d cam = r0.inverse() * loc;
  const Eigen::Vector4d velo = tr.inverse() * Eigen::Vector4d(cam.x(), cam.y(), cam.z(), 1.0);
  return velo.head<3>();
}

TEST(RealData, FindsTheKittiPedestrianAsAPedestrianSizedBox) {
  const auto bin = shared("pointclouds/kitti_object/velodyne/000000.bin");
  const auto label_file = shared("pointclouds/kitti_object/label_2/000000.txt");
  const auto calib = shared("pointclouds/kitti_object/calib/000000.txt");
  if (!std::filesystem::exists(bin) || !std::filesystem::exists(label_file) || !std::filesystem::exists(calib)) {
    GTEST_SKIP() << "KITTI frame not found under " << shared("pointclouds/kitti_object");
  }
  // Label: type trunc occ alpha x1 y1 x2 y2 h w l x y z rot_y.
  std::ifstream lf(label_file);
  std::string type;
  std::vector<double> v(14);
  lf >> type;
  for (auto& x : v) lf >> x;
  ASSERT_EQ(type, "Pedestrian");
  const Eigen::Vector3d truth = kitti_label_center_velo(calib, {v[7], v[8], v[9], v[10], v[11], v[12]});
  ASSERT_NEAR(truth.x(), 8.7, 0.5) << "label conversion";

  const auto cloud = lidar_io::read_kitti_bin_file(bin);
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
  EXPECT_NEAR(best->height, v[7], 0.35);  // label height 1.89 m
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

}  // namespace
}  // namespace cooptraj::detection
