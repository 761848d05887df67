#include "cooptraj/common/oriented_box.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace cooptraj {

namespace {

/// Clipping a convex quad by 4 half-planes yields at most 8 vertices; the
/// spare room absorbs rounding that makes a polygon marginally non-convex.
constexpr std::size_t kMaxVertices = 16;

/// A small fixed-capacity polygon: no allocation in the IoU hot path.
struct Polygon {
  std::array<Eigen::Vector2d, kMaxVertices> vertices;
  std::size_t size = 0;

  void push(const Eigen::Vector2d& p) {
    if (size < kMaxVertices) vertices[size++] = p;
  }
};

/// Keeps the part of `in` where `half_extent - normal . (p - centre) >= 0`.
/// The inside test is a sign test on a signed distance, so a crossing
/// always has d_in >= 0 > d_out and the interpolation never divides by 0.
void clip_half_plane(const Polygon& in, const Eigen::Vector2d& centre, const Eigen::Vector2d& normal,
                     double half_extent, Polygon& out) {
  out.size = 0;
  for (std::size_t i = 0; i < in.size; ++i) {
    const Eigen::Vector2d& cur = in.vertices[i];
    const Eigen::Vector2d& nxt = in.vertices[(i + 1) % in.size];
    const double d_cur = half_extent - normal.dot(cur - centre);
    const double d_nxt = half_extent - normal.dot(nxt - centre);
    const bool cur_inside = d_cur >= 0.0;
    const bool nxt_inside = d_nxt >= 0.0;
    if (cur_inside) out.push(cur);
    if (cur_inside != nxt_inside) {
      const double t = d_cur / (d_cur - d_nxt);
      out.push(cur + t * (nxt - cur));
    }
  }
}

/// Shoelace area of a simple polygon listed counter-clockwise [m^2].
double polygon_area(const Polygon& poly) {
  // Fan from the first vertex: relative coordinates keep slivers accurate.
  double twice_area = 0.0;
  const Eigen::Vector2d& origin = poly.vertices[0];
  for (std::size_t i = 1; i + 1 < poly.size; ++i) {
    const Eigen::Vector2d p = poly.vertices[i] - origin;
    const Eigen::Vector2d q = poly.vertices[i + 1] - origin;
    twice_area += p.x() * q.y() - p.y() * q.x();
  }
  return std::max(0.0, 0.5 * twice_area);
}

/// Radius of the circle around the centre that contains the box [m].
double bounding_radius(const OrientedBox2D& box) { return 0.5 * std::hypot(box.length, box.width); }

/// IoU from an intersection and two areas (or volumes); 0 when undefined.
double ratio_of_union(double intersection, double size_a, double size_b) {
  const double union_size = size_a + size_b - intersection;
  if (!(union_size > 0.0)) return 0.0;
  const double iou = intersection / union_size;
  if (!std::isfinite(iou)) return 0.0;
  return std::clamp(iou, 0.0, 1.0);
}

}  // namespace

bool is_valid(const OrientedBox2D& box) {
  return std::isfinite(box.cx) && std::isfinite(box.cy) && std::isfinite(box.yaw) &&
         std::isfinite(box.length) && std::isfinite(box.width) && box.length > 0.0 &&
         box.width > 0.0;
}

bool is_valid(const OrientedBox3D& box) {
  return is_valid(box.bev) && std::isfinite(box.cz) && std::isfinite(box.height) && box.height > 0.0;
}

std::array<Eigen::Vector2d, 4> corners(const OrientedBox2D& box) {
  const Eigen::Vector2d centre(box.cx, box.cy);
  const Eigen::Vector2d half_length = 0.5 * box.length * Eigen::Vector2d(std::cos(box.yaw), std::sin(box.yaw));
  const Eigen::Vector2d half_width = 0.5 * box.width * Eigen::Vector2d(-std::sin(box.yaw), std::cos(box.yaw));
  return {centre + half_length - half_width, centre + half_length + half_width,
          centre - half_length + half_width, centre - half_length - half_width};
}

double area(const OrientedBox2D& box) { return is_valid(box) ? box.length * box.width : 0.0; }

double volume(const OrientedBox3D& box) { return is_valid(box) ? area(box.bev) * box.height : 0.0; }

