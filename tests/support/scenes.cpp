#include "scenes.hpp"

#include <cpsm/geometry/environment.hpp>
#include <cpsm/plan/assemble.hpp>
#include <cpsm/plan/path.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/plan/visibility_planner.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <fmt/format.h>
#include <numeric>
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

Scenario crossing_fleet(std::uint64_t seed, int robots, double size, double radius) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  Scenario s;
  s.workspace.bounds = {{0, 0}, {size, size}};
  const int across = (robots + 1) / 2, down = robots - across;
  auto spot = [&](int k, int count) { return size * (0.1 + 0.8 * (k + 0.5) / std::max(count, 1)); };
  auto permutation = [&](int count) {
    std::vector<int> p(static_cast<std::size_t>(count));
    std::iota(p.begin(), p.end(), 0);
    for (int k = count - 1; k > 0; --k) std::swap(p[static_cast<std::size_t>(k)], p[rng() % static_cast<std::uint64_t>(k + 1)]);
    return p;
  };
  const std::vector<int> to_right = permutation(across), to_bottom = permutation(down);
  const double edge = size * 0.005 + radius;
  for (int k = 0; k < robots; ++k) {
    const bool right = k < across;
    const int q = right ? k : k - across;
    const Vec2 start = right ? Vec2{edge, spot(q, across)} : Vec2{spot(q, down), size - edge};
    const Vec2 goal = right ? Vec2{size - edge, spot(to_right[static_cast<std::size_t>(q)], across)}
                            : Vec2{spot(to_bottom[static_cast<std::size_t>(q)], down), edge};
    Robot r = make_robot(fmt::format("r{}", k + 1), start, goal, radius, u(0.5, 1.5));
    if (k % 4 == 3) r.max_accel = u(0.2, 1.0);
    s.robots.push_back(r);
  }
  validate(s);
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

namespace cpsm::scenes {

namespace {

using Grid = std::vector<std::vector<char>>;  // [y][x], 1: blocked
constexpr std::pair<int, int> kSteps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

/// Blocked cells as rectangles: runs along each row, merged with the identical run of the rows
/// below.
std::vector<Shape> grid_rectangles(const Grid& g) {
  struct Run {
    int x0, x1, y0, y1;
  };
  std::vector<Run> open, done;
  for (int y = 0; y < static_cast<int>(g.size()); ++y) {
    std::vector<Run> row;
    const int w = static_cast<int>(g[static_cast<std::size_t>(y)].size());
    for (int x = 0; x < w;) {
      if (!g[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)]) {
        ++x;
        continue;
      }
      int e = x;
      while (e < w && g[static_cast<std::size_t>(y)][static_cast<std::size_t>(e)]) ++e;
      row.push_back({x, e, y, y + 1});
      x = e;
    }
    std::vector<Run> next;
    for (Run r : row) {
      auto it = std::find_if(open.begin(), open.end(), [&](const Run& o) { return o.x0 == r.x0 && o.x1 == r.x1; });
      if (it != open.end()) {
        r.y0 = it->y0;
        open.erase(it);
      }
      next.push_back(r);
    }
    for (const Run& o : open) done.push_back(o);
    open = next;
  }
  for (const Run& o : open) done.push_back(o);
  std::vector<Shape> out;
  for (const Run& r : done) out.push_back(RectangleShape{{double(r.x0), double(r.y0)}, {double(r.x1), double(r.y1)}});
  return out;
}

std::vector<std::pair<int, int>> largest_part(const Grid& g) {
  const int h = static_cast<int>(g.size()), w = static_cast<int>(g[0].size());
  std::vector<int> label(static_cast<std::size_t>(w * h), -1);
  std::vector<std::pair<int, int>> best;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (g[y][x] || label[y * w + x] >= 0) continue;
      std::vector<std::pair<int, int>> part{{x, y}};
      label[y * w + x] = 1;
      for (std::size_t k = 0; k < part.size(); ++k) {
        const auto [cx, cy] = part[k];
        for (const auto& [dx, dy] : kSteps) {
          const int nx = cx + dx, ny = cy + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h || g[ny][nx] || label[ny * w + nx] >= 0) continue;
          label[ny * w + nx] = 1;
          part.push_back({nx, ny});
        }
      }
      if (part.size() > best.size()) best = std::move(part);
    }
  }
  return best;
}

Grid room_grid(Rng& rng) {
  const int n = 64;
  Grid g(n, std::vector<char>(n, 0));
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) g[y][x] = ((x % 8 == 7 && x < n - 1) || (y % 8 == 7 && y < n - 1)) ? 1 : 0;
  }
  // A door of one cell in every wall between two neighbouring rooms.
  for (int ry = 0; ry < 8; ++ry) {
    for (int rx = 0; rx < 8; ++rx) {
      if (rx < 7) g[ry * 8 + rng.integer(0, 6)][rx * 8 + 7] = 0;
      if (ry < 7) g[ry * 8 + 7][rx * 8 + rng.integer(0, 6)] = 0;
    }
  }
  return g;
}

