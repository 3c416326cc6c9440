// The optimiser and the paper's planner on small budgets (fast enough for the sanitizer run).
#include <cpsm/plan/planner.hpp>
#include <cpsm/plan/timing.hpp>
#include <gtest/gtest.h>

#include <cmath>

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
