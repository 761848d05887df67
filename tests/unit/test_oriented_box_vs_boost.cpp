// Oriented boxes against an independent reference: our Sutherland-Hodgman
// IoU must equal Boost.Geometry's polygon overlay on seeded random pairs.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

// BOOST_GEOMETRY_NO_ROBUSTNESS: Boost 1.74 by default snaps overlay input to
// an integer grid ("rescale policy"), which moves ordinary car-sized
// intersections by ~1e-5 relative; without it the overlay is plain double
// arithmetic and agrees with ours to ~1e-11 relative on these pairs.
// BOOST_ALLOW_DEPRECATED_HEADERS: Boost.Geometry 1.74 includes a header that
// Boost itself marks as deprecated; the notice is not ours to fix.
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#include <boost/geometry.hpp>
#include <gtest/gtest.h>

#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj {
namespace {

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;
using BgPolygon = bg::model::polygon<BgPoint, /*ClockWise=*/false, /*Closed=*/true>;
using BgMultiPolygon = bg::model::multi_polygon<BgPolygon>;

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSeed = 0xc0097a1;
constexpr std::size_t kPairs = 2000;
/// Agreement required: relative to the larger of the two values, with an
/// absolute floor so that two results that are both ~0 compare equal. The
/// floor also covers corner slivers of ~1e-10 m^2 (near-touching pairs), whose
/// shoelace sum cancels terms of ~10 m^2 and so is only good to ~1e-15 m^2
/// absolute in either implementation.
constexpr double kRelTol = 1e-9;
constexpr double kAbsFloor = 1e-15;

/// How a pair was drawn; every kind is present in the set.
enum class Kind { kGeneral, kContained, kNearTouching, kSameCentre, kThinCrossing, kCount };

struct Pair {
  OrientedBox2D a;
  OrientedBox2D b;
  Kind kind;
};

/// Closed counter-clockwise ring of the box, corners computed here (not with
/// cooptraj::corners) so the reference shares no code with the code under test.
BgPolygon to_boost(const OrientedBox2D& box) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double hl = box.length / 2, hw = box.width / 2;
  BgPolygon poly;
  for (const auto& [l, w] : {std::pair{hl, -hw}, {hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}}) {
    poly.outer().emplace_back(box.cx + l * c - w * s, box.cy + l * s + w * c);
  }
  return poly;
}

double boost_intersection_area(const OrientedBox2D& a, const OrientedBox2D& b) {
  BgMultiPolygon overlap;
  bg::intersection(to_boost(a), to_boost(b), overlap);
  return bg::area(overlap);
}

double boost_iou(const OrientedBox2D& a, const OrientedBox2D& b) {
  const double inter = boost_intersection_area(a, b);
  return inter / (bg::area(to_boost(a)) + bg::area(to_boost(b)) - inter);
}

bool agree(double ours, double reference) {
  return std::abs(ours - reference) <= std::max(kRelTol * std::max(std::abs(ours), std::abs(reference)), kAbsFloor);
}

/// Half the extent of `box` along the unit direction at angle `dir` [m].
double half_extent_along(const OrientedBox2D& box, double dir) {
  const double d = box.yaw - dir;
  return box.length / 2 * std::abs(std::cos(d)) + box.width / 2 * std::abs(std::sin(d));
}

