#include "cooptraj/tracking/tracker.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::tracking {
namespace {

using MeasVector = Eigen::Matrix<double, kMeasurementSize, 1>;
using MeasMatrix = Eigen::Matrix<double, kMeasurementSize, kMeasurementSize>;

constexpr double kPi = std::numbers::pi;
/// A box at least this much longer (wider) than its visible extent was grown [m].
constexpr double kGrownEpsilonM = 0.05;
/// Whether a box's `extent` was grown beyond the `visible` one its returns
/// spanned (0 = not given: measured).
bool grown(double visible, double extent) { return visible > 0 && visible < extent - kGrownEpsilonM; }
/// A truck of which this share of the typical truck's length was measured
/// is measured whole (a rigid truck); below it, its far end may be hidden.
constexpr double kTruckSeenWhole = 0.8;

bool is_road_vehicle(ObjectClass c) { return c == ObjectClass::kCar || c == ObjectClass::kTruck; }

bool classes_compatible(ObjectClass a, ObjectClass b, bool vehicles_compatible) {
  return a == b || a == ObjectClass::kUnknown || b == ObjectClass::kUnknown ||
         (vehicles_compatible && is_road_vehicle(a) && is_road_vehicle(b));
}

bool covariance_usable(const Covariance3& c) {
  bool any = false;
  for (const double v : c) {
    if (!std::isfinite(v)) return false;
    any = any || v != 0.0;
  }
  return any && c[0] > 0.0 && c[4] > 0.0 && c[8] > 0.0;
}

OrientedBox3D box_of(const StateVector& x) {
  return OrientedBox3D{{x(kX), x(kY), x(kLength), x(kWidth), x(kYaw)}, x(kZ), x(kHeight)};
}

}  // namespace

config::Problems problems(const TrackerConfig& c) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const config::Range<double> positive{0.0, kInf, true, true};       // finite and > 0
  const config::Range<double> non_negative{0.0, kInf, false, true};  // finite and >= 0
  config::Problems out;
  const ProcessNoise& n = c.process_noise;
  config::require_in(out, "process_noise.acceleration", n.acceleration, non_negative);
  config::require_in(out, "process_noise.jerk", n.jerk, non_negative);
  config::require_in(out, "process_noise.vertical_acceleration", n.vertical_acceleration, non_negative);
  config::require_in(out, "process_noise.yaw", n.yaw, non_negative);
  config::require_in(out, "process_noise.yaw_acceleration", n.yaw_acceleration, non_negative);
  config::require_in(out, "process_noise.dimension", n.dimension, non_negative);
  config::require_in(out, "position_std_m", c.position_std_m, positive);
  config::require_in(out, "vertical_std_m", c.vertical_std_m, positive);
  config::require_in(out, "yaw_std_rad", c.yaw_std_rad, positive);
  config::require_in(out, "dimension_std_m", c.dimension_std_m, positive);
  config::require_in(out, "initial_velocity_std_mps", c.initial_velocity_std_mps, positive);
  config::require_in(out, "initial_acceleration_std_mps2", c.initial_acceleration_std_mps2, positive);
  config::require_in(out, "initial_yaw_rate_std_rps", c.initial_yaw_rate_std_rps, positive);
  config::require_in(out, "max_distance_m", c.max_distance_m, positive);
  config::require_in(out, "max_mahalanobis_sq", c.max_mahalanobis_sq, positive);
  config::require_in(out, "lateral_gate_m", c.lateral_gate_m, non_negative);
  config::require_in(out, "lateral_gate_speed_mps", c.lateral_gate_speed_mps, non_negative);
  config::require_in(out, "min_iou", c.min_iou, config::Range{0.0, 1.0, false, true});
  config::require_in(out, "max_dimension_m", c.max_dimension_m, positive);
  config::require_in(out, "max_abs_coordinate_m", c.max_abs_coordinate_m, positive);
  config::require_in(out, "vehicle_min_speed_mps", c.vehicle_min_speed_mps, config::at_least(0.0));
  config::require_in(out, "road_vehicle_min_speed_mps", c.road_vehicle_min_speed_mps, config::at_least(0.0));
  config::require_in(out, "vehicle_min_length_m", c.vehicle_min_length_m, config::at_least(0.0));
  config::require_in(out, "vehicle_min_width_m", c.vehicle_min_width_m, config::at_least(0.0));
  config::require_in(out, "vehicle_max_width_m", c.vehicle_max_width_m, config::at_least(0.0));
  config::require_in(out, "car_max_width_m", c.car_max_width_m, config::at_least(0.0));
  config::require_in(out, "max_face_width_m", c.max_face_width_m, config::at_least(0.0));
  config::require_in(out, "grown_dimension_std_m", c.grown_dimension_std_m, config::at_least(0.0));
  config::require_in(out, "truck_min_width_m", c.truck_min_width_m, config::at_least(0.0));
  config::require_in(out, "truck_typical_length_m", c.truck_typical_length_m, config::at_least(0.0));
  config::require_in(out, "birth_exclusion_m", c.birth_exclusion_m, config::at_least(0.0));
  config::require_in(out, "birth_exclusion_box_m", c.birth_exclusion_box_m, config::at_least(0.0));
  config::require_in(out, "duplicate_distance_m", c.duplicate_distance_m, config::at_least(0.0));
  config::require_in(out, "duplicate_speed_mps", c.duplicate_speed_mps, config::at_least(0.0));
  config::require_in(out, "duplicate_batches", c.duplicate_batches, config::at_least(0));
  config::require_in(out, "min_hits_to_confirm", c.min_hits_to_confirm, config::Range<std::uint32_t>{1, 1000});
  config::require_in(out, "startup_confirm_batches", c.startup_confirm_batches,
                     config::Range<std::uint32_t>{0, 1000000});
  config::require_duration_in(out, "max_coast", c.max_coast_ns, config::at_least<DurationNs>(0));
  config::require_duration_in(out, "max_tentative_coast", c.max_tentative_coast_ns, config::at_least<DurationNs>(0));
  config::require_in(out, "heading_flip_min_speed_mps", c.heading_flip_min_speed_mps, config::at_least(0.0));
  config::require_in(out, "score_smoothing", c.score_smoothing, config::Range{0.0, 1.0, true, false});
  config::require_duration_in(out, "coast_score_half_life", c.coast_score_half_life_ns,
                              config::at_least<DurationNs>(0));
  return out;
}

