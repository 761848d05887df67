#include "cooptraj/sim/pedestrians.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cooptraj/common/angles.hpp"

namespace cooptraj::sim {
namespace {

/// Spacing of a path's points [m].
constexpr double kStepM = 1.0;
/// Half the walking strip that must lie clear of the road [m].
constexpr double kStripHalfWidthM = 0.8;
/// Paths shorter than this are dropped [m].
constexpr double kMinPathM = 15.0;
/// The pieces of two lanelets join when one ends this close to where the other starts [m] ...
constexpr double kJoinM = 1.5;
/// ... heading within this of it [rad].
constexpr double kJoinAngleRad = std::numbers::pi / 4;
/// Walking acceleration and deceleration [m/s^2].
constexpr double kAccelMps2 = 0.8, kDecelMps2 = 1.0;
/// A walker closes up to one ahead in its direction no nearer than this (centre to centre) [m].
constexpr double kFollowM = 1.5;
/// Mean time between stops while walking [s].
constexpr double kMeanWalkBetweenStopsS = 45.0;

using Points = std::vector<Eigen::Vector2d>;

/// `line` resampled every kStepM from its start, its end included.
Points resample(const Points& line) {
  Points out;
  if (line.empty()) return out;
  out.push_back(line.front());
  double carry = 0;  // distance walked since the last sample
  for (std::size_t k = 1; k < line.size(); ++k) {
    const Eigen::Vector2d a = line[k - 1], d = line[k] - a;
    const double len = d.norm();
    double at = kStepM - carry;
    while (at <= len) {
      out.push_back(a + d * (at / len));
      at += kStepM;
    }
    carry = len - (at - kStepM);
  }
  if ((out.back() - line.back()).norm() > 0.3 * kStepM) out.push_back(line.back());
  return out;
}

Eigen::Vector2d right_normal(const Eigen::Vector2d& tangent) { return {tangent.y(), -tangent.x()}; }

Eigen::Vector2d tangent_at(const Points& p, std::size_t k) {
  const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, p.size() - 1);
  const Eigen::Vector2d d = p[b] - p[a];
  return d.norm() > 1e-9 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(1, 0);
}

}  // namespace

