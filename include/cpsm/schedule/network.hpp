#pragma once
// The timing half of a schedule: given each robot's path, its motion limits, the conflict zones
// and a passing order at every zone, the earliest times at which every robot passes every point
// that a constraint speaks of — a simple temporal network (difference constraints; Dechter,
// Meiri & Pearl 1991) solved by longest paths in topological order — and the trajectories that
// realise them. A cycle is a deadlock and is reported, never looped on.
//
// The order constraints are coordination-space rectangles (conflicts.hpp): "the second robot
// does not reach other_from before the first has reached to". They hold whatever the speeds, so
// the same network also executes a plan whose robots are delayed (sim/simulate.hpp): a robot
// waits for the robots that pass before it, not for clock times.
#include <cpsm/plan/timing.hpp>
#include <cpsm/plan/termination.hpp>
#include <cpsm/schedule/conflicts.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace cpsm {

/// A robot may not leave arc position `s` of its path before time `release` (a delay, or a
/// robot held at its start). It comes to rest there.
struct Hold {
  double s = 0.0;
  double release = 0.0;
};

class TimingNetwork {
 public:
  /// `holds`: per robot (may be empty: none).
  TimingNetwork(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                const ConflictZones& zones,
                const std::vector<std::vector<Hold>>& holds = {});
  /// Its timelines are views into its own storage: moved, never copied.
  TimingNetwork(const TimingNetwork&) = delete;
  TimingNetwork& operator=(const TimingNetwork&) = delete;
  TimingNetwork(TimingNetwork&&) noexcept = default;

  struct Solution {
    bool ok = false;                     ///< false: the orders wait on each other (a cycle)
    std::vector<char> i_first;           ///< per zone
    std::vector<double> t;               ///< per network node: when the robot passes it
    std::vector<std::vector<char>> stops;  ///< per robot and timeline point: comes to rest
    std::vector<std::size_t> stuck;      ///< when not ok: per robot held up, its first node on or behind a cycle
    double makespan = 0.0;
    bool timed_out = false;              ///< the termination fired (not ok, no cycle implied)
  };

  /// The earliest times for these orders. Not to be called from two threads at once on one
  /// network (it keeps its work arrays between calls). `slices`: the continuous-time constraints of each
  /// zone; `safe_time` > 0 adds "the second passes the crossing point at least ST after the
  /// first" (with slices off, that is the paper's node model).
  Solution solve(const std::vector<char>& i_first, bool slices, double safe_time,
                 const Termination& termination = {}) const;

  /// Takes back a solution no longer needed: the next solve writes into its arrays (fresh
  /// arrays of a large network's size cost more in page faults than the solve itself).
  void recycle(Solution&& old) const;
  /// Lets go of the work arrays kept between solves (and any recycled solution): the next
  /// solve allocates them afresh.
  void release_work() const { scratch_ = Scratch{}; }

  /// The solution for these orders when `t` already holds their earliest times (as the
  /// prioritized pass gives them at constant speed): checked against every constraint, with
  /// stops where robots wait. Not ok when a robot has an acceleration limit or a constraint is
  /// not met (then call solve).
  Solution adopt(const std::vector<char>& i_first, std::vector<double> t, bool slices, double safe_time) const;

  /// Per robot: knots of the plan format, rest-to-rest legs between stops.
  struct Timed {
    std::vector<Trajectory> trajectories;
    std::vector<double> arrival, waiting;
    double makespan = 0.0;
  };
  Timed trajectories(const Solution& solution) const;

  std::size_t node_count() const { return total_; }
  /// When the robot of node v would pass it alone at full speed (the motion profile from rest
  /// to rest over the whole path). Kept per node only where some robot has an acceleration
  /// limit; at constant speed it is the position over the speed (a fleet's network has millions
  /// of nodes).
  double alone(std::size_t v) const { return alone(owner(v), v); }
  /// The same when v is known to be a node of robot r.
  double alone(std::size_t r, std::size_t v) const {
    if (!alone_.empty()) return alone_[v];
    return lines_[r].s[v - lines_[r].offset] / limits_[r].max_speed;
  }
  /// The node of robot r at arc position s (s must be one of its timeline points).
  std::size_t node(std::size_t r, double s) const;
  /// The robot of a node (a search over the robots' first nodes: not kept per node).
  std::size_t owner(std::size_t node) const {
    return static_cast<std::size_t>(std::upper_bound(starts_.begin(), starts_.end(), node) - starts_.begin()) - 1;
  }
  /// The arc position of a node along its robot's path.
  double position(std::size_t node) const;
  /// The next node of the same robot, or node_count() at its end.
  std::size_t next(std::size_t node) const { return last_of_robot(node) ? total_ : node + 1; }
  /// The previous node of the same robot, or node_count() at its start.
  std::size_t previous(std::size_t node) const { return node == 0 || last_of_robot(node - 1) ? total_ : node - 1; }
  /// When robot r passes arc position s in `solution` (the next timeline point at or after s).
  double time_at(const Solution& solution, std::size_t r, double s) const;
  /// The order constraints of zone z for one side, as (from node, to node) pairs, the crossing
  /// points' pair last.
  std::vector<std::pair<std::size_t, std::size_t>> order_edges(std::size_t z, bool i_first) const;
  /// The same pairs without a copy (valid as long as the network).
  using NodePair = std::pair<std::uint32_t, std::uint32_t>;
  std::span<const NodePair> zone_edges(std::size_t z, bool i_first) const {
    const std::size_t side = 2 * z + (i_first ? 0 : 1);
    return {zone_edges_.data() + zone_begin_[side], zone_edges_.data() + zone_begin_[side + 1]};
  }
  /// A hint for loops over many zones: starts loading where zone z's pairs are listed, so that
  /// zone_edges(z, ·) a little later does not wait on memory.
  void prefetch_zone_edges(std::size_t z) const {
#if defined(__GNUC__)
    __builtin_prefetch(zone_begin_.data() + 2 * z);
#else
    (void)z;
#endif
  }
  /// The zones of robot r, in zone order.
  std::span<const std::uint32_t> zones_of(std::size_t r) const {
    return {zone_of_.data() + zone_row_[r], zone_of_.data() + zone_row_[r + 1]};
  }
  /// The first node of robot r, and one past its last.
  std::size_t first_node(std::size_t r) const { return lines_[r].offset; }
  std::size_t end_node(std::size_t r) const { return lines_[r].offset + lines_[r].s.size(); }

