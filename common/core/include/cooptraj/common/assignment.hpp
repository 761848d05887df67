#pragma once
/// @file assignment.hpp
/// Minimum-cost bipartite assignment (Hungarian / Kuhn-Munkres, O(n^3) with
/// potentials) for evaluation and post-processing. The tracker keeps its own
/// component-wise solver (fusion_server/lib/tracking/hungarian.hpp): the
/// evaluation must not share the code it evaluates.

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace cooptraj {

/// Marks a pair that may not be assigned (e.g. outside the gate).
inline constexpr double kAssignmentForbidden = std::numeric_limits<double>::infinity();

/// Solves the rectangular assignment problem on a row-major `rows` x `cols`
/// cost matrix. Entries equal to +inf (kAssignmentForbidden) or NaN are never
/// assigned. The result first maximises the number of assigned pairs, then
/// minimises the sum of their costs (what the KITTI devkit gets from Munkres
/// with a 1e9 "gated" cost). Returns, for each row, the assigned column or -1.
/// A `cost` of the wrong size gives all -1.
[[nodiscard]] std::vector<int> min_cost_assignment(std::span<const double> cost, std::size_t rows,
                                                   std::size_t cols);

}  // namespace cooptraj
