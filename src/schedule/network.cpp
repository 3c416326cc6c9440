#include <cpsm/schedule/network.hpp>

#include "large_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <utility>
#include <tbb/parallel_for.h>

namespace cpsm {

namespace {

Path sub_path(const PathGeometry& g, double from, double to) {
  Path out{g.at(from)};
  for (std::size_t k = 0; k < g.path.size(); ++k) {
    if (g.arc[k] > from && g.arc[k] < to) out.push_back(g.path[k]);
  }
  out.push_back(g.at(to));
  return out;
}

bool same_position(double a, double b) { return b - a <= 1e-12 * std::max(1.0, std::abs(b)); }

/// Sorts by position (equal positions in any order: they become one node). A bucket sort: a
/// robot's timeline has thousands of positions spread along its path, so one bucket per position
/// over [min, max] holds one or two, and the buckets are sorted one by one (insertion sort; a
/// comparison sort where many positions fall in one). The bucket of x, floor((x - min) * scale),
/// never decreases with x (rounding is monotonic), so the buckets in turn are in order. A
/// comparison sort of the whole was the network's largest cost, and an eight-pass radix sort of
/// the positions' bits after it about twice this.
void sort_by_position(std::vector<std::pair<double, std::size_t>>& v) {
  auto by_position = [](const auto& x, const auto& y) { return x.first < y.first; };
  if (v.size() < 64) {
    std::sort(v.begin(), v.end(), by_position);
    return;
  }
  double lo = v.front().first, hi = lo;
  for (const auto& item : v) {
    lo = std::min(lo, item.first);
    hi = std::max(hi, item.first);
  }
  if (!(hi > lo) || !std::isfinite(hi - lo)) {
    std::sort(v.begin(), v.end(), by_position);
    return;
  }
  const std::size_t buckets = v.size();
  const double scale = static_cast<double>(buckets) / (hi - lo);
  auto bucket_of = [&](double x) { return std::min(buckets - 1, static_cast<std::size_t>((x - lo) * scale)); };
  thread_local std::vector<std::uint32_t> start;
  thread_local std::vector<std::pair<double, std::size_t>> out;
  start.assign(buckets + 1, 0);
  for (const auto& item : v) ++start[bucket_of(item.first) + 1];
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  out.resize(v.size());
  for (const auto& item : v) out[start[bucket_of(item.first)]++] = item;  // start[b] becomes b's end
  std::size_t begin = 0;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t end = start[b];
    if (end - begin > 32) {
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(begin), out.begin() + static_cast<std::ptrdiff_t>(end), by_position);
    } else {
      for (std::size_t k = begin + 1; k < end; ++k) {
        const auto item = out[k];
        std::size_t m = k;
        for (; m > begin && out[m - 1].first > item.first; --m) out[m] = out[m - 1];
        out[m] = item;
      }
    }
    begin = end;
  }
  v.swap(out);
}

}  // namespace

std::size_t TimingNetwork::Timeline::index(double x) const {
  const auto it = std::lower_bound(s.begin(), s.end(), x - 1e-12 * std::max(1.0, std::abs(x)));
  return offset + static_cast<std::size_t>(it - s.begin());
}

