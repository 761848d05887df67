#pragma once
/// @file geodesy.hpp
/// Latitude/longitude/altitude <-> the paper's map coordinate (UTM, or a
/// local east-north-up tangent frame), on the WGS84 ellipsoid. GeographicLib
/// does the maths; it stays behind this header (linked privately).
///
/// The paper (sec. "Project objects into one common coordinate") takes the
/// translation of T_CAV^m from the GNSS/IMU longitude, latitude and altitude
/// converted into UTM, "the map coordinate in our application".
///
/// Error policy: the plain functions (`to_utm`, `from_utm`, `MapFrame::to_map`,
/// ...) are meant for configuration and start-up and throw `cooptraj::Error`
/// with a message naming the bad value. Their `try_` twins return a
/// `Result` and never throw; use them per sample (every GNSS fix).

#include <memory>

#include <Eigen/Core>

#include "cooptraj/common/geometry.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::geodesy {

/// A geodetic position on WGS84.
struct GeoPoint {
  double latitude_deg = 0;   ///< [deg], north positive, in [-90, 90]
  double longitude_deg = 0;  ///< [deg], east positive, any finite value (wrapped)
  double altitude_m = 0;     ///< height [m]; kLocalEnu reads it as height above the ellipsoid
};

/// A UTM position.
struct UtmPoint {
  double easting_m = 0;   ///< [m], false easting 500 km included
  double northing_m = 0;  ///< [m], false northing 10 000 km included when !north
  double altitude_m = 0;  ///< copied from / to GeoPoint::altitude_m [m]
  int zone = 0;           ///< 1..60
  bool north = true;      ///< hemisphere of the northing convention
};

/// Southern limit of UTM [deg] (inclusive); beyond it UPS applies (not supported).
inline constexpr double kUtmMinLatitudeDeg = -80.0;
/// Northern limit of UTM [deg] (exclusive); beyond it UPS applies (not supported).
inline constexpr double kUtmMaxLatitudeDeg = 84.0;
/// Largest longitude distance from a zone's central meridian accepted for a
/// forced zone [deg]. A standard zone reaches 3 deg (6 deg in the Svalbard
/// exceptions); 10 deg leaves room for a map that spans a zone border.
inline constexpr double kMaxZoneOffsetDeg = 10.0;

/// Standard UTM zone (1..60) of a position, including the Norway (32V) and
/// Svalbard (31X, 33X, 35X, 37X) exceptions.
/// @throws cooptraj::Error for a non-finite position or a latitude outside
///   [kUtmMinLatitudeDeg, kUtmMaxLatitudeDeg).
[[nodiscard]] int standard_utm_zone(const GeoPoint& point);

/// UTM coordinates in the standard zone, hemisphere from the latitude.
/// @throws cooptraj::Error as `standard_utm_zone`.
[[nodiscard]] UtmPoint to_utm(const GeoPoint& point);

/// UTM coordinates in a forced zone and hemisphere convention, for a map that
/// spans a zone border (or the equator): the projection is extended past the
/// zone's edge, so easting may leave the usual 166-834 km band.
/// @param zone  1..60
/// @param north true: false northing 0; false: false northing 10 000 km
/// @throws cooptraj::Error for a non-finite position, a latitude outside
///   [kUtmMinLatitudeDeg, kUtmMaxLatitudeDeg), a zone outside 1..60, or a
///   longitude more than kMaxZoneOffsetDeg from the zone's central meridian.
[[nodiscard]] UtmPoint to_utm(const GeoPoint& point, int zone, bool north);

/// Geodetic position of UTM coordinates (any easting/northing the forward
/// conversion can produce); longitude returned in [-180, 180].
/// @throws cooptraj::Error for non-finite coordinates, a zone outside 1..60 or
///   coordinates that do not map back into the zone's accepted band.
[[nodiscard]] GeoPoint from_utm(const UtmPoint& utm);

/// `to_utm(point)` that returns kInvalidArgument / kOutOfRange instead of throwing.
[[nodiscard]] Result<UtmPoint> try_to_utm(const GeoPoint& point);
/// `to_utm(point, zone, north)` that returns a status instead of throwing.
[[nodiscard]] Result<UtmPoint> try_to_utm(const GeoPoint& point, int zone, bool north);
/// `from_utm(utm)` that returns a status instead of throwing.
[[nodiscard]] Result<GeoPoint> try_from_utm(const UtmPoint& utm);

/// How the map frame is defined.
struct MapFrameConfig {
  enum class Kind {
    kUtm,       ///< the paper's map: UTM grid (x = east, y = grid north, z = up)
    kLocalEnu,  ///< local tangent east-north-up plane at `origin`
  };
  Kind kind = Kind::kUtm;
  /// kUtm: the point whose UTM coordinates are subtracted (and whose zone is
  /// used when utm_zone = 0). kLocalEnu: the tangent point. [deg, deg, m]
  GeoPoint origin;
  /// kUtm: zone 1..60 to force, 0 = standard zone of `origin`. Hemisphere
  /// convention is always that of `origin`.
  int utm_zone = 0;
  /// kUtm: true = map = UTM minus the UTM of `origin` (z = altitude minus
  /// origin altitude), so map coordinates stay small and exact in float;
  /// false = raw easting/northing/altitude. Ignored for kLocalEnu.
  bool subtract_origin = true;
};

