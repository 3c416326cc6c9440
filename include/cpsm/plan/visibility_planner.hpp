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
#include <limits>
#include <vector>

namespace cpsm {

struct VisibilityResult {
  PlanStatus status = PlanStatus::kInfeasible;
  Path path;
  double length = 0.0;
  std::size_t expanded = 0;         ///< vertices expanded by A*
  std::size_t segment_checks = 0;   ///< collision tests made
};

/// What a query may add to the map's free space and what it knows (all optional).
struct VisibilityOptions {
  /// Obstacles on top of env's, already grown for the robot (a layer built for radius 0, or
  /// for env's radius): the repair's detours around another robot's path plan on the map's
  /// environment, whose visibility lists are shared and kept, plus a small one of what the
  /// detour must avoid, instead of a new environment of everything for each attempt.
  const Environment* extra = nullptr;
  /// A length no path from start to goal is shorter than (for a detour: the shortest path
  /// without extra's obstacles). The search's growing ellipses start from it instead of the
  /// straight line, which saves the rounds that could only fail. Too high a value costs time,
  /// never the optimum.
  double at_least = 0.0;
  /// The longest path the caller can use: the search stops there, with kNotFound when the
  /// shortest path is longer (or none exists).
  double at_most = std::numeric_limits<double>::infinity();
};

VisibilityResult plan_visibility(const Environment& env, Vec2 start, Vec2 goal,
                                 const Termination& termination = {}, const VisibilityOptions& options = {});

}  // namespace cpsm
