#include <cpsm/schedule/scheduler.hpp>

#include "large_arrays.hpp"
#include "online_order.hpp"
#include "priority_pass.hpp"

#include <cpsm/schedule/network.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <functional>
#include <numeric>
#include <optional>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

namespace cpsm {

const char* to_string(ScheduleStatus status) {
  switch (status) {
    case ScheduleStatus::kSolved: return "solved";
    case ScheduleStatus::kInfeasible: return "infeasible";
    case ScheduleStatus::kDeadlock: return "deadlock";
    case ScheduleStatus::kTimeout: return "timeout";
  }
  return "?";
}

const char* to_string(OrderMethod method) {
  switch (method) {
    case OrderMethod::kFloatRule: return "float rule";
    case OrderMethod::kOnlineOrder: return "float rule without cycles";
    case OrderMethod::kPrioritized: return "prioritized pass";
    case OrderMethod::kGlobalPriority: return "global priority";
  }
  return "?";
}

namespace {

/// Each network node's time alone at full speed: at(r, v) for node v of robot r.
struct AloneTimes {
  const TimingNetwork& network;
  double at(std::size_t r, std::size_t v) const { return network.alone(r, v); }
};

/// A schedule's times per node, the same interface.
struct NodeTimes {
  const std::vector<double>& t;
  double at(std::size_t, std::size_t v) const { return t[v]; }
};

/// The scheduling network's robot chains, for the online order: each point's successor and
/// predecessor along its robot's path (`total`: none).
struct NetworkChains {
  const TimingNetwork& network;
  std::size_t total;
  std::size_t next(std::size_t v) const { return network.next(v); }
  std::size_t previous(std::size_t v) const { return network.previous(v); }
};

/// CPSM's passing order at a conflict zone (the paper's Step 4 of III.B with Cases 1-4: the
/// robot that can absorb a wait in its total float lets the other pass), given when each robot
/// would pass each point of the network (`t`, per node): how much each order would delay the
/// second robot, and how much of that its float cannot absorb (the project's delay, Case 4's
/// enlargement). The smaller project delay wins, then the smaller delay, then the paper's rule:
/// the larger total float passes first. True: robot c.i passes first.
template <class Times>
bool cpsm_passes_i_first(const TimingNetwork& network, const ConflictZone& c, std::size_t z, const Times& t, double st,
                         double float_i, double float_j) {
  // The order edges of a side say "the second does not reach the edge's head before the first
  // has reached its tail"; the last is the crossing points' pair (ST after the first).
  auto delay = [&](bool i_first) {
    const auto pairs = network.zone_edges(z, i_first);
    const std::size_t first = i_first ? c.i : c.j, second = i_first ? c.j : c.i;
    double d = std::max(0.0, t.at(first, pairs.back().first) + st - t.at(second, pairs.back().second));
    for (std::size_t k = 0; k + 1 < pairs.size(); ++k) d = std::max(d, t.at(first, pairs[k].first) - t.at(second, pairs[k].second));
    return d;
  };
  const double dj = delay(true);   // i first: j waits
  const double di = delay(false);  // j first: i waits
  const double pj = std::max(0.0, dj - float_j), pi = std::max(0.0, di - float_i);
  if (std::abs(pj - pi) > 1e-9) return pj < pi;
  if (std::abs(dj - di) > 1e-9) return dj < di;
  return float_i >= float_j;
}

/// The paper's own node model: first come, first served at a node, the larger float first on a
/// tie.
template <class Times>
bool first_come_first_served(const TimingNetwork& network, const ConflictZone& c, std::size_t z, const Times& t,
                             double float_i, double float_j) {
  const auto crossing = network.zone_edges(z, true).back();  // (i's crossing node, j's)
  const double ti = t.at(c.i, crossing.first), tj = t.at(c.j, crossing.second);
  return ti < tj || (ti == tj && float_i >= float_j);
}

/// Groups of zones whose crossing points lie within `reach(a, b)` of each other (union-find over
/// a uniform grid of cell `cell`, so linear in the zones for bounded density).
template <class Reach>
std::vector<std::vector<std::size_t>> nearby_groups(const ConflictZones& zones, double cell,
                                                    const Reach& reach) {
  std::vector<std::size_t> parent(zones.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  cell = std::max(cell, 1e-9);
  using Key = std::pair<long long, long long>;
  std::vector<std::pair<Key, std::size_t>> cells(zones.size());
  for (std::size_t z = 0; z < zones.size(); ++z) {
    cells[z] = {{static_cast<long long>(std::floor(zones[z].point.x / cell)),
                 static_cast<long long>(std::floor(zones[z].point.y / cell))}, z};
  }
  std::sort(cells.begin(), cells.end());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const auto [kx, ky] = cells[k].first;
    const std::size_t a = cells[k].second;
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        auto it = std::lower_bound(cells.begin(), cells.end(), std::pair{Key{kx + dx, ky + dy}, std::size_t{0}});
        for (; it != cells.end() && it->first == Key{kx + dx, ky + dy}; ++it) {
          const std::size_t b = it->second;
          if (b > a && distance(zones[a].point, zones[b].point) <= reach(a, b)) parent[find(a)] = find(b);
        }
      }
    }
  }
  std::vector<std::vector<std::size_t>> groups(zones.size());
  for (std::size_t z = 0; z < zones.size(); ++z) groups[find(z)].push_back(z);
  std::erase_if(groups, [](const auto& g) { return g.empty(); });
  return groups;
}

}  // namespace

