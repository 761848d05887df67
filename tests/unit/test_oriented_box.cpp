// Oriented boxes: exact BEV intersection, IoU and its edge cases.

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

OrientedBox2D box(double cx, double cy, double length, double width, double yaw = 0.0) {
  return OrientedBox2D{cx, cy, length, width, yaw};
}

/// Area by counting cell centres inside both boxes: slow, simple, independent.
double grid_intersection_area(const OrientedBox2D& a, const OrientedBox2D& b, double cell) {
  const double ca = std::cos(a.yaw), sa = std::sin(a.yaw), cb = std::cos(b.yaw), sb = std::sin(b.yaw);
  const auto inside = [](const OrientedBox2D& o, double c, double s, double x, double y) {
    const double dx = x - o.cx, dy = y - o.cy;
    return std::abs(dx * c + dy * s) <= o.length / 2 && std::abs(-dx * s + dy * c) <= o.width / 2;
  };
  const double r = std::hypot(a.length, a.width) / 2;
  double sum = 0;
  for (double x = a.cx - r + cell / 2; x < a.cx + r; x += cell) {
    for (double y = a.cy - r + cell / 2; y < a.cy + r; y += cell) {
      if (inside(a, ca, sa, x, y) && inside(b, cb, sb, x, y)) sum += cell * cell;
    }
  }
  return sum;
}

TEST(OrientedBox, CornersAreCounterClockwiseFromFrontRight) {
  const auto c = corners(box(1.0, 2.0, 4.0, 2.0, 0.0));
  EXPECT_NEAR(c[0].x(), 3.0, kTol);  // front-right
  EXPECT_NEAR(c[0].y(), 1.0, kTol);
  EXPECT_NEAR(c[1].x(), 3.0, kTol);  // front-left
  EXPECT_NEAR(c[1].y(), 3.0, kTol);
  EXPECT_NEAR(c[2].x(), -1.0, kTol);  // rear-left
  EXPECT_NEAR(c[2].y(), 3.0, kTol);
  EXPECT_NEAR(c[3].x(), -1.0, kTol);  // rear-right
  EXPECT_NEAR(c[3].y(), 1.0, kTol);

  // Signed (shoelace) area is positive, i.e. counter-clockwise, also rotated.
  const auto r = corners(box(0.0, 0.0, 4.0, 2.0, 2.0));
  double twice_area = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    twice_area += r[i].x() * r[(i + 1) % 4].y() - r[i].y() * r[(i + 1) % 4].x();
  }
  EXPECT_NEAR(twice_area / 2, 8.0, 1e-12);
}

TEST(OrientedBox, AreaIsLengthTimesWidthAndZeroWhenInvalid) {
  EXPECT_DOUBLE_EQ(area(box(0, 0, 4.5, 1.8, 0.7)), 4.5 * 1.8);
  EXPECT_EQ(area(box(0, 0, 0.0, 1.8)), 0.0);
  EXPECT_EQ(area(box(0, 0, -1.0, 1.8)), 0.0);
  EXPECT_EQ(area(box(kNaN, 0, 1.0, 1.0)), 0.0);
  EXPECT_EQ(volume(OrientedBox3D{box(0, 0, 2, 3), 0.0, 4.0}), 24.0);
  EXPECT_EQ(volume(OrientedBox3D{box(0, 0, 2, 3), 0.0, 0.0}), 0.0);
}

TEST(OrientedBox, IdenticalBoxesHaveIouOne) {
  for (const double yaw : {0.0, 0.3, kPi / 4, kPi / 2, -2.9}) {
    const OrientedBox2D b = box(3.2, -7.1, 4.6, 1.9, yaw);
    EXPECT_NEAR(intersection_area(b, b), area(b), 1e-12) << yaw;
    EXPECT_NEAR(iou_bev(b, b), 1.0, 1e-12) << yaw;
  }
}