Grid maze_grid(Rng& rng, double loops) {
  const int n = 128, cells = (n - 1) / 2;
  Grid g(n, std::vector<char>(n, 1));
  std::vector<char> seen(static_cast<std::size_t>(cells * cells), 0);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0] = 1;
  g[1][1] = 0;
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    std::vector<std::pair<int, int>> options;
    for (const auto& [dx, dy] : kSteps) {
      const int nx = x + dx, ny = y + dy;
      if (nx >= 0 && ny >= 0 && nx < cells && ny < cells && !seen[ny * cells + nx]) options.push_back({nx, ny});
    }
    if (options.empty()) {
      stack.pop_back();
      continue;
    }
    const auto [nx, ny] = options[static_cast<std::size_t>(rng.integer(0, static_cast<int>(options.size()) - 1))];
    g[2 * ny + 1][2 * nx + 1] = 0;
    g[y + ny + 1][x + nx + 1] = 0;
    seen[ny * cells + nx] = 1;
    stack.push_back({nx, ny});
  }
  // Loops: inner walls between two cells opened at random.
  for (int y = 1; y < n - 1; ++y) {
    for (int x = 1; x < n - 1; ++x) {
      if (!g[y][x]) continue;
      const bool between_x = x % 2 == 0 && y % 2 == 1 && !g[y][x - 1] && !g[y][x + 1];
      const bool between_y = y % 2 == 0 && x % 2 == 1 && !g[y - 1][x] && !g[y + 1][x];
      if ((between_x || between_y) && rng.uniform(0, 1) < loops) g[y][x] = 0;
    }
  }
  return g;
}

Grid random_grid(Rng& rng, double blocked) {
  const int n = 64;
  Grid g(n, std::vector<char>(n, 0));
  for (auto& row : g) {
    for (auto& c : row) c = rng.uniform(0, 1) < blocked ? 1 : 0;
  }
  return g;
}

Grid warehouse_grid(int cols, int rows) {
  const int shelf = 10, aisle = 2;
  const int w = cols * (shelf + aisle) + aisle, h = rows * (1 + aisle) + aisle;
  Grid g(h, std::vector<char>(w, 0));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      for (int x = 0; x < shelf; ++x) g[aisle + r * (1 + aisle)][aisle + c * (shelf + aisle) + x] = 1;
    }
  }
  return g;
}

}  // namespace

const char* to_string(MapFamily family) {
  switch (family) {
    case MapFamily::kRoom: return "room";
    case MapFamily::kMaze: return "maze";
    case MapFamily::kRandom: return "random";
    case MapFamily::kWarehouse: return "warehouse";
  }
  return "?";
}

Scenario mapf_scene(MapFamily family, const MapfParams& p) {
  Rng rng(p.seed);
  Grid g;
  switch (family) {
    case MapFamily::kRoom: g = room_grid(rng); break;
    case MapFamily::kMaze: g = maze_grid(rng, p.maze_loops); break;
    case MapFamily::kRandom: g = random_grid(rng, p.blocked); break;
    case MapFamily::kWarehouse: g = warehouse_grid(p.shelf_columns, p.shelf_rows); break;
  }
  std::vector<std::pair<int, int>> free = largest_part(g);
  // Cells outside the part are blocked, so that every robot can reach every other's cell.
  std::vector<std::vector<char>> in(g.size(), std::vector<char>(g[0].size(), 0));
  for (auto [x, y] : free) in[y][x] = 1;
  for (std::size_t y = 0; y < g.size(); ++y) {
    for (std::size_t x = 0; x < g[y].size(); ++x) {
      if (!in[y][x]) g[y][x] = 1;
    }
  }
  Scenario s;
  s.source = fmt::format("{}-{}-{}", to_string(family), p.robots, p.seed);
  s.workspace.bounds = {{0, 0}, {double(g[0].size()), double(g.size())}};
  s.workspace.obstacles = grid_rectangles(g);
  // Distinct cells for all starts and goals.
  for (std::size_t k = free.size(); k > 1; --k) std::swap(free[k - 1], free[static_cast<std::size_t>(rng.integer(0, static_cast<int>(k) - 1))]);
  const double radii[3] = {p.min_radius, 0.5 * (p.min_radius + p.max_radius), p.max_radius};
  for (int i = 0; i < p.robots && static_cast<std::size_t>(2 * i + 1) < free.size(); ++i) {
    const auto [sx, sy] = free[static_cast<std::size_t>(2 * i)];
    const auto [gx, gy] = free[static_cast<std::size_t>(2 * i + 1)];
    const double r = p.distinct_radii ? rng.uniform(p.min_radius, p.max_radius) : radii[i % 3];
    s.robots.push_back(make_robot(fmt::format("r{}", i), {sx + 0.5, sy + 0.5}, {gx + 0.5, gy + 0.5}, r));
  }
  validate(s);
  return s;
}

