// eval --map's turn movements per approach (tools/app/turn_counts.hpp) on a
// synthetic city grid: trajectories written along the lanelets' centre lines
// through one junction, observable or not, and a track through another.

#include <gtest/gtest.h>

#include <algorithm>

#include "cooptraj/worldmodel/opendrive.hpp"
#include "turn_counts.hpp"
#include "xodr_grid.hpp"

namespace cooptraj::fusion {
namespace {

namespace wm = cooptraj::worldmodel;

wm::WorldModel grid() {
  testing::XodrGridOptions o;
  o.rows = 3;
  o.cols = 3;
  return wm::WorldModel(wm::opendrive::load_opendrive(testing::make_xodr_grid(o)).map);
}

/// The centre-line points (every metre) of the last 20 m of `a`, all of junction lanelet `j`, the first 20 m of `e`.
std::vector<Eigen::Vector3d> path(const wm::WorldModel& world, std::uint32_t a, std::uint32_t j, std::uint32_t e) {
  std::vector<Eigen::Vector3d> out;
  const auto add = [&](std::uint32_t l, double from, double to) {
    const auto& g = world.geometry(l);
    for (double s = std::max(0.0, from); s < std::min(to, g.centre_s.back()); s += 1.0) {
      const wm::CentrePoint p = wm::centre_point(g, s);
      out.emplace_back(p.p.x(), p.p.y(), p.heading_rad);
    }
  };
  add(a, world.geometry(a).centre_s.back() - 20, 1e9);
  add(j, 0, 1e9);
  add(e, 0, 20);
  return out;
}

/// A junction lanelet with one predecessor and one successor outside junctions, and its turn.
struct Movement {
  std::uint32_t approach = 0, junction = 0, exit = 0;
  wm::Turn turn = wm::Turn::kStraight;
};
std::vector<Movement> movements(const wm::WorldModel& world, const wm::Junctions& junctions) {
  std::vector<Movement> out;
  for (std::uint32_t l = 0; l < world.map().lanelets.size(); ++l) {
    if (!world.is_road(l) || !junctions.is_junction(l) || world.predecessors(l).size() != 1 ||
        junctions.drivable_successors(l).size() != 1) {
      continue;
    }
    const std::uint32_t a = world.predecessors(l)[0], e = junctions.drivable_successors(l)[0];
    if (!junctions.is_junction(a) && !junctions.is_junction(e)) out.push_back({a, l, e, junctions.turn(a, e)});
  }
  return out;
}

TEST(TurnCounts, CountsObservablePassagesPerApproachAndTurn) {
  const wm::WorldModel world = grid();
  const wm::Junctions junctions(world);
  const std::vector<Movement> all = movements(world, junctions);
  ASSERT_GE(all.size(), 2u);
  // A movement whose approach has another turn too (the grid's outer lanes go straight or right).
  const auto first = std::find_if(all.begin(), all.end(), [&](const Movement& x) {
    return std::any_of(all.begin(), all.end(),
                       [&](const Movement& y) { return y.approach == x.approach && y.turn != x.turn; });
  });
  ASSERT_NE(first, all.end());
  const Movement m = *first;
  // Another movement from another approach with another turn.
  const auto other = std::find_if(all.begin(), all.end(),
                                  [&](const Movement& x) { return x.approach != m.approach && x.turn != m.turn; });
  ASSERT_NE(other, all.end());

  std::vector<metrics::GroundTruthRow> truth;
  std::vector<output::OutputRow> tracks;
  const auto drive = [&](const Movement& mv, std::uint64_t truth_id, bool visible, std::uint64_t track_id) {
    TimestampNs t = 0;
    for (const Eigen::Vector3d& p : path(world, mv.approach, mv.junction, mv.exit)) {
      t += 100'000'000;
      if (truth_id != 0) {
        metrics::GroundTruthRow r;
        r.id = truth_id;
        r.time_ns = t;
        r.x_m = p.x();
        r.y_m = p.y();
        r.heading_deg = p.z() * 180.0 / 3.141592653589793;
        r.visible = visible;
        truth.push_back(r);
      }
      if (track_id != 0) {
        output::OutputRow o;
        o.id = track_id;
        o.time_ns = t;
        o.pos_x_sv_m = p.x();
        o.pos_y_sv_m = p.y();
        o.heading_sv_m_deg = p.z() * 180.0 / 3.141592653589793;
        tracks.push_back(o);
      }
    }
  };
  drive(m, 1, true, 7);        // observed and tracked
  drive(m, 2, false, 0);       // too few returns: not observable, left out
  drive(*other, 0, false, 8);  // a track where the truth has no passage: one too many
  const TurnCounts c = count_turns(world, junctions, truth, tracks);
  EXPECT_EQ(c.truth_passages, 1u);
  EXPECT_EQ(c.truth_unobservable, 1u);
  EXPECT_EQ(c.track_passages, 2u);
  EXPECT_EQ(c.counted, 1u);
  EXPECT_EQ(c.overcounted, 1u);
  EXPECT_DOUBLE_EQ(c.accuracy(), 1.0);
  ASSERT_EQ(c.cells.size(), 2u);
  const auto cell = std::find_if(c.cells.begin(), c.cells.end(), [&](const TurnCountCell& x) {
    return x.approach == world.map().lanelets[m.approach].id;
  });
  ASSERT_NE(cell, c.cells.end());
  EXPECT_EQ(cell->turn, m.turn);
  EXPECT_EQ(cell->truth, 1u);
  EXPECT_EQ(cell->tracks, 1u);
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["counted"], 1);
  EXPECT_EQ(j["cells"].size(), 2u);

  // A track that turns the other way from the same approach is no count.
  tracks.clear();
  const auto wrong = std::find_if(all.begin(), all.end(),
                                  [&](const Movement& x) { return x.approach == m.approach && x.turn != m.turn; });
  ASSERT_NE(wrong, all.end());
  drive(*wrong, 0, false, 9);
  const TurnCounts w = count_turns(world, junctions, truth, tracks);
  EXPECT_EQ(w.counted, 0u);
  EXPECT_EQ(w.overcounted, 1u);
  EXPECT_DOUBLE_EQ(w.accuracy(), 0.0);
}

}  // namespace
}  // namespace cooptraj::fusion
