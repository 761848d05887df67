#pragma once
/// @file freeway.hpp
/// An analytic freeway and its Lanelet2 map: the simulator's road and the
/// ground truth of the world model's accuracy tests.
///
/// The road's reference line is its LEFT edge (left boundary of lane 1):
/// a straight of `straight_in_m`, a circular arc of radius `curve_radius_m`
/// turning by `curve_angle_rad` (> 0 = left turn), and a straight of
/// `straight_out_m`. u is arc length along the reference line; lateral
/// offsets are measured to the right of it. Lane k (1 = leftmost) has its
/// centre at offset (k - 0.5) * lane_width_m.
///
/// The optional on-ramp lies on the first straight, on the right:
///  - entry: a straight lane of `ramp_entry_length_m` meeting the road at
///    u = ramp_merge_start_m at `ramp_angle_rad`; its bounds end at the
///    acceleration lane's start points (one lanelet, total lanes 1);
///  - acceleration lane: lane `lanes + 1`, from ramp_merge_start_m for
///    acceleration_length_m, sharing its left bound with the right bound of the
///    rightmost main lane (lane change allowed);
///  - taper: `taper_length_m` on which the right bound closes linearly onto
///    the left one (zero width at the end, no successor).
/// Lanelets are cut at every geometry change and at most `lanelet_length_m`
/// long; bounds are sampled every `sample_spacing_m` (2 m on an 800 m arc is
/// 0.6 mm of chord sagitta).

#include <cstdint>
#include <vector>

#include "cooptraj/worldmodel/lanelet_map.hpp"

namespace cooptraj::sim {

using worldmodel::Id;
using worldmodel::kInvalidId;
using worldmodel::LaneletMap;

/// Parameters of the analytic freeway (map frame: x east, y north).
struct FreewaySpec {
  int lanes = 3;                    ///< main lanes, >= 1
  double lane_width_m = 3.7;        ///< [m]
  double straight_in_m = 700;       ///< first straight [m]
  double curve_radius_m = 800;      ///< [m], > 0
  double curve_angle_rad = 0.5;     ///< signed turn of the arc, > 0 left [rad]; 0 = no arc
  double straight_out_m = 500;      ///< last straight [m]
  double start_x_m = 0;             ///< start of the reference line, map frame [m]
  double start_y_m = 0;             ///< [m]
  double start_heading_rad = 0;     ///< map yaw of the road at the start [rad]
  double lanelet_length_m = 100;    ///< longest lanelet along the reference line [m]
  double sample_spacing_m = 2.0;    ///< bound vertex spacing along the reference line [m]
  bool on_ramp = true;              ///< build the on-ramp
  double ramp_entry_length_m = 150; ///< [m]
  double ramp_angle_rad = 0.05;     ///< angle between ramp entry and road [rad], in [0, 0.5]
  double ramp_merge_start_m = 200;  ///< u where the acceleration lane begins [m]
  double acceleration_length_m = 200;  ///< [m]
  double taper_length_m = 80;       ///< [m]
  bool write_centerlines = false;   ///< give every lanelet an explicit centerline way
  double elevation_m = 0;           ///< z of every point [m]
  Id first_id = 1000;               ///< ids are assigned from here upwards
};

/// What a generated lanelet is.
struct FreewayLanelet {
  enum class Part { kMain, kRampEntry, kAcceleration, kTaper };
  Id id = kInvalidId;
  Part part = Part::kMain;
  int lane = 1;          ///< 1..lanes for main lanes, lanes + 1 for the ramp lane
  double u_start_m = 0;  ///< reference-line range [m] (entry: of its join point)
  double u_end_m = 0;
};

/// A generated map and what each of its lanelets is.
struct FreewayMap {
  LaneletMap map;  ///< frame empty: write_osm takes one
  std::vector<FreewayLanelet> lanelets;
};

/// A pose on the analytic road.
struct FreewayPose {
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;  ///< map yaw of the road direction [rad]
};

/// The analytic geometry of a FreewaySpec (ground truth).
class FreewayGeometry {
 public:
  /// @throws cooptraj::ConfigError for an inconsistent spec (e.g. the ramp
  ///   not on the first straight, non-positive sizes).
  explicit FreewayGeometry(const FreewaySpec& spec);
  [[nodiscard]] const FreewaySpec& spec() const noexcept { return spec_; }
  /// Length of the reference line [m].
  [[nodiscard]] double length_m() const;
  /// Point at reference arc length u (clamped to the road), `offset_right_m` right of the left edge.
  [[nodiscard]] FreewayPose at(double u_m, double offset_right_m) const;
  /// Arc length along the line at constant offset `offset_right_m`, from u = 0 to u [m].
  [[nodiscard]] double offset_arc_length_m(double u_m, double offset_right_m) const;
  /// Centre offset of lane k (k = lanes + 1: the acceleration lane) [m].
  [[nodiscard]] double lane_centre_offset_m(int lane) const;
  /// Ramp lane: centre point at a distance along its chain (entry, acceleration, taper) [m].
  [[nodiscard]] FreewayPose ramp_centre(double s_m) const;
  /// Length of the ramp chain's centre (entry + acceleration + taper) [m].
  [[nodiscard]] double ramp_length_m() const;
  /// Length of the ramp entry's centre [m].
  [[nodiscard]] double ramp_entry_length_m() const;

 private:
  FreewaySpec spec_;
};

/// Builds the freeway's lanelet map (see file comment).
/// @throws cooptraj::ConfigError as FreewayGeometry.
[[nodiscard]] FreewayMap make_freeway_map(const FreewaySpec& spec);

}  // namespace cooptraj::sim
