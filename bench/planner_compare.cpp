// cpsm's planners against OMPL 1.5's RRT*, Informed RRT*, BIT* and PRM* on the same seeded
// scenes with the same exact collision test (cpsm's Environment behind OMPL's state and motion
// validators), one core. For every scene and planner: final length / exact optimum (the
// visibility graph's length) and the time to a path within 5% and within 1% of it. An OMPL
// planner runs once per threshold (it stops as soon as its path is good enough); cpsm's planners
// are not anytime and run once. Writes CSV to stdout.
//   build/bench/planner_compare [budget_seconds]   (5x the budget on the large maps)
#include <cpsm/plan/planner.hpp>
#include <fmt/format.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <tbb/global_control.h>

#include <chrono>
#include <functional>
#include <iostream>

#include "scenes.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace cpsm;

namespace {

Vec2 as_vec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1]};
}

class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, const Environment& env) : ob::MotionValidator(si), env_(env) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    return env_.segment_free(as_vec(a), as_vec(b));
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    if (checkMotion(a, b)) return true;
    si_->copyState(last.first, a);  // conservative: the last valid point is the start
    last.second = 0.0;
    return false;
  }

 private:
  const Environment& env_;
};

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

struct Run {
  double seconds = -1;  ///< time until it stopped with a path within the threshold, -1: not reached
  double ratio = 0;     ///< its final length / optimum, 0: no path
};

Run run_ompl(const PlannerFactory& make, const Environment& env, const Scenario& s, double optimum,
             double threshold, double budget, unsigned seed) {
  ompl::RNG::setSeed(seed);
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, s.workspace.bounds.min.x);
  bounds.setHigh(0, s.workspace.bounds.max.x);
  bounds.setLow(1, s.workspace.bounds.min.y);
  bounds.setHigh(1, s.workspace.bounds.max.y);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&env](const ob::State* st) { return env.point_free(as_vec(st)); });
  si->setMotionValidator(std::make_shared<SegmentValidator>(si, env));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  start[0] = s.robots[0].start.x;
  start[1] = s.robots[0].start.y;
  goal[0] = s.robots[0].goal.x;
  goal[1] = s.robots[0].goal.y;
  pdef->setStartAndGoalStates(start, goal);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(optimum * threshold));
  pdef->setOptimizationObjective(objective);
  ob::PlannerPtr planner = make(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const auto t0 = std::chrono::steady_clock::now();
  planner->solve(ob::timedPlannerTerminationCondition(budget));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Run out;
  if (pdef->hasExactSolution()) {
    out.ratio = pdef->getSolutionPath()->as<og::PathGeometric>()->length() / optimum;
    if (out.ratio <= threshold + 1e-12) out.seconds = elapsed;
  }
  return out;
}

struct SceneCase {
  std::string kind;
  int seed;
  Scenario scenario;
};

std::vector<SceneCase> scene_set() {
  std::vector<SceneCase> out;
  for (int seed = 1; seed <= 20; ++seed) out.push_back({"random", seed, scenes::random_cluttered_scene(seed)});
  scenes::ClutterParams dense;
  dense.min_polygons = 40;
  dense.max_polygons = 60;
  dense.min_size = 6;
  dense.max_size = 16;
  dense.min_detour = 1.0;
  dense.max_detour = 1e9;
  for (int seed = 1; seed <= 10; ++seed) out.push_back({"cluttered", seed, scenes::random_cluttered_scene(100 + seed, dense)});
  for (int seed = 1; seed <= 5; ++seed) out.push_back({"u-trap", seed, scenes::u_trap_scene(seed)});
  for (int seed = 1; seed <= 5; ++seed) out.push_back({"narrow", seed, scenes::narrow_passage_scene(seed)});
  for (int seed = 1; seed <= 3; ++seed) out.push_back({"large", seed, scenes::large_map_scene(seed, 300)});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 2.0;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<std::pair<std::string, PlannerFactory>> ompl_planners = {
      {"ompl-rrtstar", [](const ob::SpaceInformationPtr& si) { return std::make_shared<og::RRTstar>(si); }},
      {"ompl-informed-rrtstar", [](const ob::SpaceInformationPtr& si) { return std::make_shared<og::InformedRRTstar>(si); }},
      {"ompl-bitstar", [](const ob::SpaceInformationPtr& si) { return std::make_shared<og::BITstar>(si); }},
      {"ompl-prmstar", [](const ob::SpaceInformationPtr& si) { return std::make_shared<og::PRMstar>(si); }},
  };
  std::cout << fmt::format("# OMPL {}.{}.{}, budget {} s per run (x5 on large maps), one core\n", OMPL_MAJOR_VERSION,
                           OMPL_MINOR_VERSION, OMPL_PATCH_VERSION, budget);
  std::cout << "kind,scene,edges,planner,final_ratio,seconds_to_5pct,seconds_to_1pct,seconds\n";
  for (const SceneCase& c : scene_set()) {
    const Scenario& s = c.scenario;
    const Environment env(s.workspace, 0.0);
    const double optimum = scenes::reference_path(s).length;
    const double limit = c.kind == "large" ? 5 * budget : budget;
    std::size_t edges = 0;
    for (const Region& region : env.inflated_obstacles()) edges += region.outer.size();
    auto row = [&](const std::string& planner, double ratio, double t5, double t1, double seconds) {
      std::cout << fmt::format("{},{},{},{},{:.6f},{:.6f},{:.6f},{:.6f}\n", c.kind, c.seed, edges, planner, ratio, t5,
                               t1, seconds);
      std::cout.flush();
    };
    for (const auto& [name, method] : {std::pair{"cpsm-auto", PlannerMethod::kAuto},
                                       std::pair{"cpsm-visibility", PlannerMethod::kVisibility},
                                       std::pair{"cpsm-pso", PlannerMethod::kPso}}) {
      PlannerOptions o;
      o.method = method;
      const auto t0 = std::chrono::steady_clock::now();
      const RobotPath p = plan_robot(env, s.robots[0].start, s.robots[0].goal, o, 1);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double ratio = has_path(p.status) ? p.length / optimum : 0.0;
      const bool found = ratio > 0;
      row(name, ratio, found && ratio <= 1.05 ? sec : -1, found && ratio <= 1.01 ? sec : -1, sec);
    }
    for (const auto& [name, make] : ompl_planners) {
      const auto t0 = std::chrono::steady_clock::now();
      const Run five = run_ompl(make, env, s, optimum, 1.05, limit, c.seed);
      const Run one = run_ompl(make, env, s, optimum, 1.01, limit, c.seed);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      row(name, one.ratio, five.seconds, one.seconds, sec);
    }
  }
  return 0;
}
