// Unit tests of FrameBuilder (edge_agent/lib/frame_builder): the LiDAR pose it
// puts on each DetectionArray (T_map_lidar = T_map_base * T_base_lidar), the
// ego state and the message headers. Everything in memory.

#include "cooptraj/edge/frame_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace {

using cooptraj::DetectedBox;
using cooptraj::FixQuality;
using cooptraj::ObjectClass;
using cooptraj::Pose3D;
using cooptraj::StatusCode;
using cooptraj::edge::FrameBuilder;
using cooptraj::edge::FrameBuilderConfig;
using cooptraj::edge::FrameMessages;
using cooptraj::edge::ScriptedFrame;
namespace geodesy = cooptraj::geodesy;

constexpr double kPi = std::numbers::pi;
constexpr double kHalfPi = std::numbers::pi / 2.0;
/// Position tolerance [m]: local ENU of the origin itself is zero up to rounding.
constexpr double kTolM = 1e-6;
/// Angle tolerance [rad].
constexpr double kTolRad = 1e-9;

const geodesy::GeoPoint kOrigin{34.0689, -118.4452, 100.0};

geodesy::MapFrame local_enu_frame() {
  geodesy::MapFrameConfig config;
  config.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  config.origin = kOrigin;
  return geodesy::MapFrame(config);
}

FrameBuilderConfig builder_config(const Pose3D& lidar_mount) {
  FrameBuilderConfig config;
  config.agent_id = "cav7";
  config.lidar_frame_id = "lidar_top";
  config.lidar_mount = lidar_mount;
  config.position_sigma_m = 0.05;
  config.fix_quality = FixQuality::kRtkFloat;
  return config;
}

/// A frame with the ego at `fix`, heading `yaw` (ENU), and the given boxes.
ScriptedFrame frame_at(const geodesy::GeoPoint& fix, double yaw, std::vector<DetectedBox> boxes = {}) {
  ScriptedFrame frame;
  frame.t_ns = 0;
  frame.ego.latitude_deg = fix.latitude_deg;
  frame.ego.longitude_deg = fix.longitude_deg;
  frame.ego.altitude_m = fix.altitude_m;
  frame.ego.yaw = yaw;
  frame.boxes = std::move(boxes);
  return frame;
}

DetectedBox box_at(double x, double y, double z, double yaw = 0.0) {
  DetectedBox b;
  b.center_x = x;
  b.center_y = y;
  b.center_z = z;
  b.length = 4.5;
  b.width = 1.8;
  b.height = 1.5;
  b.yaw = yaw;
  b.score = 0.75F;
  b.class_label = ObjectClass::kCar;
  b.point_count = 33;
  return b;
}

TEST(FrameBuilder, SensorPoseIsEgoPoseTimesLidarMount) {
  // Ego at the map origin heading north (yaw 90 deg ENU); LiDAR 1 m ahead, 2 m up.
  // Map position of the LiDAR: Rz(90) * (1, 0, 2) = (0, 1, 2); its yaw 90 deg.
  FrameBuilder builder(builder_config(Pose3D{1.0, 0.0, 2.0, 0.0, 0.0, 0.0}), local_enu_frame());
  const auto result = builder.build(frame_at(kOrigin, kHalfPi), 1'000, 2'000);
  ASSERT_TRUE(result) << result.status().to_string();
  const Pose3D& pose = result->detections.sensor_pose;
  EXPECT_NEAR(pose.x, 0.0, kTolM);
  EXPECT_NEAR(pose.y, 1.0, kTolM);
  EXPECT_NEAR(pose.z, 2.0, kTolM);
  EXPECT_NEAR(pose.roll, 0.0, kTolRad);
  EXPECT_NEAR(pose.pitch, 0.0, kTolRad);
  EXPECT_NEAR(pose.yaw, kHalfPi, kTolRad);
}

