#include "scenes.hpp"

#include <cpsm/geometry/environment.hpp>
#include <cpsm/plan/visibility_planner.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <fmt/format.h>
#include <random>

namespace cpsm::scenes {

namespace {

/// Portable uniform doubles (std distributions differ between standard libraries).
struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine() >> 11) * 0x1.0p-53);
  }
  int integer(int lo, int hi) {
    return lo + static_cast<int>(engine() % static_cast<std::uint64_t>(hi - lo + 1));
  }
};

Ring random_convex(Rng& rng, Vec2 centre, double size, int sides) {
  std::vector<double> angles;  // sorted angles on a circle make a convex polygon
  for (int i = 0; i < sides; ++i) angles.push_back(rng.uniform(0, 2 * std::numbers::pi));
  std::sort(angles.begin(), angles.end());
  Ring ring;
  for (double a : angles) ring.push_back(centre + Vec2{std::cos(a), std::sin(a)} * size);
  return normalized_ccw(ring);
}

bool ring_ok(const Ring& ring) {
  if (ring.size() < 3 || !is_simple(ring)) return false;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    if (distance(ring[i], ring[(i + 1) % ring.size()]) < 1.0) return false;
  }
  return std::abs(signed_area2(ring)) > 20.0;
}

void add_clutter(Rng& rng, const ClutterParams& p, int count, Workspace& ws) {
  int made = 0;
  while (made < count) {
    const Ring ring = random_convex(rng, {rng.uniform(25, p.width - 25), rng.uniform(10, p.height - 10)},
                                    rng.uniform(p.min_size, p.max_size), rng.integer(p.min_sides, p.max_sides));
    if (!ring_ok(ring)) continue;
    ws.obstacles.push_back(PolygonShape{ring});
    ++made;
  }
}

}  // namespace

Reference reference_path(const Scenario& scenario, std::size_t robot) {
  const Robot& r = scenario.robots.at(robot);
  const Environment env(scenario.workspace, r.radius);
  const VisibilityResult v = plan_visibility(env, r.start, r.goal);
  Reference ref;
  if (v.status != PlanStatus::kOptimal) return ref;
  ref.length = v.length;
  ref.path = v.path;
  const Vec2 axis = r.goal - r.start;
  ref.monotone = true;
  for (std::size_t i = 1; i < v.path.size(); ++i) {
    if (dot(v.path[i] - v.path[i - 1], axis) < 0) ref.monotone = false;
  }
  return ref;
}

Scenario random_cluttered_scene(std::uint64_t seed, const ClutterParams& p) {
  Rng rng(seed);
  for (int attempt = 0; attempt < p.max_attempts; ++attempt) {
    Scenario s;
    s.source = "random_cluttered_scene";
    s.workspace.bounds = {{0, 0}, {p.width, p.height}};
    add_clutter(rng, p, rng.integer(p.min_polygons, p.max_polygons), s.workspace);
    Robot r;
    r.name = "r1";
    r.radius = p.robot_radius;
    r.start = {0, rng.uniform(0.1 * p.height, 0.9 * p.height)};
    r.goal = {p.width, rng.uniform(0.1 * p.height, 0.9 * p.height)};
    s.robots.push_back(r);
    const Environment env(s.workspace, r.radius);
    if (!env.point_free(r.start) || !env.point_free(r.goal)) continue;
    const Reference ref = reference_path(s);
    if (ref.length <= 0) continue;
    const double detour = ref.length / distance(r.start, r.goal);
    if (detour < p.min_detour || detour > p.max_detour) continue;
    return s;
  }
  throw std::runtime_error("random_cluttered_scene: no acceptable scene");
}

