// Coordination quality, side by side in one run: the paper's CPSM alone against cpsm's default
// (auto: CPSM, and the space-time planner where CPSM refuses or waits long) and the space-time
// planner alone, on the MAPF map families, a door stream, circle swaps and random teams. The
// lower bound is each robot alone on its exact shortest path (visibility planner) at full
// speed: LB makespan = the longest, LB sum = their sum. CSV on stdout.
//   build/bench/coordination_compare [time_limit_seconds]
#include <algorithm>
#include <cpsm/plan/assemble.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>

#include "scenes.hpp"

using namespace cpsm;

namespace {

Scenario door_stream(int per_side) {
  // Two rooms 60 x 60 joined by one door 8 wide in a wall 2 thick; robots of radius 1.5 in a
  // block on each side, each to the mirrored place in the other room.
  Scenario s;
  s.source = fmt::format("door-stream-{}", 2 * per_side);
  s.workspace.bounds = {{0, 0}, {122, 60}};
  s.workspace.obstacles.push_back(RectangleShape{{60, 0}, {62, 26}});
  s.workspace.obstacles.push_back(RectangleShape{{60, 34}, {62, 60}});
  for (int k = 0; k < per_side; ++k) {
    const Vec2 left{20.0 + 8.0 * (k % 4), 18.0 + 8.0 * (k / 4)};
    const Vec2 right{122 - left.x, left.y};
    s.robots.push_back(scenes::make_robot(fmt::format("l{}", k), left, {right.x, 60 - right.y}, 1.5));
    s.robots.push_back(scenes::make_robot(fmt::format("r{}", k), right, {left.x, 60 - left.y}, 1.5));
  }
  validate(s);
  return s;
}

Scenario circle_swap(int n) {
  Scenario s;
  s.source = fmt::format("circle-swap-{}", n);
  s.workspace.bounds = {{0, 0}, {300, 300}};
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    const Vec2 offset{100 * std::cos(a), 100 * std::sin(a)};
    s.robots.push_back(scenes::make_robot(fmt::format("r{}", k + 1), Vec2{150, 150} + offset, Vec2{150, 150} - offset));
  }
  validate(s);
  return s;
}

void run(const std::string& family, const Scenario& s, double limit) {
  const scenes::LowerBounds lb = scenes::lower_bounds(s);
  for (const CoordinationMethod method : {CoordinationMethod::kCpsm, CoordinationMethod::kAuto, CoordinationMethod::kSpaceTime}) {
    SolveOptions options;
    options.method = method;
    options.time_limit = limit;
    options.space_time.seed = s.planner.seed;
    const auto t0 = std::chrono::steady_clock::now();
    const SolveResult r = solve(s, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double makespan = 0, sum = 0, st_planning = 0;
    bool ok = false;
    if (r.status == SolveStatus::kSolved) {
      for (double a : r.schedule.arrival) {
        makespan = std::max(makespan, a);
        sum += a;
      }
      ok = verify_plan(timed_plan(s, r.paths, r.schedule.trajectories, r.method, "")).ok();
    }
    if (r.space_time) st_planning = r.space_time->roadmap_seconds + r.space_time->planning_seconds;
    std::cout << fmt::format("{},{},{},{},{},{},{:.4f},{:.4f},{:.2f},{:.3f},{}\n", family, s.robots.size(), to_string(method),
                             to_string(r.status), r.method, ok ? "yes" : "no", ok ? makespan / lb.makespan : 0.0,
                             ok ? sum / lb.sum : 0.0, seconds, st_planning,
                             r.space_time ? fmt::format("{}/{}", r.space_time->lns_improvements, r.space_time->lns_iterations) : "-");
    std::cout.flush();
  }
}

}  // namespace

int main(int argc, char** argv) {
  // coordination_compare [LIMIT [NAME...]]: only the instances of the families named (all without).
  const double limit = argc > 1 ? std::atof(argv[1]) : kDefaultTimeLimit;
  const std::vector<std::string> only(argv + std::min(argc, 2), argv + argc);
  auto wanted = [&](const std::string& name) { return only.empty() || std::find(only.begin(), only.end(), name) != only.end(); };
  std::cout << "family,robots,method,status,used,verified,makespan_over_lb,sum_over_lb,seconds,space_time_planning_seconds,lns_kept\n";
  using scenes::MapFamily;
  struct Case {
    MapFamily family;
    int robots;
    double loops;
    std::string name;
  };
  for (const Case& c : {Case{MapFamily::kRoom, 20, 0, "room"}, Case{MapFamily::kRoom, 100, 0, "room"},
                        Case{MapFamily::kMaze, 20, 0, "maze"}, Case{MapFamily::kMaze, 100, 0, "maze"},
                        Case{MapFamily::kMaze, 100, 0.1, "maze-loops-10%"}, Case{MapFamily::kRandom, 30, 0, "random"},
                        Case{MapFamily::kRandom, 100, 0, "random"}, Case{MapFamily::kWarehouse, 50, 0, "warehouse"}}) {
    if (!wanted(c.name)) continue;
    scenes::MapfParams p;
    p.robots = c.robots;
    p.maze_loops = c.loops;
    run(c.name, scenes::mapf_scene(c.family, p), limit);
  }
  if (wanted("door-stream")) run("door-stream", door_stream(8), limit);
  if (wanted("circle-swap")) {
    for (int n : {5, 9, 16}) run("circle-swap", circle_swap(n), limit);
  }
  if (wanted("random-team")) {
    for (std::uint64_t seed : {1, 2}) run("random-team", scenes::random_team(seed, 20), limit);
  }
  if (wanted("open-mixed")) run("open-mixed", scenes::open_mixed_scene(1, 40), limit);
  return 0;
}
