// Analytic constant-curvature road (tests, synthetic ground truth).

#include "cooptraj/postprocess/road_frame.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/postprocess/kalman.hpp"

namespace cooptraj::postprocess {

RoadFrame::~RoadFrame() = default;

ConstantCurvatureRoad::ConstantCurvatureRoad(MapPose origin, double curvature_per_m, int lanes, double lane_width_m,
                                             double length_m)
    : origin_(origin), curvature_(curvature_per_m), lanes_(lanes), lane_width_m_(lane_width_m), length_m_(length_m) {
  if (lanes < 1 || !(lane_width_m > 0) || !(length_m > 0) || !std::isfinite(curvature_per_m)) {
    throw Error("ConstantCurvatureRoad: need lanes >= 1, positive lane width and length, finite curvature");
  }
  if (std::abs(curvature_per_m) * length_m >= std::numbers::pi) {
    throw Error("ConstantCurvatureRoad: the arc must turn by less than pi (length " + std::to_string(length_m) + " m)");
  }
}

double ConstantCurvatureRoad::lane_center_d(int lane) const { return (lane - 0.5) * lane_width_m_; }

MapPose ConstantCurvatureRoad::to_map(double s_m, double d_m) const {
  const double theta = origin_.heading_rad + curvature_ * s_m;
  double rx = 0, ry = 0;
  if (std::abs(curvature_) < 1e-12) {
    rx = origin_.x_m + s_m * std::cos(origin_.heading_rad);
    ry = origin_.y_m + s_m * std::sin(origin_.heading_rad);
  } else {
    const double R = 1.0 / curvature_;
    const double cx = origin_.x_m - R * std::sin(origin_.heading_rad);
    const double cy = origin_.y_m + R * std::cos(origin_.heading_rad);
    rx = cx + R * std::sin(theta);
    ry = cy - R * std::cos(theta);
  }
  // Right normal of a heading theta is (sin theta, -cos theta).
  return {rx + d_m * std::sin(theta), ry - d_m * std::cos(theta), wrap_angle(theta)};
}

std::optional<FrenetSample> ConstantCurvatureRoad::to_frenet(double x_m, double y_m, double /*heading_rad*/) const {
  double s = 0, d = 0;
  if (std::abs(curvature_) < 1e-12) {
    const double ex = x_m - origin_.x_m, ey = y_m - origin_.y_m;
    const double c = std::cos(origin_.heading_rad), sn = std::sin(origin_.heading_rad);
    s = ex * c + ey * sn;
    d = ex * sn - ey * c;
  } else {
    const double R = 1.0 / curvature_;
    const double cx = origin_.x_m - R * std::sin(origin_.heading_rad);
    const double cy = origin_.y_m + R * std::cos(origin_.heading_rad);
    const double rx = x_m - cx, ry = y_m - cy;
    const double rho = std::hypot(rx, ry);
    if (rho < 1e-9) return std::nullopt;
    double theta = 0;
    if (R > 0) {
      theta = std::atan2(rx, -ry);
      d = rho - R;
    } else {
      theta = std::atan2(-rx, ry);
      d = -rho - R;
    }
    s = wrap_angle(theta - origin_.heading_rad) / curvature_;
  }
  if (s < 0 || s > length_m_ || d < 0 || d >= lanes_ * lane_width_m_) return std::nullopt;
  FrenetSample out;
  out.s_m = s;
  out.d_m = d;
  out.road_heading_rad = wrap_angle(origin_.heading_rad + curvature_ * s);
  out.lane_id = static_cast<std::int32_t>(std::floor(d / lane_width_m_)) + 1;
  out.total_lanes = lanes_;
  out.lanelet_id = 1000 * static_cast<std::int64_t>(out.lane_id) + static_cast<std::int64_t>(std::floor(s / 100.0));
  return out;
}

}  // namespace cooptraj::postprocess
