// Scheduling fleets (issue 13): crossing streams of a few hundred robots, where CPSM's
// zone-by-zone float orders can wait on each other in a cycle. The prioritized pass
// (src/schedule/priority_pass.hpp) gives orders without a cycle that its own times meet, the
// schedule passes the continuous-time verifier, and it is never worse than one global priority
// (the previous last resort). The timing network's solve is pinned against a plain
// Bellman-Ford-style relaxation of the same constraints.
#include "scenes.hpp"

#include "schedule/priority_pass.hpp"

#include <cpsm/plan/assemble.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/schedule/network.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <tbb/global_control.h>
#include <numeric>
#include <random>

namespace cpsm {
namespace {

struct Fleet {
  Scenario scenario;
  std::vector<RobotPath> paths;
  std::vector<PathGeometry> robots;
  std::vector<MotionLimits> limits;
};

Fleet fleet(std::uint64_t seed, int robots, double size, double radius) {
  Fleet f{scenes::crossing_fleet(seed, robots, size, radius), {}, {}, {}};
  f.paths = plan_paths(f.scenario, PlannerOptions{});
  f.robots = path_geometries(f.scenario, f.paths);
  f.limits = motion_limits(f.scenario);
  return f;
}

/// One global priority by float (the scheduler's last resort), for comparison.
double global_priority_makespan(const Fleet& f, const ConflictZones& zones) {
  const TimingNetwork network(f.robots, f.limits, zones);
  std::vector<double> alone;
  for (std::size_t r = 0; r < f.robots.size(); ++r) alone.push_back(travel_time(f.robots[r].length(), f.limits[r]));
  std::vector<std::size_t> by(f.robots.size()), rank(f.robots.size());
  std::iota(by.begin(), by.end(), 0);
  std::stable_sort(by.begin(), by.end(), [&](std::size_t a, std::size_t b) { return alone[a] > alone[b]; });
  for (std::size_t k = 0; k < by.size(); ++k) rank[by[k]] = k;
  std::vector<char> i_first(zones.size());
  for (std::size_t z = 0; z < zones.size(); ++z) {
    if (!zones[z].i_first_possible || !zones[z].j_first_possible) i_first[z] = zones[z].i_first_possible;
    else i_first[z] = rank[zones[z].i] < rank[zones[z].j];
  }
  const TimingNetwork::Solution sol = network.solve(i_first, true, 0.0);
  return sol.ok ? sol.makespan : 1e300;
}

TEST(FleetSchedule, PrioritizedPassWhereTheFloatOrdersCycle) {
  int prioritized = 0;
  // (robots, map size, seeds): 300 robots with seed 1 once collided by 7e-6 (the network timed
  // acceleration ramps by the continuous profile, the plan by its constant-speed pieces).
  struct Case {
    int robots;
    double size;
    std::uint64_t seeds;
  };
  for (const Case& c : {Case{200, 300.0, 4}, Case{240, 300.0, 4}, Case{300, 300.0, 2}}) {
    const int robots = c.robots;
    const double size = c.size;
    for (std::uint64_t seed = 1; seed <= c.seeds; ++seed) {
      const Fleet f = fleet(seed, robots, size, 0.5);
      const ScheduleResult r = schedule_paths(f.robots, f.limits, {});
      const std::string what = fmt::format("{} robots on {}², seed {}", robots, size, seed);
      ASSERT_EQ(r.status, ScheduleStatus::kSolved) << what << ": " << r.message;
      if (r.order_method != OrderMethod::kPrioritized) continue;
      ++prioritized;
      EXPECT_LE(r.makespan, global_priority_makespan(f, r.zones) + 1e-9) << what;
      // The schedule as a plan, checked by the verifier.
      const VerifyReport report = verify_plan(timed_plan(f.scenario, f.paths, r.trajectories, "cpsm", ""));
      EXPECT_TRUE(report.ok()) << what << ": " << report.violations.size() << " violations";
    }
  }
  EXPECT_GE(prioritized, 1) << "no instance of the family needed the prioritized pass";
}

/// When the trajectory is first at arc position s, and when it leaves it.
std::pair<double, double> arrive_and_leave(const Trajectory& tr, double s) {
  double at = 0, arrive = tr.back().t, leave = tr.back().t;
  bool arrived = false;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    const double len = distance(tr[k].p, tr[k + 1].p);
    if (!arrived && at + len >= s - 1e-9) {
      arrive = len > 0 ? tr[k].t + (tr[k + 1].t - tr[k].t) * std::clamp((s - at) / len, 0.0, 1.0) : tr[k].t;
      arrived = true;
    }
    if (at + len > s + 1e-9) {
      leave = len > 0 ? tr[k].t + (tr[k + 1].t - tr[k].t) * std::clamp((s - at) / len, 0.0, 1.0) : tr[k].t;
      return {arrive, leave};
    }
    at += len;
  }
  return {arrive, leave};
}

TEST(FleetSchedule, TrajectoriesPassEveryPointAtTheNetworksTime) {
  // What the timing network promises (a robot leaves each point of its path at the point's
  // time, and is there no later) is what the plan's knots do, for robots at constant speed and
  // with acceleration limits (rest-to-rest legs cut into constant-speed pieces), so every order
  // holds in the plan itself and not only in the network.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Fleet f = seed % 2 ? fleet(seed, 60, 150.0, 0.5) : Fleet{scenes::random_team(seed, 12), {}, {}, {}};
    Fleet g = f;
    if (g.paths.empty()) {
      g.paths = plan_paths(g.scenario, PlannerOptions{});
      g.robots = path_geometries(g.scenario, g.paths);
      g.limits = motion_limits(g.scenario);
    }
    const ScheduleResult r = schedule_paths(g.robots, g.limits, {});
    ASSERT_EQ(r.status, ScheduleStatus::kSolved);
    const TimingNetwork network(g.robots, g.limits, r.zones);
    std::vector<char> i_first(r.zones.size());
    for (std::size_t z = 0; z < r.zones.size(); ++z) i_first[z] = r.decisions[z].first == r.zones[z].i;
    const TimingNetwork::Solution sol = network.solve(i_first, true, 0.0);
    ASSERT_TRUE(sol.ok);
    std::size_t accelerating = 0;
    for (std::size_t k = 0; k < g.robots.size(); ++k) {
      accelerating += g.limits[k].max_accel.has_value();
      for (std::size_t v = network.first_node(k); v < network.end_node(k); ++v) {
        const auto [arrive, leave] = arrive_and_leave(r.trajectories[k], network.position(v));
        const double tol = 1e-7 * std::max(1.0, sol.t[v]);
        EXPECT_LE(arrive, sol.t[v] + tol) << "seed " << seed << ", robot " << k << ", point " << v;
        if (v + 1 < network.end_node(k)) {
          EXPECT_NEAR(leave, sol.t[v], tol) << "seed " << seed << ", robot " << k << ", point " << v;
        }
      }
    }
    EXPECT_GT(accelerating, 0u);
  }
}

