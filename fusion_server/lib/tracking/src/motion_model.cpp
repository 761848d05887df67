#include "cooptraj/tracking/motion_model.hpp"

#include <cmath>

namespace cooptraj::tracking {
namespace {

/// Discrete noise of a white-noise-driven chain of `order` integrators over dt
/// for one axis whose states sit at `idx[0..order]` (position first).
void add_integrator_noise(StateMatrix& Q, const int* idx, int order, double q, double dt) {
  // Q_ij = q * dt^(2n+1-i-j) / ((n-i)! (n-j)! (2n+1-i-j)), n = order, i,j = 0..n
  static constexpr double kFactorial[] = {1, 1, 2, 6};
  for (int i = 0; i <= order; ++i) {
    for (int j = 0; j <= order; ++j) {
      const int p = 2 * order + 1 - i - j;
      Q(idx[i], idx[j]) += q * std::pow(dt, p) / (kFactorial[order - i] * kFactorial[order - j] * p);
    }
  }
}

/// Coordinated-turn displacement coefficients: d = A(w dt) v, with
/// A = [[s/w, -(1-c)/w], [(1-c)/w, s/w]]; series for small w.
void turn_coefficients(double w, double dt, double& a, double& b) {
  const double th = w * dt;
  if (std::abs(th) < 1e-6) {
    a = dt * (1.0 - th * th / 6.0);      // sin(th)/w
    b = dt * (th / 2.0 - th * th * th / 24.0);  // (1-cos(th))/w
  } else {
    a = std::sin(th) / w;
    b = (1.0 - std::cos(th)) / w;
  }
}

}  // namespace

void predict_state(MotionModel model, const ProcessNoise& noise, double dt_s, StateVector& x, StateMatrix& F,
                   StateMatrix& Q) {
  F.setIdentity();
  Q.setZero();
  if (!(dt_s > 0.0)) return;
  const double dt = dt_s;
  const double dt2 = 0.5 * dt * dt;

  // Size: random walk in every model.
  for (const int i : {kLength, kWidth, kHeight}) Q(i, i) = noise.dimension * dt;
  // Vertical: constant velocity along z in every model.
  F(kZ, kVz) = dt;
  {
    const int idx[] = {kZ, kVz};
    add_integrator_noise(Q, idx, 1, noise.vertical_acceleration, dt);
  }
  F(kAz, kAz) = 0.0;

  switch (model) {
    case MotionModel::kConstantVelocity: {
      F(kX, kVx) = dt;
      F(kY, kVy) = dt;
      F(kAx, kAx) = F(kAy, kAy) = F(kYawRate, kYawRate) = 0.0;
      const int ix[] = {kX, kVx}, iy[] = {kY, kVy};
      add_integrator_noise(Q, ix, 1, noise.acceleration, dt);
      add_integrator_noise(Q, iy, 1, noise.acceleration, dt);
      Q(kYaw, kYaw) = noise.yaw * dt;
      x = F * x;
      break;
    }
    case MotionModel::kConstantAcceleration: {
      F(kX, kVx) = F(kY, kVy) = dt;
      F(kX, kAx) = F(kY, kAy) = dt2;
      F(kVx, kAx) = F(kVy, kAy) = dt;
      F(kYawRate, kYawRate) = 0.0;
      const int ix[] = {kX, kVx, kAx}, iy[] = {kY, kVy, kAy};
      add_integrator_noise(Q, ix, 2, noise.jerk, dt);
      add_integrator_noise(Q, iy, 2, noise.jerk, dt);
      Q(kYaw, kYaw) = noise.yaw * dt;
      x = F * x;
      break;
    }
    case MotionModel::kCtrv: {
      F(kAx, kAx) = F(kAy, kAy) = 0.0;
      const double w = x(kYawRate), vx = x(kVx), vy = x(kVy);
      double a = 0, b = 0;
      turn_coefficients(w, dt, a, b);
      const double c = std::cos(w * dt), s = std::sin(w * dt);
      // Linear in v for a given w.
      F(kX, kVx) = a;
      F(kX, kVy) = -b;
      F(kY, kVx) = b;
      F(kY, kVy) = a;
      F(kVx, kVx) = c;
      F(kVx, kVy) = -s;
      F(kVy, kVx) = s;
      F(kVy, kVy) = c;
      F(kYaw, kYawRate) = dt;
      // d/dw by central differences (the closed form has a 0/0 at w = 0).
      const double h = 1e-5;
      double ap = 0, bp = 0, am = 0, bm = 0;
      turn_coefficients(w + h, dt, ap, bp);
      turn_coefficients(w - h, dt, am, bm);
      const double da = (ap - am) / (2 * h), db = (bp - bm) / (2 * h);
      F(kX, kYawRate) = da * vx - db * vy;
      F(kY, kYawRate) = db * vx + da * vy;
      F(kVx, kYawRate) = dt * (-s * vx - c * vy);
      F(kVy, kYawRate) = dt * (c * vx - s * vy);
      // Noise: planar white acceleration on (p, v), white yaw acceleration on (yaw, w).
      const int ix[] = {kX, kVx}, iy[] = {kY, kVy}, iw[] = {kYaw, kYawRate};
      add_integrator_noise(Q, ix, 1, noise.acceleration, dt);
      add_integrator_noise(Q, iy, 1, noise.acceleration, dt);
      add_integrator_noise(Q, iw, 1, noise.yaw_acceleration, dt);
      StateVector next = x;
      next(kX) = x(kX) + a * vx - b * vy;
      next(kY) = x(kY) + b * vx + a * vy;
      next(kZ) = x(kZ) + dt * x(kVz);
      next(kVx) = c * vx - s * vy;
      next(kVy) = s * vx + c * vy;
      next(kYaw) = x(kYaw) + w * dt;
      next(kAx) = next(kAy) = next(kAz) = 0.0;
      x = next;
      break;
    }
  }
}

void clear_unused_states(MotionModel model, StateVector& x, StateMatrix& P) {
  auto clear = [&](int i) {
    x(i) = 0.0;
    P.row(i).setZero();
    P.col(i).setZero();
  };
  clear(kAz);
  switch (model) {
    case MotionModel::kConstantVelocity:
      clear(kAx);
      clear(kAy);
      clear(kYawRate);
      break;
    case MotionModel::kConstantAcceleration:
      clear(kYawRate);
      break;
    case MotionModel::kCtrv:
      clear(kAx);
      clear(kAy);
      break;
  }
}

}  // namespace cooptraj::tracking
