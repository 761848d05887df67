#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cooptraj/tracking/motion_model.hpp"

namespace cooptraj::tracking {
namespace {

StateVector moving_state() {
  StateVector x = StateVector::Zero();
  x(kX) = 10.0;
  x(kY) = -2.0;
  x(kZ) = 1.0;
  x(kYaw) = 0.3;
  x(kLength) = 4.5;
  x(kWidth) = 1.8;
  x(kHeight) = 1.5;
  x(kVx) = 3.0;
  x(kVy) = 4.0;
  x(kVz) = 0.5;
  x(kAx) = 1.0;
  x(kAy) = -2.0;
  return x;
}

TEST(MotionModel, ConstantVelocityMovesByVelocityTimesDt) {
  StateVector x = moving_state();
  StateMatrix F, Q;
  predict_state(MotionModel::kConstantVelocity, ProcessNoise{}, 0.5, x, F, Q);
  EXPECT_NEAR(x(kX), 11.5, 1e-12);   // 10 + 3 * 0.5
  EXPECT_NEAR(x(kY), 0.0, 1e-12);    // -2 + 4 * 0.5
  EXPECT_NEAR(x(kZ), 1.25, 1e-12);   // 1 + 0.5 * 0.5
  EXPECT_NEAR(x(kVx), 3.0, 1e-12);
  EXPECT_NEAR(x(kAx), 0.0, 1e-12);   // unused by CV
  EXPECT_NEAR(x(kYaw), 0.3, 1e-12);
  EXPECT_NEAR(x(kLength), 4.5, 1e-12);
  // White-acceleration noise: q dt^3/3, q dt^2/2, q dt.
  const ProcessNoise n;
  EXPECT_NEAR(Q(kX, kX), n.acceleration * 0.125 / 3.0, 1e-12);
  EXPECT_NEAR(Q(kX, kVx), n.acceleration * 0.25 / 2.0, 1e-12);
  EXPECT_NEAR(Q(kVx, kVx), n.acceleration * 0.5, 1e-12);
  EXPECT_NEAR(Q(kYaw, kYaw), n.yaw * 0.5, 1e-12);
}

TEST(MotionModel, ConstantAccelerationIntegratesAcceleration) {
  StateVector x = moving_state();
  StateMatrix F, Q;
  predict_state(MotionModel::kConstantAcceleration, ProcessNoise{}, 2.0, x, F, Q);
  EXPECT_NEAR(x(kX), 10.0 + 3.0 * 2.0 + 0.5 * 1.0 * 4.0, 1e-12);   // 18
  EXPECT_NEAR(x(kY), -2.0 + 4.0 * 2.0 + 0.5 * -2.0 * 4.0, 1e-12);  // 2
  EXPECT_NEAR(x(kVx), 5.0, 1e-12);
  EXPECT_NEAR(x(kVy), 0.0, 1e-12);
  EXPECT_NEAR(x(kAx), 1.0, 1e-12);
  EXPECT_NEAR(Q(kX, kX), ProcessNoise{}.jerk * 32.0 / 20.0, 1e-12);  // q dt^5 / 20
}

TEST(MotionModel, CtrvQuarterTurnEndsOnTheCircle) {
  StateVector x = StateVector::Zero();
  x(kVx) = 10.0;  // heading east at 10 m/s, turning left at pi/2 rad/s
  x(kYawRate) = std::numbers::pi / 2;
  StateMatrix F, Q;
  predict_state(MotionModel::kCtrv, ProcessNoise{}, 1.0, x, F, Q);
  // Radius v / w = 20 / pi; after a quarter turn: (r, r), velocity north.
  const double r = 20.0 / std::numbers::pi;
  EXPECT_NEAR(x(kX), r, 1e-9);
  EXPECT_NEAR(x(kY), r, 1e-9);
  EXPECT_NEAR(x(kVx), 0.0, 1e-9);
  EXPECT_NEAR(x(kVy), 10.0, 1e-9);
  EXPECT_NEAR(x(kYaw), std::numbers::pi / 2, 1e-12);
}

TEST(MotionModel, CtrvWithZeroTurnRateIsConstantVelocity) {
  StateVector a = moving_state(), b = moving_state();
  a(kAx) = a(kAy) = b(kAx) = b(kAy) = 0.0;
  StateMatrix F, Q;
  predict_state(MotionModel::kCtrv, ProcessNoise{}, 0.1, a, F, Q);
  predict_state(MotionModel::kConstantVelocity, ProcessNoise{}, 0.1, b, F, Q);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(MotionModel, CtrvJacobianMatchesFiniteDifferences) {
  StateVector x0 = moving_state();
  x0(kAx) = x0(kAy) = 0.0;
  x0(kYawRate) = 0.4;
  StateMatrix F, Q, unused_F, unused_Q;
  StateVector x = x0;
  predict_state(MotionModel::kCtrv, ProcessNoise{}, 0.7, x, F, Q);
  for (const int i : {int{kVx}, int{kVy}, int{kYawRate}, int{kX}}) {
    StateVector plus = x0, minus = x0;
    plus(i) += 1e-6;
    minus(i) -= 1e-6;
    predict_state(MotionModel::kCtrv, ProcessNoise{}, 0.7, plus, unused_F, unused_Q);
    predict_state(MotionModel::kCtrv, ProcessNoise{}, 0.7, minus, unused_F, unused_Q);
    const StateVector col = (plus - minus) / 2e-6;
    EXPECT_LT((col - F.col(i)).cwiseAbs().maxCoeff(), 1e-5) << "column " << i;
  }
}

TEST(MotionModel, NonPositiveDtLeavesStateUnchanged) {
  for (const MotionModel m : {MotionModel::kConstantVelocity, MotionModel::kConstantAcceleration, MotionModel::kCtrv}) {
    StateVector x = moving_state();
    StateMatrix F, Q;
    predict_state(m, ProcessNoise{}, 0.0, x, F, Q);
    EXPECT_EQ(x, moving_state());
    EXPECT_TRUE(F.isIdentity());
    EXPECT_TRUE(Q.isZero());
  }
}

TEST(MotionModel, ClearUnusedStatesZeroesAccelerationUnderConstantVelocity) {
  StateVector x = moving_state();
  StateMatrix P = StateMatrix::Identity();
  clear_unused_states(MotionModel::kConstantVelocity, x, P);
  EXPECT_EQ(x(kAx), 0.0);
  EXPECT_EQ(P(kAx, kAx), 0.0);
  EXPECT_EQ(x(kVx), 3.0);
  EXPECT_EQ(P(kVx, kVx), 1.0);
}

}  // namespace
}  // namespace cooptraj::tracking
