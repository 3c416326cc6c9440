#include <cpsm/schedule/scheduler.hpp>

#include <cpsm/schedule/network.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <numeric>

namespace cpsm {

const char* to_string(ScheduleStatus status) {
  switch (status) {
    case ScheduleStatus::kSolved: return "solved";
    case ScheduleStatus::kInfeasible: return "infeasible";
    case ScheduleStatus::kDeadlock: return "deadlock";
  }
  return "?";
}

ScheduleResult schedule_paths(const std::vector<PathGeometry>& robots,
                              const std::vector<MotionLimits>& limits, const ScheduleParams& params) {
  ScheduleResult result;
  const std::size_t n = robots.size();
  result.zones = find_conflicts(robots, params.conflicts);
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

  // CPSM's choice at a zone, given when each robot would get where: how much each order would
  // delay the second robot, and how much of that its float cannot absorb (the project's delay).
  // The smaller project delay wins, then the smaller delay, then the paper's rule: the larger
  // total float passes first.
  using TimeFn = std::function<double(std::size_t, double)>;
  auto decide = [&](const TimeFn& at) {
    std::vector<char> i_first(zones.size(), 1);
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const ConflictZone& c = zones[z];
      if (forced[z]) {
        i_first[z] = forced_i_first[z];
        continue;
      }
      if (params.model == ConflictModel::kNodes) {  // the paper: first come, first served at nodes
        const double ti = at(c.i, c.ci), tj = at(c.j, c.cj);
        i_first[z] = ti < tj || (ti == tj && robot_float(c.i) >= robot_float(c.j));
        continue;
      }
      auto delay = [&](const std::vector<ZoneSlice>& slices, std::size_t first, std::size_t second,
                       double c_first, double c_second) {
        double d = std::max(0.0, at(first, c_first) + st - at(second, c_second));
        for (const ZoneSlice& sl : slices) d = std::max(d, at(first, sl.to) - at(second, sl.other_from));
        return d;
      };
      const double dj = delay(c.i_slices, c.i, c.j, c.ci, c.cj);  // i first: j waits
      const double di = delay(c.j_slices, c.j, c.i, c.cj, c.ci);  // j first: i waits
      const double pj = std::max(0.0, dj - robot_float(c.j)), pi = std::max(0.0, di - robot_float(c.i));
      if (std::abs(pj - pi) > 1e-9) i_first[z] = pj < pi;
      else if (std::abs(dj - di) > 1e-9) i_first[z] = dj < di;
      else i_first[z] = robot_float(c.i) >= robot_float(c.j);
    }
    return i_first;
  };

  using Solution = TimingNetwork::Solution;
  const bool slices = params.model == ConflictModel::kContinuous;
  auto solve_network = [&](const std::vector<char>& i_first) { return network.solve(i_first, slices, st); };

  const TimeFn free_fn = [&](std::size_t r, double s) { return free_at(r, s); };
  Solution best = solve_network(decide(free_fn));
  if (!best.ok) {
    // The float rule made orders that wait on each other. Add the orders one zone at a time, in
    // the order the robots get there, each the preferred way unless that would close a cycle
    // with those already fixed (then the other way): a network without cycles by construction.
    const std::vector<char> preferred = decide(free_fn);
    std::vector<std::vector<std::size_t>> out(total);  // order edges so far (chains are implicit)
    std::vector<std::uint32_t> seen(total, 0);
    std::uint32_t stamp = 0;
    auto reaches = [&](std::size_t from, std::size_t target) {
      ++stamp;
      std::vector<std::size_t> stack{from};
      while (!stack.empty()) {
        const std::size_t u = stack.back();
        stack.pop_back();
        if (u == target) return true;
        if (seen[u] == stamp) continue;
        seen[u] = stamp;
        if (network.next(u) < total) stack.push_back(network.next(u));
        for (std::size_t v : out[u]) stack.push_back(v);
      }
      return false;
    };
    auto edges_of = [&](std::size_t z, bool first_is_i) { return network.order_edges(z, first_is_i); };
    auto closes_cycle = [&](const std::vector<std::pair<std::size_t, std::size_t>>& e) {
      for (const auto& [a, b] : e) {
        if (reaches(b, a)) return true;
      }
      return false;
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
      bool choice = preferred[z];
      auto e = edges_of(z, choice);
      if (closes_cycle(e)) {
        if (forced[z]) continue;  // leave it to the solve below to report the deadlock
        choice = !choice;
        e = edges_of(z, choice);
        if (closes_cycle(e)) continue;
      }
      i_first[z] = choice;
      for (const auto& [a, b] : e) out[a].push_back(b);
    }
    Solution fallback = solve_network(i_first);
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
    const Solution& cur = best;
    const TimeFn solved_fn = [&](std::size_t r, double s) { return network.time_at(cur, r, s); };
    Solution next = solve_network(decide(solved_fn));
    if (!next.ok || next.makespan >= best.makespan - 1e-9) break;
    best = std::move(next);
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
