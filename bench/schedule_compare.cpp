// Scheduling alone, on fixed paths: cpsm's CPSM orders against a prioritized baseline (robots in
// scenario order, each waiting for every earlier one wherever their paths conflict) and against
// the optimal passing orders found by branch and bound over the orders of all conflict zones
// (each partial set of orders gives a lower bound on the makespan, since orders only add
// constraints). Small random teams from the scheduling tests. CSV on stdout.
//   build/bench/schedule_compare [instances]
#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/network.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/solve.hpp>
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <iostream>
#include <numeric>

#include "scenes.hpp"

using namespace cpsm;

namespace {

struct Timing {
  bool ok = false;
  double makespan = 0, waiting = 0;
};

/// Earliest times for the zones in `subset` with these orders (others unconstrained).
Timing evaluate(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                const ConflictZones& zones, const std::vector<std::size_t>& subset,
                const std::vector<char>& i_first, bool trajectories) {
  ConflictZones chosen;
  std::vector<char> orders;
  for (std::size_t z : subset) {
    chosen.push_back(zones[z]);
    orders.push_back(i_first[z]);
  }
  const TimingNetwork network(robots, limits, chosen);
  const TimingNetwork::Solution sol = network.solve(orders, true, 0.0);
  Timing t;
  t.ok = sol.ok;
  t.makespan = sol.makespan;
  if (sol.ok && trajectories) {
    const auto timed = network.trajectories(sol);
    t.waiting = std::accumulate(timed.waiting.begin(), timed.waiting.end(), 0.0);
    t.makespan = timed.makespan;
  }
  return t;
}

struct Search {
  const std::vector<PathGeometry>& robots;
  const std::vector<MotionLimits>& limits;
  const ConflictZones& zones;
  std::vector<std::size_t> sequence;  // zones in the order they are decided
  std::vector<char> i_first, best_orders;
  double best = 0;
  long nodes = 0, node_limit = 2'000'000;
  bool complete = true;

  void dfs(std::size_t depth) {
    if (++nodes > node_limit) {
      complete = false;
      return;
    }
    const std::vector<std::size_t> decided(sequence.begin(), sequence.begin() + depth);
    const Timing bound = evaluate(robots, limits, zones, decided, i_first, false);
    if (!bound.ok || bound.makespan >= best - 1e-9) return;
    if (depth == sequence.size()) {
      best = bound.makespan;
      best_orders = i_first;
      return;
    }
    const ConflictZone& c = zones[sequence[depth]];
    for (const bool choice : {true, false}) {
      if (choice ? !c.i_first_possible : !c.j_first_possible) continue;
      i_first[sequence[depth]] = choice;
      dfs(depth + 1);
      if (!complete) return;
    }
  }
};

/// Robots on straight given paths between random points of a small square: dense crossings, so
/// that waiting lengthens the makespan and the orders matter.
Scenario crowded_team(std::uint64_t seed, int n) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {100, 100}};
  std::uint64_t state = seed * 0x9e3779b97f4a7c15ULL + 1;
  auto u = [&](double lo, double hi) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return lo + (hi - lo) * (static_cast<double>(state >> 11) * 0x1.0p-53);
  };
  while (static_cast<int>(s.robots.size()) < n) {
    Robot r;
    r.name = fmt::format("r{}", s.robots.size() + 1);
    r.radius = u(2, 4);
    r.max_speed = u(0.5, 2);
    r.start = {u(5, 95), u(5, 95)};
    r.goal = {u(5, 95), u(5, 95)};
    bool clash = distance(r.start, r.goal) < 40;
    for (const Robot& o : s.robots) {
      clash |= distance(o.start, r.start) < o.radius + r.radius + 1 || distance(o.goal, r.goal) < o.radius + r.radius + 1;
      // Never in each other's way at a start or goal: those need path repair, not orders.
      clash |= distance(o.start, r.goal) < 3 * (o.radius + r.radius) || distance(o.goal, r.start) < 3 * (o.radius + r.radius);
    }
    if (clash) continue;
    r.path = Path{r.start, r.goal};
    s.robots.push_back(r);
  }
  return s;
}

