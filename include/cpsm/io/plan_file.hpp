#pragma once
// The plan format (docs/FORMATS.md) as data, with its JSON reader and writer. The
// fields of the spec come first; cpsm's own additions (planner, status, the PSO sweep, the
// schedule's kind) are optional and ignored by other tools.
#include <cpsm/geometry/workspace.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpsm {

struct Knot {
  double t = 0.0;
  Vec2 p;
};
using Trajectory = std::vector<Knot>;

struct PlanRobot {
  std::string name;
  double radius = 0.0;
  double max_speed = 1.0;
  std::optional<double> max_accel;
  Vec2 start, goal;
  std::vector<Vec2> path;
  Trajectory trajectory;
  // cpsm's additions:
  std::string planner;      ///< "pso", "visibility", "given"
  std::string status;       ///< PlanStatus as text
  double length = 0.0;      ///< path length
  int best_m = 0;           ///< PSO: the m of the kept path
  std::vector<std::pair<int, double>> pso_sweep;  ///< PSO: (m, best length) for feasible m
};

struct PlanFile {
  std::string format = "cpsm-plan/1";
  Workspace workspace;
  std::vector<PlanRobot> robots;
  double makespan = 0.0;
  std::string schedule;  ///< how the timing was made, e.g. "sequential"
  std::string schedule_note;
  std::optional<double> safe_time;  ///< the paper's ST the schedule honours, where one was set
  std::optional<std::uint64_t> seed;
};

class PlanFormatError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One reason a plan is malformed, with the field it concerns (`robots[2].radius`).
struct PlanProblem {
  std::string field;
  std::string message;
};

/// What makes a plan malformed, so that it cannot be verified: numbers that are not finite or
/// outside cpsm::limits, a negative radius, a speed that is not > 0, inverted bounds, polygons
/// with fewer than three points, repeated points or self-intersections, circles without a
/// positive radius, no robots, an empty, invalid or repeated robot name, an empty trajectory
/// or one whose time decreases, coordinates too large for the scene's extent. Empty when the
/// plan is well-formed. At most `max_problems` are listed.
std::vector<PlanProblem> plan_problems(const PlanFile& plan, std::size_t max_problems = 100);

std::string plan_to_json(const PlanFile& plan);
/// Reads the plan format strictly (a string where a number belongs, a duplicate key, a field of
/// the wrong type are refused) and refuses a malformed plan (plan_problems). Throws
/// PlanFormatError naming the source and the field.
PlanFile plan_from_json(const std::string& text, const std::string& source);
PlanFile load_plan(const std::string& path);

}  // namespace cpsm
