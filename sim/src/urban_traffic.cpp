#include "cooptraj/sim/urban_traffic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::sim {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
/// Heading samples for the bend speeds, along each centre line [m].
constexpr double kCurvatureStepM = 1.0;
/// The heading change is measured over this window, so short centre-line segments do not read as kinks [m].
constexpr double kCurvatureWindowM = 4.0;
/// The route is kept at least this long ahead of a vehicle [m].
constexpr double kRouteAheadM = 150.0;
/// Hardest braking the model asks for (an emergency stop) [m/s^2].
constexpr double kMaxDecelMps2 = 8.0;
/// Time in which a vehicle above a bend's speed limit slows to it [s].
constexpr double kBendResponseS = 1.0;
/// Lanelets passed that a vehicle remembers (for the chord behind it over short lanelets).
constexpr std::size_t kBehindKept = 4;
/// Least half-length of the chord whose direction is a vehicle's yaw [m].
constexpr double kHalfChordM = 2.5;
/// A vehicle asks to enter a junction this far before it would have to start braking for it [m].
constexpr double kRequestMarginM = 3.0;
/// Signal heads whose stop lines lie this close (by a chain of heads) belong to one junction [m].
constexpr double kJunctionRadiusM = 60.0;
/// A head controls the junction lanelets up to this far beyond its stop line [m].
constexpr double kPassageReachM = 100.0;
/// A cyclist rides this far right of its lane's centre line: about 1 m from the kerb of a 3.0-3.5 m lane [m].
constexpr double kCyclistKeepRightM = 0.8;

bool contains(const std::vector<std::uint32_t>& v, std::uint32_t x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

}  // namespace

UrbanTraffic::UrbanTraffic(const worldmodel::WorldModel& world, const UrbanTrafficSpec& spec,
                           const std::vector<UrbanAgentSpec>& agents)
    : world_(world), junctions_(world), spec_(spec), rng_(spec.seed) {
  const std::size_t n = world_.map().lanelets.size();
  std::vector<bool> reached(n, false);
  for (std::uint32_t l = 0; l < n; ++l) {
    for (const std::uint32_t s : junctions_.drivable_successors(l)) reached[s] = true;
  }
  for (std::uint32_t l = 0; l < n; ++l) {
    if (junctions_.drivable_successors(l).empty() || length_of(l) <= 0) continue;
    roads_.push_back(l);
    if (!reached[l]) entries_.push_back(l);
  }
  if (roads_.empty()) throw ConfigError("urban traffic: the map has no road lanelet with a successor");
  // Curvature along each centre line, every metre: the turn between the chords to the points half a
  // window behind and ahead, over the chord length (positions, not segment headings: converted centre
  // lines hold vertices a few centimetres apart whose segments point anywhere).
  curvature_.resize(n);
  for (std::uint32_t l = 0; l < n; ++l) {  // every lanelet a route may take, the network's exits too
    const auto& g = world_.geometry(l);
    if (!world_.is_road(l) || g.centre.size() < 2) continue;
    const double len = g.centre_s.back();
    const double h = 0.5 * kCurvatureWindowM;
    for (double s = 0; s <= len; s += kCurvatureStepM) {
      const Eigen::Vector2d a = worldmodel::centre_point(g, s - h).p;
      const Eigen::Vector2d m = worldmodel::centre_point(g, s).p;
      const Eigen::Vector2d b = worldmodel::centre_point(g, s + h).p;
      const Eigen::Vector2d in = m - a, out = b - m;
      const double chord = 0.5 * (in.norm() + out.norm());
      const double turn = std::abs(std::atan2(in.x() * out.y() - in.y() * out.x(), in.dot(out)));
      curvature_[l].push_back(in.norm() > 0.25 * h && out.norm() > 0.25 * h ? turn / chord : 0.0);
    }
  }
  signal_at_.assign(n, -1);
  if (spec_.signals) build_signals();
  for (const UrbanAgentSpec& a : agents) {
    if (!spawn(next_id_, &a)) throw ConfigError("agent '" + a.id + "': no free place on the network");
    ++next_id_;
  }
  for (int i = 0; i < spec_.vehicles; ++i) {
    if (!spawn(next_id_)) {
      stats_.unplaced = static_cast<std::uint64_t>(spec_.vehicles - i);
      break;
    }
    ++next_id_;
  }
  for (int i = 0; i < spec_.cyclists; ++i) {
    if (!spawn(next_id_, nullptr, ObjectClass::kCyclist)) {
      stats_.unplaced_cyclists = static_cast<std::uint64_t>(spec_.cyclists - i);
      break;
    }
    ++next_id_;
    ++cyclists_placed_;
  }
  placed_ = vehicles_.size();
  // The walkers draw from their own generator: the traffic of a seed does not depend on their number.
  pedestrians_.emplace(world_, junctions_,
                       PedestrianSpec{.count = spec_.pedestrians, .speed_mps = spec_.pedestrian_speed_mps,
                                      .sidewalk_offset_m = spec_.sidewalk_offset_m},
                       next_id_, spec_.seed ^ 0x5045444553545249ULL);
  next_id_ += static_cast<ObjectId>(pedestrians_->people().size());
  update_bodies();
}