TEST(FrameBuilder, BoxProjectedThroughSensorPoseLandsWhereHandComputed) {
  // A box 10 m ahead of the LiDAR: (0, 1, 2) + Rz(90) * (10, 0, 0) = (0, 11, 2),
  // heading 0 in the LiDAR frame -> 90 deg in the map.
  FrameBuilder builder(builder_config(Pose3D{1.0, 0.0, 2.0, 0.0, 0.0, 0.0}), local_enu_frame());
  const auto result = builder.build(frame_at(kOrigin, kHalfPi, {box_at(10.0, 0.0, 0.0)}), 1'000, 2'000);
  ASSERT_TRUE(result) << result.status().to_string();
  ASSERT_EQ(result->detections.boxes.size(), 1u);
  const DetectedBox in_map =
      cooptraj::transform_box(cooptraj::make_pose(result->detections.sensor_pose), result->detections.boxes[0]);
  EXPECT_NEAR(in_map.center_x, 0.0, kTolM);
  EXPECT_NEAR(in_map.center_y, 11.0, kTolM);
  EXPECT_NEAR(in_map.center_z, 2.0, kTolM);
  EXPECT_NEAR(in_map.yaw, kHalfPi, kTolRad);
}

TEST(FrameBuilder, LidarMountRotationComposesWithEgoHeading) {
  // LiDAR mounted backwards (yaw 180 deg) at (1, 0, 2); ego heading north.
  // LiDAR yaw in the map = 90 + 180 = 270 = -90 deg; a box 10 m ahead of the
  // LiDAR lies south of it: (0, 1, 2) + Rz(-90) * (10, 0, 0) = (0, -9, 2).
  FrameBuilder builder(builder_config(Pose3D{1.0, 0.0, 2.0, 0.0, 0.0, kPi}), local_enu_frame());
  const auto result = builder.build(frame_at(kOrigin, kHalfPi, {box_at(10.0, 0.0, 0.0)}), 1'000, 2'000);
  ASSERT_TRUE(result) << result.status().to_string();
  const Pose3D& pose = result->detections.sensor_pose;
  EXPECT_NEAR(pose.x, 0.0, kTolM);
  EXPECT_NEAR(pose.y, 1.0, kTolM);
  EXPECT_NEAR(pose.z, 2.0, kTolM);
  EXPECT_NEAR(pose.yaw, -kHalfPi, kTolRad);
  const DetectedBox in_map =
      cooptraj::transform_box(cooptraj::make_pose(pose), result->detections.boxes.at(0));
  EXPECT_NEAR(in_map.center_x, 0.0, kTolM);
  EXPECT_NEAR(in_map.center_y, -9.0, kTolM);
  EXPECT_NEAR(in_map.center_z, 2.0, kTolM);
}

TEST(FrameBuilder, SensorPoseFollowsTheEgoAwayFromTheOrigin) {
  // The ego 30 m east and 40 m north of the origin, heading east; LiDAR at (1, 0, 2).
  const geodesy::MapFrame map = local_enu_frame();
  const geodesy::GeoPoint fix = map.to_geo(Eigen::Vector3d(30.0, 40.0, 0.0));
  FrameBuilder builder(builder_config(Pose3D{1.0, 0.0, 2.0, 0.0, 0.0, 0.0}), map);
  const auto result = builder.build(frame_at(fix, 0.0), 1'000, 2'000);
  ASSERT_TRUE(result) << result.status().to_string();
  const Pose3D& pose = result->detections.sensor_pose;
  // 50 m from the origin the local east differs from the origin's by ~1e-5 rad.
  EXPECT_NEAR(pose.x, 31.0, 1e-3);
  EXPECT_NEAR(pose.y, 40.0, 1e-3);
  EXPECT_NEAR(pose.z, 2.0, 1e-3);
  EXPECT_NEAR(pose.yaw, 0.0, 1e-4);
}

TEST(FrameBuilder, HeadersCarryAgentStampsFramesAndIncreasingSequence) {
  FrameBuilder builder(builder_config(Pose3D{}), local_enu_frame());
  for (std::uint32_t i = 0; i < 4; ++i) {
    const cooptraj::TimestampNs sensor_ns = 1'700'000'000'000'000'000 + i * 100'000'000LL;
    const cooptraj::TimestampNs receive_ns = sensor_ns + 12'345'678;
    const auto result = builder.build(frame_at(kOrigin, 0.0), sensor_ns, receive_ns);
    ASSERT_TRUE(result) << result.status().to_string();
    for (const auto* header : {&result->ego.header, &result->detections.header}) {
      EXPECT_EQ(header->agent_id, "cav7");
      EXPECT_EQ(header->sensor_stamp_ns, sensor_ns);
      EXPECT_EQ(header->receive_stamp_ns, receive_ns);
      EXPECT_EQ(header->sequence_number, i);
    }
    EXPECT_EQ(result->ego.header.frame_id, "map");
    EXPECT_EQ(result->detections.header.frame_id, "lidar_top");
  }
}

