#include "cooptraj/common/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace cooptraj {
namespace {

/// Classic O(n^2 m) Hungarian with potentials for n <= m on a square-or-wide
/// matrix `a` (row-major n x m, all finite). Returns col_of_row.
std::vector<int> hungarian_wide(const std::vector<double>& a, std::size_t n, std::size_t m) {
  // 1-based arrays as in the classic formulation; p[j] = row matched to column j.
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
      const double* row = &a[(i0 - 1) * m];
      for (std::size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = row[j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      if (j1 == 0) break;  // cannot happen with finite costs; defensive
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
  std::vector<int> col_of_row(n, -1);
  for (std::size_t j = 1; j <= m; ++j) {
    if (p[j] != 0) col_of_row[p[j] - 1] = static_cast<int>(j - 1);
  }
  return col_of_row;
}

bool allowed(double c) { return std::isfinite(c); }

}  // namespace

Assignment solve_assignment_dense(const CostMatrix& m) {
  Assignment out;
  out.col_of_row.assign(m.rows, -1);
  out.row_of_col.assign(m.cols, -1);
  if (m.rows == 0 || m.cols == 0 || m.cost.size() != m.rows * m.cols) return out;

  // Shift allowed costs to be >= 0, then give forbidden pairs a cost above any
  // sum of min(n, m) allowed costs: cardinality first, cost second.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double c : m.cost) {
    if (!allowed(c)) continue;
    lo = std::min(lo, c);
    hi = std::max(hi, c);
  }
  if (!std::isfinite(lo)) return out;  // nothing allowed
  const bool transpose = m.rows > m.cols;
  const std::size_t n = transpose ? m.cols : m.rows;
  const std::size_t w = transpose ? m.rows : m.cols;
  const double big = (hi - lo + 1.0) * static_cast<double>(n + 1);
  std::vector<double> a(n * w);
  for (std::size_t r = 0; r < m.rows; ++r) {
    for (std::size_t c = 0; c < m.cols; ++c) {
      const double v = m.at(r, c);
      const double shifted = allowed(v) ? v - lo : big;
      if (transpose) {
        a[c * w + r] = shifted;
      } else {
        a[r * w + c] = shifted;
      }
    }
  }
  const std::vector<int> match = hungarian_wide(a, n, w);
  for (std::size_t i = 0; i < n; ++i) {
    if (match[i] < 0) continue;
    const std::size_t r = transpose ? static_cast<std::size_t>(match[i]) : i;
    const std::size_t c = transpose ? i : static_cast<std::size_t>(match[i]);
    const double v = m.at(r, c);
    if (!allowed(v)) continue;
    out.col_of_row[r] = static_cast<int>(c);
    out.row_of_col[c] = static_cast<int>(r);
    ++out.pairs;
    out.total_cost += v;
  }
  return out;
}

Assignment solve_assignment(const CostMatrix& m) {
  Assignment out;
  out.col_of_row.assign(m.rows, -1);
  out.row_of_col.assign(m.cols, -1);
  if (m.rows == 0 || m.cols == 0 || m.cost.size() != m.rows * m.cols) return out;

  // Union-find over rows [0, rows) and columns [rows, rows + cols).
  std::vector<std::size_t> parent(m.rows + m.cols);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  bool any = false;
  for (std::size_t r = 0; r < m.rows; ++r) {
    for (std::size_t c = 0; c < m.cols; ++c) {
      if (!allowed(m.at(r, c))) continue;
      any = true;
      const std::size_t a = find(r), b = find(m.rows + c);
      if (a != b) parent[a] = b;
    }
  }
  if (!any) return out;

  // Group rows and columns by component root.
  std::vector<std::vector<std::size_t>> comp_rows(m.rows + m.cols), comp_cols(m.rows + m.cols);
  for (std::size_t r = 0; r < m.rows; ++r) comp_rows[find(r)].push_back(r);
  for (std::size_t c = 0; c < m.cols; ++c) comp_cols[find(m.rows + c)].push_back(c);

  CostMatrix sub;
  for (std::size_t root = 0; root < parent.size(); ++root) {
    const auto& rs = comp_rows[root];
    const auto& cs = comp_cols[root];
    if (rs.empty() || cs.empty()) continue;
    if (rs.size() == 1 && cs.size() == 1) {  // the common case: a lone gated pair
      out.col_of_row[rs[0]] = static_cast<int>(cs[0]);
      out.row_of_col[cs[0]] = static_cast<int>(rs[0]);
      ++out.pairs;
      out.total_cost += m.at(rs[0], cs[0]);
      continue;
    }
    sub.rows = rs.size();
    sub.cols = cs.size();
    sub.cost.resize(sub.rows * sub.cols);
    for (std::size_t i = 0; i < rs.size(); ++i) {
      for (std::size_t j = 0; j < cs.size(); ++j) sub.at(i, j) = m.at(rs[i], cs[j]);
    }
    const Assignment part = solve_assignment_dense(sub);
    for (std::size_t i = 0; i < rs.size(); ++i) {
      const int j = part.col_of_row[i];
      if (j < 0) continue;
      out.col_of_row[rs[i]] = static_cast<int>(cs[static_cast<std::size_t>(j)]);
      out.row_of_col[cs[static_cast<std::size_t>(j)]] = static_cast<int>(rs[i]);
    }
    out.pairs += part.pairs;
    out.total_cost += part.total_cost;
  }
  return out;
}

std::vector<int> min_cost_assignment(std::span<const double> cost, std::size_t rows, std::size_t cols) {
  CostMatrix m;
  m.rows = rows;
  m.cols = cols;
  m.cost.assign(cost.begin(), cost.end());
  return solve_assignment_dense(m).col_of_row;
}

Assignment solve_greedy(const CostMatrix& m) {
  Assignment out;
  out.col_of_row.assign(m.rows, -1);
  out.row_of_col.assign(m.cols, -1);
  if (m.cost.size() != m.rows * m.cols) return out;
  std::vector<std::pair<double, std::size_t>> pairs;
  for (std::size_t i = 0; i < m.cost.size(); ++i) {
    if (allowed(m.cost[i])) pairs.emplace_back(m.cost[i], i);
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [c, i] : pairs) {
    const std::size_t r = i / m.cols, k = i % m.cols;
    if (out.col_of_row[r] >= 0 || out.row_of_col[k] >= 0) continue;
    out.col_of_row[r] = static_cast<int>(k);
    out.row_of_col[k] = static_cast<int>(r);
    ++out.pairs;
    out.total_cost += c;
  }
  return out;
}

}  // namespace cooptraj