void validate(const TrackerConfig& c) { config::throw_if_problems("tracker", problems(c)); }

Tracker::Tracker(const TrackerConfig& config) : config_(config) { validate(config_); }

bool Tracker::is_valid(const Detection& d) const {
  const double lim = config_.max_abs_coordinate_m, dim = config_.max_dimension_m;
  for (const double v : {d.x, d.y, d.z}) {
    if (!std::isfinite(v) || std::abs(v) > lim) return false;
  }
  for (const double v : {d.length, d.width, d.height}) {
    if (!std::isfinite(v) || !(v > 0.0) || v > dim) return false;
  }
  return std::isfinite(d.yaw) && std::isfinite(d.score);
}

Tracker::Footprint Tracker::footprint(const StateVector& x, ObjectClass object_class, const Detection& d) const {
  Footprint out{d.x, d.y, d.yaw, d.length, d.width};
  if (!config_.anchor_partial_views || !d.has_sensor) return out;
  // The part of the box its sensor saw. The detector grows a partial view
  // away from the sensor to its class's typical size: the visible rectangle
  // keeps the faces towards the sensor, the grown extents are the class's guess.
  double vis_x = d.x, vis_y = d.y;
  double vis_length = d.length, vis_width = d.width;
  bool grown_length = false, grown_width = false;
  {
    const double c = std::cos(d.yaw);
    const double s = std::sin(d.yaw);
    const double su = (d.sensor_x - d.x) * c + (d.sensor_y - d.y) * s;
    const double sv = -(d.sensor_x - d.x) * s + (d.sensor_y - d.y) * c;
    double du = 0, dv = 0;
    if (grown(d.visible_length, d.length)) {
      grown_length = true;
      vis_length = d.visible_length;
      du = (su > 0 ? 0.5 : -0.5) * (d.length - vis_length);
    }
    if (grown(d.visible_width, d.width)) {
      grown_width = true;
      vis_width = d.visible_width;
      dv = (sv > 0 ? 0.5 : -0.5) * (d.width - vis_width);
    }
    vis_x += du * c - dv * s;
    vis_y += du * s + dv * c;
  }
  const double yaw = x(kYaw);
  double dyaw = wrap_angle(d.yaw - yaw);
  if (std::abs(dyaw) > kPi / 2) dyaw = wrap_angle(dyaw + kPi);
  double d_length = vis_length;
  double d_width = vis_width;
  double guess_length = d.length;  // the class's guess along the track's axes
  double guess_width = d.width;
  // A box whose length runs across the track is, up to max_face_width_m, a
  // face (a rear or a front); a longer one (without visible extents: the
  // detector's grown size) is a partial view the detector grew to a vehicle's
  // size along the wrong axis. Either is taken in the track's axes. The
  // detector grows boxes away from the sensor only, so the grown one's faces
  // towards the sensor are still measured, its size is not.
  bool size_guessed = false;
  if (std::abs(dyaw) > kPi / 4) {
    size_guessed = d_length > config_.max_face_width_m;
    std::swap(d_length, d_width);
    std::swap(grown_length, grown_width);
    std::swap(guess_length, guess_width);
    out.yaw = wrap_angle(d.yaw + (dyaw > 0 ? -kPi / 2 : kPi / 2));
  }
  out.x = vis_x;
  out.y = vis_y;
  out.length = d_length;
  out.width = d_width;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  // The sensor in the track's axes, relative to the visible part's centre.
  const double su = (d.sensor_x - vis_x) * c + (d.sensor_y - vis_y) * s;
  const double sv = -(d.sensor_x - vis_x) * s + (d.sensor_y - vis_y) * c;
  // The size the track stands for: its own, at least a vehicle's when it moves like one.
  double length = x(kLength);
  double width = x(kWidth);
  if (moves_like_vehicle(x, object_class)) {
    length = std::max(length, config_.vehicle_min_length_m);
    width = std::max(width, config_.vehicle_min_width_m);
  }
  double shift_u = 0;
  double shift_v = 0;
  // The sensor beyond a face sees that face; the opposite one is hidden (a
  // sensor between the faces saw both, or the box grew evenly). A hidden
  // extent is the track's own; where the detector guessed it (grown) longer
  // than the track's, the guess is a weak measurement of the size
  // (grown_dimension_std_m); a shorter guess says nothing (the vehicle may be
  // longer than its class's typical one).
  const bool weak_guesses = config_.grown_dimension_std_m > 0;
  // Along the length, that holds for a sensor more ahead or behind than
  // beside. One more to the side would see the whole side: a box clearly
  // shorter than the track is then a part another object left visible, and
  // which end is hidden is unknown, so the vehicle's centre lies anywhere
  // within half the missing length of the part's. The part measures the
  // centre only where the prediction lies outside that interval (at its
  // nearest end), and its length is no measurement. Taken as a face, the part
  // of a vehicle drawing in behind an occluder dragged its track back and
  // stopped it.
  const double clearly_shorter = 2.0 * config_.dimension_std_m;
  if ((d_length < length || size_guessed) && std::abs(su) > 0.5 * d_length && std::abs(su) >= std::abs(sv)) {
    shift_u = (su > 0 ? -0.5 : 0.5) * (length - d_length);
    out.length = length;
    out.length_hidden = true;
    if (grown_length && weak_guesses && !size_guessed && guess_length > length) {
      out.length = guess_length;
      out.length_std = config_.grown_dimension_std_m;
    }
  } else if (d_length < length - clearly_shorter) {
    // The predicted centre at the box's capture, along the track from the part's centre.
    const double offset_s = to_seconds(d.capture_offset_ns);
    const double pred_u = (x(kX) + x(kVx) * offset_s - vis_x) * c + (x(kY) + x(kVy) * offset_s - vis_y) * s;
    const double half = 0.5 * (length - d_length);
    shift_u = std::clamp(pred_u, -half, half);
    out.length = length;
    out.length_hidden = true;
  }
  const bool width_hidden = (d_width < width || size_guessed) && std::abs(sv) > 0.5 * d_width;
  if (!width_hidden && !grown_width && !size_guessed) out.measured_width = d_width;
  if (!grown_length && !size_guessed) out.measured_length = d_length;
  if (width_hidden) {
    shift_v = (sv > 0 ? -0.5 : 0.5) * (width - d_width);
    out.width = width;
    if (grown_width && weak_guesses && !size_guessed && guess_width > width) {
      out.width = guess_width;
      out.width_std = config_.grown_dimension_std_m;
    }
  }
  if (size_guessed) {
    out.length = length;
    out.width = width;
  }
  out.x += shift_u * c - shift_v * s;
  out.y += shift_u * s + shift_v * c;
  return out;
}

