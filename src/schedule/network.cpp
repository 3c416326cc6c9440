#include <cpsm/schedule/network.hpp>

#include <algorithm>
#include <cmath>

namespace cpsm {

namespace {

struct Edge {
  std::size_t from, to;
  double weight;
};

/// Longest paths over a DAG from the lower bounds in `t`; false on a cycle (then `stuck` lists
/// the nodes that were never reached).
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

bool same_position(double a, double b) { return b - a <= 1e-12 * std::max(1.0, std::abs(b)); }

}  // namespace

std::size_t TimingNetwork::Timeline::index(double x) const {
  const auto it = std::lower_bound(s.begin(), s.end(), x - 1e-12 * std::max(1.0, std::abs(x)));
  return offset + static_cast<std::size_t>(it - s.begin());
}

TimingNetwork::TimingNetwork(const std::vector<PathGeometry>& robots,
                             const std::vector<MotionLimits>& limits,
                             const std::vector<ConflictZone>& zones,
                             const std::vector<std::vector<Hold>>& holds)
    : robots_(robots), limits_(limits), zones_(zones), lines_(robots.size()) {
  // Timelines: every position at which some constraint speaks of a robot.
  for (std::size_t r = 0; r < robots.size(); ++r) lines_[r].s = {0.0, robots[r].length()};
  for (const ConflictZone& c : zones) {
    lines_[c.i].s.push_back(c.ci);
    lines_[c.j].s.push_back(c.cj);
    for (const ZoneSlice& sl : c.i_slices) {
      lines_[c.i].s.push_back(sl.to);
      lines_[c.j].s.push_back(sl.other_from);
    }
    for (const ZoneSlice& sl : c.j_slices) {
      lines_[c.j].s.push_back(sl.to);
      lines_[c.i].s.push_back(sl.other_from);
    }
  }
  for (std::size_t r = 0; r < holds.size() && r < robots.size(); ++r) {
    for (const Hold& h : holds[r]) lines_[r].s.push_back(std::clamp(h.s, 0.0, robots[r].length()));
  }
  for (Timeline& l : lines_) {
    std::sort(l.s.begin(), l.s.end());
    l.s.erase(std::unique(l.s.begin(), l.s.end(), same_position), l.s.end());
    l.release.assign(l.s.size(), 0.0);
    l.hold.assign(l.s.size(), 0);
    l.offset = total_;
    total_ += l.s.size();
  }
  for (std::size_t r = 0; r < holds.size() && r < robots.size(); ++r) {
    Timeline& l = lines_[r];
    for (const Hold& h : holds[r]) {
      const std::size_t k = l.index(std::clamp(h.s, 0.0, robots[r].length())) - l.offset;
      l.release[k] = std::max(l.release[k], h.release);
      l.hold[k] = 1;
    }
  }
}

std::size_t TimingNetwork::node(std::size_t r, double s) const { return lines_[r].index(s); }

std::size_t TimingNetwork::owner(std::size_t node) const {
  const auto it = std::upper_bound(lines_.begin(), lines_.end(), node,
                                   [](std::size_t v, const Timeline& l) { return v < l.offset; });
  return static_cast<std::size_t>(it - lines_.begin()) - 1;
}

double TimingNetwork::position(std::size_t node) const {
  const Timeline& l = lines_[owner(node)];
  return l.s[node - l.offset];
}

std::size_t TimingNetwork::next(std::size_t node) const {
  const Timeline& l = lines_[owner(node)];
  return node + 1 < l.offset + l.s.size() ? node + 1 : total_;
}

double TimingNetwork::time_at(const Solution& solution, std::size_t r, double s) const {
  const Timeline& l = lines_[r];
  const std::size_t k = std::min(l.index(s) - l.offset, l.s.size() - 1);
  return solution.t[l.offset + k];
}

std::vector<std::pair<std::size_t, std::size_t>> TimingNetwork::order_edges(std::size_t z,
                                                                            bool i_first) const {
  const ConflictZone& c = zones_[z];
  const std::size_t first = i_first ? c.i : c.j, second = i_first ? c.j : c.i;
  std::vector<std::pair<std::size_t, std::size_t>> e;
  for (const ZoneSlice& sl : i_first ? c.i_slices : c.j_slices) {
    e.push_back({lines_[first].index(sl.to), lines_[second].index(sl.other_from)});
  }
  e.push_back({lines_[first].index(i_first ? c.ci : c.cj), lines_[second].index(i_first ? c.cj : c.ci)});
  return e;
}

TimingNetwork::Solution TimingNetwork::solve(const std::vector<char>& i_first, bool slices, double safe_time,
                                             const Termination& termination) const {
  Solution sol;
  sol.i_first = i_first;
  const std::size_t n = robots_.size();
  std::vector<Edge> fixed;
  // ST is about when the second robot gets to the crossing point, not when it leaves it (it
  // could otherwise wait on the point itself): the edge goes to the node before the crossing,
  // less the time from there to it, and is remade as stops change that time.
  std::vector<std::pair<std::size_t, std::size_t>> crossings;
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    const auto pairs = order_edges(z, i_first[z]);
    if (slices) {
      for (std::size_t k = 0; k + 1 < pairs.size(); ++k) fixed.push_back({pairs[k].first, pairs[k].second, 0.0});
    }
    if (safe_time > 0 || !slices) crossings.push_back(pairs.back());
  }
  sol.stops.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    sol.stops[r].assign(lines_[r].hold.begin(), lines_[r].hold.end());
    sol.stops[r].front() = sol.stops[r].back() = 1;
  }
  std::vector<double> lower(total_, 0.0);
  for (const Timeline& l : lines_) std::copy(l.release.begin(), l.release.end(), lower.begin() + l.offset);
  // Acceleration-limited robots must come to rest where they wait: add stops where waits
  // appear and solve again (stops only lengthen legs, so this ends).
  std::vector<double> chain_dt(total_, 0.0);
  for (int round = 0; round < 64; ++round) {
    if (termination.should_stop()) {
      sol.timed_out = true;
      return sol;
    }
    std::vector<Edge> edges = fixed;
    for (std::size_t r = 0; r < n; ++r) {
      const Timeline& l = lines_[r];
      const auto& stop = sol.stops[r];
      std::size_t leg_start = 0;
      for (std::size_t k = 1; k < l.s.size(); ++k) {
        if (stop[k - 1]) leg_start = k - 1;
        std::size_t leg_end = k;
        while (!stop[leg_end]) ++leg_end;
        const double from = l.s[leg_start], length = l.s[leg_end] - from;
        const double dt = profile_time_at(l.s[k] - from, length, limits_[r]) -
                          profile_time_at(l.s[k - 1] - from, length, limits_[r]);
        chain_dt[l.offset + k] = std::max(0.0, dt);
        edges.push_back({l.offset + k - 1, l.offset + k, chain_dt[l.offset + k]});
      }
    }
    for (const auto& [first, second] : crossings) {
      const bool at_start = second == lines_[owner(second)].offset;
      if (at_start) edges.push_back({first, second, safe_time});
      else edges.push_back({first, second - 1, safe_time - chain_dt[second]});
    }
    sol.t = lower;
    if (!longest_paths(total_, edges, sol.t, sol.stuck)) return sol;
    bool added = false;
    for (std::size_t r = 0; r < n; ++r) {
      const Timeline& l = lines_[r];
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
  for (std::size_t r = 0; r < n; ++r) {
    sol.makespan = std::max(sol.makespan, sol.t[lines_[r].offset + lines_[r].s.size() - 1]);
  }
  return sol;
}

TimingNetwork::Timed TimingNetwork::trajectories(const Solution& solution) const {
  const std::size_t n = robots_.size();
  Timed out;
  out.trajectories.resize(n);
  out.arrival.assign(n, 0.0);
  out.waiting.assign(n, 0.0);
  for (std::size_t r = 0; r < n; ++r) {
    const Timeline& l = lines_[r];
    const auto& stop = solution.stops[r];
    Trajectory& traj = out.trajectories[r];
    if (robots_[r].length() == 0) {
      traj.push_back({0.0, robots_[r].path.front()});
      continue;
    }
    // Per leg between stops, the rest-to-rest (or constant-speed) motion departing at the
    // stop's time, never before the previous leg's end (the two are equal up to rounding).
    std::size_t a = 0;
    double clock = 0.0;
    while (a + 1 < l.s.size()) {
      std::size_t b = a + 1;
      while (!stop[b]) ++b;
      const double depart = std::max(solution.t[l.offset + a], traj.empty() ? 0.0 : traj.back().t);
      out.waiting[r] += depart - clock;
      Trajectory leg = time_path(sub_path(robots_[r], l.s[a], l.s[b]), limits_[r], depart);
      if (!traj.empty() && traj.back().p == leg.front().p && traj.back().t == leg.front().t) {
        leg.erase(leg.begin());
      }
      traj.insert(traj.end(), leg.begin(), leg.end());
      clock = traj.back().t;
      a = b;
    }
    out.arrival[r] = traj.back().t;
    out.makespan = std::max(out.makespan, traj.back().t);
  }
  return out;
}

}  // namespace cpsm
