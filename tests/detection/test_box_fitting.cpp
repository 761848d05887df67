// Box fitting on synthetic clusters as a LiDAR sees them: only the visible
// faces of a box, range noise, seeded; several headings and ranges.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "cooptraj/detection/beam_profile.hpp"
#include "cooptraj/detection/box_fitting.hpp"
#include "cooptraj/detection/surface_scatter.hpp"
#include "synthetic_lidar.hpp"

namespace cooptraj::detection {
namespace {

using testing::heading_error_mod_pi;
using testing::SceneBox;

constexpr double kSensorHeight = 1.9;

/// The box fitting of these ray-cast scenes: their vehicles are boxes, and a
/// box seen end-on is one plane, which BoxFitConfig::min_vehicle_spread_m
/// takes for a wall (tested on its own below): off here.
BoxFitConfig boxes_config() {
  BoxFitConfig c;
  c.min_vehicle_spread_m = 0;
  return c;
}
constexpr double kDeg = std::numbers::pi / 180.0;

/// The points of `box` seen by a VLP-32C (no ground), as one cluster.
struct SeenObject {
  lidar::PointCloud cloud;
  Cluster cluster;
};

SeenObject see(const std::vector<SceneBox>& parts, std::uint32_t seed) {
  SeenObject s;
  const double az = std::atan2(parts[0].center_y_m, parts[0].center_x_m) / kDeg;
  s.cloud = testing::scan(parts, nullptr, testing::vlp32c_pattern(), seed, nullptr, az - 25.0, az + 25.0);
  s.cluster.resize(s.cloud.points.size());
  std::iota(s.cluster.begin(), s.cluster.end(), 0U);
  return s;
}

SeenObject see(const SceneBox& box, std::uint32_t seed) { return see(std::vector<SceneBox>{box}, seed); }

SceneBox car_at(double range, double bearing_deg, double yaw_deg) {
  SceneBox b;
  b.center_x_m = range * std::cos(bearing_deg * kDeg);
  b.center_y_m = range * std::sin(bearing_deg * kDeg);
  b.yaw_rad = yaw_deg * kDeg;
  b.length_m = 4.5;
  b.width_m = 1.8;
  b.height_m = 1.5;
  b.bottom_z_m = -kSensorHeight;
  return b;
}

/// A car as tall as the sensor: its roof is out of sight, so from behind only its rear face shows.
SceneBox tall_car_at(double range, double bearing_deg, double yaw_deg) {
  SceneBox b = car_at(range, bearing_deg, yaw_deg);
  b.height_m = 2.0;
  return b;
}

struct Case {
  HeadingMethod method;
  double range;
  double bearing_deg;
  double yaw_deg;
};

class CarFit : public ::testing::TestWithParam<Case> {};

TEST_P(CarFit, RecoversCentreHeadingAndSizeOfAPartiallySeenCar) {
  const Case c = GetParam();
  const SceneBox truth = car_at(c.range, c.bearing_deg, c.yaw_deg);
  const SeenObject seen = see(truth, 42);
  ASSERT_GT(seen.cluster.size(), 10U);
  BoxFitConfig config = boxes_config();
  config.heading = c.method;
  BoxFitter fitter(config);
  const auto fit = fitter.fit(seen.cloud, seen.cluster, -kSensorHeight);
  ASSERT_TRUE(fit.has_value());
  const auto& b = fit->box;
  EXPECT_EQ(b.class_label, ObjectClass::kCar);
  EXPECT_LT(heading_error_mod_pi(b.yaw, truth.yaw_rad), 6.0 * kDeg) << "yaw " << b.yaw / kDeg << " deg";
  EXPECT_LT(std::hypot(b.center_x - truth.center_x_m, b.center_y - truth.center_y_m), 0.5)
      << "centre " << b.center_x << ", " << b.center_y;
  EXPECT_NEAR(b.length, 4.5, 0.5);
  EXPECT_NEAR(b.width, 1.8, 0.35);
  EXPECT_NEAR(b.height, 1.5, 0.2);
  EXPECT_NEAR(b.center_z, -kSensorHeight + 0.75, 0.15);
  EXPECT_GT(b.score, 0.0F);
  EXPECT_LE(b.score, 1.0F);
  EXPECT_EQ(b.point_count, seen.cluster.size());
}

INSTANTIATE_TEST_SUITE_P(
    HeadingsAndRanges, CarFit,
    ::testing::Values(Case{HeadingMethod::kThreePoint, 10, 20, 0}, Case{HeadingMethod::kThreePoint, 10, 20, 30},
                      Case{HeadingMethod::kThreePoint, 12, -35, 60}, Case{HeadingMethod::kThreePoint, 15, 45, 45},
                      Case{HeadingMethod::kThreePoint, 20, -10, 120}, Case{HeadingMethod::kThreePoint, 25, 70, 90},
                      Case{HeadingMethod::kThreePoint, 30, 30, 150}, Case{HeadingMethod::kThreePoint, 8, 135, 20},
                      Case{HeadingMethod::kLShape, 10, 20, 30}, Case{HeadingMethod::kLShape, 15, 45, 45},
                      Case{HeadingMethod::kLShape, 20, -10, 120}, Case{HeadingMethod::kLShape, 30, 30, 150}));

TEST(BoxFitting, ExpandsACarSeenOnlyFromBehindAwayFromTheSensor) {
  // A car straight ahead, heading along x: only its rear face is visible.
  const SceneBox truth = tall_car_at(15.0, 0.0, 0.0);
  const SeenObject seen = see(truth, 7);
  double min_x = 1e9;
  double max_x = -1e9;
  for (const auto& p : seen.cloud.points) {
    min_x = std::min(min_x, static_cast<double>(p.x_m));
    max_x = std::max(max_x, static_cast<double>(p.x_m));
  }
  ASSERT_LT(max_x - min_x, 0.3) << "only the rear face should be seen";
  BoxFitter fitter(boxes_config());
  const auto fit = fitter.fit(seen.cloud, seen.cluster, -kSensorHeight);
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->expanded);
  EXPECT_EQ(fit->box.class_label, ObjectClass::kCar);
  EXPECT_NEAR(fit->box.length, 4.5, 0.3);
  EXPECT_LT(heading_error_mod_pi(fit->box.yaw, 0.0), 3.0 * kDeg);
  // Grown away from the sensor: the centre lies behind the visible face, not on it.
  EXPECT_NEAR(fit->box.center_x, truth.center_x_m, 0.3);
  EXPECT_GT(fit->box.center_x, min_x + 1.8);
  // The box says what its returns spanned: the face, not the car's length.
  EXPECT_NEAR(fit->box.visible_length, max_x - min_x, 1e-3);
  EXPECT_NEAR(fit->box.visible_width, fit->box.width, 1e-3) << "the face was seen whole";
}

TEST(BoxFitting, WithoutExpansionTheBoxHugsTheVisiblePoints) {
  const SceneBox truth = tall_car_at(15.0, 0.0, 0.0);
  const SeenObject seen = see(truth, 7);
  BoxFitConfig config = boxes_config();
  config.expand_partial_views = false;
  BoxFitter fitter(config);
  const auto fit = fitter.fit(seen.cloud, seen.cluster, -kSensorHeight);
  ASSERT_TRUE(fit.has_value());
  EXPECT_FALSE(fit->expanded);
  EXPECT_LT(fit->box.width, 0.4);
  EXPECT_FLOAT_EQ(fit->box.visible_length, static_cast<float>(fit->box.length));
  EXPECT_FLOAT_EQ(fit->box.visible_width, static_cast<float>(fit->box.width));
}

TEST(BoxFitting, CovarianceGrowsWithRangeAndWithPartialViews) {
  BoxFitter fitter(boxes_config());
  auto trace = [](const DetectedBox& b) { return b.position_covariance[0] + b.position_covariance[4]; };
  const auto near = fitter.fit(see(car_at(10, 20, 30), 1).cloud, see(car_at(10, 20, 30), 1).cluster, -kSensorHeight);
  const SeenObject far_seen = see(car_at(40, 20, 30), 1);
  const auto far = fitter.fit(far_seen.cloud, far_seen.cluster, -kSensorHeight);
  ASSERT_TRUE(near && far);
  EXPECT_GT(trace(far->box), trace(near->box));
  // Symmetric, positive semi-definite.
  const auto& c = far->box.position_covariance;
  EXPECT_DOUBLE_EQ(c[1], c[3]);
  EXPECT_GE(c[0] * c[4] - c[1] * c[3], 0.0);
  EXPECT_GT(c[8], 0.0);
  // Rear view only (length expanded by 2.6 m) > side view only (width expanded by 1.7 m) > no expansion.
  const SeenObject rear = see(tall_car_at(15, 0, 0), 2);
  const SeenObject side = see(tall_car_at(15, 0, 90), 2);
  const auto fr = fitter.fit(rear.cloud, rear.cluster, -kSensorHeight);
  const auto fs = fitter.fit(side.cloud, side.cluster, -kSensorHeight);
  BoxFitConfig hug = boxes_config();
  hug.expand_partial_views = false;
  const auto fh = BoxFitter(hug).fit(side.cloud, side.cluster, -kSensorHeight);
  ASSERT_TRUE(fr && fs && fh);
  EXPECT_TRUE(fr->expanded && fs->expanded);
  EXPECT_GT(trace(fr->box), 1.5 * trace(fs->box));
  EXPECT_GT(trace(fs->box), 3.0 * trace(fh->box));
  // Score falls with range.
  EXPECT_GT(near->box.score, far->box.score);
}

TEST(BoxFitting, ClassifiesPedestrianCyclistTruckAndPoleBySize) {
  BoxFitter fitter(boxes_config());
  SceneBox ped{8.0, 1.0, 0.5, 0.45, 1.75, 0.3, -kSensorHeight};
  SceneBox truck{18.0, -6.0, 10.0, 2.5, 3.4, 0.2, -kSensorHeight};
  SceneBox pole{6.0, 3.0, 0.3, 0.3, 4.0, 0.0, -kSensorHeight};
  SceneBox bush{6.0, -3.0, 1.5, 1.0, 0.5, 0.0, -kSensorHeight};
  // A cyclist seen from the side: the bicycle (1.8 m long, up to 1 m) and the rider above its middle.
  SceneBox bicycle{10.0, 3.0, 1.8, 0.1, 1.0, 0.0, -kSensorHeight};
  SceneBox rider{10.0, 3.0, 0.5, 0.4, 0.8, 0.0, -kSensorHeight + 1.0};
  // A van seen from behind: as wide as a cyclist is long, but a full face.
  SceneBox van = tall_car_at(15.0, 0.0, 0.0);
  const std::pair<std::vector<SceneBox>, ObjectClass> cases[] = {{{ped}, ObjectClass::kPedestrian},
                                                                 {{truck}, ObjectClass::kTruck},
                                                                 {{pole}, ObjectClass::kUnknown},
                                                                 {{bush}, ObjectClass::kUnknown},
                                                                 {{bicycle, rider}, ObjectClass::kCyclist},
                                                                 {{van}, ObjectClass::kCar}};
  for (const auto& [parts, cls] : cases) {
    const SeenObject s = see(parts, 3);
    const auto fit = fitter.fit(s.cloud, s.cluster, -kSensorHeight);
    ASSERT_TRUE(fit.has_value());
    const auto& box = parts[0];
    EXPECT_EQ(fit->box.class_label, cls) << "object " << box.length_m << " x " << box.width_m << " x " << box.height_m
                                         << " fitted " << fit->box.length << " x " << fit->box.width << " x "
                                         << fit->box.height;
  }
}

// A bicycle whose rider's head fell between two beams, seen from behind and a little aside: a thin footprint
// along the line of sight (its side face) whose top third is as long as the bicycle. No car's face lies that
// way (a car's rear lies across the view, and no car is 0.6 m wide), so it is a cyclist, where the top-third
// test alone made it a car. The same footprint across the view stays a car (a car's rear face).
TEST(BoxFitting, AThinFootprintAlongTheLineOfSightIsACyclistNotACar) {
  BoxFitter fitter(boxes_config());
  for (const double bearing : {0.0, 20.0, -35.0}) {
    const double r = 12.0;
    SceneBox bicycle{r * std::cos(bearing * kDeg), r * std::sin(bearing * kDeg), 1.8, 0.6, 1.45,
                     (bearing + 30.0) * kDeg, -kSensorHeight};
    const SeenObject s = see(bicycle, 5);
    const auto fit = fitter.fit(s.cloud, s.cluster, -kSensorHeight);
    ASSERT_TRUE(fit.has_value());
    EXPECT_EQ(fit->box.class_label, ObjectClass::kCyclist) << "bearing " << bearing << ": fitted " << fit->box.length
                                                           << " x " << fit->box.width << " x " << fit->box.height;
    SceneBox across = bicycle;
    across.yaw_rad = (bearing + 90.0) * kDeg;
    const SeenObject c = see(across, 5);
    const auto car = fitter.fit(c.cloud, c.cluster, -kSensorHeight);
    ASSERT_TRUE(car.has_value());
    EXPECT_EQ(car->box.class_label, ObjectClass::kCar) << "bearing " << bearing;
  }
}

TEST(BoxFitting, AFlatFaceIsAWallNotAVehicle) {
  // A wall 3 m long and 1.5 m high seen obliquely: car-sized, but one plane.
  // A car's rear with its bumper and sloping window (three boxes at different
  // depths) is no plane.
  SceneBox wall{14.0, -4.0, 3.0, 0.05, 1.5, 0.4, -kSensorHeight};
  SceneBox bumper{15.0, 0.0, 0.3, 1.8, 0.6, 0.0, -kSensorHeight + 0.2};
  SceneBox trunk{15.5, 0.0, 0.6, 1.7, 0.5, 0.0, -kSensorHeight + 0.6};
  SceneBox window{16.3, 0.0, 0.8, 1.4, 0.4, 0.0, -kSensorHeight + 1.0};
  BoxFitter rule(BoxFitConfig{});
  BoxFitter off(boxes_config());
  const SeenObject w = see({wall}, 5);
  const auto wall_fit = rule.fit(w.cloud, w.cluster, -kSensorHeight);
  ASSERT_TRUE(wall_fit.has_value());
  EXPECT_EQ(wall_fit->box.class_label, ObjectClass::kUnknown);
  EXPECT_FALSE(wall_fit->expanded);
  const auto wall_off = off.fit(w.cloud, w.cluster, -kSensorHeight);
  ASSERT_TRUE(wall_off.has_value());
  EXPECT_EQ(wall_off->box.class_label, ObjectClass::kCar);  // what the rule prevents
  const SeenObject r = see({bumper, trunk, window}, 5);
  const auto rear = rule.fit(r.cloud, r.cluster, -kSensorHeight);
  ASSERT_TRUE(rear.has_value());
  EXPECT_EQ(rear->box.class_label, ObjectClass::kCar);
}

/// Returns filling the near 0.8 m of a car-sized volume, as a bush or hedge
/// gives them: leaves at every depth (seeded).
SeenObject bush_at(double x, double y, std::uint32_t seed) {
  SeenObject s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along(-2.2, 2.2), depth(0.0, 0.8), up(0.2, 1.6);
  for (int k = 0; k < 600; ++k) {
    lidar::LidarPoint p;
    p.x_m = static_cast<float>(x + depth(rng));
    p.y_m = static_cast<float>(y + along(rng));
    p.z_m = static_cast<float>(-kSensorHeight + up(rng));
    s.cloud.points.push_back(p);
  }
  s.cluster.resize(s.cloud.points.size());
  std::iota(s.cluster.begin(), s.cluster.end(), 0U);
  return s;
}

TEST(SurfaceScatter, LowOnPanelsHighInAVolumeUnknownWhenTooSparse) {
  SurfaceScatter scatter;
  const SeenObject car = see(car_at(15.0, 10.0, 30.0), 3);
  const double on_car = scatter.median(car.cloud, car.cluster, 0.4);
  EXPECT_GE(on_car, 0.0);
  EXPECT_LT(on_car, 0.04);  // two faces and a roof with 2 cm range noise
  const SeenObject bush = bush_at(15.0, 0.0, 3);
  EXPECT_GT(scatter.median(bush.cloud, bush.cluster, 0.4), 0.12);
  // Points 2 m apart have no neighbours: nothing to tell.
  lidar::PointCloud sparse;
  for (int k = 0; k < 20; ++k) sparse.points.push_back({.x_m = 10.0F + 2.0F * static_cast<float>(k)});
  Cluster all(sparse.points.size());
  std::iota(all.begin(), all.end(), 0U);
  EXPECT_EQ(scatter.median(sparse, all, 0.4), -1.0);
  EXPECT_EQ(scatter.median(sparse, Cluster{}, 0.4), -1.0);
}

TEST(BoxFitting, ABushOfACarsSizeIsNoVehicle) {
  const SeenObject bush = bush_at(15.0, 0.0, 9);
  BoxFitter rule(boxes_config());
  const auto fit = rule.fit(bush.cloud, bush.cluster, -kSensorHeight);
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->box.class_label, ObjectClass::kUnknown);
  EXPECT_GT(fit->surface_scatter, BoxFitConfig{}.max_vehicle_surface_scatter);
  EXPECT_FALSE(fit->expanded);
  BoxFitConfig off = boxes_config();
  off.max_vehicle_surface_scatter = 0;
  const auto off_fit = BoxFitter(off).fit(bush.cloud, bush.cluster, -kSensorHeight);
  ASSERT_TRUE(off_fit.has_value());
  EXPECT_EQ(off_fit->box.class_label, ObjectClass::kCar);  // what the rule prevents
  EXPECT_EQ(off_fit->surface_scatter, -1.0);
  // A car at the same place and range keeps its class.
  const SeenObject car = see(car_at(15.0, 0.0, 20.0), 9);
  const auto car_fit = rule.fit(car.cloud, car.cluster, -kSensorHeight);
  ASSERT_TRUE(car_fit.has_value());
  EXPECT_EQ(car_fit->box.class_label, ObjectClass::kCar);
  EXPECT_GE(car_fit->surface_scatter, 0.0);
}

