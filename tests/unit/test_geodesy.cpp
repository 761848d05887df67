// Geodesy: UTM and the map frame, checked against published values and
// against formulas implemented here independently of GeographicLib:
//  - the Krueger n-series for the transverse Mercator projection, as given
//    in the "Simplified formulae" of Wikipedia's "Universal Transverse
//    Mercator coordinate system" (truncated at n^3, whose truncation error is
//    ~n^4 a ~ 0.05 mm, far below the 1 mm we assert);
//  - the meridian arc length by numerical integration of the meridional
//    radius of curvature (northing on the central meridian = k0 * arc);
//  - geodetic -> ECEF -> local ENU by the closed-form textbook formulas.

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cooptraj/common/error.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace cooptraj::geodesy {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kA = 6378137.0;               // WGS84 semi-major axis [m]
constexpr double kF = 1.0 / 298.257223563;     // WGS84 flattening
constexpr double kE2 = kF * (2.0 - kF);        // first eccentricity squared
constexpr double kK0 = 0.9996;                 // UTM central scale
constexpr double kMm = 1e-3;                   // [m]

struct Krueger {
  double easting_m, northing_m, convergence_rad;
};

/// Krueger series to n^3 (Wikipedia, UTM, "From latitude, longitude to E, N").
Krueger krueger_utm(double lat_deg, double lon_deg, double lon0_deg, bool north) {
  const double n = kF / (2.0 - kF);
  const double A = kA / (1.0 + n) * (1.0 + n * n / 4.0 + n * n * n * n / 64.0);
  const double alpha[3] = {n / 2.0 - 2.0 * n * n / 3.0 + 5.0 * n * n * n / 16.0,
                           13.0 * n * n / 48.0 - 3.0 * n * n * n / 5.0, 61.0 * n * n * n / 240.0};
  const double e = 2.0 * std::sqrt(n) / (1.0 + n);
  const double phi = lat_deg * kDeg;
  const double dlam = (lon_deg - lon0_deg) * kDeg;
  const double t = std::sinh(std::atanh(std::sin(phi)) - e * std::atanh(e * std::sin(phi)));
  const double xi = std::atan2(t, std::cos(dlam));
  const double eta = std::atanh(std::sin(dlam) / std::sqrt(1.0 + t * t));
  double E = eta, N = xi, sigma = 1.0, tau = 0.0;
  for (int j = 1; j <= 3; ++j) {
    const double a = alpha[j - 1];
    E += a * std::cos(2 * j * xi) * std::sinh(2 * j * eta);
    N += a * std::sin(2 * j * xi) * std::cosh(2 * j * eta);
    sigma += 2 * j * a * std::cos(2 * j * xi) * std::cosh(2 * j * eta);
    tau += 2 * j * a * std::sin(2 * j * xi) * std::sinh(2 * j * eta);
  }
  const double s = std::sqrt(1.0 + t * t);
  const double gamma = std::atan((tau * s + sigma * t * std::tan(dlam)) / (sigma * s - tau * t * std::tan(dlam)));
  return {500000.0 + kK0 * A * E, (north ? 0.0 : 10000000.0) + kK0 * A * N, gamma};
}

/// Meridian arc from the equator to `lat_deg` [m], Simpson's rule on
/// M(phi) = a (1 - e^2) / (1 - e^2 sin^2 phi)^(3/2).
double meridian_arc_m(double lat_deg) {
  const int steps = 20000;  // even
  const double h = lat_deg * kDeg / steps;
  const auto M = [](double phi) {
    const double s = std::sin(phi);
    return kA * (1.0 - kE2) / std::pow(1.0 - kE2 * s * s, 1.5);
  };
  double sum = M(0.0) + M(lat_deg * kDeg);
  for (int i = 1; i < steps; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * M(i * h);
  return sum * h / 3.0;
}

Eigen::Vector3d ecef(const GeoPoint& p) {
  const double phi = p.latitude_deg * kDeg, lam = p.longitude_deg * kDeg;
  const double N = kA / std::sqrt(1.0 - kE2 * std::sin(phi) * std::sin(phi));
  return {(N + p.altitude_m) * std::cos(phi) * std::cos(lam), (N + p.altitude_m) * std::cos(phi) * std::sin(lam),
          (N * (1.0 - kE2) + p.altitude_m) * std::sin(phi)};
}

Eigen::Vector3d enu_textbook(const GeoPoint& origin, const GeoPoint& p) {
  const double phi = origin.latitude_deg * kDeg, lam = origin.longitude_deg * kDeg;
  Eigen::Matrix3d R;
  R << -std::sin(lam), std::cos(lam), 0.0,                                              //
      -std::sin(phi) * std::cos(lam), -std::sin(phi) * std::sin(lam), std::cos(phi),   //
      std::cos(phi) * std::cos(lam), std::cos(phi) * std::sin(lam), std::sin(phi);
  return R * (ecef(p) - ecef(origin));
}

struct Place {
  const char* name;
  GeoPoint point;
  int zone;
  bool north;
};

// Points in different zones and both hemispheres (positions as commonly quoted).
const Place kPlaces[] = {
    {"UCLA", {34.0689, -118.4452, 100.0}, 11, true},
    {"Karlsruhe", {49.0, 8.42, 115.0}, 32, true},
    {"Sydney Opera House", {-33.8568, 151.2153, 5.0}, 56, false},
    {"Perth Airport", {-31.93980, 115.96650, 20.0}, 50, false},
    {"Baghdad", {33.3, 44.4, 0.0}, 38, true},
    {"Quito (south of the equator)", {-0.18, -78.47, 2850.0}, 17, false},
};

TEST(Geodesy, UtmMatchesGeoConvertDocumentedExample) {
  // GeographicLib GeoConvert(1) manual: "33.3 44.4" is "38N 444140.54
  // 3684706.36" (printed to the centimetre).
  const UtmPoint utm = to_utm({33.3, 44.4, 0.0});
  EXPECT_EQ(utm.zone, 38);
  EXPECT_TRUE(utm.north);
  EXPECT_NEAR(utm.easting_m, 444140.54, 0.005);
  EXPECT_NEAR(utm.northing_m, 3684706.36, 0.005);
}

TEST(Geodesy, UtmMatchesRecordedGeoConvertOutputInBothHemispheres) {
  // `echo -31.93980 115.96650 | GeoConvert -u -s -p 9` -> 50s 402314.322464520 6465770.872261507
  // `echo 47.6514 106.8216 | GeoConvert -u -s -p 9`    -> 48n 636793.955125689 5279163.338930206
  // (GeoConvert output as recorded in the test suite of a Swift GeographicLib
  // port; GeographicLib output, so it checks zone, hemisphere and false
  // northing handling rather than the projection maths.)
  const UtmPoint perth = to_utm({-31.93980, 115.96650, 0.0});
  EXPECT_EQ(perth.zone, 50);
  EXPECT_FALSE(perth.north);
  EXPECT_NEAR(perth.easting_m, 402314.322464520, kMm);
  EXPECT_NEAR(perth.northing_m, 6465770.872261507, kMm);
  const UtmPoint ulaanbaatar = to_utm({47.6514, 106.8216, 0.0});
  EXPECT_EQ(ulaanbaatar.zone, 48);
  EXPECT_TRUE(ulaanbaatar.north);
  EXPECT_NEAR(ulaanbaatar.easting_m, 636793.955125689, kMm);
  EXPECT_NEAR(ulaanbaatar.northing_m, 5279163.338930206, kMm);
}

TEST(Geodesy, UtmMatchesIndependentKruegerSeriesToTheMillimetre) {
  for (const Place& place : kPlaces) {
    const UtmPoint utm = to_utm(place.point);
    EXPECT_EQ(utm.zone, place.zone) << place.name;
    EXPECT_EQ(utm.north, place.north) << place.name;
    EXPECT_EQ(utm.altitude_m, place.point.altitude_m) << place.name;
    const Krueger ref =
        krueger_utm(place.point.latitude_deg, place.point.longitude_deg, 6.0 * place.zone - 183.0, place.north);
    EXPECT_NEAR(utm.easting_m, ref.easting_m, kMm) << place.name;
    EXPECT_NEAR(utm.northing_m, ref.northing_m, kMm) << place.name;
  }
}

TEST(Geodesy, NorthingOnCentralMeridianIsScaledMeridianArc) {
  for (const double lat : {10.0, 45.0, 60.0, 71.5}) {
    const UtmPoint utm = to_utm({lat, 9.0, 0.0});  // zone 32, central meridian 9 E
    EXPECT_EQ(utm.zone, 32);
    EXPECT_NEAR(utm.easting_m, 500000.0, 1e-6) << lat;
    EXPECT_NEAR(utm.northing_m, kK0 * meridian_arc_m(lat), kMm) << lat;
  }
  const UtmPoint svalbard = to_utm({83.0, 15.0, 0.0});  // zone 33X, central meridian 15 E
  EXPECT_EQ(svalbard.zone, 33);
  EXPECT_NEAR(svalbard.easting_m, 500000.0, 1e-6);
  EXPECT_NEAR(svalbard.northing_m, kK0 * meridian_arc_m(83.0), kMm);
  const UtmPoint south = to_utm({-45.0, 9.0, 0.0});
  EXPECT_NEAR(south.northing_m, 10000000.0 - kK0 * meridian_arc_m(45.0), kMm);
  const UtmPoint equator = to_utm({0.0, 9.0, 0.0});
  EXPECT_NEAR(equator.northing_m, 0.0, 1e-6);
  EXPECT_TRUE(equator.north);
}

TEST(Geodesy, StandardZoneAppliesNorwayAndSvalbardExceptions) {
  EXPECT_EQ(standard_utm_zone({49.0, 8.42, 0}), 32);
  EXPECT_EQ(standard_utm_zone({34.0689, -118.4452, 0}), 11);
  EXPECT_EQ(standard_utm_zone({60.39, 5.32, 0}), 32);  // Bergen: 32V widened west to 3 E
  EXPECT_EQ(standard_utm_zone({60.39, 2.5, 0}), 31);
  EXPECT_EQ(standard_utm_zone({50.0, 5.32, 0}), 31);   // same longitude outside band V
  EXPECT_EQ(standard_utm_zone({78.22, 15.65, 0}), 33);  // Longyearbyen, 33X = 9..21 E
  EXPECT_EQ(standard_utm_zone({78.0, 8.0, 0}), 31);     // 31X = 0..9 E
  EXPECT_EQ(standard_utm_zone({78.0, 22.0, 0}), 35);    // 35X = 21..33 E
  EXPECT_EQ(standard_utm_zone({78.0, 34.0, 0}), 37);    // 37X = 33..42 E
}

TEST(Geodesy, UtmRoundTripsForRandomPositions) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> lat(-79.9, 83.9), lon(-180.0, 180.0), alt(-100.0, 4000.0);
  for (int i = 0; i < 500; ++i) {
    const GeoPoint p{lat(rng), lon(rng), alt(rng)};
    const GeoPoint back = from_utm(to_utm(p));
    EXPECT_NEAR(back.latitude_deg, p.latitude_deg, 1e-9);
    EXPECT_NEAR(std::remainder(back.longitude_deg - p.longitude_deg, 360.0), 0.0, 1e-9);
    EXPECT_EQ(back.altitude_m, p.altitude_m);
  }
}

TEST(Geodesy, ForcedZoneExtendsProjectionAcrossZoneBorder) {
  // Karlsruhe (zone 32) expressed in zone 31, 5.42 deg from its central meridian.
  const GeoPoint karlsruhe{49.0, 8.42, 115.0};
  const UtmPoint utm = to_utm(karlsruhe, 31, true);
  EXPECT_EQ(utm.zone, 31);
  const Krueger ref = krueger_utm(49.0, 8.42, 3.0, true);
  EXPECT_NEAR(utm.easting_m, ref.easting_m, kMm);
  EXPECT_NEAR(utm.northing_m, ref.northing_m, kMm);
  EXPECT_GT(utm.easting_m, 834000.0);  // outside the standard band
  const GeoPoint back = from_utm(utm);
  EXPECT_NEAR(back.latitude_deg, 49.0, 1e-9);
  EXPECT_NEAR(back.longitude_deg, 8.42, 1e-9);

  // Southern convention forced on a northern point adds the false northing.
  const UtmPoint south = to_utm(karlsruhe, 32, false);
  EXPECT_NEAR(south.northing_m - to_utm(karlsruhe).northing_m, 10000000.0, 1e-6);
  EXPECT_NEAR(from_utm(south).latitude_deg, 49.0, 1e-9);
}

TEST(Geodesy, InvalidInputThrowsProjectError) {
  const double nan = std::nan("");
  EXPECT_THROW((void)to_utm({nan, 8.0, 0.0}), Error);
  EXPECT_THROW((void)to_utm({49.0, nan, 0.0}), Error);
  EXPECT_THROW((void)to_utm({49.0, 8.0, nan}), Error);
  EXPECT_THROW((void)to_utm({85.0, 8.0, 0.0}), Error);   // UPS territory
  EXPECT_THROW((void)to_utm({-80.5, 8.0, 0.0}), Error);  // UPS territory
  EXPECT_THROW((void)to_utm({95.0, 8.0, 0.0}), Error);
  EXPECT_THROW((void)to_utm({49.0, 8.0, 0.0}, 0, true), Error);
  EXPECT_THROW((void)to_utm({49.0, 8.0, 0.0}, 61, true), Error);
  EXPECT_THROW((void)to_utm({49.0, 8.0, 0.0}, 40, true), Error);  // 63 deg from zone 40
  EXPECT_THROW((void)from_utm({nan, 5e6, 0.0, 32, true}), Error);
  EXPECT_THROW((void)from_utm({500000.0, 5e6, 0.0, 0, true}), Error);
  EXPECT_THROW((void)from_utm({500000.0, 5e6, 0.0, 61, true}), Error);
  EXPECT_THROW((void)from_utm({1e9, 5e6, 0.0, 32, true}), Error);
  EXPECT_THROW((void)from_utm({500000.0, 9.9e6, 0.0, 32, true}), Error);  // ~89 N
  EXPECT_THROW((void)standard_utm_zone({84.0, 0.0, 0.0}), Error);
  try {
    (void)to_utm({85.0, 8.0, 0.0});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("latitude 85"), std::string::npos) << e.what();
  }
}