MeasMatrix Tracker::measurement_noise(const Detection& d) const {
  MeasMatrix R = MeasMatrix::Zero();
  if (covariance_usable(d.position_covariance)) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = d.position_covariance[static_cast<std::size_t>(r * 3 + c)];
    }
  } else {
    R(0, 0) = R(1, 1) = config_.position_std_m * config_.position_std_m;
    R(2, 2) = config_.vertical_std_m * config_.vertical_std_m;
  }
  R(3, 3) = config_.yaw_std_rad * config_.yaw_std_rad;
  R(4, 4) = R(5, 5) = R(6, 6) = config_.dimension_std_m * config_.dimension_std_m;
  return R;
}

void Tracker::predict_all(double dt_s) {
  StateMatrix F, Q;
  for (std::size_t t = 0; t < filters_.size(); ++t) {
    Filter& f = filters_[t];
    predict_state(config_.motion_model, config_.process_noise, dt_s, f.x, F, Q);
    f.P = F * f.P * F.transpose() + Q;
    f.x(kYaw) = wrap_angle(f.x(kYaw));
    align_with_travel(f, tracks_[t].object_class);
    cap_vehicle_width(f, tracks_[t].object_class);
  }
}

std::vector<char> Tracker::find_duplicates(std::size_t n) {
  std::vector<char> out(n, 0);
  if (config_.duplicate_distance_m <= 0 || config_.duplicate_batches <= 0) return out;
  std::vector<char> seen_twice(n, 0);
  const double d2 = config_.duplicate_distance_m * config_.duplicate_distance_m;
  for (std::size_t a = 0; a < n; ++a) {
    if (!tracks_[a].ever_confirmed) continue;
    for (std::size_t b = a + 1; b < n; ++b) {
      if (!tracks_[b].ever_confirmed) continue;
      const StateVector& xa = filters_[a].x;
      const StateVector& xb = filters_[b].x;
      const double dx = xa(kX) - xb(kX);
      const double dy = xa(kY) - xb(kY);
      if (dx * dx + dy * dy > d2) continue;
      if (std::hypot(xa(kVx) - xb(kVx), xa(kVy) - xb(kVy)) > config_.duplicate_speed_mps) continue;
      // The younger track (the larger id) is the duplicate.
      const std::size_t young = tracks_[a].id < tracks_[b].id ? b : a;
      const std::size_t old = young == a ? b : a;
      seen_twice[young] = 1;
      if (filters_[young].duplicate_streak + 1 < config_.duplicate_batches || out[old] != 0) continue;
      out[young] = 1;
      // The surviving id takes the state that saw this batch's box.
      if (tracks_[old].detection_index < 0 && tracks_[young].detection_index >= 0) {
        const Filter kept = filters_[old];
        filters_[old] = filters_[young];
        filters_[old].duplicate_streak = kept.duplicate_streak;
        tracks_[old].detection_index = tracks_[young].detection_index;
        tracks_[old].time_since_update_ns = 0;
        tracks_[old].observed_by = tracks_[young].observed_by;
        if (tracks_[old].status == TrackStatus::kCoasting) tracks_[old].status = TrackStatus::kConfirmed;
      }
    }
  }
  for (std::size_t t = 0; t < n; ++t) filters_[t].duplicate_streak = seen_twice[t] != 0 ? filters_[t].duplicate_streak + 1 : 0;
  return out;
}

