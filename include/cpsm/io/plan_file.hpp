#pragma once
// The plan format (docs/FORMATS.md) as data, with its JSON reader and writer. The
// fields of the spec come first; cpsm's own additions (planner, status, the PSO sweep, the
// schedule's kind) are optional and ignored by other tools.
#include <cpsm/geometry/trajectory.hpp>
#include <cpsm/geometry/workspace.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpsm {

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

/// cpsm's `project` section: the paper's project diagram of the solved schedule (Tables II-IV:
/// nodes with their earliest and latest times, activities with total float and the modified late
/// time MLT, the critical path) and the passing order at every conflict zone. Robots are named.
struct PlanProject {
  struct Node {
    std::string name;
    Vec2 at;
    std::vector<std::string> robots;
    double et = 0.0, lt = 0.0;  ///< ET, LT (Definitions 3, 4)
    std::string place{};        ///< events: the meeting node ("A" for event "A/2"); else empty
  };
  struct Activity {
    std::string robot, from, to;  ///< robot name, node names
    double duration = 0.0;
    double total_float = 0.0;     ///< TF (Definition 7)
    double mlt_from = 0.0;        ///< MLT of the robot at `from` (Definition 9)
    double wait = 0.0;            ///< events: the schedule's waiting over the stretch
  };
  /// Events: the robot at `to` passes the node `lag` after the one at `from`.
  struct Order {
    std::string from, to;
    double lag = 0.0;
  };
  /// "nodes": the paper's node diagram; "events": the solved schedule's event network, where
  /// the node diagram cannot give one consistent set of times (docs/FORMATS.md).
  std::string kind = "nodes";
  struct Passing {
    std::array<std::string, 2> robots;  ///< first, then second
    Vec2 at;                            ///< the zone's crossing point
    std::array<double, 2> times{};      ///< when each passes it
    bool forced = false;                ///< only this order was possible
  };
  std::vector<Node> nodes;
  std::vector<Activity> activities;
  std::vector<std::string> critical_path;  ///< node names
  std::string critical_robot;
  double project_time = 0.0;
  bool case5_corrected = false;
  std::vector<Passing> passing;
  std::vector<Order> orders;  ///< events only
};

struct PlanFile {
  std::string format = "cpsm-plan/1";
  /// The cpsm version that wrote the plan (cpsm's addition; empty: not written).
  std::string cpsm_version;
  Workspace workspace;
  std::vector<PlanRobot> robots;
  double makespan = 0.0;
  std::string schedule;  ///< how the timing was made, e.g. "sequential"
  std::string schedule_note;
  std::optional<double> safe_time;  ///< the paper's ST the schedule honours, where one was set
  std::optional<std::uint64_t> seed;
  /// cpsm's additions, written after the spec's fields when set.
  std::optional<PlanProject> project;
  /// Whether the continuous-time verifier passed the plan (false only for the paper's node
  /// model, whose plans may touch between nodes).
  std::optional<bool> collision_free;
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
/// Writes plan_to_json(plan) to `path` as every cpsm output is written (io/output.hpp: checked,
/// to an exclusive temporary, flushed, renamed into place). Throws OutputError.
void save_plan(const PlanFile& plan, const std::string& path);

}  // namespace cpsm