ScheduleResult schedule_paths(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                              const ScheduleParams& params, const Termination& termination,
                              const ProgressFn& progress) {
  ScheduleResult result;
  const std::size_t n = robots.size();
  auto lap = [clock = std::chrono::steady_clock::now()](double& into) mutable {
    const auto now = std::chrono::steady_clock::now();
    into += std::chrono::duration<double>(now - clock).count();
    clock = now;
  };
  auto timed_out = [&](const char* during) {
    result.status = ScheduleStatus::kTimeout;
    result.message = fmt::format("the time limit ran out {}", during);
    result.trajectories.clear();
    return result;
  };
  result.zones = find_conflicts(robots, params.conflicts, termination, progress);
  if (termination.should_stop()) return timed_out("while finding where the paths conflict");
  lap(result.seconds.conflicts);
  const auto& zones = result.zones;
  const double st = params.safe_time.value_or(0.0);

  for (std::size_t r = 0; r < n; ++r) {
    result.free_time.push_back(travel_time(robots[r].length(), limits[r]));
  }
  const double longest = n ? *std::max_element(result.free_time.begin(), result.free_time.end()) : 0.0;
  // The paper's total float of each robot: how much it can be late without lengthening the
  // project (the longest robot's time alone).
  auto free_at = [&](std::size_t r, double s) { return profile_time_at(s, robots[r].length(), limits[r]); };
  auto robot_float = [&](std::size_t r) { return longest - result.free_time[r]; };

  // Infeasible pairs first: no order works.
  std::vector<char> forced(zones.size(), 0), forced_i_first(zones.size(), 1);
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const ConflictZone& c = zones[z];
    if (params.model == ConflictModel::kNodes) continue;
    if (!c.i_first_possible && !c.j_first_possible) {
      result.status = ScheduleStatus::kInfeasible;
      result.culprits = {c.i, c.j};
      result.where = c.point;
      result.message = "the two robots must pass each other where neither can wait: one of them "
                       "starts or ends in the other's way";
      return result;
    }
    if (!c.i_first_possible || !c.j_first_possible) {
      forced[z] = 1;
      forced_i_first[z] = c.i_first_possible;
    }
  }

  // Held in an optional so that it can be let go before the decisions are written (at 1,000
  // crossing robots it is some 150 MB, and the decisions the last 18 MB of the peak).
  std::optional<const TimingNetwork> held_network(std::in_place, robots, limits, zones);
  const TimingNetwork& network = *held_network;
  const std::size_t total = network.node_count();
  if (termination.should_stop()) return timed_out("while building the timing network");
  lap(result.seconds.network);

  // Each robot's time alone at full speed at every point of the network (computed, not stored:
  // see TimingNetwork::alone).
  const AloneTimes free_t{network};
  auto decide = [&](const auto& t) {
    // Each zone on its own (both cores; the same orders whatever the thread count).
    std::vector<char> i_first(zones.size(), 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, zones.size(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t z = range.begin(); z != range.end(); ++z) {
        const ConflictZone& c = zones[z];
        const double fi = robot_float(c.i), fj = robot_float(c.j);
        if (forced[z]) i_first[z] = forced_i_first[z];
        else if (params.model == ConflictModel::kNodes) i_first[z] = first_come_first_served(network, c, z, t, fi, fj);
        else i_first[z] = cpsm_passes_i_first(network, c, z, t, st, fi, fj);
      }
    });
    return i_first;
  };

  using Solution = TimingNetwork::Solution;
  const bool slices = params.model == ConflictModel::kContinuous;
  auto solve_network = [&](const std::vector<char>& i_first) { return network.solve(i_first, slices, st, termination); };

  // When the float rule's orders wait on each other in a cycle, a prioritized pass gives the
  // orders (see below); on networks too large for the online order it is the only way, so there
  // it runs beside the float rule's solve, on the other core, and is dropped if not needed.
  // Beyond kSideBySideNodes (some 4,000 crossing robots) it runs after the solve instead, in the
  // solve's own times array: side by side, the two arrays of times were an eighth of the peak.
  // The orders and times are the same either way.
  constexpr std::size_t kOnlineOrderNodes = 200'000;
  constexpr std::size_t kSideBySideNodes = 50'000'000;
  std::vector<double> floats(n);
  for (std::size_t r = 0; r < n; ++r) floats[r] = robot_float(r);
  const detail::PriorityPassInput pass_input{network, zones, floats, forced, forced_i_first, slices, st, &termination};
  std::optional<detail::PriorityPassResult> by_priority;
  bool pass_done = false;
  Solution best;
  if (total > kOnlineOrderNodes && total <= kSideBySideNodes) {
    tbb::parallel_invoke([&] { best = solve_network(decide(free_t)); },
                         [&] { by_priority = detail::priority_pass(pass_input); });
    pass_done = true;
    if (best.ok) by_priority.reset();
  } else {
    best = solve_network(decide(free_t));
  }
  if (best.timed_out) return timed_out("while timing the robots");
  auto objective = [&](const Solution& sol) {
    double soc = 0;
    for (std::size_t r = 0; r < n; ++r) soc += sol.t[network.end_node(r) - 1];
    return std::pair{sol.makespan, soc};
  };
  auto better = [](std::pair<double, double> a, std::pair<double, double> b) {
    const double eps = 1e-9 * std::max(1.0, b.first);
    return a.first < b.first - eps || (a.first <= b.first + eps && a.second < b.second - eps * 10);
  };
  if (!best.ok) {
    // Its times are of no use now: the pass writes into them, or the next solve.
    std::vector<double> storage;
    if (pass_done) network.recycle(std::move(best));
    else storage = std::move(best.t);
    best = Solution{};
    if (total > kSideBySideNodes) network.release_work();  // memory binds there, not faults
    // The float rule made orders that wait on each other. Two ways to orders without a cycle:
    // (1) a prioritized pass (priority_pass.hpp): linear in the network, the critical robots
    // first, the others using the gaps between them;
    if (!pass_done) by_priority = detail::priority_pass(pass_input, std::move(storage));
    if (termination.should_stop()) return timed_out("while ordering the robots");
    Solution prioritized;
    if (by_priority) {
      // At constant speed the pass's times are the network's own; otherwise solve for them.
      prioritized = network.adopt(by_priority->i_first, std::move(by_priority->t), slices, st);
      if (!prioritized.ok) prioritized = solve_network(by_priority->i_first);
    }
    if (prioritized.timed_out) return timed_out("while timing the robots");
    // (2) on networks of moderate size, or when (1) failed: the float rule's own orders, zone
    // by zone in the order the robots get there, each the preferred way unless that would close
    // a cycle with those already fixed (then the other way). The better of the two is kept.
    Solution fallback;
    if (!prioritized.ok || total <= kOnlineOrderNodes) {
      const std::vector<char> preferred = decide(free_t);
      // The network must stay acyclic as orders are added: an online topological order (see
      // online_order.hpp), starting from the free times, which increase along each robot's chain.
      std::vector<std::size_t> initial(total);
      std::iota(initial.begin(), initial.end(), 0);
      {
        std::vector<double> alone(total);
        for (std::size_t r = 0; r < n; ++r) {
          for (std::size_t v = network.first_node(r); v < network.end_node(r); ++v) alone[v] = free_t.at(r, v);
        }
        std::stable_sort(initial.begin(), initial.end(), [&](std::size_t a, std::size_t b) { return alone[a] < alone[b]; });
      }
      const NetworkChains chains{network, total};
      detail::OnlineOrder<NetworkChains> order(chains, initial);
      // Work budget (nodes searched and reordered): where waits reach across much of the network
      // the reorders grow with it; past the budget the pass gives up.
      const std::size_t work_budget = 5 * total + 200'000;
      const bool crossing_edges = st > 0 || params.model == ConflictModel::kNodes;
      auto edges_of = [&](std::size_t z, bool first_is_i) {
        auto e = network.order_edges(z, first_is_i);
        // The network's ST edge bounds the arrival at the crossing: it ends at the node before.
        if (crossing_edges && chains.previous(e.back().second) < total) e.back().second = chains.previous(e.back().second);
        if (!crossing_edges) e.pop_back();
        return e;
      };
      std::vector<std::size_t> sequence(zones.size());
      std::iota(sequence.begin(), sequence.end(), 0);
      auto entry = [&](std::size_t z) { return std::min(free_at(zones[z].i, zones[z].ai), free_at(zones[z].j, zones[z].aj)); };
      std::stable_sort(sequence.begin(), sequence.end(), [&](std::size_t a, std::size_t b) {
        if (forced[a] != forced[b]) return forced[a] > forced[b];  // forced orders first
        return entry(a) < entry(b);
      });
      std::vector<char> i_first(zones.size(), 1);
      for (std::size_t z : sequence) {
        if (order.work() > work_budget) break;
        if ((z & 1023) == 0 && termination.should_stop()) return timed_out("while ordering the robots");
        bool choice = forced[z] ? static_cast<bool>(forced_i_first[z]) : static_cast<bool>(preferred[z]);
        i_first[z] = choice;
        if (order.add_all(edges_of(z, choice))) continue;
        if (forced[z]) continue;  // leave it to the solve below to report the deadlock
        choice = !choice;
        i_first[z] = choice;
        order.add_all(edges_of(z, choice));  // when both close a cycle the solve below reports it
      }
      if (order.work() <= work_budget) fallback = solve_network(i_first);
      if (fallback.timed_out) return timed_out("while timing the robots");
      result.order_method = OrderMethod::kOnlineOrder;
      if (!fallback.ok && !prioritized.ok) {
        // Last resort: one global priority (the more critical robot first, then scenario
        // order), which cannot cycle except through forced orders.
        std::vector<std::size_t> rank(n), by(n);
        std::iota(by.begin(), by.end(), 0);
        std::stable_sort(by.begin(), by.end(), [&](std::size_t a, std::size_t b) { return robot_float(a) < robot_float(b); });
        for (std::size_t k = 0; k < n; ++k) rank[by[k]] = k;
        for (std::size_t z = 0; z < zones.size(); ++z) {
          i_first[z] = forced[z] ? forced_i_first[z] : rank[zones[z].i] < rank[zones[z].j];
        }
        Solution priority = solve_network(i_first);
        if (priority.timed_out) return timed_out("while timing the robots");
        if (priority.ok) fallback = std::move(priority);
        result.order_method = OrderMethod::kGlobalPriority;
      }
    }
    if (prioritized.ok && (!fallback.ok || !better(objective(fallback), objective(prioritized)))) {
      network.recycle(std::move(fallback));
      fallback = std::move(prioritized);
      result.order_method = OrderMethod::kPrioritized;
    } else {
      network.recycle(std::move(prioritized));
    }
    if (!fallback.ok) {
      result.status = ScheduleStatus::kDeadlock;
      std::vector<char> involved(n, 0);
      for (std::size_t node : fallback.stuck) involved[network.owner(node)] = 1;
      for (std::size_t r = 0; r < n; ++r) {
        if (involved[r]) result.culprits.push_back(r);
      }
      result.message = "the passing orders wait on each other in a cycle (deadlock)";
      return result;
    }
    best = std::move(fallback);
  }
  lap(result.seconds.orders);
  // The order search below: each evaluation solves the whole network, at most kSearchWork node
  // visits in all, so that it costs a bounded multiple of the first schedule (none on large
  // networks).
  constexpr std::size_t kSearchWork = 4'000'000;
  const std::size_t search_size = total + zones.size() * 8;
  // A handful of evaluations could not move one robot through a point's sequence: none then.
  constexpr std::size_t kFewestEvaluations = 8;
  std::size_t budget = std::min<std::size_t>(static_cast<std::size_t>(std::max(params.order_search_evaluations, 0)),
                                             kSearchWork / std::max<std::size_t>(search_size, 1));
  if (budget < std::min<std::size_t>(kFewestEvaluations, static_cast<std::size_t>(std::max(params.order_search_evaluations, 0)))) budget = 0;
  // Improve: decide again with the times the current schedule actually gives, while that
  // shortens the makespan. The best of the rounds, or none (not ok) when none is better; `best`
  // itself is only read.
  auto improve = [&]() {
    Solution improved;
    for (int round = 0; round < params.improvement_rounds; ++round) {
      if (termination.should_stop()) {
        result.rounds_cut = true;
        break;
      }
      const Solution& from = improved.ok ? improved : best;
      std::vector<char> orders = decide(NodeTimes{from.t});
      // The same orders give the same times (on a fleet the prioritized pass's orders are
      // usually kept): no solve then.
      if (orders == from.i_first) break;
      Solution next = solve_network(orders);
      if (next.timed_out) {
        result.rounds_cut = true;
        break;
      }
      if (!next.ok || next.makespan >= from.makespan - 1e-9) {
        network.recycle(std::move(next));
        break;
      }
      if (improved.ok) network.recycle(std::move(improved));
      improved = std::move(next);
    }
    return improved;
  };
  // Where no order search follows (large networks), the trajectories of the schedule so far are
  // built beside the rounds, on the other core: on a fleet the rounds rarely find a shorter one,
  // and then they are the answer (their time counts as the rounds').
  std::optional<TimingNetwork::Timed> early;
  {
    Solution improved;
    if (budget == 0 && params.improvement_rounds > 0) {
      tbb::parallel_invoke([&] { improved = improve(); }, [&] { early = network.trajectories(best); });
    } else {
      improved = improve();
    }
    if (improved.ok) {
      network.recycle(std::move(best));
      best = std::move(improved);
      early.reset();
    }
  }
  lap(result.seconds.rounds);
  // Re-sequencing crowded points. CPSM chooses each zone's order on its own (by float); where
  // many robots meet at one point those choices need not form one sequence, and some robots
  // wait twice. Here each crowded point's robots get one sequence, improved by moving one robot
  // at a time, every zone of the point ordered by it.
  if (params.order_search_evaluations > 0 && !zones.empty() && !termination.should_stop()) {
    // Crowded points: zones whose crossing points lie within the robots' sizes of each other.
    double max_size = 0;
    for (const ConflictZone& c : zones) max_size = std::max(max_size, robots[c.i].radius + robots[c.j].radius);
    std::vector<std::vector<std::size_t>> crowded;
    if (budget > 0) {
      auto reach = [&](std::size_t a, std::size_t b) {
        return std::max({robots[zones[a].i].radius + robots[zones[a].j].radius,
                         robots[zones[b].i].radius + robots[zones[b].j].radius, 1e-9});
      };
      for (auto& p : nearby_groups(zones, max_size, reach)) {
        std::vector<std::size_t> who;
        for (std::size_t z : p) {
          who.push_back(zones[z].i);
          who.push_back(zones[z].j);
        }
        std::sort(who.begin(), who.end());
        if (std::unique(who.begin(), who.end()) - who.begin() >= 3) crowded.push_back(std::move(p));
      }
    }
    std::stable_sort(crowded.begin(), crowded.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    auto current = objective(best);
    for (const std::vector<std::size_t>& point : crowded) {
      if (result.order_evaluations >= budget) break;
      // Its robots in the order the schedule passes them there.
      std::vector<std::pair<double, std::size_t>> passing;
      for (std::size_t z : point) {
        const auto crossing = network.zone_edges(z, true).back();
        passing.push_back({best.t[crossing.first], zones[z].i});
        passing.push_back({best.t[crossing.second], zones[z].j});
      }
      std::sort(passing.begin(), passing.end());
      std::vector<std::size_t> sequence;
      for (const auto& [t, r] : passing) {
        if (std::find(sequence.begin(), sequence.end(), r) == sequence.end()) sequence.push_back(r);
      }
      auto orders_of = [&](const std::vector<std::size_t>& seq) {
        std::vector<char> i_first = best.i_first;
        std::vector<std::size_t> rank(n, 0);
        for (std::size_t k = 0; k < seq.size(); ++k) rank[seq[k]] = k;
        for (std::size_t z : point) {
          if (!forced[z]) i_first[z] = rank[zones[z].i] < rank[zones[z].j];
        }
        return i_first;
      };
      auto evaluate = [&](const std::vector<std::size_t>& seq) -> bool {
        if (result.order_evaluations >= budget || termination.should_stop()) return false;
        ++result.order_evaluations;
        Solution sol = solve_network(orders_of(seq));
        const auto value = sol.ok ? objective(sol) : current;
        if (sol.timed_out || !sol.ok || !better(value, current)) {
          network.recycle(std::move(sol));
          return false;
        }
        network.recycle(std::move(best));
        best = std::move(sol);
        current = value;
        ++result.order_improvements;
        return true;
      };
      // The sequence itself first (it may already be better than the zone-by-zone orders).
      evaluate(sequence);
      for (bool improved = true; improved && result.order_evaluations < budget;) {
        improved = false;
        for (std::size_t from = 0; from < sequence.size() && !improved; ++from) {
          for (std::size_t to = 0; to < sequence.size() && !improved; ++to) {
            if (to == from) continue;
            std::vector<std::size_t> moved = sequence;
            const std::size_t r = moved[from];
            moved.erase(moved.begin() + static_cast<std::ptrdiff_t>(from));
            moved.insert(moved.begin() + static_cast<std::ptrdiff_t>(to), r);
            if (evaluate(moved)) {
              sequence = std::move(moved);
              improved = true;
            }
          }
        }
      }
      if (termination.should_stop()) {
        result.rounds_cut = true;
        break;
      }
    }
  }
  lap(result.seconds.search);
  if (result.order_improvements > 0) early.reset();  // (none: early is made only where no search runs)
  TimingNetwork::Timed timed = early ? std::move(*early) : network.trajectories(best);
  // The network, its recycled arrays and the schedule's times are done with.
  const std::vector<char> i_first = std::move(best.i_first);
  best = Solution{};
  held_network.reset();
  result.trajectories = std::move(timed.trajectories);
  result.arrival = std::move(timed.arrival);
  result.waiting = std::move(timed.waiting);
  result.makespan = timed.makespan;

  // The decisions with the times each robot passes the zone's crossing point.
  std::vector<TrajectoryClock> clocks(result.trajectories.begin(), result.trajectories.end());
  auto time_at = [&](std::size_t r, double s) { return clocks[r].reaching(s); };
  detail::reserve_large(result.decisions, zones.size());
  result.decisions.resize(zones.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, zones.size(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t z = range.begin(); z != range.end(); ++z) {
      const ConflictZone& c = zones[z];
      PassingDecision& d = result.decisions[z];
      d.zone = z;
      d.first = i_first[z] ? c.i : c.j;
      d.second = i_first[z] ? c.j : c.i;
      d.forced = forced[z];
      d.first_time = time_at(d.first, i_first[z] ? c.ci : c.cj);
      d.second_time = time_at(d.second, i_first[z] ? c.cj : c.ci);
    }
  });
  lap(result.seconds.trajectories);
  return result;
}

}  // namespace cpsm
