// World model: construction and the point queries. The parts live beside it:
// world_model_geometry.hpp/.cpp (centerlines, polygons, their arithmetic),
// spatial_index.hpp/.cpp (grid and band tables), routing.cpp (topology, lanes,
// routing graph), frenet.cpp.

#include "cooptraj/worldmodel/world_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cooptraj/common/angles.hpp"
#include "spatial_index.hpp"
#include "world_model_geometry.hpp"

namespace cooptraj::worldmodel {

using detail::point_in_polygon;
using detail::polygon_distance;
using detail::project_range;
using detail::Projection;

struct WorldModel::Candidate {
  bool found = false;
  std::uint32_t index = 0;
  bool inside = false;
  bool heading_ok = false;
  double polygon_distance = 0;
  Projection projection;
};

WorldModel::WorldModel(LaneletMap map, const WorldModelConfig& config) : map_(std::move(map)), config_(config) {
  if (!std::isfinite(config_.on_road_margin_m) || config_.on_road_margin_m < 0) {
    throw ConfigError("world model: on_road_margin_m must be finite and >= 0");
  }
  if (!std::isfinite(config_.grid_cell_m) || config_.grid_cell_m <= 0) {
    throw ConfigError("world model: grid_cell_m must be finite and > 0");
  }
  if (!std::isfinite(config_.heading_tolerance_rad) || config_.heading_tolerance_rad < 0) {
    throw ConfigError("world model: heading_tolerance_rad must be finite and >= 0");
  }
  if (map_.lanelets.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw ConfigError("world model: too many lanelets");
  }
  map_.rebuild_index();
  build_geometry();
  build_topology();
  build_lanes();
  index_ = std::make_shared<const detail::SpatialIndex>(geometry_, road_, config_);
}

void WorldModel::build_geometry() {
  geometry_.resize(map_.lanelets.size());
  for (std::size_t i = 0; i < map_.lanelets.size(); ++i) {
    const Lanelet& l = map_.lanelets[i];
    LaneletGeometry& g = geometry_[i];
    g = detail::lanelet_geometry(map_, l);
    const std::string subtype = attribute_or(l.attributes, "subtype", "road");
    g.road = std::find(config_.road_subtypes.begin(), config_.road_subtypes.end(), subtype) !=
             config_.road_subtypes.end();
    if (g.road) road_.push_back(static_cast<std::uint32_t>(i));
  }
}

bool WorldModel::consider(std::uint32_t index, double x, double y, double heading, bool reference,
                          Candidate& best) const {
  const LaneletGeometry& g = geometry_[index];
  const double margin = config_.on_road_margin_m;
  if (x < g.min.x() - margin || x > g.max.x() + margin || y < g.min.y() - margin || y > g.max.y() + margin) {
    return false;
  }
  Candidate c;
  c.index = index;
  c.inside = reference ? point_in_polygon(g.polygon, x, y) : index_->inside(g, index, x, y);
  if (!c.inside) {
    c.polygon_distance = reference ? polygon_distance(g.polygon, x, y) : index_->boundary_distance(g, index, x, y);
    if (c.polygon_distance > margin) return false;
  }
  c.projection =
      reference ? project_range(g, x, y, true, true, nullptr, 0) : index_->project(g, index, x, y, true, true);
  if (!std::isfinite(c.projection.s)) return false;
  c.heading_ok = !std::isfinite(heading) ||
                 std::abs(wrap_angle(heading - c.projection.heading)) <= config_.heading_tolerance_rad;
  c.found = true;
  bool better = !best.found;
  if (!better) {
    if (c.inside != best.inside) {
      better = c.inside;
    } else if (c.heading_ok != best.heading_ok) {
      better = c.heading_ok;
    } else {
      const double mine = c.inside ? std::abs(c.projection.d) : c.polygon_distance;
      const double theirs = best.inside ? std::abs(best.projection.d) : best.polygon_distance;
      better = mine < theirs || (mine == theirs && map_.lanelets[index].id < map_.lanelets[best.index].id);
    }
  }
  if (better) best = c;
  return better;
}

LaneQuery WorldModel::finish(const Candidate& best, double, double) const {
  LaneQuery q;
  if (!best.found) return q;
  q.on_road = true;
  q.inside = best.inside;
  q.lanelet_index = best.index;
  q.lanelet_id = map_.lanelets[best.index].id;
  q.lane_id = lane_id_[best.index];
  q.total_lanes = total_lanes_[best.index];
  q.lane_chain = chain_of_[best.index];
  q.s_lanelet_m = best.projection.s;
  q.s_m = chain_start_s_[best.index] + best.projection.s;
  q.d_m = best.projection.d;
  q.distance_to_road_m = best.inside ? 0.0 : best.polygon_distance;
  q.lanelet_heading_rad = best.projection.heading;
  return q;
}

LaneQuery WorldModel::query(double x_m, double y_m, double heading_rad) const {
  Candidate best;
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return finish(best, x_m, y_m);
  for (const std::uint32_t i : index_->candidates(x_m, y_m)) consider(i, x_m, y_m, heading_rad, false, best);
  return finish(best, x_m, y_m);
}

LaneQuery WorldModel::query_linear_scan(double x_m, double y_m, double heading_rad) const {
  Candidate best;
  if (std::isfinite(x_m) && std::isfinite(y_m)) {
    for (const std::uint32_t i : road_) consider(i, x_m, y_m, heading_rad, true, best);
  }
  return finish(best, x_m, y_m);
}

LaneQuery WorldModel::query_box(const OrientedBox2D& box) const {
  LaneQuery q = query(box.cx, box.cy, box.yaw);
  if (q.on_road || !is_valid(box)) return q;
  for (const Eigen::Vector2d& corner : corners(box)) {
    const LaneQuery cq = query(corner.x(), corner.y(), box.yaw);
    if (cq.on_road) {
      // Centre off road, footprint touches the road: on road, no lanelet of the centre.
      q.on_road = true;
      q.distance_to_road_m = cq.distance_to_road_m;
      break;
    }
  }
  return q;
}

bool WorldModel::is_road(std::size_t i) const { return i < geometry_.size() && geometry_[i].road; }
double WorldModel::lanelet_length_m(std::size_t i) const {
  return i < geometry_.size() ? geometry_[i].centre_s.back() : 0.0;
}

}  // namespace cooptraj::worldmodel