TimingNetwork::TimingNetwork(const std::vector<PathGeometry>& robots,
                             const std::vector<MotionLimits>& limits,
                             const ConflictZones& zones,
                             const std::vector<std::vector<Hold>>& holds)
    : robots_(robots), limits_(limits), zones_(zones), lines_(robots.size()) {
  // Each zone's order edges: per side its slices' pairs, then the crossing points' pair.
  if (2 * zones.size() >= (std::size_t{1} << 29)) throw std::length_error("timing network too large");
  detail::reserve_large(zone_begin_, 2 * zones.size() + 1);
  zone_begin_.push_back(0);
  for (const ConflictZone& c : zones) {
    const std::size_t sides = c.i_slices().size() + c.j_slices().size() + 2;
    if (zone_begin_.back() + sides >= std::numeric_limits<std::uint32_t>::max()) throw std::length_error("timing network too large");
    zone_begin_.push_back(static_cast<std::uint32_t>(zone_begin_.back() + c.i_slices().size() + 1));
    zone_begin_.push_back(static_cast<std::uint32_t>(zone_begin_.back() + c.j_slices().size() + 1));
  }
  detail::reserve_large(zone_edges_, zone_begin_.back());
  zone_edges_.assign(zone_begin_.back(), {0, 0});
  const std::size_t n = robots.size();
  zone_row_.assign(n + 1, 0);
  for (const ConflictZone& c : zones) {
    ++zone_row_[c.i + 1];
    ++zone_row_[c.j + 1];
  }
  for (std::size_t r = 0; r < n; ++r) zone_row_[r + 1] += zone_row_[r];
  zone_of_.resize(zone_row_.back());
  {
    std::vector<std::size_t> cursor(zone_row_.begin(), zone_row_.end() - 1);
    for (std::size_t z = 0; z < zones.size(); ++z) {
      zone_of_[cursor[zones[z].i]++] = static_cast<std::uint32_t>(z);
      zone_of_[cursor[zones[z].j]++] = static_cast<std::uint32_t>(z);
    }
  }
  // Timelines: every position at which some constraint speaks of a robot, each robot on its own
  // (both cores). Each edge end is given its node as the positions are merged (no search), first
  // as an index along its robot's timeline, then made global.
  constexpr std::size_t kNoSlot = std::numeric_limits<std::size_t>::max();
  // All timelines in one array (fresh pages of one large array cost far less than those of a
  // thousand small ones), each robot's written first at an upper bound on its length (its edge
  // ends, start, end and holds), then moved down into place.
  std::vector<std::size_t> bound(n + 1, 0);
  // A robot's zones with robots before it are scattered: in loops over them, the loads are
  // started some zones ahead, the record first, then (once it has come) its slices and where
  // its edges are.
  auto prefetch_zone = [&](std::span<const std::uint32_t> mine, std::size_t m, bool slices) {
    constexpr std::size_t kFar = 16, kNear = 8;
    if (m + kFar < mine.size()) detail::prefetch(&zones[mine[m + kFar]]);
    if (m + kNear < mine.size()) {
      const std::uint32_t z = mine[m + kNear];
      if (slices) detail::prefetch(zones[z].i_slices().data());
      detail::prefetch(zone_begin_.data() + 2 * std::size_t{z});
    }
  };
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    std::size_t b = 2 + (r < holds.size() ? holds[r].size() : 0);
    for (const std::uint32_t z : zones_of(r)) b += zones[z].i_slices().size() + zones[z].j_slices().size() + 2;
    bound[r + 1] = b;
  });
  for (std::size_t r = 0; r < n; ++r) bound[r + 1] += bound[r];
  detail::reserve_large(positions_, bound[n]);
  positions_.resize(bound[n]);
  std::vector<std::size_t> length(n, 0);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    // Kept per thread: a fresh list per robot would be handed back to the system at the top of
    // the heap and touched anew (page faults) by the next robot.
    thread_local std::vector<std::pair<double, std::size_t>> ends;
    ends.assign({{0.0, kNoSlot}});
    const auto mine = zones_of(r);
    for (std::size_t m = 0; m < mine.size(); ++m) {
      // The zones with robots before r are scattered: their loads are started some zones
      // ahead, the record first, then (once it has come) its slices and edge offsets.
      prefetch_zone(mine, m, true);
      const std::uint32_t z = mine[m];
      const ConflictZone& c = zones[z];
      for (const bool i_first : {true, false}) {
        const std::size_t begin = zone_begin_[2 * z + (i_first ? 0 : 1)];
        const bool r_first = (r == c.i) == i_first;  // r is this side's first robot
        const auto& slices = i_first ? c.i_slices() : c.j_slices();
        for (std::size_t k = 0; k < slices.size(); ++k) {
          ends.push_back({r_first ? slices[k].to : slices[k].other_from, 2 * (begin + k) + (r_first ? 0 : 1)});
        }
        const bool r_is_i = r == c.i;
        ends.push_back({r_is_i ? c.ci : c.cj, 2 * (begin + slices.size()) + (r_first ? 0 : 1)});
      }
    }
    ends.push_back({robots[r].length(), kNoSlot});
    if (r < holds.size()) {
      for (const Hold& h : holds[r]) ends.push_back({std::clamp(h.s, 0.0, robots[r].length()), kNoSlot});
    }
    sort_by_position(ends);
    double* const line = positions_.data() + bound[r];
    std::size_t count = 0;
    for (std::size_t m = 0; m < ends.size(); ++m) {
      // The edge ends are scattered over the zones: their stores are started some ahead.
      if (m + 16 < ends.size() && ends[m + 16].second != kNoSlot) detail::prefetch_write(&zone_edges_[ends[m + 16].second / 2]);
      const auto [x, slot] = ends[m];
      if (count == 0 || !same_position(line[count - 1], x)) line[count++] = x;
      if (slot == kNoSlot) continue;
      auto& pair = zone_edges_[slot / 2];
      (slot % 2 ? pair.second : pair.first) = static_cast<std::uint32_t>(count - 1);
    }
    length[r] = count;
  });
  for (std::size_t r = 0; r < n; ++r) {
    Timeline& l = lines_[r];
    l.offset = total_;
    if (total_ != bound[r]) std::memmove(positions_.data() + total_, positions_.data() + bound[r], length[r] * sizeof(double));
    total_ += length[r];
  }
  positions_.resize(total_);
  detail::release_unused(positions_);
  for (std::size_t r = 0; r < n; ++r) lines_[r].s = {positions_.data() + lines_[r].offset, length[r]};
  if (total_ >= std::numeric_limits<std::uint32_t>::max()) throw std::length_error("timing network too large");
  for (std::size_t z = 0; z < zones.size(); ++z) {
    for (const bool i_first : {true, false}) {
      const std::size_t side = 2 * z + (i_first ? 0 : 1);
      const std::size_t first = lines_[i_first ? zones[z].i : zones[z].j].offset;
      const std::size_t second = lines_[i_first ? zones[z].j : zones[z].i].offset;
      for (std::size_t e = zone_begin_[side]; e < zone_begin_[side + 1]; ++e) {
        zone_edges_[e].first += static_cast<std::uint32_t>(first);
        zone_edges_[e].second += static_cast<std::uint32_t>(second);
      }
    }
  }
  for (std::size_t r = 0; r < holds.size() && r < robots.size(); ++r) {
    Timeline& l = lines_[r];
    if (!holds[r].empty()) {
      l.release.assign(l.s.size(), 0.0);
      l.hold.assign(l.s.size(), 0);
    }
    for (const Hold& h : holds[r]) {
      const std::size_t k = l.index(std::clamp(h.s, 0.0, robots[r].length())) - l.offset;
      l.release[k] = std::max(l.release[k], h.release);
      l.hold[k] = 1;
    }
  }
  for (std::size_t r = 0; r < n; ++r) any_accel_ |= static_cast<bool>(limits[r].max_accel);
  starts_.resize(n + 1);
  for (std::size_t r = 0; r < n; ++r) starts_[r] = static_cast<std::uint32_t>(lines_[r].offset);
  starts_[n] = static_cast<std::uint32_t>(total_);
  last_.assign((total_ + 63) / 64, 0);
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t v = lines_[r].offset + lines_[r].s.size() - 1;
    last_[v / 64] |= std::uint64_t{1} << (v % 64);
  }
  if (any_accel_) {
    detail::reserve_large(alone_, total_);
    alone_.resize(total_);
  }
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    const Timeline& l = lines_[r];
    if (!any_accel_) return;  // alone() is s / speed (profile_time_at at constant speed)
    for (std::size_t k = 0; k < l.s.size(); ++k) alone_[l.offset + k] = profile_time_at(l.s[k], robots[r].length(), limits[r]);
  });
  // The order edges of both sides by their tails. ST is about when the second robot gets to
  // the crossing point, not when it leaves it (it could otherwise wait on the point itself):
  // that edge goes to the node before the crossing, and a solve weighs it ST less the time from
  // there to the crossing.
  // Rows by tail, built here: a solve walks each robot's nodes in order, so it needs only
  // where each robot's edges begin, which nodes have edges, and where each node's end.
  std::vector<std::uint32_t> edge_row;
  detail::reserve_large(edge_row, total_ + 1);
  edge_row.assign(total_ + 1, 0);
  // Each robot's edges are those of the sides it passes first: their tails are its nodes, so
  // robots count and fill disjoint parts of the rows (both cores), each in zone order.
  auto for_each_edge_of = [&](std::size_t r, auto&& f) {
    const auto mine = zones_of(r);
    for (std::size_t m = 0; m < mine.size(); ++m) {
      prefetch_zone(mine, m, false);
      const std::uint32_t z = mine[m];
      const std::size_t side = 2 * std::size_t{z} + (r == zones[z].i ? 0 : 1);
      const std::size_t b = zone_begin_[side], e = zone_begin_[side + 1];
      for (std::size_t k = b; k + 1 < e; ++k) f(zone_edges_[k].first, zone_edges_[k].second, side, kSliceEdge);
      const std::uint32_t second = zone_edges_[e - 1].second;
      const bool at_start = second == lines_[r == zones[z].i ? zones[z].j : zones[z].i].offset;
      f(zone_edges_[e - 1].first, at_start ? second : second - 1, side, at_start ? kCrossingAtStart : kBeforeCrossing);
    }
  };
  // Counted into each row's end, then filled backwards (each row's end moves to its start).
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    for_each_edge_of(r, [&](std::uint32_t from, std::uint32_t, std::size_t, EdgeKind) { ++edge_row[from + 1]; });
  });
  for (std::size_t v = 0; v < total_; ++v) edge_row[v + 1] += edge_row[v];
  detail::reserve_large(edges_, edge_row.back());
  // A solve marks a count's top bit: fewer edges than that.
  if (edge_row.back() >= kWaiting) throw std::length_error("timing network too large");
  edges_.resize(edge_row.back());
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    for_each_edge_of(r, [&](std::uint32_t from, std::uint32_t to, std::size_t side, EdgeKind kind) {
      edges_[--edge_row[from + 1]] = {to, static_cast<std::uint32_t>(side << 3 | kind)};
    });
  });
  for (std::size_t v = 0; v < total_; ++v) edge_row[v] = edge_row[v + 1];
  edge_row[total_] = static_cast<std::uint32_t>(edges_.size());
  robot_edges_.resize(n + 1);
  for (std::size_t r = 0; r < n; ++r) robot_edges_[r] = edge_row[lines_[r].offset];
  robot_edges_[n] = edge_row[total_];
  has_edges_.assign((total_ + 63) / 64, 0);
  for (std::size_t v = 0; v < total_; ++v) {
    if (edge_row[v + 1] == edge_row[v]) continue;
    has_edges_[v / 64] |= std::uint64_t{1} << (v % 64);
    edges_[edge_row[v + 1] - 1].tag |= kLastOfNode;
  }
  // Its storage, already touched, becomes the first solve's counts (fresh pages cost more than
  // filling them).
  scratch_.remaining = std::move(edge_row);
}

