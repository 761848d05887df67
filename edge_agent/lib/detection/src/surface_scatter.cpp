// Local surface scatter of a cluster (see surface_scatter.hpp).

#include "cooptraj/detection/surface_scatter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cooptraj::detection {
namespace {

constexpr std::int64_t kCellBias = std::int64_t{1} << 20;  // cell indices within +-2^20 pack into 21 bits
constexpr std::size_t kMaxPoints = 1024;                    // points of a cluster the neighbourhoods are drawn from

std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  const auto field = [](std::int64_t i) {
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(i + kCellBias, 0, 2 * kCellBias - 1));
  };
  return (field(ix) << 42) | (field(iy) << 21) | field(iz);
}

std::int64_t cell_index(float v, double inv_cell) { return static_cast<std::int64_t>(std::floor(v * inv_cell)); }

/// Smallest eigenvalue of the symmetric 3x3 matrix [[a, d, e], [d, b, f], [e, f, c]]
/// (closed form: Smith, "Eigenvalues of a symmetric 3x3 matrix", CACM 1961).
double smallest_eigenvalue(double a, double b, double c, double d, double e, double f) {
  const double off = d * d + e * e + f * f;
  if (off <= 0) return std::min({a, b, c});
  const double q = (a + b + c) / 3.0;
  const double p = std::sqrt(((a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2.0 * off) / 6.0);
  if (p <= 0) return q;
  const double ba = (a - q) / p, bb = (b - q) / p, bc = (c - q) / p, bd = d / p, be = e / p, bf = f / p;
  const double det = ba * (bb * bc - bf * bf) - bd * (bd * bc - bf * be) + be * (bd * bf - bb * be);
  const double phi = std::acos(std::clamp(det / 2.0, -1.0, 1.0)) / 3.0;
  return q + 2.0 * p * std::cos(phi + 2.0 * std::numbers::pi / 3.0);
}

}  // namespace

double SurfaceScatter::median(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                              double radius_m, std::size_t max_queries, std::size_t min_neighbours,
                              std::size_t min_samples) {
  shares_.clear();
  if (cluster.empty() || !(radius_m > 0) || max_queries == 0) return -1;
  const double inv_cell = 1.0 / radius_m;
  // A dense cluster (a car beside the sensor: thousands of returns) is
  // thinned evenly: the shares are ratios of spreads, the same at any density.
  const std::size_t stride = (cluster.size() + kMaxPoints - 1) / kMaxPoints;
  cells_.clear();
  cells_.reserve(cluster.size() / stride + 1);
  for (std::size_t k = 0; k < cluster.size(); k += stride) {
    const auto& p = cloud.points[cluster[k]];
    cells_.push_back(
        {cell_key(cell_index(p.x_m, inv_cell), cell_index(p.y_m, inv_cell), cell_index(p.z_m, inv_cell)), p.x_m,
         p.y_m, p.z_m});
  }
  std::sort(cells_.begin(), cells_.end(), [](const Cell& a, const Cell& b) { return a.key < b.key; });
  const double r2 = radius_m * radius_m;
  const std::size_t step = std::max<std::size_t>(1, cells_.size() / max_queries);
  for (std::size_t k = 0; k < cells_.size(); k += step) {
    const Cell& q = cells_[k];
    const std::int64_t qx = cell_index(q.x, inv_cell), qy = cell_index(q.y, inv_cell), qz = cell_index(q.z, inv_cell);
    // Sums of the offsets from q (small numbers: no cancellation at long range).
    std::size_t n = 0;
    double sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
    // The cells (x, y, z-1..z+1) of one column are adjacent in key order: one search per column.
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const std::uint64_t first = cell_key(qx + dx, qy + dy, qz - 1);
        const std::uint64_t last = cell_key(qx + dx, qy + dy, qz + 1);
        auto it = std::partition_point(cells_.begin(), cells_.end(), [&](const Cell& c) { return c.key < first; });
        for (; it != cells_.end() && it->key <= last; ++it) {
          const double x = it->x - q.x, y = it->y - q.y, z = it->z - q.z;
          if (x * x + y * y + z * z > r2) continue;
          ++n;
          sx += x, sy += y, sz += z;
          sxx += x * x, syy += y * y, szz += z * z;
          sxy += x * y, sxz += x * z, syz += y * z;
        }
      }
    }
    if (n < min_neighbours + 1) continue;  // the query point itself is among them
    const double inv = 1.0 / static_cast<double>(n);
    const double mx = sx * inv, my = sy * inv, mz = sz * inv;
    const double cxx = sxx * inv - mx * mx, cyy = syy * inv - my * my, czz = szz * inv - mz * mz;
    const double trace = cxx + cyy + czz;
    if (!(trace > 0)) continue;
    const double lo = smallest_eigenvalue(cxx, cyy, czz, sxy * inv - mx * my, sxz * inv - mx * mz, syz * inv - my * mz);
    shares_.push_back(std::clamp(lo / trace, 0.0, 1.0 / 3.0));
  }
  if (shares_.empty() || shares_.size() < min_samples) return -1;
  const auto mid = shares_.begin() + static_cast<std::ptrdiff_t>(shares_.size() / 2);
  std::nth_element(shares_.begin(), mid, shares_.end());
  return *mid;
}

}  // namespace cooptraj::detection
