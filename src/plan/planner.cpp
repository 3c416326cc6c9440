#include <cpsm/plan/planner.hpp>

#include <algorithm>
#include <atomic>

#include <chrono>
#include <fmt/format.h>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <tbb/parallel_for.h>
#include <tbb/parallel_for_each.h>

namespace cpsm {

void PlannerOptions::validate() const {
  pso.validate();
  inflation.validate();
  if (!(visibility_budget_seconds > 0)) {
    throw std::invalid_argument("PlannerOptions.visibility_budget_seconds must be > 0");
  }
}

PlannerOptions planner_options(const PlannerSettings& s) {
  PlannerOptions o;
  o.method = s.method;
  o.pso.pso.particles = s.particles;
  o.pso.pso.iterations = s.iterations;
  o.pso.pso.inertia = s.inertia;
  o.pso.pso.cognitive = s.cognitive;
  o.pso.pso.social = s.social;
  o.pso.pso.stall_iterations = s.stall_iterations;
  o.pso.pso.seed = s.seed;
  o.pso.m_min = s.m_min;
  o.pso.m_max = s.m_max;
  return o;
}

RobotPath plan_robot(const Environment& env, Vec2 given_start, Vec2 given_goal, const PlannerOptions& options,
                     std::uint64_t seed, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  RobotPath out;
  // A start or goal inside the inflation's excess (clear exactly, blocked conservatively) is
  // left by a short exactly-checked step to the nearest free point; the planners plan between
  // free points.
  const std::optional<Vec2> free_start = env.free_point_near(given_start);
  const std::optional<Vec2> free_goal = env.free_point_near(given_goal);
  const Vec2 start = free_start.value_or(given_start), goal = free_goal.value_or(given_goal);
  auto run_pso = [&] {
    PsoPlannerParams params = options.pso;
    params.pso.seed = seed;
    PsoPathResult r = plan_pso(env, start, goal, params, termination);
    out.method = "pso";
    out.status = r.status;
    out.path = r.path;
    out.length = r.length;
    out.pso = std::move(r);
  };
  auto run_visibility = [&](const Termination& t) {
    VisibilityResult r = plan_visibility(env, start, goal, t);
    out.method = "visibility";
    out.status = r.status;
    out.path = std::move(r.path);
    out.length = r.length;
    if (r.status == PlanStatus::kOptimal) out.optimal_length = r.length;
  };
  switch (options.method) {
    case PlannerMethod::kPso: run_pso(); break;
    case PlannerMethod::kVisibility: run_visibility(termination); break;
    case PlannerMethod::kAuto: {
      // The exact planner first: on the maps cpsm targets it is both faster and shorter than PSO.
      // PSO stands in only where the visibility search runs out of its budget.
      run_visibility(termination.within(options.visibility_budget_seconds));
      if (out.status == PlanStatus::kTimeout && !termination.should_stop()) run_pso();
      break;
    }
  }
  if (has_path(out.status) && !out.path.empty()) {
    if (!(start == given_start)) {
      out.path.insert(out.path.begin(), given_start);
      out.length += distance(given_start, start);
    }
    if (!(goal == given_goal)) {
      out.path.push_back(given_goal);
      out.length += distance(goal, given_goal);
    }
    if (out.optimal_length) out.optimal_length = out.length;
  }
  out.cut = termination.should_stop();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

struct Environments::Slot {
  std::once_flag once;
  std::optional<Environment> env;
};

Environments::Environments(const Workspace& workspace, const std::vector<double>& radii, const InflationParams& inflation)
    : workspace_(std::make_shared<const Workspace>(workspace)), inflation_(inflation) {
  for (const double r : radii) slots_.try_emplace(r, std::make_unique<Slot>());
}
Environments::Environments(Environments&&) noexcept = default;
Environments& Environments::operator=(Environments&&) noexcept = default;
Environments::~Environments() = default;

const Environment& Environments::at(double radius) const {
  const auto it = slots_.find(radius);
  if (it == slots_.end()) throw std::out_of_range(fmt::format("Environments: no environment for radius {}", radius));
  Slot& slot = *it->second;
  std::call_once(slot.once, [&] { slot.env.emplace(*workspace_, radius, inflation_); });
  return *slot.env;
}

std::vector<double> Environments::radii() const {
  std::vector<double> out;
  for (const auto& [radius, slot] : slots_) out.push_back(radius);
  return out;
}

std::map<double, const Environment*> Environments::all() const {
  const std::vector<double> radii = this->radii();
  tbb::parallel_for_each(radii.begin(), radii.end(), [&](double radius) { at(radius); });
  std::map<double, const Environment*> out;
  for (const double radius : radii) out.emplace(radius, &at(radius));
  return out;
}

Environments build_environments(const Scenario& scenario, const InflationParams& inflation) {
  std::vector<double> radii;
  for (const Robot& r : scenario.robots) radii.push_back(r.radius);
  return Environments(scenario.workspace, radii, inflation);
}

std::vector<RobotPath> plan_paths(const Scenario& scenario, const PlannerOptions& options,
                                  const Termination& termination, const ProgressFn& progress) {
  options.validate();
  return plan_paths(scenario, options, build_environments(scenario, options.inflation), termination, progress);
}

std::vector<RobotPath> plan_paths(const Scenario& scenario, const PlannerOptions& options,
                                  const Environments& environments, const Termination& termination,
                                  const ProgressFn& progress) {
  options.validate();
  std::vector<RobotPath> paths(scenario.robots.size());
  std::atomic<std::size_t> finished{0};
  auto report = [&] {
    const std::size_t done = ++finished;
    if (progress) progress({"planning", done, scenario.robots.size()});
  };
  tbb::parallel_for(std::size_t{0}, scenario.robots.size(), [&](std::size_t i) {
    const Robot& robot = scenario.robots[i];
    if (robot.path) {
      paths[i].method = "given";
      paths[i].status = PlanStatus::kGiven;
      paths[i].path = *robot.path;
      paths[i].length = path_length(*robot.path);
      report();
      return;
    }
    paths[i] = plan_robot(environments.at(robot.radius), robot.start, robot.goal, options,
                          mix_seed(options.pso.pso.seed, i), termination);
    report();
  });
  return paths;
}

}  // namespace cpsm