void Tracker::vote_class(std::size_t ti, ObjectClass c) {
  auto& votes = filters_[ti].class_votes;
  // A track moving like a vehicle is no person or bicycle: its fragments'
  // small classes do not count.
  const bool fast = moves_like_vehicle(filters_[ti].x, tracks_[ti].object_class);
  if (c != ObjectClass::kUnknown && (!fast || is_road_vehicle(c))) ++votes[static_cast<std::size_t>(c)];
  // The class most of its boxes had (ties: the one it has).
  Track& t = tracks_[ti];
  std::size_t best = static_cast<std::size_t>(t.object_class);
  if (fast && !is_road_vehicle(t.object_class)) best = 0;
  for (std::size_t k = 1; k < votes.size(); ++k) {
    if (fast && !is_road_vehicle(static_cast<ObjectClass>(k))) continue;
    if (votes[k] > votes[best] || (best == 0 && votes[k] > 0)) best = k;
  }
  t.object_class = static_cast<ObjectClass>(best);
}

bool Tracker::moves_like_vehicle(const StateVector& x, ObjectClass object_class) const {
  const double speed = std::hypot(x(kVx), x(kVy));
  if (config_.vehicle_min_speed_mps > 0 && speed > config_.vehicle_min_speed_mps) return true;
  return config_.road_vehicle_min_speed_mps > 0 && is_road_vehicle(object_class) &&
         speed > config_.road_vehicle_min_speed_mps;
}

void Tracker::cap_vehicle_width(Filter& f, ObjectClass object_class) const {
  if (!config_.anchor_partial_views || !moves_like_vehicle(f.x, object_class)) return;
  const double cap = object_class == ObjectClass::kCar ? config_.car_max_width_m : config_.vehicle_max_width_m;
  if (cap > 0) f.x(kWidth) = std::min(f.x(kWidth), cap);
}

void Tracker::align_with_travel(Filter& f, ObjectClass object_class) const {
  // A track born from a face (a vehicle's rear seen from behind) has that
  // face's axes: its "length" runs across the road. Once it moves like a
  // vehicle, its length axis is its direction of travel.
  if (!config_.anchor_partial_views || !moves_like_vehicle(f.x, object_class)) return;
  double across = wrap_angle(f.x(kYaw) - std::atan2(f.x(kVy), f.x(kVx)));
  if (std::abs(across) > kPi / 2) across = wrap_angle(across + kPi);
  if (std::abs(across) <= kPi / 4) return;
  f.x(kYaw) = wrap_angle(f.x(kYaw) + (across > 0 ? -kPi / 2 : kPi / 2));
  std::swap(f.x(kLength), f.x(kWidth));
  f.P.row(kLength).swap(f.P.row(kWidth));
  f.P.col(kLength).swap(f.P.col(kWidth));
}