/// 2000 pairs: sizes 0.1..20 m, any heading, overlapping or apart, plus
/// containment, near-touching (gaps and overlaps of 1e-5..1e-3 m, exact
/// contact), shared centres and thin crossing bars.
std::vector<Pair> random_pairs() {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::uniform_real_distribution<double> centre(-30.0, 30.0);
  const auto size_m = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
  const auto random_box = [&](double lo, double hi) {
    return OrientedBox2D{centre(rng), centre(rng), size_m(lo, hi), size_m(lo, hi), yaw(rng)};
  };

  std::vector<Pair> pairs;
  pairs.reserve(kPairs);
  for (std::size_t i = 0; i < kPairs; ++i) {
    const auto kind = static_cast<Kind>(i % static_cast<std::size_t>(Kind::kCount));
    OrientedBox2D a = random_box(0.1, 20.0);
    OrientedBox2D b = random_box(0.1, 20.0);
    const double dir = yaw(rng);
    switch (kind) {
      case Kind::kGeneral: {
        // Centres within the sum of the bounding radii: about half overlap.
        const double reach = (std::hypot(a.length, a.width) + std::hypot(b.length, b.width)) / 2;
        const double r = reach * unit(rng);
        b.cx = a.cx + r * std::cos(dir);
        b.cy = a.cy + r * std::sin(dir);
        break;
      }
      case Kind::kContained: {
        // b's bounding circle fits inside a's inscribed circle, anywhere in it.
        const double inner = std::min(a.length, a.width) / 2;
        const double scale = (0.2 + 0.75 * unit(rng)) * inner / (std::hypot(b.length, b.width) / 2);
        b.length *= scale;
        b.width *= scale;
        const double room = inner - std::hypot(b.length, b.width) / 2;
        const double r = room * unit(rng);
        b.cx = a.cx + r * std::cos(dir);
        b.cy = a.cy + r * std::sin(dir);
        if (i % 2 == 1) std::swap(a, b);  // the big one second, too
        break;
      }
      case Kind::kNearTouching: {
        // Along one of a's axes, b's nearest point sits `gap` beyond a's side.
        const double axis = a.yaw + (i % 4 < 2 ? 0.0 : kPi / 2) + (i % 2 == 0 ? 0.0 : kPi);
        if (i % 3 == 0) b.yaw = a.yaw + (i % 6 == 0 ? 0.0 : kPi / 2);  // edge to edge
        const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
        const double gap = i % 5 == 0 ? 0.0 : sign * size_m(1e-5, 1e-3);
        const double along = half_extent_along(a, axis) + half_extent_along(b, axis) + gap;
        const double across = (unit(rng) - 0.5) * std::min(a.length, a.width);
        b.cx = a.cx + along * std::cos(axis) - across * std::sin(axis);
        b.cy = a.cy + along * std::sin(axis) + across * std::cos(axis);
        break;
      }
      case Kind::kSameCentre:
        b.cx = a.cx;
        b.cy = a.cy;
        if (i % 4 == 0) b = OrientedBox2D{a.cx, a.cy, a.length, a.width, a.yaw + kPi};  // identical footprint
        break;
      case Kind::kThinCrossing:
        a.width = a.length / 100;
        b.width = b.length / 100;
        b.cx = a.cx + (unit(rng) - 0.5) * a.length / 2;
        b.cy = a.cy + (unit(rng) - 0.5) * a.length / 2;
        break;
      case Kind::kCount:
        break;
    }
    pairs.push_back({a, b, kind});
  }
  return pairs;
}

/// The pair at full precision, so a failure can be replayed.
std::string describe(const Pair& p, std::size_t i) {
  const auto box = [](const OrientedBox2D& o) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "{%.17g, %.17g, %.17g, %.17g, %.17g}", o.cx, o.cy, o.length, o.width, o.yaw);
    return std::string(buf);
  };
  return "pair " + std::to_string(i) + " (kind " + std::to_string(static_cast<int>(p.kind)) + "): a = " +
         box(p.a) + ", b = " + box(p.b);
}

TEST(OrientedBoxVsBoost, ReferencePolygonsAreValid) {
  for (const Pair& p : random_pairs()) {
    std::string reason;
    ASSERT_TRUE(bg::is_valid(to_boost(p.a), reason)) << reason;
    ASSERT_TRUE(bg::is_valid(to_boost(p.b), reason)) << reason;
  }
}

TEST(OrientedBoxVsBoost, IouMatchesBoostGeometryOnRandomPairs) {
  const std::vector<Pair> pairs = random_pairs();
  std::size_t overlapping = 0, apart = 0, contained = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    const double ours = iou_bev(p.a, p.b);
    const double reference = boost_iou(p.a, p.b);
    ASSERT_TRUE(agree(ours, reference)) << describe(p, i) << "\n  ours " << ours << " boost " << reference
                                        << " diff " << ours - reference;
    // Symmetric, like the reference.
    ASSERT_TRUE(agree(iou_bev(p.b, p.a), reference)) << describe(p, i);
    if (reference > 0) ++overlapping; else ++apart;
    if (p.kind == Kind::kContained) {
      // Containment: the IoU is the ratio of the areas.
      const double small = std::min(area(p.a), area(p.b)), big = std::max(area(p.a), area(p.b));
      ASSERT_TRUE(agree(ours, small / big)) << describe(p, i);
      ++contained;
    }
  }
  // The set really exercises both outcomes.
  EXPECT_GT(overlapping, kPairs / 2);
  EXPECT_GT(apart, kPairs / 20);
  EXPECT_GT(contained, kPairs / 10);
}

TEST(OrientedBoxVsBoost, IntersectionAreaMatchesBoostGeometryOnRandomPairs) {
  const std::vector<Pair> pairs = random_pairs();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    const double ours = intersection_area(p.a, p.b);
    const double reference = boost_intersection_area(p.a, p.b);
    // Absolute floor scaled to the boxes' size: areas are in m^2, not [0, 1].
    const double tol = std::max(kRelTol * std::max(ours, reference), kAbsFloor * std::max(area(p.a), area(p.b)));
    ASSERT_NEAR(ours, reference, tol) << describe(p, i);
  }
}

}  // namespace
}  // namespace cooptraj