const char* signal_state_name(SignalState state) noexcept {
  switch (state) {
    case SignalState::kGreen: return "green";
    case SignalState::kAmber: return "amber";
    case SignalState::kRed: return "red";
  }
  return "red";
}

std::vector<std::uint32_t> UrbanTraffic::passages_from(std::uint32_t approach) const {
  // The junction lanelets reachable from the head's stop line within kPassageReachM: the junction may
  // begin a few short lanelets on, or the head's lanelet may lie in it already.
  std::vector<std::uint32_t> out;
  std::vector<std::uint32_t> seen;
  std::vector<std::pair<std::uint32_t, double>> todo;  // lanelet, distance of its start from the stop line
  if (is_junction(approach)) {
    todo.emplace_back(approach, 0.0);
  } else {
    for (const std::uint32_t s : junctions_.drivable_successors(approach)) todo.emplace_back(s, 0.0);
  }
  while (!todo.empty()) {
    const auto [l, from] = todo.back();
    todo.pop_back();
    if (contains(seen, l)) continue;
    seen.push_back(l);
    if (is_junction(l)) out.push_back(l);
    const double to = from + length_of(l);
    if (to > kPassageReachM) continue;
    for (const std::uint32_t s : junctions_.drivable_successors(l)) {
      // Out of the junction again: the passage ends.
      if (!contains(seen, s) && (is_junction(s) || !is_junction(l))) todo.emplace_back(s, to);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void UrbanTraffic::build_signals() {
  const worldmodel::LaneletMap& map = world_.map();
  // Heads: the traffic_light regulatory elements and the road lanelets before a junction that refer to them.
  std::vector<std::vector<std::uint32_t>> reach;  // per head: the junction lanelets its approaches lead into
  for (std::uint32_t l = 0; l < map.lanelets.size(); ++l) {
    if (!world_.is_road(l)) continue;
    std::vector<std::uint32_t> passages;
    for (const std::size_t r : map.lanelets[l].regulatory_elements) {
      const worldmodel::RegulatoryElement& element = map.regulatory_elements[r];
      const std::string* subtype = worldmodel::find_attribute(element.attributes, "subtype");
      if (subtype == nullptr || *subtype != "traffic_light") continue;
      if (passages.empty()) passages = passages_from(l);
      if (passages.empty()) break;  // a light before no junction holds nobody here
      auto head = std::find_if(signals_.begin(), signals_.end(),
                               [&](const UrbanSignal& h) { return h.regulatory_element == element.id; });
      if (head == signals_.end()) {
        signals_.push_back({element.id, {}, 0, 0});
        reach.emplace_back();
        head = signals_.end() - 1;
      }
      head->approaches.push_back(l);
      auto& r_head = reach[static_cast<std::size_t>(head - signals_.begin())];
      r_head.insert(r_head.end(), passages.begin(), passages.end());
      if (signal_at_[l] < 0) signal_at_[l] = static_cast<int>(head - signals_.begin());
    }
  }
  const std::size_t n = signals_.size();
  if (n == 0) return;
  // Junctions: heads chained by stop lines within kJunctionRadiusM (union-find).
  std::vector<std::size_t> root(n);
  for (std::size_t i = 0; i < n; ++i) root[i] = i;
  const auto find = [&](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  const auto stop_line = [&](std::uint32_t l) {
    return worldmodel::centre_point(world_.geometry(l), length_of(l)).p;
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (const std::uint32_t a : signals_[i].approaches) {
        for (const std::uint32_t b : signals_[j].approaches) {
          if ((stop_line(a) - stop_line(b)).norm() <= kJunctionRadiusM) root[find(i)] = find(j);
        }
      }
    }
  }
  // Phases: within a junction, heads in the order of their ids each take the first phase none of
  // whose heads conflict with it (their passages cross, merge or touch).
  const auto conflict = [&](std::size_t i, std::size_t j) {
    for (const std::uint32_t p : reach[i]) {
      for (const std::uint32_t c : junctions_.conflicts(p)) {
        if (contains(reach[j], c)) return true;
      }
    }
    return false;
  };
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return signals_[a].regulatory_element < signals_[b].regulatory_element; });
  std::vector<std::size_t> plan_of_root(n, n);
  // The offsets come from the seed, apart from the traffic's random numbers.
  std::mt19937_64 rng(spec_.seed ^ 0x9E3779B97F4A7C15ULL);
  for (const std::size_t i : order) {
    const std::size_t r = find(i);
    if (plan_of_root[r] == n) {
      plan_of_root[r] = plans_.size();
      plans_.push_back({});
    }
    UrbanSignal& head = signals_[i];
    head.plan = plan_of_root[r];
    std::size_t phase = 0;
    for (bool clash = true; clash; phase += clash ? 1 : 0) {
      clash = false;
      for (const std::size_t j : order) {
        if (j == i) break;
        if (signals_[j].plan == head.plan && signals_[j].phase == phase && conflict(i, j)) clash = true;
      }
    }
    head.phase = phase;
    plans_[head.plan].phases = std::max(plans_[head.plan].phases, phase + 1);
  }
  const double slot = spec_.signal_green_s + spec_.signal_amber_s + spec_.signal_all_red_s;
  for (SignalPlan& plan : plans_) {
    plan.offset_s = std::uniform_real_distribution<double>(0.0, slot * static_cast<double>(plan.phases))(rng);
  }
}

SignalState UrbanTraffic::signal_state(std::size_t signal, double time_s, double* since_s) const {
  const UrbanSignal& head = signals_.at(signal);
  const SignalPlan& plan = plans_[head.plan];
  const double green = spec_.signal_green_s, amber = spec_.signal_amber_s;
  const double slot = green + amber + spec_.signal_all_red_s;
  const double cycle = slot * static_cast<double>(plan.phases);
  double local = std::fmod(time_s + plan.offset_s, cycle);
  if (local < 0) local += cycle;
  double in = local - slot * static_cast<double>(head.phase);  // time into the head's own slot
  if (in < 0) in += cycle;
  SignalState state = SignalState::kRed;
  double since = in - green - amber;  // red from the end of its amber to the start of its green
  if (in < green) {
    state = SignalState::kGreen;
    since = in;
  } else if (in < green + amber) {
    state = SignalState::kAmber;
    since = in - green;
  }
  if (since_s != nullptr) *since_s = since;
  return state;
}

int UrbanTraffic::signal_ahead(const UrbanVehicle& v, double& stop_gap_m) const {
  double offset = -v.s_m;          // of route[k]'s start from v's centre
  double junction_start = offset;  // where the run of junction lanelets route[k] lies in begins
  for (std::size_t k = 0; k < v.route.size() && offset < kRouteAheadM; ++k) {
    const std::uint32_t l = v.route[k];
    if (!is_junction(l) || k == 0 || !is_junction(v.route[k - 1])) junction_start = offset;
    const double end = offset + length_of(l);
    const int head = signal_at_[l];
    // Let in already (its passage promised to it): the head is behind it.
    if (head >= 0 && !contains(v.granted, l)) {
      const double line = is_junction(l) ? junction_start : end;
      const double gap = line - 0.5 * v.length_m;
      if (gap > 0) {  // its front is not past the line (one held stops the IDM gap before it)
        stop_gap_m = gap;
        return head;
      }
    }
    offset = end;
  }
  return -1;
}

bool UrbanTraffic::spawn(ObjectId id, const UrbanAgentSpec* agent, ObjectClass kind) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const bool initial = time_s_ == 0.0;
  std::optional<std::uint32_t> fixed;
  if (agent != nullptr && agent->start_lanelet != 0) {
    const auto index = world_.map().lanelet_index(agent->start_lanelet);
    if (!index || !contains(roads_, static_cast<std::uint32_t>(*index))) {
      throw ConfigError("agent '" + agent->id + "': start lanelet " + std::to_string(agent->start_lanelet) +
                        " is no road lanelet of the map with a drivable successor");
    }
    fixed = static_cast<std::uint32_t>(*index);
  }
  // Random places until a free one: many at the start, when the network fills up, few later (a
  // vehicle that finds no place then is tried again at the next step).
  const int attempts = initial ? 2000 : 100;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    // At the start on any road lanelet; later mostly at the network's entries when it has some.
    std::uint32_t l = 0;
    if (fixed) {
      l = *fixed;
    } else if (!initial && !entries_.empty() && unit(rng_) < 0.8) {
      l = entries_[std::uniform_int_distribution<std::size_t>(0, entries_.size() - 1)(rng_)];
    } else {
      l = roads_[std::uniform_int_distribution<std::size_t>(0, roads_.size() - 1)(rng_)];
    }
    if (is_junction(l) && !fixed) continue;
    UrbanVehicle v;
    v.id = id;
    if (agent != nullptr) {
      v.agent_id = agent->id;
      v.length_m = agent->length_m;
      v.width_m = agent->width_m;
      v.height_m = agent->height_m;
      v.desired_speed_mps = agent->desired_speed_mps;
    } else if (kind == ObjectClass::kCyclist) {
      v.object_class = ObjectClass::kCyclist;
      v.length_m = 1.7 + 0.2 * unit(rng_);
      v.width_m = 0.6 + 0.1 * unit(rng_);
      v.height_m = 1.65 + 0.2 * unit(rng_);
      v.desired_speed_mps = spec_.cyclist_speed_mps * (0.85 + 0.3 * unit(rng_));
      v.lateral_offset_m = kCyclistKeepRightM;
    } else {
      const bool truck = unit(rng_) < 0.08;
      v.object_class = truck ? ObjectClass::kTruck : ObjectClass::kCar;
      v.length_m = truck ? 7.5 + 2.5 * unit(rng_) : 4.0 + 1.0 * unit(rng_);
      v.width_m = truck ? 2.4 + 0.15 * unit(rng_) : 1.7 + 0.2 * unit(rng_);
      v.height_m = truck ? 3.0 + 0.8 * unit(rng_) : 1.4 + 0.3 * unit(rng_);
      v.desired_speed_mps = std::max(3.0, spec_.desired_speed_mps *
                                              (1.0 + spec_.desired_speed_spread * std::clamp(normal(rng_), -2.5, 2.5)) *
                                              (truck ? 0.85 : 1.0));
    }
    const double len = length_of(l);
    if (len < v.length_m + 1.0) {
      if (fixed)
        throw ConfigError("agent '" + agent->id + "': start lanelet " + std::to_string(agent->start_lanelet) +
                          " is shorter than the vehicle");
      continue;
    }
    v.s_m = initial ? 0.5 * v.length_m + unit(rng_) * (len - v.length_m) : 0.5 * v.length_m;
    v.route = {l};
    // Free: nobody within the spawn gap along the lanelet or bound for it, nobody touching.
    const Eigen::Vector2d at = worldmodel::centre_point(world_.geometry(l), v.s_m).p;
    const bool free = std::none_of(vehicles_.begin(), vehicles_.end(), [&](const UrbanVehicle& w) {
      const double clearance = spec_.spawn_gap_m + 0.5 * (v.length_m + w.length_m);
      if ((Eigen::Vector2d(w.x_m, w.y_m) - at).norm() < 0.5 * (v.length_m + w.length_m) + spec_.min_gap_m) return true;
      double offset = -w.s_m;  // of w.route[k]'s start from w's centre
      for (std::size_t k = 0; k < w.route.size() && offset < clearance + v.s_m; ++k) {
        if (w.route[k] == l) return std::abs(offset + v.s_m) < clearance;
        offset += length_of(w.route[k]);
      }
      return false;
    });
    if (!free) continue;
    extend_route(v);
    if (leader(v, spec_.spawn_gap_m + 10.0).first < spec_.spawn_gap_m) continue;  // someone just ahead (its rear on l)
    // Not on a junction's doorstep either: it would enter without having asked in time.
    double junction = 0;
    if (!junction_ahead(v, junction).empty() && junction - 0.5 * v.length_m < spec_.spawn_gap_m) continue;
    v.speed_mps = initial ? 0.0 : std::min(0.5 * v.desired_speed_mps, bend_speed(v));
    vehicles_.push_back(std::move(v));
    place(vehicles_.back());
    ++stats_.spawned;
    return true;
  }
  return false;
}

