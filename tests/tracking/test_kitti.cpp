#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cooptraj/tracking/kitti.hpp"

namespace cooptraj::tracking::kitti {
namespace {

const std::filesystem::path kKittiDir = std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "kitti_tracking";

constexpr const char* kCalib =
    "P2: 7.215377e+02 0.0 6.095593e+02 4.485728e+01 0.0 7.215377e+02 1.728540e+02 2.163791e-01 0.0 0.0 1.0 "
    "2.745884e-03\n"
    "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 7.402527e-03 "
    "4.351614e-03 9.999631e-01\n"
    "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 7.280733e-04 "
    "-9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 -2.717806e-01\n";

Calibration calib() {
  std::istringstream in(kCalib);
  Result<Calibration> c = parse_calibration(in);
  EXPECT_TRUE(c.is_ok()) << c.status().to_string();
  return *c;
}

TEST(Kitti, ParsesPointRcnnLine) {
  const auto d = parse_pointrcnn_line(
      "0,2,298.3125,165.1800,458.2292,293.4391,8.2981,1.9605,1.8137,4.7549,-4.5720,1.8435,13.5308,-2.1125,-1.7867");
  ASSERT_TRUE(d.is_ok()) << d.status().to_string();
  EXPECT_EQ(d->frame, 0);
  EXPECT_EQ(d->type, 2);
  EXPECT_DOUBLE_EQ(d->score, 8.2981);
  EXPECT_DOUBLE_EQ(d->l, 4.7549);
  EXPECT_DOUBLE_EQ(d->z, 13.5308);
  EXPECT_DOUBLE_EQ(d->alpha, -1.7867);
}

TEST(Kitti, GarbageLinesAreSkippedAndCounted) {
  std::istringstream in(
      "0,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1,0.2\n"
      "garbage\n"
      "\n"
      "1,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1\n"           // 14 fields
      "1,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1,0.2,9\n"     // 16 fields
      "1,2,1,2,3,4,nan,1.5,1.6,4,1,1.5,10,0.1,0.2\n"       // NaN
      "-1,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1,0.2\n"      // negative frame
      "1.5,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1,0.2\n"     // fractional frame
      "2,2,1,2,3,4,0.5,1.5,1.6,4,1,1.5,10,0.1,0.2\r\n");  // CRLF is fine
  const PointRcnnFile f = parse_pointrcnn(in, 3);
  EXPECT_EQ(f.detections.size(), 2U);
  EXPECT_EQ(f.lines, 8U);
  EXPECT_EQ(f.bad_lines, 6U);
  ASSERT_EQ(f.errors.size(), 3U);
  EXPECT_EQ(f.errors[0].rfind("line 2:", 0), 0U) << f.errors[0];
  EXPECT_EQ(f.detections[1].frame, 2);
}

TEST(Kitti, RandomBytesAreCountedNeverCrash) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 120);
  for (int trial = 0; trial < 200; ++trial) {
    std::string text;
    for (int line = 0; line < 20; ++line) {
      const int n = len(rng);
      for (int k = 0; k < n; ++k) {
        const char c = static_cast<char>(byte(rng));
        text.push_back(c == '\n' ? ',' : c);
      }
      text.push_back('\n');
    }
    std::istringstream in(text), calib_in(text);
    const PointRcnnFile f = parse_pointrcnn(in);
    EXPECT_EQ(f.detections.size() + f.bad_lines, f.lines);
    EXPECT_FALSE(parse_calibration(calib_in).is_ok());
  }
}

