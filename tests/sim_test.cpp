// Execution under delays: robots wait for the plan's passing orders, not for clock times. Every
// executed plan is checked by the independent continuous-time verifier.
#include <cpsm/plan/assemble.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/sim/simulate.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <fmt/format.h>
#include <random>

#include "plan/lattice.hpp"
#include "scenes.hpp"

namespace cpsm {
namespace {

PlanFile solved_plan(const Scenario& s) {
  const SolveResult r = solve(s, {});
  EXPECT_EQ(r.status, SolveStatus::kSolved) << r.message;
  return r.plan.value_or(PlanFile{});
}

void expect_good_execution(const PlanFile& plan, const SimulationResult& sim, const std::string& what) {
  ASSERT_EQ(sim.status, SimulationStatus::kCompleted) << what << ": " << sim.message;
  const VerifyReport report = verify_plan(sim.executed);
  EXPECT_TRUE(report.ok()) << what << ": " << (report.ok() ? "" : report.violations.front().message);
  for (std::size_t r = 0; r < plan.robots.size(); ++r) {
    EXPECT_EQ(sim.executed.robots[r].trajectory.back().p, plan.robots[r].goal) << what << " robot " << r;
  }
}

TEST(Simulate, ParsesDelays) {
  const Delay d = parse_delay("r2:15@40");
  EXPECT_EQ(d.robot, "r2");
  EXPECT_EQ(d.duration, 15);
  EXPECT_EQ(d.at, 40);
  EXPECT_EQ(parse_delay("a:b:2.5@0").robot, "a:b");
  for (const char* bad : {"r2", "r2:15", "r2@40", ":15@40", "r2:x@40", "r2:15@-1", "r2:15@40s", "r2@40:15"}) {
    EXPECT_THROW(parse_delay(bad), std::invalid_argument) << bad;
  }
}

TEST(Simulate, WithoutDelaysNoRobotIsLater) {
  const Scenario s = scenes::random_team(3, 20);
  const PlanFile plan = solved_plan(s);
  const SimulationResult sim = simulate(plan);
  expect_good_execution(plan, sim, "no delay");
  EXPECT_EQ(sim.orders_inferred, 0u);  // cpsm's own plans state every order exactly
  for (std::size_t r = 0; r < plan.robots.size(); ++r) {
    EXPECT_LE(sim.arrival[r], sim.planned_arrival[r] + 1e-6) << r;
  }
}

TEST(Simulate, TheDelayedRobotIsLateAndOthersWaitForIt) {
  // Two robots crossing at right angles; the first to the crossing stops just before it.
  Scenario s;
  s.workspace.bounds = {{0, 0}, {100, 100}};
  for (auto [name, start, goal] : {std::tuple{"a", Vec2{0, 50}, Vec2{100, 50}}, std::tuple{"b", Vec2{50, 0}, Vec2{50, 100}}}) {
    Robot r;
    r.name = name;
    r.start = start;
    r.goal = goal;
    r.radius = 2;
    s.robots.push_back(r);
  }
  validate(s);
  const PlanFile plan = solved_plan(s);
  const SimulationResult base = simulate(plan);
  const std::size_t first = plan.robots[0].trajectory.back().t <= plan.robots[1].trajectory.back().t ? 0 : 1;
  SimulateOptions options;
  options.delays = {{plan.robots[first].name, 40.0, 30.0}};
  const SimulationResult sim = simulate(plan, options);
  expect_good_execution(plan, sim, "one delay");
  ASSERT_EQ(sim.delays.size(), 1u);
  EXPECT_TRUE(sim.delays[0].effective);
  EXPECT_NEAR(sim.arrival[first], base.arrival[first] + 30.0, 1e-6);
  // The other robot kept the order: it waited, so it also arrives later than without the delay.
  EXPECT_GT(sim.arrival[1 - first], base.arrival[1 - first] + 1.0);
  EXPECT_GT(sim.makespan, base.makespan);
  // A delay after arrival changes nothing.
  options.delays = {{plan.robots[first].name, 1000.0, 30.0}};
  const SimulationResult late = simulate(plan, options);
  EXPECT_FALSE(late.delays[0].effective);
  EXPECT_NEAR(late.makespan, base.makespan, 1e-9);
  options.delays = {{"nobody", 1.0, 1.0}};
  EXPECT_THROW(simulate(plan, options), std::invalid_argument);
}

TEST(Simulate, ThousandRandomDelaySetsStaySafe) {
  // The property of issue 4: 1,000 random delay sets over the random multi-robot scenes of the
  // scheduling tests: no collision, no deadlock, every robot arrives.
  int sets = 0, effective = 0;
  double worst_extra = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const int robots = 5 + static_cast<int>((seed * 7) % 36);
    const PlanFile plan = solved_plan(scenes::random_team(seed, robots));
    for (int k = 0; k < 100; ++k, ++sets) {
      SimulateOptions options;
      options.delays = random_delays(plan, 1 + k % 5, seed * 1000 + k);
      const SimulationResult sim = simulate(plan, options);
      expect_good_execution(plan, sim, fmt::format("team {} delay set {}", seed, k));
      for (const AppliedDelay& d : sim.delays) effective += d.effective;
      worst_extra = std::max(worst_extra, sim.makespan - sim.planned_makespan);
      if (::testing::Test::HasFailure()) return;
    }
  }
  std::cout << fmt::format("{} delay sets, {} effective delays, worst extra makespan {:.1f}\n", sets, effective,
                           worst_extra);
  EXPECT_EQ(sets, 1000);
}

/// The lattice planner's plan of `s` as a plan file (robots one cell behind each other).
PlanFile lattice_plan(const Scenario& s) {
  lattice::Params p;
  p.lns_iterations = 0;
  const lattice::Result r = lattice::plan_pibt(s, p, Termination::after_seconds(60));
  EXPECT_EQ(r.outcome, lattice::Outcome::kSolved) << s.source << ": " << r.why;
  std::vector<RobotPath> paths(s.robots.size());
  for (std::size_t i = 0; i < paths.size() && i < r.trajectories.size(); ++i) {
    paths[i].path = traced_path(r.trajectories[i]);
    paths[i].length = path_length(paths[i].path);
    paths[i].method = "space-time";
    paths[i].status = PlanStatus::kFeasible;
  }
  return timed_plan(s, paths, r.trajectories, "space-time", "");
}

TEST(Simulate, LatticePlansFollowingACellBehindStaySafeUnderDelays) {
  // The lattice planner's robots follow one another one cell behind, closer than two disc
  // widths (radii 0.40-0.49: 0.02-0.2 of slack): slices a disc width long cannot state who
  // passes first there, and the orders so guessed waited on each other in a cycle even without
  // delays. Cut finer where needed, every order is read off the plan: perfect and opened mazes,
  // rooms and warehouses, and random delay sets; every execution verified, every robot home.
  struct Case {
    scenes::MapFamily family;
    int robots;
    double loops;
  };
  for (const Case c : {Case{scenes::MapFamily::kMaze, 30, 0.0}, Case{scenes::MapFamily::kMaze, 30, 0.05},
                       Case{scenes::MapFamily::kRoom, 50, 0.0}, Case{scenes::MapFamily::kWarehouse, 40, 0.0}}) {
    for (const std::uint64_t seed : {1}) {
      scenes::MapfParams mp;
      mp.robots = c.robots;
      mp.seed = seed;
      mp.maze_loops = c.loops;
      const Scenario s = scenes::mapf_scene(c.family, mp);
      const PlanFile plan = lattice_plan(s);
      ASSERT_TRUE(verify_plan(plan).ok()) << s.source;
      const SimulationResult base = simulate(plan);
      expect_good_execution(plan, base, s.source);
      EXPECT_EQ(base.orders_inferred, 0u) << s.source;
      EXPECT_EQ(base.orders_read, base.zones) << s.source;
      for (int k = 0; k < 3; ++k) {
        SimulateOptions options;
        options.delays = random_delays(plan, 1 + 4 * k, seed * 100 + k);
        expect_good_execution(plan, simulate(plan, options), fmt::format("{} delay set {}", s.source, k));
      }
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Simulate, SafeTimeHoldsUnderDelays) {
  // The paper's Table I example (point robots, ST = 5): whatever the delays, the second robot at
  // each crossing gets there at least ST after the first.
  const Scenario s = load_scenario(std::string(CPSM_SOURCE_DIR) + "/examples/paper_table1.yaml");
  ASSERT_TRUE(s.schedule.safe_time);
  const SolveResult solved = solve(s);  // the scenario's own safe time
  ASSERT_EQ(solved.status, SolveStatus::kSolved);
  PlanFile plan = *solved.plan;
  ASSERT_EQ(plan.safe_time, s.schedule.safe_time);
  const auto zones = find_conflicts(path_geometries(s, solved.paths));
  ASSERT_EQ(zones.size(), 3u);
  for (int k = 0; k < 200; ++k) {
    SimulateOptions options;
    options.delays = random_delays(plan, 1 + k % 3, k);
    const SimulationResult sim = simulate(plan, options);
    expect_good_execution(plan, sim, fmt::format("delay set {}", k));
    for (const ConflictZone& z : zones) {
      const double ti = time_reaching(sim.executed.robots[z.i].trajectory, z.ci);
      const double tj = time_reaching(sim.executed.robots[z.j].trajectory, z.cj);
      EXPECT_GE(std::abs(ti - tj), *s.schedule.safe_time - 1e-6) << "delay set " << k << " zone " << z.i << "-" << z.j;
    }
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(Simulate, RandomDelaysAreReproducible) {
  const PlanFile plan = solved_plan(scenes::random_team(2, 8));
  const auto a = random_delays(plan, 5, 42), b = random_delays(plan, 5, 42), c = random_delays(plan, 5, 43);
  ASSERT_EQ(a.size(), 5u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].robot, b[k].robot);
    EXPECT_EQ(a[k].at, b[k].at);
    EXPECT_EQ(a[k].duration, b[k].duration);
    EXPECT_GE(a[k].at, 0);
    EXPECT_LE(a[k].at, plan.makespan);
  }
  EXPECT_NE(a[0].at, c[0].at);
}

// The first time a trajectory has covered s, and the last time it is still at or before s, by
// walking its knots: the definitions, written out here independently of the library.
double walk_reaching(const Trajectory& tr, double s) {
  double covered = 0;
  for (std::size_t q = 1; q < tr.size(); ++q) {
    const double len = distance(tr[q - 1].p, tr[q].p);
    if (covered + len >= s - 1e-9) {
      const double u = len > 0 ? std::clamp((s - covered) / len, 0.0, 1.0) : 0.0;
      return tr[q - 1].t + u * (tr[q].t - tr[q - 1].t);
    }
    covered += len;
  }
  return tr.empty() ? 0.0 : tr.back().t;
}

double walk_leaving(const Trajectory& tr, double s) {
  double covered = 0;
  for (std::size_t q = 1; q < tr.size(); ++q) {
    const double len = distance(tr[q - 1].p, tr[q].p);
    if (len > 0 && covered + len > s + 1e-9) {
      return tr[q - 1].t + std::clamp((s - covered) / len, 0.0, 1.0) * (tr[q].t - tr[q - 1].t);
    }
    covered += len;
  }
  return tr.empty() ? 0.0 : tr.back().t;
}

// The clock (and time_reaching / time_leaving, one query on it each) gives exactly the walks'
// numbers, on trajectories with waits (repeated knots), pieces of every length, and queries at
// knots, just off them, before the start and past the end.
TEST(TrajectoryClock, GivesTheWalksNumbersExactly) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> coordinate(-50, 50), gap(0, 3);
  std::size_t checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Trajectory tr;
    const int knots = 1 + static_cast<int>(rng() % 12);
    double t = gap(rng);
    for (int k = 0; k < knots; ++k) {
      const bool wait = !tr.empty() && rng() % 3 == 0;
      const bool tiny = !tr.empty() && rng() % 7 == 0;
      Vec2 p = wait ? tr.back().p : Vec2{coordinate(rng), coordinate(rng)};
      if (tiny) p = tr.back().p + Vec2{1e-12, 0};
      tr.push_back({t, p});
      t += gap(rng);
    }
    std::vector<double> queries{-1.0, 0.0, -1e-10, 1e-10};
    double covered = 0;
    for (std::size_t q = 1; q < tr.size(); ++q) {
      covered += distance(tr[q - 1].p, tr[q].p);
      for (double d : {0.0, 1e-9, -1e-9, 2e-9, -2e-9, 0.5}) queries.push_back(covered + d);
    }
    queries.push_back(covered * 2 + 1);
    std::uniform_real_distribution<double> along(0, covered + 1);
    for (int k = 0; k < 20; ++k) queries.push_back(along(rng));
    const TrajectoryClock clock(tr);
    for (double s : queries) {
      EXPECT_EQ(clock.reaching(s), walk_reaching(tr, s)) << "trial " << trial << " s " << s;
      EXPECT_EQ(clock.leaving(s), walk_leaving(tr, s)) << "trial " << trial << " s " << s;
      EXPECT_EQ(time_reaching(tr, s), walk_reaching(tr, s)) << "trial " << trial << " s " << s;
      EXPECT_EQ(time_leaving(tr, s), walk_leaving(tr, s)) << "trial " << trial << " s " << s;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000u);
  const Trajectory empty;
  EXPECT_EQ(TrajectoryClock(empty).reaching(3), 0.0);
  EXPECT_EQ(TrajectoryClock(empty).leaving(3), 0.0);
}

}  // namespace
}  // namespace cpsm
