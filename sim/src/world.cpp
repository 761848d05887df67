#include "cooptraj/sim/world.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "cooptraj/common/geometry.hpp"

namespace cooptraj::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

double rad_to_deg(double a) { return a * 180.0 / std::numbers::pi; }

/// Heading in (-180, 180] degrees.
double heading_deg(double yaw_rad) {
  double d = std::remainder(rad_to_deg(yaw_rad), 360.0);
  if (d <= -180.0) d += 360.0;
  return d;
}

}  // namespace

std::vector<ClutterObject> place_clutter(const ScenarioSpec& spec, const sim::FreewayGeometry& road,
                                         std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x636c'7574'7465'72ULL);
  const auto& f = spec.road.freeway;
  const ClutterSpec& c = spec.clutter;
  const double road_right_m = f.lanes * f.lane_width_m + spec.road.shoulder_width_m;
  const double road_left_m = -spec.road.shoulder_width_m;
  const double length = road.length_m();
  // The ramp and its surroundings stay clear (the entry fans out to the right).
  const double ramp_from = f.ramp_merge_start_m - f.ramp_entry_length_m - 40;
  const double ramp_to = f.ramp_merge_start_m + f.acceleration_length_m + f.taper_length_m + 20;
  const double ramp_clear_m = road_right_m + f.lane_width_m + f.ramp_entry_length_m * std::sin(f.ramp_angle_rad) + 8;

  std::vector<ClutterObject> out;
  ObjectId next_id = kClutterIdBase;
  std::vector<Eigen::Vector3d> taken;  // (x, y, radius) of what is placed
  const auto place = [&](const std::string& kind, double length_m, double width_m, double height_m, Surface surface,
                         double min_off, double max_off, bool along_road) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double u = uniform(rng, 0, length);
      const bool right = uniform(rng, 0, 1) < 0.5;
      const double beyond = uniform(rng, min_off, max_off) + 0.5 * width_m;
      double offset = right ? road_right_m + beyond : road_left_m - beyond;
      if (right && f.on_ramp && u > ramp_from && u < ramp_to && offset < ramp_clear_m + beyond) continue;
      const sim::FreewayPose p = road.at(u, offset);
      const double radius = 0.5 * std::hypot(length_m, width_m);
      bool free = true;
      for (const Eigen::Vector3d& t : taken) {
        if (std::hypot(t.x() - p.x_m, t.y() - p.y_m) < t.z() + radius + 1.0) free = false;
      }
      for (const AgentSpec& a : spec.agents) {
        if (a.kind != AgentKind::kRsu) continue;
        const sim::FreewayPose r = road.at(a.rsu_u_m, a.rsu_offset_m);
        if (std::hypot(r.x_m - p.x_m, r.y_m - p.y_m) < radius + 6) free = false;
      }
      if (!free) continue;
      ClutterObject o;
      o.kind = kind;
      o.box.id = next_id++;
      o.box.length_m = length_m;
      o.box.width_m = width_m;
      o.box.height_m = height_m;
      o.box.yaw_rad = along_road ? p.heading_rad : uniform(rng, -std::numbers::pi, std::numbers::pi);
      const double ground = f.elevation_m + spec.road.grade * u;
      o.box.centre_m = {p.x_m, p.y_m, ground + 0.5 * height_m};
      o.box.surface = surface;
      o.box.is_vehicle = false;
      taken.emplace_back(p.x_m, p.y_m, radius);
      out.push_back(o);
      return &out.back();
    }
    return static_cast<ClutterObject*>(nullptr);
  };

  const double lo = c.min_offset_m, hi = c.max_offset_m;
  for (int i = 0; i < c.buildings; ++i) {
    place("building", uniform(rng, 10, 30), uniform(rng, 8, 16), uniform(rng, 5, 12), Surface::kConcrete,
          std::max(lo, std::min(hi, 15.0)), hi, true);
  }
  for (int i = 0; i < c.trees; ++i) {
    const double canopy = uniform(rng, 2.5, 5.0);
    place("tree", canopy, canopy * uniform(rng, 0.8, 1.0), uniform(rng, 4, 9), Surface::kVegetation, lo, hi, false);
  }
  for (int i = 0; i < c.barriers; ++i) {
    place("barrier", uniform(rng, 4, 8), 0.6, 0.8, Surface::kConcrete, lo, lo + 2, true);
  }
  for (int i = 0; i < c.bins; ++i) {
    place("bin", 0.6, 0.6, 1.1, Surface::kMetal, lo, std::min(hi, lo + 6), false);
  }
  for (int i = 0; i < c.sign_posts; ++i) {
    const double h = uniform(rng, 2.5, 4.0);
    ClutterObject* post = place("sign_post", 0.2, 0.2, h, Surface::kMetal, lo, std::min(hi, lo + 4), true);
    if (post == nullptr) continue;
    // The sign face on top of the post, facing the traffic.
    ClutterObject face = *post;
    face.kind = "sign_face";
    face.box.id = next_id++;
    face.box.length_m = 0.08;
    face.box.width_m = 1.6;
    face.box.height_m = 1.0;
    face.box.centre_m.z() = post->box.centre_m.z() + 0.5 * h + 0.5;
    face.box.surface = Surface::kPlate;
    out.push_back(face);
  }
  return out;
}

