// Inflation is conservative (contains the exact Minkowski sum with the disc) and tight (within 1%
// of the radius); the free-space queries agree with brute force.
#include <cpsm/geometry/environment.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cpsm {
namespace {

double ring_distance(Vec2 p, const Ring& ring) {
  double best = INFINITY;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    best = std::min(best, point_segment_distance(p, ring[i], ring[(i + 1) % ring.size()]));
  }
  return best;
}

/// Distance from p to the shape (0 inside), brute force.
double shape_distance(Vec2 p, const Shape& s) {
  if (const auto* c = std::get_if<CircleShape>(&s)) return std::max(0.0, distance(p, c->center) - c->radius);
  const Ring ring = shape_ring(s, 64);
  return locate(p, ring, 0) == Side::kInside ? 0.0 : ring_distance(p, ring);
}

std::vector<Shape> sample_shapes() {
  return {
      PolygonShape{{{0, 0}, {40, 0}, {40, 40}, {30, 40}, {30, 10}, {10, 10}, {10, 40}, {0, 40}}},  // U
      PolygonShape{{{60, 10}, {90, 20}, {70, 50}}},                                                    // triangle
      CircleShape{{120, 30}, 12},
      RectangleShape{{150, 5}, {190, 25}},
      PolygonShape{{{200, 0}, {240, 0}, {220, 8}, {240, 40}, {200, 40}, {210, 20}}},  // non-convex
  };
}

TEST(Inflation, ConservativeAndTight) {
  for (double radius : {0.5, 2.5, 7.0}) {
    for (const Shape& shape : sample_shapes()) {
      Workspace ws;
      ws.bounds = {{-50, -50}, {300, 100}};
      ws.obstacles = {shape};
      const Environment env(ws, radius);
      ASSERT_FALSE(env.inflated_obstacles().empty());
      for (const Region& region : env.inflated_obstacles()) {
        // Every point of the inflated boundary is at least `radius` from the shape (so the
        // inflated region contains the Minkowski sum) and at most 1% further.
        for (std::size_t i = 0; i < region.outer.size(); ++i) {
          const Vec2 a = region.outer[i], b = region.outer[(i + 1) % region.outer.size()];
          for (int k = 0; k <= 20; ++k) {
            const double d = shape_distance(lerp(a, b, k / 20.0), shape);
            EXPECT_GE(d, radius * (1 - 1e-9)) << "radius " << radius;
            EXPECT_LE(d, radius * 1.01) << "radius " << radius << " at " << lerp(a, b, k / 20.0).x << "," << lerp(a, b, k / 20.0).y;
          }
        }
      }
    }
  }
}

TEST(Environment, PointAndSegmentQueriesMatchBruteForce) {
  Workspace ws;
  ws.bounds = {{0, 0}, {300, 100}};
  ws.obstacles = sample_shapes();
  const double radius = 2.0;
  const Environment env(ws, radius);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(0, 300), uy(0, 100);
  auto brute_free = [&](Vec2 p) {
    for (const Shape& s : ws.obstacles) {
      if (shape_distance(p, s) < radius) return false;
    }
    return true;
  };
  int disagreements = 0, checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec2 p{ux(rng), uy(rng)};
    // Points in the thin band between the true and the inflated boundary may go either way.
    double nearest = INFINITY;
    for (const Shape& s : ws.obstacles) nearest = std::min(nearest, shape_distance(p, s));
    if (nearest > radius * 0.999 && nearest < radius * 1.011) continue;
    ++checked;
    if (env.point_free(p) != brute_free(p)) ++disagreements;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(checked, 3000);
  // Segments: free only if densely sampled points are all free (conservative direction only).
  for (int i = 0; i < 2000; ++i) {
    const Vec2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
    if (!env.segment_free(a, b)) continue;
    for (int k = 0; k <= 200; ++k) EXPECT_TRUE(brute_free(lerp(a, b, k / 200.0)));
  }
}

TEST(Environment, BlockedLengthOfACrossing) {
  Workspace ws;
  ws.bounds = {{0, 0}, {100, 100}};
  ws.obstacles = {RectangleShape{{40, 40}, {60, 60}}};
  const Environment env(ws, 0.0);
  EXPECT_NEAR(env.blocked_length({0, 50}, {100, 50}), 20.0, 1e-9);
  EXPECT_DOUBLE_EQ(env.blocked_length({0, 30}, {100, 30}), 0.0);
  EXPECT_TRUE(env.segment_free({0, 40}, {100, 40}));  // sliding along an edge touches only
  EXPECT_FALSE(env.segment_free({40, 40}, {60, 60}));  // a diagonal through the inside
}

TEST(Environment, BoundaryIsAWall) {
  Workspace ws;
  ws.boundary = Ring{{0, 0}, {100, 0}, {100, 100}, {50, 100}, {50, 40}, {0, 40}};  // an L
  ws.bounds = bounding_box(*ws.boundary);
  const Environment env(ws, 3.0);
  EXPECT_TRUE(env.point_free({10, 10}));
  EXPECT_FALSE(env.point_free({1, 10}));    // disc would cross the wall
  EXPECT_FALSE(env.point_free({20, 60}));   // outside the L
  EXPECT_FALSE(env.segment_free({10, 20}, {80, 90}));  // cuts the inner corner
  EXPECT_TRUE(env.segment_free({10, 20}, {80, 20}));
}

}  // namespace
}  // namespace cpsm