/// A VLP-32C rotation (the synthetic scans' pattern) in which every beam returns from `range` [m].
lidar::PointCloud full_rotation(double range) {
  lidar::PointCloud cloud;
  const auto pattern = testing::vlp32c_pattern();
  for (double az = 0; az < 360.0; az += pattern.azimuth_step_deg) {
    for (const double el : pattern.elevations_deg) {
      cloud.points.push_back({.x_m = static_cast<float>(range * std::cos(el * kDeg) * std::cos(az * kDeg)),
                              .y_m = static_cast<float>(range * std::cos(el * kDeg) * std::sin(az * kDeg)),
                              .z_m = static_cast<float>(range * std::sin(el * kDeg))});
    }
  }
  return cloud;
}

TEST(BeamProfile, ASolidBandReturnsItsBeamsAtEveryAzimuthStep) {
  BeamProfile beams;
  EXPECT_EQ(beams.solid_returns(0.1, -0.1, 0.1), 0.0);  // nothing built
  beams.build(full_rotation(20.0));
  const auto pattern = testing::vlp32c_pattern();
  // 1 rad of azimuth from -2.1 to +2.1 deg: the 12 beams -2.0 ... +1.667 deg.
  const double lo = std::tan(-2.1 * kDeg), hi = std::tan(2.1 * kDeg);
  const double steps = 1.0 / (pattern.azimuth_step_deg * kDeg);
  EXPECT_NEAR(beams.solid_returns(1.0, lo, hi), 12.0 * steps, 0.02 * 12.0 * steps);
  EXPECT_EQ(beams.solid_returns(0.0, lo, hi), 0.0);
  EXPECT_EQ(beams.solid_returns(1.0, hi, lo), 0.0);
  beams.build(lidar::PointCloud{});
  EXPECT_EQ(beams.solid_returns(1.0, lo, hi), 0.0);
}

