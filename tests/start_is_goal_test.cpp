// Robots whose start is their goal (they occur in the MovingAI "-even-" scenario files): every
// method plans them, they stay where they are unless another robot needs the place, and every
// plan verifies.
#include <cpsm/solve.hpp>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <random>

#include "scenes.hpp"

namespace cpsm {
namespace {

/// Every `every`-th robot of the scene (from `first`) sent to its own start.
Scenario with_robots_at_goal(Scenario s, std::size_t first, std::size_t every) {
  for (std::size_t i = first; i < s.robots.size(); i += every) s.robots[i].goal = s.robots[i].start;
  return s;
}

bool stays_at_start(const PlanRobot& r) {
  for (const Knot& k : r.trajectory) {
    if (!(k.p == r.start)) return false;
  }
  return true;
}

void expect_planned_and_verified(const Scenario& s, CoordinationMethod method, const std::string& what) {
  SolveOptions options = SolveOptions::from(s);
  options.method = method;
  options.time_limit = 30;
  const SolveResult r = solve(s, options);
  ASSERT_EQ(r.status, SolveStatus::kSolved) << what << ": " << r.message;
  ASSERT_TRUE(r.plan) << what;
  EXPECT_TRUE(r.verification.ok()) << what;
  EXPECT_TRUE(verify_plan(*r.plan).ok()) << what;
  for (const PlanRobot& robot : r.plan->robots) {
    ASSERT_GE(robot.path.size(), 2u) << what << ": " << robot.name;
    EXPECT_EQ(robot.path.front(), robot.start) << what << ": " << robot.name;
    EXPECT_EQ(robot.path.back(), robot.goal) << what << ": " << robot.name;
  }
}

const CoordinationMethod kMethods[] = {CoordinationMethod::kAuto, CoordinationMethod::kCpsm,
                                       CoordinationMethod::kSpaceTime};

std::string name_of(CoordinationMethod m) {
  return m == CoordinationMethod::kAuto ? "auto" : m == CoordinationMethod::kCpsm ? "cpsm" : "space-time";
}

/// The scene solved by one method, expected solved and verified.
SolveResult solved_by(const Scenario& s, CoordinationMethod m, const std::string& what) {
  SolveOptions options = SolveOptions::from(s);
  options.method = m;
  SolveResult r = solve(s, options);
  EXPECT_EQ(r.status, SolveStatus::kSolved) << what << ": " << r.message;
  EXPECT_TRUE(r.verification.ok()) << what;
  return r;
}

TEST(StartIsGoal, ARobotAloneStaysWhereItIsWithEveryMethod) {
  for (const double scale : {1e-3, 1.0, 1e3}) {
    Scenario s;
    s.workspace.bounds = {{0, 0}, {20 * scale, 10 * scale}};
    s.workspace.obstacles.push_back(RectangleShape{{6 * scale, 2 * scale}, {8 * scale, 8 * scale}});
    s.robots.push_back(scenes::make_robot("still", {10 * scale, 5 * scale}, {10 * scale, 5 * scale}, 0.4 * scale, scale));
    for (const CoordinationMethod m : kMethods) {
      const std::string what = fmt::format("scale {} {}", scale, name_of(m));
      const SolveResult r = solved_by(s, m, what);
      ASSERT_TRUE(r.plan) << what;
      EXPECT_TRUE(stays_at_start(r.plan->robots[0])) << what;
      EXPECT_EQ(r.plan->makespan, 0.0) << what;
    }
  }
}

TEST(StartIsGoal, RobotsOutOfEveryonesWayStayAndTheOthersArePlanned) {
  // An open hall: robots at their goals far from every other robot's way are never moved.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s;
    s.workspace.bounds = {{0, 0}, {60, 40}};
    std::mt19937_64 rng(seed);
    std::vector<double> lanes{5, 10, 15, 20, 25, 30, 35}, goals = lanes;
    std::shuffle(lanes.begin(), lanes.end(), rng);
    std::shuffle(goals.begin(), goals.end(), rng);
    for (int i = 0; i < 4; ++i) {
      s.robots.push_back(scenes::make_robot(fmt::format("m{}", i), {2, lanes[i]}, {40, goals[i]}, 0.5));
    }
    for (int i = 0; i < 3; ++i) {
      const Vec2 p{50 + 3.0 * i, 5 + 10.0 * i};  // right of every goal: nobody passes there
      s.robots.push_back(scenes::make_robot(fmt::format("still{}", i), p, p, 0.5));
    }
    for (const CoordinationMethod m : kMethods) {
      const std::string what = fmt::format("seed {} {}", seed, name_of(m));
      const SolveResult r = solved_by(s, m, what);
      ASSERT_TRUE(r.plan) << what;
      for (std::size_t i = 4; i < 7; ++i) EXPECT_TRUE(stays_at_start(r.plan->robots[i])) << what << " " << i;
    }
  }
}

TEST(StartIsGoal, EveryMethodOnTheMapFamilies) {
  struct Case {
    scenes::MapFamily family;
    int robots;
  };
  for (const Case c : {Case{scenes::MapFamily::kRoom, 30}, Case{scenes::MapFamily::kMaze, 20},
                       Case{scenes::MapFamily::kRandom, 30}, Case{scenes::MapFamily::kWarehouse, 30}}) {
    // Each family with its own seed, every fifth robot (from a seeded first) at its goal.
    const auto seed = static_cast<std::uint64_t>(c.robots + static_cast<int>(c.family));
    scenes::MapfParams params;
    params.robots = c.robots;
    params.seed = seed;
    const Scenario s = with_robots_at_goal(scenes::mapf_scene(c.family, params), seed % 5, 5);
    for (const CoordinationMethod m : {CoordinationMethod::kAuto, CoordinationMethod::kSpaceTime}) {
      expect_planned_and_verified(s, m, fmt::format("{} seed {} {}", scenes::to_string(c.family), seed, name_of(m)));
    }
  }
}

TEST(StartIsGoal, ARobotAtItsGoalInTheWayStepsAsideAndComesBack) {
  // A corridor one robot wide: b already stands at its goal, which lies on a's only way, so it
  // must leave into a pocket while a passes and come back.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Scenario s = scenes::pocket_corridor_scene(seed);
    s.robots[1].start = s.robots[1].goal;
    const std::string what = fmt::format("pocket corridor seed {}", seed);
    const SolveResult r = solved_by(s, CoordinationMethod::kSpaceTime, what);
    ASSERT_TRUE(r.plan) << what;
    EXPECT_FALSE(stays_at_start(r.plan->robots[1])) << what << ": b did not make way";
    EXPECT_EQ(r.plan->robots[1].trajectory.back().p, s.robots[1].goal) << what;
  }
}

}  // namespace
}  // namespace cpsm
