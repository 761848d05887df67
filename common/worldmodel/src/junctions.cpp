// Junctions of a lane graph: drivable successors, lanelets that conflict, turn movements.

#include "cooptraj/worldmodel/junctions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/angles.hpp"

namespace cooptraj::worldmodel {
namespace {

/// The heading of a lanelet's end or start is measured over this much of its centre line [m].
constexpr double kJointReachM = 2.0;

/// Whether p lies inside the polygon (even-odd rule).
bool inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

/// Distance from p to the polygon's outline [m].
double distance_to_outline(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d e = polygon[i] - polygon[j];
    const double t = e.squaredNorm() > 0 ? std::clamp((p - polygon[j]).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (polygon[j] + t * e - p).norm());
  }
  return best;
}

bool contains(const std::vector<std::uint32_t>& v, std::uint32_t x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

}  // namespace

CentrePoint centre_point(const LaneletGeometry& g, double s) {
  const auto& c = g.centre;
  const auto& cs = g.centre_s;
  if (c.size() < 2) return {c.empty() ? Eigen::Vector2d::Zero() : c.front(), 0.0};
  s = std::clamp(s, 0.0, cs.back());
  std::size_t i = static_cast<std::size_t>(std::upper_bound(cs.begin(), cs.end(), s) - cs.begin());
  i = std::clamp<std::size_t>(i, 1, c.size() - 1) - 1;
  const double len = cs[i + 1] - cs[i];
  const double u = len > 0 ? (s - cs[i]) / len : 0.0;
  const Eigen::Vector2d d = c[i + 1] - c[i];
  return {c[i] + u * d, std::atan2(d.y(), d.x())};
}

const char* turn_name(Turn turn) noexcept {
  switch (turn) {
    case Turn::kStraight: return "straight";
    case Turn::kLeft: return "left";
    case Turn::kRight: return "right";
    case Turn::kUTurn: return "u_turn";
  }
  return "";
}

Turn classify_turn(double delta_rad) noexcept {
  const double d = wrap_angle(delta_rad);
  constexpr double kStraight = 30.0 * std::numbers::pi / 180.0;
  constexpr double kU = 150.0 * std::numbers::pi / 180.0;
  if (std::abs(d) <= kStraight) return Turn::kStraight;
  if (std::abs(d) >= kU) return Turn::kUTurn;
  return d > 0 ? Turn::kLeft : Turn::kRight;
}

double Junctions::joint_turn(std::uint32_t from, std::uint32_t to) const {
  // Headings over the last and the first kJointReachM of the two centre lines.
  const auto heading = [&](std::uint32_t l, bool at_end) {
    const auto& g = world_.geometry(l);
    const double len = g.centre_s.back();
    const double reach = std::min(kJointReachM, 0.5 * len);
    const Eigen::Vector2d d = at_end ? Eigen::Vector2d(centre_point(g, len).p - centre_point(g, len - reach).p)
                                     : Eigen::Vector2d(centre_point(g, reach).p - centre_point(g, 0.0).p);
    return std::atan2(d.y(), d.x());
  };
  return std::abs(wrap_angle(heading(to, false) - heading(from, true)));
}

Turn Junctions::turn(std::uint32_t approach, std::uint32_t exit) const {
  const auto& a = world_.geometry(approach);
  const auto& b = world_.geometry(exit);
  return classify_turn(centre_point(b, 0.0).heading_rad - centre_point(a, a.centre_s.back()).heading_rad);
}

Junctions::Junctions(const WorldModel& world) : world_(world) {
  const std::size_t n = world_.map().lanelets.size();
  // Successors a vehicle can drive into: road lanelets that do not kink away by more than 60 deg at
  // the joint (real maps link a lane's end to the opposite lane's start at some dead ends).
  drivable_successors_.resize(n);
  for (std::uint32_t l = 0; l < n; ++l) {
    if (!world_.is_road(l) || world_.geometry(l).centre.size() < 2) continue;
    for (const std::uint32_t s : world_.successors(l)) {
      if (!world_.is_road(s) || world_.geometry(s).centre.size() < 2) continue;
      if (joint_turn(l, s) > kMaxJointTurnRad) continue;
      drivable_successors_[l].push_back(s);
    }
  }
  conflicts_.assign(n, {});
  // Lanelets that belong together and may overlap without conflict: successors, predecessors,
  // neighbours, and siblings that fork from one lanelet (vehicles reach them in one queue).
  // Only drivable joints count: a lane's end linked to the opposite lane's start is a conflict.
  const auto related = [&](std::uint32_t a, std::uint32_t b) {
    if (contains(drivable_successors_[a], b) || contains(drivable_successors_[b], a)) return true;
    if (world_.left_neighbour(a) == b || world_.right_neighbour(a) == b || world_.opposite_left_neighbour(a) == b ||
        world_.opposite_left_neighbour(b) == a) {
      return true;
    }
    for (const std::uint32_t p : world_.predecessors(a)) {
      if (contains(drivable_successors_[p], a) && contains(drivable_successors_[p], b)) return true;
    }
    return false;
  };
  // a's centre line (its ends left out: touching lanelets share a border there) inside b's polygon or
  // within kNearM of it: a vehicle is wider than the line it follows, and hand-drawn lanelets that
  // almost touch carry vehicles that do.
  const auto crosses = [&](std::uint32_t a, std::uint32_t b) {
    const auto& ga = world_.geometry(a);
    const auto& gb = world_.geometry(b);
    const double len = ga.centre_s.back();
    for (double s = 0.5; s < len - 0.5; s += 0.5) {
      const Eigen::Vector2d p = centre_point(ga, s).p;
      if (p.x() < gb.min.x() - kNearM || p.y() < gb.min.y() - kNearM || p.x() > gb.max.x() + kNearM ||
          p.y() > gb.max.y() + kNearM) {
        continue;
      }
      if (inside(gb.polygon, p) || distance_to_outline(gb.polygon, p) < kNearM) return true;
    }
    return false;
  };
  // Every lanelet a vehicle may drive on, the network's exits (no successor) too.
  std::vector<std::uint32_t> drivable;
  for (std::uint32_t l = 0; l < n; ++l) {
    if (world_.is_road(l) && world_.geometry(l).centre.size() >= 2 && world_.lanelet_length_m(l) > 0) {
      drivable.push_back(l);
    }
  }
  for (std::size_t i = 0; i < drivable.size(); ++i) {
    const std::uint32_t a = drivable[i];
    const auto& ga = world_.geometry(a);
    for (std::size_t j = i + 1; j < drivable.size(); ++j) {
      const std::uint32_t b = drivable[j];
      const auto& gb = world_.geometry(b);
      if (ga.max.x() < gb.min.x() || gb.max.x() < ga.min.x() || ga.max.y() < gb.min.y() || gb.max.y() < ga.min.y()) {
        continue;
      }
      if (related(a, b) || related(b, a)) continue;
      // Ends that meet without a drivable joint between them (two lanes ending head-on, a lane's end at the
      // opposite lane's start) are a conflict too; their polygons touch only there.
      const auto meet = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return (p - q).norm() < kMeetM; };
      const bool ends_meet = meet(ga.centre.back(), gb.centre.back()) || meet(ga.centre.front(), gb.centre.front()) ||
                             meet(ga.centre.back(), gb.centre.front()) || meet(ga.centre.front(), gb.centre.back());
      if (ends_meet || crosses(a, b) || crosses(b, a)) {
        conflicts_[a].push_back(b);
        conflicts_[b].push_back(a);
      }
    }
  }
}

std::vector<JunctionPassage> junction_passages(const WorldModel& world, const Junctions& junctions,
                                               std::span<const TrajectoryPoint> points) {
  std::vector<JunctionPassage> out;
  bool have_approach = false;  // a road lanelet outside junctions came before
  std::uint32_t approach = 0;  // ... the last one
  bool in_run = false;         // on junction lanelets since `first`
  std::size_t first = 0, last = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrajectoryPoint& p = points[i];
    const LaneQuery q = world.query(p.x_m, p.y_m, p.heading_rad);
    if (!q.inside) continue;
    if (junctions.is_junction(q.lanelet_index)) {
      if (have_approach && !in_run) {
        in_run = true;
        first = i;
      }
      last = i;
      continue;
    }
    // Outside junctions: a run of junction points between two different lanelets is a passage.
    if (in_run && approach != q.lanelet_index) {
      out.push_back({first, last, approach, q.lanelet_index, junctions.turn(approach, q.lanelet_index)});
    }
    in_run = false;
    have_approach = true;
    approach = q.lanelet_index;
  }
  return out;
}

}  // namespace cooptraj::worldmodel
