#pragma once
// Helpers of the LiDAR simulator tests: scenes, decoding with the project's
// own VelodyneDecoder, and the distance of a point to the simulated geometry.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/sim/lidar_sim.hpp"

namespace cooptraj::sim::testing {

inline constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;  // 2023-11-14, not at a full hour
inline constexpr DurationNs kRotationNs = 100'000'000;         // 600 rpm

/// A simulator with the default VLP-32C calibration.
inline LidarSimulator make_simulator(const LidarSimConfig& config = {}, std::uint64_t seed = 7) {
  return LidarSimulator(config, lidar::default_calibration(lidar::VelodyneModel::kVlp32c), seed);
}

/// A car-roof lidar at (x, y, 1.9 m), looking along +x (map east).
inline RigidMotion roof_lidar(TimestampNs t_ns, double x_m = 0.0, double y_m = 0.0, double yaw_rad = 0.0) {
  RigidMotion m;
  m.time_ns = t_ns;
  m.T_map_body = Eigen::Isometry3d::Identity();
  m.T_map_body.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.T_map_body.translation() = Eigen::Vector3d(x_m, y_m, 1.9);
  return m;
}

/// An upright box standing on z = 0.
inline SceneBox standing_box(ObjectId id, double x_m, double y_m, double yaw_rad, double length_m, double width_m,
                             double height_m, Surface surface = Surface::kPaint) {
  SceneBox b;
  b.id = id;
  b.centre_m = Eigen::Vector3d(x_m, y_m, 0.5 * height_m);
  b.yaw_rad = yaw_rad;
  b.length_m = length_m;
  b.width_m = width_m;
  b.height_m = height_m;
  b.surface = surface;
  b.is_vehicle = id < kClutterIdBase;
  return b;
}

/// Decodes simulated packets with the project's decoder (sensor-clock times).
inline std::vector<lidar::LidarPoint> decode(const std::vector<SimulatedPacket>& packets,
                                             lidar::DecoderStats* stats = nullptr) {
  lidar::DecoderConfig config;
  config.model = lidar::VelodyneModel::kVlp32c;
  config.time_source = lidar::PacketTimeSource::kSensorTopOfHour;
  lidar::VelodyneDecoder decoder(config, lidar::default_calibration(lidar::VelodyneModel::kVlp32c));
  std::vector<lidar::LidarPoint> points;
  for (const SimulatedPacket& p : packets) {
    // Receipt a little after the packet is complete, as a real host sees it.
    const Status s = decoder.decode(p.bytes, p.sensor_stamp_ns + 700'000, points);
    if (!s) ADD_FAILURE() << s.to_string();
  }
  if (stats != nullptr) *stats = decoder.stats();
  return points;
}

/// Signed distance of map point `p` to the surface of box `b` at true time `t_ns`.
inline double box_surface_distance(const SceneBox& b, TimestampNs snapshot_ns, TimestampNs t_ns,
                                   const Eigen::Vector3d& p) {
  const double dt = static_cast<double>(t_ns - snapshot_ns) * 1e-9;
  const Eigen::Vector3d c = b.centre_m + b.velocity_mps * dt;
  const double yaw = b.yaw_rad + b.yaw_rate_radps * dt;
  const Eigen::Vector3d d = p - c;
  const Eigen::Vector3d local(std::cos(yaw) * d.x() + std::sin(yaw) * d.y(),
                              -std::sin(yaw) * d.x() + std::cos(yaw) * d.y(), d.z());
  const Eigen::Vector3d q = local.cwiseAbs() - Eigen::Vector3d(0.5 * b.length_m, 0.5 * b.width_m, 0.5 * b.height_m);
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

/// A decoded point in the map frame, using the lidar pose at its own firing time.
inline Eigen::Vector3d to_map(const lidar::LidarPoint& p, const RigidMotion& motion, std::int64_t clock_offset_ns = 0) {
  return motion.pose_at(p.stamp_ns - clock_offset_ns) * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
}

}  // namespace cooptraj::sim::testing
