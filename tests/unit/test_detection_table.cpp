// Unit tests of the map-frame detection table (fusion_server/lib/detection_table):
// projection of each agent's boxes through its LiDAR pose, and the CSV rows.

#include "cooptraj/fusion/detection_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace {

using cooptraj::DetectedBox;
using cooptraj::DetectionArray;
using cooptraj::ObjectClass;
using cooptraj::Pose3D;
using cooptraj::fusion::detection_csv_header;
using cooptraj::fusion::detection_csv_row;
using cooptraj::fusion::MapDetection;
using cooptraj::fusion::project_to_map;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTol = 1e-12;

DetectedBox make_box(double x, double y, double z, double yaw) {
  DetectedBox b;
  b.center_x = x;
  b.center_y = y;
  b.center_z = z;
  b.length = 4.0;
  b.width = 2.0;
  b.height = 1.5;
  b.yaw = yaw;
  b.score = 0.8F;
  b.class_label = ObjectClass::kCar;
  b.point_count = 10;
  b.position_covariance = {1, 0, 0, 0, 4, 0, 0, 0, 9};
  return b;
}

DetectionArray make_array(const Pose3D& sensor_pose, std::vector<DetectedBox> boxes) {
  DetectionArray a;
  a.header.agent_id = "cav2";
  a.header.sensor_stamp_ns = 1'700'000'000'250'000'000;
  a.header.receive_stamp_ns = 1'700'000'000'300'000'000;
  a.header.frame_id = "lidar";
  a.header.sequence_number = 41;
  a.sensor_pose = sensor_pose;
  a.boxes = std::move(boxes);
  return a;
}

// ---------------------------------------------------------------- projection --

TEST(DetectionTable, IdentityPoseKeepsBoxesAsTheyAre) {
  const DetectionArray in = make_array(Pose3D{}, {make_box(1, 2, 3, 0.5), make_box(-4, 5, 0, -1.0)});
  std::size_t dropped = 0;
  const std::vector<MapDetection> out = project_to_map(in, dropped);
  EXPECT_EQ(dropped, 0u);
  ASSERT_EQ(out.size(), 2u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].sensor_stamp_ns, in.header.sensor_stamp_ns);
    EXPECT_EQ(out[i].agent_id, "cav2");
    EXPECT_EQ(out[i].sequence_number, 41u);
    EXPECT_EQ(out[i].box_index, i);
    EXPECT_EQ(out[i].box, in.boxes[i]);
  }
}

TEST(DetectionTable, RotatedAndTranslatedPoseMovesBoxesIntoTheMap) {
  // LiDAR at (100, 200, 1) facing north (yaw 90 deg). A box 10 m ahead and
  // 0.5 m up: (100, 200, 1) + Rz(90) * (10, 0, 0.5) = (100, 210, 1.5); one 2 m
  // to its left: + Rz(90) * (0, 2, 0) = (98, 200, 1). Headings gain 90 deg.
  // Covariance diag(1, 4, 9) swaps x and y under a 90 deg turn: diag(4, 1, 9).
  const DetectionArray in = make_array(Pose3D{100, 200, 1, 0, 0, kPi / 2},
                                       {make_box(10, 0, 0.5, 0.25), make_box(0, 2, 0, -kPi / 2)});
  std::size_t dropped = 0;
  const std::vector<MapDetection> out = project_to_map(in, dropped);
  EXPECT_EQ(dropped, 0u);
  ASSERT_EQ(out.size(), 2u);

  const DetectedBox& a = out[0].box;
  EXPECT_NEAR(a.center_x, 100.0, kTol * 1e3);
  EXPECT_NEAR(a.center_y, 210.0, kTol * 1e3);
  EXPECT_NEAR(a.center_z, 1.5, kTol * 1e3);
  EXPECT_NEAR(a.yaw, kPi / 2 + 0.25, kTol);
  EXPECT_NEAR(a.position_covariance[0], 4.0, kTol);
  EXPECT_NEAR(a.position_covariance[4], 1.0, kTol);
  EXPECT_NEAR(a.position_covariance[8], 9.0, kTol);
  EXPECT_NEAR(a.position_covariance[1], 0.0, kTol);
  // Size, score, class and points are carried over.
  EXPECT_EQ(a.length, 4.0);
  EXPECT_EQ(a.width, 2.0);
  EXPECT_EQ(a.height, 1.5);
  EXPECT_EQ(a.score, 0.8F);
  EXPECT_EQ(a.class_label, ObjectClass::kCar);
  EXPECT_EQ(a.point_count, 10u);

  const DetectedBox& b = out[1].box;
  EXPECT_NEAR(b.center_x, 98.0, kTol * 1e3);
  EXPECT_NEAR(b.center_y, 200.0, kTol * 1e3);
  EXPECT_NEAR(b.center_z, 1.0, kTol * 1e3);
  EXPECT_NEAR(b.yaw, 0.0, kTol);
}

