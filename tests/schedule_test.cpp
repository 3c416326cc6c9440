// The whole method on multi-robot scenes: every plan is checked by the independent
// continuous-time verifier (verify/, which shares no code with the scheduler).
#include <cpsm/plan/assemble.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <random>

#include "scenes.hpp"

namespace cpsm {
namespace {

using scenes::make_robot;

struct Solved {
  SolveResult result;
  PlanFile plan;
  VerifyReport report;
};

Solved solve_and_verify(const Scenario& s, SolveOptions options = {}) {
  Solved out;
  out.result = solve(s, options);
  if (out.result.status != SolveStatus::kSolved) return out;
  out.plan = *out.result.plan;
  out.report = verify_plan(out.plan);
  return out;
}

Scenario circle_swap(int n) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {300, 300}};
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    const Vec2 offset{100 * std::cos(a), 100 * std::sin(a)};
    s.robots.push_back(make_robot(fmt::format("r{}", k + 1), Vec2{150, 150} + offset, Vec2{150, 150} - offset));
  }
  validate(s);
  return s;
}

TEST(Schedule, CircleSwaps) {
  for (int n : {4, 5, 8, 9, 16, 17, 32, 33}) {
    SolveOptions cpsm_only;  // the paper's method and its repairs (auto: never worse, space_time_test)
    cpsm_only.method = CoordinationMethod::kCpsm;
    const Solved r = solve_and_verify(circle_swap(n), cpsm_only);
    ASSERT_EQ(r.result.status, SolveStatus::kSolved) << n << ": " << r.result.message;
    EXPECT_TRUE(r.report.ok()) << n << ": " << (r.report.ok() ? "" : r.report.violations[0].message);
    const double ratio = r.plan.makespan / 200.0;
    std::cout << fmt::format("circle swap N={:2}: makespan / 200 = {:.3f}, {} repaired\n", n, ratio,
                             r.result.repairs.size());
    // Even N: every antipodal pair meets head-on on one line, so one of each pair is rerouted.
    const auto needed = std::count_if(r.result.repairs.begin(), r.result.repairs.end(),
                                      [](const Repair& x) { return !x.optional; });
    if (n % 2 == 0) {
      EXPECT_EQ(needed, n / 2) << n;
    } else {
      EXPECT_EQ(needed, 0) << n;
    }
    EXPECT_LE(ratio, 3.0) << n;  // the issue: at most 3x the straight-line time
  }
}

// auto keeps CPSM's plan only within 1.1 of the lower bounds: each robot alone on its
// shortest path (here the straight 200), not on the detour a repair gave it. Circle swaps of
// every size between 5 and 12 robots, where CPSM reroutes robots around each other; under the
// old rule (the detours' own times) N = 9 kept CPSM's makespan of 1.21 times the bound.
TEST(Schedule, AutoJudgesCpsmAgainstTheShortestPaths) {
  for (int n = 5; n <= 12; ++n) {
    const Solved r = solve_and_verify(circle_swap(n));
    ASSERT_EQ(r.result.status, SolveStatus::kSolved) << n << ": " << r.result.message;
    EXPECT_TRUE(r.report.ok()) << n;
    double sum = 0;
    for (const double t : r.result.schedule.arrival) sum += t;
    if (r.result.method == "cpsm") {
      EXPECT_LE(r.plan.makespan, 1.1 * 200.0 * (1 + 1e-9)) << n << ": " << r.result.method_note;
      EXPECT_LE(sum, 1.1 * 200.0 * n * (1 + 1e-9)) << n << ": " << r.result.method_note;
    } else {
      EXPECT_NE(r.result.method_note.find("CPSM"), std::string::npos) << n;
    }
  }
}

