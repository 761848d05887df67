// Convex hull (Graham scan), interior-point removal and rotating calipers on
// known polygons, checked against brute force.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "cooptraj/detection/box_fitting.hpp"
#include "synthetic_lidar.hpp"

namespace cooptraj::detection {
namespace {

using testing::heading_error_mod_pi;

double polygon_area(const std::vector<Point2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[i];
    const auto& r = p[(i + 1) % p.size()];
    a += q.x * r.y - r.x * q.y;
  }
  return a / 2;
}

std::vector<Point2> rotated_rectangle_points(double cx, double cy, double l, double w, double yaw, std::size_t n,
                                             std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Point2> pts;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  auto add = [&](double a, double b) { pts.push_back({cx + a * c - b * s, cy + a * s + b * c}); };
  for (const double sa : {-0.5, 0.5}) {
    for (const double sb : {-0.5, 0.5}) add(sa * l, sb * w);
  }
  for (std::size_t i = 0; i < n; ++i) add(u(rng) * l, u(rng) * w);
  return pts;
}

TEST(ConvexHull, OfSquareWithInteriorAndEdgePointsIsItsFourCornersCounterClockwise) {
  const std::vector<Point2> pts{{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {2, 1}, {0.5, 1.5}, {1, 1}, {0, 0}};
  const auto hull = convex_hull(pts);
  ASSERT_EQ(hull.size(), 4U);
  EXPECT_EQ(hull[0], (Point2{0, 0}));  // lowest, then leftmost
  EXPECT_EQ(hull[1], (Point2{2, 0}));
  EXPECT_EQ(hull[2], (Point2{2, 2}));
  EXPECT_EQ(hull[3], (Point2{0, 2}));
  EXPECT_GT(polygon_area(hull), 0.0);
}

TEST(ConvexHull, DegenerateInputsGiveAtMostTwoPoints) {
  EXPECT_TRUE(convex_hull(std::vector<Point2>{}).empty());
  EXPECT_EQ(convex_hull(std::vector<Point2>{{1, 1}, {1, 1}}).size(), 1U);
  const auto line = convex_hull(std::vector<Point2>{{0, 0}, {1, 1}, {3, 3}, {2, 2}});
  ASSERT_EQ(line.size(), 2U);
  EXPECT_EQ(line[0], (Point2{0, 0}));
  EXPECT_EQ(line[1], (Point2{3, 3}));
}

TEST(ConvexHull, IsConvexAndContainsEveryPointOnRandomClouds) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Point2> pts(200);
    for (auto& p : pts) p = {g(rng), g(rng) * 0.5};
    const auto hull = convex_hull(pts);
    ASSERT_GE(hull.size(), 3U);
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Point2 a = hull[i];
      const Point2 b = hull[(i + 1) % hull.size()];
      for (const auto& p : pts) {
        const double cr = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        ASSERT_GE(cr, -1e-9) << "point outside hull edge " << i;
      }
    }
  }
}

TEST(DropInteriorPoints, KeepsEveryHullVertexAndDropsMost) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Point2> pts(2000);
  for (auto& p : pts) p = {u(rng), u(rng)};
  const auto kept = drop_interior_points(pts);
  EXPECT_LT(kept.size(), pts.size() / 2);
  const auto full = convex_hull(pts);
  const auto reduced = convex_hull(kept);
  EXPECT_EQ(full, reduced);
}

TEST(MinAreaRectangle, RecoversARotatedRectangleFromItsPoints) {
  std::mt19937 rng(3);
  for (const double yaw : {0.0, 0.3, 0.7854, 1.2, -0.5, 1.5707}) {
    const auto pts = rotated_rectangle_points(10.0, -4.0, 4.6, 1.9, yaw, 300, rng);
    const auto rect = min_area_rectangle(convex_hull(pts));
    ASSERT_TRUE(rect.has_value());
    EXPECT_NEAR(rect->length, 4.6, 1e-6) << "yaw " << yaw;
    EXPECT_NEAR(rect->width, 1.9, 1e-6) << "yaw " << yaw;
    EXPECT_NEAR(rect->center.x, 10.0, 1e-6);
    EXPECT_NEAR(rect->center.y, -4.0, 1e-6);
    EXPECT_LT(heading_error_mod_pi(rect->heading, yaw), 1e-6) << "yaw " << yaw;
  }
}

