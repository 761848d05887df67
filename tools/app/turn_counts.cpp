#include "turn_counts.hpp"

#include <algorithm>
#include <map>
#include <numbers>
#include <utility>

namespace cooptraj::fusion {
namespace {

namespace wm = cooptraj::worldmodel;

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Rows grouped by object id, each group in time order (indices into `rows`).
template <typename Row, typename Id, typename Time>
std::map<std::uint64_t, std::vector<std::size_t>> by_object(const std::vector<Row>& rows, Id id, Time time) {
  std::map<std::uint64_t, std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < rows.size(); ++i) out[id(rows[i])].push_back(i);
  for (auto& [object, indices] : out) {
    std::stable_sort(indices.begin(), indices.end(),
                     [&](std::size_t a, std::size_t b) { return time(rows[a]) < time(rows[b]); });
  }
  return out;
}

}  // namespace

TurnCounts count_turns(const wm::WorldModel& world, const wm::Junctions& junctions,
                       const std::vector<metrics::GroundTruthRow>& truth,
                       const std::vector<output::OutputRow>& tracks) {
  std::map<std::pair<wm::Id, wm::Turn>, TurnCountCell> cells;
  const auto cell = [&](std::uint32_t approach, wm::Turn turn) -> TurnCountCell& {
    const wm::Id id = world.map().lanelets[approach].id;
    TurnCountCell& c = cells[{id, turn}];
    c.approach = id;
    c.turn = turn;
    return c;
  };
  TurnCounts out;
  for (const auto& [id, indices] : by_object(
           truth, [](const auto& r) { return r.id; }, [](const auto& r) { return r.time_ns; })) {
    std::vector<wm::TrajectoryPoint> points;
    points.reserve(indices.size());
    for (const std::size_t i : indices)
      points.push_back({truth[i].x_m, truth[i].y_m, truth[i].heading_deg * kDegToRad});
    for (const wm::JunctionPassage& p : wm::junction_passages(world, junctions, points)) {
      std::size_t visible = 0;
      for (std::size_t k = p.first; k <= p.last; ++k) visible += truth[indices[k]].visible ? 1 : 0;
      if (2 * visible < p.last - p.first + 1) {
        ++out.truth_unobservable;
        continue;
      }
      ++cell(p.approach, p.turn).truth;
      ++out.truth_passages;
    }
  }
  for (const auto& [id, indices] : by_object(
           tracks, [](const auto& r) { return r.id; }, [](const auto& r) { return r.time_ns; })) {
    std::vector<wm::TrajectoryPoint> points;
    points.reserve(indices.size());
    for (const std::size_t i : indices) {
      points.push_back({tracks[i].pos_x_sv_m, tracks[i].pos_y_sv_m, tracks[i].heading_sv_m_deg * kDegToRad});
    }
    for (const wm::JunctionPassage& p : wm::junction_passages(world, junctions, points)) {
      ++cell(p.approach, p.turn).tracks;
      ++out.track_passages;
    }
  }
  for (auto& [key, c] : cells) {
    out.counted += std::min(c.truth, c.tracks);
    out.overcounted += c.tracks > c.truth ? c.tracks - c.truth : 0;
    out.cells.push_back(c);
  }
  return out;
}

nlohmann::json to_json(const TurnCounts& counts) {
  nlohmann::json cells = nlohmann::json::array();
  for (const TurnCountCell& c : counts.cells) {
    cells.push_back(
        {{"approach_lanelet", c.approach}, {"turn", wm::turn_name(c.turn)}, {"truth", c.truth}, {"tracks", c.tracks}});
  }
  return {{"truth_passages", counts.truth_passages},
          {"truth_unobservable", counts.truth_unobservable},
          {"track_passages", counts.track_passages},
          {"counted", counts.counted},
          {"overcounted", counts.overcounted},
          {"accuracy", counts.accuracy()},
          {"cells", cells}};
}

}  // namespace cooptraj::fusion