TEST(FleetSchedule, SameScheduleWithOneAndTwoThreads) {
  // Conflict detection, the network's timelines, the orders and the decisions run on both
  // cores; the schedule must not depend on it.
  const Fleet f = fleet(2, 200, 300.0, 0.5);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    return schedule_paths(f.robots, f.limits, {});
  };
  const ScheduleResult one = run(1), two = run(2);
  ASSERT_EQ(one.status, ScheduleStatus::kSolved);
  ASSERT_EQ(one.zones.size(), two.zones.size());
  for (std::size_t z = 0; z < one.zones.size(); ++z) {
    ASSERT_EQ(one.zones[z].i, two.zones[z].i);
    ASSERT_EQ(one.zones[z].j, two.zones[z].j);
    ASSERT_EQ(one.zones[z].ci, two.zones[z].ci);
    ASSERT_EQ(one.decisions[z].first, two.decisions[z].first);
    ASSERT_EQ(one.decisions[z].second_time, two.decisions[z].second_time);
  }
  ASSERT_EQ(one.trajectories.size(), two.trajectories.size());
  for (std::size_t r = 0; r < one.trajectories.size(); ++r) {
    ASSERT_EQ(one.trajectories[r].size(), two.trajectories[r].size()) << r;
    for (std::size_t k = 0; k < one.trajectories[r].size(); ++k) {
      ASSERT_EQ(one.trajectories[r][k].t, two.trajectories[r][k].t);
      ASSERT_EQ(one.trajectories[r][k].p, two.trajectories[r][k].p);
    }
  }
  EXPECT_EQ(one.order_method, two.order_method);
}

