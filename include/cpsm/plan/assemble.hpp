#pragma once
// Turns planned paths and their trajectories into a plan file (solve does this for a scheduled
// team); sequential_plan sends robots one after another, for single-robot checks.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/planner.hpp>

namespace cpsm {

/// The plan's robots with their paths and cpsm's per-robot extras, no trajectory yet.
PlanFile plan_skeleton(const Scenario& scenario, const std::vector<RobotPath>& paths);
/// What was planned when solving stopped short, for a picture of the failure: every robot, with
/// its path where it has one (else its start alone), standing at its start (no schedule).
PlanFile planned_so_far(const Scenario& scenario, const std::vector<RobotPath>& paths);
/// The plan with the given trajectories (one per robot) and makespan.
PlanFile timed_plan(const Scenario& scenario, const std::vector<RobotPath>& paths,
                    const std::vector<Trajectory>& trajectories, std::string schedule,
                    std::string note);
/// Sequential schedule: robot k leaves when robot k-1 has arrived.
PlanFile sequential_plan(const Scenario& scenario, const std::vector<RobotPath>& paths);

}  // namespace cpsm
