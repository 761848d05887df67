// Unit tests of the pipeline's projection (fusion_server/lib/pipeline
// projection.hpp): LiDAR frame -> map frame through the frame's sensor pose,
// the paper's eqn:projection method into one agent's frame, and the
// plausibility checks that reject boxes and frames by reason.

#include "cooptraj/pipeline/projection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"

namespace {

using cooptraj::DetectedBox;
using cooptraj::DetectionArray;
using cooptraj::Pose3D;
using cooptraj::pipeline::BoxRejection;
using cooptraj::pipeline::FrameRejection;
using cooptraj::pipeline::MapBox;
using cooptraj::pipeline::ProjectionConfig;
using cooptraj::pipeline::RejectionCounts;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTol = 1e-9;

DetectedBox car(double x, double y, double z = 0.0, double yaw = 0.0) {
  DetectedBox b;
  b.center_x = x;
  b.center_y = y;
  b.center_z = z;
  b.length = 4.5;
  b.width = 1.9;
  b.height = 1.5;
  b.yaw = yaw;
  b.score = 0.8F;
  b.class_label = cooptraj::ObjectClass::kCar;
  return b;
}

DetectionArray frame_at(const Pose3D& pose, std::vector<DetectedBox> boxes) {
  DetectionArray f;
  f.header.agent_id = "cav1";
  f.header.sensor_stamp_ns = 1'000'000'000;
  f.sensor_pose = pose;
  f.boxes = std::move(boxes);
  return f;
}

TEST(Projection, BoxGoesThroughTheSensorPoseIntoTheMap) {
  // LiDAR at map (10, 20, 1.8), heading north (yaw pi/2): a box 5 m ahead and
  // 1 m left of it sits at map (10 - 1, 20 + 5, 1.8 - 0.8) heading north.
  DetectedBox b = car(5.0, 1.0, -0.8, 0.0);
  b.position_covariance = {1, 0, 0, 0, 4, 0, 0, 0, 9};
  const DetectionArray f = frame_at(Pose3D{10, 20, 1.8, 0, 0, kPi / 2}, {b});
  std::vector<MapBox> out;
  RejectionCounts rejected;
  ASSERT_TRUE(cooptraj::pipeline::project_frame(f, 3, ProjectionConfig{}, out, rejected).is_ok());
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].box.center_x, 9.0, kTol);
  EXPECT_NEAR(out[0].box.center_y, 25.0, kTol);
  EXPECT_NEAR(out[0].box.center_z, 1.0, kTol);
  EXPECT_NEAR(out[0].box.yaw, kPi / 2, kTol);
  // Covariance rotated: the LiDAR's x variance (1) becomes the map's y variance.
  EXPECT_NEAR(out[0].box.position_covariance[0], 4.0, kTol);
  EXPECT_NEAR(out[0].box.position_covariance[4], 1.0, kTol);
  EXPECT_NEAR(out[0].box.position_covariance[8], 9.0, kTol);
  EXPECT_EQ(out[0].agent_index, 3U);
  EXPECT_EQ(out[0].capture_ns, f.header.sensor_stamp_ns);
  EXPECT_EQ(out[0].box.length, b.length);
  EXPECT_EQ(rejected.total_boxes(), 0U);
}

TEST(Projection, RollOfTheSensorPoseIsApplied) {
  // Rolled by +90 deg about x: the LiDAR's +y axis points up in the map.
  const DetectionArray f = frame_at(Pose3D{0, 0, 0, kPi / 2, 0, 0}, {car(3.0, 2.0, 0.0)});
  std::vector<MapBox> out;
  RejectionCounts rejected;
  ASSERT_TRUE(cooptraj::pipeline::project_frame(f, 0, ProjectionConfig{}, out, rejected).is_ok());
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].box.center_x, 3.0, kTol);
  EXPECT_NEAR(out[0].box.center_y, 0.0, kTol);
  EXPECT_NEAR(out[0].box.center_z, 2.0, kTol);
}