Scenario door_swap_scene(double door_width, double radius, double wall) {
  Scenario s;
  s.source = "door_swap";
  const double x0 = 20, x1 = 20 + wall, h = 20;
  s.workspace.bounds = {{0, 0}, {x1 + 20, h}};
  const double lo = h / 2 - door_width / 2, hi = h / 2 + door_width / 2;
  s.workspace.obstacles.push_back(RectangleShape{{x0, 0}, {x1, lo}});
  s.workspace.obstacles.push_back(RectangleShape{{x0, hi}, {x1, h}});
  s.robots.push_back(make_robot("a", {5, h / 2}, {x1 + 15, h / 2}, radius));
  s.robots.push_back(make_robot("b", {x1 + 15, h / 2}, {5, h / 2}, radius));
  validate(s);
  return s;
}

Scenario corridor_swap_scene(double width, double radius, double length) {
  Scenario s;
  s.source = "corridor_swap";
  const double h = 30, x0 = 20, x1 = 20 + length;
  s.workspace.bounds = {{0, 0}, {x1 + 20, h}};
  s.workspace.obstacles.push_back(RectangleShape{{x0, 0}, {x1, h / 2 - width / 2}});
  s.workspace.obstacles.push_back(RectangleShape{{x0, h / 2 + width / 2}, {x1, h}});
  s.robots.push_back(make_robot("a", {6, h / 2}, {x1 + 14, h / 2}, radius));
  s.robots.push_back(make_robot("b", {x1 + 14, h / 2}, {6, h / 2}, radius));
  validate(s);
  return s;
}

Scenario rooms_swap_scene(int per_room) {
  Scenario s;
  s.source = "rooms_swap";
  s.workspace.bounds = {{0, 0}, {41, 20}};
  s.workspace.obstacles.push_back(RectangleShape{{20, 0}, {21, 8.5}});
  s.workspace.obstacles.push_back(RectangleShape{{20, 11.5}, {21, 20}});
  for (int k = 0; k < per_room; ++k) {
    const Vec2 left{4.0 + 4.0 * (k % 4), 4.0 + 4.0 * (k / 4)}, right{left.x + 21 + 2, left.y};
    s.robots.push_back(make_robot(fmt::format("l{}", k), left, {right.x, 20 - right.y}, 1.0));
    s.robots.push_back(make_robot(fmt::format("r{}", k), right, {left.x, 20 - left.y}, 1.0));
  }
  validate(s);
  return s;
}

Scenario parked_aisles_scene(std::uint64_t seed, int robots) {
  Rng rng(seed);
  Scenario s;
  s.source = fmt::format("parked_aisles-{}-{}", robots, seed);
  const int aisles = 6;
  const double shelf = 2.0, aisle = 4.6, pitch = shelf + aisle, x0 = 15, x1 = 55;
  s.workspace.bounds = {{0, 0}, {x1 + 15, aisles * pitch + shelf}};
  for (int k = 0; k <= aisles; ++k) s.workspace.obstacles.push_back(RectangleShape{{x0, k * pitch}, {x1, k * pitch + shelf}});
  // Goals: slots along the aisles, against a shelf (alternately each side), spaced 2.5 apart.
  std::vector<Vec2> goals, starts;
  for (int k = 0; k < aisles; ++k) {
    const double y_low = k * pitch + shelf + 1.05, y_high = (k + 1) * pitch - 1.05;
    for (int slot = 0; slot < 14; ++slot) goals.push_back({x0 + 3 + 2.6 * slot, slot % 2 ? y_high : y_low});
  }
  for (int k = 0; k < 24; ++k) {
    starts.push_back({3.0 + 3.0 * (k % 4), 2.5 + 3.5 * (k / 4)});
    starts.push_back({x1 + 3.0 + 3.0 * (k % 4), 2.5 + 3.5 * (k / 4)});
  }
  for (std::size_t k = goals.size(); k > 1; --k) std::swap(goals[k - 1], goals[static_cast<std::size_t>(rng.integer(0, static_cast<int>(k) - 1))]);
  for (std::size_t k = starts.size(); k > 1; --k) std::swap(starts[k - 1], starts[static_cast<std::size_t>(rng.integer(0, static_cast<int>(k) - 1))]);
  for (int i = 0; i < robots; ++i) s.robots.push_back(make_robot(fmt::format("r{}", i), starts.at(i), goals.at(i), 1.0));
  validate(s);
  return s;
}

