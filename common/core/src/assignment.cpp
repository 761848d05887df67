#include "cooptraj/common/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cooptraj {

namespace {

// Hungarian algorithm with potentials for n <= m (rows <= cols), 1-based
// arrays as in the classic formulation; a[i][j] = cost of row i, column j.
std::vector<int> solve_rows_le_cols(const std::vector<double>& a, std::size_t n, std::size_t m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
  std::vector<std::size_t> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (std::size_t j = 1; j <= m; ++j) {
    if (p[j] != 0) row_to_col[p[j] - 1] = static_cast<int>(j - 1);
  }
  return row_to_col;
}

}  // namespace

std::vector<int> min_cost_assignment(std::span<const double> cost, std::size_t rows, std::size_t cols) {
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0 || cost.size() != rows * cols) return result;
  // Forbidden pairs get a cost larger than any sum of allowed costs, so the
  // optimum first assigns as many allowed pairs as possible.
  double max_allowed = 0.0;
  double min_allowed = 0.0;
  bool any_allowed = false;
  for (const double c : cost) {
    if (std::isfinite(c)) {
      max_allowed = any_allowed ? std::max(max_allowed, c) : c;
      min_allowed = any_allowed ? std::min(min_allowed, c) : c;
      any_allowed = true;
    }
  }
  if (!any_allowed) return result;
  const double shift = -min_allowed;  // allowed costs become >= 0
  const double span_allowed = max_allowed + shift;
  const double big = (span_allowed + 1.0) * static_cast<double>(std::min(rows, cols) + 1);
  const bool transpose = rows > cols;
  const std::size_t n = transpose ? cols : rows;
  const std::size_t m = transpose ? rows : cols;
  std::vector<double> a(n * m);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double x = cost[r * cols + c];
      const double y = std::isfinite(x) ? x + shift : big;
      if (transpose) {
        a[c * m + r] = y;
      } else {
        a[r * m + c] = y;
      }
    }
  }
  const std::vector<int> solved = solve_rows_le_cols(a, n, m);
  for (std::size_t i = 0; i < n; ++i) {
    const int j = solved[i];
    if (j < 0) continue;
    const std::size_t r = transpose ? static_cast<std::size_t>(j) : i;
    const std::size_t c = transpose ? i : static_cast<std::size_t>(j);
    if (std::isfinite(cost[r * cols + c])) result[r] = static_cast<int>(c);
  }
  return result;
}

}  // namespace cooptraj
