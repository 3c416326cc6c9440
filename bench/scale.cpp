// Growth with the number of robots and of obstacles: one measurement per process, so that the
// peak memory (getrusage) is that of this size alone. Planning: the default planner, all cores;
// scheduling: the CPSM scheduler on the planned paths. One CSV line on stdout:
//   kind,n,robots,obstacles,edges,zones,planning_seconds,scheduling_seconds,status,peak_rss_mb,
//   makespan,lower_bound,order_method,conflicts_s,network_s,orders_s,rounds_s,search_s,trajectories_s
//   build/bench/scale robots N [S]  (N robots, 100 hexagons over 1000x1000; with S, the whole
//                                    scene scaled to S x S, the same robots per metre of edge:
//                                    kind "fleet")
//   build/bench/scale obstacles K   (K decagons over 1000x1000, 10 robots)
#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/solve.hpp>
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <iostream>
#include <string>

#include "scenes.hpp"

using namespace cpsm;

namespace {

/// Half the robots cross from the left edge to the right edge, half from the top to the bottom,
/// with starts and goals spaced along the middle of each edge, so that no robot starts or ends
/// in another's way (those need path repair, which is not measured here). Obstacles keep clear
/// of the edges.
Scenario scale_scene(int robots, int polygons, int sides, double map = 1000) {
  Scenario s;
  const double k = map / 1000;
  // The obstacles fill the interior, clear of the edges where robots start and end.
  const double size = 880.0 / std::sqrt(static_cast<double>(std::max(polygons, 1))) * 0.3;
  const Workspace field = scenes::random_obstacle_field(7, 880, 880, polygons, sides, size);
  s.workspace.bounds = {{0, 0}, {map, map}};
  for (const Shape& shape : field.obstacles) {
    Ring ring = shape_ring(shape, 16);
    for (Vec2& p : ring) p = (p + Vec2{60, 60}) * k;
    s.workspace.obstacles.push_back(PolygonShape{ring});
  }
  const int across = (robots + 1) / 2, down = robots - across;
  auto spot = [k](int q, int count) { return k * (100 + 800.0 * (q + 0.5) / std::max(count, 1)); };
  for (int i = 0; i < robots; ++i) {
    Robot r;
    r.name = fmt::format("r{}", i + 1);
    r.radius = 0.5;
    if (i < across) {
      r.start = {5, spot(i, across)};
      r.goal = {map - 5, spot((i * 7919) % across, across)};
    } else {
      const int q = i - across;
      r.start = {spot(q, down), map - 5};
      r.goal = {spot((q * 7919) % down, down), 5};
    }
    s.robots.push_back(r);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: scale robots N [MAP_SIZE] | scale obstacles K\n";
    return 2;
  }
  const std::string kind = argv[1];
  const int n = std::stoi(argv[2]);
  const double map = argc == 4 ? std::stod(argv[3]) : 1000.0;
  const Scenario s = kind == "robots" ? scale_scene(n, 100, 6, map) : scale_scene(10, n, 10);
  std::size_t edges = 0;
  for (const Shape& shape : s.workspace.obstacles) edges += shape_ring(shape, 16).size();
  auto now = [] { return std::chrono::steady_clock::now(); };
  const auto t0 = now();
  const std::vector<RobotPath> paths = plan_paths(s, PlannerOptions{});
  const auto t1 = now();
  std::string status = "solved";
  for (const RobotPath& p : paths) {
    if (!has_path(p.status)) status = "no-path";
  }
  std::size_t zones = 0;
  double scheduling = 0, makespan = 0, lower_bound = 0;
  std::string method = "-";
  ScheduleResult::Seconds steps;
  if (status == "solved") {
    const auto t2 = now();
    const ScheduleResult sched = schedule_paths(path_geometries(s, paths), motion_limits(s), {});
    scheduling = std::chrono::duration<double>(now() - t2).count();
    zones = sched.zones.size();
    status = to_string(sched.status);
    makespan = sched.makespan;
    for (double f : sched.free_time) lower_bound = std::max(lower_bound, f);
    method = to_string(sched.order_method);
    steps = sched.seconds;
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  // The scaled scene is its own series ("fleet": the map grows with the robots).
  std::cout << fmt::format("{},{},{},{},{},{},{:.6f},{:.6f},{},{:.1f},{:.3f},{:.3f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n",
                           argc == 4 ? "fleet" : kind, n, s.robots.size(), s.workspace.obstacles.size(), edges, zones,
                           std::chrono::duration<double>(t1 - t0).count(), scheduling, status,
                           usage.ru_maxrss / 1024.0, makespan, lower_bound, method, steps.conflicts, steps.network,
                           steps.orders, steps.rounds, steps.search, steps.trajectories);
  return 0;
}
