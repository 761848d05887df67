// A map build's trajectory.csv: written and read back, and what a reader refuses.
#include <gtest/gtest.h>

#include <sstream>

#include "cooptraj/hdmap/trajectory_file.hpp"

namespace cooptraj::hdmap {
namespace {

TEST(TrajectoryFile, RowsRoundTripWithTheirSourcesAndEstimates) {
  std::vector<TrajectoryRow> rows(3);
  rows[0].time_ns = 1'780'333'200'100'000'000;
  rows[0].fused = {229.5, 65.25, 2.375, 0.001, -0.01, 0.3};
  rows[0].gnss = Pose3D{229.51, 65.24, 2.38, 0.0, -0.01, 0.3};
  rows[0].odometry = rows[0].fused;
  rows[1].time_ns = rows[0].time_ns + 100'000'000;
  rows[1].fused = {232.0, 66.0, 2.4, 0, 0, 0.31};
  rows[1].source = PoseSource::kOdometryOnly;  // an outage: no GNSS estimate
  rows[1].odometry = rows[1].fused;
  rows[2].time_ns = rows[1].time_ns + 100'000'000;
  rows[2].fused = {234.5, 66.75, 2.4, 0, 0, -3.1};
  rows[2].source = PoseSource::kGnssRejected;
  rows[2].gnss = Pose3D{237.5, 66.75, 2.4, 0, 0, -3.1};
  std::stringstream csv;
  csv << trajectory_csv_header() << '\n';
  for (const TrajectoryRow& r : rows) csv << trajectory_csv_row(r) << '\n';
  const auto read = read_trajectory_csv(csv, "trajectory.csv");
  ASSERT_TRUE(read) << read.status().to_string();
  ASSERT_EQ(read->size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    const TrajectoryRow& r = (*read)[i];
    EXPECT_EQ(r.time_ns, rows[i].time_ns);
    EXPECT_EQ(r.source, rows[i].source);
    EXPECT_NEAR(r.fused.x, rows[i].fused.x, 1e-4);
    EXPECT_NEAR(r.fused.yaw, rows[i].fused.yaw, 1e-6);
    EXPECT_EQ(r.gnss.has_value(), rows[i].gnss.has_value());
    EXPECT_EQ(r.odometry.has_value(), rows[i].odometry.has_value());
  }
  EXPECT_NEAR((*read)[2].gnss->x, 237.5, 1e-4);
}

TEST(TrajectoryFile, AMinimalTableReadsWithoutTheOptionalColumns) {
  std::istringstream csv("time,x_m,y_m,z_m,yaw_deg\n10.5,1,2,3,90\n");
  const auto read = read_trajectory_csv(csv, "t.csv");
  ASSERT_TRUE(read) << read.status().to_string();
  ASSERT_EQ(read->size(), 1U);
  EXPECT_EQ((*read)[0].time_ns, 10'500'000'000);
  EXPECT_NEAR((*read)[0].fused.yaw, 1.5707963, 1e-6);
  EXPECT_EQ((*read)[0].source, PoseSource::kFused);
  EXPECT_FALSE((*read)[0].gnss);
}

TEST(TrajectoryFile, MissingColumnsAndBadCellsAreNamed) {
  std::istringstream no_yaw("time,x_m,y_m,z_m\n1,1,2,3\n");
  const auto a = read_trajectory_csv(no_yaw, "t.csv");
  ASSERT_FALSE(a);
  EXPECT_NE(a.status().message().find("missing column 'yaw_deg'"), std::string::npos);
  std::istringstream bad_source("time,x_m,y_m,z_m,yaw_deg,source\n1,1,2,3,0,fused\n2,1,2,3,0,guessed\n");
  const auto b = read_trajectory_csv(bad_source, "t.csv");
  ASSERT_FALSE(b);
  EXPECT_NE(b.status().message().find("t.csv:3: unknown source 'guessed'"), std::string::npos);
  std::istringstream partial("time,x_m,y_m,z_m,yaw_deg,gnss_x_m,gnss_y_m\n1,1,2,3,0,5,\n");
  EXPECT_FALSE(read_trajectory_csv(partial, "t.csv"));
  std::istringstream nan_cell("time,x_m,y_m,z_m,yaw_deg\n1,nan,2,3,0\n");
  EXPECT_FALSE(read_trajectory_csv(nan_cell, "t.csv"));
}

}  // namespace
}  // namespace cooptraj::hdmap