TEST(Kitti, CalibrationNeedsItsKeys) {
  std::istringstream missing("P2: 1 2 3 4 5 6 7 8 9 10 11 12\n");
  EXPECT_EQ(parse_calibration(missing).status().code(), StatusCode::kInvalidArgument);
  std::istringstream short_tr("R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 1 2 3\n");
  EXPECT_FALSE(parse_calibration(short_tr).is_ok());
  std::istringstream bad("R0_rect: 1 0 0 0 x 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  EXPECT_FALSE(parse_calibration(bad).is_ok());
  // The tracking-benchmark spelling without colons.
  std::istringstream tracking_style("R_rect 1 0 0 0 1 0 0 0 1\nTr_velo_cam 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  EXPECT_TRUE(parse_calibration(tracking_style).is_ok());
}

TEST(Kitti, CameraToVehicleFollowsTheAxisConventions) {
  // Identity rectification, velo x forward = camera z, velo y left = -camera x, velo z up = -camera y.
  std::istringstream in("R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  const Calibration c = *parse_calibration(in);
  // A car 10 m ahead, 2 m to the right, bottom 1.7 m below the camera, length along camera x.
  const Detection d = to_vehicle(CameraBox{2.0, 1.7, 10.0, 1.5, 1.8, 4.0, 0.0}, c);
  EXPECT_NEAR(d.x, 10.0, 1e-12);
  EXPECT_NEAR(d.y, -2.0, 1e-12);
  EXPECT_NEAR(d.z, -1.7 + 0.75, 1e-12);  // centre = bottom + h/2 up
  EXPECT_NEAR(d.yaw, -std::numbers::pi / 2, 1e-12);  // camera +x = vehicle -y (right)
  // rotation_y = -pi/2: length axis along camera +z = vehicle forward.
  EXPECT_NEAR(to_vehicle(CameraBox{0, 0, 10, 1, 1, 1, -std::numbers::pi / 2}, c).yaw, 0.0, 1e-12);
}

TEST(Kitti, CameraVehicleRoundTripIsExact) {
  const Calibration c = calib();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-30, 30), ang(-3.1, 3.1), size(0.5, 5);
  for (int i = 0; i < 200; ++i) {
    const CameraBox b{pos(rng), 1.0 + 0.05 * pos(rng), 5 + std::abs(pos(rng)), size(rng), size(rng), size(rng),
                      ang(rng)};
    const Detection d = to_vehicle(b, c);
    const CameraBox r = to_camera(d.x, d.y, d.z, d.length, d.width, d.height, d.yaw, c);
    EXPECT_NEAR(r.x, b.x, 1e-9);
    EXPECT_NEAR(r.y, b.y, 1e-9);
    EXPECT_NEAR(r.z, b.z, 1e-9);
    EXPECT_EQ(r.l, b.l);
    // The calibration tilts the axes by ~1e-2 rad; projecting onto the ground planes loses ~1e-4 rad.
    EXPECT_NEAR(std::remainder(r.rotation_y - b.rotation_y, 2 * std::numbers::pi), 0.0, 5e-4);
  }
}

TEST(Kitti, ResultLineHasTheSeventeenPlusScoreFields) {
  const CameraBox b{1.5, 1.7, 20.0, 1.5, 1.6, 3.9, -1.2};
  const std::string line = format_result_line(12, 7, "Car", observation_angle(b), {100, 150, 200, 250}, b, 0.875);
  std::istringstream in(line);
  int frame = 0;
  unsigned long long id = 0;
  std::string type;
  double v[15];
  in >> frame >> id >> type;
  for (double& x : v) in >> x;
  ASSERT_FALSE(in.fail()) << line;
  EXPECT_EQ(frame, 12);
  EXPECT_EQ(id, 7U);
  EXPECT_EQ(type, "Car");
  EXPECT_NEAR(v[3], 100.0, 1e-9);     // x1
  EXPECT_NEAR(v[7], 1.5, 1e-9);       // h
  EXPECT_NEAR(v[12], 20.0, 1e-9);     // z
  EXPECT_NEAR(v[13], -1.2, 1e-6);     // rotation_y
  EXPECT_NEAR(v[14], 0.875, 1e-6);    // score
  EXPECT_NEAR(v[2], -1.2 - std::atan2(1.5, 20.0), 1e-6);  // alpha
}

TEST(Kitti, ProjectionOfALabelBoxCoversItsImageBox) {
  // KITTI label 0000 frame 0, Van: 3D box and its annotated 2D box.
  const Calibration c = calib();
  Eigen::Vector4d bbox;
  ASSERT_TRUE(project_to_image(CameraBox{-4.552284, 1.858523, 13.410495, 2.0, 1.823255, 4.433886, -2.115488}, c,
                               bbox));
  EXPECT_NEAR(bbox[0], 296.74, 8.0);
  EXPECT_NEAR(bbox[1], 161.75, 8.0);
  EXPECT_NEAR(bbox[2], 455.23, 8.0);
  EXPECT_NEAR(bbox[3], 292.37, 8.0);
}

TEST(Kitti, ParsesEveryRealDetectionAndCalibrationFile) {
  if (!std::filesystem::is_directory(kKittiDir / "pointrcnn_car")) {
    GTEST_SKIP() << "KITTI tracking data not found in " << kKittiDir << " (../shared/data)";
  }
  std::size_t files = 0, detections = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kKittiDir / "pointrcnn_car")) {
    std::ifstream in(entry.path());
    const PointRcnnFile f = parse_pointrcnn(in);
    EXPECT_EQ(f.bad_lines, 0U) << entry.path();
    EXPECT_EQ(f.detections.size(), f.lines) << entry.path();
    for (const PointRcnnDetection& d : f.detections) {
      EXPECT_EQ(d.type, 2);
      EXPECT_GT(d.l, 0.0);
    }
    detections += f.detections.size();
    std::ifstream cin(kKittiDir / "calib" / entry.path().filename());
    ASSERT_TRUE(cin) << "no calib for " << entry.path();
    const Result<Calibration> c = parse_calibration(cin);
    ASSERT_TRUE(c.is_ok()) << entry.path() << ": " << c.status().to_string();
    EXPECT_TRUE(c->has_p2);
    // Velodyne sits ~0.27 m behind and ~0.08 m above camera 0: its origin in camera coordinates.
    const Eigen::Vector3d o = c->T_rect_velo() * Eigen::Vector3d::Zero();
    EXPECT_LT(o.norm(), 1.0);
    ++files;
  }
  EXPECT_EQ(files, 10U);
  EXPECT_EQ(detections, 28022U);
}

}  // namespace
}  // namespace cooptraj::tracking::kitti
