// World model: topology (successors, neighbours), lanes and lane chains, the
// routing graph and shortest routes over it.

#include "cooptraj/worldmodel/world_model.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>
#include <unordered_map>

namespace cooptraj::worldmodel {

namespace {

bool lane_change_allowed(const LineString& line) {
  if (const std::string* v = find_attribute(line.attributes, "lane_change")) return *v == "yes";
  const std::string type = attribute_or(line.attributes, "type", "");
  const std::string subtype = attribute_or(line.attributes, "subtype", "");
  return type == "virtual" || subtype == "dashed";
}

const std::vector<std::uint32_t>& empty_list() {
  static const std::vector<std::uint32_t> empty;
  return empty;
}
std::optional<std::uint32_t> as_index(std::int64_t v) {
  if (v < 0) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}

}  // namespace

void WorldModel::build_topology() {
  const std::size_t n = map_.lanelets.size();
  successors_.assign(n, {});
  predecessors_.assign(n, {});
  left_.assign(n, -1);
  right_.assign(n, -1);
  opposite_left_.assign(n, -1);
  auto endpoint = [&](std::size_t line, bool inverted, bool end) {
    const auto& pts = map_.line_strings[line].points;
    return static_cast<std::uint64_t>((end != inverted) ? pts.back() : pts.front());
  };
  auto key = [](std::uint64_t a, std::uint64_t b) { return (a << 32) ^ b; };
  std::unordered_multimap<std::uint64_t, std::uint32_t> by_start;
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    by_start.emplace(key(endpoint(l.left, l.left_inverted, false), endpoint(l.right, l.right_inverted, false)), i);
  }
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    const auto range =
        by_start.equal_range(key(endpoint(l.left, l.left_inverted, true), endpoint(l.right, l.right_inverted, true)));
    for (auto it = range.first; it != range.second; ++it) {
      const Lanelet& next = map_.lanelets[it->second];
      // The key is a hash: confirm the points.
      if (endpoint(next.left, next.left_inverted, false) != endpoint(l.left, l.left_inverted, true) ||
          endpoint(next.right, next.right_inverted, false) != endpoint(l.right, l.right_inverted, true) ||
          it->second == i) {
        continue;
      }
      successors_[i].push_back(it->second);
      predecessors_[it->second].push_back(i);
    }
  }
  for (auto& v : successors_) std::sort(v.begin(), v.end());
  for (auto& v : predecessors_) std::sort(v.begin(), v.end());

  // Neighbours through shared line strings.
  struct Use {
    std::uint32_t lanelet;
    bool is_left;
    bool inverted;
  };
  std::unordered_map<std::size_t, std::vector<Use>> uses;
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    uses[l.left].push_back({i, true, l.left_inverted});
    uses[l.right].push_back({i, false, l.right_inverted});
  }
  for (const std::uint32_t i : road_) {
    const Lanelet& l = map_.lanelets[i];
    for (const Use& u : uses[l.left]) {
      if (u.lanelet == i) continue;
      if (!u.is_left && u.inverted == l.left_inverted && left_[i] < 0) {
        left_[i] = u.lanelet;
        right_[u.lanelet] = i;
      }
      if (u.is_left && u.inverted != l.left_inverted && opposite_left_[i] < 0) opposite_left_[i] = u.lanelet;
    }
  }
}

