#pragma once
// What a single-robot planner returns (OMPL's PlannerStatus in spirit: expected outcomes are
// statuses, not exceptions).
#include <cpsm/geometry/vec2.hpp>

#include <vector>

namespace cpsm {

using Path = std::vector<Vec2>;
double path_length(const Path& path);

enum class PlanStatus {
  kOptimal,     ///< shortest path in the planner's free-space model (visibility graph)
  kFeasible,    ///< collision-free, not proven shortest (PSO)
  kGiven,       ///< the scenario gave the path
  kNotFound,    ///< the method found no collision-free path (PSO: no feasible particle)
  kInfeasible,  ///< proven: no path exists in the free space
  kTimeout,     ///< the termination condition fired before a path was found
};
const char* to_string(PlanStatus status);
inline bool has_path(PlanStatus s) {
  return s == PlanStatus::kOptimal || s == PlanStatus::kFeasible || s == PlanStatus::kGiven;
}

}  // namespace cpsm