void UrbanTraffic::extend_route(UrbanVehicle& v) {
  double ahead = length_of(v.route.front()) - v.s_m;
  for (std::size_t k = 1; k < v.route.size(); ++k) ahead += length_of(v.route[k]);
  while (ahead < kRouteAheadM) {
    std::vector<std::uint32_t> next = junctions_.drivable_successors(v.route.back());
    if (next.empty()) return;   // the network ends: the vehicle drives off there (an agent stops)
    if (!v.agent_id.empty()) {  // an agent stays on the network where it can
      std::vector<std::uint32_t> onward;
      for (const std::uint32_t l : next) {
        if (!junctions_.drivable_successors(l).empty()) onward.push_back(l);
      }
      if (!onward.empty()) next = std::move(onward);
    }
    const std::uint32_t pick = next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng_)];
    v.route.push_back(pick);
    ahead += length_of(pick);
  }
}

std::pair<double, double> UrbanTraffic::leader(const UrbanVehicle& v, double horizon_m) const {
  double best = std::numeric_limits<double>::infinity();
  double best_speed = 0;
  double offset = -v.s_m;  // of route[k]'s start from v's centre
  for (std::size_t k = 0; k < v.route.size() && offset < horizon_m; ++k) {
    const std::uint32_t l = v.route[k];
    for (const UrbanVehicle& w : vehicles_) {
      if (w.id == v.id) continue;
      double centre = std::numeric_limits<double>::infinity();
      if (w.route.front() == l && (k > 0 || w.s_m > v.s_m)) centre = offset + w.s_m;
      // Its rear still over the lanelet it came from.
      if (w.previous == l && w.s_m < 0.5 * w.length_m && (k > 0 || length_of(l) + w.s_m > v.s_m)) {
        centre = std::min(centre, offset + length_of(l) + w.s_m);
      }
      const double gap = centre - 0.5 * (v.length_m + w.length_m);
      if (gap < best) {
        best = gap;
        best_speed = w.speed_mps;
      }
    }
    offset += length_of(l);
  }
  // An agent's route that ends (a dead end) ends in a wall.
  if (!v.agent_id.empty() && junctions_.drivable_successors(v.route.back()).empty() && offset < horizon_m) {
    const double wall = offset - 0.5 * v.length_m;
    if (wall < best) {
      best = wall;
      best_speed = 0;
    }
  }
  return {best, best_speed};
}

