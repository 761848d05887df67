#include "cooptraj/engine/row_builder.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/geometry.hpp"

namespace cooptraj::engine {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double degrees_wrapped(double rad) {
  double deg = std::round(wrap_angle(rad) * kRadToDeg * 1000.0) / 1000.0;
  if (deg <= -180.0) deg += 360.0;
  return deg;
}

/// Whether a road lanelet lies within `radius_m` of (x, y): the road model asked at eight points around
/// it, at the radius and half of it (a road is wider than the gaps between them).
bool near_road(const RoadModel& road, double x_m, double y_m, double radius_m) {
  for (const double r : {0.5 * radius_m, radius_m}) {
    for (int k = 0; k < 8; ++k) {
      const double a = k * std::numbers::pi / 4;
      const auto p = road.locate(x_m + r * std::cos(a), y_m + r * std::sin(a), std::numeric_limits<double>::quiet_NaN());
      if (p && p->on_road) return true;
    }
  }
  return false;
}

}  // namespace

std::vector<output::OutputRow> build_rows(const std::vector<tracking::Track>& tracks, TimestampNs tick_ns,
                                          const RowBuilderConfig& config, const RoadModel* road,
                                          const std::optional<ReferencePose>& reference, RowStats& stats) {
  std::optional<RoadPosition> reference_road;
  if (road != nullptr && reference) reference_road = road->locate(reference->x_m, reference->y_m, reference->heading_rad);

  std::vector<output::OutputRow> rows;
  rows.reserve(tracks.size());
  for (const tracking::Track& t : tracks) {
    if (config.confirmed_only && t.status == TrackStatus::kTentative) {
      ++stats.tentative_skipped;
      continue;
    }
    output::OutputRow r;
    r.id = t.id;
    r.time_ns = tick_ns;
    r.pos_x_sv_m = t.x;
    r.pos_y_sv_m = t.y;
    r.pos_z_sv_m = t.z;
    r.heading_sv_m_deg = degrees_wrapped(t.heading);
    r.dim_x_sv = t.length;
    r.dim_y_sv = t.width;
    r.dim_z_sv = t.height;
    r.speed_sv = t.speed;
    r.vel_x_sv_m = t.velocity_x;
    r.vel_y_sv_m = t.velocity_y;
    r.yaw_rate_sv_deg = t.yaw_rate * kRadToDeg;
    r.object_class = t.object_class;
    r.score = t.score;
    r.status = t.status;
    r.observed_by = t.observed_by;
    if (reference) r.distance_sv = std::hypot(t.x - reference->x_m, t.y - reference->y_m);

    if (road != nullptr) {
      const std::optional<RoadPosition> p = road->locate(t.x, t.y, t.heading);
      const bool person = t.object_class == ObjectClass::kPedestrian || t.object_class == ObjectClass::kCyclist;
      if ((!p || !p->on_road) && person && config.person_road_margin_m > 0 &&
          near_road(*road, t.x, t.y, config.person_road_margin_m)) {
        ++stats.persons_beside_road;
        r.extra["off_road"] = "1";
      } else if (!p || !p->on_road) {
        if (config.drop_off_road) {
          ++stats.off_road_dropped;
          continue;
        }
        ++stats.off_road_flagged;
        r.extra["off_road"] = "1";
      }
      if (p && t.speed < config.heading_from_lane_below_mps && std::isfinite(p->road_heading_rad) &&
          std::abs(wrap_angle(t.heading - p->road_heading_rad)) > std::numbers::pi / 2) {
        r.heading_sv_m_deg = degrees_wrapped(t.heading + std::numbers::pi);
        ++stats.headings_from_lane;
      }
      if (p) {
        r.pos_x_sv_f = p->s_m;
        r.pos_y_sv_f = p->d_m;
        r.lanelet_id_sv = p->lanelet_id;
        r.lane_id_sv = p->lane_id;
        r.total_lanes = p->total_lanes;
        // Along-road acceleration: the acceleration vector on the lane direction.
        r.acc_sv = t.acceleration_x * std::cos(p->road_heading_rad) + t.acceleration_y * std::sin(p->road_heading_rad);
        if (reference_road) {
          if (const auto offset = road->offset_from(*reference_road, reference->x_m, reference->y_m, *p, t.x, t.y)) {
            r.closest_distance_longitudinal = offset->longitudinal_m;
            r.closest_distance_lateral = offset->lateral_m;
          }
        }
      }
    } else {
      r.acc_sv = t.acceleration;
    }
    rows.push_back(std::move(r));
  }
  stats.rows += rows.size();
  return rows;
}

}  // namespace cooptraj::engine