void Tracker::build_cost(const std::vector<Detection>& dets, const std::vector<int>& usable) {
  const std::size_t nt = tracks_.size(), nd = usable.size();
  cost_.rows = nt;
  cost_.cols = nd;
  cost_.cost.assign(nt * nd, kAssignmentForbidden);
  for (std::size_t t = 0; t < nt; ++t) {
    const Filter& f = filters_[t];
    const bool fast = moves_like_vehicle(f.x, tracks_[t].object_class);
    // The kinematic gate across the direction of travel (see TrackerConfig).
    const bool lateral_gate = fast && config_.lateral_gate_m > 0;
    const double speed = std::hypot(f.x(kVx), f.x(kVy));  // > 0 where the gate applies (fast)
    const double travel_x = lateral_gate ? f.x(kVx) / speed : 1.0;
    const double travel_y = lateral_gate ? f.x(kVy) / speed : 0.0;
    const double max_lateral =
        config_.lateral_gate_m + config_.lateral_gate_speed_mps * to_seconds(tracks_[t].time_since_update_ns);
    Eigen::Matrix3d S_inv;
    if (config_.association_cost == AssociationCost::kMahalanobis) {
      Eigen::Matrix3d S = f.P.topLeftCorner<3, 3>();
      S(0, 0) += config_.position_std_m * config_.position_std_m;
      S(1, 1) += config_.position_std_m * config_.position_std_m;
      S(2, 2) += config_.vertical_std_m * config_.vertical_std_m;
      S_inv = S.inverse();
    }
    for (std::size_t j = 0; j < nd; ++j) {
      const Detection& d = dets[static_cast<std::size_t>(usable[j])];
      // A vehicle-speed track takes small boxes of any class: a person or a
      // bicycle does not move like that, a fragment of an occluded vehicle does.
      if (config_.gate_by_class && !(fast && config_.fragments_of_fast_tracks) &&
          !classes_compatible(tracks_[t].object_class, d.object_class, config_.vehicle_classes_compatible)) {
        continue;
      }
      const Footprint fp = footprint(f.x, tracks_[t].object_class, d);
      const double offset_s = to_seconds(d.capture_offset_ns);
      const double dx = fp.x - (f.x(kX) + f.x(kVx) * offset_s);
      const double dy = fp.y - (f.x(kY) + f.x(kVy) * offset_s);
      const double dz = d.z - (f.x(kZ) + f.x(kVz) * offset_s);
      if (lateral_gate && std::abs(-dx * travel_y + dy * travel_x) > max_lateral) {
        ++stats_.lateral_gate_rejections;
        continue;
      }
      double c = kAssignmentForbidden;
      switch (config_.association_cost) {
        case AssociationCost::kEuclidean: {
          const double dist = std::sqrt(dx * dx + dy * dy + (config_.euclidean_bev ? 0.0 : dz * dz));
          if (dist <= config_.max_distance_m) c = dist;
          break;
        }
        case AssociationCost::kMahalanobis: {
          const Eigen::Vector3d y(dx, dy, dz);
          Eigen::Matrix3d S_det = S_inv;
          if (covariance_usable(d.position_covariance)) {
            Eigen::Matrix3d S = f.P.topLeftCorner<3, 3>();
            for (int r = 0; r < 3; ++r) {
              for (int k = 0; k < 3; ++k) S(r, k) += d.position_covariance[static_cast<std::size_t>(r * 3 + k)];
            }
            S_det = S.inverse();
          }
          const double m2 = y.dot(S_det * y);
          if (m2 <= config_.max_mahalanobis_sq) c = m2;
          break;
        }
        case AssociationCost::kIou3d:
        case AssociationCost::kIouBev: {
          // Cheap reject before the exact polygon clipping.
          const double reach = 0.5 * (std::hypot(f.x(kLength), f.x(kWidth)) + std::hypot(fp.length, fp.width));
          if (dx * dx + dy * dy > reach * reach) break;
          const OrientedBox3D db{{fp.x, fp.y, fp.length, fp.width, fp.yaw}, d.z, d.height};
          const double iou = config_.association_cost == AssociationCost::kIou3d ? iou_3d(box_of(f.x), db)
                                                                                 : iou_bev(box_of(f.x).bev, db.bev);
          if (iou >= config_.min_iou && iou > 0.0) c = 1.0 - iou;
          break;
        }
      }
      cost_.at(t, j) = c;
    }
  }
}