double UrbanTraffic::bend_speed(const UrbanVehicle& v) const {
  // Planned with half the comfortable deceleration: IDM approaches a lower desired speed from above
  // only gradually, and must reach it by the bend.
  const double b = 0.5 * spec_.comfortable_decel_mps2;
  const double lookahead = v.speed_mps * v.speed_mps / (2 * b) + 20.0;
  double allowed = v.desired_speed_mps;
  double offset = -v.s_m;
  for (std::size_t k = 0; k < v.route.size() && offset < lookahead; ++k) {
    const auto limit_at = [&](double d, double kappa) {
      if (d < -0.5 * v.length_m || d > lookahead || kappa <= 1e-4) return;
      const double limit = std::sqrt(spec_.max_lateral_accel_mps2 / kappa);
      allowed = std::min(allowed, std::sqrt(limit * limit + 2 * b * std::max(0.0, d)));
    };
    const std::vector<double>& kappa = curvature_[v.route[k]];
    for (std::size_t i = 0; i < kappa.size(); ++i)
      limit_at(offset + static_cast<double>(i) * kCurvatureStepM, kappa[i]);
    offset += length_of(v.route[k]);
    // A kink where two lanelets join is a bend of the window's length.
    if (k + 1 < v.route.size()) {
      limit_at(offset, junctions_.joint_turn(v.route[k], v.route[k + 1]) / kCurvatureWindowM);
    }
  }
  return allowed;
}