TEST(Schedule, RandomTeamsAreCollisionFree) {
  int scenes = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const int robots = 5 + static_cast<int>((seed * 7) % 36);  // 5..40
    const Scenario s = scenes::random_team(seed, robots);
    const Solved r = solve_and_verify(s);
    if (r.result.status != SolveStatus::kSolved) {
      // Allowed only where cpsm says precisely why (and writes nothing).
      EXPECT_FALSE(r.result.culprits.empty()) << seed;
      std::cout << fmt::format("team {} ({} robots): {} (robots {} {}, {} repairs)\n", seed, robots, r.result.message,
                               r.result.culprits.size() > 0 ? s.robots[r.result.culprits[0]].name : "",
                               r.result.culprits.size() > 1 ? s.robots[r.result.culprits[1]].name : "",
                               r.result.repairs.size());
      continue;
    }
    ++scenes;
    EXPECT_TRUE(r.report.ok()) << seed << ": " << (r.report.ok() ? "" : r.report.violations[0].message);
    double longest = 0, waiting = 0;
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      longest = std::max(longest, r.result.schedule.free_time[i]);
      waiting += r.result.schedule.waiting[i];
    }
    double added = 0;
    for (const Repair& x : r.result.repairs) added += x.new_length - x.old_length;
    std::cout << fmt::format("team {:2} ({:2} robots): makespan / longest alone = {:.3f}, waiting {:.1f}, "
                             "{} rerouted (+{:.1f} length)\n",
                             seed, robots, r.plan.makespan / longest, waiting, r.result.repairs.size(), added);
    EXPECT_LE(r.plan.makespan / longest, 1.01) << seed;  // measured: 1.000 on every team
  }
  EXPECT_GE(scenes, 10);
}

Scenario corridor(double width, bool wall_hugging) {
  // A horizontal corridor between two blocks, rooms at both ends.
  Scenario s;
  s.workspace.bounds = {{0, 0}, {200, 100}};
  const double lo = 50 - width / 2, hi = 50 + width / 2;
  s.workspace.obstacles.push_back(RectangleShape{{60, 0}, {140, lo}});
  s.workspace.obstacles.push_back(RectangleShape{{60, hi}, {140, 100}});
  if (wall_hugging) {  // an exact swap along one wall: the two paths coincide head-on
    const double y = lo + 3;
    s.robots.push_back(make_robot("left", {20, y}, {180, y}));
    s.robots.push_back(make_robot("right", {180, y}, {20, y}));
  } else {  // from the rooms' corners through the corridor
    s.robots.push_back(make_robot("left", {20, 20}, {180, 80}));
    s.robots.push_back(make_robot("right", {180, 20}, {20, 80}));
  }
  validate(s);
  return s;
}

TEST(Schedule, CorridorBothWays) {
  for (const auto& [width, hug] : {std::pair{20.0, true}, std::pair{20.0, false}, std::pair{7.0, false}}) {
    const Solved r = solve_and_verify(corridor(width, hug));
    ASSERT_EQ(r.result.status, SolveStatus::kSolved) << width << ": " << r.result.message;
    EXPECT_TRUE(r.report.ok()) << width;
    // Too narrow for two: one robot waits outside while the other passes.
    const double wait = r.result.schedule.waiting[0] + r.result.schedule.waiting[1];
    std::cout << fmt::format("corridor {} wide{}: makespan {:.1f}, waiting {:.1f}, repaired {}\n", width,
                             hug ? " (wall-hugging)" : "", r.plan.makespan, wait, r.result.repairs.size());
    if (width < 10) {
      EXPECT_GT(wait, 0);
    }
  }
}

TEST(Schedule, CrowdThroughOneDoorway) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {200, 120}};
  s.workspace.obstacles.push_back(RectangleShape{{98, 0}, {102, 55}});
  s.workspace.obstacles.push_back(RectangleShape{{98, 65}, {102, 120}});
  for (int k = 0; k < 8; ++k) {
    s.robots.push_back(make_robot(fmt::format("r{}", k + 1), {20.0 + 10 * (k % 2), 15.0 + 12 * k},
                                  {170.0 + 10 * (k % 2), 15.0 + 12 * (7 - k)}));
  }
  validate(s);
  const Solved r = solve_and_verify(s);
  ASSERT_EQ(r.result.status, SolveStatus::kSolved) << r.result.message;
  EXPECT_TRUE(r.report.ok()) << (r.report.ok() ? "" : r.report.violations[0].message);
}

