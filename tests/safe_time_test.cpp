// The paper's safe time ST (Definition 8) as docs/FORMATS.md states it: two robots pass any
// point their paths share at least ST apart. `verify` checks it for every plan that records it,
// and every method keeps it.
#include <cpsm/solve.hpp>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <random>

#include "scenes.hpp"

namespace cpsm {
namespace {

/// Two point robots on crossing straight lines through (50, 50), b starting `lag` after a.
PlanFile crossing_plan(double lag, double safe_time, double radius = 0) {
  PlanFile p;
  p.workspace.bounds = {{0, 0}, {100, 100}};
  p.safe_time = safe_time;
  p.robots.push_back(scenes::plan_robot("a", radius, {{0, {10, 50}}, {80, {90, 50}}}));
  p.robots.push_back(scenes::plan_robot("b", radius, {{lag, {50, 10}}, {lag + 80, {50, 90}}}));
  return p;
}

TEST(SafeTime, VerifyChecksTheTimeBetweenTwoRobotsAtTheirCrossing) {
  for (const double st : {0.5, 5.0, 40.0}) {
    for (const double lag : {st * 0.5, st * 0.999, st, st * 1.001, st * 3}) {
      const VerifyReport r = verify_plan(crossing_plan(lag, st));
      const bool kept = lag >= st;
      EXPECT_EQ(r.ok(), kept) << "ST " << st << " lag " << lag;
      if (!kept) {
        ASSERT_FALSE(r.violations.empty());
        EXPECT_EQ(r.violations.front().kind, ViolationKind::kSafeTime);
        EXPECT_NEAR(r.violations.front().amount, st - lag, 1e-9 * st);
        EXPECT_NEAR(r.violations.front().where.x, 50, 1e-9);
      }
    }
  }
  // Without a recorded safe time, only the discs count.
  PlanFile none = crossing_plan(0.5, 1);
  none.safe_time.reset();
  EXPECT_TRUE(verify_plan(none).ok());
}

TEST(SafeTime, VerifyChecksSharedStretchesAndRobotsWaitingOnTheWay) {
  // b follows a along the same line, slower: the gap shrinks along the stretch.
  PlanFile follow;
  follow.workspace.bounds = {{0, 0}, {100, 100}};
  follow.safe_time = 5;
  follow.robots.push_back(scenes::plan_robot("a", 0, {{0, {10, 50}}, {80, {90, 50}}}));
  follow.robots.push_back(scenes::plan_robot("b", 0, {{1, {5, 50}}, {43, {89, 50}}}, 2.0));
  const VerifyReport r = verify_plan(follow);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.violations.front().kind, ViolationKind::kSafeTime);
  EXPECT_NEAR(r.violations.front().amount, 5, 1e-9);  // b overtakes a on the stretch: at one point both at once
  // ... where a (x = t + 10) and b (x = 2 (t - 1) + 5) are level: x = 17.
  EXPECT_NEAR(r.violations.front().where.x, 17, 1e-9);
  follow.robots[1] = scenes::plan_robot("b", 0, {{1, {5, 50}}, {85, {89, 50}}});  // 6 behind all along
  EXPECT_TRUE(verify_plan(follow).ok());
  // A point robot standing on a's line until t = 30, then leaving along x: a passes it at t = 40.
  PlanFile wait;
  wait.workspace.bounds = {{0, 0}, {100, 100}};
  wait.safe_time = 12;
  wait.robots.push_back(scenes::plan_robot("a", 0, {{0, {10, 50}}, {80, {90, 50}}}));
  wait.robots.push_back(scenes::plan_robot("b", 0, {{0, {50, 50}}, {30, {50, 50}}, {60, {50, 80}}}));
  const VerifyReport w = verify_plan(wait);
  ASSERT_FALSE(w.ok());
  EXPECT_NEAR(w.violations.front().amount, 2, 1e-9);
  wait.safe_time = 10;
  EXPECT_TRUE(verify_plan(wait).ok());
}

/// Robots crossing an open field (seeded starts and goals on opposite edges).
Scenario crossing_team(std::uint64_t seed, int robots, double safe_time) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {60, 60}};
  s.workspace.obstacles.push_back(CircleShape{{30, 30}, 5});
  std::mt19937_64 rng(seed);
  std::vector<double> lanes;
  for (int k = 0; k < robots; ++k) lanes.push_back(5 + 50.0 * k / std::max(1, robots - 1));
  std::vector<double> goals = lanes;
  std::shuffle(goals.begin(), goals.end(), rng);
  for (int k = 0; k < robots; ++k) {
    const bool across = k % 2 == 0;
    const Vec2 start = across ? Vec2{1, lanes[k]} : Vec2{lanes[k], 1};
    const Vec2 goal = across ? Vec2{59, goals[k]} : Vec2{goals[k], 59};
    s.robots.push_back(scenes::make_robot(fmt::format("r{}", k), start, goal, 0.5, 0.5 + 0.25 * (k % 3)));
  }
  s.schedule.safe_time = safe_time;
  return s;
}