std::vector<std::uint32_t> UrbanTraffic::junction_ahead(const UrbanVehicle& v, double& distance_m) const {
  std::vector<std::uint32_t> passage;
  double offset = -v.s_m;
  for (std::size_t k = 0; k < v.route.size(); ++k) {
    const std::uint32_t l = v.route[k];
    if (is_junction(l) && !contains(v.granted, l)) {
      if (passage.empty()) distance_m = offset;
      passage.push_back(l);
    } else if (!passage.empty()) {
      return passage;
    }
    offset += length_of(l);
  }
  return passage;
}

UrbanTraffic::Entry UrbanTraffic::may_enter(const UrbanVehicle& v, std::span<const std::size_t> before) const {
  for (const std::uint32_t p : v.requested) {
    for (const std::uint32_t c : junctions_.conflicts(p)) {
      for (const UrbanVehicle& w : vehicles_) {
        if (w.id == v.id) continue;
        // Promised to another vehicle, or occupied by one (its centre or its rear).
        if (contains(w.granted, c)) return Entry::kConflict;
        if (w.route.front() == c || (w.previous == c && w.s_m < 0.5 * w.length_m)) return Entry::kConflict;
      }
      // Asked for by a vehicle arriving earlier that is held by the traffic (not by its exit).
      for (const std::size_t i : before) {
        const UrbanVehicle& w = vehicles_[i];
        if (w.waiting && !w.waiting_for_room && contains(w.requested, c)) return Entry::kConflict;
      }
    }
  }
  // Room behind the passage: the free distance along the route after it (exit lanelets can be
  // shorter than a car), less what the vehicles already promised this passage will take.
  const auto last = std::find(v.route.begin(), v.route.end(), v.requested.back());
  if (last == v.route.end() || last + 1 == v.route.end()) return Entry::kFree;
  const auto exit = static_cast<std::size_t>(last - v.route.begin()) + 1;
  const double needed = v.length_m + spec_.min_gap_m;
  double room = std::numeric_limits<double>::infinity();
  double offset = 0;  // of route[k]'s start from the passage's end
  for (std::size_t k = exit; k < v.route.size() && offset < needed + 10.0; ++k) {
    const std::uint32_t l = v.route[k];
    for (const UrbanVehicle& w : vehicles_) {
      if (w.id == v.id) continue;
      if (w.route.front() == l) room = std::min(room, offset + w.s_m - 0.5 * w.length_m);
      if (w.previous == l && w.s_m < 0.5 * w.length_m)
        room = std::min(room, offset + length_of(l) + w.s_m - 0.5 * w.length_m);
    }
    offset += length_of(l);
  }
  for (const UrbanVehicle& w : vehicles_) {
    if (w.id != v.id && contains(w.granted, v.requested.back()) && contains(w.route, v.requested.back())) {
      room -= w.length_m + spec_.min_gap_m;
    }
  }
  return room >= needed ? Entry::kFree : Entry::kNoRoom;
}

