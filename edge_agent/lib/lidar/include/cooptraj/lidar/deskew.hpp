#pragma once
/// @file deskew.hpp
/// Motion deskew of one rotation: moves every point from the sensor frame at
/// its firing time into the sensor frame at a reference time, assuming
/// constant body-frame velocity and yaw rate over the rotation (ego motion
/// from GNSS/INS or CAN). A pre-processing step for map building.
///
/// With v = (vx, vy) and yaw rate w in the sensor frame, the sensor pose at
/// t = t_ref + dt, expressed in the reference frame, is
///   yaw(dt) = w dt,
///   p(dt)   = [sin(w dt) vx - (1 - cos(w dt)) vy, (1 - cos(w dt)) vx + sin(w dt) vy] / w   (w != 0)
///           = v dt                                                                   (w -> 0)
///   z(dt)   = vz dt,
/// and a point q measured at t maps to R(yaw(dt)) q + p(dt).

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

/// Ego motion during one rotation, in the sensor frame.
struct EgoMotion {
  double vx_mps = 0.0;           ///< forward velocity [m/s]
  double vy_mps = 0.0;           ///< leftward velocity [m/s]
  double vz_mps = 0.0;           ///< upward velocity [m/s]
  double yaw_rate_radps = 0.0;   ///< rotation about +z, counter-clockwise positive [rad/s]
};

/// The mean motion that moves the sensor by `T_lidar0_lidar1` (its pose at the
/// later instant in its frame at the earlier one) over `dt_s` > 0 [s].
[[nodiscard]] EgoMotion ego_motion_between(const Pose& T_lidar0_lidar1, double dt_s);

/// Rewrites the points of `cloud` in the sensor frame at `reference_ns`
/// (e.g. the rotation's first or last firing time). Point times are kept.
/// Azimuth / distance are recomputed from the moved coordinates.
void deskew(PointCloud& cloud, const EgoMotion& motion, TimestampNs reference_ns);

}  // namespace cooptraj::lidar
