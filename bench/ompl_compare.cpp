// cpsm's planners against OMPL 1.5's RRT* and Informed RRT* on the same seeded 300x200 scenes,
// with the same exact collision test (cpsm's Environment) behind OMPL's state and motion
// validators. Time to a path within 1% of the exact optimum (the visibility graph's length),
// median over the scenes. Writes CSV to stdout.  Run: build/bench/ompl_compare [scenes] [budget_s]
#include <cpsm/plan/planner.hpp>
#include <fmt/format.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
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

struct Outcome {
  double seconds = -1;  // time to within 1% (-1: not reached in the budget)
  double ratio = 0;     // final length / optimum
};

template <typename Planner>
Outcome run_ompl(const Environment& env, const Scenario& s, double optimum, double budget, unsigned seed) {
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
  objective->setCostThreshold(ob::Cost(optimum * 1.01));
  pdef->setOptimizationObjective(objective);
  auto planner = std::make_shared<Planner>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const auto t0 = std::chrono::steady_clock::now();
  planner->solve(ob::timedPlannerTerminationCondition(budget));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Outcome out;
  if (pdef->hasExactSolution()) {
    const double len = pdef->getSolutionPath()->as<og::PathGeometric>()->length();
    out.ratio = len / optimum;
    if (out.ratio <= 1.01) out.seconds = elapsed;
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 20;
  const double budget = argc > 2 ? std::atof(argv[2]) : 2.0;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::cout << "scene,planner,seconds_to_1pct,final_ratio\n";
  std::vector<double> t_auto, t_pso, t_irrt, t_rrt;
  int ok_auto = 0, ok_pso = 0, ok_irrt = 0, ok_rrt = 0;
  for (int seed = 1; seed <= count; ++seed) {
    const Scenario s = scenes::random_cluttered_scene(seed);
    const Environment env(s.workspace, 0.0);
    const double optimum = scenes::reference_path(s).length;
    auto timed = [&](PlannerMethod method) {
      PlannerOptions o;
      o.method = method;
      const auto t0 = std::chrono::steady_clock::now();
      const RobotPath p = plan_robot(env, s.robots[0].start, s.robots[0].goal, o, 1);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return Outcome{p.length / optimum <= 1.01 ? sec : -1, p.length / optimum};
    };
    const Outcome a = timed(PlannerMethod::kAuto), p = timed(PlannerMethod::kPso);
    const Outcome i = run_ompl<og::InformedRRTstar>(env, s, optimum, budget, seed);
    const Outcome r = run_ompl<og::RRTstar>(env, s, optimum, budget, seed);
    for (const auto& [name, o, times, ok] :
         {std::tuple{"cpsm-auto", a, &t_auto, &ok_auto}, std::tuple{"cpsm-pso", p, &t_pso, &ok_pso},
          std::tuple{"ompl-informed-rrtstar", i, &t_irrt, &ok_irrt}, std::tuple{"ompl-rrtstar", r, &t_rrt, &ok_rrt}}) {
      std::cout << fmt::format("{},{},{:.6f},{:.5f}\n", seed, name, o.seconds, o.ratio);
      if (o.seconds >= 0) {
        times->push_back(o.seconds);
        ++*ok;
      }
    }
  }
  std::cerr << fmt::format("\n| planner | within 1% of optimum | median time to 1% (s) |\n|---|---|---|\n");
  for (const auto& [name, times, ok] : {std::tuple{"cpsm auto (default)", &t_auto, ok_auto},
                                         std::tuple{"cpsm pso (paper's parameters)", &t_pso, ok_pso},
                                         std::tuple{"OMPL Informed RRT*", &t_irrt, ok_irrt},
                                         std::tuple{"OMPL RRT*", &t_rrt, ok_rrt}}) {
    std::cerr << fmt::format("| {} | {} of {} | {:.6f} |\n", name, ok, count, median(*times));
  }
  return 0;
}
