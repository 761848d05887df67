// The KITTI object-detection evaluation on a hand-made frame: a camera looking
// along the LiDAR's x axis, labels written through the real conversions.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cooptraj/metrics/kitti_detection.hpp"

namespace cooptraj::metrics {
namespace {

using tracking::kitti::Calibration;

// Camera 0 = image 2: x right, y down, z forward; Velodyne at its centre.
Calibration camera_along_x() {
  Calibration c;
  c.Tr_velo_to_cam << 0, -1, 0, 0,  //
      0, 0, -1, 0,                  //
      1, 0, 0, 0;
  c.P2 << 700, 0, 621, 0,  //
      0, 700, 187, 0,      //
      0, 0, 1, 0;
  c.has_p2 = true;
  return c;
}

// A label of a box given in the Velodyne frame (centre, sizes, yaw).
KittiObject label(const std::string& type, double x, double y, double z, double l, double w, double h, double yaw,
                  int occluded = 0) {
  const auto b = tracking::kitti::to_camera(x, y, z, l, w, h, yaw, camera_along_x());
  KittiObject o;
  o.type = type;
  o.occluded = occluded;
  o.h = b.h;
  o.w = b.w;
  o.l = b.l;
  o.x = b.x;
  o.y = b.y;
  o.z = b.z;
  o.rotation_y = b.rotation_y;
  return o;
}

DetectionSample det(const std::string& cls, double x, double y, double l, double w, double yaw, double score) {
  DetectionSample d;
  d.x_m = x;
  d.y_m = y;
  d.z_m = -0.9;
  d.length_m = l;
  d.width_m = w;
  d.height_m = 1.5;
  d.yaw_rad = yaw;
  d.score = score;
  d.label = cls;
  return d;
}

// n points spread over the footprint of a box at height z.
void fill(std::vector<Eigen::Vector3f>& pts, double x, double y, double l, double w, double z, int n) {
  for (int i = 0; i < n; ++i) {
    const double u = (static_cast<double>(i % 10) / 9.0 - 0.5) * 0.8 * l;
    const double v = (static_cast<double>(i / 10 % 10) / 9.0 - 0.5) * 0.8 * w;
    pts.emplace_back(static_cast<float>(x + u), static_cast<float>(y + v), static_cast<float>(z));
  }
}

TEST(KittiObjectLabels, ParsesFifteenAndSixteenFieldsAndCountsBadLines) {
  std::istringstream in(
      "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n"
      "\n"
      "Pedestrian 0.00 1 0.21 423.17 173.67 433.17 224.03 1.60 0.38 0.30 -5.83 1.55 23.54 -0.03 0.87\n"
      "Car 0.00 0 -1.58 587.01 173.33\n"
      "Car 0.00 0 x 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n");
  KittiReadReport report;
  const auto objects = parse_kitti_object_labels(in, "000001.txt", report);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(report.skipped, 2u);
  ASSERT_EQ(report.problems.size(), 2u);
  EXPECT_NE(report.problems[0].find("000001.txt:4: expected 15 or 16 fields"), std::string::npos);
  EXPECT_EQ(objects[0].type, "Car");
  EXPECT_DOUBLE_EQ(objects[0].z, 46.70);
  EXPECT_FALSE(objects[0].has_score);
  EXPECT_EQ(objects[1].occluded, 1);
  EXPECT_TRUE(objects[1].has_score);
  EXPECT_DOUBLE_EQ(objects[1].score, 0.87);
  EXPECT_EQ(objects[1].frame, -1);
}

TEST(KittiAveragePrecision, InterpolatesOverElevenAndFortyRecallLevels) {
  // Precision 1, 1/2, 2/3 at recall 1/2, 1/2, 1: interpolated 1 up to recall
  // 1/2, 2/3 beyond.
  const std::vector<std::pair<double, bool>> ranked{{0.7, true}, {0.9, true}, {0.8, false}};
  EXPECT_NEAR(average_precision(ranked, 2, 11), (6 * 1.0 + 5 * 2.0 / 3.0) / 11.0, 1e-12);
  EXPECT_NEAR(average_precision(ranked, 2, 40), (20 * 1.0 + 20 * 2.0 / 3.0) / 40.0, 1e-12);
  EXPECT_DOUBLE_EQ(average_precision({{0.5, true}, {0.4, true}}, 2, 40), 1.0);
  // A label never found caps recall at 1/2: levels beyond count 0.
  EXPECT_NEAR(average_precision({{0.5, true}}, 2, 40), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(average_precision({}, 0, 40), 0.0);
}

class KittiFrameEval : public ::testing::Test {
 protected:
  void SetUp() override {
    frame_.name = "000001";
    frame_.calib = camera_along_x();
    // Car A 10 m ahead (found exactly), car B 20 m ahead and left (found 1.4 m
    // aside: a loose match only), car C with 5 points (an ignore region), a
    // truck (an ignore region), a pedestrian (missed), a car behind the
    // camera (not labelled by KITTI: not in the view).
    frame_.labels = {label("Car", 10, 0, -0.9, 4, 1.8, 1.5, 0.1), label("Car", 20, 4, -0.9, 4, 1.8, 1.5, 0),
                     label("Car", 30, -5, -0.9, 4, 1.8, 1.5, 0), label("Truck", 25, -10, -0.4, 8, 2.5, 2.5, 0),
                     label("Pedestrian", 8, -2, -0.8, 0.6, 0.6, 1.7, 0), label("Car", -10, 0, -0.9, 4, 1.8, 1.5, 0)};
    fill(frame_.points, 10, 0, 4, 1.8, -0.9, 100);
    fill(frame_.points, 20, 4, 4, 1.8, -0.9, 100);
    fill(frame_.points, 30, -5, 4, 1.8, -0.9, 5);
    fill(frame_.points, 25, -10, 8, 2.5, -0.4, 100);
    fill(frame_.points, 8, -2, 0.6, 0.6, -0.8, 30);
    fill(frame_.points, -10, 0, 4, 1.8, -0.9, 100);
    frame_.detections = {det("car", 10, 0, 4, 1.8, 0.1, 0.9),      // A
                         det("car", 20, 5.4, 4, 1.8, 0.0, 0.8),    // B, 1.4 m aside
                         det("car", 30, -5, 4, 1.8, 0.0, 0.7),     // C: ignored
                         det("truck", 25, -10, 8, 2.5, 0.0, 0.6),  // the truck: ignored
                         det("car", 12, -6, 4, 1.8, 0.0, 0.5),     // nothing there, in view: false
                         det("car", -10, 0, 4, 1.8, 0.0, 0.95),    // behind: not counted
                         det("car", 45, 0, 4, 1.8, 0.0, 0.4),      // beyond 40 m: not counted
                         det("unknown", 8, -2, 0.6, 0.6, 0, 0.3)}; // claims no class
  }
  KittiDetectionFrame frame_;
};

TEST_F(KittiFrameEval, CountsFoundMissedFalseAndIgnoredAsTheProtocolSays) {
  const auto r = evaluate_kitti_detections({&frame_, 1}, KittiDetectionEvalConfig{});
  ASSERT_TRUE(r) << r.status().message();
  ASSERT_EQ(r->groups.size(), 2u);
  const auto& v = r->groups[0];
  EXPECT_EQ(v.name, "vehicles");
  EXPECT_EQ(v.labels, 2u);  // A and B
  EXPECT_EQ(v.detections, 7u);
  ASSERT_EQ(v.by_iou.size(), 2u);
  EXPECT_EQ(v.by_iou[0].true_positives, 1u);  // B's box overlaps 0.4 m of its 1.8 m width: IoU 0.125
  EXPECT_EQ(v.by_iou[0].false_positives, 2u);  // B's box and the car in free space
  EXPECT_DOUBLE_EQ(v.by_iou[0].recall, 0.5);
  EXPECT_DOUBLE_EQ(v.by_iou[0].precision, 1.0 / 3.0);
  EXPECT_EQ(v.loose_found, 2u);
  EXPECT_DOUBLE_EQ(v.loose_recall, 1.0);
  EXPECT_NEAR(v.median_centre_error_m, 0.7, 1e-6);  // 0 and 1.4 m
  EXPECT_NEAR(v.median_yaw_error_deg, 0.0, 1e-6);
  // Ranked: A (0.9, true), B's box (0.8), the false car (0.5): precision 1 up to recall 1/2.
  EXPECT_NEAR(v.by_iou[0].ap40, 0.5, 1e-9);
  EXPECT_NEAR(v.by_iou[0].ap11, 6.0 / 11.0, 1e-9);

  const auto& p = r->groups[1];
  EXPECT_EQ(p.labels, 1u);
  EXPECT_EQ(p.detections, 0u);
  EXPECT_DOUBLE_EQ(p.by_iou[0].recall, 0.0);
  EXPECT_EQ(p.loose_found, 0u);

  ASSERT_EQ(r->frame_reports.size(), 1u);
  EXPECT_EQ(r->frame_reports[0].groups[0].found, 1u);
  EXPECT_EQ(r->frame_reports[0].groups[0].false_positives, 2u);
}

TEST_F(KittiFrameEval, LabelsFailingAFilterBecomeIgnoreRegions) {
  KittiDetectionEvalConfig config;
  config.min_points = 200;  // no car has that many points
  const auto r = evaluate_kitti_detections({&frame_, 1}, config);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->groups[0].labels, 0u);
  // A and B are ignore regions now: A's detection is taken by it and
  // ignored; B's (a fifth of it on B) and the car in free space stay false.
  EXPECT_EQ(r->groups[0].by_iou[0].true_positives, 0u);
  EXPECT_EQ(r->groups[0].by_iou[0].false_positives, 2u);
  // Too occluded: A's detection is ignored, B is to be found again.
  frame_.labels[0].occluded = 3;
  const auto r2 = evaluate_kitti_detections({&frame_, 1}, KittiDetectionEvalConfig{});
  EXPECT_EQ(r2->groups[0].labels, 1u);
  EXPECT_EQ(r2->groups[0].by_iou[0].true_positives, 0u);
  EXPECT_EQ(r2->groups[0].by_iou[0].false_positives, 2u);
}

TEST_F(KittiFrameEval, DetectionsInsideADontCareBoxAreNotFalse) {
  // The false car at (12, -6) spans about u 876..1104, v 194..302.
  KittiObject dc;
  dc.type = "DontCare";
  dc.x1 = 850;
  dc.y1 = 150;
  dc.x2 = 1130;
  dc.y2 = 320;
  frame_.labels.push_back(dc);
  const auto r = evaluate_kitti_detections({&frame_, 1}, KittiDetectionEvalConfig{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->groups[0].by_iou[0].false_positives, 1u);  // B's box only
  EXPECT_EQ(r->groups[0].by_iou[0].true_positives, 1u);
}

TEST(KittiDetectionEval, RefusesAConfigWithoutThresholds) {
  KittiDetectionEvalConfig config;
  config.iou_thresholds.clear();
  EXPECT_FALSE(evaluate_kitti_detections({}, config).is_ok());
  config.iou_thresholds = {1.5};
  EXPECT_FALSE(evaluate_kitti_detections({}, config).is_ok());
}

}  // namespace
}  // namespace cooptraj::metrics
