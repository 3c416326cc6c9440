// The optimiser and the paper's planner on small budgets (fast enough for the sanitizer run).
#include <cpsm/plan/planner.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/plan/visibility_planner.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scenes.hpp"

namespace cpsm {
namespace {

TEST(Pso, MinimisesASphereAndIsSeeded) {
  const Fitness sphere = [](std::span<const double> x) {
    double s = 0;
    for (double v : x) s += (v - 1.5) * (v - 1.5);
    return s;
  };
  PsoBounds bounds{std::vector<double>(5, -10.0), std::vector<double>(5, 10.0)};
  PsoParams params{.particles = 30, .iterations = 200, .seed = 4};
  const PsoResult a = minimize_pso(sphere, bounds, params);
  EXPECT_LT(a.best_fitness, 1e-3);
  const PsoResult b = minimize_pso(sphere, bounds, params);
  EXPECT_EQ(a.best, b.best);
  params.seed = 5;
  EXPECT_NE(minimize_pso(sphere, bounds, params).best, a.best);
  EXPECT_THROW(minimize_pso(sphere, bounds, PsoParams{.particles = 0}), std::invalid_argument);
}

TEST(PsoPlanner, FindsAFreePathAndKeepsTheSweep) {
  Workspace ws;
  ws.bounds = {{0, 0}, {300, 200}};
  ws.obstacles = {RectangleShape{{120, 60}, {160, 140}}};
  const Environment env(ws, 2.0);
  PsoPlannerParams params;
  params.pso.particles = 30;
  params.pso.iterations = 80;
  params.m_min = 2;
  params.m_max = 6;
  const PsoPathResult r = plan_pso(env, {10, 100}, {290, 100}, params);
  ASSERT_EQ(r.status, PlanStatus::kFeasible);
  EXPECT_EQ(r.sweep.size(), 5u);
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) EXPECT_TRUE(env.segment_free(r.path[i], r.path[i + 1]));
  const VisibilityResult exact = plan_visibility(env, {10, 100}, {290, 100});
  ASSERT_EQ(exact.status, PlanStatus::kOptimal);
  EXPECT_LE(r.length, exact.length * 1.02);
  EXPECT_GE(r.length, exact.length * (1 - 1e-9));
  // The raw path lies on the perpendicular lines: m + 2 points.
  EXPECT_EQ(r.raw_path.size(), static_cast<std::size_t>(r.best_m + 2));
}

TEST(Visibility, GoesRoundASquareExactly) {
  Workspace ws;
  ws.bounds = {{0, 0}, {100, 100}};
  ws.obstacles = {RectangleShape{{40, 40}, {60, 60}}};
  const Environment env(ws, 0.0);
  const VisibilityResult r = plan_visibility(env, {20, 50}, {80, 50});
  ASSERT_EQ(r.status, PlanStatus::kOptimal);
  // (20,50) -> (40,60) -> (60,60) -> (80,50)
  EXPECT_NEAR(r.length, 2 * std::hypot(20.0, 10.0) + 20.0, 1e-9);
}

TEST(Visibility, AroundACircleWithinInflationError) {
  Workspace ws;
  ws.bounds = {{0, 0}, {200, 100}};
  ws.obstacles = {CircleShape{{100, 50}, 20}};
  const double radius = 5.0;
  const Environment env(ws, radius);
  const VisibilityResult r = plan_visibility(env, {20, 50}, {180, 50});
  ASSERT_EQ(r.status, PlanStatus::kOptimal);
  // Tangent - arc - tangent around the circle of radius 25, from 80 away on each side.
  const double R = 25, d = 80;
  const double exact = 2 * std::sqrt(d * d - R * R) + R * (M_PI - 2 * std::acos(R / d));
  EXPECT_GE(r.length, exact * (1 - 1e-9));
  EXPECT_LE(r.length, exact * 1.001);
}

// The bounds a caller may give (CPSM's detours: the robot's shortest length as a floor, the
// longest detour it can use as a ceiling) change the work, never the answer: a ceiling at or
// above the shortest length gives the very path found without it (so the detours found side by
// side on two threads, without the other's cost as a ceiling, are those found one after the
// other), below it kNotFound; a floor, too low or too high, the same length. Over warehouses
// and cluttered fields, robots of radius 0 and 0.45, with and without a layer of octagons
// (other robots' starts and goals) on top.
TEST(Visibility, BoundsChangeTheWorkNotTheAnswer) {
  int compared = 0, with_layer = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const double radius : {0.0, 0.45}) {
      scenes::MapfParams mapf{.robots = 6, .seed = seed, .min_radius = radius, .max_radius = radius};
      mapf.shelf_columns = 4;
      mapf.shelf_rows = 6;
      scenes::ClutterParams clutter{.robot_radius = radius, .min_detour = 1.0, .max_detour = INFINITY};
      for (const Scenario& s : {scenes::mapf_scene(scenes::MapFamily::kWarehouse, mapf),
                                scenes::random_cluttered_scene(seed, clutter)}) {
        const Environment env(s.workspace, radius);
        std::mt19937_64 rng(seed);
        const Box b = s.workspace.bounds;
        std::uniform_real_distribution<double> ux(b.min.x, b.max.x), uy(b.min.y, b.max.y);
        for (int query = 0; query < 6; ++query) {
          const auto start = env.free_point_near(s.robots[query % s.robots.size()].start);
          const auto goal = env.free_point_near(s.robots[(query + 1) % s.robots.size()].goal);
          if (!start || !goal) continue;
          // Every other query with a layer of octagons, grown for the robot, off the two ends.
          Workspace layer;
          layer.bounds = b;
          for (int k = 0; query % 2 == 1 && k < 12; ++k) {
            const Vec2 c{ux(rng), uy(rng)};
            if (distance(c, *start) < 3 || distance(c, *goal) < 3) continue;
            layer.obstacles.push_back(PolygonShape{shape_ring(CircleShape{c, 1.0 + radius}, 8)});
          }
          std::optional<Environment> extra;
          if (!layer.obstacles.empty()) extra.emplace(layer, 0.0);
          const Environment* on_top = extra ? &*extra : nullptr;
          const VisibilityResult plain = plan_visibility(env, *start, *goal, {}, {.extra = on_top});
          if (plain.status != PlanStatus::kOptimal) continue;
          const double length = plain.length;
          for (const double ceiling : {length * (1 + 1e-9), length * 1.05, length * 3}) {
            const VisibilityResult r = plan_visibility(env, *start, *goal, {}, {.extra = on_top, .at_most = ceiling});
            ASSERT_EQ(r.status, PlanStatus::kOptimal) << "seed " << seed << " query " << query;
            EXPECT_EQ(r.path, plain.path) << "seed " << seed << " query " << query << " ceiling " << ceiling / length;
          }
          if (length > distance(*start, *goal) * (1 + 1e-6)) {
            const VisibilityResult r = plan_visibility(env, *start, *goal, {}, {.extra = on_top, .at_most = length * (1 - 1e-6)});
            EXPECT_EQ(r.status, PlanStatus::kNotFound) << "seed " << seed << " query " << query;
          }
          for (const double floor : {length * 0.5, length * (1 - 1e-9), length * 1.3}) {
            const VisibilityResult r = plan_visibility(env, *start, *goal, {}, {.extra = on_top, .at_least = floor});
            ASSERT_EQ(r.status, PlanStatus::kOptimal);
            EXPECT_NEAR(r.length, length, 1e-9 * length) << "seed " << seed << " query " << query;
          }
          ++compared;
          with_layer += on_top != nullptr;
        }
      }
    }
  }
  EXPECT_GE(compared, 60);
  EXPECT_GE(with_layer, 25);
}

