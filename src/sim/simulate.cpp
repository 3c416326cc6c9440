#include <cpsm/sim/simulate.hpp>

#include <cpsm/geometry/limits.hpp>
#include <cpsm/seed.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/schedule/network.hpp>

#include <algorithm>
#include <map>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace cpsm {

const char* to_string(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted: return "completed";
    case SimulationStatus::kDeadlock: return "deadlock";
  }
  return "?";
}

namespace {

double parse_number(const std::string& text, const std::string& what, const std::string& whole) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value) || value < 0) {
    throw std::invalid_argument(fmt::format("delay '{}': {} '{}' is not a number >= 0", whole, what, text));
  }
  return value;
}

/// Arc length covered by time t.
double arc_at(const Trajectory& trajectory, double t) {
  double covered = 0;
  for (std::size_t q = 1; q < trajectory.size(); ++q) {
    const double len = distance(trajectory[q - 1].p, trajectory[q].p);
    if (t <= trajectory[q].t) {
      const double span = trajectory[q].t - trajectory[q - 1].t;
      const double u = span > 0 ? std::clamp((t - trajectory[q - 1].t) / span, 0.0, 1.0) : 1.0;
      return covered + u * len;
    }
    covered += len;
  }
  return covered;
}

/// Uniform in [0, 1) from the k-th draw of the stream `seed` (SplitMix64, as everywhere in cpsm).
double unit(std::uint64_t seed, std::uint64_t& k) { return static_cast<double>(mix_seed(seed, k++) >> 11) * 0x1.0p-53; }

}  // namespace

Delay parse_delay(const std::string& text) {
  const auto colon = text.rfind(':');
  const auto at = text.rfind('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon || colon == 0) {
    throw std::invalid_argument(fmt::format("delay '{}': expected ROBOT:DURATION@TIME, e.g. r2:15@40", text));
  }
  Delay d;
  d.robot = text.substr(0, colon);
  d.duration = parse_number(text.substr(colon + 1, at - colon - 1), "duration", text);
  d.at = parse_number(text.substr(at + 1), "time", text);
  return d;
}

std::vector<Delay> random_delays(const PlanFile& plan, int count, std::uint64_t seed, double max_fraction) {
  if (count < 0 || static_cast<std::size_t>(count) > limits::kMaxDelays) {
    throw std::invalid_argument(fmt::format("random: expected a count in [0, {}]", limits::kMaxDelays));
  }
  if (!(max_fraction >= limits::kMinDelayFraction && max_fraction <= limits::kMaxDelayFraction)) {
    throw std::invalid_argument(fmt::format("max_delay: expected a fraction of the makespan in [{:g}, {:g}]",
                                            limits::kMinDelayFraction, limits::kMaxDelayFraction));
  }
  std::vector<Delay> out;
  if (plan.robots.empty() || count <= 0) return out;
  std::uint64_t draw = 0;
  const double span = std::max(plan.makespan, 1.0);
  const double lo = limits::kMinDelayFraction, hi = std::max(lo, max_fraction);
  for (int k = 0; k < count; ++k) {
    Delay d;
    const auto r = std::min(plan.robots.size() - 1, static_cast<std::size_t>(unit(seed, draw) * plan.robots.size()));
    d.robot = plan.robots[r].name;
    d.at = unit(seed, draw) * span;
    d.duration = (lo + (hi - lo) * unit(seed, draw)) * span;
    out.push_back(d);
  }
  return out;
}