TEST(OrientedBox, IdenticalBoxesAtUtmScaleCoordinatesHaveIouOne) {
  const OrientedBox2D b = box(691'607.42, 5'430'511.87, 4.6, 1.9, 0.77);
  EXPECT_NEAR(iou_bev(b, b), 1.0, 1e-9);
  // Shifted by half the length along its own axis: overlap 2.3 x 1.9 of
  // 4.6 x 1.9 each -> IoU 1/3.
  OrientedBox2D shifted = b;
  shifted.cx += 2.3 * std::cos(0.77);
  shifted.cy += 2.3 * std::sin(0.77);
  EXPECT_NEAR(iou_bev(b, shifted), 1.0 / 3.0, 1e-6);
}

TEST(OrientedBox, TouchingEdgesHaveZeroIou) {
  EXPECT_EQ(iou_bev(box(0, 0, 1, 1), box(1, 0, 1, 1)), 0.0);  // share an edge
  EXPECT_EQ(iou_bev(box(0, 0, 1, 1), box(1, 1, 1, 1)), 0.0);  // share a corner
  // Rotated by 30 deg and placed nose to tail along their common length axis.
  const double yaw = kPi / 6;
  const OrientedBox2D a = box(0, 0, 4, 2, yaw);
  const OrientedBox2D b = box(4 * std::cos(yaw), 4 * std::sin(yaw), 4, 2, yaw);
  EXPECT_NEAR(intersection_area(a, b), 0.0, 1e-12);
  EXPECT_NEAR(iou_bev(a, b), 0.0, 1e-12);
}

TEST(OrientedBox, HalfOverlapAlongAxisHasIouOneThird) {
  // Unit squares offset by 0.5: intersection 0.5, union 1.5.
  EXPECT_NEAR(intersection_area(box(0, 0, 1, 1), box(0.5, 0, 1, 1)), 0.5, kTol);
  EXPECT_NEAR(iou_bev(box(0, 0, 1, 1), box(0.5, 0, 1, 1)), 1.0 / 3.0, kTol);
  // Quarter overlap: offset (0.5, 0.5) -> 0.25 / 1.75 = 1/7.
  EXPECT_NEAR(iou_bev(box(0, 0, 1, 1), box(0.5, 0.5, 1, 1)), 1.0 / 7.0, kTol);
}

TEST(OrientedBox, SquareAndItself45DegreesRotatedOverlapInRegularOctagon) {
  // Unit square vs the same square turned 45 deg about its centre: the
  // diamond |x| + |y| <= sqrt2/2 cuts four corner triangles with legs
  // 1 - sqrt2/2 off the square, total 2 (1 - sqrt2/2)^2 = 3 - 2 sqrt2, so the
  // octagon has area 1 - (3 - 2 sqrt2) = 2 (sqrt2 - 1) and
  // IoU = 2 (sqrt2 - 1) / (2 - 2 (sqrt2 - 1)) = 1 / sqrt2.
  const OrientedBox2D a = box(0, 0, 1, 1, 0.0);
  const OrientedBox2D b = box(0, 0, 1, 1, kPi / 4);
  EXPECT_NEAR(intersection_area(a, b), 2.0 * (std::sqrt(2.0) - 1.0), kTol);
  EXPECT_NEAR(iou_bev(a, b), 1.0 / std::sqrt(2.0), kTol);
}

TEST(OrientedBox, ContainedBoxHasAreaRatioIou) {
  const OrientedBox2D outer = box(10, 20, 4, 2, 0.4);
  const OrientedBox2D inner = box(10.2, 20.1, 1, 1, -1.0);  // well inside
  EXPECT_NEAR(intersection_area(outer, inner), 1.0, kTol);
  EXPECT_NEAR(iou_bev(outer, inner), 1.0 / 8.0, kTol);
  EXPECT_NEAR(iou_bev(inner, outer), 1.0 / 8.0, kTol);
}

TEST(OrientedBox, DisjointBoxesHaveZeroIou) {
  EXPECT_EQ(iou_bev(box(0, 0, 1, 1), box(100, 0, 1, 1)), 0.0);  // bounding circles apart
  // Bounding circles overlap (centres 1.16 apart, radii sum 1.41) but boxes do not.
  EXPECT_EQ(iou_bev(box(0, 0, 1, 1), box(1.05, 0.5, 1, 1)), 0.0);
  // Rotated: diamond corner 0.05 short of the square's edge.
  const double half_diag = std::sqrt(2.0) / 2;
  EXPECT_EQ(iou_bev(box(0, 0, 1, 1), box(0.55 + half_diag, 0, 1, 1, kPi / 4)), 0.0);
}

TEST(OrientedBox, DegenerateOrNonFiniteBoxesGiveZeroWithoutCrashing) {
  const OrientedBox2D good = box(0, 0, 2, 1, 0.3);
  const std::vector<OrientedBox2D> bad = {
      box(0, 0, 0.0, 1.0),  box(0, 0, 2.0, 0.0),  box(0, 0, 0.0, 0.0), box(0, 0, -2.0, 1.0),
      box(kNaN, 0, 2, 1),   box(0, kNaN, 2, 1),   box(0, 0, kNaN, 1),  box(0, 0, 2, kNaN),
      box(0, 0, 2, 1, kNaN), box(kInf, 0, 2, 1),  box(0, 0, kInf, 1),  box(0, 0, 2, 1, kInf),
  };
  for (const OrientedBox2D& b : bad) {
    EXPECT_FALSE(is_valid(b));
    EXPECT_EQ(intersection_area(good, b), 0.0);
    EXPECT_EQ(iou_bev(good, b), 0.0);
    EXPECT_EQ(iou_bev(b, good), 0.0);
    EXPECT_EQ(iou_bev(b, b), 0.0);
  }
}

TEST(OrientedBox, HugeButFiniteBoxesGiveFiniteIou) {
  const OrientedBox2D huge = box(0, 0, 1e200, 1e200, 0.1);
  const double iou = iou_bev(huge, huge);
  EXPECT_TRUE(std::isfinite(iou));
  EXPECT_GE(iou, 0.0);
  EXPECT_LE(iou, 1.0);
}

TEST(OrientedBox, IntersectionMatchesGridCountForRandomBoxes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-2.0, 2.0), size(0.5, 4.0), yaw(-kPi, kPi);
  for (int i = 0; i < 30; ++i) {
    const OrientedBox2D a = box(pos(rng), pos(rng), size(rng), size(rng), yaw(rng));
    const OrientedBox2D b = box(pos(rng), pos(rng), size(rng), size(rng), yaw(rng));
    const double exact = intersection_area(a, b);
    EXPECT_NEAR(exact, grid_intersection_area(a, b, 0.005), 0.01) << "pair " << i;
    EXPECT_NEAR(exact, intersection_area(b, a), 1e-12) << "pair " << i;
    const double iou = iou_bev(a, b);
    EXPECT_GE(iou, 0.0);
    EXPECT_LE(iou, 1.0);
  }
}

