#pragma once
/// @file assignment.hpp
/// The project's one assignment solver: rectangular linear assignment (the
/// Hungarian / Kuhn-Munkres problem) in O(n^2 m) time for an n x m cost matrix
/// (n <= m after an internal transpose), with forbidden pairs. The tracker's
/// association (paper, sec. "Object tracking": the Hungarian algorithm
/// associates the predicted tracks with the detections), the evaluation's
/// per-frame matching and post-processing's ID-switch linking all use it; it is
/// tested against brute force on small random matrices (tests/unit/test_assignment.cpp).
///
/// Semantics: among all assignments that use only allowed pairs, the solver
/// returns one with the MOST pairs and, among those, the smallest total cost.
/// Rows or columns left without an allowed partner stay unassigned.

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace cooptraj {

/// Marks a forbidden pair in a cost matrix (any non-finite cost is forbidden too).
inline constexpr double kAssignmentForbidden = std::numeric_limits<double>::infinity();

/// A dense row-major cost matrix; `cost[r * cols + c]`.
struct CostMatrix {
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::vector<double> cost;  ///< rows * cols entries; kAssignmentForbidden / NaN / inf = pair not allowed

  CostMatrix() = default;
  CostMatrix(std::size_t r, std::size_t c, double fill = kAssignmentForbidden) : rows(r), cols(c), cost(r * c, fill) {}
  [[nodiscard]] double& at(std::size_t r, std::size_t c) { return cost[r * cols + c]; }
  [[nodiscard]] double at(std::size_t r, std::size_t c) const { return cost[r * cols + c]; }
};

/// The result: for each row the assigned column or -1, and the reverse.
struct Assignment {
  std::vector<int> col_of_row;  ///< size rows; -1 = unassigned
  std::vector<int> row_of_col;  ///< size cols; -1 = unassigned
  std::size_t pairs = 0;        ///< number of assigned (allowed) pairs
  double total_cost = 0;        ///< sum of the costs of the assigned pairs
};

/// Solves the assignment for `m` on a dense matrix (one O(n^2 m) shortest
/// augmenting path solve, Jonker-Volgenant style potentials). Forbidden pairs
/// get a cost larger than any sum of allowed costs, so cardinality is maximised
/// first, and are dropped from the result. Never throws; an empty matrix gives
/// an empty assignment.
[[nodiscard]] Assignment solve_assignment_dense(const CostMatrix& m);

/// Same result as `solve_assignment_dense`, faster for sparse gating: splits
/// the bipartite graph of allowed pairs into connected components and solves
/// each one separately (isolated rows and columns cost nothing).
[[nodiscard]] Assignment solve_assignment(const CostMatrix& m);

/// Greedy assignment: repeatedly takes the cheapest remaining allowed pair
/// (O(k log k) for k allowed pairs). Not optimal; the association used by
/// some trackers (e.g. AB3DMOT's greedy mode) and the speed / quality
/// baseline of the Hungarian solver.
[[nodiscard]] Assignment solve_greedy(const CostMatrix& m);

/// `solve_assignment_dense` on a row-major `rows` x `cols` cost span: for each
/// row the assigned column or -1 (all -1 when `cost` has the wrong size).
[[nodiscard]] std::vector<int> min_cost_assignment(std::span<const double> cost, std::size_t rows, std::size_t cols);

}  // namespace cooptraj