Scenario u_trap_scene(std::uint64_t seed, double robot_radius) {
  Rng rng(seed);
  ClutterParams p;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Scenario s;
    s.source = "u_trap_scene";
    s.workspace.bounds = {{0, 0}, {300, 200}};
    // A U around the start, open to the left (away from the goal on the right).
    const Vec2 c{rng.uniform(60, 110), rng.uniform(60, 140)};
    const double h = rng.uniform(25, 40), w = rng.uniform(35, 55), t = 6;
    s.workspace.obstacles.push_back(PolygonShape{{{c.x - w, c.y + h}, {c.x + t, c.y + h},
                                                  {c.x + t, c.y - h}, {c.x - w, c.y - h},
                                                  {c.x - w, c.y - h + t}, {c.x, c.y - h + t},
                                                  {c.x, c.y + h - t}, {c.x - w, c.y + h - t}}});
    add_clutter(rng, p, rng.integer(6, 12), s.workspace);
    Robot r;
    r.name = "r1";
    r.radius = robot_radius;
    r.start = {c.x - 8, c.y + rng.uniform(-h / 3, h / 3)};
    r.goal = {rng.uniform(250, 295), rng.uniform(20, 180)};
    s.robots.push_back(r);
    const Environment env(s.workspace, r.radius);
    if (!env.point_free(r.start) || !env.point_free(r.goal)) continue;
    const Reference ref = reference_path(s);
    if (ref.length <= 0 || ref.monotone) continue;
    return s;
  }
  throw std::runtime_error("u_trap_scene: no acceptable scene");
}

Workspace random_obstacle_field(std::uint64_t seed, double width, double height, int polygons,
                                int sides, double size) {
  Rng rng(seed);
  Workspace ws;
  ws.bounds = {{0, 0}, {width, height}};
  while (static_cast<int>(ws.obstacles.size()) < polygons) {
    const Ring ring = random_convex(rng, {rng.uniform(0, width), rng.uniform(0, height)},
                                    size * rng.uniform(0.5, 1.0), sides);
    if (ring_ok(ring)) ws.obstacles.push_back(PolygonShape{ring});
  }
  return ws;
}

Scenario narrow_passage_scene(std::uint64_t seed) {
  Rng rng(seed);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Scenario s;
    s.source = "narrow_passage_scene";
    s.workspace.bounds = {{0, 0}, {300, 200}};
    // Three walls across the field, each with one gap 3-6 wide at a random height.
    for (const double x : {75.0, 150.0, 225.0}) {
      const double gap = rng.uniform(3, 6), y = rng.uniform(20, 180 - gap);
      s.workspace.obstacles.push_back(RectangleShape{{x - 4, 0}, {x + 4, y}});
      s.workspace.obstacles.push_back(RectangleShape{{x - 4, y + gap}, {x + 4, 200}});
    }
    Robot r;
    r.name = "r1";
    r.start = {rng.uniform(5, 40), rng.uniform(20, 180)};
    r.goal = {rng.uniform(260, 295), rng.uniform(20, 180)};
    s.robots.push_back(r);
    const Environment env(s.workspace, 0.0);
    if (!env.point_free(r.start) || !env.point_free(r.goal)) continue;
    if (reference_path(s).length <= 0) continue;
    return s;
  }
  throw std::runtime_error("narrow_passage_scene: no acceptable scene");
}

Scenario large_map_scene(std::uint64_t seed, int polygons, int sides) {
  for (std::uint64_t k = 0; k < 1000; ++k) {
    Scenario s;
    s.source = "large_map_scene";
    const double size = 1000.0 / std::sqrt(static_cast<double>(polygons)) * 0.35;
    s.workspace = random_obstacle_field(seed * 1000 + k, 1000, 1000, polygons, sides, size);
    Robot r;
    r.name = "r1";
    r.start = {10, 10};
    r.goal = {990, 990};
    s.robots.push_back(r);
    const Environment env(s.workspace, 0.0);
    if (!env.point_free(r.start) || !env.point_free(r.goal)) continue;
    if (reference_path(s).length <= 0) continue;
    return s;
  }
  throw std::runtime_error("large_map_scene: no acceptable scene");
}

Robot make_robot(std::string name, Vec2 start, Vec2 goal, double radius, double speed) {
  Robot r;
  r.name = std::move(name);
  r.start = start;
  r.goal = goal;
  r.radius = radius;
  r.max_speed = speed;
  return r;
}

