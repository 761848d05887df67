#pragma once
/// @file box_fitting.hpp
/// Box fitting after the paper (Sec. "3D bounding box", after Naujoks and
/// Wuensche 2018): project the cluster onto the ground plane, drop interior
/// points, Graham-scan convex hull, rotating calipers for the minimum-area
/// rectangle, then the three-point heuristic for the heading; height from the
/// z range. An L-shape heading search is the alternative. Partial views of
/// vehicles are expanded to a typical size away from the sensor, along the
/// sides the LiDAR could not see (an OcclusionMap of the cloud says which). Each box gets
/// a class by size and shape, a score and a position covariance.
/// Callable on any cluster (e.g. from a CNN segmentation).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/detection/beam_profile.hpp"
#include "cooptraj/detection/detector_config.hpp"
#include "cooptraj/detection/surface_scatter.hpp"
#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// An oriented rectangle on the ground plane.
struct Rectangle {
  Point2 center;        ///< [m]
  double heading = 0;   ///< direction of the `length` side [rad]
  double length = 0;    ///< extent along `heading` [m]
  double width = 0;     ///< extent across `heading` [m]
  /// length x width [m^2].
  [[nodiscard]] double area() const { return length * width; }
};

/// Drops the points strictly inside the octagon of the eight extreme points
/// (Akl-Toussaint): they cannot be on the hull. Returns the remaining points.
std::vector<Point2> drop_interior_points(std::span<const Point2> points);

/// Convex hull by Graham scan (Andrew's monotone-chain form), counter-clockwise,
/// no collinear points, first point the lowest (then leftmost). 0, 1 or 2
/// points for degenerate input (2: the ends of a collinear set).
std::vector<Point2> convex_hull(std::span<const Point2> points);

/// Minimum-area enclosing rectangle of a convex hull (counter-clockwise, as
/// from `convex_hull`) by rotating calipers; one side lies on a hull edge.
/// For a 2-point hull: the segment (width 0); for 1 point: a point; nullopt for none.
std::optional<Rectangle> min_area_rectangle(std::span<const Point2> hull);

/// Side lengths of the axis-aligned rectangle around `points` [m] (0, 0 for none).
Point2 axis_aligned_extent(std::span<const Point2> points);

/// The three-point heuristic: seen from `sensor`, the hull points of smallest
/// and largest azimuth and the hull point nearest the sensor span the visible
/// L; the leg supported by more of `points` (within `support_distance_m`)
/// gives the heading [rad, in (-pi/2, pi/2]]. A degenerate L (the nearest
/// point on the line between the extremes: one face seen) gives the direction
/// between the two extreme points. The leg's direction is then refined by the
/// principal axis of its supporting points (legs longer than 4 x the support
/// distance), which averages out the range noise of the three hull points.
double three_point_heading(std::span<const Point2> hull, std::span<const Point2> points, Point2 sensor,
                           double support_distance_m);

/// The face of `points` nearest `sensor`, when it is one straight face: the
/// nearest point in each of the narrow azimuth sectors (~`sector_m` wide at
/// the cluster's range) across the cluster, and their principal axis. Its
/// direction [rad, in (-pi/2, pi/2]] when at least `min_sectors` sectors hold a point,
/// they span at least `min_length_m` and lie within `max_rms_m` (RMS) of
/// their line, after dropping up to a quarter of them, the farthest off the
/// line first (stray returns); nullopt otherwise (a corner, too few points). A
/// car's rear or front seen from behind or ahead is such a face even where
/// the roof and the returns through the rear window make its hull a trapezoid.
std::optional<double> near_face_direction(std::span<const Point2> points, Point2 sensor, double sector_m,
                                          double min_length_m, double max_rms_m, std::size_t min_sectors = 4);

/// L-shape fitting: the heading in [0, pi/2) maximising the closeness
/// criterion of Zhang et al. 2017 (points near two perpendicular edges).
double lshape_heading(std::span<const Point2> points, double angle_step_rad, double min_distance_m);

/// The rectangle with sides along `heading` / across it that encloses `points`.
Rectangle enclosing_rectangle(std::span<const Point2> points, double heading);

