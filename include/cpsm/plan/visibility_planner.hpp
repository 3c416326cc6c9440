#pragma once
// Exact shortest paths by the visibility graph (Lozano-Perez & Wesley 1979), searched with A*
// and built lazily: edges are generated when a vertex is expanded, only between mutually
// tangent corners (the reduced visibility graph; Latombe 1991, ch. 4), and a segment is tested
// for collision only when it would improve the vertex it reaches. The result is the shortest
// path in the inflated polygonal free space, which is conservative: within
// radius * (1/cos(pi/n) - 1) per corner of the true shortest path of the disc.
#include <cpsm/geometry/environment.hpp>
#include <cpsm/plan/path.hpp>
#include <cpsm/plan/termination.hpp>

#include <cstdint>

namespace cpsm {

struct VisibilityResult {
  PlanStatus status = PlanStatus::kInfeasible;
  Path path;
  double length = 0.0;
  std::size_t expanded = 0;         ///< vertices expanded by A*
  std::size_t segment_checks = 0;   ///< collision tests made
};

/// `extra`, when given, adds obstacles (for the same radius) on top of env's: the repair's
/// detours around another robot's path plan on the map's environment, whose visibility lists
/// are shared and kept, plus a small one of what the detour must avoid, instead of a new
/// environment of everything for each attempt.
VisibilityResult plan_visibility(const Environment& env, Vec2 start, Vec2 goal,
                                 const Termination& termination = {}, const Environment* extra = nullptr);

}  // namespace cpsm
