// The one set of angle wraps (common/core angles.hpp): ranges, their closed
// ends, exactness in range, far inputs and non-finite inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "cooptraj/common/angles.hpp"

namespace cooptraj {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Angles, WrapAngleKeepsInRangeValuesExactlyAndClosesAtPi) {
  for (const double a : {0.0, 0.1, -0.1, 3.0, -3.0, kPi, std::nextafter(-kPi, 0.0)}) EXPECT_EQ(wrap_angle(a), a);
  EXPECT_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-7 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrap_angle(std::nan(""))));
}

TEST(Angles, EveryWrapLandsInItsRangeAndDiffersByWholeTurns) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> any(-1e4, 1e4);
  for (int i = 0; i < 10000; ++i) {
    const double a = any(rng);
    const double r = wrap_angle(a);
    EXPECT_GT(r, -kPi);
    EXPECT_LE(r, kPi);
    EXPECT_NEAR(std::remainder(a - r, 2 * kPi), 0.0, 1e-9);
    const double axis = wrap_axis_angle(a);
    EXPECT_GT(axis, -kPi / 2);
    EXPECT_LE(axis, kPi / 2);
    EXPECT_NEAR(std::remainder(a - axis, kPi), 0.0, 1e-9);
    const double deg = wrap_degrees(a);
    EXPECT_GT(deg, -180.0);
    EXPECT_LE(deg, 180.0);
    EXPECT_NEAR(std::remainder(a - deg, 360.0), 0.0, 1e-9);
    const double azimuth = wrap_degrees_360(a);
    EXPECT_GE(azimuth, 0.0);
    EXPECT_LT(azimuth, 360.0);
    EXPECT_NEAR(std::remainder(a - azimuth, 360.0), 0.0, 1e-9);
  }
}

TEST(Angles, DegreeAndAxisWrapsAtTheirEnds) {
  EXPECT_EQ(wrap_degrees(180.0), 180.0);
  EXPECT_EQ(wrap_degrees(-180.0), 180.0);
  EXPECT_EQ(wrap_degrees(540.0), 180.0);
  EXPECT_EQ(wrap_degrees_360(360.0), 0.0);
  EXPECT_EQ(wrap_degrees_360(-90.0), 270.0);
  EXPECT_EQ(wrap_degrees_360(-1e-20), 0.0);  // 360 - 1e-20 rounds to 360: still in [0, 360)
  EXPECT_NEAR(wrap_axis_angle(kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_axis_angle(-kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_axis_angle(3 * kPi / 4), -kPi / 4, 1e-15);
}

}  // namespace
}  // namespace cooptraj
