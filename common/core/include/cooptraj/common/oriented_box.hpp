#pragma once
/// @file oriented_box.hpp
/// Oriented boxes and their exact intersection-over-union, the overlap
/// measure of the paper's late fusion strategy (sec. "Late fusion strategy":
/// boxes whose IoU exceeds a threshold are the same object).
///
/// Boxes are upright: a bird's-eye-view (BEV) rotated rectangle plus a z
/// extent. The BEV intersection is the exact area of the convex polygon where
/// two rotated rectangles overlap (Sutherland-Hodgman clipping).
/// Robustness contract: every function here is total and never throws. A box
/// that is not valid (a NaN or infinite field, or a length, width or height
/// that is not > 0) has zero area and zero overlap with anything, so its IoU
/// is 0.

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cooptraj/common/messages.hpp"

namespace cooptraj {

/// A rotated rectangle in the ground (BEV) plane of some frame.
struct OrientedBox2D {
  double cx = 0;      ///< centre x [m]
  double cy = 0;      ///< centre y [m]
  double length = 0;  ///< extent along the heading axis [m]
  double width = 0;   ///< extent across the heading axis [m]
  double yaw = 0;     ///< heading of the length axis, CCW from +x [rad]
};

/// An upright 3D box: BEV rectangle plus vertical extent.
struct OrientedBox3D {
  OrientedBox2D bev;  ///< footprint in the xy plane
  double cz = 0;      ///< centre z [m]
  double height = 0;  ///< extent along z [m]
};

/// True when every field is finite and length and width are > 0.
[[nodiscard]] bool is_valid(const OrientedBox2D& box);
/// True when the footprint is valid and cz is finite and height > 0.
[[nodiscard]] bool is_valid(const OrientedBox3D& box);

/// The four corners [m], counter-clockwise: front-right, front-left,
/// rear-left, rear-right ("front" = +length axis, "left" = +width axis).
/// Not meaningful for an invalid box (NaN propagates).
[[nodiscard]] std::array<Eigen::Vector2d, 4> corners(const OrientedBox2D& box);

/// Footprint area [m^2]; 0 for an invalid box.
[[nodiscard]] double area(const OrientedBox2D& box);
/// Volume [m^3]; 0 for an invalid box.
[[nodiscard]] double volume(const OrientedBox3D& box);

/// Exact area of the overlap of two footprints [m^2], in [0, min(area(a), area(b))].
/// Touching edges give 0; 0 when either box is invalid. Far-apart boxes are
/// rejected by a bounding-circle test before any clipping.
[[nodiscard]] double intersection_area(const OrientedBox2D& a, const OrientedBox2D& b);

/// Bird's-eye-view IoU = intersection / union of the footprints, in [0, 1].
[[nodiscard]] double iou_bev(const OrientedBox2D& a, const OrientedBox2D& b);

/// 3D IoU = BEV intersection * z overlap / union volume, in [0, 1].
[[nodiscard]] double iou_3d(const OrientedBox3D& a, const OrientedBox3D& b);

/// `iou_bev(a, others[i])` for every i, in the order of `others`.
[[nodiscard]] std::vector<double> iou_bev_many(const OrientedBox2D& a,
                                               std::span<const OrientedBox2D> others);

/// True when `p` (same frame) lies inside the box or on its boundary; false for an invalid box.
[[nodiscard]] bool contains(const OrientedBox3D& box, const Eigen::Vector3d& p);

/// The oriented box of a detection (same frame; centre, size and yaw copied).
[[nodiscard]] OrientedBox3D to_oriented_box(const DetectedBox& box);

}  // namespace cooptraj
