#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "cooptraj/common/assignment.hpp"

using cooptraj::kAssignmentForbidden;
using cooptraj::min_cost_assignment;

namespace {

// Brute force: the most pairs, then the least cost; returns that cost and count.
std::pair<int, double> brute_force(const std::vector<double>& c, std::size_t rows, std::size_t cols) {
  std::vector<int> perm(std::max(rows, cols));
  std::iota(perm.begin(), perm.end(), 0);
  int best_n = -1;
  double best_cost = 0;
  do {
    int n = 0;
    double cost = 0;
    for (std::size_t r = 0; r < rows; ++r) {
      const auto col = static_cast<std::size_t>(perm[r]);
      if (col < cols && c[r * cols + col] != kAssignmentForbidden) {
        ++n;
        cost += c[r * cols + col];
      }
    }
    if (n > best_n || (n == best_n && cost < best_cost)) {
      best_n = n;
      best_cost = cost;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return {best_n, best_cost};
}

}  // namespace

TEST(Assignment, SolvesSquareTextbookCase) {
  const std::vector<double> c = {4, 1, 3, 2, 0, 5, 3, 2, 2};
  EXPECT_EQ(min_cost_assignment(c, 3, 3), (std::vector<int>{1, 0, 2}));
}

TEST(Assignment, PrefersMorePairsOverCheaperPairs) {
  // Greedy would take (0,0) at cost 1 and leave row 1 without a partner.
  const std::vector<double> c = {1, 2, 1, kAssignmentForbidden};
  EXPECT_EQ(min_cost_assignment(c, 2, 2), (std::vector<int>{1, 0}));
}

TEST(Assignment, NeverAssignsForbiddenPairs) {
  const std::vector<double> c = {kAssignmentForbidden, kAssignmentForbidden, kAssignmentForbidden, 0.5};
  EXPECT_EQ(min_cost_assignment(c, 2, 2), (std::vector<int>{-1, 1}));
  EXPECT_EQ(min_cost_assignment(std::vector<double>(6, kAssignmentForbidden), 2, 3), (std::vector<int>{-1, -1}));
}

TEST(Assignment, HandlesEmptyAndMisSizedInput) {
  EXPECT_TRUE(min_cost_assignment({}, 0, 3).empty());
  EXPECT_EQ(min_cost_assignment({}, 2, 0), (std::vector<int>{-1, -1}));
  EXPECT_EQ(min_cost_assignment(std::vector<double>{1.0}, 2, 2), (std::vector<int>{-1, -1}));
}

TEST(Assignment, MatchesBruteForceOnRandomRectangularProblems) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> cost(-1.0, 3.0);
  std::uniform_int_distribution<int> size(1, 5);
  std::bernoulli_distribution forbid(0.3);
  for (int trial = 0; trial < 300; ++trial) {
    const auto rows = static_cast<std::size_t>(size(rng));
    const auto cols = static_cast<std::size_t>(size(rng));
    std::vector<double> c(rows * cols);
    for (double& x : c) x = forbid(rng) ? kAssignmentForbidden : cost(rng);
    const std::vector<int> a = min_cost_assignment(c, rows, cols);
    ASSERT_EQ(a.size(), rows);
    int n = 0;
    double total = 0;
    std::vector<char> used(cols, 0);
    for (std::size_t r = 0; r < rows; ++r) {
      if (a[r] < 0) continue;
      const auto col = static_cast<std::size_t>(a[r]);
      ASSERT_FALSE(used[col]) << "column used twice";
      used[col] = 1;
      ASSERT_NE(c[r * cols + col], kAssignmentForbidden);
      ++n;
      total += c[r * cols + col];
    }
    const auto [best_n, best_cost] = brute_force(c, rows, cols);
    EXPECT_EQ(n, best_n) << "trial " << trial;
    EXPECT_NEAR(total, best_cost, 1e-9) << "trial " << trial;
  }
}
