#include "cooptraj/sim/traffic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::sim {

namespace {

constexpr double kMaxDecel = 9.0;           // physical braking limit [m/s^2]
constexpr double kInitialDecel = 0.5;       // strongest IDM braking of the initial traffic [m/s^2]
constexpr double kFollowTimeHeadway = 1.0;  // a following CAV's IDM headway: its controller sets the gap [s]
constexpr double kSpawnInterval = 0.5;      // at most one new vehicle this often [s]
constexpr double kRemoveBehind = 150;       // beyond the window behind the lead CAV [m]
constexpr int kRampEntryLane = 0;           // pseudo lane of vehicles on the ramp's entry

}  // namespace

TrafficModel::TrafficModel(const ScenarioSpec& spec, const sim::FreewayGeometry& road)
    : spec_(spec), road_(road), rng_(spec.seed ^ 0x7261'6666'6963ULL), slowdown_started_(spec.traffic.slowdowns.size()) {
  if (spec_.traffic.types.empty()) spec_.traffic.types = default_vehicle_types();
  const double length = road_.length_m();
  for (const AgentSpec& a : spec_.agents) {
    if (a.kind != AgentKind::kCav) continue;
    if (a.start_u_m < 10 || a.start_u_m > length - 50) {
      throw ConfigError("scenario " + spec_.name + ": agent '" + a.id + "' start_u_m " +
                        std::to_string(a.start_u_m) + " is not on the road (0 .. " + std::to_string(length) + " m)");
    }
    if (a.lane < 1 || a.lane > spec_.road.freeway.lanes) {
      throw ConfigError("scenario " + spec_.name + ": agent '" + a.id + "' lane " + std::to_string(a.lane) +
                        " does not exist");
    }
    Vehicle v;
    v.id = next_id_++;
    v.type = "cav";
    v.agent_id = a.id;
    v.length_m = a.length_m;
    v.width_m = a.width_m;
    v.height_m = a.height_m;
    v.u_m = a.start_u_m;
    v.lane = a.lane;
    v.offset_m = road_.lane_centre_offset_m(a.lane);
    v.desired_speed_mps = a.desired_speed_mps;
    v.speed_mps = a.desired_speed_mps;
    v.max_accel_mps2 = 1.5;
    v.comfortable_decel_mps2 = 2.0;
    v.next_decision_s = 1e18;
    if (lead_agent_.empty()) lead_agent_ = a.id;
    vehicles_.push_back(v);
  }
  if (lead_agent_.empty()) throw ConfigError("scenario " + spec_.name + ": needs at least one CAV agent");
  place_initial_traffic();
  next_ramp_spawn_s_ = spec_.traffic.ramp_interval_s > 0 ? uniform(0, spec_.traffic.ramp_interval_s) : 1e18;
  for (Vehicle& v : vehicles_) update_pose(v, 0);
}