AgentPose cav_pose(const Vehicle& v) {
  AgentPose p;
  p.roll_rad = 0;
  p.pitch_rad = -v.pitch_rad;  // eqn:rotation matrix: positive pitch turns x down; uphill is nose up
  p.yaw_rad = v.yaw_rad;
  const Eigen::Matrix3d R = rotation_from_rpy(p.roll_rad, p.pitch_rad, p.yaw_rad);
  const Eigen::Vector3d centre(v.x_m, v.y_m, v.z_m);
  const Eigen::Vector3d base = centre + R * Eigen::Vector3d(-kRearAxleBehindCentre * v.length_m, 0, -0.5 * v.height_m);
  p.T_map_base.T_map_body.linear() = R;
  p.T_map_base.T_map_body.translation() = base;
  p.T_map_base.velocity_mps = {v.vx_mps, v.vy_mps, v.vz_mps};
  p.T_map_base.angular_velocity_radps = {0, 0, v.yaw_rate_radps};
  p.speed_mps = v.speed_mps;
  p.accel_mps2 = v.accel_mps2;
  return p;
}

AgentPose rsu_pose(const AgentSpec& rsu, const sim::FreewayGeometry& road, double ground_z_m) {
  const sim::FreewayPose at = road.at(rsu.rsu_u_m, rsu.rsu_offset_m);
  AgentPose p;
  p.yaw_rad = at.heading_rad + rsu.rsu_yaw_deg * std::numbers::pi / 180.0;
  p.T_map_base.T_map_body.linear() = rotation_from_rpy(0, 0, p.yaw_rad);
  p.T_map_base.T_map_body.translation() = Eigen::Vector3d(at.x_m, at.y_m, ground_z_m);
  return p;
}

AgentPose rsu_pose(const AgentSpec& rsu, double ground_z_m) {
  AgentPose p;
  p.yaw_rad = rsu.rsu_yaw_deg * std::numbers::pi / 180.0;
  p.T_map_base.T_map_body.linear() = rotation_from_rpy(0, 0, p.yaw_rad);
  p.T_map_base.T_map_body.translation() = Eigen::Vector3d(rsu.rsu_x_m, rsu.rsu_y_m, ground_z_m);
  return p;
}

RigidMotion lidar_motion(const AgentPose& body, const Pose3D& T_base_lidar) {
  RigidMotion m = body.T_map_base;
  const Pose mount = make_pose(T_base_lidar);
  m.T_map_body = body.T_map_base.T_map_body * mount;
  const Eigen::Vector3d lever = body.T_map_base.T_map_body.linear() * mount.translation();
  m.velocity_mps = body.T_map_base.velocity_mps + body.T_map_base.angular_velocity_radps.cross(lever);
  return m;
}

void append_bicycle_and_rider(const SceneBox& body, std::vector<SceneBox>& out) {
  // Proportions of a city bicycle (1.8 m long: 0.7 m wheels, handlebar at 1.05 m, saddle at 0.95 m) and
  // of its upright rider (head at the body's height).
  const Eigen::Vector3d forward(std::cos(body.yaw_rad), std::sin(body.yaw_rad), 0.0);
  const double length_m = body.length_m, width_m = body.width_m, height_m = body.height_m;
  const double ground = body.centre_m.z() - 0.5 * height_m;
  const auto part = [&](double along_m, double length, double width, double z_lo, double z_hi, Surface surface) {
    SceneBox p = body;
    p.centre_m = body.centre_m + along_m * forward;
    p.centre_m.z() = ground + 0.5 * (z_lo + z_hi);
    p.length_m = length;
    p.width_m = width;
    p.height_m = z_hi - z_lo;
    p.surface = surface;
    out.push_back(p);
  };
  const double wheel = 0.38 * length_m;  // diameter
  for (const double side : {-1.0, 1.0}) part(side * 0.5 * (length_m - wheel), wheel, 0.05, 0.0, wheel, Surface::kMetal);
  const double saddle = 0.55 * height_m, bar = 0.6 * height_m;
  part(0.0, 0.4 * length_m, 0.35, 0.3 * wheel, saddle, Surface::kPaint);              // frame and the rider's legs
  part(0.3 * length_m, 0.1, width_m, saddle, bar, Surface::kMetal);                   // handlebar
  part(-0.08 * length_m, 0.25 * length_m, 0.45, saddle, height_m, Surface::kPaint);  // the rider's body and head
}