void expect_every_method_keeps_it(const Scenario& s, const std::string& what) {
  for (const CoordinationMethod m : {CoordinationMethod::kAuto, CoordinationMethod::kCpsm, CoordinationMethod::kSpaceTime}) {
    SolveOptions options = SolveOptions::from(s);
    options.method = m;
    options.time_limit = 30;
    const SolveResult r = solve(s, options);
    const std::string name = what + (m == CoordinationMethod::kAuto ? " auto" : m == CoordinationMethod::kCpsm ? " cpsm" : " space-time");
    if (r.status != SolveStatus::kSolved) {
      // No plan is an answer (CPSM on swaps); a wrong plan is not.
      EXPECT_NE(r.status, SolveStatus::kUnverified) << name << ": " << r.message;
      EXPECT_NE(m, CoordinationMethod::kAuto) << name << ": " << r.message;
      continue;
    }
    ASSERT_TRUE(r.plan->safe_time) << name;
    EXPECT_EQ(*r.plan->safe_time, *s.schedule.safe_time) << name;
    const VerifyReport v = verify_plan(*r.plan);
    EXPECT_TRUE(v.ok()) << name << ": " << (v.violations.empty() ? "" : v.violations.front().message);
  }
}

TEST(SafeTime, EveryMethodKeepsItOnSeededCrossings) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (const double st : {1.0, 4.0, 10.0}) {
      expect_every_method_keeps_it(crossing_team(seed, 6, st), fmt::format("crossing seed {} ST {}", seed, st));
    }
  }
}

TEST(SafeTime, EveryMethodKeepsItOnTheExamplesAndThroughADoor) {
  for (const char* example : {"first.yaml", "paper.yaml", "office.yaml"}) {
    Scenario s = load_scenario(std::string(CPSM_SOURCE_DIR) + "/examples/" + example);
    for (const double st : {2.0, 10.0}) {
      s.schedule.safe_time = st;
      expect_every_method_keeps_it(s, fmt::format("{} ST {}", example, st));
    }
  }
  for (const double st : {1.0, 5.0}) {
    Scenario door = scenes::door_swap_scene(2.6, 1.0);
    door.schedule.safe_time = st;
    expect_every_method_keeps_it(door, fmt::format("door swap ST {}", st));
  }
}

TEST(SafeTime, TheMapFamiliesKeepItWithoutTheLattice) {
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kWarehouse}) {
    scenes::MapfParams params;
    params.robots = 12;
    Scenario s = scenes::mapf_scene(family, params);
    s.schedule.safe_time = 2;
    SolveOptions options = SolveOptions::from(s);
    options.time_limit = 30;
    const SolveResult r = solve(s, options);
    ASSERT_EQ(r.status, SolveStatus::kSolved) << scenes::to_string(family) << ": " << r.message;
    EXPECT_TRUE(verify_plan(*r.plan).ok()) << scenes::to_string(family);
  }
}

}  // namespace
}  // namespace cpsm