TEST(BoxFitting, ATallClusterThatCoversLittleOfItsSilhouetteIsNoVanOrTruck) {
  // A van 5.2 x 2.0 x 2.5 m seen from the side at 15 m: solid, every beam returns.
  SceneBox van_box = car_at(15.0, 20.0, 80.0);
  van_box.length_m = 5.2;
  van_box.width_m = 2.0;
  van_box.height_m = 2.5;
  const SeenObject van = see(van_box, 3);
  BeamProfile beams;
  beams.build(full_rotation(30.0));
  BoxFitter fitter(boxes_config());
  fitter.set_beam_profile(&beams);
  const auto solid = fitter.fit(van.cloud, van.cluster, -kSensorHeight);
  ASSERT_TRUE(solid.has_value());
  EXPECT_EQ(solid->box.class_label, ObjectClass::kCar);  // a van is labelled car
  EXPECT_GT(solid->face_fill, 0.7);
  // The same outline with a fifth of the returns: branches and gaps.
  SeenObject sparse = van;
  sparse.cluster.clear();
  for (std::uint32_t i = 0; i < van.cloud.points.size(); i += 5) sparse.cluster.push_back(i);
  const auto tree = fitter.fit(sparse.cloud, sparse.cluster, -kSensorHeight);
  ASSERT_TRUE(tree.has_value());
  EXPECT_EQ(tree->box.class_label, ObjectClass::kUnknown);
  EXPECT_LT(tree->face_fill, BoxFitConfig{}.min_tall_vehicle_fill);
  // Without a beam profile the test is off; a car-height cluster never takes it.
  BoxFitter no_profile(boxes_config());
  const auto untested = no_profile.fit(sparse.cloud, sparse.cluster, -kSensorHeight);
  ASSERT_TRUE(untested.has_value());
  EXPECT_EQ(untested->box.class_label, ObjectClass::kCar);
  EXPECT_EQ(untested->face_fill, -1.0);
  const SeenObject car = see(car_at(15.0, 20.0, 80.0), 3);
  const auto low = fitter.fit(car.cloud, car.cluster, -kSensorHeight);
  ASSERT_TRUE(low.has_value());
  EXPECT_EQ(low->face_fill, -1.0);
}