 private:
  struct Timeline {
    std::span<const double> s;    // sorted positions (in positions_)
    std::vector<double> release;  // per position: may not leave before (empty: no holds)
    std::vector<char> hold;       // per position: held there (a stop) (empty: no holds)
    std::size_t offset = 0;       // network index of s[0]
    std::size_t index(double x) const;
  };
  const std::vector<PathGeometry>& robots_;
  const std::vector<MotionLimits>& limits_;
  const ConflictZones& zones_;
  std::vector<Timeline> lines_;
  std::vector<double> positions_;         // every robot's timeline, robot after robot
  std::size_t total_ = 0;
  std::vector<std::uint32_t> starts_;     // per robot: its first node (robots + 1, the last total_)
  std::vector<std::uint64_t> last_;       // per node, a bit: the last node of its robot
  bool last_of_robot(std::size_t v) const { return last_[v / 64] >> (v % 64) & 1; }
  std::vector<NodePair> zone_edges_;      // per zone and side: its order edges, crossing last
  std::vector<std::uint32_t> zone_begin_;  // 2 * zones + 1 offsets into zone_edges_
  std::vector<std::size_t> zone_row_;     // per robot: its zones in zone_of_ (robots + 1 offsets)
  std::vector<std::uint32_t> zone_of_;
  std::vector<double> alone_;             // per node: the time alone at full speed (empty: s / speed)
  /// Every order edge of both sides of every zone, sorted by its tail (built once; a solve
  /// skips the sides its orders do not choose): the head, and the side (2 z + 0 for "i first",
  /// + 1 for "j first") shifted left by 3 over a bit that marks the last edge of its tail and
  /// the edge's kind. No row offsets per node: a solve walks each robot's nodes in order.
  struct OrderEdge {
    std::uint32_t head, tag;
  };
  enum EdgeKind : std::uint32_t { kSliceEdge = 0, kCrossingAtStart = 1, kBeforeCrossing = 2 };
  static constexpr std::uint32_t kLastOfNode = 4;
  /// A solve's count of a node's edges still to come, marked while its robot waits there.
  static constexpr std::uint32_t kWaiting = std::uint32_t{1} << 31;
  std::vector<OrderEdge> edges_;
  std::vector<std::uint32_t> robot_edges_;  // robots + 1 offsets into edges_
  std::vector<std::uint64_t> has_edges_;    // per node, a bit: some edge has its tail there
  bool any_accel_ = false;
  /// The robot that comes second at the order edge's side (the edge's head is its node).
  std::size_t head_robot(OrderEdge e) const {
    const std::uint32_t side = e.tag >> 3;
    const ConflictZone& c = zones_[side >> 1];
    return (side & 1) == 0 ? c.j : c.i;
  }
  /// The time robot r takes from its point k - 1 to its point k (k >= 1) at constant speed (any
  /// leg).
  double constant_speed_step(std::size_t r, std::size_t k) const {
    const std::size_t v = lines_[r].offset + k;
    if (!alone_.empty()) return std::max(0.0, alone_[v] - alone_[v - 1]);
    const double speed = limits_[r].max_speed;
    return std::max(0.0, lines_[r].s[k] / speed - lines_[r].s[k - 1] / speed);
  }
  struct Scratch {                        // solve()'s work arrays, kept between calls
    std::vector<std::uint32_t> remaining, cursor, edge_cursor, work;
    std::vector<double> chain_dt;
    Solution spare;                       // recycled arrays
  };
  mutable Scratch scratch_;
};

}  // namespace cpsm
