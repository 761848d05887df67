#pragma once
/// @file scene.hpp
/// What the simulated sensors see at one instant: the world the traffic model
/// produces, handed to the LiDAR, GNSS/INS and CAN models. Map frame: local
/// ENU at the scenario origin (x east, y north, z up) [m].

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cooptraj/common/time.hpp"

namespace cooptraj::sim {

/// What a surface is made of: sets LiDAR reflectivity.
enum class Surface : std::uint8_t {
  kAsphalt,     ///< road surface (low reflectivity)
  kGravel,      ///< shoulder / verge
  kPaint,       ///< car body paint
  kPlate,       ///< retro-reflective (licence plate, sign face)
  kVegetation,  ///< trees, bushes
  kConcrete,    ///< buildings, barriers
  kMetal,       ///< posts, bins, truck boxes
};

/// Who an object is. Vehicle ids are >= 1; static clutter ids start at
/// kClutterIdBase; agents (whose own body the LiDAR sees) use their vehicle id.
using ObjectId = std::uint32_t;
inline constexpr ObjectId kClutterIdBase = 1'000'000;

/// One oriented box in the map frame, moving with constant velocity and yaw
/// rate for the short time a LiDAR sweep takes (100 ms).
struct SceneBox {
  ObjectId id = 0;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();   ///< box centre (not its base) [m]
  double yaw_rad = 0;                                   ///< map yaw of the length axis, CCW from east [rad]
  double length_m = 4.5, width_m = 1.8, height_m = 1.5; ///< full extents [m]
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< of the centre [m/s]
  double yaw_rate_radps = 0;                            ///< [rad/s]
  Surface surface = Surface::kPaint;
  bool is_vehicle = true;                               ///< false for clutter
};

/// The ground near a sensor: a plane z = z0 + gx (x - x0) + gy (y - y0),
/// valid within LiDAR range (the road's grade is small and smooth).
struct GroundPlane {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  ///< (x0, y0) [m]
  double z0_m = 0;                                      ///< [m]
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();   ///< (gx, gy) [m/m]
  /// Height of the ground at (x, y) [m].
  [[nodiscard]] double z_at(double x_m, double y_m) const noexcept {
    return z0_m + gradient.x() * (x_m - origin_m.x()) + gradient.y() * (y_m - origin_m.y());
  }
};

/// Everything at time `time_ns` (true time): boxes extrapolate from here.
struct SceneSnapshot {
  TimestampNs time_ns = 0;
  std::vector<SceneBox> boxes;  ///< vehicles and clutter, including the agents' own bodies
  GroundPlane ground;
};

/// A rigid motion: pose at `time_ns`, constant linear and angular velocity
/// (map frame) for extrapolation within one sweep.
struct RigidMotion {
  TimestampNs time_ns = 0;
  Eigen::Isometry3d T_map_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();        ///< map frame [m/s]
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();  ///< map frame [rad/s]

  /// Pose at `t_ns` (first-order extrapolation; exact for constant yaw rate about z).
  [[nodiscard]] Eigen::Isometry3d pose_at(TimestampNs t_ns) const {
    const double dt = static_cast<double>(t_ns - time_ns) * 1e-9;
    Eigen::Isometry3d T = T_map_body;
    const double angle = angular_velocity_radps.norm() * dt;
    if (angle > 0) {
      T.linear() = Eigen::AngleAxisd(angle, angular_velocity_radps.normalized()).toRotationMatrix() *
                   T_map_body.linear();
    }
    T.translation() += velocity_mps * dt;
    return T;
  }
};

}  // namespace cooptraj::sim
