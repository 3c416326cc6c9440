// The order search after CPSM's zone-by-zone orders (issue 13): on the odd circle swaps, where
// every pair meets at the centre and the float rule's local choices make some robots wait twice,
// it reaches the makespan of one consistent sequence (the scenario order, optimal there by branch
// and bound, docs/BENCHMARKS.md); and it never makes a schedule worse.
#include "scenes.hpp"

#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/network.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/solve.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace cpsm {
namespace {

Scenario odd_circle_swap(int n, double radius = 2.5) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {300, 300}};
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    Robot r = scenes::make_robot(fmt::format("r{}", k + 1), Vec2{150, 150} + Vec2{100 * std::cos(a), 100 * std::sin(a)},
                                 Vec2{150, 150} - Vec2{100 * std::cos(a), 100 * std::sin(a)}, radius);
    r.path = Path{r.start, r.goal};
    s.robots.push_back(r);
  }
  return s;
}

TEST(OrderSearch, OddCircleSwapsReachOneConsistentSequence) {
  for (const int n : {5, 7, 9}) {
    for (const double radius : {1.5, 2.5, 4.0}) {
      const Scenario s = odd_circle_swap(n, radius);
      const std::vector<RobotPath> paths = plan_paths(s, PlannerOptions{});
      const auto robots = path_geometries(s, paths);
      const auto limits = motion_limits(s);
      ScheduleParams alone;
      alone.order_search_evaluations = 0;
      const ScheduleResult zone_by_zone = schedule_paths(robots, limits, alone);
      const ScheduleResult searched = schedule_paths(robots, limits, {});
      ASSERT_EQ(searched.status, ScheduleStatus::kSolved);
      // The scenario order at every zone (robot i before j for i < j).
      const TimingNetwork network(robots, limits, searched.zones);
      const TimingNetwork::Solution in_order = network.solve(std::vector<char>(searched.zones.size(), 1), true, 0.0);
      ASSERT_TRUE(in_order.ok);
      const std::string what = fmt::format("N = {}, radius {}", n, radius);
      EXPECT_LE(searched.makespan, 1.01 * in_order.makespan) << what;
      EXPECT_LE(searched.makespan, zone_by_zone.makespan + 1e-9) << what;
      EXPECT_GT(searched.order_evaluations, 0u) << what;
      if (radius == 2.5) {
        EXPECT_LT(searched.makespan, zone_by_zone.makespan - 1.0) << what << ": the search found nothing";
      }
    }
  }
}

TEST(OrderSearch, NeverWorseOnRandomTeamsAndWithinItsBudget) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scenario s = scenes::random_team(seed, 6 + static_cast<int>(seed % 7));
    const std::vector<RobotPath> paths = plan_paths(s, PlannerOptions{});
    const auto robots = path_geometries(s, paths);
    const auto limits = motion_limits(s);
    ScheduleParams alone, few;
    alone.order_search_evaluations = 0;
    few.order_search_evaluations = 5;
    const ScheduleResult a = schedule_paths(robots, limits, alone);
    const ScheduleResult b = schedule_paths(robots, limits, {});
    const ScheduleResult c = schedule_paths(robots, limits, few);
    if (a.status != ScheduleStatus::kSolved) continue;
    ASSERT_EQ(b.status, ScheduleStatus::kSolved);
    EXPECT_LE(b.makespan, a.makespan + 1e-9) << seed;
    EXPECT_LE(c.order_evaluations, 5u) << seed;
    EXPECT_EQ(a.order_evaluations, 0u);
  }
}

}  // namespace
}  // namespace cpsm
