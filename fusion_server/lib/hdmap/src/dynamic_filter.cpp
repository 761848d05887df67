#include "cooptraj/hdmap/dynamic_filter.hpp"

#include <algorithm>

#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj::hdmap {

DynamicFilterCounts remove_points_in_boxes(std::vector<MapPoint>& points, std::span<const DetectedBox> boxes,
                                           const DynamicFilterConfig& config) {
  std::vector<OrientedBox3D> grown;
  grown.reserve(boxes.size());
  for (const DetectedBox& b : boxes) {
    OrientedBox3D o = to_oriented_box(b);
    o.bev.length += 2 * config.box_margin_m;
    o.bev.width += 2 * config.box_margin_m;
    // Bottom lowered by below_bottom_m, top raised by the margin.
    o.cz += 0.5 * (config.box_margin_m - config.below_bottom_m);
    o.height += config.box_margin_m + config.below_bottom_m;
    grown.push_back(o);
  }
  DynamicFilterCounts counts;
  const auto inside_any = [&](const MapPoint& p) {
    const Eigen::Vector3d q(p.x, p.y, p.z);
    return std::any_of(grown.begin(), grown.end(), [&](const OrientedBox3D& o) { return contains(o, q); });
  };
  const auto end = std::remove_if(points.begin(), points.end(), inside_any);
  counts.in_detected_box = static_cast<std::uint64_t>(points.end() - end);
  points.erase(end, points.end());
  counts.kept = points.size();
  return counts;
}

}  // namespace cooptraj::hdmap