/// The paper's map frame "m": converts between geodetic positions and map
/// coordinates [m] and turns GNSS/INS attitude into map attitude.
/// Immutable after construction; cheap to copy (copies share one read-only
/// definition); safe to use from several threads. A moved-from frame may
/// only be assigned to or destroyed.
///
/// In kUtm the map is a conformal grid: ground distances are scaled by the
/// point scale (0.9996 on the central meridian, ~1.0010 at the zone edge), so
/// metric sensor data placed with `body_pose_in_map` is off by that factor
/// (about 4 cm at 100 m range). kLocalEnu has no such scale but is a plane:
/// 10 km from its origin the ground lies ~8 m below it (z) and horizontal
/// coordinates differ from ground distance by ~4 mm.
class MapFrame {
 public:
  /// @throws cooptraj::ConfigError for a non-finite or out-of-range origin, a
  ///   zone outside 0..60, or (kUtm) an origin outside the forced zone's band.
  explicit MapFrame(const MapFrameConfig& config);

  /// The configuration this frame was built from.
  [[nodiscard]] const MapFrameConfig& config() const noexcept;
  /// kUtm: zone used (1..60); kLocalEnu: 0.
  [[nodiscard]] int utm_zone() const noexcept;
  /// kUtm: hemisphere convention used; kLocalEnu: true.
  [[nodiscard]] bool utm_north() const noexcept;
  /// kUtm: UTM (easting, northing, altitude) subtracted from map coordinates
  /// (zero when !subtract_origin); kLocalEnu: zero. [m]
  [[nodiscard]] Eigen::Vector3d utm_offset_m() const noexcept;

  /// Map coordinates of a position [m].
  /// @throws cooptraj::Error for an invalid position (see `try_to_map`).
  [[nodiscard]] Eigen::Vector3d to_map(const GeoPoint& point) const;
  /// Map coordinates, or kInvalidArgument (non-finite, |lat| > 90) /
  /// kOutOfRange (kUtm: latitude outside UTM or too far from the zone).
  [[nodiscard]] Result<Eigen::Vector3d> try_to_map(const GeoPoint& point) const;

  /// Geodetic position of map coordinates [m].
  /// @throws cooptraj::Error for non-finite or unmappable coordinates.
  [[nodiscard]] GeoPoint to_geo(const Eigen::Vector3d& p_map) const;
  /// `to_geo` that returns a status instead of throwing.
  [[nodiscard]] Result<GeoPoint> try_to_geo(const Eigen::Vector3d& p_map) const;

  /// Meridian convergence at a position [rad]: the angle from true north to
  /// map +y, positive when map north lies clockwise (east) of true north.
  /// kUtm: the UTM grid convergence (~ dlon * sin(lat)); kLocalEnu: the
  /// angle of the local north at `point` seen in the origin's tangent plane.
  /// Never throws; NaN for a position `try_to_map` rejects.
  [[nodiscard]] double grid_convergence_rad(const GeoPoint& point) const;

  /// Point scale of the map at a position [-] (map distance / ground
  /// distance). kUtm: UTM point scale k; kLocalEnu: 1. NaN for an invalid position.
  [[nodiscard]] double point_scale(const GeoPoint& point) const;

  /// Map yaw of a heading given in the local ENU frame at `point` (GNSS/INS
  /// convention: 0 = east, counter-clockwise) [rad], in (-pi, pi].
  /// kUtm: yaw_map = yaw_enu + grid_convergence_rad(point) (the grid is
  /// conformal). kLocalEnu: the heading vector is rotated into the origin's
  /// tangent frame and projected onto its xy plane, which differs from adding
  /// the convergence by ~(distance / earth radius)^2 rad away from the origin.
  /// NaN for an invalid position or yaw.
  [[nodiscard]] double map_yaw_from_enu_yaw(double yaw_enu_rad, const GeoPoint& point) const;

  /// T_map_body of a vehicle from its GNSS/INS solution: translation =
  /// `to_map(position)`, rotation = R_map_enu * rotation_from_rpy(roll, pitch,
  /// yaw_enu) (eqn:rotation matrix, eqn:translation vector), where R_map_enu
  /// is the rotation about up by the grid convergence (kUtm) or the exact
  /// rotation of the local ENU axes into the origin's tangent frame (kLocalEnu).
  /// @param roll_rad, pitch_rad, yaw_enu_rad attitude of the body in local ENU [rad]
  [[nodiscard]] Result<Pose> body_pose_in_map(const GeoPoint& position, double roll_rad,
                                              double pitch_rad, double yaw_enu_rad) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace cooptraj::geodesy
