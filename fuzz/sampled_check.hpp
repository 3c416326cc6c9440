#pragma once
// An independent, deliberately simple check of a plan for the fuzz targets: positions sampled in
// time (every knot time and a fixed grid between), discs against each other, the obstacles and
// the boundary by the plain formulas. Sampling can miss a collision but never invents one, so a
// plan the verifier passes must pass this too.
#include <cpsm/io/plan_file.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cpsm::fuzz {

inline Vec2 position(const Trajectory& k, double t) {
  if (t <= k.front().t) return k.front().p;
  for (std::size_t q = 1; q < k.size(); ++q) {
    if (t <= k[q].t) {
      const double span = k[q].t - k[q - 1].t;
      const double u = span > 0 ? (t - k[q - 1].t) / span : 1.0;
      return k[q - 1].p + (k[q].p - k[q - 1].p) * u;
    }
  }
  return k.back().p;
}

/// Signed distance to a simple polygon (negative inside), by crossing number and edges.
inline double ring_signed_distance(Vec2 p, const Ring& ring) {
  double d = 1e300;
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    d = std::min(d, point_segment_distance(p, ring[j], ring[i]));
    if ((ring[i].y > p.y) != (ring[j].y > p.y) &&
        p.x < ring[j].x + (p.y - ring[j].y) * (ring[i].x - ring[j].x) / (ring[i].y - ring[j].y)) {
      inside = !inside;
    }
  }
  return inside ? -d : d;
}

inline double shape_signed_distance(Vec2 p, const Shape& s) {
  if (const auto* c = std::get_if<CircleShape>(&s)) return distance(p, c->center) - c->radius;
  if (const auto* r = std::get_if<RectangleShape>(&s)) {
    return ring_signed_distance(p, {r->min, {r->max.x, r->min.y}, r->max, {r->min.x, r->max.y}});
  }
  return ring_signed_distance(p, std::get<PolygonShape>(s).points);
}

/// The deepest overlap found (0 where none): disc-disc, disc-obstacle, disc outside boundary.
inline double worst_sampled_overlap(const PlanFile& plan, int steps = 400) {
  std::vector<double> times;
  double end = 0;
  for (const PlanRobot& r : plan.robots) {
    for (const Knot& k : r.trajectory) times.push_back(k.t);
    end = std::max(end, r.trajectory.back().t);
  }
  for (int i = 0; i <= steps; ++i) times.push_back(end * i / steps);
  double worst = 0;
  std::vector<Vec2> at(plan.robots.size());
  for (const double t : times) {
    for (std::size_t i = 0; i < plan.robots.size(); ++i) at[i] = position(plan.robots[i].trajectory, t);
    for (std::size_t i = 0; i < plan.robots.size(); ++i) {
      const double r = plan.robots[i].radius;
      for (std::size_t j = i + 1; j < plan.robots.size(); ++j) {
        worst = std::max(worst, r + plan.robots[j].radius - distance(at[i], at[j]));
      }
      for (const Shape& s : plan.workspace.obstacles) worst = std::max(worst, r - shape_signed_distance(at[i], s));
      if (plan.workspace.boundary) worst = std::max(worst, r + ring_signed_distance(at[i], *plan.workspace.boundary));
    }
  }
  return worst;
}

}  // namespace cpsm::fuzz
