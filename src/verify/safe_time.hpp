#pragma once
// The verifier's safe-time test, internal (exposed for its tests): the paper's ST (Definition 8)
// as docs/FORMATS.md states it, the least time between two robots passing one point, at every
// point the two centres' paths share (crossings, shared stretches, one waiting on the other's
// way; a robot waits at its start before its first knot and at its goal after its last).
#include <cpsm/io/plan_file.hpp>

#include <functional>
#include <vector>

namespace cpsm::detail {

/// One place where two robots pass a common point less than the safe time apart.
struct SafeTimeMiss {
  std::size_t a = 0, b = 0;  ///< robots, a < b
  Vec2 where;
  double first = 0, second = 0;  ///< when each passes there (a's, b's)
  double gap = 0;                ///< |second - first|, < safe_time
};

/// Every robot pair's closest miss of `safe_time` (pairs in robot order); `tol` per robot is the
/// distance within which two paths count as sharing a point (the verifier passes the rounding
/// of its coordinates: a robot waiting a hair before a crossing is not on the other's path).
std::vector<SafeTimeMiss> safe_time_misses(const PlanFile& plan, double safe_time, const std::vector<double>& tol);

}  // namespace cpsm::detail
