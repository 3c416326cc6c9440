// Speed of the free-space queries and the planners with the paper's parameters.
// Run: build/bench/cpsm_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/solve.hpp>
#include <tbb/global_control.h>

#include <random>

#include "scenes.hpp"

namespace cpsm {
namespace {

void BM_SegmentFree(benchmark::State& state) {
  const int polygons = static_cast<int>(state.range(0));
  const Workspace ws = polygons == 0 ? scenes::random_cluttered_scene(1).workspace
                                     : scenes::random_obstacle_field(7, 1000, 1000, polygons, 6, 12);
  const Environment env(ws, 1.0);
  std::mt19937_64 rng(1);
  const double w = ws.bounds.width(), h = ws.bounds.height();
  std::uniform_real_distribution<double> ux(0, w), uy(0, h), step(-0.1, 0.1);
  std::vector<std::pair<Vec2, Vec2>> segments;
  for (int i = 0; i < 4096; ++i) {  // PSO-like segments: about a tenth of the field long
    const Vec2 a{ux(rng), uy(rng)};
    segments.push_back({a, a + Vec2{step(rng) * w, step(rng) * h}});
  }
  std::size_t i = 0, free = 0;
  for (auto _ : state) {
    const auto& [a, b] = segments[i++ & 4095];
    free += env.segment_free(a, b);
  }
  benchmark::DoNotOptimize(free);
  state.counters["edges"] = static_cast<double>(env.edge_count());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SegmentFree)->Arg(0)->Arg(100)->Arg(1000);

void BM_PsoOneRobot(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const Scenario s = scenes::random_cluttered_scene(static_cast<std::uint64_t>(state.range(0)));
  const Environment env(s.workspace, 0.0);
  PlannerOptions options;
  options.method = PlannerMethod::kPso;  // n = 100, time_max = 500, m = 2..22
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    const RobotPath p = plan_robot(env, s.robots[0].start, s.robots[0].goal, options, 1);
    evaluations += p.pso->evaluations;
  }
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PsoOneRobot)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_VisibilityOneRobot(benchmark::State& state) {
  const Scenario s = scenes::random_cluttered_scene(static_cast<std::uint64_t>(state.range(0)));
  const Environment env(s.workspace, 0.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(plan_visibility(env, s.robots[0].start, s.robots[0].goal));
  }
}
BENCHMARK(BM_VisibilityOneRobot)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cpsm



namespace cpsm {
namespace {

/// N robots on straight given paths across a square sized for a constant density, radius 1.
void BM_ScheduleGivenPaths(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double side = 40.0 * std::sqrt(static_cast<double>(n));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, side);
  std::vector<PathGeometry> robots;
  std::vector<MotionLimits> limits;
  std::vector<Vec2> starts, goals;
  while (static_cast<int>(robots.size()) < n) {
    const Vec2 a{u(rng), u(rng)}, b{u(rng), u(rng)};
    bool ok = distance(a, b) > side / 4;
    for (std::size_t k = 0; k < starts.size() && ok; ++k) {
      ok = distance(a, starts[k]) > 3 && distance(b, goals[k]) > 3 && distance(a, goals[k]) > 3 && distance(b, starts[k]) > 3;
    }
    if (!ok) continue;
    starts.push_back(a);
    goals.push_back(b);
    robots.push_back(PathGeometry::of({a, b}, 1.0));
    limits.push_back({1.0, std::nullopt});
  }
  std::size_t zones = 0;
  for (auto _ : state) {
    const ScheduleResult r = schedule_paths(robots, limits, {});
    zones = r.zones.size();
    benchmark::DoNotOptimize(r.makespan);
  }
  state.counters["zones"] = static_cast<double>(zones);
}
BENCHMARK(BM_ScheduleGivenPaths)->Arg(10)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);

/// Issue 10's speed goal: 100 robots on a perfect 128 x 128 maze (the tests' family, map = the
/// argument) by `solve` at a 1 s limit, `auto` as a user runs it. Counters: solved (1, or 0
/// where the limit cut it), the lattice planner's first plan's seconds and its repair's
/// neighbourhoods.
void BM_Maze100AtOneSecond(benchmark::State& state) {
  scenes::MapfParams p;
  p.robots = 100;
  p.seed = static_cast<std::uint64_t>(state.range(0));
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, p);
  SolveOptions options;
  options.time_limit = 1.0;
  SolveResult r;
  for (auto _ : state) {
    r = solve(s, options);
    benchmark::DoNotOptimize(r.status);
  }
  state.counters["solved"] = r.status == SolveStatus::kSolved ? 1 : 0;
  state.counters["lattice_plan_s"] = r.space_time ? r.space_time->lattice_plan_seconds : 0.0;
  state.counters["neighbourhoods"] = r.space_time ? static_cast<double>(r.space_time->lattice_repair_iterations) : 0.0;
}
BENCHMARK(BM_Maze100AtOneSecond)->DenseRange(1, 24)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace cpsm
BENCHMARK_MAIN();