TEST(FleetSchedule, VerifierReportSameWithOneAndTwoThreads) {
  // The verifier's pairs run on both cores: a scheduled fleet (no violation) and the same fleet
  // all leaving at once (hundreds of collisions) give the same report with 1 and 2 threads.
  const Fleet f = fleet(3, 120, 200.0, 0.5);
  const ScheduleResult r = schedule_paths(f.robots, f.limits, {});
  ASSERT_EQ(r.status, ScheduleStatus::kSolved);
  std::vector<Trajectory> at_once;
  for (std::size_t k = 0; k < f.robots.size(); ++k) at_once.push_back(time_path(f.robots[k].path, f.limits[k]));
  for (const std::vector<Trajectory>* trajectories : {&r.trajectories, static_cast<const std::vector<Trajectory>*>(&at_once)}) {
    const PlanFile plan = timed_plan(f.scenario, f.paths, *trajectories, "cpsm", "");
    auto run = [&](int threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      VerifyOptions options;
      options.max_violations = 100000;
      return verify_plan(plan, options);
    };
    const VerifyReport one = run(1), two = run(2);
    ASSERT_TRUE(one.closest_pair && two.closest_pair);
    EXPECT_EQ(one.closest_pair->a, two.closest_pair->a);
    EXPECT_EQ(one.closest_pair->b, two.closest_pair->b);
    EXPECT_EQ(one.closest_pair->gap, two.closest_pair->gap);
    ASSERT_EQ(one.violations.size(), two.violations.size());
    for (std::size_t k = 0; k < one.violations.size(); ++k) EXPECT_EQ(one.violations[k].message, two.violations[k].message);
    if (trajectories == &r.trajectories) {
      EXPECT_TRUE(one.ok());
    } else {
      EXPECT_GT(one.violations.size(), 10u);
    }
  }
}

TEST(FleetSchedule, PrioritizedPassOrdersHaveNoCycle) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    for (const double radius : {0.0, 0.5, 1.5}) {
      Fleet f = fleet(seed, 30 + static_cast<int>(seed) * 4, 150.0, radius);
      if (seed % 2 == 0) {
        for (MotionLimits& l : f.limits) l.max_accel.reset();  // every robot at constant speed
      }
      const ConflictZones zones = find_conflicts(f.robots);
      const TimingNetwork network(f.robots, f.limits, zones);
      std::vector<double> free_t(network.node_count()), floats;
      double longest = 0;
      for (std::size_t r = 0; r < f.robots.size(); ++r) longest = std::max(longest, travel_time(f.robots[r].length(), f.limits[r]));
      for (std::size_t r = 0; r < f.robots.size(); ++r) {
        floats.push_back(longest - travel_time(f.robots[r].length(), f.limits[r]));
        for (std::size_t v = network.first_node(r); v < network.end_node(r); ++v) {
          free_t[v] = profile_time_at(network.position(v), f.robots[r].length(), f.limits[r]);
          // Stored (acceleration limits) or computed (constant speed), the same bits.
          ASSERT_EQ(network.alone(v), free_t[v]) << "seed " << seed << ", node " << v;
        }
      }
      std::vector<char> forced(zones.size()), forced_i_first(zones.size(), 1);
      for (std::size_t z = 0; z < zones.size(); ++z) {
        forced[z] = !zones[z].i_first_possible || !zones[z].j_first_possible;
        forced_i_first[z] = zones[z].i_first_possible;
      }
      for (const double st : {0.0, 1.5}) {
        const auto orders = detail::priority_pass({network, zones, floats, forced, forced_i_first, true, st, nullptr});
        const std::string what = fmt::format("seed {}, radius {}, ST {}", seed, radius, st);
        ASSERT_TRUE(orders.has_value()) << what;
        const TimingNetwork::Solution sol = network.solve(orders->i_first, true, st);
        ASSERT_TRUE(sol.ok) << what;
        // At constant speed the pass's own times are the network's earliest times.
        bool constant_speed = true;
        for (const MotionLimits& l : f.limits) constant_speed &= !l.max_accel;
        const TimingNetwork::Solution adopted = network.adopt(orders->i_first, orders->t, true, st);
        EXPECT_EQ(adopted.ok, constant_speed) << what;
        if (adopted.ok) {
          for (std::size_t v = 0; v < sol.t.size(); ++v) ASSERT_NEAR(adopted.t[v], sol.t[v], 1e-9 * std::max(1.0, sol.t[v])) << what;
          EXPECT_EQ(adopted.stops, sol.stops) << what;
        }
      }
    }
  }
}

