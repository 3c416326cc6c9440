#include <cpsm/schedule/scheduler.hpp>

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

namespace {

/// The points of one robot's path at which the network fixes a time.
struct Timeline {
  std::vector<double> s;     // sorted positions
  std::vector<char> stop;    // the robot comes to rest here (acceleration-limited robots)
  std::size_t offset = 0;    // index of s[0] in the network
  std::size_t index(double x) const {
    const auto it = std::lower_bound(s.begin(), s.end(), x - 1e-12 * std::max(1.0, std::abs(x)));
    return offset + static_cast<std::size_t>(it - s.begin());
  }
};

struct Edge {
  std::size_t from, to;
  double weight;
};

/// Longest paths from time 0 over a DAG; false on a cycle (then `cycle` lists nodes left).
bool longest_paths(std::size_t n, const std::vector<Edge>& edges, std::vector<double>& t,
                   std::vector<std::size_t>& stuck) {
  std::vector<std::size_t> indegree(n, 0), start(n + 1, 0);
  for (const Edge& e : edges) {
    ++indegree[e.to];
    ++start[e.from + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::size_t> order(edges.size()), cursor(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < edges.size(); ++k) order[cursor[edges[k].from]++] = k;
  t.assign(n, 0.0);
  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i) {
    if (indegree[i] == 0) queue.push_back(i);
  }
  std::size_t done = 0;
  while (done < queue.size()) {
    const std::size_t u = queue[done++];
    for (std::size_t k = start[u]; k < start[u + 1]; ++k) {
      const Edge& e = edges[order[k]];
      t[e.to] = std::max(t[e.to], t[u] + e.weight);
      if (--indegree[e.to] == 0) queue.push_back(e.to);
    }
  }
  if (done == n) return true;
  stuck.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (indegree[i] > 0) stuck.push_back(i);
  }
  return false;
}

Path sub_path(const PathGeometry& g, double from, double to) {
  Path out{g.at(from)};
  for (std::size_t k = 0; k < g.path.size(); ++k) {
    if (g.arc[k] > from && g.arc[k] < to) out.push_back(g.path[k]);
  }
  out.push_back(g.at(to));
  return out;
}

}  // namespace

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

  // Timelines: every position at which some constraint speaks of a robot.
  std::vector<Timeline> lines(n);
  for (std::size_t r = 0; r < n; ++r) lines[r].s = {0.0, robots[r].length()};
  for (const ConflictZone& c : zones) {
    lines[c.i].s.push_back(c.ci);
    lines[c.j].s.push_back(c.cj);
    for (const ZoneSlice& sl : c.i_slices) {
      lines[c.i].s.push_back(sl.to);
      lines[c.j].s.push_back(sl.other_from);
    }
    for (const ZoneSlice& sl : c.j_slices) {
      lines[c.j].s.push_back(sl.to);
      lines[c.i].s.push_back(sl.other_from);
    }
  }
  std::size_t total = 0;
  for (Timeline& l : lines) {
    std::sort(l.s.begin(), l.s.end());
    l.s.erase(std::unique(l.s.begin(), l.s.end(),
                          [](double a, double b) { return b - a <= 1e-12 * std::max(1.0, std::abs(b)); }),
              l.s.end());
    l.offset = total;
    total += l.s.size();
  }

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

  struct Solution {
    bool ok = false;
    std::vector<char> i_first;
    std::vector<double> t;
    std::vector<std::vector<char>> stops;
    std::vector<std::size_t> stuck;
    double makespan = INFINITY;
  };
  auto solve_network = [&](const std::vector<char>& i_first) {
    Solution sol;
    sol.i_first = i_first;
    std::vector<Edge> order_edges;
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const ConflictZone& c = zones[z];
      const std::size_t first = i_first[z] ? c.i : c.j, second = i_first[z] ? c.j : c.i;
      const double c_first = i_first[z] ? c.ci : c.cj, c_second = i_first[z] ? c.cj : c.ci;
      if (params.model == ConflictModel::kContinuous) {
        for (const ZoneSlice& sl : i_first[z] ? c.i_slices : c.j_slices) {
          order_edges.push_back({lines[first].index(sl.to), lines[second].index(sl.other_from), 0.0});
        }
      }
      if (st > 0 || params.model == ConflictModel::kNodes) {
        order_edges.push_back({lines[first].index(c_first), lines[second].index(c_second), st});
      }
    }
    sol.stops.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      sol.stops[r].assign(lines[r].s.size(), 0);
      sol.stops[r].front() = sol.stops[r].back() = 1;
    }
    // Acceleration-limited robots must come to rest where they wait: add stops where waits
    // appear and solve again (stops only lengthen legs, so this ends).
    std::vector<double> chain_dt(total, 0.0);
    for (int round = 0; round < 64; ++round) {
      std::vector<Edge> edges = order_edges;
      for (std::size_t r = 0; r < n; ++r) {
        const Timeline& l = lines[r];
        const auto& stop = sol.stops[r];
        std::size_t leg_start = 0;
        for (std::size_t k = 1; k < l.s.size(); ++k) {
          if (stop[k - 1]) leg_start = k - 1;
          std::size_t leg_end = k;
          while (!stop[leg_end]) ++leg_end;
          const double from = l.s[leg_start], length = l.s[leg_end] - from;
          const double dt = profile_time_at(l.s[k] - from, length, limits[r]) -
                            profile_time_at(l.s[k - 1] - from, length, limits[r]);
          chain_dt[l.offset + k] = std::max(0.0, dt);
          edges.push_back({l.offset + k - 1, l.offset + k, chain_dt[l.offset + k]});
        }
      }
      if (!longest_paths(total, edges, sol.t, sol.stuck)) return sol;
      bool added = false;
      for (std::size_t r = 0; r < n; ++r) {
        const Timeline& l = lines[r];
        for (std::size_t k = 1; k + 1 < l.s.size(); ++k) {
          if (sol.stops[r][k]) continue;
          const double arrive = sol.t[l.offset + k - 1] + chain_dt[l.offset + k];
          if (sol.t[l.offset + k] > arrive + 1e-9 * std::max(1.0, arrive)) {
            sol.stops[r][k] = 1;
            added = true;
          }
        }
      }
      if (!added) break;
    }
    sol.ok = true;
    sol.makespan = 0;
    for (std::size_t r = 0; r < n; ++r) sol.makespan = std::max(sol.makespan, sol.t[lines[r].offset + lines[r].s.size() - 1]);
    return sol;
  };

  const TimeFn free_fn = [&](std::size_t r, double s) { return free_at(r, s); };
  Solution best = solve_network(decide(free_fn));
  if (!best.ok) {
    // The float rule made orders that wait on each other. Add the orders one zone at a time, in
    // the order the robots get there, each the preferred way unless that would close a cycle
    // with those already fixed (then the other way): a network without cycles by construction.
    const std::vector<char> preferred = decide(free_fn);
    std::vector<std::vector<std::size_t>> out(total);  // order edges so far (chains are implicit)
    auto owner = [&](std::size_t node) {
      const auto it = std::upper_bound(lines.begin(), lines.end(), node,
                                       [](std::size_t v, const Timeline& l) { return v < l.offset; });
      return static_cast<std::size_t>(it - lines.begin()) - 1;
    };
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
        const std::size_t r = owner(u);
        if (u + 1 < lines[r].offset + lines[r].s.size()) stack.push_back(u + 1);
        for (std::size_t v : out[u]) stack.push_back(v);
      }
      return false;
    };
    auto edges_of = [&](std::size_t z, bool first_is_i) {
      const ConflictZone& c = zones[z];
      const std::size_t first = first_is_i ? c.i : c.j, second = first_is_i ? c.j : c.i;
      std::vector<std::pair<std::size_t, std::size_t>> e;
      for (const ZoneSlice& sl : first_is_i ? c.i_slices : c.j_slices) {
        e.push_back({lines[first].index(sl.to), lines[second].index(sl.other_from)});
      }
      e.push_back({lines[first].index(first_is_i ? c.ci : c.cj), lines[second].index(first_is_i ? c.cj : c.ci)});
      return e;
    };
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
      for (std::size_t node : fallback.stuck) involved[owner(node)] = 1;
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
    const TimeFn solved_fn = [&](std::size_t r, double s) {
      const Timeline& l = lines[r];
      const std::size_t k = l.index(s) - l.offset;
      return cur.t[l.offset + std::min(k, l.s.size() - 1)];
    };
    Solution next = solve_network(decide(solved_fn));
    if (!next.ok || next.makespan >= best.makespan - 1e-9) break;
    best = std::move(next);
  }
  const std::vector<char>& i_first = best.i_first;
  const std::vector<double>& t = best.t;
  for (std::size_t r = 0; r < n; ++r) lines[r].stop = best.stops[r];

  // Trajectories: per leg between stops, the rest-to-rest (or constant-speed) motion departing
  // at the stop's time.
  result.trajectories.resize(n);
  result.arrival.resize(n);
  result.waiting.assign(n, 0.0);
  for (std::size_t r = 0; r < n; ++r) {
    const Timeline& l = lines[r];
    Trajectory& traj = result.trajectories[r];
    if (robots[r].length() == 0) {
      traj.push_back({0.0, robots[r].path.front()});
      result.arrival[r] = 0;
      continue;
    }
    std::size_t a = 0;
    double clock = 0.0;
    while (a + 1 < l.s.size()) {
      std::size_t b = a + 1;
      while (!l.stop[b]) ++b;
      // Never before the previous leg's end (the two are equal up to rounding).
      const double depart = std::max(t[l.offset + a], traj.empty() ? 0.0 : traj.back().t);
      result.waiting[r] += depart - clock;
      Trajectory leg = time_path(sub_path(robots[r], l.s[a], l.s[b]), limits[r], depart);
      if (!traj.empty() && traj.back().p == leg.front().p && traj.back().t == leg.front().t) leg.erase(leg.begin());
      traj.insert(traj.end(), leg.begin(), leg.end());
      clock = traj.back().t;
      a = b;
    }
    result.arrival[r] = traj.back().t;
    result.makespan = std::max(result.makespan, traj.back().t);
  }

  // The decisions with the times each robot passes the zone's crossing point.
  auto time_at = [&](std::size_t r, double s) {
    const Trajectory& k = result.trajectories[r];
    const PathGeometry& g = robots[r];
    // Position s is reached at the first knot time where the arc length covered reaches s.
    double covered = 0;
    for (std::size_t q = 1; q < k.size(); ++q) {
      const double len = distance(k[q - 1].p, k[q].p);
      if (covered + len >= s - 1e-9) {
        const double u = len > 0 ? std::clamp((s - covered) / len, 0.0, 1.0) : 0.0;
        return k[q - 1].t + u * (k[q].t - k[q - 1].t);
      }
      covered += len;
    }
    (void)g;
    return k.back().t;
  };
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