TEST(Geodesy, TryVariantsReturnStatusInsteadOfThrowing) {
  const Result<UtmPoint> ok = try_to_utm({49.0, 8.42, 0.0});
  ASSERT_TRUE(ok.is_ok());
  EXPECT_EQ(ok->zone, 32);
  EXPECT_EQ(try_to_utm({std::nan(""), 8.0, 0.0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(try_to_utm({85.0, 8.0, 0.0}).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(try_to_utm({49.0, 8.0, 0.0}, 61, true).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(try_to_utm({49.0, 8.0, 0.0}, 40, true).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(try_from_utm({500000.0, 5e6, 0.0, 0, true}).status().code(), StatusCode::kInvalidArgument);
  const Result<GeoPoint> back = try_from_utm(ok.value());
  ASSERT_TRUE(back.is_ok());
  EXPECT_NEAR(back->latitude_deg, 49.0, 1e-9);
}

// ------------------------------------------------------------------ MapFrame

MapFrameConfig utm_config(GeoPoint origin) {
  MapFrameConfig config;
  config.kind = MapFrameConfig::Kind::kUtm;
  config.origin = origin;
  return config;
}

MapFrameConfig enu_config(GeoPoint origin) {
  MapFrameConfig config;
  config.kind = MapFrameConfig::Kind::kLocalEnu;
  config.origin = origin;
  return config;
}

TEST(Geodesy, UtmMapFrameSubtractsOriginUtm) {
  const GeoPoint origin{49.0, 8.42, 115.0};
  const MapFrame frame(utm_config(origin));
  EXPECT_EQ(frame.utm_zone(), 32);
  EXPECT_TRUE(frame.utm_north());
  const UtmPoint origin_utm = to_utm(origin);
  EXPECT_EQ(frame.utm_offset_m(), Eigen::Vector3d(origin_utm.easting_m, origin_utm.northing_m, 115.0));
  EXPECT_EQ(frame.to_map(origin), Eigen::Vector3d::Zero());

  const GeoPoint p{49.001, 8.4215, 117.5};
  const UtmPoint p_utm = to_utm(p);
  const Eigen::Vector3d p_map = frame.to_map(p);
  EXPECT_NEAR(p_map.x(), p_utm.easting_m - origin_utm.easting_m, 1e-9);
  EXPECT_NEAR(p_map.y(), p_utm.northing_m - origin_utm.northing_m, 1e-9);
  EXPECT_NEAR(p_map.z(), 2.5, 1e-12);
  EXPECT_GT(p_map.y(), 100.0);  // 0.001 deg north ~ 111 m
  EXPECT_LT(p_map.y(), 120.0);

  const GeoPoint back = frame.to_geo(p_map);
  EXPECT_NEAR(back.latitude_deg, p.latitude_deg, 1e-10);
  EXPECT_NEAR(back.longitude_deg, p.longitude_deg, 1e-10);
  EXPECT_NEAR(back.altitude_m, p.altitude_m, 1e-9);
}

TEST(Geodesy, UtmMapFrameWithoutOffsetIsRawUtm) {
  MapFrameConfig config = utm_config({49.0, 8.42, 115.0});
  config.subtract_origin = false;
  const MapFrame frame(config);
  const GeoPoint p{49.001, 8.4215, 117.5};
  const UtmPoint utm = to_utm(p);
  EXPECT_EQ(frame.utm_offset_m(), Eigen::Vector3d::Zero());
  EXPECT_EQ(frame.to_map(p), Eigen::Vector3d(utm.easting_m, utm.northing_m, utm.altitude_m));
}

TEST(Geodesy, UtmMapFrameHonoursForcedZone) {
  MapFrameConfig config = utm_config({49.0, 8.42, 0.0});
  config.utm_zone = 31;
  const MapFrame frame(config);
  EXPECT_EQ(frame.utm_zone(), 31);
  const GeoPoint p{49.0, 8.43, 0.0};
  const Eigen::Vector3d expected = Eigen::Vector3d(to_utm(p, 31, true).easting_m, to_utm(p, 31, true).northing_m, 0) -
                                   frame.utm_offset_m();
  EXPECT_NEAR((frame.to_map(p) - expected).norm(), 0.0, 1e-9);
}

TEST(Geodesy, LocalEnuMapFrameMatchesTextbookEcefToEnu) {
  const GeoPoint origin{49.0, 8.42, 115.0};
  const MapFrame frame(enu_config(origin));
  EXPECT_EQ(frame.utm_zone(), 0);
  EXPECT_NEAR(frame.to_map(origin).norm(), 0.0, 1e-9);
  EXPECT_NEAR((frame.to_map({49.0, 8.42, 215.0}) - Eigen::Vector3d(0, 0, 100)).norm(), 0.0, 1e-6);
  for (const GeoPoint& p : {GeoPoint{49.01, 8.42, 115.0}, GeoPoint{49.0, 8.44, 120.0},
                            GeoPoint{48.95, 8.35, 90.0}, GeoPoint{49.2, 8.8, 400.0}}) {
    const Eigen::Vector3d expected = enu_textbook(origin, p);
    const Eigen::Vector3d actual = frame.to_map(p);
    EXPECT_NEAR((actual - expected).norm(), 0.0, 1e-6);
    const GeoPoint back = frame.to_geo(actual);
    EXPECT_NEAR(back.latitude_deg, p.latitude_deg, 1e-10);
    EXPECT_NEAR(back.longitude_deg, p.longitude_deg, 1e-10);
    EXPECT_NEAR(back.altitude_m, p.altitude_m, 1e-6);
  }
  // North of the origin is +y, east is +x.
  EXPECT_GT(frame.to_map({49.01, 8.42, 115.0}).y(), 1000.0);
  EXPECT_GT(frame.to_map({49.0, 8.44, 115.0}).x(), 1000.0);
}

TEST(Geodesy, UtmConvergenceMatchesKruegerAndGeoConvert) {
  const MapFrame frame(utm_config({49.0, 8.42, 0.0}));
  // On the central meridian grid north is true north.
  EXPECT_NEAR(frame.grid_convergence_rad({49.0, 9.0, 0.0}), 0.0, 1e-15);
  // West of the central meridian in the north: grid north is west of true north.
  const double gamma = frame.grid_convergence_rad({49.0, 8.42, 0.0});
  EXPECT_LT(gamma, 0.0);
  EXPECT_NEAR(gamma, krueger_utm(49.0, 8.42, 9.0, true).convergence_rad, 1e-9);
  EXPECT_NEAR(gamma, std::atan(std::tan(-0.58 * kDeg) * std::sin(49.0 * kDeg)), 1e-7);  // spherical approx

  // `GeoConvert -u -s -p 9 -c` for Perth Airport prints convergence 0.5467937033262 deg.
  const GeoPoint perth{-31.93980, 115.96650, 0.0};
  const MapFrame perth_frame(utm_config(perth));
  EXPECT_NEAR(perth_frame.grid_convergence_rad(perth), 0.5467937033262 * kDeg, 1e-11);
  EXPECT_NEAR(perth_frame.grid_convergence_rad(perth), krueger_utm(-31.93980, 115.96650, 117.0, false).convergence_rad,
              1e-9);
  // ... and point scale 0.999717683177112.
  EXPECT_NEAR(perth_frame.point_scale(perth), 0.999717683177112, 1e-12);
  EXPECT_TRUE(std::isnan(frame.grid_convergence_rad({std::nan(""), 8.0, 0.0})));
}

/// Map direction of true north / true east at `p`, by central differences.
void expect_enu_yaw_matches_map_directions(const MapFrame& frame, const GeoPoint& p) {
  const double d = 1e-5;  // [deg], ~1 m
  const Eigen::Vector3d north = frame.to_map({p.latitude_deg + d, p.longitude_deg, p.altitude_m}) -
                                frame.to_map({p.latitude_deg - d, p.longitude_deg, p.altitude_m});
  const Eigen::Vector3d east = frame.to_map({p.latitude_deg, p.longitude_deg + d, p.altitude_m}) -
                               frame.to_map({p.latitude_deg, p.longitude_deg - d, p.altitude_m});
  EXPECT_NEAR(wrap_angle(frame.map_yaw_from_enu_yaw(kPi / 2, p) - std::atan2(north.y(), north.x())), 0.0, 1e-8);
  EXPECT_NEAR(wrap_angle(frame.map_yaw_from_enu_yaw(0.0, p) - std::atan2(east.y(), east.x())), 0.0, 1e-8);
}

TEST(Geodesy, MapYawFromEnuYawPointsAlongTrueNorthAndEast) {
  const GeoPoint p{49.05, 8.0, 100.0};
  expect_enu_yaw_matches_map_directions(MapFrame(utm_config({49.0, 8.42, 0.0})), p);
  expect_enu_yaw_matches_map_directions(MapFrame(enu_config({49.0, 8.42, 0.0})), p);
  const GeoPoint s{-33.9, 151.5, 10.0};
  expect_enu_yaw_matches_map_directions(MapFrame(utm_config({-33.8568, 151.2153, 0.0})), s);
  expect_enu_yaw_matches_map_directions(MapFrame(enu_config({-33.8568, 151.2153, 0.0})), s);
  // At the ENU origin the convergence vanishes.
  EXPECT_NEAR(MapFrame(enu_config({49.0, 8.42, 0.0})).grid_convergence_rad({49.0, 8.42, 0.0}), 0.0, 1e-15);
}

TEST(Geodesy, BodyPoseInMapCombinesPositionAndConvergedAttitude) {
  const MapFrame frame(utm_config({49.0, 8.42, 115.0}));
  const GeoPoint p{49.001, 8.4215, 117.5};
  const Result<Pose> T_map_body = frame.body_pose_in_map(p, 0.01, -0.02, kPi / 2);
  ASSERT_TRUE(T_map_body.is_ok());
  EXPECT_NEAR((T_map_body->translation() - frame.to_map(p)).norm(), 0.0, 1e-12);
  const Rpy rpy = rpy_from_rotation(T_map_body->linear());
  EXPECT_NEAR(rpy.yaw, frame.map_yaw_from_enu_yaw(kPi / 2, p), 1e-4);  // tilt couples slightly
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(frame.grid_convergence_rad(p), Eigen::Vector3d::UnitZ()) *
                                   rotation_from_rpy(0.01, -0.02, kPi / 2);
  EXPECT_TRUE(T_map_body->linear().isApprox(expected, 1e-12));

  // At the ENU origin the map attitude is the ENU attitude.
  const MapFrame enu(enu_config({49.0, 8.42, 115.0}));
  const Result<Pose> T_at_origin = enu.body_pose_in_map({49.0, 8.42, 115.0}, 0.01, -0.02, 0.3);
  ASSERT_TRUE(T_at_origin.is_ok());
  EXPECT_TRUE(T_at_origin->linear().isApprox(rotation_from_rpy(0.01, -0.02, 0.3), 1e-12));

  EXPECT_EQ(frame.body_pose_in_map({std::nan(""), 8.0, 0.0}, 0, 0, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(frame.body_pose_in_map(p, 0, std::nan(""), 0).status().code(), StatusCode::kInvalidArgument);
}

TEST(Geodesy, MapFramePerSampleErrorsReturnStatusAndPlainCallsThrow) {
  const MapFrame frame(utm_config({49.0, 8.42, 0.0}));
  EXPECT_EQ(frame.try_to_map({std::nan(""), 8.0, 0.0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(frame.try_to_map({85.0, 8.0, 0.0}).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(frame.try_to_map({49.0, 30.0, 0.0}).status().code(), StatusCode::kOutOfRange);  // 21 deg off zone 32
  EXPECT_EQ(frame.try_to_geo({std::nan(""), 0, 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_THROW((void)frame.to_map({std::nan(""), 8.0, 0.0}), Error);
  EXPECT_THROW((void)frame.to_geo({0, std::nan(""), 0}), Error);
  const MapFrame enu(enu_config({49.0, 8.42, 0.0}));
  EXPECT_EQ(enu.try_to_map({91.0, 8.0, 0.0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(std::isnan(enu.map_yaw_from_enu_yaw(0.0, {std::nan(""), 0, 0})));
}

TEST(Geodesy, InvalidMapFrameConfigThrowsConfigError) {
  EXPECT_THROW(MapFrame(utm_config({std::nan(""), 8.0, 0.0})), ConfigError);
  EXPECT_THROW(MapFrame(utm_config({85.0, 8.0, 0.0})), ConfigError);
  EXPECT_THROW(MapFrame(enu_config({95.0, 8.0, 0.0})), ConfigError);
  MapFrameConfig bad_zone = utm_config({49.0, 8.42, 0.0});
  bad_zone.utm_zone = 61;
  EXPECT_THROW(MapFrame{bad_zone}, ConfigError);
  bad_zone.utm_zone = -1;
  EXPECT_THROW(MapFrame{bad_zone}, ConfigError);
  bad_zone.utm_zone = 1;  // Karlsruhe is ~185 deg from zone 1
  EXPECT_THROW(MapFrame{bad_zone}, ConfigError);
  EXPECT_NO_THROW(MapFrame(enu_config({85.0, 8.0, 0.0})));  // ENU works near the pole
}

TEST(Geodesy, MapFrameCopiesShareTheSameDefinition) {
  const MapFrame a(enu_config({49.0, 8.42, 115.0}));
  const MapFrame b = a;  // NOLINT(performance-unnecessary-copy-initialization)
  const GeoPoint p{49.01, 8.43, 100.0};
  EXPECT_EQ(a.to_map(p), b.to_map(p));
  EXPECT_EQ(b.config().kind, MapFrameConfig::Kind::kLocalEnu);
}

}  // namespace
}  // namespace cooptraj::geodesy