TEST(Projection, PaperProjectionEquationExpressesCav1BoxesInCav2Frame) {
  // CAV1 at the map origin heading east; CAV2 at (10, 0) heading west.
  const Pose3D T_map_cav1{0, 0, 0, 0, 0, 0};
  const Pose3D T_map_cav2{10, 0, 0, 0, 0, kPi};
  const DetectionArray f = frame_at(T_map_cav1, {car(20.0, 1.0, 0.0, 0.3)});
  const std::vector<DetectedBox> in_cav2 = cooptraj::pipeline::project_between_agents(f, T_map_cav2);
  ASSERT_EQ(in_cav2.size(), 1U);
  // Map (20, 1) is 10 m behind CAV2 and 1 m to its right.
  EXPECT_NEAR(in_cav2[0].center_x, -10.0, kTol);
  EXPECT_NEAR(in_cav2[0].center_y, -1.0, kTol);
  EXPECT_NEAR(in_cav2[0].yaw, cooptraj::wrap_angle(0.3 - kPi), kTol);
  // Same as T_CAV1^CAV2 = (T_CAV2^m)^-1 T_CAV1^m written out with 3D poses.
  const Pose3D p1{3, -4, 0.5, 0.02, -0.03, 0.7};
  const Pose3D p2{-20, 15, 1.0, -0.01, 0.04, -2.1};
  const DetectionArray g = frame_at(p1, {car(12.0, -3.0, -1.0, 0.1)});
  const cooptraj::Pose T = cooptraj::make_pose(p2).inverse() * cooptraj::make_pose(p1);
  const DetectedBox expected = cooptraj::transform_box(T, g.boxes[0]);
  const DetectedBox got = cooptraj::pipeline::project_between_agents(g, p2)[0];
  EXPECT_NEAR(got.center_x, expected.center_x, kTol);
  EXPECT_NEAR(got.center_y, expected.center_y, kTol);
  EXPECT_NEAR(got.center_z, expected.center_z, kTol);
  EXPECT_NEAR(got.yaw, expected.yaw, kTol);
}

TEST(Projection, MapBatchExpressedInAnAgentFrameMatchesTheDirectProjection) {
  const Pose3D T_map_cav1{3, -4, 0.5, 0.02, -0.03, 0.7};
  const Pose3D T_map_cav2{-20, 15, 1.0, -0.01, 0.04, -2.1};
  const DetectionArray f = frame_at(T_map_cav1, {car(12.0, -3.0, -1.0, 0.1), car(-7.0, 8.0, -1.2, 2.0)});
  std::vector<MapBox> out;
  RejectionCounts rejected;
  ASSERT_TRUE(cooptraj::pipeline::project_frame(f, 0, ProjectionConfig{}, out, rejected).is_ok());
  cooptraj::tracking::DetectionBatch batch;
  batch.stamp_ns = 42;
  for (const MapBox& m : out) {
    cooptraj::tracking::Detection d;
    d.x = m.box.center_x;
    d.y = m.box.center_y;
    d.z = m.box.center_z;
    d.yaw = m.box.yaw;
    d.length = m.box.length;
    batch.detections.push_back(d);
  }
  const auto in_cav2 = cooptraj::pipeline::express_in_frame(batch, cooptraj::make_pose(T_map_cav2));
  const auto direct = cooptraj::pipeline::project_between_agents(f, T_map_cav2);
  ASSERT_EQ(in_cav2.detections.size(), 2U);
  EXPECT_EQ(in_cav2.stamp_ns, 42);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(in_cav2.detections[i].x, direct[i].center_x, kTol);
    EXPECT_NEAR(in_cav2.detections[i].y, direct[i].center_y, kTol);
    EXPECT_NEAR(in_cav2.detections[i].z, direct[i].center_z, kTol);
    // Headings of upright boxes are re-projected onto each frame's ground
    // plane, so two steps through the map and one direct step differ at the
    // order of tilt^2 (here ~1e-3 rad for 2-4 cm-rad of roll/pitch).
    EXPECT_NEAR(cooptraj::wrap_angle(in_cav2.detections[i].yaw - direct[i].yaw), 0.0, 2e-3);
  }
}