TEST(FleetSchedule, RecycledSolvesEqualFreshOnes) {
  // A solve writes into the arrays of a schedule handed back (TimingNetwork::recycle): its result
  // must be that of a fresh network, bit for bit, after solved, failed (cyclic) and recycled
  // solves of other orders, with and without acceleration limits and ST.
  int cyclic = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Fleet f = fleet(seed, 40, 90.0, 0.5);
    if (seed % 2 == 0) {
      for (MotionLimits& l : f.limits) l.max_accel.reset();
    }
    const ConflictZones zones = find_conflicts(f.robots);
    const TimingNetwork reused(f.robots, f.limits, zones);
    std::mt19937_64 rng(seed);
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<char> i_first(zones.size());
      for (std::size_t z = 0; z < zones.size(); ++z) {
        if (!zones[z].i_first_possible || !zones[z].j_first_possible) i_first[z] = zones[z].i_first_possible;
        else if (trial % 3 == 0) i_first[z] = static_cast<char>(rng() & 1);  // random: may cycle
        else i_first[z] = (zones[z].i < zones[z].j) == (trial % 3 == 1);     // a priority: acyclic
      }
      const double st = trial % 2 ? 1.5 : 0.0;
      TimingNetwork::Solution mine = reused.solve(i_first, true, st);
      const TimingNetwork fresh_network(f.robots, f.limits, zones);
      const TimingNetwork::Solution fresh = fresh_network.solve(i_first, true, st);
      ASSERT_EQ(mine.ok, fresh.ok) << "seed " << seed << ", trial " << trial;
      EXPECT_EQ(mine.i_first, i_first);
      if (mine.ok) {
        EXPECT_EQ(mine.t, fresh.t) << "seed " << seed << ", trial " << trial;
        EXPECT_EQ(mine.stops, fresh.stops);
        EXPECT_EQ(mine.makespan, fresh.makespan);
      } else {
        ++cyclic;
        // One stuck node per robot held up, each the first of its robot not reached.
        EXPECT_EQ(mine.stuck, fresh.stuck);
        ASSERT_FALSE(mine.stuck.empty());
        std::vector<char> seen(f.robots.size(), 0);
        for (const std::size_t v : mine.stuck) {
          EXPECT_FALSE(seen[reused.owner(v)]) << "robot " << reused.owner(v) << " twice";
          seen[reused.owner(v)] = 1;
        }
      }
      reused.recycle(std::move(mine));
    }
  }
  EXPECT_GT(cyclic, 0) << "no random orders cycled: the failed solves were not exercised";
}

TEST(FleetSchedule, NetworkSolveEqualsPlainRelaxation) {
  // Random orders that happen to be acyclic are compared with repeated relaxation of every
  // constraint (chains at constant speed, slice edges, ST edges) until nothing changes.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Fleet f = fleet(seed, 30, 80.0, 0.5);
    for (MotionLimits& l : f.limits) l.max_accel.reset();
    const ConflictZones zones = find_conflicts(f.robots);
    const TimingNetwork network(f.robots, f.limits, zones);
    std::vector<char> i_first(zones.size());
    for (std::size_t z = 0; z < zones.size(); ++z) i_first[z] = zones[z].i < zones[z].j;  // one priority: acyclic
    for (const double st : {0.0, 2.0}) {
      const TimingNetwork::Solution sol = network.solve(i_first, true, st);
      ASSERT_TRUE(sol.ok);
      std::vector<double> t(network.node_count(), 0.0);
      auto dt = [&](std::size_t v) {
        const std::size_t r = network.owner(v);
        return (network.position(v) - network.position(v - 1)) / f.limits[r].max_speed;
      };
      for (bool changed = true; changed;) {
        changed = false;
        auto raise = [&](std::size_t v, double bound) {
          if (bound > t[v] + 1e-9) {
            t[v] = bound;
            changed = true;
          }
        };
        for (std::size_t v = 0; v + 1 < network.node_count(); ++v) {
          if (network.next(v) == v + 1) raise(v + 1, t[v] + dt(v + 1));
        }
        for (std::size_t z = 0; z < zones.size(); ++z) {
          const auto pairs = network.zone_edges(z, i_first[z] != 0);
          for (std::size_t k = 0; k + 1 < pairs.size(); ++k) raise(pairs[k].second, t[pairs[k].first]);
          if (st > 0) {
            const auto [first, second] = pairs.back();
            const bool at_start = second == network.first_node(network.owner(second));
            if (at_start) raise(second, t[first] + st);
            else raise(second - 1, t[first] + st - dt(second));
          }
        }
      }
      for (std::size_t v = 0; v < t.size(); ++v) {
        ASSERT_NEAR(sol.t[v], t[v], 1e-6) << "seed " << seed << ", node " << v;
      }
    }
  }
}

}  // namespace
}  // namespace cpsm
