#pragma once
/// @file detector_config.hpp
/// Settings of the LiDAR object detector (point cloud in, 3D boxes out).
/// Every struct is an aggregate with defaults; lengths in metres, angles in
/// radians, all in the LiDAR frame (x forward, y left, z up) unless a field
/// says otherwise. `edge_agent detect --config FILE` reads them from YAML
/// (see config_yaml.hpp).

#include <cstddef>
#include <cstdint>

#include "cooptraj/common/time.hpp"

namespace cooptraj::detection {

/// Region of interest and self-vehicle removal (first stage of the pipeline).
struct RoiConfig {
  double min_range_m = 0.5;    ///< points at or below this horizontal range are dropped [m]
  double max_range_m = 80.0;   ///< points beyond this horizontal range are dropped [m]
  double min_z_m = -10.0;      ///< points below this height in the LiDAR frame are dropped [m]
  double max_z_m = 3.0;        ///< points above this height in the LiDAR frame are dropped [m]
  bool remove_self_vehicle = true;  ///< drop the points inside the self box below
  double self_min_x_m = -2.6;  ///< self-vehicle box, rear end [m] (car roof mount: sensor near the middle)
  double self_max_x_m = 2.4;   ///< self-vehicle box, front end [m]
  double self_min_y_m = -1.1;  ///< self-vehicle box, right side [m]
  double self_max_y_m = 1.1;   ///< self-vehicle box, left side [m]
  double self_min_z_m = -2.2;  ///< self-vehicle box, bottom [m]
  double self_max_z_m = 0.4;   ///< self-vehicle box, top [m]
};

/// Ground segmentation on a polar grid: per sector, a walk outward along the
/// ray that tracks the local ground height and slope cell by cell.
struct GroundConfig {
  double sensor_height_m = 1.9;     ///< sensor above the ground under it [m] (car roof ~1.9, pole RSU ~5)
  std::size_t sector_count = 360;   ///< azimuth sectors of the polar grid (360 = 1 deg each)
  double bin_length_m = 1.0;        ///< radial length of a polar cell [m]
  /// A point up to this far above the local ground is ground [m]. Above the
  /// road's roughness and range noise within a cell (a few cm), below the
  /// lowest body parts of vehicles (sills, bumpers 0.2-0.3 m): on the KITTI
  /// dev frames 0.25 put 2.0 % of the points 0.2 m or more above a labelled
  /// box's bottom into the ground, 0.2 puts 1.0 %.
  double ground_threshold_m = 0.2;
  double max_slope_rad = 0.15;      ///< steepest road slope the ground may follow along a ray [rad]
  double max_step_m = 0.2;          ///< largest height step between ground cells (curbs) [m]
  double obstacle_spread_m = 0.4;   ///< a rising cell with this much z spread holds an object, not ground [m]
  double max_obstacle_height_m = 4.5;  ///< non-ground points higher above the local ground are dropped (canopies) [m]
};

/// Which clustering runs on the non-ground points.
enum class ClusterBackend : std::uint8_t {
  kGrid = 0,           ///< bird's-eye grid, connected components with a range-adaptive radius (fast)
  kPclEuclidean = 1,   ///< pcl::EuclideanClusterExtraction on a k-d tree (reference)
};

/// Obstacle clustering.
struct ClusterConfig {
  ClusterBackend backend = ClusterBackend::kGrid;
  // Grid backend. Two occupied cells are linked when their offset lies in an
  // ellipse around the line of sight: semi-axis d_t(r) across it and d_r(r)
  // along it, each base + per_range * r up to its cap (r: range of the cell).
  // Along the line of sight the gaps inside one object are long (grazing
  // faces, roof scan lines); across it they are short, and neighbours are
  // separated there.
  double cell_size_m = 0.2;                  ///< bird's-eye cell edge [m]
  double base_distance_m = 0.3;              ///< d_t at range 0 [m]
  double distance_per_range = 0.012;         ///< growth of d_t per metre of range [m/m]
  double max_distance_m = 1.2;               ///< cap of d_t [m]
  double radial_base_distance_m = 1.0;       ///< d_r at range 0 [m]
  double radial_distance_per_range = 0.07;   ///< growth of d_r per metre of range [m/m]
  double radial_max_distance_m = 2.0;        ///< cap of d_r [m]
  /// Beyond d_t (in the elongated part of the ellipse) two cells link only
  /// when their highest points differ by at most this: the scan lines of one
  /// roof or the columns of one grazing side face do, a pedestrian beside a
  /// wall does not [m].
  double radial_height_tolerance_m = 0.3;
  double pcl_tolerance_m = 0.5;        ///< PCL backend: fixed Euclidean (3D) tolerance [m]
  /// A cluster too large for any road user of its height (its footprint
  /// longer than a car and too low for a truck, or wider than any vehicle:
  /// a car merged with the wall, hedge or parked car beside it) is clustered
  /// again, on a grid of half the cell (>= 0.1 m) with the link distances
  /// across the line of sight scaled by `split_scale` and those along it by
  /// its square, and its pieces are boxed instead; a piece still too large is
  /// split again, up to `split_levels` times; the finer grids reach 60 m
  /// (beyond, returns are too sparse to separate) [-]; 0 = off. KITTI dev
  /// frames, vehicles: BEV recall 0.57 without, 0.67 with one level (13.5 ms
  /// a frame), 0.71 with two (17.6 ms, over the 15 ms budget of a 10 Hz
  /// HDL-64E on one core, and half the pedestrian precision).
  std::size_t split_levels = 1;
  double split_scale = 0.6;            ///< link distances across the line of sight, split level / level before [-]
  /// A piece of a split cluster (other than a pedestrian or cyclist) is kept
  /// only when its visible footprint is at least this long: a car cut from
  /// the hedge it was parked beside shows a face of its own, while the small
  /// pieces of a split bush, tree or fence would each grow to a car-sized
  /// false box. Shorter pieces, and pieces of truck size (a building's
  /// face), are dropped (counted) [m].
  double split_min_vehicle_length_m = 2.5;
  /// People standing side by side (at a crossing, on a sidewalk) merge into
  /// one cluster as wide as a car's rear and one person deep, which is then
  /// boxed as a car. Such a cluster is cut in two (SideBySide) where, along
  /// its long side, a 0.2 m window holds at most `side_by_side_valley_ratio`
  /// of the returns of each side's fullest window (the gap between two
  /// bodies: an arm or nothing, where a car's rear is as full as at its
  /// sides) and its top lies `side_by_side_head_drop_m` below both sides'
  /// tops (shoulders and arms between two heads; a car's roof is highest in
  /// the middle). A person's size is `box.pedestrian`'s: each side a
  /// pedestrian's height, the cluster one pedestrian's width deep and at most
  /// two pedestrians' length long. The pieces are boxed as the pieces of a
  /// split cluster (kept as pedestrians, dropped when too short for a car).
  bool split_side_by_side = true;
  /// The valley's share: a body's column of returns is full at any range (a
  /// window holds every beam that hits the body), the gap between two bodies
  /// holds a hand's or an arm's few; a solid face's windows differ by the
  /// beam pattern only (well within a factor of 2) [-].
  double side_by_side_valley_ratio = 0.35;
  /// Head and neck stand ~0.3 m above the shoulders, arms hang lower; the
  /// beams quantise tops by ~0.15 m at 20 m on an HDL-64E [m].
  double side_by_side_head_drop_m = 0.25;
  std::size_t min_points = 4;          ///< smaller clusters are dropped (counted) [points]
  std::size_t max_points = 40000;      ///< larger clusters are dropped (counted) [points]
};

/// How the box heading is chosen.
enum class HeadingMethod : std::uint8_t {
  kThreePoint = 0,    ///< paper: min-area rectangle, heading from the three-point heuristic
  kLShape = 1,        ///< search over heading with the closeness criterion (Zhang et al. 2017)
  kMinAreaRect = 2,   ///< the rotating-calipers rectangle as it is
};

/// One object class's plausible and typical footprint for classification and
/// for expanding partial views.
struct ClassSize {
  double min_length_m = 0;  ///< [m]
  double max_length_m = 0;  ///< [m]
  double max_width_m = 0;   ///< [m]
  double min_height_m = 0;  ///< [m]
  double max_height_m = 0;  ///< [m]
  double typical_length_m = 0;  ///< a partial view is expanded to at least this [m]
  double typical_width_m = 0;   ///< [m]
};

/// Box fitting, classification, score and covariance.
struct BoxFitConfig {
  HeadingMethod heading = HeadingMethod::kThreePoint;
  double leg_support_distance_m = 0.2;     ///< three-point: a point this close to a leg supports it [m]
  /// Three-point: a cluster whose returns nearest the sensor form one
  /// straight face (near_face_direction) no wider than a car or van takes its
  /// heading from that face (a rear or front seen from behind or ahead).
  double face_sector_m = 0.1;              ///< azimuth sectors of the nearest returns, wide at the cluster's range [m]
  double face_min_length_m = 1.0;          ///< the face spans at least this [m]
  double face_max_rms_m = 0.08;            ///< the nearest returns lie this close (RMS) to the face's line [m]; 0 = off
  std::size_t face_min_points = 4;         ///< sectors with a return the face needs [-]
  /// The face's direction (±1-2 deg at 45 m) replaces a three-point heading
  /// only when they differ by more than this (modulo 90 deg): the hull's
  /// extremes were then not the face's ends [deg].
  double face_override_deg = 10.0;
  double lshape_angle_step_rad = 0.0175;   ///< L-shape: heading search step (~1 deg) [rad]
  double lshape_min_distance_m = 0.01;     ///< L-shape: closeness floor d0 [m]
  bool expand_partial_views = true;        ///< grow vehicle and pedestrian boxes to typical size away from the sensor
  /// Grow a side only where the LiDAR could not have seen its continuation:
  /// the sensor faces the box head-on (the face hides what is behind it), or a
  /// return of another object lies in front of the continuation or at it. A
  /// side whose continuation lay in free view ends where its points end (measured).
  bool expand_only_if_hidden = true;
  double occlusion_margin_m = 0.5;         ///< a return up to this much behind the continuation hides it too [m]
  double occlusion_sector_deg = 0.2;       ///< azimuth sectors of the occlusion map (~ the LiDAR's resolution) [deg]
  double max_ground_gap_m = 0.6;           ///< extend the box bottom to the local ground when this close [m]
  double max_footprint_m = 25.0;           ///< longer clusters (walls, buildings) are dropped (counted) [m]
  /// A vehicle seen from anywhere shows surfaces at different depths (bumper,
  /// sloping glass, roof, or two faces): a cluster whose bird's-eye points lie
  /// closer than this to a line (their standard deviation across the main
  /// axis) is a wall, fence or building face, and is no car or truck (class
  /// unknown, not grown). KITTI dev frames: every matched vehicle >= 0.18 m [m]; 0 = off.
  double min_vehicle_spread_m = 0.12;
  /// A vehicle's returns lie on smooth panels; vegetation's fill a volume. A
  /// car- or truck-sized cluster whose median local scatter (SurfaceScatter:
  /// the share of the spread within `surface_scatter_radius_m` of a point
  /// that lies off its best plane) exceeds this is a bush, hedge or tree and
  /// no vehicle (class unknown, not grown). A panel with a few cm of range
  /// noise gives ~0.01, a car with its edges and curves 0.02-0.06 (the
  /// matched vehicles of the KITTI dev frames), a filled volume 1/3 [-]; 0 = off.
  double max_vehicle_surface_scatter = 0.08;
  double surface_scatter_radius_m = 0.4;   ///< neighbourhood of the scatter test [m]
  /// A van or truck is a solid box: its returns cover its silhouette. A
  /// car- or truck-sized cluster taller than `tall_vehicle_height_m` (at the
  /// 95th percentile of its points, so a branch over a car does not count)
  /// with fewer returns than this share of what a solid object of its
  /// silhouette gives at the frame's beams (BeamProfile) is a tree, pole,
  /// sign or group of people, no vehicle (class unknown). Windows and a car
  /// in front of the lower half leave a van about half [-]; 0 = off.
  double min_tall_vehicle_fill = 0.3;
  double tall_vehicle_height_m = 1.9;      ///< clusters taller than this take the fill test [m]
  double edge_tolerance_m = 0.2;           ///< fit quality: points within this of the box edge [m]
  // Class sizes (footprint as seen; length >= width).
  // Pedestrians from 1.2 m (a child of seven; a bush, bollard or the lower
  // fragment of a hedge is lower: on the KITTI dev frames 0.9 -> 1.2 m took
  // the pedestrian precision from 0.09 to 0.15 at the same recall).
  // A pedestrian's typical footprint is the KITTI labels' mean (0.84 x 0.66 m;
  // 0.8 x 0.6 m is the usual prior of detectors trained on them): the returns
  // of one side of a body span about half its depth, and its box grows to it.
  ClassSize pedestrian{.min_length_m = 0.0, .max_length_m = 1.2, .max_width_m = 1.0, .min_height_m = 1.2,
                       .max_height_m = 2.2, .typical_length_m = 0.8, .typical_width_m = 0.6};
  ClassSize cyclist{.min_length_m = 1.2, .max_length_m = 2.2, .max_width_m = 0.9, .min_height_m = 1.3,
                    .max_height_m = 2.2, .typical_length_m = 1.8, .typical_width_m = 0.7};
  ClassSize car{.min_length_m = 1.2, .max_length_m = 6.2, .max_width_m = 2.4, .min_height_m = 0.9,
                .max_height_m = 2.2, .typical_length_m = 4.5, .typical_width_m = 1.8};  // cars and SUVs
  /// Vans: cars taller than `car` allows, labelled car. A van is taken only
  /// when its long side is in view (min_length_m is the visible length): a
  /// tall blob seen from one end only is as often a hedge, bush or tree as the
  /// rear of a van, and growing it to a van's length makes a false vehicle.
  ClassSize van{.min_length_m = 3.5, .max_length_m = 6.5, .max_width_m = 2.4, .min_height_m = 0.9,
                .max_height_m = 2.8, .typical_length_m = 5.2, .typical_width_m = 2.0};
  ClassSize truck{.min_length_m = 2.0, .max_length_m = 20.0, .max_width_m = 3.2, .min_height_m = 2.8,
                  .max_height_m = 4.6, .typical_length_m = 10.0, .typical_width_m = 2.5};
  // Score.
  double score_points_scale = 25.0;        ///< points factor 1 - exp(-n / scale) [points]
  double score_half_range_m = 80.0;        ///< range factor 1 / (1 + (r / half)^2) [m]
  double unknown_class_score_factor = 0.5; ///< scale of the score of unknown-class boxes
  // Position covariance: sigma = base + per_range * range, plus half the expansion shift.
  double sigma_base_m = 0.05;              ///< [m]
  double sigma_radial_per_range = 0.002;   ///< radial growth per metre of range [m/m]
  double sigma_tangential_per_range = 0.004;  ///< tangential growth per metre of range [m/m]
  double sigma_z_m = 0.1;                  ///< [m]
};

/// The whole detector.
struct DetectorConfig {
  RoiConfig roi;
  GroundConfig ground;
  ClusterConfig cluster;
  BoxFitConfig box;
  bool keep_unknown = true;  ///< emit boxes whose class is unknown
  /// A box whose footprint lies this much (intersection / its own area) inside
  /// the box of a cluster with more points is a fragment of that object (an
  /// over-segmented vehicle, usually inside the other's partial-view
  /// expansion) and is dropped [-]; 1 = off.
  double max_overlap_of_smaller = 0.5;
  /// A cluster on the rotation seam holds points fired at the start and at
  /// the end of the rotation, which a moving object (even one keeping pace
  /// with the sensor: deskewing moves it by the ego's travel) shows up to a
  /// rotation apart: a smeared box. When the cluster's firing times have a
  /// gap longer than this, only the side with more points is kept [ns]; 0 = off.
  DurationNs seam_gap_ns = 20 * kNsPerMs;
  /// The two sides of an object on the seam often form two clusters: one
  /// fired in the first fifth of the rotation, one in the last, a rotation's
  /// travel apart. Two such boxes whose centres are closer than half the
  /// longer box plus this speed times their capture gap are one object seen
  /// twice; the box of fewer points is dropped [m/s]; 0 = off.
  double seam_twin_speed_mps = 40.0;
  float min_score = 0.0F;    ///< boxes below this score are dropped [0..1]
};

/// Throws cooptraj::ConfigError "detector config: <key>: <problem>" for the first
/// of `problems(config)` (config_yaml.hpp; the Detector constructor calls it).
void validate(const DetectorConfig& config);

}  // namespace cooptraj::detection