TEST(Schedule, CpsmGivesUpWhenTwoMustPassInsideANarrowCorridor) {
  Scenario s = corridor(7.0, false);
  s.robots[0].start = {100, 50};  // both start inside the corridor, facing each other's way
  s.robots[1].start = {120, 50};
  validate(s);
  SolveOptions cpsm_only;
  cpsm_only.method = CoordinationMethod::kCpsm;
  const SolveResult r = solve(s, cpsm_only);
  EXPECT_EQ(r.status, SolveStatus::kNoSchedule);
  EXPECT_EQ(r.culprits.size(), 2u);
  // With room outside the corridor, one backs out and waits: the space-time planner solves it.
  const Solved auto_solved = solve_and_verify(s);
  ASSERT_EQ(auto_solved.result.status, SolveStatus::kSolved) << auto_solved.result.message;
  EXPECT_EQ(auto_solved.result.method, "space-time");
  EXPECT_TRUE(auto_solved.report.ok());
}

TEST(Schedule, MakespanIsTheLongestRobotWhenFloatsAllow) {
  // Two crossings far from each other in time: no waiting at all.
  Scenario s;
  s.workspace.bounds = {{0, 0}, {300, 300}};
  s.robots.push_back(make_robot("long", {10, 150}, {290, 150}));
  s.robots.push_back(make_robot("early", {20, 140}, {20, 200}));
  s.robots.push_back(make_robot("late", {250, 100}, {260, 200}));
  validate(s);
  const Solved r = solve_and_verify(s);
  ASSERT_EQ(r.result.status, SolveStatus::kSolved);
  EXPECT_TRUE(r.report.ok());
  EXPECT_NEAR(r.plan.makespan, 280.0, 1e-6);
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(Schedule, CyclicFirstOrdersAreMadeAcyclic) {
  // 100 robots on straight paths at the benchmark's density: the float rule's first orders wait
  // on each other in cycles, so the cycle-avoiding pass (online topological order) decides them.
  const int n = 100;
  const double side = 40.0 * std::sqrt(static_cast<double>(n));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, side);
  std::vector<PathGeometry> robots;
  std::vector<MotionLimits> limits;
  PlanFile plan;
  plan.workspace.bounds = {{0, 0}, {side, side}};
  while (static_cast<int>(robots.size()) < n) {
    const Vec2 a{u(rng), u(rng)}, b{u(rng), u(rng)};
    bool ok = distance(a, b) > side / 4;
    for (const PlanRobot& r : plan.robots) {
      ok = ok && distance(a, r.start) > 3 && distance(b, r.goal) > 3 && distance(a, r.goal) > 3 && distance(b, r.start) > 3;
    }
    if (!ok) continue;
    robots.push_back(PathGeometry::of({a, b}, 1.0));
    limits.push_back({1.0, std::nullopt});
    PlanRobot r;
    r.name = fmt::format("r{}", plan.robots.size() + 1);
    r.radius = 1.0;
    r.start = a;
    r.goal = b;
    r.path = {a, b};
    plan.robots.push_back(r);
  }
  const ScheduleResult result = schedule_paths(robots, limits, {});
  ASSERT_EQ(result.status, ScheduleStatus::kSolved) << result.message;
  for (int r = 0; r < n; ++r) plan.robots[r].trajectory = result.trajectories[r];
  const VerifyReport report = verify_plan(plan);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.violations.front().message);
  double longest = 0;
  for (double t : result.free_time) longest = std::max(longest, t);
  std::cout << fmt::format("100 straight robots: {} zones, makespan / longest alone = {:.3f}\n", result.zones.size(),
                           result.makespan / longest);
}

}  // namespace
}  // namespace cpsm