std::vector<SidewalkPath> find_sidewalks(const worldmodel::WorldModel& world, const worldmodel::Junctions& junctions,
                                         double offset_m) {
  const worldmodel::LaneletMap& map = world.map();
  auto off_road = [&](const Eigen::Vector2d& q) { return !world.query(q.x(), q.y()).on_road; };
  // Pieces: runs of clear strip points beside one lanelet's kerb line, in its driving direction.
  std::vector<Points> pieces;
  for (std::size_t l = 0; l < map.lanelets.size(); ++l) {
    if (!world.is_road(l) || junctions.is_junction(static_cast<std::uint32_t>(l)) || world.right_neighbour(l)) continue;
    const worldmodel::Lanelet& ll = map.lanelets[l];
    Points bound;
    for (const std::size_t i : map.line_strings[ll.right].points) bound.emplace_back(map.points[i].x_m, map.points[i].y_m);
    if (ll.right_inverted) std::reverse(bound.begin(), bound.end());
    const Points kerb = resample(bound);
    if (kerb.size() < 2) continue;
    Points run;
    for (std::size_t k = 0; k < kerb.size(); ++k) {
      const Eigen::Vector2d n = right_normal(tangent_at(kerb, k));
      const Eigen::Vector2d q = kerb[k] + offset_m * n;
      if (off_road(q) && off_road(q + kStripHalfWidthM * n) && off_road(q - kStripHalfWidthM * n)) {
        run.push_back(q);
        continue;
      }
      if (run.size() >= 2) pieces.push_back(std::move(run));
      run.clear();
    }
    if (run.size() >= 2) pieces.push_back(std::move(run));
  }
  // Join each piece to the one that starts where it ends, going on the same way.
  const std::size_t none = pieces.size();
  std::vector<std::size_t> next(pieces.size(), none);
  std::vector<bool> has_previous(pieces.size(), false);
  for (std::size_t a = 0; a < pieces.size(); ++a) {
    const Eigen::Vector2d end = pieces[a].back();
    const Eigen::Vector2d out = tangent_at(pieces[a], pieces[a].size() - 1);
    double best = kJoinM;
    for (std::size_t b = 0; b < pieces.size(); ++b) {
      if (b == a || has_previous[b]) continue;
      const double gap = (pieces[b].front() - end).norm();
      if (gap < best && std::acos(std::clamp(out.dot(tangent_at(pieces[b], 0)), -1.0, 1.0)) < kJoinAngleRad) {
        best = gap;
        next[a] = b;
      }
    }
    if (next[a] != none) has_previous[next[a]] = true;
  }
  std::vector<SidewalkPath> paths;
  std::vector<bool> used(pieces.size(), false);
  auto follow = [&](std::size_t first) {
    Points chain;
    for (std::size_t p = first; p != none && !used[p]; p = next[p]) {
      used[p] = true;
      for (const Eigen::Vector2d& q : pieces[p]) {
        if (chain.empty() || (q - chain.back()).norm() > 0.3 * kStepM) chain.push_back(q);
      }
    }
    // Smoothed over five points (the kerb lines' vertices give corners), the ends kept.
    SidewalkPath path;
    path.points = chain;
    for (std::size_t k = 2; k + 2 < chain.size(); ++k) {
      path.points[k] = (chain[k - 2] + chain[k - 1] + chain[k] + chain[k + 1] + chain[k + 2]) / 5.0;
    }
    path.s_m.push_back(0);
    for (std::size_t k = 1; k < path.points.size(); ++k) {
      path.s_m.push_back(path.s_m.back() + (path.points[k] - path.points[k - 1]).norm());
    }
    if (path.length_m() >= kMinPathM) paths.push_back(std::move(path));
  };
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    if (!has_previous[p]) follow(p);
  }
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    if (!used[p]) follow(p);  // loops
  }
  return paths;
}

Pedestrians::Pedestrians(const worldmodel::WorldModel& world, const worldmodel::Junctions& junctions,
                         const PedestrianSpec& spec, ObjectId first_id, std::uint64_t seed)
    : spec_(spec), rng_(seed), paths_(find_sidewalks(world, junctions, spec.sidewalk_offset_m)) {
  if (paths_.empty() || spec_.count <= 0) return;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> cumulative;
  double total = 0;
  for (const SidewalkPath& p : paths_) cumulative.push_back(total += p.length_m());
  for (int i = 0; i < spec_.count; ++i) {
    Pedestrian p;
    p.id = first_id + static_cast<ObjectId>(i);
    // Anywhere on the sidewalks (by length), not on top of another walker.
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double at = unit(rng_) * total;
      p.path = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin());
      p.path = std::min(p.path, paths_.size() - 1);
      p.along_m = unit(rng_) * paths_[p.path].length_m();
      p.direction = unit(rng_) < 0.5 ? 1 : -1;
      p.keep_right_m = 0.3 + 0.15 * unit(rng_);
      place(p);
      const bool free = std::none_of(people_.begin(), people_.end(), [&](const Pedestrian& q) {
        return std::hypot(q.x_m - p.x_m, q.y_m - p.y_m) < 1.0;
      });
      if (free) break;
    }
    p.desired_speed_mps = spec_.speed_mps * (0.85 + 0.3 * unit(rng_));
    p.speed_mps = p.desired_speed_mps;
    p.height_m = 1.55 + 0.35 * unit(rng_);
    place(p);
    people_.push_back(p);
  }
}

