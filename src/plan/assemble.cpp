#include <cpsm/plan/assemble.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/version.hpp>

#include <stdexcept>

namespace cpsm {

namespace {

PlanFile skeleton(const Scenario& scenario, const std::vector<RobotPath>& paths, bool every_robot_planned) {
  if (paths.size() > scenario.robots.size() || (every_robot_planned && paths.size() != scenario.robots.size())) {
    throw std::invalid_argument("plan_skeleton: sizes");
  }
  PlanFile plan;
  plan.cpsm_version = kVersion;
  plan.workspace = scenario.workspace;
  plan.seed = scenario.planner.seed;
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    const Robot& r = scenario.robots[i];
    const bool planned = i < paths.size() && has_path(paths[i].status) && paths[i].path.size() >= 2;
    if (!planned && every_robot_planned) throw std::invalid_argument("plan_skeleton: robot without a path");
    PlanRobot out;
    out.name = r.name;
    out.radius = r.radius;
    out.max_speed = r.max_speed;
    out.max_accel = r.max_accel;
    out.start = r.start;
    out.goal = r.goal;
    if (!every_robot_planned) out.trajectory = {{0.0, r.start}};  // standing at the start
    if (!planned) {
      out.path = {r.start};
      out.status = i < paths.size() ? to_string(paths[i].status) : "not_planned";
      plan.robots.push_back(std::move(out));
      continue;
    }
    const RobotPath& p = paths[i];
    out.path = p.path;
    out.planner = p.method;
    out.status = to_string(p.status);
    out.length = p.length;
    if (p.pso) {
      out.best_m = p.pso->best_m;
      for (const PsoSweepPoint& sweep : p.pso->sweep) {
        if (sweep.feasible) out.pso_sweep.emplace_back(sweep.m, sweep.length);
      }
    }
    plan.robots.push_back(std::move(out));
  }
  return plan;
}

}  // namespace

PlanFile plan_skeleton(const Scenario& scenario, const std::vector<RobotPath>& paths) {
  return skeleton(scenario, paths, true);
}

PlanFile planned_so_far(const Scenario& scenario, const std::vector<RobotPath>& paths) {
  return skeleton(scenario, paths, false);
}

PlanFile timed_plan(const Scenario& scenario, const std::vector<RobotPath>& paths,
                    const std::vector<Trajectory>& trajectories, std::string schedule,
                    std::string note) {
  PlanFile plan = plan_skeleton(scenario, paths);
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    plan.robots[i].trajectory = trajectories.at(i);
    plan.makespan = std::max(plan.makespan, trajectories[i].back().t);
  }
  plan.schedule = std::move(schedule);
  plan.schedule_note = std::move(note);
  return plan;
}

PlanFile sequential_plan(const Scenario& scenario, const std::vector<RobotPath>& paths) {
  PlanFile plan = plan_skeleton(scenario, paths);
  double clock = 0.0;
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    PlanRobot& r = plan.robots[i];
    r.trajectory = time_path(r.path, {r.max_speed, r.max_accel}, clock);
    // Waiting at the start until its turn: the first knot is at `clock` (the format's "waits at
    // its first knot before the first time").
    clock = r.trajectory.back().t;
    plan.makespan = std::max(plan.makespan, clock);
  }
  plan.schedule = plan.robots.size() > 1 ? "sequential" : "single";
  plan.schedule_note = plan.robots.size() > 1
                           ? "robots move one after another in scenario order, each leaving when "
                             "the previous one has arrived"
                           : "one robot at full speed";
  return plan;
}

}  // namespace cpsm
