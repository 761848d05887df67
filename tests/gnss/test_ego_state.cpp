#include <gtest/gtest.h>

#include <cmath>

#include "cooptraj/gnss/ego_state.hpp"

namespace cooptraj::gnss {
namespace {

GnssSample position(TimestampNs t, double lat = 34.0689, double lon = -118.4452) {
  GnssSample s;
  s.message = "BESTPOS";
  s.content = content::kPosition | content::kPositionCovariance;
  s.has_sensor_time = true;
  s.sensor_stamp_ns = t;
  s.has_receive_time = true;
  s.receive_stamp_ns = t + 30 * kNsPerMs;
  s.latitude_deg = lat;
  s.longitude_deg = lon;
  s.height_m = 100.0;
  s.position_covariance_enu_m2 = {1, 0, 0, 0, 2, 0, 0, 0, 3};
  s.fix_quality = FixQuality::kRtkFixed;
  return s;
}

GnssSample velocity(TimestampNs t) {
  GnssSample s;
  s.message = "BESTVEL";
  s.content = content::kVelocity;
  s.has_sensor_time = true;
  s.sensor_stamp_ns = t;
  s.velocity_east_mps = 1;
  s.velocity_north_mps = 2;
  s.velocity_up_mps = 0;
  s.fix_quality = FixQuality::kSingle;
  return s;
}

TEST(EgoStateBuilder, PositionGetsUtmAndRecentVelocity) {
  EgoStateBuilder b(EgoStateConfig{});
  EXPECT_FALSE(b.add(velocity(1000 * kNsPerMs)).has_value());
  const auto r = b.add(position(1100 * kNsPerMs));
  ASSERT_TRUE(r && *r);
  const EgoOutput& o = r->value();
  EXPECT_TRUE(o.has_velocity);
  EXPECT_FALSE(o.has_attitude);
  EXPECT_EQ(o.state.utm_zone, 11);
  EXPECT_TRUE(o.state.utm_north);
  EXPECT_NEAR(o.state.utm_x, 366000, 2000);  // UCLA lies near easting 366 km, zone 11
  EXPECT_DOUBLE_EQ(o.state.velocity_north, 2.0);
  EXPECT_EQ(o.state.header.sensor_stamp_ns, 1100 * kNsPerMs);
  EXPECT_EQ(o.state.position_covariance[4], 2.0);
  EXPECT_EQ(o.source_message, "BESTPOS");
}

TEST(EgoStateBuilder, StaleAuxiliaryDataIsNotMerged) {
  EgoStateBuilder b(EgoStateConfig{});
  (void)b.add(velocity(0));
  const auto r = b.add(position(2 * kNsPerSecond));
  ASSERT_TRUE(r && *r);
  EXPECT_FALSE(r->value().has_velocity);
  EXPECT_TRUE(std::isnan(r->value().state.velocity_east));
}

TEST(EgoStateBuilder, ReceiveStampWhenConfiguredAndFallbackWhenSensorTimeMissing) {
  EgoStateConfig c;
  c.stamp = StampSource::kReceive;
  EgoStateBuilder b(c);
  const auto r = b.add(position(kNsPerSecond));
  ASSERT_TRUE(r && *r);
  EXPECT_EQ(r->value().stamp_ns, kNsPerSecond + 30 * kNsPerMs);

  EgoStateConfig strict;
  strict.fallback_to_other = false;
  EgoStateBuilder b2(strict);
  auto p = position(kNsPerSecond);
  p.has_sensor_time = false;
  const auto rejected = b2.add(p);
  ASSERT_TRUE(rejected.has_value());
  EXPECT_EQ(rejected->status().code(), StatusCode::kUnavailable);
  EgoStateBuilder b3(EgoStateConfig{});
  EXPECT_EQ(b3.add(p)->value().stamp_ns, kNsPerSecond + 30 * kNsPerMs);
}

TEST(EgoStateBuilder, NoFixIsRejectedUnlessIncluded) {
  EgoStateBuilder b(EgoStateConfig{});
  auto p = position(0);
  p.fix_quality = FixQuality::kNone;
  EXPECT_EQ(b.add(p)->status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(b.stats().no_fix, 1U);
  EgoStateConfig include;
  include.include_no_fix = true;
  EgoStateBuilder all(include);
  EXPECT_TRUE(all.add(p)->is_ok());
}

TEST(EgoStateBuilder, MapFramePoseUsesGridConvergence) {
  geodesy::MapFrameConfig mc;
  mc.origin = {34.0689, -118.4452, 100.0};
  EgoStateBuilder b(EgoStateConfig{}, geodesy::MapFrame(mc));
  auto p = position(0, 34.0689, -118.4452);
  p.content |= content::kAttitude;
  p.roll_rad = 0.01;
  p.pitch_rad = -0.02;
  p.yaw_rad = 0.3;
  const auto r = b.add(p);
  ASSERT_TRUE(r && *r);
  const EgoOutput& o = r->value();
  ASSERT_TRUE(o.has_map_pose);
  EXPECT_NEAR(o.T_map_body.translation().norm(), 0.0, 1e-6);  // at the origin
  // Zone 11 central meridian is -117: west of it the grid convergence is negative, ~ dlon*sin(lat).
  const double expected_convergence = deg_to_rad(-118.4452 + 117.0) * std::sin(deg_to_rad(34.0689));
  EXPECT_NEAR(o.map_yaw_rad - 0.3, expected_convergence, 1e-4);
  EXPECT_DOUBLE_EQ(o.state.yaw, 0.3);  // EgoState keeps the ENU yaw
}

TEST(EgoStateBuilder, PositionOutsideUtmIsRejected) {
  EgoStateBuilder b(EgoStateConfig{});
  EXPECT_FALSE(b.add(position(0, 89.0, 0.0))->is_ok());
  EXPECT_EQ(b.stats().bad_position, 1U);
}

}  // namespace
}  // namespace cooptraj::gnss
