#pragma once
/// @file assignment.hpp
/// The metrics' per-frame association uses the shared assignment solver of
/// common/core (independent of the tracker's own, which is the code under test).

#include "cooptraj/common/assignment.hpp"

namespace cooptraj::metrics {

using cooptraj::min_cost_assignment;
/// Marks a pair that may not be assigned (e.g. outside the gate).
inline constexpr double kForbidden = cooptraj::kAssignmentForbidden;

}  // namespace cooptraj::metrics