TEST(MinAreaRectangle, MatchesABruteForceSearchOnRandomPolygons) {
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Point2> pts(30);
    const double sx = 0.5 + std::fabs(g(rng));
    for (auto& p : pts) p = {g(rng) * sx, g(rng)};
    const auto hull = convex_hull(pts);
    const auto rect = min_area_rectangle(hull);
    ASSERT_TRUE(rect.has_value());
    double brute = 1e18;
    for (double a = 0; a < std::numbers::pi / 2; a += 1e-4) {
      brute = std::min(brute, enclosing_rectangle(hull, a).area());
    }
    EXPECT_LE(rect->area(), brute + 1e-9);
    EXPECT_GT(rect->area(), brute - 1e-2 * brute);
    // The rectangle encloses the polygon.
    const auto encl = enclosing_rectangle(hull, rect->heading);
    EXPECT_NEAR(encl.area(), rect->area(), 1e-9);
  }
}

TEST(MinAreaRectangle, OfAKnownTriangleHasAreaTwiceTheTriangle) {
  // For any triangle the minimum rectangle has one side on an edge: area = 2 x triangle area
  // for the edge with the acute angles at both ends (here the base of an isosceles triangle).
  const std::vector<Point2> tri{{0, 0}, {4, 0}, {2, 1}};
  const auto rect = min_area_rectangle(convex_hull(tri));
  ASSERT_TRUE(rect.has_value());
  EXPECT_NEAR(rect->area(), 4.0, 1e-9);
  EXPECT_NEAR(rect->length, 4.0, 1e-9);
  EXPECT_NEAR(rect->width, 1.0, 1e-9);
  EXPECT_NEAR(rect->heading, 0.0, 1e-9);
}

TEST(MinAreaRectangle, HandlesDegenerateHulls) {
  EXPECT_FALSE(min_area_rectangle(std::vector<Point2>{}).has_value());
  const auto point = min_area_rectangle(std::vector<Point2>{{3, 4}});
  ASSERT_TRUE(point.has_value());
  EXPECT_EQ(point->area(), 0.0);
  const auto seg = min_area_rectangle(std::vector<Point2>{{0, 0}, {0, 2}});
  ASSERT_TRUE(seg.has_value());
  EXPECT_NEAR(seg->length, 2.0, 1e-12);
  EXPECT_NEAR(std::fabs(seg->heading), std::numbers::pi / 2, 1e-12);
}

TEST(ThreePointHeading, PicksTheLegWithMorePointsOfAnLSeenFromTheSensor) {
  // An L: a long side along x from (10, 2) to (14.5, 2) and a short side from (10, 2) to (10, 3.8);
  // the sensor at the origin sees both; the corner (10, 2) is nearest.
  std::vector<Point2> pts;
  for (int i = 0; i <= 45; ++i) pts.push_back({10.0 + 0.1 * i, 2.0});
  for (int i = 1; i <= 18; ++i) pts.push_back({10.0, 2.0 + 0.1 * i});
  const auto hull = convex_hull(pts);
  const double h = three_point_heading(hull, pts, {0, 0}, 0.1);
  EXPECT_LT(heading_error_mod_pi(h, 0.0), 1e-6);
  // Rotated by 40 deg about the sensor.
  const double a = 40.0 * std::numbers::pi / 180.0;
  std::vector<Point2> rot;
  for (const auto& p : pts) rot.push_back({p.x * std::cos(a) - p.y * std::sin(a), p.x * std::sin(a) + p.y * std::cos(a)});
  EXPECT_LT(heading_error_mod_pi(three_point_heading(convex_hull(rot), rot, {0, 0}, 0.1), a), 1e-6);
}

/// A car seen from behind at `range` straight ahead, as a real LiDAR sees
/// it: the rear as an arc (a rounded bumper bulging 0.15 m towards the
/// sensor), three roof lines up to 2.5 m behind it, and two stray returns of
/// the mirrors wider than the rear; turned by `yaw` about its rear centre.
std::vector<Point2> car_from_behind(double range, double yaw) {
  std::vector<Point2> pts;
  for (int i = -17; i <= 17; ++i) {
    const double y = 0.05 * i;
    pts.push_back({range + 0.15 * (y / 0.85) * (y / 0.85), y});
  }
  for (const double depth : {1.2, 1.8, 2.5}) {
    for (int i = -12; i <= 12; ++i) pts.push_back({range + depth + 0.1 * std::abs(0.05 * i), 0.05 * i});
  }
  pts.push_back({range + 2.8, 1.0});
  pts.push_back({range + 2.8, -1.0});
  for (auto& p : pts) {
    const double x = p.x - range;
    p = {range + x * std::cos(yaw) - p.y * std::sin(yaw), x * std::sin(yaw) + p.y * std::cos(yaw)};
  }
  return pts;
}