Scenario pocket_corridor_scene(std::uint64_t seed) {
  Rng rng(seed);
  const double radius = std::array{0.3, 1.0, 2.5}[static_cast<std::size_t>(rng.integer(0, 2))];
  const double width = radius * rng.uniform(2.1, 3.6), length = radius * rng.uniform(30, 50);
  const double depth = 2 * radius + rng.uniform(0.1, 1.0) * radius;
  Scenario s;
  s.source = fmt::format("pocket_corridor-{}", seed);
  s.workspace.bounds = {{0, 0}, {length, width + depth}};
  const double left_goal = length * rng.uniform(0.15, 0.35), right_goal = length * rng.uniform(0.65, 0.85);
  // Pockets: one between the goals, up to two more anywhere clear of the ends.
  std::vector<double> pockets{rng.uniform(left_goal + 2 * width, right_goal - 2 * width)};
  for (int extra = rng.integer(0, 2); extra > 0; --extra) {
    const double x = rng.uniform(3 * width, length - 3 * width);
    bool clear = true;
    for (double p : pockets) clear &= std::abs(p - x) > 2.5 * width;
    if (clear) pockets.push_back(x);
  }
  std::sort(pockets.begin(), pockets.end());
  // The solid above the corridor, cut by the pockets.
  double from = 0;
  for (double p : pockets) {
    s.workspace.obstacles.push_back(RectangleShape{{from, width}, {p - width / 2, width + depth}});
    from = p + width / 2;
  }
  s.workspace.obstacles.push_back(RectangleShape{{from, width}, {length, width + depth}});
  const double y = width / 2, end = radius + 0.05 * width;
  s.robots.push_back(make_robot("a", {end, y}, {right_goal, y}, radius));
  s.robots.push_back(make_robot("b", {length - end, y}, {left_goal, y}, radius));
  validate(s);
  return s;
}

Scenario open_mixed_scene(std::uint64_t seed, int robots) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  for (;;) {
    Scenario s;
    s.source = fmt::format("open_mixed-{}-{}", robots, seed);
    s.workspace.bounds = {{0, 0}, {400, 300}};
    for (int k = 0; k < 12; ++k) {
      const Vec2 c{u(40, 340), u(30, 250)};
      s.workspace.obstacles.push_back(RectangleShape{c, c + Vec2{u(10, 40), u(10, 40)}});
    }
    const Environment probe(s.workspace, 4.0);
    int tries = 0;
    while (static_cast<int>(s.robots.size()) < robots && ++tries < 100000) {
      Robot r = make_robot(fmt::format("r{}", s.robots.size()), {u(5, 395), u(5, 295)}, {u(5, 395), u(5, 295)}, u(1, 4), u(0.5, 2));
      if (s.robots.size() % 3 == 2) r.max_accel = u(0.2, 1.0);
      if (!probe.point_free(r.start) || !probe.point_free(r.goal)) continue;
      bool clash = false;
      for (const Robot& o : s.robots) {
        clash |= distance(o.start, r.start) < o.radius + r.radius + 2;
        clash |= distance(o.goal, r.goal) < o.radius + r.radius + 2;
      }
      if (!clash) s.robots.push_back(r);
    }
    try {
      validate(s);
      return s;
    } catch (const ScenarioError&) {
      rng.seed(++seed);
    }
  }
}

LowerBounds lower_bounds(const Scenario& s) {
  PlannerOptions exact;
  exact.method = PlannerMethod::kVisibility;
  const std::vector<RobotPath> paths = plan_paths(s, exact);
  LowerBounds b;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const double t = travel_time(paths[i].optimal_length.value_or(paths[i].length), {s.robots[i].max_speed, s.robots[i].max_accel});
    b.makespan = std::max(b.makespan, t);
    b.sum += t;
  }
  return b;
}

Scenario closed_tube_scene() {
  Scenario s;
  s.source = "closed-tube";
  s.workspace.bounds = {{0, 0}, {60, 20}};
  s.workspace.obstacles.push_back(RectangleShape{{0, 0}, {60, 8}});
  s.workspace.obstacles.push_back(RectangleShape{{0, 12}, {60, 20}});
  s.robots.push_back(make_robot("a", {10, 10}, {50, 10}, 1.5));
  s.robots.push_back(make_robot("b", {50, 10}, {10, 10}, 1.5));
  return s;
}

VerifyReport verify_trajectories(const Scenario& scenario, const std::vector<Trajectory>& trajectories,
                                 const std::string& method) {
  std::vector<RobotPath> paths(scenario.robots.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    paths[i].path = traced_path(trajectories[i]);
    paths[i].length = path_length(paths[i].path);
    paths[i].method = method;
    paths[i].status = PlanStatus::kFeasible;
  }
  return verify_plan(timed_plan(scenario, paths, trajectories, method, ""));
}

}  // namespace cpsm::scenes