Eigen::Vector2d UrbanTraffic::route_point(const UrbanVehicle& v, double along_m) const {
  // along_m from the start of route[0]: before it on the lanelets passed, past it on the next ones.
  for (auto l = v.behind.rbegin(); along_m < 0 && l != v.behind.rend(); ++l) {
    const auto& g = world_.geometry(*l);
    along_m += g.centre_s.back();
    if (along_m >= 0 || l + 1 == v.behind.rend()) return worldmodel::centre_point(g, along_m).p;
  }
  for (std::size_t k = 0; k < v.route.size(); ++k) {
    const double len = length_of(v.route[k]);
    if (along_m <= len || k + 1 == v.route.size())
      return worldmodel::centre_point(world_.geometry(v.route[k]), along_m).p;
    along_m -= len;
  }
  return Eigen::Vector2d::Zero();
}

void UrbanTraffic::place(UrbanVehicle& v) const {
  const auto& g = world_.geometry(v.route.front());
  const worldmodel::CentrePoint c = worldmodel::centre_point(g, v.s_m);
  // The heading of a chord around the centre, across lanelet joins too: the axles' chord (a quarter
  // length ahead and behind), but at least 5 m long, the spacing of a centre line's vertices on gentle
  // bends (a shorter chord turns in steps at each vertex, with yaw rates twice the path's).
  const double half = std::max(0.25 * v.length_m, kHalfChordM);
  const Eigen::Vector2d d = route_point(v, v.s_m + half) - route_point(v, v.s_m - half);
  v.yaw_rad = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : c.heading_rad;
  v.x_m = c.p.x() + v.lateral_offset_m * std::sin(v.yaw_rad);
  v.y_m = c.p.y() - v.lateral_offset_m * std::cos(v.yaw_rad);
  v.vx_mps = v.speed_mps * std::cos(v.yaw_rad);
  v.vy_mps = v.speed_mps * std::sin(v.yaw_rad);
}