TEST(DetectionTable, ProjectedHeadingIsWrapped) {
  // LiDAR facing west (yaw 180 deg) at (5, -3, 0): a box 1 m ahead lies at
  // (4, -3, 0); heading 170 deg + 180 deg = 350 deg -> -10 deg.
  const DetectionArray in = make_array(Pose3D{5, -3, 0, 0, 0, kPi}, {make_box(1, 0, 0, kPi - kPi / 18)});
  std::size_t dropped = 0;
  const std::vector<MapDetection> out = project_to_map(in, dropped);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].box.center_x, 4.0, 1e-12);
  EXPECT_NEAR(out[0].box.center_y, -3.0, 1e-12);
  EXPECT_NEAR(out[0].box.yaw, -kPi / 18, 1e-12);
}

TEST(DetectionTable, NonFiniteBoxIsDroppedAndCounted) {
  DetectedBox nan_x = make_box(1, 2, 3, 0);
  nan_x.center_x = kNaN;
  DetectedBox inf_length = make_box(1, 2, 3, 0);
  inf_length.length = std::numeric_limits<double>::infinity();
  DetectedBox nan_score = make_box(1, 2, 3, 0);
  nan_score.score = std::numeric_limits<float>::quiet_NaN();
  DetectedBox nan_yaw = make_box(1, 2, 3, 0);
  nan_yaw.yaw = kNaN;
  const DetectionArray in = make_array(
      Pose3D{}, {make_box(1, 0, 0, 0), nan_x, make_box(2, 0, 0, 0), inf_length, nan_score, nan_yaw});

  std::size_t dropped = 3;  // counts add up across calls
  const std::vector<MapDetection> out = project_to_map(in, dropped);
  EXPECT_EQ(dropped, 3u + 4u);
  ASSERT_EQ(out.size(), 2u);
  // Survivors keep their index in the original array.
  EXPECT_EQ(out[0].box_index, 0u);
  EXPECT_EQ(out[1].box_index, 2u);
  EXPECT_EQ(out[1].box.center_x, 2.0);
}

TEST(DetectionTable, NonFiniteSensorPoseDropsEveryBox) {
  for (int field = 0; field < 6; ++field) {
    Pose3D pose{1, 2, 3, 0.1, 0.2, 0.3};
    double* fields[] = {&pose.x, &pose.y, &pose.z, &pose.roll, &pose.pitch, &pose.yaw};
    *fields[field] = kNaN;
    const DetectionArray in = make_array(pose, {make_box(1, 0, 0, 0), make_box(2, 0, 0, 0), make_box(3, 0, 0, 0)});
    std::size_t dropped = 0;
    EXPECT_TRUE(project_to_map(in, dropped).empty()) << "field " << field;
    EXPECT_EQ(dropped, 3u) << "field " << field;
  }
}

TEST(DetectionTable, EmptyArrayGivesNoRows) {
  std::size_t dropped = 0;
  EXPECT_TRUE(project_to_map(make_array(Pose3D{}, {}), dropped).empty());
  EXPECT_EQ(dropped, 0u);
}

// ----------------------------------------------------------------------- CSV --

MapDetection hand_made_row() {
  MapDetection d;
  d.sensor_stamp_ns = 1'700'000'000'000'000'001;
  d.agent_id = "rsu1";
  d.sequence_number = 7;
  d.box_index = 2;
  d.box.center_x = -3.14159;
  d.box.center_y = 0.0;
  d.box.center_z = 1234.5678;
  d.box.length = 4.5;
  d.box.width = 1.8;
  d.box.height = 1.25;
  d.box.yaw = kPi / 2;
  d.box.score = 0.5F;
  d.box.class_label = ObjectClass::kPedestrian;
  d.box.point_count = 42;
  return d;
}

