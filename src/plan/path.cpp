#include <cpsm/plan/path.hpp>

namespace cpsm {

double path_length(const Path& path) {
  double sum = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) sum += distance(path[i - 1], path[i]);
  return sum;
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOptimal: return "optimal";
    case PlanStatus::kFeasible: return "feasible";
    case PlanStatus::kGiven: return "given";
    case PlanStatus::kNotFound: return "not_found";
    case PlanStatus::kInfeasible: return "infeasible";
    case PlanStatus::kTimeout: return "timeout";
  }
  return "?";
}

}  // namespace cpsm
