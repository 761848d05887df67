#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "cooptraj/common/assignment.hpp"

namespace cooptraj {
namespace {

/// Best (max pairs, then min cost) over every injective row -> column|none map.
struct Best {
  std::size_t pairs = 0;
  double cost = 0;
};

void brute(const CostMatrix& m, std::size_t r, std::vector<char>& used, std::size_t pairs, double cost, Best& best) {
  if (r == m.rows) {
    if (pairs > best.pairs || (pairs == best.pairs && cost < best.cost - 1e-12)) best = {pairs, cost};
    return;
  }
  brute(m, r + 1, used, pairs, cost, best);  // row r unassigned
  for (std::size_t c = 0; c < m.cols; ++c) {
    if (used[c] || !std::isfinite(m.at(r, c))) continue;
    used[c] = 1;
    brute(m, r + 1, used, pairs + 1, cost + m.at(r, c), best);
    used[c] = 0;
  }
}

Best brute_force(const CostMatrix& m) {
  Best best;
  std::vector<char> used(m.cols, 0);
  brute(m, 0, used, 0, 0.0, best);
  return best;
}

void expect_consistent(const CostMatrix& m, const Assignment& a) {
  ASSERT_EQ(a.col_of_row.size(), m.rows);
  ASSERT_EQ(a.row_of_col.size(), m.cols);
  std::size_t pairs = 0;
  double cost = 0;
  for (std::size_t r = 0; r < m.rows; ++r) {
    const int c = a.col_of_row[r];
    if (c < 0) continue;
    ASSERT_LT(static_cast<std::size_t>(c), m.cols);
    EXPECT_EQ(a.row_of_col[static_cast<std::size_t>(c)], static_cast<int>(r));
    EXPECT_TRUE(std::isfinite(m.at(r, static_cast<std::size_t>(c)))) << "forbidden pair assigned";
    ++pairs;
    cost += m.at(r, static_cast<std::size_t>(c));
  }
  EXPECT_EQ(pairs, a.pairs);
  EXPECT_NEAR(cost, a.total_cost, 1e-9);
}

CostMatrix random_matrix(std::mt19937& rng, std::size_t rows, std::size_t cols, double forbidden_fraction) {
  std::uniform_real_distribution<double> cost(-5.0, 20.0), u(0.0, 1.0);
  CostMatrix m(rows, cols);
  for (double& c : m.cost) c = u(rng) < forbidden_fraction ? kAssignmentForbidden : cost(rng);
  return m;
}

TEST(Hungarian, MatchesBruteForceOnRandomSquareRectangularAndForbiddenMatrices) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<std::size_t> size(1, 6);
  for (int trial = 0; trial < 600; ++trial) {
    const std::size_t rows = size(rng), cols = size(rng);
    const double forbidden = (trial % 4) * 0.25;  // 0, 25, 50, 75 % forbidden
    const CostMatrix m = random_matrix(rng, rows, cols, forbidden);
    const Best best = brute_force(m);
    for (const Assignment& a : {solve_assignment_dense(m), solve_assignment(m)}) {
      expect_consistent(m, a);
      ASSERT_EQ(a.pairs, best.pairs) << "trial " << trial << " " << rows << "x" << cols;
      ASSERT_NEAR(a.total_cost, best.cost, 1e-9) << "trial " << trial << " " << rows << "x" << cols;
    }
  }
}

TEST(Hungarian, ComponentSolverEqualsDenseSolverOnLargeSparseMatrices) {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 50; ++trial) {
    const CostMatrix m = random_matrix(rng, 40 + static_cast<std::size_t>(trial), 55, 0.93);
    const Assignment dense = solve_assignment_dense(m), split = solve_assignment(m);
    expect_consistent(m, split);
    EXPECT_EQ(dense.pairs, split.pairs);
    EXPECT_NEAR(dense.total_cost, split.total_cost, 1e-7);
  }
}

TEST(Hungarian, PrefersMorePairsOverLowerCost) {
  // Greedy would take (0,0)=0 and leave row 1 unmatched; the optimum matches both.
  CostMatrix m(2, 2);
  m.at(0, 0) = 0.0;
  m.at(0, 1) = 10.0;
  m.at(1, 0) = 1.0;
  const Assignment a = solve_assignment(m);
  EXPECT_EQ(a.pairs, 2U);
  EXPECT_EQ(a.col_of_row[0], 1);
  EXPECT_EQ(a.col_of_row[1], 0);
}

TEST(Greedy, TakesTheCheapestPairFirstAndIsValid) {
  CostMatrix m(2, 2);
  m.at(0, 0) = 1.0;
  m.at(0, 1) = 2.0;
  m.at(1, 0) = 2.0;
  m.at(1, 1) = 10.0;
  const Assignment g = solve_greedy(m), h = solve_assignment(m);
  expect_consistent(m, g);
  EXPECT_EQ(g.col_of_row[0], 0);      // greedy: 1 + 10
  EXPECT_NEAR(g.total_cost, 11.0, 1e-12);
  EXPECT_NEAR(h.total_cost, 4.0, 1e-12);  // optimal: 2 + 2
}

TEST(Hungarian, EmptyAndAllForbiddenGiveNoPairs) {
  EXPECT_EQ(solve_assignment(CostMatrix(0, 3)).pairs, 0U);
  EXPECT_EQ(solve_assignment(CostMatrix(3, 0)).pairs, 0U);
  const Assignment a = solve_assignment(CostMatrix(3, 4));  // filled with kAssignmentForbidden
  EXPECT_EQ(a.pairs, 0U);
  EXPECT_EQ(std::count(a.col_of_row.begin(), a.col_of_row.end(), -1), 3);
  CostMatrix nan(2, 2, std::nan(""));
  EXPECT_EQ(solve_assignment_dense(nan).pairs, 0U);
}

TEST(Hungarian, MalformedMatrixSizeIsEmptyAssignment) {
  CostMatrix m(2, 2, 1.0);
  m.cost.pop_back();
  const Assignment a = solve_assignment(m);
  EXPECT_EQ(a.pairs, 0U);
  EXPECT_EQ(a.col_of_row.size(), 2U);
}

}  // namespace
}  // namespace cooptraj