double TrafficModel::uniform(double lo, double hi) {
  // Own transform (not std::uniform_real_distribution) so bytes do not depend on the library.
  const double unit = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

const Vehicle* TrafficModel::agent(std::string_view agent_id) const {
  for (const Vehicle& v : vehicles_) {
    if (v.agent_id == agent_id) return &v;
  }
  return nullptr;
}

double TrafficModel::ground_z_m(double u_m) const noexcept {
  return spec_.road.freeway.elevation_m + spec_.road.grade * u_m;
}

bool TrafficModel::lane_exists(int lane, double u_m) const {
  const auto& f = spec_.road.freeway;
  if (lane >= 1 && lane <= f.lanes) return u_m >= 0 && u_m <= road_.length_m();
  if (lane == f.lanes + 1 && f.on_ramp) return u_m >= f.ramp_merge_start_m && u_m <= lane_end_u_m(lane);
  return false;
}

double TrafficModel::lane_end_u_m(int lane) const {
  const auto& f = spec_.road.freeway;
  if (lane == f.lanes + 1) return f.ramp_merge_start_m + f.acceleration_length_m + 0.5 * f.taper_length_m;
  return road_.length_m();
}

double TrafficModel::path_scale(double u_m, double offset_m) const {
  const double lo = std::max(0.0, u_m - 0.5), hi = std::min(road_.length_m(), u_m + 0.5);
  if (hi <= lo) return 1.0;
  const double curvature = wrap_angle(road_.at(hi, 0).heading_rad - road_.at(lo, 0).heading_rad) / (hi - lo);
  return std::max(0.1, 1.0 + offset_m * curvature);
}

double TrafficModel::gap_m(const Vehicle& rear, const Vehicle& front) const {
  double centre_distance = 0;
  if (rear.on_ramp_entry && front.on_ramp_entry) {
    centre_distance = front.ramp_s_m - rear.ramp_s_m;
  } else {
    centre_distance = (front.u_m - rear.u_m) * path_scale(0.5 * (front.u_m + rear.u_m), rear.offset_m);
  }
  return centre_distance - 0.5 * (front.length_m + rear.length_m);
}

TrafficModel::Neighbours TrafficModel::neighbours(int lane, double u_m, ObjectId self) const {
  Neighbours n;
  double best_ahead = 1e18, best_behind = 1e18;
  for (const Vehicle& o : vehicles_) {
    if (o.id == self) continue;
    const bool in_lane = lane == kRampEntryLane ? o.on_ramp_entry
                                                : !o.on_ramp_entry && (o.lane == lane || (o.changing_lane && o.from_lane == lane &&
                                                                                           time_s_ - o.lane_change_start_s <
                                                                                               0.5 * spec_.traffic.driver.lane_change_duration_s));
    if (!in_lane) continue;
    const double du = o.u_m - u_m;
    if (du >= 0 && du < best_ahead) {
      best_ahead = du;
      n.leader = &o;
    } else if (du < 0 && -du < best_behind) {
      best_behind = -du;
      n.follower = &o;
    }
  }
  // The ramp entry flows into the acceleration lane: its last vehicle leads the entry.
  if (lane == kRampEntryLane && n.leader == nullptr) {
    const double join_u = spec_.road.freeway.ramp_merge_start_m;
    for (const Vehicle& o : vehicles_) {
      if (o.id == self || o.on_ramp_entry || o.lane != spec_.road.freeway.lanes + 1) continue;
      if (o.u_m - join_u < best_ahead) {
        best_ahead = o.u_m - join_u;
        n.leader = &o;
      }
    }
  }
  return n;
}

double TrafficModel::idm_accel(const Vehicle& v, const Vehicle* leader, double gap) const {
  const DriverSpec& d = spec_.traffic.driver;
  const double v0 = std::max(0.5, time_s_ < v.slowdown_until_s ? v.slowdown_speed_mps : v.desired_speed_mps);
  const double a = v.max_accel_mps2, b = v.comfortable_decel_mps2;
  // A CAV following another CAV has its own gap controller (accel_in_lane):
  // IDM only keeps it safe (no free-road term holding it at its desired speed).
  const bool following = leader != nullptr && !leader->agent_id.empty() && followed_agent(v) == leader->agent_id;
  double acc = following ? a : a * (1 - std::pow(std::max(0.0, v.speed_mps) / v0, d.accel_exponent));
  if (leader != nullptr) {
    const double headway = following ? kFollowTimeHeadway : d.time_headway_s;
    const double dv = v.speed_mps - leader->speed_mps;
    const double s_star = d.min_gap_m + std::max(0.0, v.speed_mps * headway + v.speed_mps * dv / (2 * std::sqrt(a * b)));
    acc -= a * std::pow(s_star / std::max(gap, 0.1), 2);
  }
  return std::clamp(acc, -kMaxDecel, a);
}

double TrafficModel::accel_in_lane(const Vehicle& v, int lane) const {
  const Neighbours n = neighbours(lane, v.u_m, v.id);
  const Vehicle* leader = n.leader;
  double acc = idm_accel(v, leader, leader != nullptr ? gap_m(v, *leader) : 1e9);
  if (leader != nullptr && v.on_ramp_entry && !leader->on_ramp_entry) {
    const double gap = leader->u_m - spec_.road.freeway.ramp_merge_start_m + road_.ramp_entry_length_m() - v.ramp_s_m -
                       0.5 * (leader->length_m + v.length_m);
    acc = idm_accel(v, leader, gap);
  }
  // A lane that ends (the acceleration lane; the road's end for a CAV) acts as a standing obstacle.
  const bool ends = lane == spec_.road.freeway.lanes + 1 || (!v.agent_id.empty() && lane != kRampEntryLane);
  if (ends && !v.on_ramp_entry) {
    Vehicle wall;
    wall.speed_mps = 0;
    const double end_u = lane == spec_.road.freeway.lanes + 1 ? lane_end_u_m(lane) : road_.length_m() - 30;
    acc = std::min(acc, idm_accel(v, &wall, end_u - v.u_m - 0.5 * v.length_m));
  }
  // A CAV told to follow another keeps `follow_gap_m` (centre to centre) behind it.
  if (const AgentSpec* a = follow_spec(v); a != nullptr) {
    if (const Vehicle* target = agent(a->follow); target != nullptr) {
      const double gap_cc = (target->u_m - v.u_m) * path_scale(v.u_m, v.offset_m);
      const double follow = 0.3 * (gap_cc - a->follow_gap_m) + 0.8 * (target->speed_mps - v.speed_mps);
      acc = std::min(acc, std::clamp(follow, -4.0, v.max_accel_mps2));
    }
  }
  return acc;
}

const AgentSpec* TrafficModel::follow_spec(const Vehicle& v) const {
  if (v.agent_id.empty()) return nullptr;
  for (const AgentSpec& a : spec_.agents) {
    if (a.id == v.agent_id && !a.follow.empty() && time_s_ < a.follow_until_s) return &a;
  }
  return nullptr;
}

std::string_view TrafficModel::followed_agent(const Vehicle& v) const {
  const AgentSpec* a = follow_spec(v);
  return a != nullptr ? std::string_view(a->follow) : std::string_view();
}

void TrafficModel::consider_lane_change(Vehicle& v) {
  const DriverSpec& d = spec_.traffic.driver;
  v.next_decision_s = time_s_ + d.decision_interval_s;
  if (v.changing_lane || v.on_ramp_entry) return;
  if (!v.agent_id.empty()) {
    // CAVs keep their lane while following (the paper's experiment) and the lead CAV always does.
    if (v.agent_id == lead_agent_ || follow_spec(v) != nullptr) return;
  }
  const int lanes = spec_.road.freeway.lanes;
  const bool in_accel_lane = v.lane == lanes + 1;
  std::vector<int> candidates;
  if (in_accel_lane) {
    candidates.push_back(lanes);
  } else {
    if (v.lane > 1) candidates.push_back(v.lane - 1);
    if (v.lane < lanes) candidates.push_back(v.lane + 1);
  }
  const double a_c = accel_in_lane(v, v.lane);
  const Neighbours here = neighbours(v.lane, v.u_m, v.id);
  double best_score = 0;
  int best_lane = 0;
  for (const int target : candidates) {
    if (!lane_exists(target, v.u_m)) continue;
    const Neighbours there = neighbours(target, v.u_m, v.id);
    // Nobody cuts into a CAV platoon (the follower keeps its gap to the CAV ahead).
    if (there.follower != nullptr && there.leader != nullptr && !there.leader->agent_id.empty() &&
        followed_agent(*there.follower) == there.leader->agent_id) {
      continue;
    }
    // Safety: no overlap with the new leader or follower; the new follower need not brake hard.
    if (there.leader != nullptr && gap_m(v, *there.leader) < d.min_gap_m) continue;
    double a_n = 0, a_n_new = 0;
    if (there.follower != nullptr) {
      const Vehicle& n = *there.follower;
      const double gap_nv = gap_m(n, v);
      if (gap_nv < d.min_gap_m) continue;
      a_n = idm_accel(n, there.leader, there.leader != nullptr ? gap_m(n, *there.leader) : 1e9);
      a_n_new = idm_accel(n, &v, gap_nv);
      if (a_n_new < -d.safe_decel_mps2) continue;
    }
    const double a_c_new = accel_in_lane(v, target);
    double a_o = 0, a_o_new = 0;
    if (here.follower != nullptr) {
      const Vehicle& o = *here.follower;
      a_o = idm_accel(o, &v, gap_m(o, v));
      a_o_new = idm_accel(o, here.leader, here.leader != nullptr ? gap_m(o, *here.leader) : 1e9);
    }
    double bias = target > v.lane ? d.keep_right_bias_mps2 : -d.keep_right_bias_mps2;
    if (in_accel_lane) {
      // Merging gets more urgent towards the end of the acceleration lane.
      const double remaining = lane_end_u_m(v.lane) - v.u_m;
      bias = 0.3 + 3.0 * std::clamp(1.0 - remaining / spec_.road.freeway.acceleration_length_m, 0.0, 1.0);
    }
    const double score = a_c_new - a_c + d.politeness * ((a_n_new - a_n) + (a_o_new - a_o)) + bias -
                         d.lane_change_threshold_mps2;
    if (score > best_score) {
      best_score = score;
      best_lane = target;
    }
  }
  if (best_lane == 0) return;
  v.from_lane = v.lane;
  v.lane = best_lane;
  v.changing_lane = true;
  v.lane_change_from_m = v.offset_m;
  v.lane_change_start_s = time_s_;
  ++stats_.lane_changes;
  if (in_accel_lane) ++stats_.merges;
}

void TrafficModel::update_pose(Vehicle& v, double dt_s) {
  const DriverSpec& d = spec_.traffic.driver;
  double lateral_rate = 0;
  sim::FreewayPose pose;
  if (v.on_ramp_entry) {
    pose = road_.ramp_centre(v.ramp_s_m);
  } else {
    const double target = road_.lane_centre_offset_m(v.lane);
    if (v.changing_lane) {
      const double tau = (time_s_ - v.lane_change_start_s) / d.lane_change_duration_s;
      if (tau >= 1) {
        v.changing_lane = false;
        v.offset_m = target;
      } else {
        const double delta = target - v.lane_change_from_m;
        v.offset_m = v.lane_change_from_m + delta * 0.5 * (1 - std::cos(std::numbers::pi * tau));
        lateral_rate = delta * std::numbers::pi / (2 * d.lane_change_duration_s) * std::sin(std::numbers::pi * tau);
      }
    } else {
      v.offset_m = target;
    }
    pose = road_.at(v.u_m, v.offset_m);
  }
  // Offsets grow to the right: moving right turns the nose clockwise.
  const double yaw = wrap_angle(pose.heading_rad - std::atan2(lateral_rate, std::max(v.speed_mps, 0.5)));
  if (dt_s > 0) v.yaw_rate_radps = wrap_angle(yaw - v.yaw_rad) / dt_s;
  v.yaw_rad = yaw;
  v.x_m = pose.x_m;
  v.y_m = pose.y_m;
  v.pitch_rad = std::atan(spec_.road.grade);
  v.z_m = ground_z_m(v.u_m) + 0.5 * v.height_m;
  const double horizontal = v.speed_mps * std::cos(v.pitch_rad);
  v.vx_mps = horizontal * std::cos(yaw);
  v.vy_mps = horizontal * std::sin(yaw);
  v.vz_mps = v.speed_mps * std::sin(v.pitch_rad);
}

Vehicle TrafficModel::make_vehicle(double u_m, int lane) {
  const TrafficSpec& t = spec_.traffic;
  double total = 0;
  for (const VehicleTypeSpec& type : t.types) total += type.weight;
  double pick = uniform(0, total);
  const VehicleTypeSpec* type = &t.types.back();
  for (const VehicleTypeSpec& candidate : t.types) {
    if (pick < candidate.weight) {
      type = &candidate;
      break;
    }
    pick -= candidate.weight;
  }
  Vehicle v;
  v.id = next_id_++;
  v.type = type->name;
  v.object_class = type->object_class;
  v.length_m = uniform(type->length_min_m, type->length_max_m);
  v.width_m = uniform(type->width_min_m, type->width_max_m);
  v.height_m = uniform(type->height_min_m, type->height_max_m);
  v.surface = type->object_class == ObjectClass::kTruck ? Surface::kMetal : Surface::kPaint;
  v.max_accel_mps2 = type->max_accel_mps2;
  v.comfortable_decel_mps2 = type->comfortable_decel_mps2;
  v.desired_speed_mps = uniform(t.desired_speed_min_mps, t.desired_speed_max_mps) * type->desired_speed_factor;
  v.u_m = u_m;
  v.lane = lane;
  v.offset_m = road_.lane_centre_offset_m(lane);
  v.next_decision_s = time_s_ + uniform(0, t.driver.decision_interval_s);
  return v;
}

void TrafficModel::place_initial_traffic() {
  const Vehicle& lead = *agent(lead_agent_);
  const double lo = std::max(20.0, lead.u_m - spec_.traffic.window_behind_m);
  const double hi = std::min(road_.length_m() - 100, lead.u_m + spec_.traffic.window_ahead_m);
  const int lanes = spec_.road.freeway.lanes;
  int placed = 0;
  for (int attempt = 0; attempt < 100 * spec_.traffic.vehicles && placed < spec_.traffic.vehicles && hi > lo; ++attempt) {
    const int lane = 1 + static_cast<int>(uniform(0, lanes - 1e-9));
    Vehicle v = make_vehicle(uniform(lo, hi), lane);
    bool free = true;
    for (const Vehicle& o : vehicles_) {
      const double clearance = 0.5 * (o.length_m + v.length_m) + spec_.traffic.driver.min_gap_m + 10;
      if (o.lane == lane && std::abs(o.u_m - v.u_m) < clearance) free = false;
      // Not between a following CAV and the CAV it follows.
      if (const AgentSpec* f = follow_spec(o); f != nullptr && o.lane == lane) {
        const Vehicle* target = agent(f->follow);
        if (target != nullptr && v.u_m > o.u_m && v.u_m < target->u_m) free = false;
      }
    }
    if (!free) {
      --next_id_;  // keep ids dense: the rejected vehicle never existed
      continue;
    }
    vehicles_.push_back(v);
    ++placed;
  }
  stats_.spawned += static_cast<std::uint64_t>(placed);
  // Start everyone at a speed its gap and its leader's speed allow: front to
  // back, the fastest speed (up to the desired one) at which IDM brakes no
  // harder than kInitialDecel, so nobody brakes hard at t = 0.
  std::vector<std::size_t> order(vehicles_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return vehicles_[a].u_m > vehicles_[b].u_m; });
  for (std::size_t i : order) {
    Vehicle& v = vehicles_[i];
    const Neighbours n = neighbours(v.lane, v.u_m, v.id);
    v.speed_mps = v.desired_speed_mps;
    if (n.leader != nullptr) {
      const double gap = gap_m(v, *n.leader);
      double slow = 0.0, fast = v.desired_speed_mps;
      for (int it = 0; it < 40; ++it) {  // IDM acceleration falls with the own speed
        v.speed_mps = 0.5 * (slow + fast);
        (idm_accel(v, n.leader, gap) >= -kInitialDecel ? slow : fast) = v.speed_mps;
      }
      v.speed_mps = slow;
    }
    // A CAV following another starts no faster than it (its gap controller would brake).
    if (const AgentSpec* f = follow_spec(v); f != nullptr) {
      if (const Vehicle* target = agent(f->follow); target != nullptr) {
        v.speed_mps = std::min(v.speed_mps, target->speed_mps);
      }
    }
  }
}