/// The nearest obstacle returns per azimuth sector, seen from the LiDAR
/// origin: what the hidden part of a partial view could lie behind. Each
/// sector keeps its two nearest returns of different objects, so that an
/// object can be asked about everything but itself.
class OcclusionMap {
 public:
  /// `bin_deg`: sector width [deg] (about the LiDAR's azimuth resolution);
  /// `max_range_m`: beyond it nothing is known (the ROI's range).
  OcclusionMap(double bin_deg, double max_range_m);

  /// Rebuilds from the obstacle points `obstacles` (indices into `cloud`);
  /// `label[i]` is point i's object (cluster index), -1 for none.
  void build(const lidar::PointCloud& cloud, std::span<const std::uint32_t> obstacles,
             std::span<const std::int32_t> label);

  /// Whether the LiDAR could not have seen ground point `p` (LiDAR frame) as
  /// free: beyond the range, or a return of anything but object `self` lies
  /// in front of it or at it (up to `margin_m` behind) in its sector or the
  /// two beside it (another fragment of the same vehicle counts: the side
  /// may go on into it).
  [[nodiscard]] bool hidden(Point2 p, std::int32_t self, double margin_m) const;

 private:
  struct Sector {
    float range[2];
    std::int32_t label[2];
  };
  [[nodiscard]] std::size_t sector_of(double x, double y) const;
  double bin_rad_;
  double max_range_m_;
  std::vector<Sector> sectors_;
};

/// What box fitting says about one cluster (the box plus how it was made).
struct FitResult {
  DetectedBox box;           ///< in the LiDAR frame
  Rectangle visible;         ///< the rectangle around the visible points, before expansion
  bool expanded = false;     ///< grown along hidden sides
  double fit_quality = 0;    ///< fraction of points within edge_tolerance_m of the visible box edge [0..1]
  double surface_scatter = -1;  ///< SurfaceScatter::median of a car- or truck-sized cluster; -1 not measured
  double face_fill = -1;        ///< a tall vehicle-sized cluster's share of its silhouette with returns; -1 not measured
};

/// Fits boxes to clusters (buffers reused).
class BoxFitter {
 public:
  /// Throws cooptraj::ConfigError for non-positive tolerances or steps.
  explicit BoxFitter(const BoxFitConfig& config);

  /// Fits one cluster (indices into `cloud`; the caller checked that they are
  /// valid and finite). `ground_z_m`: the local ground height under the
  /// cluster [m]. Sensor at the LiDAR origin. nullopt for an empty cluster or
  /// one whose footprint exceeds max_footprint_m. With `occlusion` (built
  /// for this cloud; `self`: the cluster's label in it) and
  /// expand_only_if_hidden, a partial view grows only along hidden sides.
  std::optional<FitResult> fit(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                               double ground_z_m, const OcclusionMap* occlusion = nullptr, std::int32_t self = -1);

  /// The returns by elevation of the rotation the clusters to come are from
  /// (kept by the caller); nullptr: unknown, and the fill test of tall vehicles is off.
  void set_beam_profile(const BeamProfile* profile) noexcept { beams_ = profile; }

  /// Class of a box by size and shape: footprint `length` >= `width` and
  /// `height` [m]; `top_extent_ratio`: the extent along the length of the
  /// points in the top third of the height over the whole length [0..1] (a
  /// rider over a bicycle is short, the rear or side of a car is not; the
  /// cyclist class needs it below 0.6).
  [[nodiscard]] ObjectClass classify(double length, double width, double height, double top_extent_ratio = 1.0) const;

 private:
  /// The class and the size entry (car or van for kCar) that the footprint and height fit; nullptr for kUnknown.
  [[nodiscard]] std::pair<ObjectClass, const ClassSize*> class_size(double length, double width, double height,
                                                                    double top_extent_ratio) const;

  BoxFitConfig config_;
  std::vector<Point2> points_;
  std::vector<float> heights_;
  SurfaceScatter scatter_;
  const BeamProfile* beams_ = nullptr;
};

}  // namespace cooptraj::detection
