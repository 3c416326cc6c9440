// Tolerances follow the robot and the geometry it can reach, never far geometry: a speck far
// outside the bounds changes no plan and no verdict, at every scale; a small robot in a huge
// scene gets no slack of its own size (docs/FORMATS.md, "Ranges" and "How cpsm verify judges").
#include <cpsm/solve.hpp>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>
#include <vector>

#include "scenes.hpp"

namespace cpsm {
namespace {

/// A room 20 x 20 (times `s`) with a wall across it and a door 3 wide, three robots of radius
/// 0.3 crossing through the door (seeded goals), optionally with a speck: a circle of radius 0.5
/// at `speck`.
Scenario room(double s, std::uint64_t seed, std::optional<Vec2> speck = std::nullopt, double bounds_scale = 1) {
  Scenario sc;
  sc.workspace.bounds = {{0, 0}, {20 * s * bounds_scale, 20 * s * bounds_scale}};
  sc.workspace.obstacles.push_back(RectangleShape{{9 * s, 0}, {11 * s, 8.5 * s}});
  sc.workspace.obstacles.push_back(RectangleShape{{9 * s, 11.5 * s}, {11 * s, 20 * s}});
  if (speck) sc.workspace.obstacles.push_back(CircleShape{*speck, 0.5 * s});
  const double y0 = 3 + static_cast<double>(seed % 5);
  sc.robots.push_back(scenes::make_robot("a", {2 * s, y0 * s}, {18 * s, (20 - y0) * s}, 0.3 * s, s));
  sc.robots.push_back(scenes::make_robot("b", {18 * s, 10 * s}, {2 * s, 10 * s}, 0.3 * s, s));
  sc.robots.push_back(scenes::make_robot("c", {3 * s, 17 * s}, {17 * s, 2 * s}, 0.3 * s, s));
  return sc;
}

/// The plan's text without its last obstacle (the speck), to compare with the plan made without it.
std::string without_speck(PlanFile plan) {
  plan.workspace.obstacles.pop_back();
  return plan_to_json(plan);
}

const double kScales[] = {1e-3, 1.0, 1e3};
const double kOffsets[] = {1e4, 1e6, 1e8, 1e9};

TEST(FarGeometry, ASpeckOutsideTheBoundsChangesNoPlan) {
  for (const double s : kScales) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const SolveResult plain = solve(room(s, seed));
      ASSERT_EQ(plain.status, SolveStatus::kSolved) << s << ": " << plain.message;
      const std::string expected = plan_to_json(*plain.plan);
      for (const double d : kOffsets) {
        if (d < 100 * s) continue;  // not far at this scale
        for (const Vec2 speck : {Vec2{d, d}, Vec2{-d, 10 * s}, Vec2{10 * s, std::min(d, 9.9e8)}}) {
          const SolveResult with = solve(room(s, seed, speck));
          ASSERT_EQ(with.status, SolveStatus::kSolved) << s << " " << d << ": " << with.message;
          EXPECT_TRUE(with.verification.ok()) << s << " " << d;
          EXPECT_EQ(without_speck(*with.plan), expected) << "scale " << s << ", speck at (" << speck.x << ", " << speck.y << ")";
        }
      }
    }
  }
}

/// Spoilt copies of a good plan: each must be refused whatever lies far away.
struct Spoilt {
  std::string name;
  PlanFile plan;
};

std::vector<Spoilt> spoilt_plans(const PlanFile& good, double s) {
  std::vector<Spoilt> out;
  {
    // b stands 0.092 inside the upper part of the wall.
    PlanFile p = good;
    PlanRobot& b = p.robots[1];
    const Vec2 into{9 * s - 0.3 * s + 0.092 * s, 15 * s};
    b.start = into;
    b.goal = into;
    b.path = {into, into};
    b.trajectory = {{0, into}};
    out.push_back({"into the wall by 0.092", p});
  }
  {
    PlanFile p = good;
    p.robots[0].trajectory = p.robots[1].trajectory;  // two robots on the very same trajectory
    p.robots[0].start = p.robots[1].start;
    p.robots[0].goal = p.robots[1].goal;
    p.robots[0].path = p.robots[1].path;
    out.push_back({"the same trajectory twice", p});
  }
  {
    PlanFile p = good;
    const Knot first = p.robots[2].trajectory.front();
    p.robots[2].trajectory.insert(p.robots[2].trajectory.begin() + 1, Knot{first.t, first.p + Vec2{0.9 * s, 0}});
    p.robots[2].trajectory.insert(p.robots[2].trajectory.begin() + 2, Knot{first.t, first.p});
    out.push_back({"a 0.9 jump in no time", p});
  }
  {
    PlanFile p = good;
    // c placed 0.5 into b's start, both standing there.
    PlanRobot& c = p.robots[2];
    const Vec2 at = p.robots[1].start + Vec2{0.1 * s, 0};
    c.start = at;
    c.goal = at;
    c.path = {at, at};
    c.trajectory = {{0, at}};
    out.push_back({"two robots overlapping by 0.5", p});
  }
  return out;
}

