// The urban traffic model on junction networks: a synthetic city grid
// (tests/support/xodr_grid.hpp through the OpenDRIVE loader) and the real
// Karlsruhe Lanelet2 network of ../shared/data. What must hold: no two
// vehicles ever overlap (junctions included), nobody is stuck, bends are taken
// within the lateral acceleration, every junction passage is counted with its
// turn, and a seed gives the same traffic.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sim/urban_traffic.hpp"
#include "cooptraj/sim/world.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"
#include "xodr_grid.hpp"

namespace cooptraj::sim {
namespace {

namespace fs = std::filesystem;

worldmodel::WorldModel grid_world(bool lht = false) {
  testing::XodrGridOptions o;
  o.rows = 3;
  o.cols = 3;
  o.lht = lht;
  return worldmodel::WorldModel(worldmodel::opendrive::load_opendrive(testing::make_xodr_grid(o)).map);
}

/// The corners of a vehicle's footprint, scaled by `scale`.
std::array<Eigen::Vector2d, 4> corners(const UrbanVehicle& v, double scale) {
  const Eigen::Vector2d c(v.x_m, v.y_m);
  const Eigen::Vector2d f(std::cos(v.yaw_rad), std::sin(v.yaw_rad));
  const Eigen::Vector2d l(-f.y(), f.x());
  const Eigen::Vector2d a = 0.5 * scale * v.length_m * f;
  const Eigen::Vector2d b = 0.5 * scale * v.width_m * l;
  return {c + a + b, c + a - b, c - a - b, c - a + b};
}

/// Separating-axis test of two footprints.
bool overlap(const UrbanVehicle& p, const UrbanVehicle& q, double scale) {
  const auto a = corners(p, scale);
  const auto b = corners(q, scale);
  for (const auto* box : {&a, &b}) {
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector2d axis = ((*box)[e + 1] - (*box)[e]).normalized();
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& x : a) {
        amin = std::min(amin, axis.dot(x));
        amax = std::max(amax, axis.dot(x));
      }
      for (const auto& x : b) {
        bmin = std::min(bmin, axis.dot(x));
        bmax = std::max(bmax, axis.dot(x));
      }
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

struct RunStats {
  std::size_t overlaps = 0;
  double longest_stop_s = 0;  ///< longest time any vehicle stood still
  double mean_speed_mps = 0;
  double worst_lateral_mps2 = 0;
  std::map<Turn, std::size_t> turns;
};

RunStats run(UrbanTraffic& traffic, double seconds, double dt = 0.1) {
  RunStats out;
  std::map<ObjectId, double> stopped_since;
  double speed_sum = 0;
  std::size_t samples = 0;
  for (int k = 0; k * dt < seconds; ++k) {
    traffic.step(dt);
    const auto& vs = traffic.vehicles();
    for (std::size_t i = 0; i < vs.size(); ++i) {
      for (std::size_t j = i + 1; j < vs.size(); ++j) {
        if (overlap(vs[i], vs[j], 0.9)) {
          if (out.overlaps == 0) {
            std::cout << "overlap at " << traffic.time_s() << " s: vehicles " << vs[i].id << " and " << vs[j].id
                      << " at (" << vs[i].x_m << ", " << vs[i].y_m << ")\n";
          }
          ++out.overlaps;
        }
      }
      const UrbanVehicle& v = vs[i];
      speed_sum += v.speed_mps;
      ++samples;
      out.worst_lateral_mps2 = std::max(out.worst_lateral_mps2, std::abs(v.yaw_rate_radps * v.speed_mps));
      if (v.speed_mps < 0.1) {
        stopped_since.try_emplace(v.id, traffic.time_s());
        out.longest_stop_s = std::max(out.longest_stop_s, traffic.time_s() - stopped_since[v.id]);
      } else {
        stopped_since.erase(v.id);
      }
    }
  }
  out.mean_speed_mps = samples > 0 ? speed_sum / static_cast<double>(samples) : 0.0;
  for (const TurnMovement& m : traffic.movements()) ++out.turns[m.turn];
  return out;
}

TEST(UrbanTraffic, TurnsAreClassifiedByTheHeadingChange) {
  constexpr double deg = std::numbers::pi / 180.0;
  EXPECT_EQ(classify_turn(10 * deg), Turn::kStraight);
  EXPECT_EQ(classify_turn(-29 * deg), Turn::kStraight);
  EXPECT_EQ(classify_turn(90 * deg), Turn::kLeft);
  EXPECT_EQ(classify_turn(-90 * deg), Turn::kRight);
  EXPECT_EQ(classify_turn(175 * deg), Turn::kUTurn);
  EXPECT_EQ(classify_turn(270 * deg), Turn::kRight) << "wrapped to -90";
  EXPECT_STREQ(turn_name(Turn::kUTurn), "u_turn");
}

TEST(UrbanTraffic, JunctionLaneletsAreTheConnectingRoadsOfTheGrid) {
  const worldmodel::WorldModel world = grid_world();
  UrbanTraffic traffic(world, UrbanTrafficSpec{});
  std::size_t junctions = 0, roads = 0;
  for (std::uint32_t l = 0; l < world.map().lanelets.size(); ++l) {
    if (!world.is_road(l)) continue;
    ++roads;
    junctions += traffic.is_junction(l) ? 1 : 0;
    for (const std::uint32_t c : traffic.conflicts(l)) {
      EXPECT_TRUE(std::find(traffic.conflicts(c).begin(), traffic.conflicts(c).end(), l) != traffic.conflicts(c).end())
          << "conflicts are mutual";
    }
  }
  std::cout << roads << " road lanelets, " << junctions << " in junctions\n";
  EXPECT_GT(junctions, 0u);
  EXPECT_LT(junctions, roads);
  // A lanelet between junctions is 90 m long here; every junction lanelet is shorter than the junction (2 x 15 m +
  // turns).
  for (std::uint32_t l = 0; l < world.map().lanelets.size(); ++l) {
    if (world.is_road(l) && traffic.is_junction(l)) {
      EXPECT_LT(world.lanelet_length_m(l), 50.0) << l;
    }
  }
}

TEST(UrbanTraffic, GridTrafficNeverOverlapsKeepsMovingAndCountsEveryTurn) {
  for (const bool lht : {false, true}) {
    const worldmodel::WorldModel world = grid_world(lht);
    UrbanTrafficSpec spec;
    spec.vehicles = 60;
    spec.cyclists = 6;
    spec.seed = 7;
    UrbanTraffic traffic(world, spec);
    ASSERT_EQ(traffic.vehicles().size(), 66u);
    RunStats s = run(traffic, 180.0);
    std::cout << (lht ? "LHT" : "RHT") << " grid, 180 s: " << traffic.movements().size() << " junction passages ("
              << s.turns[Turn::kStraight] << " straight, " << s.turns[Turn::kLeft] << " left, " << s.turns[Turn::kRight]
              << " right, " << s.turns[Turn::kUTurn] << " U), mean speed " << s.mean_speed_mps << " m/s, longest stop "
              << s.longest_stop_s << " s, worst lateral acceleration " << s.worst_lateral_mps2 << " m/s^2, "
              << traffic.stats().waits << " vehicle-steps held at stop lines\n";
    EXPECT_EQ(s.overlaps, 0u);
    EXPECT_EQ(traffic.stats().min_gap_violations, 0u);
    EXPECT_LT(s.longest_stop_s, 60.0) << "a vehicle stuck: a junction deadlock";
    EXPECT_GT(s.mean_speed_mps, 4.0);
    EXPECT_LT(s.worst_lateral_mps2, spec.max_lateral_accel_mps2 + 1.0);
    EXPECT_GT(s.turns[Turn::kStraight], 20u);
    EXPECT_GT(s.turns[Turn::kLeft], 5u);
    EXPECT_GT(s.turns[Turn::kRight], 5u);
    EXPECT_EQ(s.turns[Turn::kUTurn], 0u) << "the grid has no U-turn connections";
    EXPECT_GT(traffic.stats().waits, 0u) << "conflicting traffic had to wait somewhere";
    EXPECT_EQ(traffic.vehicles().size(), 66u) << "vehicles leaving the network are replaced";
    EXPECT_EQ(std::count_if(traffic.vehicles().begin(), traffic.vehicles().end(),
                            [](const UrbanVehicle& v) { return v.object_class == ObjectClass::kCyclist; }),
              6)
        << "cyclists by cyclists";
  }
}

TEST(UrbanTraffic, ASeedGivesTheSameTraffic) {
  const worldmodel::WorldModel world = grid_world();
  UrbanTrafficSpec spec;
  spec.vehicles = 30;
  UrbanTraffic a(world, spec), b(world, spec);
  spec.seed = 2;
  UrbanTraffic c(world, spec);
  for (int k = 0; k < 300; ++k) {
    a.step(0.1);
    b.step(0.1);
    c.step(0.1);
  }
  ASSERT_EQ(a.vehicles().size(), b.vehicles().size());
  bool differs = false;
  for (std::size_t i = 0; i < a.vehicles().size(); ++i) {
    EXPECT_EQ(a.vehicles()[i].x_m, b.vehicles()[i].x_m);
    EXPECT_EQ(a.vehicles()[i].y_m, b.vehicles()[i].y_m);
    differs = differs || i >= c.vehicles().size() || c.vehicles()[i].x_m != a.vehicles()[i].x_m;
  }
  EXPECT_TRUE(differs) << "another seed, other traffic";
}

/// The real Karlsruhe network of ../shared/data (Lanelet2 mapping example) and 40 vehicles on it;
/// skipped, saying so, where the data is missing.
class KarlsruheTraffic : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path map = fs::path(COOPTRAJ_SHARED_DATA_DIR) / "maps/lanelet2/mapping_example.osm";
    if (!fs::exists(map)) GTEST_SKIP() << "shared data missing: " << map;
    world_.emplace(worldmodel::load_map_file(map).map);
    spec_.vehicles = 40;
  }
  std::optional<worldmodel::WorldModel> world_;
  UrbanTrafficSpec spec_;
};

TEST_F(KarlsruheTraffic, NeverOverlaps) {
  const worldmodel::WorldModel& world = *world_;
  const UrbanTrafficSpec& spec = spec_;
  UrbanTraffic traffic(world, spec);
  RunStats s = run(traffic, 120.0);
  std::size_t junctions = 0;
  for (std::uint32_t l = 0; l < world.map().lanelets.size(); ++l) junctions += traffic.is_junction(l) ? 1 : 0;
  std::cout << "Karlsruhe, 120 s: " << junctions << " junction lanelets, " << traffic.movements().size()
            << " passages (" << s.turns[Turn::kStraight] << " straight, " << s.turns[Turn::kLeft] << " left, "
            << s.turns[Turn::kRight] << " right, " << s.turns[Turn::kUTurn] << " U), mean speed " << s.mean_speed_mps
            << " m/s, longest stop " << s.longest_stop_s << " s, worst lateral acceleration " << s.worst_lateral_mps2
            << " m/s^2, " << traffic.stats().removed << " left the network\n";
  EXPECT_EQ(s.overlaps, 0u);
  EXPECT_EQ(traffic.stats().min_gap_violations, 0u);
  // Hand-drawn lanelets meet at kinks of up to 60 deg, which the chord of a vehicle's yaw turns through
  // faster than the bend speeds foresee: twice the limit there (4.0 m/s^2 over 20 seeds), not more.
  EXPECT_LT(s.worst_lateral_mps2, 2.5 * spec.max_lateral_accel_mps2);
  EXPECT_GT(junctions, 0u);
  EXPECT_GT(traffic.movements().size(), 10u);
  EXPECT_LT(s.longest_stop_s, 60.0);
}

// People on the sidewalks: found beside the kerbs of the real network, never on the road, walking at a
// person's pace and all of them getting somewhere; cyclists ride in the traffic, right of their lane's centre
// line at their own speed, and count with the vehicles' bodies as their class.
TEST_F(KarlsruheTraffic, PeopleWalkTheSidewalksAndCyclistsRideWithTheTraffic) {
  const worldmodel::WorldModel& world = *world_;
  UrbanTrafficSpec& spec = spec_;
  spec.pedestrians = 24;
  spec.cyclists = 6;
  UrbanTraffic traffic(world, spec);
  const Pedestrians& people = traffic.pedestrians();
  ASSERT_EQ(people.people().size(), 24u);
  double sidewalk_m = 0;
  for (const SidewalkPath& p : people.paths()) {
    sidewalk_m += p.length_m();
    EXPECT_GE(p.length_m(), 15.0);
  }
  std::cout << "Karlsruhe: " << people.paths().size() << " sidewalks, " << sidewalk_m << " m\n";
  EXPECT_GT(sidewalk_m, 500.0);
  std::map<ObjectId, Eigen::Vector2d> start;
  for (const Pedestrian& p : people.people()) start[p.id] = {p.x_m, p.y_m};
  std::map<ObjectId, double> walked;
  std::size_t on_road = 0, too_fast = 0, steps = 0;
  double worst_cyclist_offset_error_m = 0;
  for (int k = 0; k < 1200; ++k) {
    traffic.step(0.1);
    for (const Pedestrian& p : people.people()) {
      on_road += world.query(p.x_m, p.y_m).on_road ? 1 : 0;
      too_fast += p.speed_mps > 1.16 * spec.pedestrian_speed_mps ? 1 : 0;
      walked[p.id] += p.speed_mps * 0.1;
      ++steps;
    }
    for (const UrbanVehicle& v : traffic.vehicles()) {
      if (v.object_class != ObjectClass::kCyclist || traffic.is_junction(v.route.front())) continue;
      // Its distance right of the centre line it rides along.
      const worldmodel::FrenetPoint f = world.frenet_in_lanelet(v.route.front(), v.x_m, v.y_m);
      worst_cyclist_offset_error_m = std::max(worst_cyclist_offset_error_m, std::abs(f.d_m - 0.8));
      EXPECT_LE(v.speed_mps, v.desired_speed_mps * 1.01);
    }
  }
  EXPECT_EQ(on_road, 0u) << "of " << steps << " pedestrian positions";
  EXPECT_EQ(too_fast, 0u);
  const std::size_t walkers = static_cast<std::size_t>(
      std::count_if(walked.begin(), walked.end(), [](const auto& w) { return w.second > 20.0; }));
  EXPECT_GE(walkers, 20u) << "nearly everybody walked 20 m or more in 120 s (stops and turns included)";
  // Bends: the offset is along the chord's normal, the lanelet's centre line bends under it.
  EXPECT_LT(worst_cyclist_offset_error_m, 0.3);
  const std::size_t cyclists = static_cast<std::size_t>(
      std::count_if(traffic.vehicles().begin(), traffic.vehicles().end(),
                    [](const UrbanVehicle& v) { return v.object_class == ObjectClass::kCyclist; }));
  EXPECT_EQ(cyclists, 6u);
  // Bodies: the vehicles (cyclists among them), then the walkers.
  ASSERT_EQ(traffic.bodies().size(), traffic.vehicles().size() + 24u);
  std::size_t pedestrian_bodies = 0;
  for (const Vehicle& b : traffic.bodies()) pedestrian_bodies += b.object_class == ObjectClass::kPedestrian ? 1 : 0;
  EXPECT_EQ(pedestrian_bodies, 24u);
}

// What the LiDAR sees of a cyclist: a bicycle and its rider in parts, all inside the truth's box, the top
// third of the height only the rider's body (the detector's cyclist test), the wheels thin.
TEST(UrbanTraffic, ACyclistIsSeenAsABicycleAndItsRider) {
  Vehicle cyclist;
  cyclist.id = 7;
  cyclist.object_class = ObjectClass::kCyclist;
  cyclist.length_m = 1.8;
  cyclist.width_m = 0.65;
  cyclist.height_m = 1.75;
  cyclist.x_m = 10;
  cyclist.y_m = -4;
  cyclist.z_m = 0.5 * cyclist.height_m;
  cyclist.yaw_rad = 0.7;
  Vehicle car = cyclist;
  car.id = 8;
  car.object_class = ObjectClass::kCar;
  const SceneSnapshot s = make_snapshot({cyclist, car}, {}, 0, GroundPlane{});
  ASSERT_EQ(s.boxes.size(), 6U) << "five parts and the car";
  const Eigen::Vector2d forward(std::cos(cyclist.yaw_rad), std::sin(cyclist.yaw_rad));
  double top_lo = 1e9, top_hi = -1e9;
  std::size_t thin = 0;
  for (const SceneBox& b : s.boxes) {
    if (b.id == 8) {
      EXPECT_EQ(b.length_m, 1.8) << "a car stays one box";
      continue;
    }
    EXPECT_EQ(b.id, 7U);
    EXPECT_EQ(b.yaw_rad, cyclist.yaw_rad);
    const double along = (b.centre_m.head<2>() - Eigen::Vector2d(cyclist.x_m, cyclist.y_m)).dot(forward);
    EXPECT_LE(std::abs(along) + 0.5 * b.length_m, 0.5 * cyclist.length_m + 1e-9);
    EXPECT_LE(b.width_m, cyclist.width_m + 1e-9);
    EXPECT_GE(b.centre_m.z() - 0.5 * b.height_m, -1e-9);
    EXPECT_LE(b.centre_m.z() + 0.5 * b.height_m, cyclist.height_m + 1e-9);
    thin += b.width_m < 0.1 ? 1 : 0;
    if (b.centre_m.z() + 0.5 * b.height_m > cyclist.height_m * 2.0 / 3.0 + 1e-9) {
      top_lo = std::min(top_lo, along - 0.5 * b.length_m);
      top_hi = std::max(top_hi, along + 0.5 * b.length_m);
    }
  }
  EXPECT_EQ(thin, 2U) << "two wheels";
  EXPECT_LT((top_hi - top_lo) / cyclist.length_m, 0.6) << "the top third is the rider, shorter than the bicycle";
}

TEST(UrbanTraffic, TheWalkersDoNotChangeTheTraffic) {
  const worldmodel::WorldModel world = grid_world();
  UrbanTrafficSpec spec;
  spec.vehicles = 30;
  spec.pedestrians = 0;
  UrbanTraffic a(world, spec);
  spec.pedestrians = 40;
  UrbanTraffic b(world, spec);
  EXPECT_EQ(b.pedestrians().people().size(), 40u) << "the grid's roads have sidewalks";
  for (int k = 0; k < 300; ++k) {
    a.step(0.1);
    b.step(0.1);
  }
  ASSERT_EQ(a.vehicles().size(), b.vehicles().size());
  for (std::size_t i = 0; i < a.vehicles().size(); ++i) EXPECT_EQ(a.vehicles()[i].x_m, b.vehicles()[i].x_m);
}

// The Karlsruhe example maps six traffic_light regulatory elements at one junction (four arms, ten
// approach lanes): one fixed-time plan whose conflicting heads never show green or amber together,
// queues at red, no vehicle entering on red past the all-red time, and traffic still through.
TEST_F(KarlsruheTraffic, TrafficLightsRunAFixedTimePlanAndHoldTheirApproaches) {
  const worldmodel::WorldModel& world = *world_;
  UrbanTrafficSpec& spec = spec_;
  UrbanTraffic traffic(world, spec);
  const auto& heads = traffic.signals();
  ASSERT_EQ(heads.size(), 6u);
  ASSERT_EQ(traffic.signal_plans().size(), 1u) << "one junction";
  std::size_t approaches = 0;
  for (const UrbanSignal& h : heads) approaches += h.approaches.size();
  // Ten lanelets refer to them; those that lead into no junction within reach hold nobody.
  EXPECT_GE(approaches, 9u);
  EXPECT_LE(approaches, 10u);
  const std::size_t phases = traffic.signal_plans()[0].phases;
  EXPECT_GE(phases, 2u);
  EXPECT_LE(phases, heads.size());
  // Heads in one phase never conflict: no lanelet of one's passages crosses, merges with or touches
  // one of the other's.
  const auto passages = [&](const UrbanSignal& h) {
    std::set<std::uint32_t> out;
    for (const std::uint32_t a : h.approaches) {
      std::vector<std::uint32_t> todo(traffic.junctions().drivable_successors(a).begin(),
                                      traffic.junctions().drivable_successors(a).end());
      while (!todo.empty()) {
        const std::uint32_t l = todo.back();
        todo.pop_back();
        if (!traffic.is_junction(l) || !out.insert(l).second) continue;
        for (const std::uint32_t s : traffic.junctions().drivable_successors(l)) todo.push_back(s);
      }
    }
    return out;
  };
  for (std::size_t i = 0; i < heads.size(); ++i) {
    for (std::size_t j = i + 1; j < heads.size(); ++j) {
      if (heads[i].phase != heads[j].phase) continue;
      const auto pj = passages(heads[j]);
      for (const std::uint32_t l : passages(heads[i])) {
        for (const std::uint32_t c : traffic.conflicts(l)) {
          EXPECT_FALSE(pj.count(c)) << "heads " << heads[i].regulatory_element << " and "
                                    << heads[j].regulatory_element << " share phase " << heads[i].phase;
        }
      }
    }
  }
  // Over one cycle each head shows green, amber and red for their planned times, and a head is green
  // or amber only in its own phase.
  const double slot = spec.signal_green_s + spec.signal_amber_s + spec.signal_all_red_s;
  for (std::size_t i = 0; i < heads.size(); ++i) {
    std::map<SignalState, int> ticks;
    for (int k = 0; k < static_cast<int>(std::lround(slot * phases * 10)); ++k) ++ticks[traffic.signal_state(i, 0.1 * k)];
    EXPECT_NEAR(ticks[SignalState::kGreen], spec.signal_green_s * 10, 1);
    EXPECT_NEAR(ticks[SignalState::kAmber], spec.signal_amber_s * 10, 1);
    for (std::size_t j = 0; j < heads.size(); ++j) {
      if (heads[j].phase == heads[i].phase) continue;
      for (int k = 0; k < 600; ++k) {
        const bool open_i = traffic.signal_state(i, 0.1 * k) != SignalState::kRed;
        const bool open_j = traffic.signal_state(j, 0.1 * k) != SignalState::kRed;
        ASSERT_FALSE(open_i && open_j) << "heads of two phases open at " << 0.1 * k << " s";
      }
    }
  }
  // The traffic obeys them: held at red, through at green (a vehicle leaving a head's lanelet). (The
  // Karlsruhe test above runs it with the lights for overlaps and gaps.)
  std::size_t from_signals = 0;
  std::map<ObjectId, std::uint32_t> previous;
  std::map<ObjectId, double> stopped_since;
  RunStats s;
  for (int k = 0; k < 1800; ++k) {
    traffic.step(0.1);
    for (const UrbanVehicle& v : traffic.vehicles()) {
      const auto [it, fresh] = previous.try_emplace(v.id, v.previous);
      if (!fresh && it->second != v.previous && traffic.signal_at(v.previous) >= 0) ++from_signals;
      it->second = v.previous;
      if (v.speed_mps < 0.1) {
        stopped_since.try_emplace(v.id, traffic.time_s());
        s.longest_stop_s = std::max(s.longest_stop_s, traffic.time_s() - stopped_since[v.id]);
      } else {
        stopped_since.erase(v.id);
      }
    }
  }
  std::cout << "Karlsruhe, 180 s with " << heads.size() << " heads in " << phases << " phases: "
            << traffic.stats().signal_waits << " vehicle-steps held at a signal, " << from_signals
            << " passages from signalled approaches of " << traffic.movements().size() << ", longest stop "
            << s.longest_stop_s << " s\n";
  EXPECT_EQ(traffic.stats().red_entries, 0u);
  EXPECT_GT(traffic.stats().signal_waits, 0u) << "someone met a red light";
  EXPECT_GT(from_signals, 5u) << "and went on at green";
  EXPECT_LT(s.longest_stop_s, 90.0);

  // Off: no heads, the same junctions passed in arrival order.
  spec.signals = false;
  EXPECT_TRUE(UrbanTraffic(world, spec).signals().empty());
}

// eval --map counts turn movements from trajectories alone (junction_passages): on the simulator's own
// trajectories it must find the movements the traffic model made.
TEST(UrbanTraffic, TrajectoriesGiveTheTurnMovementsTheTrafficMade) {
  for (const bool lht : {false, true}) {
    const worldmodel::WorldModel world = grid_world(lht);
    UrbanTrafficSpec spec;
    spec.vehicles = 50;
    spec.cyclists = 0;  // a cyclist rides 0.8 m right of its lane's centre: near a junction that may be the next lane
    spec.seed = 3;
    UrbanTraffic traffic(world, spec);
    std::map<ObjectId, std::vector<worldmodel::TrajectoryPoint>> paths;
    for (int k = 0; k < 1200; ++k) {
      traffic.step(0.1);
      for (const UrbanVehicle& v : traffic.vehicles()) paths[v.id].push_back({v.x_m, v.y_m, v.yaw_rad});
    }
    std::map<std::tuple<worldmodel::Id, worldmodel::Id, Turn>, int> made, found;
    for (const TurnMovement& m : traffic.movements()) ++made[{m.approach, m.exit, m.turn}];
    std::size_t passages = 0;
    for (const auto& [id, points] : paths) {
      for (const worldmodel::JunctionPassage& p : worldmodel::junction_passages(world, traffic.junctions(), points)) {
        ++found[{world.map().lanelets[p.approach].id, world.map().lanelets[p.exit].id, p.turn}];
        ++passages;
      }
    }
    std::cout << (lht ? "LHT" : "RHT") << ": the traffic made " << traffic.movements().size()
              << " passages, its trajectories show " << passages << "\n";
    // A vehicle still inside a junction at the end has no recorded passage and no exit point either.
    EXPECT_EQ(found, made);
  }
}

TEST(UrbanTraffic, AgentsStayOnTheNetworkWhereTheyStart) {
  const worldmodel::WorldModel world = grid_world();
  // A start lanelet: the first road lanelet away from junctions.
  UrbanTraffic probe(world, UrbanTrafficSpec{});
  worldmodel::Id start = 0;
  for (std::uint32_t l = 0; l < world.map().lanelets.size() && start == 0; ++l) {
    if (world.is_road(l) && !probe.is_junction(l) && !world.successors(l).empty()) start = world.map().lanelets[l].id;
  }
  ASSERT_NE(start, 0);
  UrbanTrafficSpec spec;
  spec.vehicles = 40;
  UrbanAgentSpec cav1{.id = "cav1", .start_lanelet = start};
  UrbanAgentSpec cav2{.id = "cav2", .length_m = 4.9};
  UrbanTraffic traffic(world, spec, {cav1, cav2});
  ASSERT_NE(traffic.agent("cav1"), nullptr);
  ASSERT_NE(traffic.agent("cav2"), nullptr);
  EXPECT_EQ(traffic.agent("nobody"), nullptr);
  EXPECT_EQ(traffic.agent("cav2")->length_m, 4.9);
  EXPECT_EQ(traffic.agent("cav1")->type, "cav");
  const worldmodel::LaneQuery at = world.query(traffic.agent("cav1")->x_m, traffic.agent("cav1")->y_m);
  EXPECT_EQ(world.map().lanelets[at.lanelet_index].id, start);
  const Eigen::Vector2d from(traffic.agent("cav1")->x_m, traffic.agent("cav1")->y_m);
  const RunStats s = run(traffic, 120.0);
  EXPECT_EQ(s.overlaps, 0u);
  ASSERT_NE(traffic.agent("cav1"), nullptr) << "an agent never leaves";
  ASSERT_NE(traffic.agent("cav2"), nullptr);
  EXPECT_GT((Eigen::Vector2d(traffic.agent("cav1")->x_m, traffic.agent("cav1")->y_m) - from).norm(), 50.0);
  EXPECT_EQ(traffic.bodies().size(), traffic.vehicles().size() + traffic.pedestrians().people().size());
  try {
    UrbanTraffic bad(world, spec, {UrbanAgentSpec{.id = "cav1", .start_lanelet = 987654321}});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("agent 'cav1': start lanelet 987654321 is no road lanelet"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cooptraj::sim