/// The circle swap of the scheduling tests without its head-on pairs (odd N): N robots on a
/// circle of radius 100 to the antipodal points, discs 2.5, speed 1, straight paths.
Scenario circle_swap(int n) {
  Scenario s;
  s.workspace.bounds = {{0, 0}, {300, 300}};
  for (int k = 0; k < n; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / n;
    Robot r;
    r.name = fmt::format("r{}", k + 1);
    r.radius = 2.5;
    r.start = Vec2{150, 150} + Vec2{100 * std::cos(a), 100 * std::sin(a)};
    r.goal = Vec2{150, 150} - Vec2{100 * std::cos(a), 100 * std::sin(a)};
    r.path = Path{r.start, r.goal};
    s.robots.push_back(r);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int instances = argc > 1 ? std::atoi(argv[1]) : 20;
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::cout << "instance,robots,zones,method,makespan,waiting,seconds,proved_optimal\n";
  std::vector<std::pair<std::string, Scenario>> cases;
  for (int n : {5, 7, 9}) cases.push_back({fmt::format("circle-{}", n), circle_swap(n)});
  for (int k = 1; k <= instances; ++k) cases.push_back({fmt::format("crowded-{}", k), crowded_team(k, 6 + k % 7)});
  for (int k = 1; k <= instances; ++k) cases.push_back({fmt::format("team-{}", k), scenes::random_team(k, 4 + k % 9)});
  for (const auto& [name, s] : cases) {
    const int n = static_cast<int>(s.robots.size());
    PlannerOptions planner;
    const std::vector<RobotPath> paths = plan_paths(s, planner);
    const auto robots = path_geometries(s, paths);
    const auto limits = motion_limits(s);
    const ConflictZones zones = find_conflicts(robots);
    if (zones.empty() || zones.size() > 40) continue;
    bool impossible = false;
    for (const ConflictZone& c : zones) impossible |= !c.i_first_possible && !c.j_first_possible;
    if (impossible) continue;  // needs path repair, not a scheduling instance
    auto now = [] { return std::chrono::steady_clock::now(); };
    auto since = [&](auto t0) { return std::chrono::duration<double>(now() - t0).count(); };
    // CPSM alone (the float rule zone by zone), and with the order search (the default).
    auto t0 = now();
    ScheduleParams alone;
    alone.order_search_evaluations = 0;
    const ScheduleResult zone_by_zone = schedule_paths(robots, limits, alone);
    const double alone_seconds = since(t0);
    t0 = now();
    const ScheduleResult cpsm = schedule_paths(robots, limits, {});
    const double cpsm_seconds = since(t0);
    if (cpsm.status != ScheduleStatus::kSolved || zone_by_zone.status != ScheduleStatus::kSolved) continue;
    const double cpsm_waiting = std::accumulate(cpsm.waiting.begin(), cpsm.waiting.end(), 0.0);
    auto row = [&](const char* method, double makespan, double waiting, double seconds, int proved) {
      std::cout << fmt::format("{},{},{},{},{:.6f},{:.6f},{:.6f},{}\n", name, n, zones.size(), method, makespan, waiting,
                               seconds, proved);
      std::cout.flush();
    };
    row("cpsm-zone-by-zone", zone_by_zone.makespan,
        std::accumulate(zone_by_zone.waiting.begin(), zone_by_zone.waiting.end(), 0.0), alone_seconds, 0);
    row("cpsm", cpsm.makespan, cpsm_waiting, cpsm_seconds, 0);
    // Prioritized: the robot earlier in the scenario passes first, unless only the other order
    // is possible.
    std::vector<std::size_t> all(zones.size());
    std::iota(all.begin(), all.end(), 0);
    t0 = now();
    std::vector<char> priority(zones.size());
    for (std::size_t z = 0; z < zones.size(); ++z) priority[z] = zones[z].i_first_possible ? 1 : 0;
    const Timing prio = evaluate(robots, limits, zones, all, priority, true);
    const double prio_seconds = since(t0);
    if (prio.ok) row("prioritized", prio.makespan, prio.waiting, prio_seconds, 0);
    else row("prioritized", -1, -1, prio_seconds, 0);  // its orders deadlock
    // Branch and bound, from CPSM's makespan as the incumbent (only strictly shorter schedules
    // replace it).
    t0 = now();
    Search search{robots, limits, zones, all, std::vector<char>(zones.size(), 1), {}, cpsm.makespan};
    for (std::size_t z = 0; z < zones.size(); ++z) search.i_first[z] = zones[z].i_first_possible;
    auto entry = [&](std::size_t z) {
      return std::min(profile_time_at(zones[z].ai, robots[zones[z].i].length(), limits[zones[z].i]),
                      profile_time_at(zones[z].aj, robots[zones[z].j].length(), limits[zones[z].j]));
    };
    std::stable_sort(search.sequence.begin(), search.sequence.end(),
                     [&](std::size_t a, std::size_t b) { return entry(a) < entry(b); });
    search.dfs(0);
    const double bnb_seconds = since(t0);
    if (search.best_orders.empty()) {  // nothing better than CPSM exists: CPSM is optimal
      row("optimal", cpsm.makespan, cpsm_waiting, bnb_seconds, search.complete ? 1 : 0);
    } else {
      const Timing best = evaluate(robots, limits, zones, all, search.best_orders, true);
      row("optimal", best.makespan, best.waiting, bnb_seconds, search.complete ? 1 : 0);
    }
  }
  return 0;
}