TEST(NearFaceDirection, FindsTheRearOfACarSeenFromBehindDespiteRoofAndMirrors) {
  for (const double yaw_deg : {0.0, 5.0, -8.0}) {  // further round, a side shows: an L
    const double yaw = yaw_deg * std::numbers::pi / 180.0;
    const auto pts = car_from_behind(14.0, yaw);
    const auto face = near_face_direction(pts, {0, 0}, 0.1, 1.0, 0.08);
    ASSERT_TRUE(face.has_value()) << yaw_deg;
    // The rear runs across the car: its direction is the heading + 90 deg.
    EXPECT_LT(heading_error_mod_pi(*face, yaw + std::numbers::pi / 2), 3.0 * std::numbers::pi / 180.0) << yaw_deg;
  }
  // The hull's extreme points are the mirrors: the three-point legs run to
  // them, tens of degrees off.
  const auto pts = car_from_behind(14.0, 0.0);
  EXPECT_GT(heading_error_mod_pi(three_point_heading(convex_hull(pts), pts, {0, 0}, 0.2), 0.0),
            10.0 * std::numbers::pi / 180.0);
}

TEST(NearFaceDirection, NoFaceInACornerViewACurveOrTooFewPoints) {
  // An L with two long legs: no single face within 8 cm.
  std::vector<Point2> l;
  for (int i = 0; i <= 45; ++i) l.push_back({10.0 + 0.1 * i, 2.0});
  for (int i = 1; i <= 18; ++i) l.push_back({10.0, 2.0 + 0.1 * i});
  const auto corner = near_face_direction(l, {0, 0}, 0.1, 1.0, 0.08);
  if (corner) {
    // Only a leg's own direction may come out (the other leg dropped as strays).
    EXPECT_LT(std::min(heading_error_mod_pi(*corner, 0.0), heading_error_mod_pi(*corner, std::numbers::pi / 2)),
              2.0 * std::numbers::pi / 180.0);
  }
  // A round column 1.4 m across: its near side is a semicircle, flat within
  // 8 cm over less than 1 m.
  std::vector<Point2> round;
  for (int deg = 90; deg <= 270; deg += 2) {
    const double a = deg * std::numbers::pi / 180.0;
    round.push_back({16.0 + 0.7 * std::cos(a), 0.7 * std::sin(a)});
  }
  EXPECT_FALSE(near_face_direction(round, {0, 0}, 0.1, 1.0, 0.08).has_value());
  const std::vector<Point2> three{{10, 0}, {10, 0.5}, {10, 1.0}};
  EXPECT_FALSE(near_face_direction(three, {0, 0}, 0.1, 0.5, 0.08).has_value());
  EXPECT_FALSE(near_face_direction({}, {0, 0}, 0.1, 0.5, 0.08).has_value());
}

TEST(LShapeHeading, FindsTheHeadingOfAnNoisyL) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.02);
  const double yaw = 0.4;
  std::vector<Point2> pts;
  for (int i = 0; i <= 45; ++i) pts.push_back({0.1 * i, n(rng)});
  for (int i = 1; i <= 18; ++i) pts.push_back({n(rng), 0.1 * i});
  for (auto& p : pts) p = {20 + p.x * std::cos(yaw) - p.y * std::sin(yaw), 5 + p.x * std::sin(yaw) + p.y * std::cos(yaw)};
  const double h = lshape_heading(pts, 0.0175, 0.01);
  // Modulo 90 deg: the L-shape search covers [0, pi/2).
  const double err = std::min(heading_error_mod_pi(h, yaw), heading_error_mod_pi(h + std::numbers::pi / 2, yaw));
  EXPECT_LT(err, 0.03);
}

}  // namespace
}  // namespace cooptraj::detection
