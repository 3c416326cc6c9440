#include <cpsm/schedule/scheduler.hpp>

#include "online_order.hpp"

#include <cpsm/schedule/network.hpp>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <functional>
#include <numeric>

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

namespace {

using TimeFn = std::function<double(std::size_t, double)>;

/// The scheduling network's robot chains, for the online order: each point's successor and
/// predecessor along its robot's path (`total`: none).
struct NetworkChains {
  const TimingNetwork& network;
  std::size_t total;
  std::size_t next(std::size_t v) const { return network.next(v); }
  std::size_t previous(std::size_t v) const {
    return v > 0 && network.owner(v - 1) == network.owner(v) ? v - 1 : total;
  }
};

/// CPSM's passing order at a conflict zone (the paper's Step 4 of III.B with Cases 1-4: the
/// robot that can absorb a wait in its total float lets the other pass), given when each robot
/// would get where (`at`): how much each order would delay the second robot, and how much of
/// that its float cannot absorb (the project's delay, Case 4's enlargement). The smaller project
/// delay wins, then the smaller delay, then the paper's rule: the larger total float passes
/// first. True: robot c.i passes first.
bool cpsm_passes_i_first(const ConflictZone& c, const TimeFn& at, double st, double float_i, double float_j) {
  auto delay = [&](const std::vector<ZoneSlice>& slices, std::size_t first, std::size_t second, double c_first,
                   double c_second) {
    double d = std::max(0.0, at(first, c_first) + st - at(second, c_second));  // ST after the first
    for (const ZoneSlice& sl : slices) d = std::max(d, at(first, sl.to) - at(second, sl.other_from));
    return d;
  };
  const double dj = delay(c.i_slices, c.i, c.j, c.ci, c.cj);  // i first: j waits
  const double di = delay(c.j_slices, c.j, c.i, c.cj, c.ci);  // j first: i waits
  const double pj = std::max(0.0, dj - float_j), pi = std::max(0.0, di - float_i);
  if (std::abs(pj - pi) > 1e-9) return pj < pi;
  if (std::abs(dj - di) > 1e-9) return dj < di;
  return float_i >= float_j;
}

/// The paper's own node model: first come, first served at a node, the larger float first on a
/// tie.
template <class FloatFn>
bool first_come_first_served(const ConflictZone& c, const TimeFn& at, const FloatFn& robot_float) {
  const double ti = at(c.i, c.ci), tj = at(c.j, c.cj);
  return ti < tj || (ti == tj && robot_float(c.i) >= robot_float(c.j));
}

}  // namespace