TEST(BoxFitting, ARearViewWithTheRoofBehindItIsGrownAwayFromTheSensor) {
  // A car 20 m ahead seen from behind: the rear (bumper, trunk, window) and
  // the roof up to 1.6 m behind it make a square footprint, 1.8 x 1.6 m. Its
  // straight rear nearest the sensor says which way the length runs.
  SceneBox bumper{20.0, 0.0, 0.3, 1.8, 0.6, 0.0, -kSensorHeight + 0.2};
  SceneBox trunk{20.5, 0.0, 0.6, 1.7, 0.4, 0.0, -kSensorHeight + 0.6};
  SceneBox window{21.0, 0.0, 0.5, 1.4, 0.4, 0.0, -kSensorHeight + 1.0};
  SceneBox roof{21.3, 0.0, 0.6, 1.3, 0.1, 0.0, -kSensorHeight + 1.4};
  const SeenObject rear = see({bumper, trunk, window, roof}, 7);
  const auto fit = BoxFitter(boxes_config()).fit(rear.cloud, rear.cluster, -kSensorHeight);
  ASSERT_TRUE(fit.has_value());
  ASSERT_EQ(fit->box.class_label, ObjectClass::kCar);
  EXPECT_LT(heading_error_mod_pi(fit->box.yaw, 0.0), 5.0 * kDeg);
  EXPECT_GT(fit->box.length, 4.0);
  EXPECT_GT(fit->box.center_x, 21.0);  // grown away from the sensor
  // Without the near-face rule the length ran across the road.
  BoxFitConfig no_face = boxes_config();
  no_face.face_max_rms_m = 0;
  const auto old = BoxFitter(no_face).fit(rear.cloud, rear.cluster, -kSensorHeight);
  ASSERT_TRUE(old.has_value());
  EXPECT_GT(heading_error_mod_pi(old->box.yaw, 0.0), 45.0 * kDeg);
}