TEST(Projection, ImplausibleBoxesAreRejectedByReasonAndTheRestKept) {
  std::vector<DetectedBox> boxes;
  boxes.push_back(car(10, 0));                          // kept
  boxes.push_back(car(kNaN, 0));                        // non-finite
  DetectedBox nan_cov = car(12, 0);
  nan_cov.position_covariance[4] = kNaN;
  boxes.push_back(nan_cov);                             // non-finite
  DetectedBox long_box = car(14, 0);
  long_box.length = 120.0;
  boxes.push_back(long_box);                            // absurd size
  DetectedBox flat = car(16, 0);
  flat.width = 0.0;
  boxes.push_back(flat);                                // absurd size
  DetectedBox score = car(18, 0);
  score.score = 1.5F;
  boxes.push_back(score);                               // bad score
  boxes.push_back(car(900.0, 0));                       // out of range
  boxes.push_back(car(20, 0));                          // kept
  const DetectionArray f = frame_at(Pose3D{}, boxes);
  std::vector<MapBox> out;
  RejectionCounts rejected;
  ASSERT_TRUE(cooptraj::pipeline::project_frame(f, 0, ProjectionConfig{}, out, rejected).is_ok());
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].box_index, 0U);
  EXPECT_EQ(out[1].box_index, 7U);
  EXPECT_EQ(rejected[BoxRejection::kNonFinite], 2U);
  EXPECT_EQ(rejected[BoxRejection::kAbsurdSize], 2U);
  EXPECT_EQ(rejected[BoxRejection::kBadScore], 1U);
  EXPECT_EQ(rejected[BoxRejection::kOutOfRange], 1U);
  EXPECT_EQ(rejected.total_boxes(), 6U);
}

TEST(Projection, NonFinitePoseRejectsTheWholeFrame) {
  const DetectionArray f = frame_at(Pose3D{0, 0, 0, 0, kNaN, 0}, {car(10, 0), car(20, 0)});
  std::vector<MapBox> out;
  RejectionCounts rejected;
  EXPECT_FALSE(cooptraj::pipeline::project_frame(f, 0, ProjectionConfig{}, out, rejected).is_ok());
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(rejected[FrameRejection::kNonFinitePose], 1U);
  EXPECT_EQ(rejected.boxes_in_rejected_frames, 2U);
}

TEST(Projection, RawUtmPoseInAnOriginShiftedMapIsRejected) {
  // An agent publishing raw UTM (easting ~370 km, northing ~3770 km) while
  // the map subtracts an origin near the test site.
  const DetectionArray f = frame_at(Pose3D{369'000.0, 3'770'000.0, 100.0, 0, 0, 0}, {car(10, 0)});
  std::vector<MapBox> out;
  RejectionCounts rejected;
  const auto s = cooptraj::pipeline::project_frame(f, 0, ProjectionConfig{}, out, rejected);
  EXPECT_EQ(s.code(), cooptraj::StatusCode::kOutOfRange);
  EXPECT_EQ(rejected[FrameRejection::kPoseOutsideMap], 1U);
  // The same pose is fine for a map area centred there.
  ProjectionConfig c;
  c.map_center_m = {369'500.0, 3'770'200.0};
  EXPECT_FALSE(cooptraj::pipeline::check_sensor_pose(f.sensor_pose, c).has_value());
}

TEST(Projection, InvalidLimitsAreAConfigError) {
  ProjectionConfig c;
  c.max_box_width_m = 0.01;
  EXPECT_THROW(cooptraj::pipeline::validate(c), cooptraj::ConfigError);
}

}  // namespace