ScheduleResult schedule_paths(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                              const ScheduleParams& params, const Termination& termination,
                              const ProgressFn& progress) {
  ScheduleResult result;
  const std::size_t n = robots.size();
  auto timed_out = [&](const char* during) {
    result.status = ScheduleStatus::kTimeout;
    result.message = fmt::format("the time limit ran out {}", during);
    result.trajectories.clear();
    return result;
  };
  result.zones = find_conflicts(robots, params.conflicts, termination, progress);
  if (termination.should_stop()) return timed_out("while finding where the paths conflict");
  const auto& zones = result.zones;
  const double st = params.safe_time.value_or(0.0);

  for (std::size_t r = 0; r < n; ++r) {
    result.free_time.push_back(travel_time(robots[r].length(), limits[r]));
  }
  const double longest = n ? *std::max_element(result.free_time.begin(), result.free_time.end()) : 0.0;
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

  const TimingNetwork network(robots, limits, zones);
  const std::size_t total = network.node_count();

  using TimeFn = std::function<double(std::size_t, double)>;
  auto decide = [&](const TimeFn& at) {
    std::vector<char> i_first(zones.size(), 1);
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const ConflictZone& c = zones[z];
      if (forced[z]) i_first[z] = forced_i_first[z];
      else if (params.model == ConflictModel::kNodes) i_first[z] = first_come_first_served(c, at, robot_float);
      else i_first[z] = cpsm_passes_i_first(c, at, st, robot_float(c.i), robot_float(c.j));
    }
    return i_first;
  };

  using Solution = TimingNetwork::Solution;
  const bool slices = params.model == ConflictModel::kContinuous;
  auto solve_network = [&](const std::vector<char>& i_first) { return network.solve(i_first, slices, st, termination); };

  const TimeFn free_fn = [&](std::size_t r, double s) { return free_at(r, s); };
  Solution best = solve_network(decide(free_fn));
  if (best.timed_out) return timed_out("while timing the robots");
  if (!best.ok) {
    // The float rule made orders that wait on each other. Add the orders one zone at a time, in
    // the order the robots get there, each the preferred way unless that would close a cycle
    // with those already fixed (then the other way): a network without cycles by construction.
    const std::vector<char> preferred = decide(free_fn);
    // The network must stay acyclic as orders are added: an online topological order (see
    // online_order.hpp), starting from the free times, which increase along each robot's chain.
    std::vector<std::size_t> initial(total);
    {
      std::vector<double> key(total);
      for (std::size_t v = 0; v < total; ++v) key[v] = free_at(network.owner(v), network.position(v));
      std::iota(initial.begin(), initial.end(), 0);
      std::stable_sort(initial.begin(), initial.end(), [&](std::size_t a, std::size_t b) {
        return key[a] < key[b] || (key[a] == key[b] && a < b);
      });
    }
    const NetworkChains chains{network, total};
    detail::OnlineOrder<NetworkChains> order(chains, initial);
    // Work budget (nodes searched and reordered): where waits reach across much of the network
    // the reorders grow with it; past the budget the pass gives up for the global priority below.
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
    Solution fallback;
    if (order.work() <= work_budget) fallback = solve_network(i_first);
    if (fallback.timed_out) return timed_out("while timing the robots");
    if (!fallback.ok) {
      // Last resort: one global priority (the more critical robot first, then scenario order),
      // which cannot cycle except through forced orders.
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
  // Improve: decide again with the times the current schedule actually gives, keep the best.
  for (int round = 0; round < params.improvement_rounds; ++round) {
    if (termination.should_stop()) {
      result.rounds_cut = true;
      break;
    }
    const Solution& cur = best;
    const TimeFn solved_fn = [&](std::size_t r, double s) { return network.time_at(cur, r, s); };
    Solution next = solve_network(decide(solved_fn));
    if (next.timed_out) {
      result.rounds_cut = true;
      break;
    }
    if (!next.ok || next.makespan >= best.makespan - 1e-9) break;
    best = std::move(next);
  }
  // Re-sequencing crowded points. CPSM chooses each zone's order on its own (by float); where
  // many robots meet at one point those choices need not form one sequence, and some robots
  // wait twice. Here each crowded point's robots get one sequence, improved by moving one robot
  // at a time, every zone of the point ordered by it.
  if (params.order_search_evaluations > 0 && !zones.empty() && !termination.should_stop()) {
    // Each evaluation solves the whole network: fewer of them on large networks.
    const std::size_t budget = std::min<std::size_t>(static_cast<std::size_t>(params.order_search_evaluations),
                                                     std::max<std::size_t>(20, 40'000'000 / std::max<std::size_t>(total, 1)));
    auto objective = [&](const Solution& sol) {
      double soc = 0;
      for (std::size_t r = 0; r < n; ++r) soc += network.time_at(sol, r, robots[r].length());
      return std::pair{sol.makespan, soc};
    };
    auto better = [](std::pair<double, double> a, std::pair<double, double> b) {
      const double eps = 1e-9 * std::max(1.0, b.first);
      return a.first < b.first - eps || (a.first <= b.first + eps && a.second < b.second - eps * 10);
    };
    // Crowded points: zones whose crossing points lie within the robots' sizes of each other.
    std::vector<std::size_t> parent(zones.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::function<std::size_t(std::size_t)> find = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    if (zones.size() <= 4000) {
      for (std::size_t a = 0; a < zones.size(); ++a) {
        for (std::size_t b = a + 1; b < zones.size(); ++b) {
          const double size = std::max(robots[zones[a].i].radius + robots[zones[a].j].radius,
                                       robots[zones[b].i].radius + robots[zones[b].j].radius);
          if (distance(zones[a].point, zones[b].point) <= std::max(size, 1e-9)) parent[find(a)] = find(b);
        }
      }
    }
    std::vector<std::vector<std::size_t>> points(zones.size());
    for (std::size_t z = 0; z < zones.size(); ++z) points[find(z)].push_back(z);
    std::vector<std::vector<std::size_t>> crowded;
    for (auto& p : points) {
      std::vector<std::size_t> who;
      for (std::size_t z : p) {
        who.push_back(zones[z].i);
        who.push_back(zones[z].j);
      }
      std::sort(who.begin(), who.end());
      if (std::unique(who.begin(), who.end()) - who.begin() >= 3) crowded.push_back(std::move(p));
    }
    std::stable_sort(crowded.begin(), crowded.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    auto current = objective(best);
    for (const std::vector<std::size_t>& point : crowded) {
      if (result.order_evaluations >= budget) break;
      // Its robots in the order the schedule passes them there.
      std::vector<std::pair<double, std::size_t>> passing;
      for (std::size_t z : point) {
        passing.push_back({network.time_at(best, zones[z].i, zones[z].ci), zones[z].i});
        passing.push_back({network.time_at(best, zones[z].j, zones[z].cj), zones[z].j});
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
        if (sol.timed_out || !sol.ok) return false;
        const auto value = objective(sol);
        if (!better(value, current)) return false;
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
  const std::vector<char>& i_first = best.i_first;
  TimingNetwork::Timed timed = network.trajectories(best);
  result.trajectories = std::move(timed.trajectories);
  result.arrival = std::move(timed.arrival);
  result.waiting = std::move(timed.waiting);
  result.makespan = timed.makespan;

  // The decisions with the times each robot passes the zone's crossing point.
  auto time_at = [&](std::size_t r, double s) { return time_reaching(result.trajectories[r], s); };
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const ConflictZone& c = zones[z];
    PassingDecision d;
    d.zone = z;
    d.first = i_first[z] ? c.i : c.j;
    d.second = i_first[z] ? c.j : c.i;
    d.forced = forced[z];
    d.first_time = time_at(d.first, i_first[z] ? c.ci : c.cj);
    d.second_time = time_at(d.second, i_first[z] ? c.cj : c.ci);
    result.decisions.push_back(d);
  }
  return result;
}

}  // namespace cpsm