TEST(FarGeometry, FarSpecksChangeNoVerdictInsideOrOutsideTheBounds) {
  for (const double s : kScales) {
    const SolveResult plain = solve(room(s, 1));
    ASSERT_EQ(plain.status, SolveStatus::kSolved);
    for (const double d : kOffsets) {
      if (d < 100 * s) continue;
      // Outside the bounds, and inside bounds grown to reach the speck.
      for (const bool inside : {false, true}) {
        PlanFile good = *plain.plan;
        const Vec2 speck{std::min(d, 9.9e8), std::min(d, 9.9e8)};
        good.workspace.obstacles.push_back(CircleShape{speck, 0.5 * s});
        if (inside) good.workspace.bounds.max = speck + Vec2{s, s};
        EXPECT_TRUE(verify_plan(good).ok()) << s << " " << d << " inside " << inside;
        for (const Spoilt& bad : spoilt_plans(good, s)) {
          const VerifyReport r = verify_plan(bad.plan);
          EXPECT_FALSE(r.ok()) << bad.name << ": scale " << s << ", speck at " << d << (inside ? " inside" : " outside")
                               << " the bounds, tolerance " << r.tolerance;
        }
        // The same spoilt plans without the speck are refused as well (the family is meaningful).
        if (d == kOffsets[0]) {
          for (const Spoilt& bad : spoilt_plans(*plain.plan, s)) EXPECT_FALSE(verify_plan(bad.plan).ok()) << bad.name;
        }
      }
    }
  }
}

TEST(FarGeometry, ASmallRobotInAHugeMapGetsNoSlackOfItsOwnSize) {
  // A square map 1e9 across, its border a wall; a robot of radius 0.1 whose centre stands 0.05
  // from the wall (inside it by 0.05), and one well inside.
  for (const double side : {1e6, 1e8, 1e9}) {
    PlanFile p;
    p.workspace.bounds = {{0, 0}, {side, side}};
    p.workspace.boundary = Ring{{0, 0}, {side, 0}, {side, side}, {0, side}};
    auto standing = [&](const std::string& name, Vec2 at) {
      PlanRobot r;
      r.name = name;
      r.radius = 0.1;
      r.start = r.goal = at;
      r.path = {at, at};
      r.trajectory = {{0, at}};
      return r;
    };
    p.robots.push_back(standing("ok", {side / 2, side / 2}));
    p.robots.push_back(standing("in_wall", {side / 2, 0.05}));
    const VerifyReport r = verify_plan(p);
    ASSERT_FALSE(r.ok()) << side;
    EXPECT_EQ(r.violations.front().robots, std::vector<std::string>{"in_wall"}) << side;
    // Two such robots overlapping by 0.05 are refused too.
    PlanFile q = p;
    q.robots[1] = standing("close", {side / 2 + 0.15, side / 2});
    EXPECT_FALSE(verify_plan(q).ok()) << side;
    q.robots[1] = standing("apart", {side / 2 + 0.2 + 1e-3, side / 2});
    EXPECT_TRUE(verify_plan(q).ok()) << side;
  }
}

TEST(FarGeometry, ASmallRobotInTheWallOfAHugeMapIsRefusedAsInput) {
  for (const double side : {1e6, 1e8, 1e9}) {
    for (const double y : {0.05, 0.099}) {
      const std::string text = fmt::format(
          "bounds: [0, 0, {0}, {0}]\nboundary: [[0, 0], [{0}, 0], [{0}, {0}], [0, {0}]]\n"
          "robots:\n  - {{name: a, start: [{1}, {2}], goal: [{3}, 50], radius: 0.1}}\n",
          side, side / 2, y, side / 2 + 10);
      EXPECT_THROW(parse_scenario(text, "huge.yaml"), ScenarioError) << side << " " << y;
    }
    const std::string fine = fmt::format(
        "bounds: [0, 0, {0}, {0}]\nboundary: [[0, 0], [{0}, 0], [{0}, {0}], [0, {0}]]\n"
        "robots:\n  - {{name: a, start: [{1}, 0.1001], goal: [{2}, 50], radius: 0.1}}\n",
        side, side / 2, side / 2 + 10);
    const SolveResult r = solve(parse_scenario(fine, "huge.yaml"));
    ASSERT_EQ(r.status, SolveStatus::kSolved) << side << ": " << r.message;
    EXPECT_TRUE(r.verification.ok()) << side;
    EXPECT_GE(r.verification.min_boundary_clearance, -1e-6) << side;
  }
}

}  // namespace
}  // namespace cpsm