TEST(BoxFitting, TinyAndOversizedClustersAreHandled) {
  BoxFitter fitter(boxes_config());
  lidar::PointCloud cloud;
  cloud.points.resize(2);
  cloud.points[0].x_m = 5.0F;
  cloud.points[1].x_m = 5.1F;
  EXPECT_FALSE(fitter.fit(cloud, {}, -1.9).has_value());
  const std::vector<std::uint32_t> one{0};
  const auto single = fitter.fit(cloud, one, -1.9);
  ASSERT_TRUE(single.has_value());
  EXPECT_TRUE(std::isfinite(single->box.center_x));
  const std::vector<std::uint32_t> two{0, 1};
  const auto pair = fitter.fit(cloud, two, -1.9);
  ASSERT_TRUE(pair.has_value());
  EXPECT_TRUE(std::isfinite(pair->box.yaw));
  // A 40 m wall: over max_footprint_m.
  SceneBox wall{20.0, 8.0, 40.0, 0.3, 3.0, 0.0, -kSensorHeight};
  lidar::PointCloud wc = testing::scan({wall}, nullptr, testing::vlp32c_pattern(), 1, nullptr, -10, 90);
  Cluster all(wc.points.size());
  std::iota(all.begin(), all.end(), 0U);
  EXPECT_FALSE(fitter.fit(wc, all, -kSensorHeight).has_value());
}