void Tracker::correct(std::size_t ti, const Detection& d, int detection_index) {
  Filter& f = filters_[ti];
  Footprint fp = footprint(f.x, tracks_[ti].object_class, d);
  MeasVector z;
  z << fp.x, fp.y, d.z, fp.yaw, fp.length, fp.width, d.height;
  // H: the box measures the state's pose and size; a box measured offset_s
  // after the batch instant (negative: before) measures the position then.
  Eigen::Matrix<double, kMeasurementSize, kStateSize> H = Eigen::Matrix<double, kMeasurementSize, kStateSize>::Zero();
  H.leftCols<kMeasurementSize>().setIdentity();
  const double offset_s = to_seconds(d.capture_offset_ns);
  H(0, kVx) = H(1, kVy) = H(2, kVz) = offset_s;
  // A truck of which no more than part was ever measured (a rear seen from
  // behind, a side behind other vehicles) is at least the typical truck's
  // length: a weak measurement, like the detector's guesses. A truck box whose
  // length was measured, not grown nor hidden, is no part: a short rigid truck.
  if (fp.measured_length > 0) f.longest_seen_m = std::max(f.longest_seen_m, fp.measured_length);
  const bool length_unknown = fp.length_hidden || fp.length_std > 0 || d.object_class != ObjectClass::kTruck;
  if (config_.grown_dimension_std_m > 0 && tracks_[ti].object_class == ObjectClass::kTruck && length_unknown &&
      f.longest_seen_m < kTruckSeenWhole * config_.truck_typical_length_m && z(4) < config_.truck_typical_length_m) {
    z(4) = config_.truck_typical_length_m;
    fp.length_std = config_.grown_dimension_std_m;
  }
  MeasVector y = z - H * f.x;
  // A box's heading is ambiguous by pi: take the measured axis nearest the prediction.
  double dyaw = wrap_angle(y(3));
  if (std::abs(dyaw) > kPi / 2) dyaw = wrap_angle(dyaw + kPi);
  y(3) = dyaw;
  const Eigen::Matrix<double, kStateSize, kMeasurementSize> PHt = f.P * H.transpose();
  MeasMatrix R = measurement_noise(d);
  if (fp.length_std > 0) R(4, 4) = fp.length_std * fp.length_std;
  if (fp.width_std > 0) R(5, 5) = fp.width_std * fp.width_std;

  const MeasMatrix S = H * PHt + R;
  const Eigen::LDLT<MeasMatrix> ldlt(S);
  const Eigen::Matrix<double, kStateSize, kMeasurementSize> K = ldlt.solve(PHt.transpose()).transpose();
  f.x += K * y;
  // Joseph-free symmetric form P = P - K S K^T (S is SPD, keeps P symmetric).
  f.P -= K * S * K.transpose();
  f.P = 0.5 * (f.P + f.P.transpose());
  f.x(kYaw) = wrap_angle(f.x(kYaw));
  for (const int i : {kLength, kWidth, kHeight}) f.x(i) = std::max(f.x(i), 0.05);

  Track& t = tracks_[ti];
  t.hits += 1;
  t.time_since_update_ns = 0;
  t.detection_index = detection_index;
  t.observed_by = d.observed_by;
  for (const std::string& agent : d.observed_by) {
    if (std::find(t.observed_by_all.begin(), t.observed_by_all.end(), agent) == t.observed_by_all.end()) {
      t.observed_by_all.push_back(agent);
    }
  }
  // Wider than any car (measured, not grown): a truck or bus, whatever the
  // class of a partial view's box.
  const bool truck_wide = config_.truck_min_width_m > 0 && fp.measured_width >= config_.truck_min_width_m &&
                          moves_like_vehicle(f.x, tracks_[ti].object_class);
  vote_class(ti, truck_wide ? ObjectClass::kTruck : d.object_class);
  cap_vehicle_width(f, t.object_class);
  const double s = std::clamp(static_cast<double>(d.score), 0.0, 1.0);
  t.score = config_.score_smoothing * s + (1.0 - config_.score_smoothing) * t.score;
  t.last_detection_score = d.score;
  if (t.status != TrackStatus::kConfirmed &&
      (t.hits >= config_.min_hits_to_confirm || stats_.batches <= config_.startup_confirm_batches)) {
    if (!t.ever_confirmed) ++stats_.tracks_confirmed;
    t.ever_confirmed = true;
    t.status = TrackStatus::kConfirmed;
  } else if (t.status == TrackStatus::kCoasting) {
    t.status = TrackStatus::kConfirmed;
  }
  ++stats_.associations;
}