TEST(OrientedBox, Iou3dMultipliesBevOverlapByZOverlap) {
  const OrientedBox3D a{box(0, 0, 4, 2, 0.2), 1.0, 2.0};
  EXPECT_NEAR(iou_3d(a, a), 1.0, kTol);
  // Same footprint, shifted up by half the height: z overlap 1 of 2,
  // intersection 8 * 1 = 8, union 16 + 16 - 8 = 24.
  OrientedBox3D up = a;
  up.cz += 1.0;
  EXPECT_NEAR(iou_3d(a, up), 1.0 / 3.0, kTol);
  // Stacked exactly on top: touching faces -> 0.
  up.cz = a.cz + 2.0;
  EXPECT_EQ(iou_3d(a, up), 0.0);
  // Half BEV overlap (offset along the length axis by 2) and half z overlap:
  // intersection 4 * 1 = 4, union 32 - 4 = 28.
  OrientedBox3D both = a;
  both.bev.cx += 2.0 * std::cos(0.2);
  both.bev.cy += 2.0 * std::sin(0.2);
  both.cz += 1.0;
  EXPECT_NEAR(iou_3d(a, both), 4.0 / 28.0, 1e-12);
  // Zero or NaN height -> 0.
  OrientedBox3D flat = a;
  flat.height = 0.0;
  EXPECT_EQ(iou_3d(a, flat), 0.0);
  flat.height = kNaN;
  EXPECT_EQ(iou_3d(a, flat), 0.0);
  flat = a;
  flat.cz = kNaN;
  EXPECT_EQ(iou_3d(a, flat), 0.0);
}

TEST(OrientedBox, IouBevManyMatchesPairwiseInOrder) {
  const OrientedBox2D a = box(0, 0, 1, 1);
  const std::vector<OrientedBox2D> others = {box(0, 0, 1, 1), box(0.5, 0, 1, 1), box(9, 9, 1, 1),
                                             box(0, 0, 1, 1, kPi / 4), box(0, 0, kNaN, 1)};
  const std::vector<double> ious = iou_bev_many(a, others);
  ASSERT_EQ(ious.size(), others.size());
  for (std::size_t i = 0; i < others.size(); ++i) EXPECT_EQ(ious[i], iou_bev(a, others[i])) << i;
  EXPECT_TRUE(iou_bev_many(a, {}).empty());
}

TEST(OrientedBox, ToOrientedBoxCopiesCentreSizeAndYaw) {
  DetectedBox d;
  d.center_x = 1;
  d.center_y = 2;
  d.center_z = 3;
  d.length = 4.5;
  d.width = 1.8;
  d.height = 1.6;
  d.yaw = -0.4;
  const OrientedBox3D o = to_oriented_box(d);
  EXPECT_EQ(o.bev.cx, 1);
  EXPECT_EQ(o.bev.cy, 2);
  EXPECT_EQ(o.cz, 3);
  EXPECT_EQ(o.bev.length, 4.5);
  EXPECT_EQ(o.bev.width, 1.8);
  EXPECT_EQ(o.height, 1.6);
  EXPECT_EQ(o.bev.yaw, -0.4);
}

TEST(OrientedBox, ContainsPointsInsideItsRotatedFootprintAndHeight) {
  const OrientedBox3D box{OrientedBox2D{10, 5, 4, 2, std::numbers::pi / 2}, 1.0, 2.0};  // length along +y
  EXPECT_TRUE(contains(box, {10, 5, 1}));
  EXPECT_TRUE(contains(box, {10.9, 6.9, 1.9}));
  EXPECT_TRUE(contains(box, {11, 7, 2}));    // on the boundary
  EXPECT_FALSE(contains(box, {11.2, 5, 1}));  // beyond the half width across the heading
  EXPECT_FALSE(contains(box, {10, 7.2, 1}));  // beyond the half length
  EXPECT_FALSE(contains(box, {10, 5, -0.1}));
  EXPECT_FALSE(contains(OrientedBox3D{OrientedBox2D{0, 0, 0, 1, 0}, 0, 1}, {0, 0, 0}));  // invalid
}

}  // namespace
}  // namespace cooptraj