/// A truck 8 m long (shorter than the class's typical 10 m) ahead and to the
/// left, heading along x: its rear face and its right side are in view.
SceneBox truck_at(double x, double y) {
  SceneBox b;
  b.center_x_m = x;
  b.center_y_m = y;
  b.yaw_rad = 0;
  b.length_m = 8.0;
  b.width_m = 2.5;
  b.height_m = 3.5;
  b.bottom_z_m = -kSensorHeight;
  return b;
}

struct Scene {
  lidar::PointCloud cloud;
  Cluster first;  ///< the points of the first box
  std::vector<std::uint32_t> obstacles;
  std::vector<std::int32_t> labels;
};

Scene scene_of(const std::vector<SceneBox>& boxes) {
  Scene s;
  testing::ScanTruth truth;
  s.cloud = testing::scan(boxes, nullptr, testing::vlp32c_pattern(), 5, &truth, -30.0, 60.0);
  for (std::uint32_t i = 0; i < s.cloud.points.size(); ++i) {
    s.obstacles.push_back(i);
    s.labels.push_back(truth.object[i]);
    if (truth.object[i] == 0) s.first.push_back(i);
  }
  return s;
}

/// Fits the scene's first box with an occlusion map of the whole scene.
std::optional<FitResult> fit_first(const Scene& s, const BoxFitConfig& config = boxes_config()) {
  OcclusionMap map(0.2, 120.0);
  map.build(s.cloud, s.obstacles, s.labels);
  return BoxFitter(config).fit(s.cloud, s.first, -kSensorHeight, &map, 0);
}

