#include "cooptraj/geodesy/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj::geodesy {

namespace {

constexpr double kFalseEastingM = 500'000.0;
constexpr double kFalseNorthingSouthM = 10'000'000.0;
/// Bound on |easting - false easting| accepted by the inverse [m]: covers
/// kMaxZoneOffsetDeg at the equator (~1 113 km) with margin.
constexpr double kMaxTransverseOffsetM = 1'500'000.0;
/// Bound on |northing - false northing| [m]: a quarter meridian is ~10 000 km.
constexpr double kMaxMeridianOffsetM = 10'000'000.0;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string str(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

Status invalid(std::string message) { return {StatusCode::kInvalidArgument, std::move(message)}; }
Status out_of_range(std::string message) { return {StatusCode::kOutOfRange, std::move(message)}; }

double central_meridian_deg(int zone) { return 6.0 * zone - 183.0; }

Status check_finite(const GeoPoint& point) {
  if (!std::isfinite(point.latitude_deg) || !std::isfinite(point.longitude_deg) ||
      !std::isfinite(point.altitude_m)) {
    return invalid("position is not finite (lat " + str(point.latitude_deg) + " deg, lon " +
                   str(point.longitude_deg) + " deg, alt " + str(point.altitude_m) + " m)");
  }
  if (std::abs(point.latitude_deg) > 90.0) {
    return invalid("latitude " + str(point.latitude_deg) + " deg outside [-90, 90]");
  }
  return Status::ok();
}

Status check_utm_latitude(double latitude_deg) {
  if (latitude_deg < kUtmMinLatitudeDeg || latitude_deg >= kUtmMaxLatitudeDeg) {
    return out_of_range("latitude " + str(latitude_deg) + " deg outside the UTM range [" +
                        str(kUtmMinLatitudeDeg) + ", " + str(kUtmMaxLatitudeDeg) + ")");
  }
  return Status::ok();
}

Status check_zone(int zone) {
  if (zone < 1 || zone > 60) return invalid("UTM zone " + std::to_string(zone) + " outside 1..60");
  return Status::ok();
}

Status check_zone_offset(double longitude_deg, int zone) {
  const double offset_deg = GeographicLib::Math::AngDiff(central_meridian_deg(zone), longitude_deg);
  if (!(std::abs(offset_deg) <= kMaxZoneOffsetDeg)) {
    return out_of_range("longitude " + str(longitude_deg) + " deg is " + str(std::abs(offset_deg)) +
                        " deg from the central meridian of UTM zone " + std::to_string(zone) +
                        " (at most " + str(kMaxZoneOffsetDeg) + " accepted)");
  }
  return Status::ok();
}

/// Forward projection in a given zone; all checks done by the caller.
/// Returns the UTM point and sets convergence [deg] and point scale [-].
UtmPoint project(const GeoPoint& point, int zone, bool north, double& gamma_deg, double& scale) {
  double x = 0, y = 0;
  GeographicLib::TransverseMercator::UTM().Forward(central_meridian_deg(zone), point.latitude_deg,
                                                   point.longitude_deg, x, y, gamma_deg, scale);
  return UtmPoint{x + kFalseEastingM, y + (north ? 0.0 : kFalseNorthingSouthM), point.altitude_m,
                  zone, north};
}

/// Full validation of a forward conversion in a given zone.
Status check_forward(const GeoPoint& point, int zone) {
  if (Status s = check_finite(point); !s) return s;
  if (Status s = check_utm_latitude(point.latitude_deg); !s) return s;
  if (Status s = check_zone(zone); !s) return s;
  return check_zone_offset(point.longitude_deg, zone);
}

Result<int> try_standard_zone(const GeoPoint& point) {
  if (Status s = check_finite(point); !s) return s;
  if (Status s = check_utm_latitude(point.latitude_deg); !s) return s;
  try {
    const int zone = GeographicLib::UTMUPS::StandardZone(point.latitude_deg, point.longitude_deg);
    if (Status s = check_zone(zone); !s) return s;  // UPS cannot happen after the latitude check
    return zone;
  } catch (const std::exception& e) {
    return invalid(std::string("GeographicLib: ") + e.what());
  }
}

template <typename T>
T value_or_throw(Result<T> result) {
  if (!result) throw Error(result.status().to_string());
  return std::move(result).value();
}

}  // namespace

// ---------------------------------------------------------------- free functions

int standard_utm_zone(const GeoPoint& point) { return value_or_throw(try_standard_zone(point)); }

Result<UtmPoint> try_to_utm(const GeoPoint& point) {
  Result<int> zone = try_standard_zone(point);
  if (!zone) return zone.status();
  return try_to_utm(point, *zone, point.latitude_deg >= 0.0);
}

Result<UtmPoint> try_to_utm(const GeoPoint& point, int zone, bool north) {
  if (Status s = check_forward(point, zone); !s) return s;
  double gamma_deg = 0, scale = 0;
  const UtmPoint utm = project(point, zone, north, gamma_deg, scale);
  if (!std::isfinite(utm.easting_m) || !std::isfinite(utm.northing_m)) {
    return invalid("UTM projection of lat " + str(point.latitude_deg) + ", lon " +
                   str(point.longitude_deg) + " is not finite");
  }
  return utm;
}

Result<GeoPoint> try_from_utm(const UtmPoint& utm) {
  if (!std::isfinite(utm.easting_m) || !std::isfinite(utm.northing_m) || !std::isfinite(utm.altitude_m)) {
    return invalid("UTM coordinates are not finite (E " + str(utm.easting_m) + " m, N " +
                   str(utm.northing_m) + " m, alt " + str(utm.altitude_m) + " m)");
  }
  if (Status s = check_zone(utm.zone); !s) return s;
  const double x = utm.easting_m - kFalseEastingM;
  const double y = utm.northing_m - (utm.north ? 0.0 : kFalseNorthingSouthM);
  if (std::abs(x) > kMaxTransverseOffsetM || std::abs(y) > kMaxMeridianOffsetM) {
    return out_of_range("UTM coordinates E " + str(utm.easting_m) + " m, N " + str(utm.northing_m) +
                        " m are outside zone " + std::to_string(utm.zone) + (utm.north ? "N" : "S"));
  }
  GeoPoint point;
  point.altitude_m = utm.altitude_m;
  double gamma_deg = 0, scale = 0;
  GeographicLib::TransverseMercator::UTM().Reverse(central_meridian_deg(utm.zone), x, y,
                                                   point.latitude_deg, point.longitude_deg,
                                                   gamma_deg, scale);
  point.longitude_deg = GeographicLib::Math::AngNormalize(point.longitude_deg);
  if (!std::isfinite(point.latitude_deg) || !std::isfinite(point.longitude_deg)) {
    return invalid("inverse UTM of E " + str(utm.easting_m) + " m, N " + str(utm.northing_m) +
                   " m is not finite");
  }
  // Accept exactly what the forward conversion accepts, so round trips agree.
  if (Status s = check_utm_latitude(point.latitude_deg); !s) return s;
  if (Status s = check_zone_offset(point.longitude_deg, utm.zone); !s) return s;
  return point;
}

UtmPoint to_utm(const GeoPoint& point) { return value_or_throw(try_to_utm(point)); }

UtmPoint to_utm(const GeoPoint& point, int zone, bool north) {
  return value_or_throw(try_to_utm(point, zone, north));
}

GeoPoint from_utm(const UtmPoint& utm) { return value_or_throw(try_from_utm(utm)); }

// ---------------------------------------------------------------- MapFrame

struct MapFrame::Impl {
  MapFrameConfig config;
  int zone = 0;
  bool north = true;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  std::optional<GeographicLib::LocalCartesian> enu;  ///< set for kLocalEnu
};

MapFrame::MapFrame(const MapFrameConfig& config) {
  auto impl = std::make_shared<Impl>();
  impl->config = config;
  const GeoPoint& origin = config.origin;
  const auto fail = [](const std::string& why) { throw ConfigError("map frame: " + why); };

  if (Status s = check_finite(origin); !s) fail("origin: " + s.message());
  switch (config.kind) {
    case MapFrameConfig::Kind::kUtm: {
      if (config.utm_zone < 0 || config.utm_zone > 60) {
        fail("utm_zone " + std::to_string(config.utm_zone) + " outside 0..60 (0 = from origin)");
      }
      int zone = config.utm_zone;
      if (zone == 0) {
        Result<int> standard = try_standard_zone(origin);
        if (!standard) fail("origin: " + standard.status().message());
        zone = *standard;
      }
      impl->zone = zone;
      impl->north = origin.latitude_deg >= 0.0;
      Result<UtmPoint> origin_utm = try_to_utm(origin, zone, impl->north);
      if (!origin_utm) fail("origin: " + origin_utm.status().message());
      if (config.subtract_origin) {
        impl->offset_m = Eigen::Vector3d(origin_utm->easting_m, origin_utm->northing_m, origin_utm->altitude_m);
      }
      break;
    }
    case MapFrameConfig::Kind::kLocalEnu:
      impl->enu.emplace(origin.latitude_deg, origin.longitude_deg, origin.altitude_m,
                        GeographicLib::Geocentric::WGS84());
      break;
    default:
      fail("unknown kind " + std::to_string(static_cast<int>(config.kind)));
  }
  impl_ = std::move(impl);
}

const MapFrameConfig& MapFrame::config() const noexcept { return impl_->config; }
int MapFrame::utm_zone() const noexcept { return impl_->zone; }
bool MapFrame::utm_north() const noexcept { return impl_->north; }
Eigen::Vector3d MapFrame::utm_offset_m() const noexcept { return impl_->offset_m; }

Result<Eigen::Vector3d> MapFrame::try_to_map(const GeoPoint& point) const {
  if (impl_->enu) {
    if (Status s = check_finite(point); !s) return s;
    Eigen::Vector3d p;
    impl_->enu->Forward(point.latitude_deg, point.longitude_deg, point.altitude_m, p.x(), p.y(), p.z());
    return p;
  }
  Result<UtmPoint> utm = try_to_utm(point, impl_->zone, impl_->north);
  if (!utm) return utm.status();
  const Eigen::Vector3d p_map = Eigen::Vector3d(utm->easting_m, utm->northing_m, utm->altitude_m) - impl_->offset_m;
  return p_map;
}

Eigen::Vector3d MapFrame::to_map(const GeoPoint& point) const { return value_or_throw(try_to_map(point)); }

Result<GeoPoint> MapFrame::try_to_geo(const Eigen::Vector3d& p_map) const {
  if (!p_map.allFinite()) {
    return invalid("map point (" + str(p_map.x()) + ", " + str(p_map.y()) + ", " + str(p_map.z()) +
                   ") m is not finite");
  }
  if (impl_->enu) {
    GeoPoint point;
    impl_->enu->Reverse(p_map.x(), p_map.y(), p_map.z(), point.latitude_deg, point.longitude_deg,
                        point.altitude_m);
    if (Status s = check_finite(point); !s) return s;
    return point;
  }
  const Eigen::Vector3d utm = p_map + impl_->offset_m;
  return try_from_utm(UtmPoint{utm.x(), utm.y(), utm.z(), impl_->zone, impl_->north});
}

GeoPoint MapFrame::to_geo(const Eigen::Vector3d& p_map) const { return value_or_throw(try_to_geo(p_map)); }

namespace {

/// Local map axes at a position.
struct LocalAxes {
  Eigen::Matrix3d R_map_enu;  ///< rotation of the local ENU axes into map axes
  double convergence_rad;     ///< angle from true north to map +y, clockwise positive
  double scale;               ///< map distance / ground distance
};

/// Local axes for the ENU tangent frame `enu` (when not null) or for UTM
/// `zone`; nullopt for a position the frame rejects.
std::optional<LocalAxes> local_axes(const GeographicLib::LocalCartesian* enu, int zone, bool north,
                                    const GeoPoint& point) {
  if (enu != nullptr) {
    if (!check_finite(point)) return std::nullopt;
    double x = 0, y = 0, z = 0;
    std::vector<double> M(9);  // row-major, v_origin_frame = M * v_enu_at_point
    enu->Forward(point.latitude_deg, point.longitude_deg, point.altitude_m, x, y, z, M);
    LocalAxes axes;
    axes.R_map_enu = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(M.data());
    // Local north (second column) seen in the origin's plane; clockwise of +y is positive.
    axes.convergence_rad = std::atan2(-M[1], M[4]);
    axes.scale = 1.0;
    return axes;
  }
  if (!check_forward(point, zone)) return std::nullopt;
  double gamma_deg = 0, scale = 0;
  (void)project(point, zone, north, gamma_deg, scale);
  LocalAxes axes;
  // Grid north is gamma clockwise of true north, so an ENU direction at
  // angle a (CCW from east) has map angle a + gamma: R_map_enu = Rz(gamma).
  axes.convergence_rad = gamma_deg * kRadPerDeg;
  axes.R_map_enu = Eigen::AngleAxisd(axes.convergence_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  axes.scale = scale;
  return axes;
}

}  // namespace

double MapFrame::grid_convergence_rad(const GeoPoint& point) const {
  const auto axes = local_axes(impl_->enu ? &*impl_->enu : nullptr, impl_->zone, impl_->north, point);
  return axes ? axes->convergence_rad : kNaN;
}

double MapFrame::point_scale(const GeoPoint& point) const {
  const auto axes = local_axes(impl_->enu ? &*impl_->enu : nullptr, impl_->zone, impl_->north, point);
  return axes ? axes->scale : kNaN;
}

double MapFrame::map_yaw_from_enu_yaw(double yaw_enu_rad, const GeoPoint& point) const {
  const auto axes = local_axes(impl_->enu ? &*impl_->enu : nullptr, impl_->zone, impl_->north, point);
  if (!axes || !std::isfinite(yaw_enu_rad)) return kNaN;
  // Rotate the heading vector and read its angle in the map xy plane. For
  // kUtm this is exactly yaw + convergence; for kLocalEnu it also accounts
  // for the tilt of the local axes against the origin's tangent plane.
  const Eigen::Vector3d heading_map =
      axes->R_map_enu * Eigen::Vector3d(std::cos(yaw_enu_rad), std::sin(yaw_enu_rad), 0.0);
  return std::atan2(heading_map.y(), heading_map.x());
}

Result<Pose> MapFrame::body_pose_in_map(const GeoPoint& position, double roll_rad, double pitch_rad,
                                        double yaw_enu_rad) const {
  if (!std::isfinite(roll_rad) || !std::isfinite(pitch_rad) || !std::isfinite(yaw_enu_rad)) {
    return invalid("attitude is not finite (roll " + str(roll_rad) + ", pitch " + str(pitch_rad) +
                   ", yaw " + str(yaw_enu_rad) + " rad)");
  }
  Result<Eigen::Vector3d> t_map = try_to_map(position);
  if (!t_map) return t_map.status();
  const auto axes = local_axes(impl_->enu ? &*impl_->enu : nullptr, impl_->zone, impl_->north, position);
  if (!axes) return invalid("no local axes at the position");  // unreachable after try_to_map
  Pose T_map_body = Pose::Identity();
  T_map_body.linear() = axes->R_map_enu * rotation_from_rpy(roll_rad, pitch_rad, yaw_enu_rad);
  T_map_body.translation() = *t_map;
  return T_map_body;
}

}  // namespace cooptraj::geodesy
