// Dynamic-object removal: the points in the detector's boxes go, the ground under them stays.
#include <gtest/gtest.h>

#include "cooptraj/hdmap/dynamic_filter.hpp"

namespace cooptraj::hdmap {
namespace {

DetectedBox car_at(double x, double y) {
  DetectedBox b;
  b.center_x = x;
  b.center_y = y;
  b.center_z = -1.0;  // a 1.5 m car on the ground 1.85 m below the sensor, bottom 0.25 m above it
  b.length = 4.5;
  b.width = 1.8;
  b.height = 1.5;
  return b;
}

TEST(DynamicFilter, RemovesThePointsInAGrownBoxAndKeepsTheGroundUnderIt) {
  std::vector<MapPoint> points{
      {20.0F, 3.0F, -1.0F, 10.0F},   // the car's side
      {22.4F, 3.0F, -0.5F, 10.0F},   // just past its rear, within the 0.3 m margin
      {20.0F, 3.0F, -0.1F, 10.0F},   // on its roof, within the margin above
      {20.0F, 3.0F, -1.85F, 12.0F},  // the road under it
      {20.0F, 6.0F, -1.0F, 30.0F},   // a barrier beside it
      {40.0F, -3.0F, -1.0F, 10.0F},  // the second car
  };
  const std::vector<DetectedBox> boxes{car_at(20, 3), car_at(40, -3)};
  const DynamicFilterCounts c = remove_points_in_boxes(points, boxes, DynamicFilterConfig{});
  EXPECT_EQ(c.in_detected_box, 4U);
  EXPECT_EQ(c.kept, 2U);
  ASSERT_EQ(points.size(), 2U);
  EXPECT_EQ(points[0].z, -1.85F);
  EXPECT_EQ(points[1].y, 6.0F);
}

TEST(DynamicFilter, BelowBottomReachesDownAndNoBoxesKeepsEverything) {
  std::vector<MapPoint> points{{20.0F, 3.0F, -1.85F, 12.0F}};
  std::vector<MapPoint> copy = points;
  const std::vector<DetectedBox> boxes{car_at(20, 3)};
  EXPECT_EQ(remove_points_in_boxes(copy, {}, DynamicFilterConfig{}).kept, 1U);
  const DynamicFilterCounts c = remove_points_in_boxes(points, boxes, DynamicFilterConfig{.below_bottom_m = 0.2});
  EXPECT_EQ(c.in_detected_box, 1U);
  EXPECT_TRUE(points.empty());
}

}  // namespace
}  // namespace cooptraj::hdmap
