#pragma once
/// @file assignment.hpp
/// Minimum-cost bipartite assignment (Hungarian / Kuhn-Munkres, O(n^3) with
/// potentials), the per-frame association of every metric in this module.
/// Self-contained on purpose: evaluation must not depend on the tracker's own
/// solver, which is the code under test.

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace cooptraj::metrics {

/// Marks a pair that may not be assigned (e.g. outside the gate).
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

/// Solves the rectangular assignment problem on a row-major `rows` x `cols`
/// cost matrix. Entries equal to +inf (kForbidden) or NaN are never assigned.
/// The result first maximises the number of assigned pairs, then minimises
/// the sum of their costs (what the KITTI devkit gets from Munkres with a
/// 1e9 "gated" cost). Returns, for each row, the assigned column or -1.
/// A `cost` of the wrong size gives all -1.
[[nodiscard]] std::vector<int> min_cost_assignment(std::span<const double> cost, std::size_t rows,
                                                   std::size_t cols);

}  // namespace cooptraj::metrics
