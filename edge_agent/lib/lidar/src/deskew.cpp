// Constant-velocity, constant-yaw-rate motion deskew.

#include "cooptraj/lidar/deskew.hpp"

#include <cmath>
#include <numbers>

namespace cooptraj::lidar {

EgoMotion ego_motion_between(const Pose& T_lidar0_lidar1, double dt_s) {
  EgoMotion m;
  m.vx_mps = T_lidar0_lidar1.translation().x() / dt_s;
  m.vy_mps = T_lidar0_lidar1.translation().y() / dt_s;
  m.vz_mps = T_lidar0_lidar1.translation().z() / dt_s;
  m.yaw_rate_radps = rpy_from_rotation(T_lidar0_lidar1.rotation()).yaw / dt_s;
  return m;
}

void deskew(PointCloud& cloud, const EgoMotion& motion, TimestampNs reference_ns) {
  const double w = motion.yaw_rate_radps;
  for (LidarPoint& p : cloud.points) {
    const double dt = static_cast<double>(p.stamp_ns - reference_ns) * 1e-9;
    const double yaw = w * dt;
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    double tx = 0.0;
    double ty = 0.0;
    if (std::fabs(yaw) < 1e-9) {
      tx = motion.vx_mps * dt;
      ty = motion.vy_mps * dt;
    } else {
      tx = (s * motion.vx_mps - (1.0 - c) * motion.vy_mps) / w;
      ty = ((1.0 - c) * motion.vx_mps + s * motion.vy_mps) / w;
    }
    const double x = p.x_m;
    const double y = p.y_m;
    const double nx = c * x - s * y + tx;
    const double ny = s * x + c * y + ty;
    const double nz = static_cast<double>(p.z_m) + motion.vz_mps * dt;
    p.x_m = static_cast<float>(nx);
    p.y_m = static_cast<float>(ny);
    p.z_m = static_cast<float>(nz);
    p.distance_m = static_cast<float>(std::sqrt(nx * nx + ny * ny + nz * nz));
    double az = -std::atan2(ny, nx) * 180.0 / std::numbers::pi;  // clockwise from +x
    if (az < 0.0) az += 360.0;
    if (az >= 360.0) az -= 360.0;
    p.azimuth_deg = static_cast<float>(az);
  }
}

}  // namespace cooptraj::lidar
