// The continuous-time verifier: hand-made good and bad plans.
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <scenes.hpp>

namespace cpsm {
namespace {

PlanRobot robot(const std::string& name, double radius, Trajectory t) {
  return scenes::plan_robot(name, radius, std::move(t));
}

PlanFile base() {
  PlanFile p;
  p.workspace.bounds = {{0, 0}, {100, 100}};
  return p;
}

bool has(const VerifyReport& r, ViolationKind kind) {
  for (const Violation& v : r.violations) {
    if (v.kind == kind) return true;
  }
  return false;
}

TEST(Verify, CrossingAtDifferentTimesIsFine) {
  PlanFile p = base();
  p.robots.push_back(robot("a", 2, {{0, {0, 50}}, {100, {100, 50}}}));
  p.robots.push_back(robot("b", 2, {{0, {50, 0}}, {60, {50, 0}}, {160, {50, 100}}}));
  const VerifyReport r = verify_plan(p);
  EXPECT_TRUE(r.ok());
  ASSERT_TRUE(r.closest_pair);
  EXPECT_GT(r.closest_pair->gap, 0);
  EXPECT_DOUBLE_EQ(r.makespan, 160);
}

TEST(Verify, EveryPairsSmallestGap) {
  PlanFile p = base();
  p.robots.push_back(robot("a", 1, {{0, {10, 10}}}));
  p.robots.push_back(robot("b", 1, {{0, {20, 10}}}));
  p.robots.push_back(robot("c", 1, {{0, {90, 10}}, {50, {90, 60}}}));
  VerifyOptions options;
  options.all_pairs = true;
  const VerifyReport r = verify_plan(p, options);
  ASSERT_EQ(r.pair_gaps.size(), 3u);
  EXPECT_EQ(r.pair_gaps[0].a, 0u);
  EXPECT_EQ(r.pair_gaps[0].b, 1u);
  EXPECT_NEAR(r.pair_gaps[0].gap, 8, 1e-9);
  EXPECT_NEAR(r.pair_gaps[1].gap, 78, 1e-9);  // a and c, closest at c's start
  EXPECT_NEAR(r.pair_gaps[1].time, 0, 1e-9);
  EXPECT_NEAR(r.pair_gaps[2].gap, 68, 1e-9);
  EXPECT_TRUE(verify_plan(p).pair_gaps.empty());  // only on request
}

TEST(Verify, OverlapAtACrossing) {
  PlanFile p = base();
  p.robots.push_back(robot("a", 2, {{0, {0, 50}}, {100, {100, 50}}}));
  p.robots.push_back(robot("b", 2, {{0, {50, 0}}, {100, {50, 100}}}));
  const VerifyReport r = verify_plan(p);
  ASSERT_TRUE(has(r, ViolationKind::kRobotOverlap));
  EXPECT_NEAR(r.violations.front().time, 50, 1e-9);
  EXPECT_NEAR(r.closest_pair->gap, -4, 1e-9);
}

TEST(Verify, OverlapWhileFollowing) {
  PlanFile p = base();
  p.robots.push_back(robot("lead", 2, {{0, {10, 50}}, {80, {90, 50}}}));
  p.robots.push_back(robot("follow", 2, {{0, {6, 50}}, {40, {90, 50}}}));  // faster, catches up
  p.robots[1].max_speed = 10;
  EXPECT_TRUE(has(verify_plan(p), ViolationKind::kRobotOverlap));
}

TEST(Verify, DiscClipsAnObstacleCorner) {
  PlanFile p = base();
  p.workspace.obstacles.push_back(RectangleShape{{40, 40}, {60, 60}});
  // The centre passes 1.5 from the corner (40, 60): a disc of 2 clips it; one of 1 does not.
  // A line of direction (1, 1) through the point 1.5 out from the corner (40, 60) along the
  // outward diagonal passes the corner at distance 1.5.
  const double off = 1.5 / std::sqrt(2.0);
  const Vec2 a{40 - off - 30, 60 + off - 30}, b{40 - off + 30, 60 + off + 30};
  p.robots.push_back(robot("clip", 2, {{0, a}, {100, b}}));
  VerifyReport r = verify_plan(p);
  ASSERT_TRUE(has(r, ViolationKind::kObstacle));
  EXPECT_NEAR(r.min_obstacle_clearance, -0.5, 1e-9);
  p.robots[0].radius = 1.0;
  r = verify_plan(p);
  EXPECT_TRUE(r.ok());
  EXPECT_NEAR(r.min_obstacle_clearance, 0.5, 1e-9);
}

TEST(Verify, TooFastAndWrongGoal) {
  PlanFile p = base();
  PlanRobot r = robot("fast", 1, {{0, {0, 0}}, {10, {50, 0}}});
  r.max_speed = 1;
  r.goal = {60, 0};
  p.robots.push_back(r);
  const VerifyReport rep = verify_plan(p);
  EXPECT_TRUE(has(rep, ViolationKind::kSpeed));
  EXPECT_TRUE(has(rep, ViolationKind::kGoal));
}

TEST(Verify, AccelerationLimit) {
  PlanFile p = base();
  PlanRobot r = robot("jerky", 0, {{0, {0, 0}}, {10, {10, 0}}});
  r.max_accel = 0.1;  // reaching speed 1 at once needs more
  p.robots.push_back(r);
  EXPECT_TRUE(has(verify_plan(p), ViolationKind::kAcceleration));
}

TEST(Verify, TimeGoingBackIsMalformed) {
  PlanFile p = base();
  p.robots.push_back(robot("x", 0, {{5, {0, 0}}, {4, {1, 0}}}));
  EXPECT_TRUE(has(verify_plan(p), ViolationKind::kMalformed));
}

}  // namespace
}  // namespace cpsm