std::size_t TimingNetwork::node(std::size_t r, double s) const { return lines_[r].index(s); }

double TimingNetwork::position(std::size_t node) const {
  const Timeline& l = lines_[owner(node)];
  return l.s[node - l.offset];
}

double TimingNetwork::time_at(const Solution& solution, std::size_t r, double s) const {
  const Timeline& l = lines_[r];
  const std::size_t k = std::min(l.index(s) - l.offset, l.s.size() - 1);
  return solution.t[l.offset + k];
}

std::vector<std::pair<std::size_t, std::size_t>> TimingNetwork::order_edges(std::size_t z,
                                                                            bool i_first) const {
  std::vector<std::pair<std::size_t, std::size_t>> e;
  for (const NodePair& p : zone_edges(z, i_first)) e.push_back({p.first, p.second});
  return e;
}

TimingNetwork::Solution TimingNetwork::solve(const std::vector<char>& i_first, bool slices, double safe_time,
                                             const Termination& termination) const {
  // Work arrays kept from one solve to the next, and a recycled solution's arrays written
  // into (fresh ones of this size cost page faults).
  Scratch& w = scratch_;
  Solution sol;
  sol.i_first = std::move(w.spare.i_first);
  sol.i_first.assign(i_first.begin(), i_first.end());
  sol.t = std::move(w.spare.t);
  sol.stops = std::move(w.spare.stops);
  w.spare = Solution{};
  const std::size_t n = robots_.size();
  const bool crossing_edges = safe_time > 0 || !slices;
  // An edge of the precomputed rows counts when its side is the chosen one and its kind is in
  // the model; the robots' chains (each node to the next of its robot) stay implicit.
  auto active = [&](OrderEdge e) {
    const std::uint32_t side = e.tag >> 3, kind = e.tag & 3;
    if ((i_first[side >> 1] != 0) != ((side & 1) == 0)) return false;
    return kind == kSliceEdge ? slices : crossing_edges;
  };
  sol.stops.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    if (lines_[r].hold.empty()) sol.stops[r].assign(lines_[r].s.size(), 0);
    else sol.stops[r].assign(lines_[r].hold.begin(), lines_[r].hold.end());
    sol.stops[r].front() = sol.stops[r].back() = 1;
  }
  // The time from each node's predecessor to it: rest to rest over the leg between stops. At
  // constant speed that is the step alone (stops change nothing). Otherwise the times are those
  // of the plan's own knots (time_path), so that what the network promises is what the robots
  // do: with an acceleration limit each ramp is cut into pieces of constant speed, which run
  // ahead of the continuous profile while speeding up and behind it while slowing down, so the
  // points' times are read off the leg's knots (linear between them), not off the profile.
  auto& chain_dt = w.chain_dt;
  if (any_accel_) {
    detail::reserve_large(chain_dt, total_);
    chain_dt.resize(total_);
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t k = 1; k < lines_[r].s.size(); ++k) chain_dt[lines_[r].offset + k] = constant_speed_step(r, k);
    }
  }
  // Robot r's step into its node v.
  auto step_of = [&](std::size_t r, std::size_t v) { return any_accel_ ? chain_dt[v] : constant_speed_step(r, v - lines_[r].offset); };
  auto time_legs = [&](std::size_t r) {
    const Timeline& l = lines_[r];
    const auto& stop = sol.stops[r];
    for (std::size_t a = 0; a + 1 < l.s.size();) {
      std::size_t b = a + 1;
      while (!stop[b]) ++b;
      const Trajectory leg = time_path(sub_path(robots_[r], l.s[a], l.s[b]), limits_[r], 0.0);
      // Walk the knots by distance travelled; each point's time is interpolated in its piece.
      std::size_t i = 0;
      double at = 0.0, previous = 0.0;  // distance at knot i; time of the point before
      for (std::size_t k = a + 1; k <= b; ++k) {
        const double target = l.s[k] - l.s[a];
        double time = leg.back().t;
        while (i + 1 < leg.size()) {
          const double len = distance(leg[i].p, leg[i + 1].p);
          if (at + len >= target && k < b) {
            time = len > 0 ? leg[i].t + (leg[i + 1].t - leg[i].t) * std::clamp((target - at) / len, 0.0, 1.0) : leg[i].t;
            break;
          }
          at += len;
          ++i;
        }
        chain_dt[l.offset + k] = std::max(0.0, time - previous);
        previous = time;
      }
      a = b;
    }
  };
  for (std::size_t r = 0; r < n; ++r) {
    if (limits_[r].max_accel) time_legs(r);
  }
  auto& remaining = w.remaining;
  auto& cursor = w.cursor;
  auto& edge_cursor = w.edge_cursor;
  edge_cursor.resize(n);
  auto& work = w.work;
  cursor.resize(n);
  work.reserve(n);
  // Acceleration-limited robots must come to rest where they wait: add stops where waits
  // appear and solve again (stops only lengthen legs, so this ends). At constant speed a stop
  // changes no time, so one pass is enough.
  for (int round = 0; round < 64; ++round) {
    if (termination.should_stop()) {
      sol.timed_out = true;
      return sol;
    }
    detail::reserve_large(remaining, total_);
    remaining.assign(total_, 0);
    // The heads are scattered over the network: each load is started some edges ahead.
    constexpr std::size_t kAhead = 16;
    for (std::size_t k = 0; k < edges_.size(); ++k) {
      if (k + kAhead < edges_.size()) detail::prefetch_write(&remaining[edges_[k + kAhead].head]);
      if (active(edges_[k])) ++remaining[edges_[k].head];
    }
    detail::reserve_large(sol.t, total_);
    sol.t.assign(total_, 0.0);
    for (const Timeline& l : lines_) std::copy(l.release.begin(), l.release.end(), sol.t.begin() + static_cast<std::ptrdiff_t>(l.offset));
    // Longest paths in topological order (Kahn's, a robot at a time: each robot's chain is
    // followed until a point still waits for another robot's, so that its times are read and
    // written in sequence). Points never reached lie on or behind a cycle.
    std::size_t done = 0;
    work.clear();
    for (std::size_t r = 0; r < n; ++r) {
      cursor[r] = static_cast<std::uint32_t>(lines_[r].offset);
      edge_cursor[r] = robot_edges_[r];
      if (remaining[cursor[r]] == 0) work.push_back(static_cast<std::uint32_t>(r));
      else remaining[cursor[r]] |= kWaiting;
    }
    while (!work.empty()) {
      const std::uint32_t r = work.back();
      work.pop_back();
      const std::size_t first = lines_[r].offset, end = first + lines_[r].s.size();
      std::size_t v = cursor[r];
      std::uint32_t k = edge_cursor[r];  // the first edge of node v, if it has any
      for (; v < end && remaining[v] == 0; ++v, ++done) {
        if (v > first) sol.t[v] = std::max(sol.t[v], sol.t[v - 1] + (any_accel_ ? chain_dt[v] : constant_speed_step(r, v - first)));
        const double tv = sol.t[v];
        if (!(has_edges_[v / 64] >> (v % 64) & 1)) continue;
        for (bool last = false; !last; ++k) {
          if (k + kAhead < edges_.size()) {
            detail::prefetch_write(&sol.t[edges_[k + kAhead].head]);
            detail::prefetch_write(&remaining[edges_[k + kAhead].head]);
          }
          const OrderEdge e = edges_[k];
          last = e.tag & kLastOfNode;
          if (!active(e)) continue;
          const std::uint32_t h = e.head;
          const std::uint32_t kind = e.tag & 3;
          const double weight = kind == kSliceEdge          ? 0.0
                                : kind == kCrossingAtStart ? safe_time
                                                           : safe_time - step_of(head_robot(e), h + 1);
          sol.t[h] = std::max(sol.t[h], tv + weight);
          // Its robot waits there (it marked the count): its turn now.
          if (--remaining[h] == kWaiting) {
            remaining[h] = 0;
            work.push_back(static_cast<std::uint32_t>(head_robot(e)));
          }
        }
      }
      cursor[r] = static_cast<std::uint32_t>(v);
      edge_cursor[r] = k;
      if (v < end) remaining[v] |= kWaiting;
    }
    if (done < total_) {
      for (std::size_t r = 0; r < n; ++r) {
        if (cursor[r] < end_node(r)) sol.stuck.push_back(cursor[r]);
      }
      return sol;
    }
    bool again = false;
    for (std::size_t r = 0; r < n; ++r) {
      const Timeline& l = lines_[r];
      bool added = false;
      for (std::size_t k = 1; k + 1 < l.s.size(); ++k) {
        if (sol.stops[r][k]) continue;
        const double arrive = sol.t[l.offset + k - 1] + (any_accel_ ? chain_dt[l.offset + k] : constant_speed_step(r, k));
        if (sol.t[l.offset + k] > arrive + 1e-9 * std::max(1.0, arrive)) {
          sol.stops[r][k] = 1;
          added = true;
        }
      }
      if (added && limits_[r].max_accel) {
        time_legs(r);
        again = true;
      }
    }
    if (!again) break;
  }
  sol.ok = true;
  for (std::size_t r = 0; r < n; ++r) {
    sol.makespan = std::max(sol.makespan, sol.t[lines_[r].offset + lines_[r].s.size() - 1]);
  }
  return sol;
}

