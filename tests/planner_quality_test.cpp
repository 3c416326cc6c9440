// The Must-show of the single-robot planners: on seeded random 300x200 cluttered scenes and on
// U-traps, the default planner is within 1% of the exact shortest path everywhere, the paper's
// PSO within 2% wherever the shortest path is monotone along S->G, every path collision-free.
#include <cpsm/plan/assemble.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>
#include <tbb/parallel_for.h>

#include "scenes.hpp"

namespace cpsm {
namespace {

void expect_collision_free(const Scenario& scenario, const RobotPath& path) {
  const PlanFile plan = sequential_plan(scenario, {path});
  const VerifyReport report = verify_plan(plan);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.violations.front().message);
}

struct Outcome {
  double pso_ratio = 0, auto_ratio = 0;
  bool monotone = false;
};

Outcome run_scene(const Scenario& scenario) {
  const scenes::Reference ref = scenes::reference_path(scenario);
  EXPECT_GT(ref.length, 0);
  const Robot& r = scenario.robots[0];
  const Environment env(scenario.workspace, r.radius);
  Outcome out;
  out.monotone = ref.monotone;
  PlannerOptions auto_options;  // the defaults: auto, the paper's PSO parameters
  const RobotPath a = plan_robot(env, r.start, r.goal, auto_options, 1);
  EXPECT_TRUE(has_path(a.status));
  out.auto_ratio = a.length / ref.length;
  expect_collision_free(scenario, a);
  PlannerOptions pso_options;
  pso_options.method = PlannerMethod::kPso;
  const RobotPath p = plan_robot(env, r.start, r.goal, pso_options, 1);
  if (has_path(p.status)) {
    out.pso_ratio = p.length / ref.length;
    expect_collision_free(scenario, p);
  }
  return out;
}

TEST(PlannerQuality, RandomClutteredScenes) {
  std::vector<double> pso;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scenario scenario = scenes::random_cluttered_scene(seed);
    const Outcome o = run_scene(scenario);
    EXPECT_LE(o.auto_ratio, 1.01) << "seed " << seed;
    if (o.monotone) {
      EXPECT_GT(o.pso_ratio, 0) << "PSO found no path, seed " << seed;
      // The issue: within 2% on every monotone scene (measured: worst +1.7%, seed 15, whose
      // shortest path threads a 3.5-wide opening next to the start).
      EXPECT_LE(o.pso_ratio, 1.02) << "PSO, seed " << seed;
      pso.push_back(o.pso_ratio);
    }
    std::cout << fmt::format("scene {:2}: auto {:.4f}  pso {:.4f}  monotone {}\n", seed, o.auto_ratio,
                             o.pso_ratio, o.monotone);
  }
  std::sort(pso.begin(), pso.end());
  ASSERT_FALSE(pso.empty());
  const double median = pso[pso.size() / 2];
  const auto within2 = std::count_if(pso.begin(), pso.end(), [](double r) { return r <= 1.02; });
  std::cout << fmt::format("PSO: median {:.4f}, worst {:.4f}, {} of {} within 2%\n", median,
                           pso.back(), within2, pso.size());
  EXPECT_LE(median, 1.01);
  EXPECT_EQ(within2, static_cast<long>(pso.size()));
}

TEST(PlannerQuality, UTrapScenes) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Scenario scenario = scenes::u_trap_scene(seed);
    const Outcome o = run_scene(scenario);
    EXPECT_FALSE(o.monotone);
    EXPECT_LE(o.auto_ratio, 1.01) << "seed " << seed;
    std::cout << fmt::format("u-trap {}: auto {:.4f}  pso {:.4f}\n", seed, o.auto_ratio, o.pso_ratio);
  }
}

TEST(Environments, BuiltOnFirstUseOncePerRadiusFromAnyThread) {
  // A fleet of four radii (one of them 0, two robots sharing one) on a cluttered map: one
  // environment per distinct radius, built when first asked for, the same one for every thread
  // that asks at once, equal to one built directly; none for a radius no robot has.
  const std::vector<double> radii{0.0, 0.8, 2.5, 6.0};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Scenario s = scenes::random_cluttered_scene(seed);
    const Robot first = s.robots.front();
    s.robots.clear();
    for (std::size_t k = 0; k < 5; ++k) {
      Robot r = first;
      r.name = fmt::format("r{}", k);
      r.radius = radii[k % radii.size()];
      s.robots.push_back(r);
    }
    const Environments envs = build_environments(s, {});
    EXPECT_EQ(envs.radii(), radii) << seed;
    EXPECT_THROW(envs.at(1.0), std::out_of_range);
    std::vector<const Environment*> seen(64);
    tbb::parallel_for(std::size_t{0}, seen.size(), [&](std::size_t i) { seen[i] = &envs.at(radii[i % radii.size()]); });
    for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], &envs.at(radii[i % radii.size()])) << i;
    const auto all = envs.all();
    ASSERT_EQ(all.size(), radii.size());
    for (const double r : radii) {
      EXPECT_EQ(all.at(r), &envs.at(r));
      const Environment direct(s.workspace, r);
      EXPECT_EQ(envs.at(r).corners().size(), direct.corners().size()) << r;
      EXPECT_EQ(envs.at(r).inflated_obstacles().size(), direct.inflated_obstacles().size()) << r;
      EXPECT_EQ(envs.at(r).radius(), r);
    }
    // Moved, the environments stay where they were.
    const Environment* before = &envs.at(radii[1]);
    Environments moved = build_environments(s, {});
    const Environment* built = &moved.at(radii[1]);
    const Environments kept = std::move(moved);
    EXPECT_EQ(&kept.at(radii[1]), built);
    EXPECT_NE(before, built);
  }
}

}  // namespace
}  // namespace cpsm