TEST(FrameBuilder, SequenceKeepsIncreasingAfterAFailedFrame) {
  FrameBuilder builder(builder_config(Pose3D{}), local_enu_frame());
  const auto first = builder.build(frame_at(kOrigin, 0.0), 1, 2);
  const auto failed = builder.build(frame_at(kOrigin, std::numeric_limits<double>::quiet_NaN()), 3, 4);
  const auto second = builder.build(frame_at(kOrigin, 0.0), 5, 6);
  ASSERT_TRUE(first);
  EXPECT_FALSE(failed);
  ASSERT_TRUE(second);
  EXPECT_GT(second->ego.header.sequence_number, first->ego.header.sequence_number);
  EXPECT_GT(second->detections.header.sequence_number, first->detections.header.sequence_number);
}

TEST(FrameBuilder, BoxesArePassedOnUnchangedInTheLidarFrame) {
  FrameBuilder builder(builder_config(Pose3D{1.0, 0.0, 2.0, 0.0, 0.0, 0.0}), local_enu_frame());
  const std::vector<DetectedBox> boxes = {box_at(10.0, 0.0, 0.0, 0.1), box_at(-3.0, 4.0, 0.5, -2.0)};
  const auto result = builder.build(frame_at(kOrigin, kHalfPi, boxes), 1, 2);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->detections.boxes, boxes);
}

TEST(FrameBuilder, EgoUtmFieldsAgreeWithGeodesy) {
  const geodesy::GeoPoint fix{34.0701, -118.4430, 120.5};
  FrameBuilder builder(builder_config(Pose3D{}), local_enu_frame());
  const auto result = builder.build(frame_at(fix, 0.3), 1, 2);
  ASSERT_TRUE(result) << result.status().to_string();
  const geodesy::UtmPoint utm = geodesy::to_utm(fix);
  const cooptraj::EgoState& ego = result->ego;
  EXPECT_DOUBLE_EQ(ego.utm_x, utm.easting_m);
  EXPECT_DOUBLE_EQ(ego.utm_y, utm.northing_m);
  EXPECT_DOUBLE_EQ(ego.utm_z, utm.altitude_m);
  EXPECT_EQ(ego.utm_zone, utm.zone);
  EXPECT_EQ(ego.utm_zone, 11);
  EXPECT_EQ(ego.utm_north, utm.north);
  EXPECT_TRUE(ego.utm_north);
  EXPECT_DOUBLE_EQ(ego.latitude_deg, fix.latitude_deg);
  EXPECT_DOUBLE_EQ(ego.longitude_deg, fix.longitude_deg);
  EXPECT_DOUBLE_EQ(ego.altitude_m, fix.altitude_m);
}

TEST(FrameBuilder, EgoUtmFieldsUseTheSouthernHemisphereConvention) {
  const geodesy::GeoPoint fix{-33.8688, 151.2093, 5.0};
  geodesy::MapFrameConfig config;
  config.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  config.origin = fix;
  FrameBuilder builder(builder_config(Pose3D{}), geodesy::MapFrame(config));
  const auto result = builder.build(frame_at(fix, 0.0), 1, 2);
  ASSERT_TRUE(result) << result.status().to_string();
  const geodesy::UtmPoint utm = geodesy::to_utm(fix);
  EXPECT_DOUBLE_EQ(result->ego.utm_x, utm.easting_m);
  EXPECT_DOUBLE_EQ(result->ego.utm_y, utm.northing_m);
  EXPECT_EQ(result->ego.utm_zone, 56);
  EXPECT_FALSE(result->ego.utm_north);
}