TEST(Timing, AccelerationProfileIsExactAndSmooth) {
  const Path path{{0, 0}, {30, 0}, {30, 40}};
  const MotionLimits limits{2.0, 0.5};
  const Trajectory t = time_path(path, limits);
  EXPECT_NEAR(t.back().t, travel_time(70, limits), 1e-9);
  EXPECT_NEAR(travel_time(70, limits), 70 / 2.0 + 2.0 / 0.5, 1e-12);
  EXPECT_EQ(t.back().p, path.back());
  bool has_corner = false;
  for (const Knot& k : t) has_corner |= k.p == Vec2{30, 0};
  EXPECT_TRUE(has_corner);
  double prev_v = 0, prev_dt = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i].t - t[i - 1].t;
    ASSERT_GT(dt, 0);
    const double v = distance(t[i].p, t[i - 1].p) / dt;
    EXPECT_LE(v, 2.0 + 1e-9);
    EXPECT_LE(std::abs(v - prev_v), 0.5 * 0.5 * (dt + prev_dt) * (1 + 1e-6));
    prev_v = v;
    prev_dt = dt;
  }
  EXPECT_NEAR(travel_time(1.0, limits), 2 * std::sqrt(1.0 / 0.5), 1e-12);  // triangular
}

}  // namespace
}  // namespace cpsm
