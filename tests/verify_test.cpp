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

// The pair test walks both knot lists once (src/verify/closest_approach.hpp). Pinned against the
// plain form it replaced (all knot times sorted, each position found by binary search) on
// random motions: repeated times, robots standing still, single knots, one ending before the
// other starts; the two agree to the last bit.
#include "verify/closest_approach.hpp"

#include <random>

namespace cpsm {
namespace {

std::pair<double, double> closest_approach_by_search(const Trajectory& ta, const Trajectory& tb) {
  auto at = [](const Trajectory& k, double t) {
    if (t <= k.front().t) return k.front().p;
    if (t >= k.back().t) return k.back().p;
    auto it = std::upper_bound(k.begin(), k.end(), t, [](double v, const Knot& n) { return v < n.t; });
    const Knot& b = *it;
    const Knot& a = *(it - 1);
    if (b.t == a.t) return b.p;
    const double u = (t - a.t) / (b.t - a.t);
    return Vec2{a.p.x + (b.p.x - a.p.x) * u, a.p.y + (b.p.y - a.p.y) * u};
  };
  std::vector<double> times;
  for (const Knot& k : ta) times.push_back(k.t);
  for (const Knot& k : tb) times.push_back(k.t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  double best = std::numeric_limits<double>::infinity(), when = times.front();
  auto consider = [&](double d, double t) {
    if (d < best) {
      best = d;
      when = t;
    }
  };
  consider(std::hypot(at(ta, times.front()).x - at(tb, times.front()).x, at(ta, times.front()).y - at(tb, times.front()).y),
           times.front());
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    const double t0 = times[i], t1 = times[i + 1], dt = t1 - t0;
    const Vec2 pa0 = at(ta, t0), pb0 = at(tb, t0), pa1 = at(ta, t1), pb1 = at(tb, t1);
    const Vec2 rel0{pa0.x - pb0.x, pa0.y - pb0.y}, rel1{pa1.x - pb1.x, pa1.y - pb1.y};
    const Vec2 dv{rel1.x - rel0.x, rel1.y - rel0.y};
    const double dv2 = dv.x * dv.x + dv.y * dv.y;
    const double u = std::clamp(dv2 > 0 ? -(rel0.x * dv.x + rel0.y * dv.y) / dv2 : 0.0, 0.0, 1.0);
    consider(std::hypot(rel0.x + dv.x * u, rel0.y + dv.y * u), t0 + u * dt);
  }
  return {best, when};
}

TEST(Verify, PairWalkEqualsSearchToTheLastBit) {
  std::mt19937_64 rng(17);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto motion = [&](int knots, double start) {
    Trajectory tr;
    double t = start;
    Vec2 p{u(0, 50), u(0, 50)};
    for (int k = 0; k < knots; ++k) {
      tr.push_back({t, p});
      const double roll = u(0, 1);
      if (roll < 0.15) {
        // the same time again (a knot repeated)
      } else if (roll < 0.35) {
        t += u(0, 3);  // standing still
      } else {
        t += u(0.01, 2);
        p = p + Vec2{u(-3, 3), u(-3, 3)};
      }
    }
    return tr;
  };
  for (int trial = 0; trial < 4000; ++trial) {
    const int ka = 1 + static_cast<int>(rng() % 30), kb = 1 + static_cast<int>(rng() % 30);
    const Trajectory a = motion(ka, u(0, 10)), b = motion(kb, trial % 5 == 0 ? u(40, 80) : u(0, 10));
    const auto walked = detail::closest_approach(a, b);
    const auto searched = closest_approach_by_search(a, b);
    ASSERT_EQ(walked.first, searched.first) << "trial " << trial;
    ASSERT_EQ(walked.second, searched.second) << "trial " << trial;
  }
}

}  // namespace
}  // namespace cpsm