void Tracker::start_track(const Detection& d, int detection_index) {
  Filter f;
  f.x.setZero();
  f.x << d.x, d.y, d.z, wrap_angle(d.yaw), d.length, d.width, d.height, 0, 0, 0, 0, 0, 0, 0;
  f.P.setZero();
  f.P.topLeftCorner<kMeasurementSize, kMeasurementSize>() = measurement_noise(d);
  // A grown extent is the detector's guess of the class's size, not a measurement.
  const double guess_var = config_.grown_dimension_std_m * config_.grown_dimension_std_m;
  if (d.has_sensor && grown(d.visible_length, d.length)) {
    f.P(kLength, kLength) = std::max(f.P(kLength, kLength), guess_var);
  }
  if (d.has_sensor && grown(d.visible_width, d.width)) {
    f.P(kWidth, kWidth) = std::max(f.P(kWidth, kWidth), guess_var);
  }
  const double v2 = config_.initial_velocity_std_mps * config_.initial_velocity_std_mps;
  const double a2 = config_.initial_acceleration_std_mps2 * config_.initial_acceleration_std_mps2;
  const double w2 = config_.initial_yaw_rate_std_rps * config_.initial_yaw_rate_std_rps;
  f.P(kVx, kVx) = f.P(kVy, kVy) = v2;
  f.P(kVz, kVz) = 0.1 * v2;
  f.P(kAx, kAx) = f.P(kAy, kAy) = a2;
  f.P(kYawRate, kYawRate) = w2;
  // A box measured offset_s after the batch instant (negative: before): the
  // position at the instant is the measured one minus the unknown velocity
  // times offset_s (x = z - offset_s v).
  const double offset_s = to_seconds(d.capture_offset_ns);
  for (const auto& [p, v] : {std::pair{kX, kVx}, std::pair{kY, kVy}, std::pair{kZ, kVz}}) {
    f.P(p, p) += offset_s * offset_s * f.P(v, v);
    f.P(p, v) = f.P(v, p) = -offset_s * f.P(v, v);
  }
  clear_unused_states(config_.motion_model, f.x, f.P);

  Track t;
  t.id = next_id_++;
  t.status = TrackStatus::kTentative;
  t.object_class = d.object_class;
  t.score = std::clamp(static_cast<double>(d.score), 0.0, 1.0);
  t.last_detection_score = d.score;
  t.hits = 1;
  t.age_frames = 1;
  t.birth_stamp_ns = last_stamp_ns_;
  t.detection_index = detection_index;
  t.observed_by = d.observed_by;
  t.observed_by_all = d.observed_by;
  if (config_.min_hits_to_confirm <= 1 || stats_.batches <= config_.startup_confirm_batches) {
    t.status = TrackStatus::kConfirmed;
    t.ever_confirmed = true;
    ++stats_.tracks_confirmed;
  }
  tracks_.push_back(std::move(t));
  filters_.push_back(f);
  vote_class(tracks_.size() - 1, d.object_class);
  ++stats_.tracks_born;
}

void Tracker::publish(std::size_t ti) {
  Filter& f = filters_[ti];
  Track& t = tracks_[ti];
  const double vx = f.x(kVx), vy = f.x(kVy);
  const double speed = std::hypot(vx, vy);
  // Resolve the pi ambiguity of the box heading with the direction of travel
  // once the velocity is trustworthy (confirmed and fast enough).
  if (config_.resolve_heading_with_velocity && t.status != TrackStatus::kTentative &&
      speed > config_.heading_flip_min_speed_mps &&
      std::abs(wrap_angle(f.x(kYaw) - std::atan2(vy, vx))) > kPi / 2) {
    f.x(kYaw) = wrap_angle(f.x(kYaw) + kPi);
    ++t.heading_flips;
  }
  t.x = f.x(kX);
  t.y = f.x(kY);
  t.z = f.x(kZ);
  t.heading = f.x(kYaw);
  t.length = f.x(kLength);
  t.width = f.x(kWidth);
  t.height = f.x(kHeight);
  t.velocity_x = vx;
  t.velocity_y = vy;
  t.velocity_z = f.x(kVz);
  t.acceleration_x = f.x(kAx);
  t.acceleration_y = f.x(kAy);
  t.speed = speed;
  t.acceleration = f.x(kAx) * std::cos(t.heading) + f.x(kAy) * std::sin(t.heading);
  t.yaw_rate = f.x(kYawRate);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.position_covariance[static_cast<std::size_t>(r * 3 + c)] = f.P(r, c);
  }
}