TEST(FrameBuilder, EgoStateCarriesAttitudeVelocityAndConfiguredQuality) {
  FrameBuilder builder(builder_config(Pose3D{}), local_enu_frame());
  ScriptedFrame frame = frame_at(kOrigin, kHalfPi);
  frame.ego.speed_mps = 5.0;
  frame.ego.yaw_rate = 0.2;
  const auto result = builder.build(frame, 1, 2);
  ASSERT_TRUE(result) << result.status().to_string();
  const cooptraj::EgoState& ego = result->ego;
  EXPECT_NEAR(ego.roll, 0.0, kTolRad);
  EXPECT_NEAR(ego.pitch, 0.0, kTolRad);
  EXPECT_NEAR(ego.yaw, kHalfPi, kTolRad);  // at the origin the map yaw is the ENU yaw
  EXPECT_NEAR(ego.velocity_east, 0.0, 1e-12);
  EXPECT_NEAR(ego.velocity_north, 5.0, 1e-12);
  EXPECT_NEAR(ego.velocity_up, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(ego.yaw_rate, 0.2);
  EXPECT_EQ(ego.fix_quality, FixQuality::kRtkFloat);
  const double var = 0.05 * 0.05;
  const cooptraj::Covariance3 expected{var, 0, 0, 0, var, 0, 0, 0, 4 * var};
  EXPECT_EQ(ego.position_covariance, expected);
}

TEST(FrameBuilder, FixOutsideForcedUtmZoneGivesOutOfRangeInsteadOfThrowing) {
  // Map frame: UTM zone 11 forced (central meridian -117 deg). MapFrame accepts
  // at most kMaxZoneOffsetDeg = 10 deg from it; -100 deg is 17 deg away.
  geodesy::MapFrameConfig config;
  config.kind = geodesy::MapFrameConfig::Kind::kUtm;
  config.origin = kOrigin;
  config.utm_zone = 11;
  FrameBuilder builder(builder_config(Pose3D{}), geodesy::MapFrame(config));

  const auto inside = builder.build(frame_at(kOrigin, 0.0), 1, 2);
  EXPECT_TRUE(inside) << inside.status().to_string();

  std::optional<cooptraj::Result<FrameMessages>> outside;
  EXPECT_NO_THROW(outside.emplace(builder.build(frame_at({34.0, -100.0, 0.0}, 0.0), 3, 4)));
  ASSERT_TRUE(outside.has_value());
  EXPECT_FALSE(*outside);
  EXPECT_EQ(outside->status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(outside->status().message().find("zone 11"), std::string::npos) << outside->status().message();
}

TEST(FrameBuilder, FixInAnAdjacentZoneIsPlacedInTheForcedZone) {
  // 4 deg past the zone 11 edge is still within the 10 deg band: the map pose
  // is made, while the ego's UTM fields use the fix's own standard zone (12).
  geodesy::MapFrameConfig config;
  config.kind = geodesy::MapFrameConfig::Kind::kUtm;
  config.origin = kOrigin;
  config.utm_zone = 11;
  FrameBuilder builder(builder_config(Pose3D{}), geodesy::MapFrame(config));
  const geodesy::GeoPoint fix{34.0, -110.0, 0.0};
  const auto result = builder.build(frame_at(fix, 0.0), 1, 2);
  ASSERT_TRUE(result) << result.status().to_string();
  EXPECT_EQ(result->ego.utm_zone, 12);
  EXPECT_DOUBLE_EQ(result->ego.utm_x, geodesy::to_utm(fix).easting_m);
}

TEST(FrameBuilder, FixOutsideUtmLatitudesFailsEvenInALocalEnuFrame) {
  // The local ENU map could place it, but the ego's UTM fields cannot be filled.
  geodesy::MapFrameConfig config;
  config.kind = geodesy::MapFrameConfig::Kind::kLocalEnu;
  config.origin = {85.0, 10.0, 0.0};
  FrameBuilder builder(builder_config(Pose3D{}), geodesy::MapFrame(config));
  const auto result = builder.build(frame_at({85.0, 10.0, 0.0}, 0.0), 1, 2);
  EXPECT_FALSE(result);
  EXPECT_EQ(result.status().code(), StatusCode::kOutOfRange);
}

TEST(FrameBuilder, NonFiniteFixOrAttitudeGivesInvalidArgument) {
  FrameBuilder builder(builder_config(Pose3D{}), local_enu_frame());
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  ScriptedFrame bad_lat = frame_at(kOrigin, 0.0);
  bad_lat.ego.latitude_deg = kNaN;
  ScriptedFrame bad_alt = frame_at(kOrigin, 0.0);
  bad_alt.ego.altitude_m = std::numeric_limits<double>::infinity();
  ScriptedFrame bad_roll = frame_at(kOrigin, 0.0);
  bad_roll.ego.roll = kNaN;
  ScriptedFrame bad_lat_range = frame_at(kOrigin, 0.0);
  bad_lat_range.ego.latitude_deg = 91.0;
  for (const ScriptedFrame* frame : {&bad_lat, &bad_alt, &bad_roll, &bad_lat_range}) {
    const auto result = builder.build(*frame, 1, 2);
    EXPECT_FALSE(result);
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument) << result.status().to_string();
  }
}

}  // namespace