void TimingNetwork::recycle(Solution&& old) const {
  Solution& spare = scratch_.spare;
  if (old.t.capacity() > spare.t.capacity()) spare.t = std::move(old.t);
  if (old.stops.size() > spare.stops.size()) spare.stops = std::move(old.stops);
  if (old.i_first.capacity() > spare.i_first.capacity()) spare.i_first = std::move(old.i_first);
}

TimingNetwork::Solution TimingNetwork::adopt(const std::vector<char>& i_first, std::vector<double> t, bool slices,
                                             double safe_time) const {
  Solution sol;
  const std::size_t n = robots_.size();
  if (t.size() != total_ || i_first.size() != zones_.size()) return sol;
  for (std::size_t r = 0; r < n; ++r) {
    if (limits_[r].max_accel || !lines_[r].hold.empty()) return sol;
  }
  auto slack = [](double x) { return 1e-9 * std::max(1.0, std::abs(x)); };
  const bool crossing_edges = safe_time > 0 || !slices;
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    const auto pairs = zone_edges(z, i_first[z] != 0);
    if (slices) {
      for (std::size_t k = 0; k + 1 < pairs.size(); ++k) {
        if (t[pairs[k].second] < t[pairs[k].first]) return sol;  // exactly
      }
    }
    if (crossing_edges) {
      const auto [first, second] = pairs.back();
      const std::size_t robot = i_first[z] ? zones_[z].j : zones_[z].i;  // second's
      const bool at_start = second == lines_[robot].offset;
      const double need = at_start ? t[first] + safe_time : t[first] + safe_time - constant_speed_step(robot, second - lines_[robot].offset);
      const double have = at_start ? t[second] : t[second - 1];
      if (have < need - slack(need)) return sol;
    }
  }
  sol.stops.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Timeline& l = lines_[r];
    auto& stop = sol.stops[r];
    stop.assign(l.s.size(), 0);
    stop.front() = stop.back() = 1;
    if (t[l.offset] < 0) return Solution{};
    for (std::size_t k = 1; k < l.s.size(); ++k) {
      const double arrive = t[l.offset + k - 1] + constant_speed_step(r, k);
      if (t[l.offset + k] < arrive - slack(arrive)) return Solution{};  // faster than the robot can go
      if (k + 1 < l.s.size() && t[l.offset + k] > arrive + slack(arrive)) stop[k] = 1;
    }
    sol.makespan = std::max(sol.makespan, t[l.offset + l.s.size() - 1]);
  }
  sol.i_first = i_first;
  sol.t = std::move(t);
  sol.ok = true;
  return sol;
}

TimingNetwork::Timed TimingNetwork::trajectories(const Solution& solution) const {
  const std::size_t n = robots_.size();
  Timed out;
  out.trajectories.resize(n);
  out.arrival.assign(n, 0.0);
  out.waiting.assign(n, 0.0);
  // Each robot on its own (both cores).
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
    const Timeline& l = lines_[r];
    const auto& stop = solution.stops[r];
    Trajectory& traj = out.trajectories[r];
    if (robots_[r].length() == 0) {
      traj.push_back({0.0, robots_[r].path.front()});
      return;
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
  });
  for (const Trajectory& traj : out.trajectories) out.makespan = std::max(out.makespan, traj.back().t);
  return out;
}

}  // namespace cpsm