TEST(DetectionTable, CsvHeaderNamesEveryColumn) {
  EXPECT_EQ(detection_csv_header(),
            "time_s,agent_id,sequence,box,x_m,y_m,z_m,length_m,width_m,height_m,heading_deg,score,class,points");
}

TEST(DetectionTable, CsvRowFormatsEveryColumn) {
  EXPECT_EQ(detection_csv_row(hand_made_row()),
            "1700000000.000000001,rsu1,7,2,-3.142,0.000,1234.568,4.500,1.800,1.250,90.000,0.500,pedestrian,42");
}

TEST(DetectionTable, CsvRowHasAsManyColumnsAsTheHeader) {
  const auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), ',') + 1; };
  EXPECT_EQ(columns(detection_csv_row(hand_made_row())), columns(detection_csv_header()));
}

TEST(DetectionTable, CsvTimeHasNineDecimals) {
  MapDetection d = hand_made_row();
  const auto time_of = [&](cooptraj::TimestampNs ns) {
    d.sensor_stamp_ns = ns;
    const std::string row = detection_csv_row(d);
    return row.substr(0, row.find(','));
  };
  EXPECT_EQ(time_of(0), "0.000000000");
  EXPECT_EQ(time_of(1), "0.000000001");
  EXPECT_EQ(time_of(999'999'999), "0.999999999");
  EXPECT_EQ(time_of(1'000'000'000), "1.000000000");
  EXPECT_EQ(time_of(1'717'243'200'123'456'789), "1717243200.123456789");
}

TEST(DetectionTable, CsvTimeOfANegativeStampKeepsOneSign) {
  MapDetection d = hand_made_row();
  d.sensor_stamp_ns = -1'500'000'000;
  std::string row = detection_csv_row(d);
  EXPECT_EQ(row.substr(0, row.find(',')), "-1.500000000");
  d.sensor_stamp_ns = -500'000'000;
  row = detection_csv_row(d);
  EXPECT_EQ(row.substr(0, row.find(',')), "-0.500000000");
}

/// The heading_deg column (11th) of a row.
std::string heading_column(const std::string& row) {
  std::size_t start = 0;
  for (int i = 0; i < 10; ++i) start = row.find(',', start) + 1;
  return row.substr(start, row.find(',', start) - start);
}

TEST(DetectionTable, CsvHeadingIsInDegreesWrappedToPlusMinus180) {
  MapDetection d = hand_made_row();
  const auto heading_of = [&](double yaw) {
    d.box.yaw = yaw;
    return heading_column(detection_csv_row(d));
  };
  EXPECT_EQ(heading_of(0.0), "0.000");
  EXPECT_EQ(heading_of(kPi / 4), "45.000");
  EXPECT_EQ(heading_of(-kPi / 2), "-90.000");
  EXPECT_EQ(heading_of(kPi), "180.000");
  EXPECT_EQ(heading_of(-kPi), "180.000");  // -180 is outside (-180, 180]
  EXPECT_EQ(heading_of(3 * kPi / 2), "-90.000");
  EXPECT_EQ(heading_of(-5 * kPi / 2), "-90.000");
  EXPECT_EQ(heading_of(2 * kPi + kPi / 6), "30.000");
}

TEST(DetectionTable, CsvHeadingJustAboveMinus180NeverPrintsMinus180) {
  MapDetection d = hand_made_row();
  d.box.yaw = -kPi + 1e-7;
  EXPECT_EQ(heading_column(detection_csv_row(d)), "180.000");
}

TEST(DetectionTable, CsvRowNamesEveryClass) {
  MapDetection d = hand_made_row();
  const std::vector<std::pair<ObjectClass, std::string>> classes = {{ObjectClass::kUnknown, "unknown"},
                                                                    {ObjectClass::kCar, "car"},
                                                                    {ObjectClass::kTruck, "truck"},
                                                                    {ObjectClass::kPedestrian, "pedestrian"},
                                                                    {ObjectClass::kCyclist, "cyclist"}};
  for (const auto& [c, name] : classes) {
    d.box.class_label = c;
    EXPECT_NE(detection_csv_row(d).find("," + name + ",42"), std::string::npos) << name;
  }
}

}  // namespace