Status Tracker::update(const DetectionBatch& batch) {
  deleted_ids_.clear();
  if (has_stamp_ && batch.stamp_ns <= last_stamp_ns_) {
    ++stats_.out_of_order_batches;
    return {StatusCode::kOutOfOrder, "batch stamp " + std::to_string(batch.stamp_ns) +
                                         " ns is not after the previous " + std::to_string(last_stamp_ns_) + " ns"};
  }
  const double dt_s = has_stamp_ ? to_seconds(batch.stamp_ns - last_stamp_ns_) : 0.0;
  const DurationNs dt_ns = has_stamp_ ? batch.stamp_ns - last_stamp_ns_ : 0;
  has_stamp_ = true;
  last_stamp_ns_ = batch.stamp_ns;
  ++stats_.batches;

  // (1) Prediction.
  predict_all(dt_s);
  for (Track& t : tracks_) {
    t.detection_index = -1;
    t.observed_by.clear();
    t.time_since_update_ns += dt_ns;
    t.age_frames += 1;
  }

  // Usable detections.
  usable_.clear();
  for (std::size_t i = 0; i < batch.detections.size(); ++i) {
    const Detection& d = batch.detections[i];
    ++stats_.detections;
    if (!is_valid(d)) {
      ++stats_.invalid_detections;
      continue;
    }
    if (d.score < config_.min_detection_score) {
      ++stats_.low_score_detections;
      continue;
    }
    usable_.push_back(static_cast<int>(i));
  }

  // (2) Association.
  build_cost(batch.detections, usable_);
  const Assignment assignment =
      config_.association_solver == AssociationSolver::kGreedy ? solve_greedy(cost_) : solve_assignment(cost_);
  const std::size_t existing = tracks_.size();
  for (std::size_t t = 0; t < existing; ++t) {
    const int j = assignment.col_of_row[t];
    if (j < 0) continue;
    const int det_index = usable_[static_cast<std::size_t>(j)];
    correct(t, batch.detections[static_cast<std::size_t>(det_index)], det_index);
  }

  // (3) Management: merge duplicates, coast or delete the unmatched, start
  // tracks for unmatched detections.
  const std::vector<char> merged_away = find_duplicates(existing);
  std::size_t keep = 0;
  for (std::size_t t = 0; t < existing; ++t) {
    Track& tr = tracks_[t];
    const bool diverged = !filters_[t].x.allFinite() || !filters_[t].P.allFinite();
    bool drop = diverged || merged_away[t] != 0;
    if (merged_away[t] != 0) ++stats_.duplicates_merged;
    if (tr.detection_index < 0) {
      if (tr.status == TrackStatus::kConfirmed) tr.status = TrackStatus::kCoasting;
      const DurationNs limit = tr.status == TrackStatus::kTentative ? config_.max_tentative_coast_ns
                                                                    : config_.max_coast_ns;
      if (tr.time_since_update_ns > limit) drop = true;
      if (config_.coast_score_half_life_ns > 0) {
        tr.score *= std::exp2(-static_cast<double>(dt_ns) / static_cast<double>(config_.coast_score_half_life_ns));
      }
    }
    if (drop) {
      if (diverged) ++stats_.tracks_diverged;
      ++stats_.tracks_deleted;
      deleted_ids_.push_back(tr.id);
      continue;
    }
    if (keep != t) {
      tracks_[keep] = std::move(tr);
      filters_[keep] = filters_[t];
    }
    ++keep;
  }
  tracks_.resize(keep);
  filters_.resize(keep);
  const double exclusion_sq = config_.birth_exclusion_m * config_.birth_exclusion_m;
  const bool exclude = exclusion_sq > 0 || config_.birth_exclusion_box_m > 0;
  for (std::size_t j = 0; j < usable_.size(); ++j) {
    if (assignment.row_of_col[j] >= 0) continue;
    const Detection& d = batch.detections[static_cast<std::size_t>(usable_[j])];
    if (d.score < config_.min_birth_score) continue;
    // A second box of an object that already has a track (e.g. two agents'
    // boxes the late fusion could not merge) must not start a duplicate.
    // Tracks born earlier in this batch count too: two agents' boxes of one
    // new object must not start two tracks.
    // Near means within birth_exclusion_m of its centre, a classed box only
    // when it overlaps the track's (a vehicle abreast in a narrow lane, or a
    // person beside another, is a neighbour; an unknown box is a fragment whose
    // extent says little), or within birth_exclusion_box_m of its box (the far
    // end of a truck).
    bool duplicate = false;
    const OrientedBox2D born{d.x, d.y, d.length, d.width, d.yaw};
    for (std::size_t t = 0; t < tracks_.size() && exclude; ++t) {
      if (tracks_[t].detection_index < 0) continue;
      const StateVector& x = filters_[t].x;
      const double dx = d.x - x(kX);
      const double dy = d.y - x(kY);
      const double c = std::cos(x(kYaw));
      const double s = std::sin(x(kYaw));
      const double out_u = std::max(0.0, std::abs(dx * c + dy * s) - 0.5 * x(kLength));
      const double out_v = std::max(0.0, std::abs(-dx * s + dy * c) - 0.5 * x(kWidth));
      const bool near = dx * dx + dy * dy < exclusion_sq &&
                        (d.object_class == ObjectClass::kUnknown ||
                         intersection_area(born, OrientedBox2D{x(kX), x(kY), x(kLength), x(kWidth), x(kYaw)}) > 0);
      if (near || std::hypot(out_u, out_v) < config_.birth_exclusion_box_m) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) {
      ++stats_.births_suppressed;
      continue;
    }
    start_track(d, usable_[j]);
  }
  for (std::size_t t = 0; t < tracks_.size(); ++t) publish(t);
  return Status::ok();
}

}  // namespace cooptraj::tracking