void UrbanTraffic::step(double dt_s) {
  // Junctions: requests from vehicles within braking distance of one, decided in the order they
  // would arrive at its stop line; a vehicle held only for room on its exit holds nobody else.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    UrbanVehicle& v = vehicles_[i];
    v.waiting = false;
    v.waiting_for_room = false;
    // Junction lanelets its rear has left are free again.
    std::erase_if(v.granted, [&](std::uint32_t l) {
      return !contains(v.route, l) && !(v.previous == l && v.s_m < 0.5 * v.length_m);
    });
    const double braking = v.speed_mps * v.speed_mps / (2 * spec_.comfortable_decel_mps2);
    const double reach = braking + kRequestMarginM;
    // A red light ahead, or amber where it can still stop comfortably, with nobody before the line.
    double signal_gap = 0;
    const int head = signal_ahead(v, signal_gap);
    if (head >= 0 && signal_gap <= reach && !(leader(v, signal_gap + 1.0).first < signal_gap)) {
      const SignalState state = signal_state(static_cast<std::size_t>(head), time_s_);
      if (state == SignalState::kRed || (state == SignalState::kAmber && signal_gap >= braking)) {
        v.requested.clear();
        v.arrival_s = -1;
        v.waiting = true;
        v.hold_gap_m = signal_gap;
        ++stats_.signal_waits;
        continue;
      }
    }
    double distance = 0;
    std::vector<std::uint32_t> passage = junction_ahead(v, distance);
    const double stop_gap = distance - 0.5 * v.length_m;
    // Only the first vehicle before the stop line asks (one behind it could be promised the
    // junction and then not reach it, holding every crossing flow).
    if (passage.empty() || stop_gap > reach || leader(v, stop_gap + 1.0).first < stop_gap) {
      v.requested.clear();
      v.arrival_s = -1;
      continue;
    }
    // The predicted arrival time, kept from the first request on: one held at the stop line keeps
    // its turn against those who arrive later.
    const double arrival = time_s_ + std::max(0.0, stop_gap) / std::max(v.speed_mps, 1.0);
    if (v.requested != passage || v.arrival_s < 0 || arrival < v.arrival_s) v.arrival_s = arrival;
    v.requested = std::move(passage);
    v.hold_gap_m = stop_gap;  // where it holds if it is not let in
    order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const UrbanVehicle& va = vehicles_[a];
    const UrbanVehicle& vb = vehicles_[b];
    return va.arrival_s != vb.arrival_s ? va.arrival_s < vb.arrival_s : va.id < vb.id;
  });
  for (std::size_t n = 0; n < order.size(); ++n) {
    UrbanVehicle& v = vehicles_[order[n]];
    const Entry entry = may_enter(v, std::span(order).first(n));
    if (entry == Entry::kFree) {
      v.granted.insert(v.granted.end(), v.requested.begin(), v.requested.end());
      v.requested.clear();
      v.arrival_s = -1;
    } else {
      v.waiting = true;
      v.waiting_for_room = entry == Entry::kNoRoom;
      ++stats_.waits;
    }
  }

  // Accelerations (IDM) from the leader, the stop line and the bends, all from this step's state.
  std::vector<double> accel(vehicles_.size());
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const UrbanVehicle& v = vehicles_[i];
    const double horizon = std::max(60.0, v.speed_mps * 6.0);
    auto [gap, lead_speed] = leader(v, horizon);
    if (v.waiting && v.hold_gap_m < gap) {  // hold at the stop line
      gap = v.hold_gap_m;
      lead_speed = 0;
    }
    if (gap < 0.5 && gap < std::numeric_limits<double>::infinity()) ++stats_.min_gap_violations;
    const double v0 = std::max(0.1, bend_speed(v));
    const double a = spec_.max_accel_mps2;
    double free_term = 1.0 - std::pow(v.speed_mps / v0, 4);
    double interaction = 0;
    if (gap < std::numeric_limits<double>::infinity()) {
      const double s_star = spec_.min_gap_m + std::max(0.0, v.speed_mps * spec_.time_headway_s +
                                                                v.speed_mps * (v.speed_mps - lead_speed) /
                                                                    (2 * std::sqrt(a * spec_.comfortable_decel_mps2)));
      interaction = std::pow(s_star / std::max(gap, 0.1), 2);
    }
    double wanted = a * (free_term - interaction);
    // IDM nears a lower desired speed from above only gradually: above a bend's limit, close the gap
    // within a second.
    if (v.speed_mps > v0) wanted = std::min(wanted, (v0 - v.speed_mps) / kBendResponseS);
    accel[i] = std::clamp(wanted, -kMaxDecelMps2, a);
  }

  // Motion along the routes.
  std::vector<ObjectId> gone;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    UrbanVehicle& v = vehicles_[i];
    const double old_yaw = v.yaw_rad;
    const double speed = std::max(0.0, v.speed_mps + accel[i] * dt_s);
    const double ds = speed <= 0 ? 0.0 : 0.5 * (v.speed_mps + speed) * dt_s;
    v.accel_mps2 = (speed - v.speed_mps) / dt_s;
    v.speed_mps = speed;
    v.s_m += ds;
    while (v.s_m > length_of(v.route.front()) && v.route.size() > 1) {
      v.s_m -= length_of(v.route.front());
      v.previous = v.route.front();
      v.behind.push_back(v.previous);
      if (v.behind.size() > kBehindKept) v.behind.erase(v.behind.begin());
      v.route.erase(v.route.begin());
    }
    if (v.s_m > length_of(v.route.front())) {  // drove off the network; an agent stops at its end
      if (v.agent_id.empty()) {
        gone.push_back(v.id);
        continue;
      }
      v.s_m = length_of(v.route.front());
      v.speed_mps = 0;
    }
    extend_route(v);
    // Junction passage: entered from the approach, left when the rear is clear of it, recorded.
    if (!v.in_junction && is_junction(v.route.front())) {
      if (v.previous != kNone && signal_at_[v.previous] >= 0) {
        double red_for = 0;
        if (signal_state(static_cast<std::size_t>(signal_at_[v.previous]), time_s_ + dt_s, &red_for) ==
                SignalState::kRed &&
            red_for > spec_.signal_all_red_s) {
          ++stats_.red_entries;
        }
      }
      v.in_junction = true;
      v.entered_s = time_s_ + dt_s;
      v.approach = v.previous;
      const auto& g = world_.geometry(v.previous == kNone ? v.route.front() : v.previous);
      v.entry_yaw_rad = worldmodel::centre_point(g, v.previous == kNone ? 0.0 : g.centre_s.back()).heading_rad;
    } else if (v.in_junction && !is_junction(v.route.front()) && v.s_m >= 0.5 * v.length_m) {
      const auto& g = world_.geometry(v.route.front());
      TurnMovement m;
      m.vehicle = v.id;
      m.entered_s = v.entered_s;
      m.left_s = time_s_ + dt_s;
      m.approach = v.approach == kNone ? 0 : world_.map().lanelets[v.approach].id;
      m.exit = world_.map().lanelets[v.route.front()].id;
      m.turn = classify_turn(worldmodel::centre_point(g, 0.0).heading_rad - v.entry_yaw_rad);
      movements_.push_back(m);
      ++stats_.junction_passages;
      v.in_junction = false;
    }
    place(v);
    v.yaw_rate_radps = wrap_angle(v.yaw_rad - old_yaw) / dt_s;
  }
  pedestrians_->step(time_s_, dt_s);
  time_s_ += dt_s;
  for (const ObjectId id : gone) {
    std::erase_if(vehicles_, [&](const UrbanVehicle& v) { return v.id == id; });
    ++stats_.removed;
  }
  // Those that left are replaced, cyclists by cyclists, as many as find a place now (the rest at later steps).
  while (vehicles_.size() < placed_) {
    const auto cyclists = static_cast<std::size_t>(std::count_if(
        vehicles_.begin(), vehicles_.end(), [](const UrbanVehicle& v) { return v.object_class == ObjectClass::kCyclist; }));
    if (!spawn(next_id_, nullptr, cyclists < cyclists_placed_ ? ObjectClass::kCyclist : ObjectClass::kCar)) break;
    ++next_id_;
  }
  update_bodies();
}