SimulationResult simulate(const PlanFile& plan, const SimulateOptions& options) {
  const std::size_t n = plan.robots.size();
  SimulationResult result;
  result.executed = plan;
  std::vector<PathGeometry> robots;
  std::vector<MotionLimits> limits;
  for (const PlanRobot& r : plan.robots) {
    if (r.trajectory.empty()) throw std::invalid_argument(fmt::format("robot {}: empty trajectory", r.name));
    robots.push_back(PathGeometry::of(traced_path(r.trajectory), r.radius));
    limits.push_back(motion_limits(r));
    result.planned_arrival.push_back(r.trajectory.back().t);
    result.planned_makespan = std::max(result.planned_makespan, r.trajectory.back().t);
  }
  auto robot_index = [&](const std::string& name) {
    for (std::size_t r = 0; r < n; ++r) {
      if (plan.robots[r].name == name) return r;
    }
    throw std::invalid_argument(fmt::format("delay of robot '{}': the plan has no such robot", name));
  };

  // The passing order at each zone, as the plan's times show it.
  ConflictZones zones = find_conflicts(robots, options.conflicts);
  result.zones = zones.size();
  const double tol = options.order_tolerance * std::max(1.0, result.planned_makespan);
  // "first, then second" holds where the second moves on from the edge of each slice no earlier
  // than the first has got through it (waiting on the edge is touching, not overlapping).
  std::vector<TrajectoryClock> clocks;
  for (const PlanRobot& r : plan.robots) clocks.emplace_back(r.trajectory);
  auto reach = [&](std::size_t r, double s) { return clocks[r].reaching(s); };
  auto leave = [&](std::size_t r, double s) { return clocks[r].leaving(s); };
  auto fits = [&](std::span<const ZoneSlice> slices, std::size_t first, std::size_t second) {
    for (const ZoneSlice& sl : slices) {
      if (leave(second, sl.other_from) < reach(first, sl.to) - tol) return false;
    }
    return true;
  };
  std::vector<char> i_first(zones.size(), 1);
  // Zones whose order the slices cannot state, by pair: their slices are cut finer below.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> unread;
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const ConflictZone& c = zones[z];
    const bool i_fits = c.i_first_possible && fits(c.i_slices(), c.i, c.j);
    const bool j_fits = c.j_first_possible && fits(c.j_slices(), c.j, c.i);
    if (i_fits != j_fits) {
      i_first[z] = i_fits;
    } else {
      // Both fit only where the zone is passed far apart in time. First at the crossing goes first.
      i_first[z] = reach(c.i, c.ci) <= reach(c.j, c.cj);
      if (!i_fits) unread[{c.i, c.j}].push_back(z);
    }
  }
  // Neither fits where the plan keeps the discs apart more finely than the slices can tell: one
  // robot following another closer than two disc widths (a lattice planner's robots, a cell
  // behind), or passing at a hair's breadth. The pair's zones are cut again into slices of a
  // quarter, a sixteenth, a sixty-fourth of that width until one order fits (on a perfect maze
  // with 100 robots 442 of 16,416 zones, all read so; every zone cut to 0.015 of the width took
  // 87 s there). What still fits no order keeps the first at the crossing.
  std::map<std::size_t, ConflictZones> finer;  // zone -> it alone, with its finer slices
  for (auto& [pair, list] : unread) {
    for (const double share : {0.25, 1.0 / 16, 1.0 / 64}) {
      if (list.empty()) break;
      ConflictParams params = options.conflicts;
      params.max_slices = ConflictParams::kMaxSlices;
      params.slice_length = std::min(params.slice_length, share);
      const ConflictZones cut = find_conflicts({robots[pair.first], robots[pair.second]}, params);
      std::vector<std::size_t> left;
      for (const std::size_t z : list) {
        const ConflictZone& c = zones[z];
        const ConflictZone* match = nullptr;
        for (const ConflictZone& f : cut) {
          if (f.ai == c.ai && f.bi == c.bi && f.aj == c.aj && f.bj == c.bj) {
            match = &f;
            break;
          }
        }
        const bool i_fits = match && c.i_first_possible && fits(match->i_slices(), c.i, c.j);
        const bool j_fits = match && c.j_first_possible && fits(match->j_slices(), c.j, c.i);
        if (i_fits == j_fits) {
          left.push_back(z);
          continue;
        }
        i_first[z] = i_fits;
        ConflictZones one;
        one.push_back(*match);
        finer[z] = std::move(one);
      }
      list = std::move(left);
    }
    result.orders_inferred += list.size();
  }
  result.orders_read = zones.size() - result.orders_inferred;
  if (!finer.empty()) {
    ConflictZones all;
    all.reserve(zones.size(), zones.slices().size());
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const auto f = finer.find(z);
      if (f == finer.end()) {
        all.push_back(zones[z]);
      } else {
        all.push_back(zones[z], f->second[0].i_slices(), f->second[0].j_slices());
      }
    }
    zones = std::move(all);
  }

  // Delays in time order, each held where its robot is when it strikes in the execution so far
  // (holding a robot never changes anything before that moment).
  std::vector<Delay> delays = options.delays;
  for (const Delay& d : delays) {
    if (!(d.at >= 0) || !(d.duration >= 0)) {
      throw std::invalid_argument(fmt::format("delay of robot '{}': time and duration must be >= 0", d.robot));
    }
    robot_index(d.robot);
  }
  std::stable_sort(delays.begin(), delays.end(), [](const Delay& a, const Delay& b) { return a.at < b.at; });
  std::vector<std::vector<Hold>> holds(n);
  auto run = [&](TimingNetwork::Timed* timed) {
    const TimingNetwork network(robots, limits, zones, holds);
    const TimingNetwork::Solution sol = network.solve(i_first, true, plan.safe_time.value_or(0.0));
    if (!sol.ok) {
      std::vector<char> involved(n, 0);
      for (std::size_t node : sol.stuck) involved[network.owner(node)] = 1;
      result.culprits.clear();
      for (std::size_t r = 0; r < n; ++r) {
        if (involved[r]) result.culprits.push_back(plan.robots[r].name);
      }
      return false;
    }
    *timed = network.trajectories(sol);
    return true;
  };
  TimingNetwork::Timed timed;
  bool ok = run(&timed);
  for (const Delay& d : delays) {
    if (!ok) break;
    AppliedDelay applied;
    applied.delay = d;
    applied.robot = robot_index(d.robot);
    const PathGeometry& g = robots[applied.robot];
    applied.s = std::min(arc_at(timed.trajectories[applied.robot], d.at), g.length());
    applied.where = g.at(applied.s);
    applied.effective = d.duration > 0 && applied.s < g.length() - 1e-9 * std::max(1.0, g.length());
    if (applied.effective) {
      holds[applied.robot].push_back({applied.s, d.at + d.duration});
      ok = run(&timed);
    }
    result.delays.push_back(applied);
  }
  if (!ok) {
    result.status = SimulationStatus::kDeadlock;
    result.message = "the passing orders wait on each other in a cycle (deadlock)";
    return result;
  }
  result.arrival = timed.arrival;
  result.waiting = timed.waiting;
  result.makespan = timed.makespan;
  for (std::size_t r = 0; r < n; ++r) result.executed.robots[r].trajectory = timed.trajectories[r];
  result.executed.makespan = timed.makespan;
  result.executed.schedule = "executed";
  result.executed.schedule_note =
      fmt::format("executed with {} delay(s), waiting at {} conflict zones for the plan's passing orders",
                  result.delays.size(), zones.size());
  return result;
}

}  // namespace cpsm