TEST(OcclusionMap, APointIsHiddenBehindANearerReturnOfAnotherObject) {
  lidar::PointCloud cloud;
  auto add = [&](float x, float y) {
    lidar::LidarPoint p;
    p.x_m = x;
    p.y_m = y;
    cloud.points.push_back(p);
  };
  add(10, 0);   // object 0
  add(20, 10);  // object 1
  OcclusionMap map(0.2, 100.0);
  map.build(cloud, std::vector<std::uint32_t>{0, 1}, std::vector<std::int32_t>{0, 1});
  EXPECT_TRUE(map.hidden({30, 0}, 1, 0.5)) << "behind object 0";
  EXPECT_FALSE(map.hidden({30, 0}, 0, 0.5)) << "an object does not hide itself";
  EXPECT_TRUE(map.hidden({9.7, 0}, 1, 0.5)) << "something right there (within the margin)";
  EXPECT_FALSE(map.hidden({9.0, 0}, 1, 0.5)) << "in front of object 0";
  EXPECT_FALSE(map.hidden({0, 30}, 1, 0.5)) << "free sector";
  EXPECT_TRUE(map.hidden({0, 120}, 1, 0.5)) << "beyond the range nothing is known";
}

TEST(BoxFitting, ASideInFreeViewIsMeasuredNotGrown) {
  const Scene s = scene_of({truck_at(20.0, 5.0)});
  ASSERT_GT(s.first.size(), 50U);
  const auto fit = fit_first(s);
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->box.class_label, ObjectClass::kTruck);
  EXPECT_NEAR(fit->box.length, 8.0, 0.3) << "its front end was in free view";
  EXPECT_NEAR(fit->box.center_x, 20.0, 0.3);
  // Without the map the side is grown to the class's typical length.
  const auto blind = BoxFitter(boxes_config()).fit(s.cloud, s.first, -kSensorHeight);
  ASSERT_TRUE(blind.has_value());
  EXPECT_NEAR(blind->box.length, 10.0, 0.1);
  BoxFitConfig always = boxes_config();
  always.expand_only_if_hidden = false;
  EXPECT_NEAR(fit_first(s, always)->box.length, 10.0, 0.1);
}

TEST(BoxFitting, ASideWhoseContinuationIsHiddenIsGrown) {
  // A post between the sensor and the truck's front half hides where the side goes on.
  SceneBox post;
  post.center_x_m = 15.0;
  post.center_y_m = 2.2;
  post.length_m = post.width_m = 0.6;
  post.height_m = 4.0;
  post.bottom_z_m = -kSensorHeight;
  const auto fit = fit_first(scene_of({truck_at(20.0, 5.0), post}));
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->expanded);
  EXPECT_NEAR(fit->box.length, 10.0, 0.1);
}

TEST(BoxFitting, AFaceSeenHeadOnIsGrownEvenInFreeView) {
  // Straight ahead only the rear face shows: what lies behind it is hidden by the face itself.
  const auto fit = fit_first(scene_of({tall_car_at(15.0, 0.0, 0.0)}));
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->expanded);
  EXPECT_NEAR(fit->box.length, 4.5, 0.3);
}

}  // namespace
}  // namespace cooptraj::detection