void UrbanTraffic::update_bodies() {
  bodies_.clear();
  bodies_.reserve(vehicles_.size() + pedestrians_->people().size());
  for (const UrbanVehicle& u : vehicles_) {
    Vehicle v;
    v.id = u.id;
    v.agent_id = u.agent_id;
    v.type = !u.agent_id.empty() ? "cav" : to_string(u.object_class);
    v.object_class = u.object_class;
    v.length_m = u.length_m;
    v.width_m = u.width_m;
    v.height_m = u.height_m;
    v.surface = u.object_class == ObjectClass::kTruck ? Surface::kMetal : Surface::kPaint;
    v.speed_mps = u.speed_mps;
    v.accel_mps2 = u.accel_mps2;
    v.desired_speed_mps = u.desired_speed_mps;
    v.x_m = u.x_m;
    v.y_m = u.y_m;
    v.z_m = 0.5 * u.height_m;
    v.yaw_rad = u.yaw_rad;
    v.yaw_rate_radps = u.yaw_rate_radps;
    v.vx_mps = u.vx_mps;
    v.vy_mps = u.vy_mps;
    bodies_.push_back(std::move(v));
  }
  pedestrians_->append_bodies(bodies_);
}

const Vehicle* UrbanTraffic::agent(const std::string& id) const {
  const auto it = std::find_if(bodies_.begin(), bodies_.end(), [&](const Vehicle& v) { return v.agent_id == id; });
  return it == bodies_.end() ? nullptr : &*it;
}

}  // namespace cooptraj::sim
