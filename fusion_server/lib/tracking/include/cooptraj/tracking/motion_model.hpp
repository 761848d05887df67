#pragma once
/// @file motion_model.hpp
/// The tracker's Kalman state and its motion models.
///
/// State (paper, sec. "Object tracking": x = (x_m, y_m, z_m, l, h, w, phi_m,
/// v_x, v_y, v_z, a_x, a_y, a_z)), all in the map frame, plus the yaw rate the
/// turning model needs:
///
///   index  0  1  2  3    4  5  6  7   8   9   10  11  12  13
///   state  x  y  z  yaw  l  w  h  vx  vy  vz  ax  ay  az  yaw_rate
///
/// Units: m, rad, m/s, m/s^2, rad/s. Every model keeps the states it does not
/// use at zero with zero variance (e.g. the accelerations under constant
/// velocity), so one 14-state filter serves all models.

#include <Eigen/Core>

#include <array>
#include <string_view>

namespace cooptraj::tracking {

inline constexpr int kStateSize = 14;
inline constexpr int kMeasurementSize = 7;  ///< x y z yaw l w h

/// Indices into the state vector.
enum StateIndex : int {
  kX = 0, kY, kZ, kYaw, kLength, kWidth, kHeight,
  kVx, kVy, kVz, kAx, kAy, kAz, kYawRate,
};

using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;

/// How a track moves between batches.
enum class MotionModel {
  kConstantVelocity,      ///< p += v dt; heading and size random walks
  kConstantAcceleration,  ///< p += v dt + a dt^2 / 2; v += a dt
  kCtrv,                  ///< constant turn rate and velocity (coordinated turn): the
                          ///< planar velocity rotates at yaw_rate, heading += yaw_rate dt
};

/// YAML / log spellings: "cv", "ca", "ctrv".
inline constexpr std::array<std::pair<std::string_view, MotionModel>, 3> kMotionModelNames{{
    {"cv", MotionModel::kConstantVelocity},
    {"ca", MotionModel::kConstantAcceleration},
    {"ctrv", MotionModel::kCtrv},
}};

/// Process noise as white-noise spectral densities (continuous time).
struct ProcessNoise {
  double acceleration = 4.0;      ///< planar acceleration (CV, CTRV) [m^2/s^3]
  double jerk = 4.0;              ///< planar jerk (CA) [m^2/s^5]
  double vertical_acceleration = 0.25;  ///< z acceleration [m^2/s^3]
  double yaw = 0.05;              ///< heading random walk (CV, CA) [rad^2/s]
  double yaw_acceleration = 0.5;  ///< yaw-rate change (CTRV) [rad^2/s^3]
  double dimension = 0.01;        ///< l, w, h random walk [m^2/s]
  bool operator==(const ProcessNoise&) const = default;
};

/// x(k+1) = f(x(k)) over `dt_s` seconds (paper: x(k+1) = KF(x(k)), the
/// prediction step). `F` receives the Jacobian df/dx at `x`, `Q` the discrete
/// process noise. `dt_s` <= 0 leaves the state unchanged (F = I, Q = 0).
void predict_state(MotionModel model, const ProcessNoise& noise, double dt_s, StateVector& x, StateMatrix& F,
                   StateMatrix& Q);

/// Zeroes the state entries (and their covariance rows/columns) that `model`
/// does not use, e.g. the accelerations under constant velocity.
void clear_unused_states(MotionModel model, StateVector& x, StateMatrix& P);

}  // namespace cooptraj::tracking
