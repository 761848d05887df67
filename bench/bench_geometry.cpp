// Geometry and geodesy micro-benchmarks.
//
// Cases (stable names, read by cooptraj_bench_summary; one item = one op):
//   iou_bev_rotated                              one BEV IoU of two overlapping rotated cars
//   iou_bev_rotated__baseline_boost_geometry     the same IoU with Boost.Geometry polygons
//   iou_bev_many_1000                            one iou_bev_many call: 1 box vs 1000 boxes
//   iou_bev_many_1000__baseline_boost_geometry   the same loop with Boost.Geometry, no early-out
//   utm_forward                                  one geodesy::to_utm near 34.07 N, 118.44 W
//
// Inputs are drawn once, before timing, from fixed seeds, so every run and
// both sides of a comparison see the same boxes. The `mean_iou` / `scene_iou_sum`
// counters (computed outside the timed loop) show that a case and its baseline agree.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

// BOOST_GEOMETRY_NO_ROBUSTNESS: the baseline must compute the same IoU.
// Boost 1.74 by default snaps overlay input to an integer grid ("rescale
// policy"), which moves car-sized intersections by ~1e-5 relative (see
// tests/unit/test_oriented_box_vs_boost.cpp); without it the overlay is plain
// double arithmetic and agrees with ours to ~1e-11 (the mean_iou counters match).
// BOOST_ALLOW_DEPRECATED_HEADERS: Boost.Geometry 1.74 includes a header that
// Boost itself marks as deprecated; the notice is not ours to fix.
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#include <boost/geometry.hpp>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace {

using cooptraj::OrientedBox2D;

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;
// Counter-clockwise and closed, matching the corner order of cooptraj::corners.
using BgPolygon = bg::model::polygon<BgPoint, /*ClockWise=*/false, /*Closed=*/true>;
using BgMultiPolygon = bg::model::multi_polygon<BgPolygon>;

constexpr std::uint64_t kPairSeed = 0x10b'b0e5;
constexpr std::uint64_t kSceneSeed = 0x5ce'4e00;
constexpr std::uint64_t kGeoSeed = 0x9e0'de51;

/// Inputs per case; a power of two so the cycling index is a mask.
constexpr std::size_t kSetSize = 1024;
constexpr std::size_t kSetMask = kSetSize - 1;
static_assert((kSetSize & kSetMask) == 0);

/// Boxes in the iou_bev_many scene, and how many of them overlap the query.
constexpr std::size_t kSceneBoxes = 1000;
constexpr std::size_t kSceneOverlapping = 10;
constexpr double kSceneHalfSide = 100.0;  // [m]: the scene is 200 m x 200 m

struct BoxPair {
  OrientedBox2D a;
  OrientedBox2D b;
};

/// A car-sized footprint at (cx, cy) with a random size and heading.
OrientedBox2D random_car(std::mt19937_64& rng, double cx, double cy) {
  std::uniform_real_distribution<double> length_m(3.8, 5.2);
  std::uniform_real_distribution<double> width_m(1.6, 2.1);
  std::uniform_real_distribution<double> yaw_rad(-std::numbers::pi, std::numbers::pi);
  OrientedBox2D box{cx, cy, 0.0, 0.0, 0.0};
  box.length = length_m(rng);
  box.width = width_m(rng);
  box.yaw = yaw_rad(rng);
  return box;
}

/// kSetSize pairs of randomly rotated cars whose footprints overlap.
const std::vector<BoxPair>& overlapping_car_pairs() {
  static const std::vector<BoxPair> pairs = [] {
    std::mt19937_64 rng(kPairSeed);
    std::uniform_real_distribution<double> centre_m(-50.0, 50.0);
    std::uniform_real_distribution<double> offset_m(-2.5, 2.5);
    std::vector<BoxPair> out;
    out.reserve(kSetSize);
    while (out.size() < kSetSize) {
      const double cx = centre_m(rng);
      const double cy = centre_m(rng);
      BoxPair pair{random_car(rng, cx, cy), random_car(rng, cx + offset_m(rng), cy + offset_m(rng))};
      if (cooptraj::intersection_area(pair.a, pair.b) > 0.0) out.push_back(pair);
    }
    return out;
  }();
  return pairs;
}

/// The query car of the iou_bev_many scene, at the scene centre.
OrientedBox2D scene_query() { return OrientedBox2D{0.3, -0.2, 4.6, 1.9, 0.4}; }

/// kSceneBoxes cars spread uniformly over the scene, except that the first
/// kSceneOverlapping are placed next to the query (shuffled in among the rest).
const std::vector<OrientedBox2D>& scene_boxes() {
  static const std::vector<OrientedBox2D> boxes = [] {
    std::mt19937_64 rng(kSceneSeed);
    std::uniform_real_distribution<double> anywhere_m(-kSceneHalfSide, kSceneHalfSide);
    std::uniform_real_distribution<double> near_m(-1.5, 1.5);
    const OrientedBox2D query = scene_query();
    std::vector<OrientedBox2D> out;
    out.reserve(kSceneBoxes);
    while (out.size() < kSceneOverlapping) {
      const OrientedBox2D box = random_car(rng, query.cx + near_m(rng), query.cy + near_m(rng));
      if (cooptraj::intersection_area(query, box) > 0.0) out.push_back(box);
    }
    while (out.size() < kSceneBoxes) out.push_back(random_car(rng, anywhere_m(rng), anywhere_m(rng)));
    std::shuffle(out.begin(), out.end(), rng);
    return out;
  }();
  return boxes;
}