void TrafficModel::spawn_and_remove() {
  const Vehicle* lead = agent(lead_agent_);
  const double lead_u = lead->u_m;
  const double behind_limit = lead_u - spec_.traffic.window_behind_m - kRemoveBehind;
  const auto before = vehicles_.size();
  std::erase_if(vehicles_, [&](const Vehicle& v) {
    if (!v.agent_id.empty() || v.on_ramp_entry) return false;
    return v.u_m > lane_end_u_m(v.lane) - 5 || (v.u_m < behind_limit && v.lane <= spec_.road.freeway.lanes);
  });
  stats_.removed += before - vehicles_.size();

  // Keep the main-road population around the lead CAV.
  int population = 0;
  for (const Vehicle& v : vehicles_) population += v.agent_id.empty() && !v.on_ramp_entry ? 1 : 0;
  const double spawn_u = std::max(10.0, lead_u - spec_.traffic.window_behind_m);
  if (population < spec_.traffic.vehicles && std::fmod(time_s_ + 1e-9, kSpawnInterval) < spec_.step_s) {
    const int lanes = spec_.road.freeway.lanes;
    const int lane = 1 + static_cast<int>(uniform(0, lanes - 1e-9));
    bool free = true;
    double leader_speed = 1e9;
    for (const Vehicle& o : vehicles_) {
      if (o.lane != lane || o.on_ramp_entry) continue;
      if (o.u_m > spawn_u - 25 && o.u_m < spawn_u + 60) free = false;
      if (o.u_m >= spawn_u + 60 && o.u_m < spawn_u + 200) leader_speed = std::min(leader_speed, o.speed_mps);
    }
    if (free) {
      Vehicle v = make_vehicle(spawn_u, lane);
      v.speed_mps = std::min(v.desired_speed_mps, leader_speed);
      update_pose(v, 0);
      vehicles_.push_back(v);
      ++stats_.spawned;
    }
  }
  // On-ramp inflow.
  if (spec_.road.freeway.on_ramp && time_s_ >= next_ramp_spawn_s_) {
    bool free = true;
    for (const Vehicle& o : vehicles_) {
      if (o.on_ramp_entry && o.ramp_s_m < 25) free = false;
    }
    if (free) {
      Vehicle v = make_vehicle(0, spec_.road.freeway.lanes + 1);
      v.on_ramp_entry = true;
      v.ramp_s_m = 0;
      v.u_m = spec_.road.freeway.ramp_merge_start_m - road_.ramp_entry_length_m();
      v.speed_mps = std::min(v.desired_speed_mps, spec_.traffic.ramp_speed_mps);
      update_pose(v, 0);
      vehicles_.push_back(v);
      ++stats_.spawned;
      next_ramp_spawn_s_ += spec_.traffic.ramp_interval_s;
    }
  }
}