Scenario aisle_scene(std::uint64_t seed, int aisles, int robots) {
  std::mt19937_64 rng(seed);
  Scenario s;
  s.source = "aisle_scene";
  const double pitch = 7.0, length = 200.0;  // shelf 3 thick, aisle 4 wide
  s.workspace.bounds = {{0, 0}, {length + 40, aisles * pitch + 3}};
  for (int k = 0; k <= aisles; ++k) {
    s.workspace.obstacles.push_back(RectangleShape{{20, k * pitch}, {20 + length, k * pitch + 3}});
  }
  // Ends of aisles: several slots at each end, so that no two discs share a start or a goal.
  std::vector<Vec2> left, right;
  for (int k = 0; k < aisles; ++k) {
    const double y = k * pitch + 5;
    for (int slot = 0; slot < 4; ++slot) {
      left.push_back({3 + 4.5 * slot, y});
      right.push_back({length + 37 - 4.5 * slot, y});
    }
  }
  std::shuffle(left.begin(), left.end(), rng);
  std::shuffle(right.begin(), right.end(), rng);
  for (int i = 0; i < robots; ++i) {
    const bool rightward = i % 2 == 0;
    const std::size_t k = static_cast<std::size_t>(i / 2);
    Robot r = make_robot(fmt::format("r{}", i + 1), rightward ? left[k] : right[k],
                         rightward ? right[(k + 7) % right.size()] : left[(k + 7) % left.size()], 1.0);
    s.robots.push_back(r);
  }
  return s;
}

Scenario random_team(std::uint64_t seed, int robots) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  for (;;) {
    Scenario s;
    s.workspace.bounds = {{0, 0}, {300, 200}};
    for (int k = 0; k < 6; ++k) {
      const Vec2 c{u(40, 260), u(30, 170)};
      s.workspace.obstacles.push_back(RectangleShape{c, c + Vec2{u(8, 25), u(8, 25)}});
    }
    const Environment probe(s.workspace, 4.0);
    while (static_cast<int>(s.robots.size()) < robots) {
      Robot r = make_robot(fmt::format("r{}", s.robots.size() + 1), {u(5, 295), u(5, 195)}, {u(5, 295), u(5, 195)},
                           u(1, 4), u(0.5, 2));
      if (s.robots.size() % 3 == 2) r.max_accel = u(0.2, 1.0);
      if (!probe.point_free(r.start) || !probe.point_free(r.goal)) continue;
      bool clash = false;
      for (const Robot& o : s.robots) {
        clash |= distance(o.start, r.start) < 2 * (o.radius + r.radius) + 4;
        clash |= distance(o.goal, r.goal) < 2 * (o.radius + r.radius) + 4;
        clash |= distance(o.goal, r.start) < o.radius + r.radius + 1;
        clash |= distance(o.start, r.goal) < o.radius + r.radius + 1;
      }
      if (!clash) s.robots.push_back(r);
    }
    try {
      validate(s);
      return s;
    } catch (const ScenarioError&) {
      ++seed;
    }
  }
}

PlanRobot plan_robot(const std::string& name, double radius, Trajectory trajectory, double max_speed) {
  PlanRobot r;
  r.name = name;
  r.radius = radius;
  r.max_speed = max_speed;
  r.start = trajectory.front().p;
  r.goal = trajectory.back().p;
  for (const Knot& k : trajectory) r.path.push_back(k.p);
  r.trajectory = std::move(trajectory);
  return r;
}

PlanFile plan_with_names(const std::vector<std::string>& names, double duration, bool crossing) {
  PlanFile plan;
  plan.workspace.bounds = {{0, 0}, {100, 100}};
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Vec2 start{10, 10 + 12.0 * i}, goal{90, crossing ? 90 - 12.0 * i : 10 + 12.0 * i};
    plan.robots.push_back(plan_robot(names[i], 2, {{0, start}, {duration, goal}}));
  }
  plan.makespan = duration;
  return plan;
}

}  // namespace cpsm::scenes