void WorldModel::build_lanes() {
  const std::size_t n = map_.lanelets.size();
  lane_id_.assign(n, 0);
  total_lanes_.assign(n, 0);
  for (const std::uint32_t i : road_) {
    int left_count = 0;
    int right_count = 0;
    std::vector<std::int64_t> visited{i};
    for (std::int64_t j = left_[i]; j >= 0 && std::find(visited.begin(), visited.end(), j) == visited.end();
         j = left_[static_cast<std::size_t>(j)]) {
      visited.push_back(j);
      ++left_count;
    }
    for (std::int64_t j = right_[i]; j >= 0 && std::find(visited.begin(), visited.end(), j) == visited.end();
         j = right_[static_cast<std::size_t>(j)]) {
      visited.push_back(j);
      ++right_count;
    }
    lane_id_[i] = left_count + 1;
    total_lanes_[i] = left_count + right_count + 1;
  }

  // Lane chains: follow unique successor / unique predecessor links.
  chain_of_.assign(n, 0);
  chain_start_s_.assign(n, 0.0);
  std::vector<bool> assigned(n, false);
  auto continues = [&](std::uint32_t from) -> std::int64_t {
    if (successors_[from].size() != 1) return -1;
    const std::uint32_t next = successors_[from].front();
    return predecessors_[next].size() == 1 ? static_cast<std::int64_t>(next) : -1;
  };
  auto walk = [&](std::uint32_t start) {
    std::vector<std::uint32_t> chain;
    double s = 0;
    for (std::int64_t j = start; j >= 0 && !assigned[static_cast<std::size_t>(j)];
         j = continues(static_cast<std::uint32_t>(j))) {
      const auto k = static_cast<std::uint32_t>(j);
      assigned[k] = true;
      chain_of_[k] = static_cast<std::uint32_t>(chains_.size());
      chain_start_s_[k] = s;
      s += geometry_[k].centre_s.back();
      chain.push_back(k);
    }
    chains_.push_back(std::move(chain));
  };
  for (const std::uint32_t i : road_) {
    const bool has_unique_pred =
        predecessors_[i].size() == 1 && continues(predecessors_[i].front()) == static_cast<std::int64_t>(i);
    if (!has_unique_pred) walk(i);
  }
  for (const std::uint32_t i : road_) {
    if (!assigned[i]) walk(i);  // pure cycles (ring roads): broken at the lowest index
  }

  edges_.assign(n, {});
  for (const std::uint32_t i : road_) {
    for (const std::uint32_t s : successors_[i]) {
      edges_[i].push_back({s, RoutingEdge::Kind::kSuccessor, geometry_[i].centre_s.back()});
    }
    const Lanelet& l = map_.lanelets[i];
    if (left_[i] >= 0 && lane_change_allowed(map_.line_strings[l.left])) {
      edges_[i].push_back({static_cast<std::uint32_t>(left_[i]), RoutingEdge::Kind::kLeft, config_.lane_change_cost_m});
    }
    if (right_[i] >= 0 && lane_change_allowed(map_.line_strings[l.right])) {
      edges_[i].push_back(
          {static_cast<std::uint32_t>(right_[i]), RoutingEdge::Kind::kRight, config_.lane_change_cost_m});
    }
  }
}

const std::vector<std::uint32_t>& WorldModel::successors(std::size_t i) const {
  return i < successors_.size() ? successors_[i] : empty_list();
}
const std::vector<std::uint32_t>& WorldModel::predecessors(std::size_t i) const {
  return i < predecessors_.size() ? predecessors_[i] : empty_list();
}
std::optional<std::uint32_t> WorldModel::left_neighbour(std::size_t i) const {
  return i < left_.size() ? as_index(left_[i]) : std::nullopt;
}
std::optional<std::uint32_t> WorldModel::right_neighbour(std::size_t i) const {
  return i < right_.size() ? as_index(right_[i]) : std::nullopt;
}
std::optional<std::uint32_t> WorldModel::opposite_left_neighbour(std::size_t i) const {
  return i < opposite_left_.size() ? as_index(opposite_left_[i]) : std::nullopt;
}
int WorldModel::lane_id(std::size_t i) const { return i < lane_id_.size() ? lane_id_[i] : 0; }
int WorldModel::total_lanes(std::size_t i) const { return i < total_lanes_.size() ? total_lanes_[i] : 0; }
const std::vector<RoutingEdge>& WorldModel::routing_edges(std::size_t i) const {
  static const std::vector<RoutingEdge> empty;
  return i < edges_.size() ? edges_[i] : empty;
}

std::optional<std::vector<std::uint32_t>> WorldModel::shortest_path(std::size_t from, std::size_t to) const {
  const std::size_t n = geometry_.size();
  if (from >= n || to >= n) return std::nullopt;
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> parent(n, -1);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[from] = 0;
  open.emplace(0.0, static_cast<std::uint32_t>(from));
  while (!open.empty()) {
    const auto [c, i] = open.top();
    open.pop();
    if (c > cost[i]) continue;
    if (i == to) break;
    for (const RoutingEdge& e : edges_[i]) {
      if (c + e.cost_m < cost[e.to]) {
        cost[e.to] = c + e.cost_m;
        parent[e.to] = i;
        open.emplace(cost[e.to], e.to);
      }
    }
  }
  if (!std::isfinite(cost[to])) return std::nullopt;
  std::vector<std::uint32_t> path;
  for (std::int64_t i = static_cast<std::int64_t>(to); i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    path.push_back(static_cast<std::uint32_t>(i));
  }
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace cooptraj::worldmodel
