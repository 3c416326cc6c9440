#pragma once
// The whole method: a path for every robot (the paper's Step 1), a schedule by CPSM (Step 2),
// and, beyond the paper, path repair where no schedule can exist for the paths as planned (two
// robots meeting head-on where neither can wait out of the other's way): one robot of the pair is
// replanned around the other's path, the cheaper of the two, and the schedule is made again.
#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/scheduler.hpp>

namespace cpsm {

struct SolveOptions {
  PlannerOptions planner;
  ScheduleParams schedule;
  bool repair = true;
  int max_repairs = -1;  ///< -1: twice the number of robots
  /// After a schedule is found: try rerouting one robot of a long head-on shared stretch around
  /// the other (side by side), keeping each change only if the makespan drops (or stays while the
  /// robots' total travel and waiting time drops). Attempts, >= 0; -1: twice the number of robots. Needs `repair`.
  int improvement_attempts = -1;
  /// Hears of each robot planned, the scheduling, and each repair (thread-safe, see progress.hpp).
  ProgressFn progress;
};

struct Repair {
  std::size_t robot = 0;        ///< rerouted
  std::size_t around = 0;       ///< the robot it was rerouted around
  double old_length = 0, new_length = 0;
  bool optional = false;        ///< made to shorten the makespan, not because no schedule existed
};

enum class SolveStatus { kSolved, kNoPath, kNoSchedule };

struct SolveResult {
  SolveStatus status = SolveStatus::kSolved;
  std::vector<RobotPath> paths;
  ScheduleResult schedule;
  std::vector<Repair> repairs;
  std::string message;
  std::vector<std::size_t> culprits;
  Vec2 where;
};

SolveResult solve(const Scenario& scenario, const SolveOptions& options);

/// The geometry and limits of each robot on its current path.
std::vector<PathGeometry> path_geometries(const Scenario& scenario, const std::vector<RobotPath>& paths);
std::vector<MotionLimits> motion_limits(const Scenario& scenario);

}  // namespace cpsm