void Pedestrians::place(Pedestrian& p) const {
  const SidewalkPath& path = paths_[p.path];
  const std::size_t k = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(path.s_m.begin(), path.s_m.end(), p.along_m) - path.s_m.begin()),
      path.s_m.size() - 1);
  const std::size_t a = k == 0 ? 0 : k - 1, b = std::max<std::size_t>(k, 1);
  const Eigen::Vector2d d = path.points[b] - path.points[a];
  const double len = std::max(d.norm(), 1e-9);
  const Eigen::Vector2d t = d / len;
  const Eigen::Vector2d on = path.points[a] + d * std::clamp((p.along_m - path.s_m[a]) / len, 0.0, 1.0);
  const Eigen::Vector2d at = on + right_normal(t) * (p.direction * p.keep_right_m);
  p.x_m = at.x();
  p.y_m = at.y();
  p.yaw_rad = wrap_angle(std::atan2(t.y(), t.x()) + (p.direction < 0 ? std::numbers::pi : 0.0));
  p.vx_mps = p.speed_mps * std::cos(p.yaw_rad);
  p.vy_mps = p.speed_mps * std::sin(p.yaw_rad);
}

void Pedestrians::step(double time_s, double dt_s) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> target(people_.size());
  for (std::size_t i = 0; i < people_.size(); ++i) {
    const Pedestrian& p = people_[i];
    target[i] = time_s < p.pause_until_s ? 0.0 : p.desired_speed_mps;
    for (const Pedestrian& q : people_) {  // close up behind a slower one going the same way
      if (&q == &p || q.path != p.path || q.direction != p.direction) continue;
      const double ahead = (q.along_m - p.along_m) * p.direction;
      if (ahead > 0 && ahead < kFollowM) target[i] = std::min(target[i], q.speed_mps);
    }
  }
  for (std::size_t i = 0; i < people_.size(); ++i) {
    Pedestrian& p = people_[i];
    const double old_yaw = p.yaw_rad;
    const double speed = p.speed_mps + std::clamp(target[i] - p.speed_mps, -kDecelMps2 * dt_s, kAccelMps2 * dt_s);
    p.accel_mps2 = (speed - p.speed_mps) / dt_s;
    p.speed_mps = speed;
    p.along_m += p.direction * speed * dt_s;
    const double end = paths_[p.path].length_m();
    if (p.direction > 0 ? p.along_m >= end : p.along_m <= 0) {  // the path's end: stop, turn round after a moment
      p.along_m = std::clamp(p.along_m, 0.0, end);
      p.direction = -p.direction;
      p.speed_mps = 0;
      p.accel_mps2 = 0;
      p.pause_until_s = time_s + dt_s + 1.0 + 3.0 * unit(rng_);
    } else if (time_s >= p.pause_until_s && unit(rng_) < dt_s / kMeanWalkBetweenStopsS) {
      p.pause_until_s = time_s + dt_s + 2.0 + 6.0 * unit(rng_);  // stops for a while (a shop window, a phone)
    }
    place(p);
    p.yaw_rate_radps = wrap_angle(p.yaw_rad - old_yaw) / dt_s;
  }
}

void Pedestrians::append_bodies(std::vector<Vehicle>& out) const {
  for (const Pedestrian& p : people_) {
    Vehicle v;
    v.id = p.id;
    v.type = "pedestrian";
    v.object_class = ObjectClass::kPedestrian;
    v.length_m = 0.45;
    v.width_m = 0.6;
    v.height_m = p.height_m;
    v.surface = Surface::kPaint;
    v.speed_mps = p.speed_mps;
    v.accel_mps2 = p.accel_mps2;
    v.desired_speed_mps = p.desired_speed_mps;
    v.x_m = p.x_m;
    v.y_m = p.y_m;
    v.z_m = 0.5 * p.height_m;
    v.yaw_rad = p.yaw_rad;
    v.yaw_rate_radps = p.yaw_rate_radps;
    v.vx_mps = p.vx_mps;
    v.vy_mps = p.vy_mps;
    out.push_back(std::move(v));
  }
}

}  // namespace cooptraj::sim
