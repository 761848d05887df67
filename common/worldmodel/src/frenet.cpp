// World model: Frenet coordinates per lanelet and along routes (lane chains, FrenetRoute).

#include "cooptraj/worldmodel/world_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "spatial_index.hpp"
#include "world_model_geometry.hpp"

namespace cooptraj::worldmodel {

using detail::box_distance;
using detail::Projection;

FrenetPoint WorldModel::frenet_in_lanelet(std::size_t lanelet_index, double x_m, double y_m) const {
  FrenetPoint f;
  if (lanelet_index >= geometry_.size() || !std::isfinite(x_m) || !std::isfinite(y_m)) return f;
  const Projection p = index_->project(geometry_[lanelet_index], lanelet_index, x_m, y_m, true, true);
  f.s_m = p.s;
  f.d_m = p.d;
  f.heading_rad = p.heading;
  f.lanelet_id = map_.lanelets[lanelet_index].id;
  return f;
}

Result<FrenetRoute> WorldModel::make_route(std::span<const Id> lanelet_ids) const {
  FrenetRoute route;
  for (std::size_t k = 0; k < lanelet_ids.size(); ++k) {
    const std::optional<std::size_t> index = map_.lanelet_index(lanelet_ids[k]);
    if (!index) return Status(StatusCode::kNotFound, "route: no lanelet " + std::to_string(lanelet_ids[k]));
    const auto i = static_cast<std::uint32_t>(*index);
    if (k > 0) {
      const auto& succ = successors_[route.lanelets.back()];
      if (std::find(succ.begin(), succ.end(), i) == succ.end()) {
        return Status(StatusCode::kInvalidArgument, "route: lanelet " + std::to_string(lanelet_ids[k]) +
                                                        " does not follow lanelet " + std::to_string(lanelet_ids[k - 1]));
      }
    }
    route.lanelets.push_back(i);
    route.start_s_m.push_back(route.length_m);
    route.length_m += geometry_[i].centre_s.back();
  }
  return route;
}

FrenetRoute WorldModel::lane_route(std::size_t lanelet_index) const {
  FrenetRoute route;
  if (lanelet_index >= geometry_.size() || !geometry_[lanelet_index].road) {
    if (lanelet_index < geometry_.size()) {
      route.lanelets.push_back(static_cast<std::uint32_t>(lanelet_index));
      route.start_s_m.push_back(0);
      route.length_m = geometry_[lanelet_index].centre_s.back();
    }
    return route;
  }
  for (const std::uint32_t i : chains_[chain_of_[lanelet_index]]) {
    route.lanelets.push_back(i);
    route.start_s_m.push_back(route.length_m);
    route.length_m += geometry_[i].centre_s.back();
  }
  return route;
}

FrenetPoint WorldModel::to_frenet(const FrenetRoute& route, double x_m, double y_m) const {
  FrenetPoint f;
  if (route.lanelets.empty() || !std::isfinite(x_m) || !std::isfinite(y_m)) return f;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t last = route.lanelets.size() - 1;
  for (std::size_t k = 0; k <= last; ++k) {
    const std::uint32_t i = route.lanelets[k];
    if (i >= geometry_.size()) continue;
    // The centerline lies inside the polygon's box: a box farther than the best is no better.
    if (box_distance(geometry_[i], x_m, y_m) > best) continue;
    const Projection p = index_->project(geometry_[i], i, x_m, y_m, k == 0, k == last);
    if (p.distance < best) {
      best = p.distance;
      f.s_m = route.start_s_m[k] + p.s;
      f.d_m = p.d;
      f.heading_rad = p.heading;
      f.lanelet_id = map_.lanelets[i].id;
    }
  }
  return f;
}

RelativeFrenet WorldModel::relative_frenet(const FrenetRoute& route, double sv_x_m, double sv_y_m, double cav_x_m,
                                           double cav_y_m) const {
  const FrenetPoint sv = to_frenet(route, sv_x_m, sv_y_m);
  const FrenetPoint cav = to_frenet(route, cav_x_m, cav_y_m);
  return {sv.s_m - cav.s_m, sv.d_m - cav.d_m};
}

}  // namespace cooptraj::worldmodel
