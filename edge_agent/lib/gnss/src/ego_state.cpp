#include "cooptraj/gnss/ego_state.hpp"

#include <cmath>
#include <cstdlib>

namespace cooptraj::gnss {

EgoStateBuilder::EgoStateBuilder(EgoStateConfig config, std::optional<geodesy::MapFrame> map_frame)
    : config_(std::move(config)), map_frame_(std::move(map_frame)) {}

std::optional<TimestampNs> EgoStateBuilder::stamp_of(const GnssSample& s) const noexcept {
  const bool sensor_first = config_.stamp == StampSource::kSensor;
  const bool has_first = sensor_first ? s.has_sensor_time : s.has_receive_time;
  const bool has_other = sensor_first ? s.has_receive_time : s.has_sensor_time;
  if (has_first) return sensor_first ? s.sensor_stamp_ns : s.receive_stamp_ns;
  if (config_.fallback_to_other && has_other) return sensor_first ? s.receive_stamp_ns : s.sensor_stamp_ns;
  return std::nullopt;
}

bool EgoStateBuilder::fresh(const Aux& aux, TimestampNs stamp_ns) const noexcept {
  return aux.valid && std::llabs(stamp_ns - aux.stamp_ns) <= config_.max_aux_age_ns;
}

std::optional<Result<EgoOutput>> EgoStateBuilder::add(const GnssSample& s) {
  const std::optional<TimestampNs> stamp = stamp_of(s);
  auto remember = [&](Aux& aux) {
    if (!stamp) return;
    aux.valid = true;
    aux.stamp_ns = *stamp;
    aux.sample = s;
  };
  if (s.has(content::kVelocity)) remember(velocity_);
  if (s.has(content::kAttitude)) remember(attitude_);
  if (s.has(content::kHeading) || s.has(content::kAttitude)) remember(heading_);
  if (s.has(content::kPositionCovariance)) remember(covariance_);
  if (s.has(content::kAngularRate)) remember(rate_);
  if (!s.has(content::kPosition)) return std::nullopt;

  if (s.fix_quality == FixQuality::kNone && !config_.include_no_fix) {
    ++stats_.no_fix;
    return Result<EgoOutput>(Status(StatusCode::kOutOfRange, s.message + " has no fix"));
  }
  if (!stamp) {
    ++stats_.no_stamp;
    return Result<EgoOutput>(Status(StatusCode::kUnavailable, s.message + " has no usable time stamp"));
  }
  const double altitude = std::isfinite(s.height_m) ? s.height_m : s.altitude_msl_m;
  const geodesy::GeoPoint geo{s.latitude_deg, s.longitude_deg, std::isfinite(altitude) ? altitude : 0.0};
  const auto utm = geodesy::try_to_utm(geo);
  if (!utm) {
    ++stats_.bad_position;
    return Result<EgoOutput>(utm.status());
  }

  EgoOutput out;
  out.source_message = s.message;
  out.stamp_ns = *stamp;
  EgoState& e = out.state;
  e.header.agent_id = config_.agent_id;
  e.header.frame_id = config_.frame_id;
  e.header.sensor_stamp_ns = *stamp;
  e.header.receive_stamp_ns = s.has_receive_time ? s.receive_stamp_ns : *stamp;
  e.header.sequence_number = sequence_++;
  e.latitude_deg = s.latitude_deg;
  e.longitude_deg = s.longitude_deg;
  e.altitude_m = std::isfinite(altitude) ? altitude : kNaN;
  e.utm_x = utm->easting_m;
  e.utm_y = utm->northing_m;
  e.utm_z = utm->altitude_m;
  e.utm_zone = utm->zone;
  e.utm_north = utm->north;
  e.fix_quality = s.fix_quality;
  e.roll = e.pitch = e.yaw = kNaN;
  e.velocity_east = e.velocity_north = e.velocity_up = kNaN;

  const GnssSample* vel = s.has(content::kVelocity) ? &s : (fresh(velocity_, *stamp) ? &velocity_.sample : nullptr);
  if (vel) {
    out.has_velocity = true;
    e.velocity_east = vel->velocity_east_mps;
    e.velocity_north = vel->velocity_north_mps;
    e.velocity_up = vel->velocity_up_mps;
  }
  const GnssSample* att = s.has(content::kAttitude) ? &s : (fresh(attitude_, *stamp) ? &attitude_.sample : nullptr);
  const GnssSample* hdg = att ? att : (fresh(heading_, *stamp) ? &heading_.sample : nullptr);
  if (att) {
    out.has_attitude = true;
    e.roll = att->roll_rad;
    e.pitch = att->pitch_rad;
  }
  if (hdg) {
    out.has_heading = true;
    e.yaw = hdg->yaw_rad;
  }
  const GnssSample* cov =
      s.has(content::kPositionCovariance) ? &s : (fresh(covariance_, *stamp) ? &covariance_.sample : nullptr);
  if (cov) e.position_covariance = cov->position_covariance_enu_m2;
  if (fresh(rate_, *stamp)) e.yaw_rate = rate_.sample.angular_rate_rps[2];

  if (map_frame_) {
    const auto p_map = map_frame_->try_to_map(geo);
    if (p_map) {
      out.has_map_pose = true;
      if (out.has_heading) {
        out.map_yaw_rad = map_frame_->map_yaw_from_enu_yaw(e.yaw, geo);
        const auto pose = map_frame_->body_pose_in_map(geo, out.has_attitude ? e.roll : 0.0,
                                                       out.has_attitude ? e.pitch : 0.0, e.yaw);
        if (pose) out.T_map_body = *pose;
      } else {
        out.T_map_body = Pose::Identity();
        out.T_map_body.translation() = *p_map;
      }
    }
  }
  ++stats_.outputs;
  return Result<EgoOutput>(std::move(out));
}

}  // namespace cooptraj::gnss
