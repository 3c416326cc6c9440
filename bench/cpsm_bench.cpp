// Speed of the free-space queries and the planners with the paper's parameters.
// Run: build/bench/cpsm_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <cpsm/plan/planner.hpp>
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

BENCHMARK_MAIN();