void TrafficModel::start_slowdowns() {
  const Vehicle* lead = agent(lead_agent_);
  for (std::size_t i = 0; i < spec_.traffic.slowdowns.size(); ++i) {
    const SlowdownSpec& s = spec_.traffic.slowdowns[i];
    if (slowdown_started_[i] || time_s_ < s.at_s) continue;
    slowdown_started_[i] = true;
    Vehicle* chosen = nullptr;
    for (Vehicle& v : vehicles_) {
      if (!v.agent_id.empty() || v.on_ramp_entry || v.lane != s.lane || v.u_m - lead->u_m < s.ahead_m) continue;
      if (chosen == nullptr || v.u_m < chosen->u_m) chosen = &v;
    }
    if (chosen != nullptr) {
      chosen->slowdown_until_s = time_s_ + s.duration_s;
      chosen->slowdown_speed_mps = s.target_speed_mps;
    }
  }
}

void TrafficModel::step(double dt_s) {
  start_slowdowns();
  for (Vehicle& v : vehicles_) {
    if (time_s_ >= v.next_decision_s) consider_lane_change(v);
  }
  // Synchronous update: every acceleration from the same state.
  std::vector<double> accel(vehicles_.size());
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const Vehicle& v = vehicles_[i];
    accel[i] = accel_in_lane(v, v.on_ramp_entry ? kRampEntryLane : v.lane);
    if (v.changing_lane) accel[i] = std::min(accel[i], accel_in_lane(v, v.from_lane));
  }
  time_s_ += dt_s;
  const double entry = road_.ramp_entry_length_m();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    v.accel_mps2 = accel[i];
    const double speed = std::max(0.0, v.speed_mps + accel[i] * dt_s);
    const double ds = 0.5 * (v.speed_mps + speed) * dt_s;
    if (v.speed_mps + accel[i] * dt_s < 0) v.accel_mps2 = -v.speed_mps / dt_s;
    v.speed_mps = speed;
    if (v.on_ramp_entry) {
      v.ramp_s_m += ds;
      v.u_m = spec_.road.freeway.ramp_merge_start_m - (entry - v.ramp_s_m);
      if (v.ramp_s_m >= entry) {
        v.on_ramp_entry = false;
        v.u_m = spec_.road.freeway.ramp_merge_start_m + (v.ramp_s_m - entry);
        v.lane = spec_.road.freeway.lanes + 1;
      }
    } else {
      v.u_m += ds / path_scale(v.u_m, v.offset_m);
    }
    update_pose(v, dt_s);
  }
  spawn_and_remove();
  // Overlapping boxes mean the driver model failed: count them (tests expect none).
  for (const Vehicle& v : vehicles_) {
    if (v.on_ramp_entry) continue;
    const Neighbours n = neighbours(v.lane, v.u_m, v.id);
    if (n.leader != nullptr && !n.leader->on_ramp_entry && n.leader->lane == v.lane && gap_m(v, *n.leader) < 0.5) {
      ++stats_.min_gap_violations;
    }
  }
}

}  // namespace cooptraj::sim
