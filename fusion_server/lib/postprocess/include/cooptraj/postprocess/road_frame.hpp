#pragma once
/// @file road_frame.hpp
/// The seam between post-processing and the world model: map-frame pose in,
/// Frenet coordinates and lane out. The Lanelet2 world model implements it in
/// the app layer (fusion_server/app/road_frame_loader.hpp); tests and the
/// synthetic ground truth use `ConstantCurvatureRoad`.

#include <cstdint>
#include <optional>

namespace cooptraj::postprocess {

/// A map-frame point expressed in road coordinates.
struct FrenetSample {
  double s_m = 0;              ///< downtrack along the reference line [m]
  double d_m = 0;              ///< crosstrack, positive to the right of the reference line [m]
  double road_heading_rad = 0; ///< map-frame heading of the reference line at s (CCW from east) [rad]
  std::int64_t lanelet_id = 0; ///< Lanelet2 id of the lanelet holding the point
  std::int32_t lane_id = 0;    ///< 1 = leftmost lane in the driving direction
  std::int32_t total_lanes = 0;  ///< lanes at the point
};

/// Map frame -> Frenet frame of a road.
class RoadFrame {
 public:
  virtual ~RoadFrame();
  /// The point (x_m, y_m) [m, map frame] with heading [rad] in road coordinates;
  /// std::nullopt when it is off the map. The heading may be used to choose
  /// between overlapping lanelets.
  [[nodiscard]] virtual std::optional<FrenetSample> to_frenet(double x_m, double y_m, double heading_rad) const = 0;
};

/// A map-frame pose.
struct MapPose {
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;  ///< CCW from east
};

/// An analytic road: a reference line of constant curvature (0 = straight)
/// starting at an origin, with `lanes` lanes of equal width to its right
/// (the reference line is the left road edge, so lane 1 is the leftmost).
/// Lanelet ids are 1000 * lane + 100 m segment index.
class ConstantCurvatureRoad final : public RoadFrame {
 public:
  /// Origin and heading of the reference line [m, rad], curvature [1/m]
  /// (positive turns left), lane count, lane width [m], length [m] (points
  /// beyond [0, length] or outside the lanes are off the map).
  ConstantCurvatureRoad(MapPose origin, double curvature_per_m, int lanes, double lane_width_m, double length_m);

  [[nodiscard]] std::optional<FrenetSample> to_frenet(double x_m, double y_m, double heading_rad) const override;
  /// Road coordinates (s, d) [m] back to the map frame; heading = the reference line's.
  [[nodiscard]] MapPose to_map(double s_m, double d_m) const;
  /// Centre of lane `lane` (1-based) as crosstrack [m].
  [[nodiscard]] double lane_center_d(int lane) const;
  [[nodiscard]] double curvature() const noexcept { return curvature_; }
  [[nodiscard]] double length() const noexcept { return length_m_; }
  [[nodiscard]] int lanes() const noexcept { return lanes_; }
  [[nodiscard]] double lane_width() const noexcept { return lane_width_m_; }

 private:
  MapPose origin_;
  double curvature_;
  int lanes_;
  double lane_width_m_;
  double length_m_;
};

}  // namespace cooptraj::postprocess