/// kSetSize positions within about 5 km of 34.07 N, 118.44 W (UTM zone 11).
const std::vector<cooptraj::geodesy::GeoPoint>& la_points() {
  static const std::vector<cooptraj::geodesy::GeoPoint> points = [] {
    std::mt19937_64 rng(kGeoSeed);
    std::uniform_real_distribution<double> dlat_deg(-0.05, 0.05);
    std::uniform_real_distribution<double> dlon_deg(-0.05, 0.05);
    std::uniform_real_distribution<double> altitude_m(50.0, 150.0);
    std::vector<cooptraj::geodesy::GeoPoint> out(kSetSize);
    for (auto& p : out) {
      p.latitude_deg = 34.07 + dlat_deg(rng);
      p.longitude_deg = -118.44 + dlon_deg(rng);
      p.altitude_m = altitude_m(rng);
    }
    return out;
  }();
  return points;
}

/// BEV IoU with Boost.Geometry: closed counter-clockwise 4-corner rings,
/// `bg::intersection` into a multi-polygon, `bg::area`. The polygons and the
/// result are reused between calls, so the baseline is charged for the overlay
/// and not for re-allocating its buffers.
class BoostGeometryIou {
 public:
  double operator()(const OrientedBox2D& a, const OrientedBox2D& b) {
    set_ring(a, poly_a_);
    set_ring(b, poly_b_);
    overlap_.clear();
    bg::intersection(poly_a_, poly_b_, overlap_);
    const double intersection = bg::area(overlap_);
    const double union_area = bg::area(poly_a_) + bg::area(poly_b_) - intersection;
    return union_area > 0.0 ? intersection / union_area : 0.0;
  }

 private:
  static void set_ring(const OrientedBox2D& box, BgPolygon& poly) {
    auto& ring = poly.outer();
    ring.clear();
    for (const Eigen::Vector2d& c : cooptraj::corners(box)) ring.emplace_back(c.x(), c.y());
    ring.push_back(ring.front());  // closed: the first corner repeated
  }

  BgPolygon poly_a_;
  BgPolygon poly_b_;
  BgMultiPolygon overlap_;
};

/// Mean IoU over the pair set, for the `mean_iou` counter (not timed).
template <typename IouFn>
double mean_pair_iou(IouFn&& iou) {
  double sum = 0.0;
  for (const BoxPair& p : overlapping_car_pairs()) sum += iou(p.a, p.b);
  return sum / static_cast<double>(kSetSize);
}

void iou_bev_rotated(benchmark::State& state) {
  const std::vector<BoxPair>& pairs = overlapping_car_pairs();
  std::size_t i = 0;
  for (auto _ : state) {
    const BoxPair& p = pairs[i++ & kSetMask];
    benchmark::DoNotOptimize(cooptraj::iou_bev(p.a, p.b));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_iou"] = mean_pair_iou(cooptraj::iou_bev);
}

void iou_bev_rotated_boost(benchmark::State& state) {
  const std::vector<BoxPair>& pairs = overlapping_car_pairs();
  BoostGeometryIou iou;
  std::size_t i = 0;
  for (auto _ : state) {
    const BoxPair& p = pairs[i++ & kSetMask];
    benchmark::DoNotOptimize(iou(p.a, p.b));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_iou"] = mean_pair_iou(iou);
}

/// Sum of the scene IoUs, for the `scene_iou_sum` counter (not timed).
double sum_of(const std::vector<double>& ious) {
  double sum = 0.0;
  for (double v : ious) sum += v;
  return sum;
}

void iou_bev_many_1000(benchmark::State& state) {
  const OrientedBox2D query = scene_query();
  const std::vector<OrientedBox2D>& boxes = scene_boxes();
  for (auto _ : state) {
    std::vector<double> ious = cooptraj::iou_bev_many(query, boxes);
    benchmark::DoNotOptimize(ious.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["scene_iou_sum"] = sum_of(cooptraj::iou_bev_many(query, boxes));
}

/// Boost.Geometry over every box, with no bounding test of our own first.
std::vector<double> boost_iou_many(BoostGeometryIou& iou, const OrientedBox2D& query,
                                   const std::vector<OrientedBox2D>& boxes) {
  std::vector<double> ious;
  ious.reserve(boxes.size());
  for (const OrientedBox2D& box : boxes) ious.push_back(iou(query, box));
  return ious;
}

void iou_bev_many_1000_boost(benchmark::State& state) {
  const OrientedBox2D query = scene_query();
  const std::vector<OrientedBox2D>& boxes = scene_boxes();
  BoostGeometryIou iou;
  for (auto _ : state) {
    std::vector<double> ious = boost_iou_many(iou, query, boxes);
    benchmark::DoNotOptimize(ious.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["scene_iou_sum"] = sum_of(boost_iou_many(iou, query, boxes));
}

void utm_forward(benchmark::State& state) {
  const std::vector<cooptraj::geodesy::GeoPoint>& points = la_points();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cooptraj::geodesy::to_utm(points[i++ & kSetMask]));
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(iou_bev_rotated)->Name("iou_bev_rotated");
BENCHMARK(iou_bev_rotated_boost)->Name("iou_bev_rotated__baseline_boost_geometry");
BENCHMARK(iou_bev_many_1000)->Name("iou_bev_many_1000");
BENCHMARK(iou_bev_many_1000_boost)->Name("iou_bev_many_1000__baseline_boost_geometry");
BENCHMARK(utm_forward)->Name("utm_forward");