SceneSnapshot make_snapshot(const std::vector<Vehicle>& vehicles, const std::vector<ClutterObject>& clutter,
                            TimestampNs time_ns, const GroundPlane& ground) {
  SceneSnapshot s;
  s.time_ns = time_ns;
  s.boxes.reserve(vehicles.size() + clutter.size());
  for (const Vehicle& v : vehicles) {
    SceneBox b;
    b.id = v.id;
    b.centre_m = {v.x_m, v.y_m, v.z_m};
    b.yaw_rad = v.yaw_rad;
    b.length_m = v.length_m;
    b.width_m = v.width_m;
    b.height_m = v.height_m;
    b.velocity_mps = {v.vx_mps, v.vy_mps, v.vz_mps};
    b.yaw_rate_radps = v.yaw_rate_radps;
    b.surface = v.surface;
    b.is_vehicle = true;
    if (v.object_class == ObjectClass::kCyclist) {
      append_bicycle_and_rider(b, s.boxes);
      continue;
    }
    s.boxes.push_back(b);
  }
  for (const ClutterObject& c : clutter) s.boxes.push_back(c.box);
  s.ground = ground;
  return s;
}

SceneSnapshot make_snapshot(const TrafficModel& traffic, const std::vector<ClutterObject>& clutter,
                            TimestampNs time_ns, double near_u_m) {
  // The ground plane through the reference line at near_u_m, tilted by the grade.
  const sim::FreewayPose p = traffic.road().at(near_u_m, 0);
  const double grade = traffic.ground_z_m(1) - traffic.ground_z_m(0);
  GroundPlane ground;
  ground.origin_m = {p.x_m, p.y_m};
  ground.z0_m = traffic.ground_z_m(near_u_m);
  ground.gradient = grade * Eigen::Vector2d(std::cos(p.heading_rad), std::sin(p.heading_rad));
  return make_snapshot(traffic.vehicles(), clutter, time_ns, ground);
}

void fill_lane_columns(const worldmodel::WorldModel& world, TruthVehicleRow& row, double yaw_rad) {
  const worldmodel::LaneQuery q = world.query(row.x_m, row.y_m, yaw_rad);
  if (q.lanelet_id == worldmodel::kInvalidId || !q.inside) {
    row.lanelet_id = 0;
    row.lane_id = 0;
    row.total_lanes = 0;
    row.s_m = std::numeric_limits<double>::quiet_NaN();
    row.d_m = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  row.lanelet_id = q.lanelet_id;
  row.lane_id = q.lane_id;
  row.total_lanes = q.total_lanes;
  row.s_m = q.s_m;
  row.d_m = q.d_m;
}

std::string seconds_text(TimestampNs time_ns) {
  const bool negative = time_ns < 0;
  const auto magnitude = static_cast<std::uint64_t>(negative ? -time_ns : time_ns);
  const std::uint64_t micro = (magnitude + 500) / 1000;
  return fmt::format("{}{}.{:06d}", negative ? "-" : "", micro / 1'000'000, micro % 1'000'000);
}

namespace {
std::string number(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s = fmt::format("{:.{}f}", 0.0, decimals);
  return s;
}
}  // namespace

std::string truth_vehicles_header() {
  return "id,time,x_m,y_m,z_m,heading_deg,speed,acc,length,width,height,lanelet_id,lane_id,total_lanes,s,d,"
         "visible_by,class,agent,ref_id,ref_x_m,ref_y_m";
}

std::string truth_vehicles_csv(const TruthVehicleRow& r) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", r.id, seconds_text(r.time_ns),
                     number(r.x_m, 3), number(r.y_m, 3), number(r.z_m, 3), number(heading_deg(r.heading_deg * std::numbers::pi / 180.0), 3),
                     number(r.speed_mps, 3), number(r.accel_mps2, 3), number(r.length_m, 3), number(r.width_m, 3),
                     number(r.height_m, 3), r.lanelet_id, r.lane_id, r.total_lanes, number(r.s_m, 3), number(r.d_m, 3),
                     r.visible_by, to_string(r.object_class), r.agent, r.ref_id,
                     r.ref_id.empty() ? std::string() : number(r.ref_x_m, 3),
                     r.ref_id.empty() ? std::string() : number(r.ref_y_m, 3));
}

std::string truth_agents_header() {
  return "agent,time,x_m,y_m,z_m,roll_deg,pitch_deg,heading_deg,speed,clock_offset_s";
}

std::string truth_agents_csv(const TruthAgentRow& r) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{}", r.agent, seconds_text(r.time_ns), number(r.x_m, 3),
                     number(r.y_m, 3), number(r.z_m, 3), number(r.roll_deg, 4), number(r.pitch_deg, 4),
                     number(heading_deg(r.heading_deg * std::numbers::pi / 180.0), 4), number(r.speed_mps, 3),
                     number(r.clock_offset_s, 6));
}

}  // namespace cooptraj::sim
