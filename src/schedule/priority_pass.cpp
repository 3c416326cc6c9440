#include "priority_pass.hpp"
#include "large_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <span>

namespace cpsm::detail {

namespace {

double tolerance(double x) { return 1e-9 * std::max(1.0, std::abs(x)); }

}  // namespace

std::optional<PriorityPassResult> priority_pass(const PriorityPassInput& in, std::vector<double> storage) {
  const TimingNetwork& net = in.network;
  const std::size_t n = in.robot_float.size(), total = net.node_count();
  const bool crossing_edges = in.safe_time > 0 || !in.slices;
  const double st = in.safe_time;
  std::vector<char> i_first(in.zones.size(), 1);

  // Who is timed first: the forced orders' "first" before their "second", and otherwise the
  // least float first (then scenario order).
  std::vector<std::vector<std::uint32_t>> before(n);
  std::vector<std::size_t> waiting_on(n, 0);
  for (std::size_t z = 0; z < in.zones.size(); ++z) {
    if (!in.forced[z]) continue;
    const std::size_t first = in.forced_i_first[z] ? in.zones[z].i : in.zones[z].j;
    const std::size_t second = in.forced_i_first[z] ? in.zones[z].j : in.zones[z].i;
    before[first].push_back(static_cast<std::uint32_t>(second));
    ++waiting_on[second];
  }
  auto later = [&](std::size_t a, std::size_t b) {
    return in.robot_float[a] > in.robot_float[b] || (in.robot_float[a] == in.robot_float[b] && a > b);
  };
  std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> ready(later);
  for (std::size_t r = 0; r < n; ++r) {
    if (waiting_on[r] == 0) ready.push(r);
  }
  std::vector<std::size_t> priority;
  while (!ready.empty()) {
    const std::size_t r = ready.top();
    ready.pop();
    priority.push_back(r);
    for (std::uint32_t s : before[r]) {
      if (--waiting_on[s] == 0) ready.push(s);
    }
  }
  if (priority.size() < n) return std::nullopt;  // forced orders in a cycle

  // Times of all robots timed so far; bounds of the robot being timed (indexed from its first
  // node).
  std::vector<double> t = std::move(storage), lower, deadline, self_alone;  // self_alone: the robot's times alone
  reserve_large(t, total);
  t.assign(total, 0.0);
  std::vector<std::uint32_t> deadline_zone;
  std::vector<char> timed(n, 0), second_only(in.zones.size(), 0);
  // Node v of robot r: its robot's first? The step into it at full speed?
  auto start_of = [&](std::size_t r, std::size_t v) { return v == net.first_node(r); };
  auto dt = [&](std::size_t r, std::size_t v) { return net.alone(r, v) - net.alone(r, v - 1); };
  // The constraints of one side of zone z on the robot being timed (`self`), each applied to
  // f(node of self, bound): deadlines where self passes first, lower bounds where second.
  auto side_constraints = [&](std::size_t z, bool self_first, std::size_t self, auto&& f) {
    const bool side_i = (in.zones[z].i == self) == self_first;  // the side "i first"?
    const auto pairs = net.zone_edges(z, side_i);
    const std::size_t slice_pairs = in.slices ? pairs.size() - 1 : 0;
    for (std::size_t k = 0; k < slice_pairs; ++k) {
      if (self_first) f(pairs[k].first, t[pairs[k].second]);   // reach the tail before the other's head
      else f(pairs[k].second, t[pairs[k].first]);             // reach the head after the other's tail
    }
    if (!crossing_edges) return;
    const std::uint32_t fc = pairs.back().first, sc = pairs.back().second;
    const std::size_t second = side_i ? in.zones[z].j : in.zones[z].i;  // sc's robot
    if (self_first) {
      f(fc, start_of(second, sc) ? t[sc] - st : t[sc - 1] + dt(second, sc) - st);
    } else if (start_of(second, sc)) {
      f(sc, t[fc] + st);
    } else {
      f(sc - 1, t[fc] + st - dt(second, sc));
    }
  };

  // The zones with robots already timed, by the node where the robot must choose, each with its
  // two sides' constraints read once (the others' times stay fixed while this robot is timed):
  // the attempts below read only these lists, not the other robots' scattered times.
  struct Bound {
    std::uint32_t node;  // of the robot being timed
    double bound;        // a deadline on the side where it passes first, else a lower bound
  };
  struct Entry {
    std::uint32_t decision, zone;
    std::uint32_t first_begin, second_begin, second_end;  // its Bounds: [first_begin, second_begin) first
  };
  std::vector<Entry> agenda;
  std::vector<Bound> bounds;
  for (std::size_t rank = 0; rank < priority.size(); ++rank) {
    if (in.termination && (rank & 15) == 0 && in.termination->should_stop()) return std::nullopt;
    const std::size_t k = priority[rank];
    const std::size_t v0 = net.first_node(k), v1 = net.end_node(k);
    agenda.clear();
    bounds.clear();
    // Gathered a few dozen zones at a time, one level of indirection per sweep (the zone, where
    // its pairs are, the pairs, the other robot's times), each sweep's loads started together:
    // one zone after the other, each of the four waited on memory in turn (most of the pass).
    const auto zones_of_k = net.zones_of(k);
    constexpr std::size_t kChunk = 32;
    for (std::size_t lo = 0; lo < zones_of_k.size(); lo += kChunk) {
      const auto chunk = zones_of_k.subspan(lo, std::min(kChunk, zones_of_k.size() - lo));
      for (const std::uint32_t z : chunk) detail::prefetch(&in.zones[z]);
      const std::size_t first_entry = agenda.size();
      for (const std::uint32_t z : chunk) {
        const std::size_t other = in.zones[z].i == k ? in.zones[z].j : in.zones[z].i;
        if (!timed[other]) continue;
        net.prefetch_zone_edges(z);
        agenda.push_back({0, z, 0, 0, 0});
      }
      const auto entries = std::span<Entry>(agenda).subspan(first_entry);
      for (const Entry& e : entries) {
        prefetch(net.zone_edges(e.zone, true).data());
        prefetch(net.zone_edges(e.zone, false).data());
      }
      for (const Entry& e : entries) {
        const bool self_is_i = in.zones[e.zone].i == k;
        for (const bool side_i : {true, false}) {
          // The other robot's end of each pair: the first when it passes first on this side.
          const bool other_first = side_i != self_is_i;
          for (const auto& [from, to] : net.zone_edges(e.zone, side_i)) prefetch(&t[other_first ? from : to]);
        }
      }
      for (Entry& e : entries) {
        std::size_t d = v1;
        e.first_begin = static_cast<std::uint32_t>(bounds.size());
        for (const bool self_first : {true, false}) {
          if (!self_first) e.second_begin = static_cast<std::uint32_t>(bounds.size());
          side_constraints(e.zone, self_first, k, [&](std::size_t v, double bound) {
            d = std::min(d, v);
            bounds.push_back({static_cast<std::uint32_t>(v), bound});
          });
        }
        e.second_end = static_cast<std::uint32_t>(bounds.size());
        e.decision = static_cast<std::uint32_t>(d);
      }
    }
    std::sort(agenda.begin(), agenda.end(), [](const Entry& a, const Entry& b) {
      return a.decision < b.decision || (a.decision == b.decision && a.zone < b.zone);
    });
    self_alone.resize(v1 - v0);
    for (std::size_t v = v0; v < v1; ++v) self_alone[v - v0] = net.alone(k, v);
    bool settled = false;
    for (int attempt = 0; !settled; ++attempt) {
      if (attempt == 32) {
        // Too many firsts broken: every free choice left becomes "second" (always possible).
        for (const Entry& e : agenda) {
          if (!in.forced[e.zone]) second_only[e.zone] = 1;
        }
      }
      if (attempt > 33) return std::nullopt;
      lower.assign(v1 - v0, 0.0);
      deadline.assign(v1 - v0, std::numeric_limits<double>::infinity());
      deadline_zone.assign(v1 - v0, 0);
      std::size_t next = 0;
      settled = true;
      for (std::size_t v = v0; v < v1; ++v) {
        double base = v == v0 ? 0.0 : t[v - 1] + self_alone[v - v0] - self_alone[v - v0 - 1];
        base = std::max(base, lower[v - v0]);
        for (; next < agenda.size() && agenda[next].decision == v; ++next) {
          const Entry& e = agenda[next];
          const std::size_t z = e.zone;
          const bool self_is_i = in.zones[z].i == k;
          bool first;
          if (in.forced[z]) {
            first = static_cast<bool>(in.forced_i_first[z]) == self_is_i;
          } else if (second_only[z]) {
            first = false;
          } else {
            // First, if the robot at full speed from here clears the zone before the other comes.
            first = true;
            for (std::uint32_t b = e.first_begin; b < e.second_begin; ++b) {
              const Bound& c = bounds[b];
              if (base + self_alone[c.node - v0] - self_alone[v - v0] > c.bound - tolerance(c.bound)) first = false;
            }
          }
          i_first[z] = first == self_is_i;
          if (first) {
            for (std::uint32_t b = e.first_begin; b < e.second_begin; ++b) {
              const Bound& c = bounds[b];
              if (c.bound < deadline[c.node - v0]) {
                deadline[c.node - v0] = c.bound;
                deadline_zone[c.node - v0] = static_cast<std::uint32_t>(z);
              }
            }
          } else {
            for (std::uint32_t b = e.second_begin; b < e.second_end; ++b) {
              const Bound& c = bounds[b];
              lower[c.node - v0] = std::max(lower[c.node - v0], c.bound);
            }
          }
          base = std::max(base, lower[v - v0]);
        }
        t[v] = base;
        if (t[v] > deadline[v - v0]) {  // exactly: the pass's times must meet every order
          const std::size_t z = deadline_zone[v - v0];
          if (in.forced[z]) return std::nullopt;
          second_only[z] = 1;  // this first did not hold: time the robot again with it second
          settled = false;
          break;
        }
      }
    }
    timed[k] = 1;
  }
  return PriorityPassResult{std::move(i_first), std::move(t)};
}

}  // namespace cpsm::detail