double intersection_area(const OrientedBox2D& a, const OrientedBox2D& b) {
  if (!is_valid(a) || !is_valid(b)) return 0.0;

  // Work relative to a's centre: map (UTM) coordinates of ~1e6 m would
  // otherwise cost most of the mantissa in the cross products.
  const double dx = b.cx - a.cx;
  const double dy = b.cy - a.cy;
  const double reach = bounding_radius(a) + bounding_radius(b);
  if (dx * dx + dy * dy >= reach * reach) return 0.0;  // bounding circles apart

  OrientedBox2D a_local = a;
  a_local.cx = 0.0;
  a_local.cy = 0.0;
  Polygon poly;
  for (const Eigen::Vector2d& c : corners(a_local)) poly.push(c);

  // Clip by b's four sides: |(p - c_b) . u_length| <= length/2 and
  // |(p - c_b) . u_width| <= width/2.
  const Eigen::Vector2d centre_b(dx, dy);
  const Eigen::Vector2d u_length(std::cos(b.yaw), std::sin(b.yaw));
  const Eigen::Vector2d u_width(-u_length.y(), u_length.x());
  const std::array<Eigen::Vector2d, 4> normals = {u_length, u_width, Eigen::Vector2d(-u_length),
                                                  Eigen::Vector2d(-u_width)};
  const std::array<double, 4> half_extents = {0.5 * b.length, 0.5 * b.width, 0.5 * b.length,
                                              0.5 * b.width};
  Polygon clipped;
  for (std::size_t side = 0; side < normals.size(); ++side) {
    clip_half_plane(poly, centre_b, normals[side], half_extents[side], clipped);
    std::swap(poly, clipped);
    if (poly.size < 3) return 0.0;
  }
  return std::min({polygon_area(poly), area(a), area(b)});
}

double iou_bev(const OrientedBox2D& a, const OrientedBox2D& b) {
  if (!is_valid(a) || !is_valid(b)) return 0.0;
  return ratio_of_union(intersection_area(a, b), area(a), area(b));
}

double iou_3d(const OrientedBox3D& a, const OrientedBox3D& b) {
  if (!is_valid(a) || !is_valid(b)) return 0.0;
  const double z_overlap = std::min(a.cz + 0.5 * a.height, b.cz + 0.5 * b.height) -
                           std::max(a.cz - 0.5 * a.height, b.cz - 0.5 * b.height);
  if (!(z_overlap > 0.0)) return 0.0;
  return ratio_of_union(intersection_area(a.bev, b.bev) * z_overlap, volume(a), volume(b));
}

std::vector<double> iou_bev_many(const OrientedBox2D& a, std::span<const OrientedBox2D> others) {
  std::vector<double> ious(others.size(), 0.0);
  if (!is_valid(a)) return ious;
  const double area_a = area(a);
  const double radius_a = bounding_radius(a);
  for (std::size_t i = 0; i < others.size(); ++i) {
    const OrientedBox2D& b = others[i];
    // Cheap axis-aligned reject first: the bounding radius of b is at most (length + width) / 2.
    const double reach = radius_a + 0.5 * (std::abs(b.length) + std::abs(b.width));
    if (std::abs(b.cx - a.cx) >= reach || std::abs(b.cy - a.cy) >= reach) continue;
    if (!is_valid(b)) continue;
    ious[i] = ratio_of_union(intersection_area(a, b), area_a, area(b));
  }
  return ious;
}

bool contains(const OrientedBox3D& box, const Eigen::Vector3d& p) {
  if (!is_valid(box)) return false;
  if (std::abs(p.z() - box.cz) > 0.5 * box.height) return false;
  // The point in the box's own axes.
  const double dx = p.x() - box.bev.cx, dy = p.y() - box.bev.cy;
  const double c = std::cos(box.bev.yaw), s = std::sin(box.bev.yaw);
  return std::abs(c * dx + s * dy) <= 0.5 * box.bev.length && std::abs(-s * dx + c * dy) <= 0.5 * box.bev.width;
}

OrientedBox3D to_oriented_box(const DetectedBox& box) {
  return OrientedBox3D{OrientedBox2D{box.center_x, box.center_y, box.length, box.width, box.yaw},
                       box.center_z, box.height};
}

}  // namespace cooptraj
