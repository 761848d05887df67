#include <gtest/gtest.h>

#include <sstream>

#include "cooptraj/metrics/ground_truth.hpp"

using namespace cooptraj;
using namespace cooptraj::metrics;

TEST(GroundTruthCsv, WriterOutputReadsBackUnchanged) {
  GroundTruthRow a;
  a.time_ns = 1700000000100000000LL;
  a.id = 7;
  a.x_m = 12.5;
  a.y_m = -3.25;
  a.z_m = 0.75;
  a.length_m = 4.5;
  a.width_m = 1.8;
  a.height_m = 1.5;
  a.heading_deg = 90.5;
  a.speed_mps = 13.75;
  a.object_class = ObjectClass::kCar;
  a.ref_id = "cav1";
  a.ref_x_m = 1.0;
  a.ref_y_m = 2.0;
  GroundTruthRow b = a;
  b.id = 8;
  b.visible = false;
  b.ref_id.clear();
  b.ref_x_m.reset();
  b.ref_y_m.reset();
  std::stringstream csv;
  csv << "# CoopTraj ground truth\n" << ground_truth_csv_header() << "\n" << ground_truth_csv_row(a) << "\n"
      << ground_truth_csv_row(b) << "\n";
  GroundTruthReadReport report;
  const auto rows = read_ground_truth_csv(csv, "gt.csv", report);
  ASSERT_TRUE(rows.is_ok()) << rows.status().to_string();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0], a);
  EXPECT_EQ((*rows)[1], b);
  EXPECT_EQ(report.skipped, 0u);
}

TEST(GroundTruthCsv, AcceptsAnyColumnOrderAndOptionalColumnsAbsent) {
  std::istringstream csv(
      "speed_mps,heading_deg,width_m,length_m,y_m,x_m,id,time,extra_note\n"
      "10,45,1.8,4.5,2,1,3,5.000000001,hello\n");
  GroundTruthReadReport report;
  const auto rows = read_ground_truth_csv(csv, "gt.csv", report);
  ASSERT_TRUE(rows.is_ok());
  ASSERT_EQ(rows->size(), 1u);
  const GroundTruthRow& r = rows->front();
  EXPECT_EQ(r.time_ns, 5000000001LL);
  EXPECT_EQ(r.id, 3u);
  EXPECT_DOUBLE_EQ(r.x_m, 1);
  EXPECT_DOUBLE_EQ(r.y_m, 2);
  EXPECT_DOUBLE_EQ(r.heading_deg, 45);
  EXPECT_TRUE(r.visible);
  EXPECT_FALSE(r.ref_x_m.has_value());
  EXPECT_EQ(r.object_class, ObjectClass::kUnknown);
}

TEST(GroundTruthCsv, SkipsAndCountsBadRows) {
  std::istringstream csv(
      "time,id,x_m,y_m,length_m,width_m,heading_deg,speed_mps,class,visible,ref_x_m,ref_y_m\n"
      "1.0,1,0,0,4,2,0,10,car,1,,\n"          // good
      "1.0,2,0,0,4,2,0,10,car,1\n"            // too few cells
      "1.0,3,nan,0,4,2,0,10,car,1,,\n"        // NaN
      "1.0,-4,0,0,4,2,0,10,car,1,,\n"         // negative id
      "abc,5,0,0,4,2,0,10,car,1,,\n"          // bad time
      "1.0,6,0,0,-4,2,0,10,car,1,,\n"         // negative size
      "1.0,7,0,0,4,2,0,10,boat,1,,\n"         // unknown class
      "1.0,8,0,0,4,2,0,10,car,2,,\n"          // bad visible
      "1.0,9,0,0,4,2,0,10,car,1,5,\n"         // half a reference
      "2.0,10,0,0,4,2,0,10,truck,0,3,4\n");   // good
  GroundTruthReadReport report;
  const auto rows = read_ground_truth_csv(csv, "gt.csv", report);
  ASSERT_TRUE(rows.is_ok());
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ(report.rows, 2u);
  EXPECT_EQ(report.skipped, 8u);
  ASSERT_EQ(report.problems.size(), 8u);
  EXPECT_EQ(report.problems[0].rfind("gt.csv:3:", 0), 0u) << report.problems[0];
  EXPECT_EQ((*rows)[1].id, 10u);
  EXPECT_FALSE((*rows)[1].visible);
  EXPECT_DOUBLE_EQ(*(*rows)[1].ref_y_m, 4.0);
}

TEST(GroundTruthCsv, MissingRequiredColumnIsAnErrorNamingIt) {
  std::istringstream csv("time,id,x_m,y_m,length_m,width_m,speed_mps\n1,1,0,0,4,2,10\n");
  GroundTruthReadReport report;
  const auto rows = read_ground_truth_csv(csv, "gt.csv", report);
  ASSERT_FALSE(rows.is_ok());
  EXPECT_EQ(rows.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(rows.status().message().find("heading_deg"), std::string::npos);
  std::istringstream empty("# only a comment\n");
  EXPECT_FALSE(read_ground_truth_csv(empty, "gt.csv", report).is_ok());
}

namespace cooptraj::metrics {
namespace {

TEST(GroundTruthCsv, ReadsTheSimulatorsTruthWithItsVisibleByColumn) {
  std::stringstream csv;
  csv << "id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,s,d,"
         "visible_by,class,agent,ref_id,ref_x_m,ref_y_m\n"
      << "4,1780333200.100000,240.690,72.517,4.395,17.189,10.873,0.000,8.439,2.585,3.762,1678,1,3,251.370,0.000,"
         "cav1:12;rsu:35,truck,,cav1,229.671,65.236\n"
      << "5,1780333200.100000,300.000,80.000,4.000,17.000,25.000,0.000,4.500,1.800,1.500,,,,,,,car,,cav1,229.671,65.236\n";
  GroundTruthReadReport report;
  const auto rows = read_ground_truth_csv(csv, "truth_vehicles.csv", report);
  ASSERT_TRUE(rows.is_ok()) << rows.status().to_string();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].max_points, 35u);
  EXPECT_TRUE((*rows)[0].visible);
  EXPECT_DOUBLE_EQ((*rows)[0].length_m, 8.439);
  EXPECT_DOUBLE_EQ((*rows)[0].speed_mps, 10.873);
  EXPECT_EQ((*rows)[0].object_class, ObjectClass::kTruck);
  ASSERT_TRUE((*rows)[0].ref_x_m.has_value());
  EXPECT_DOUBLE_EQ(*(*rows)[0].ref_x_m, 229.671);
  EXPECT_EQ((*rows)[1].max_points, 0u);
  EXPECT_FALSE((*rows)[1].visible);  // seen by nobody: don't care
}

}  // namespace
}  // namespace cooptraj::metrics
