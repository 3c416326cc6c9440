#include "lattice.hpp"

#include <cpsm/geometry/environment.hpp>
#include <cpsm/geometry/shapes.hpp>
#include <cpsm/seed.hpp>
#include <tbb/parallel_for.h>

#include <boost/heap/d_ary_heap.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <memory>
#include <optional>
#include <variant>
#include <deque>
#include <queue>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>
#include <unordered_set>

namespace cpsm::lattice {
namespace {

constexpr std::int32_t kNone = -1;
constexpr std::int32_t kUnreached = std::numeric_limits<std::int32_t>::max();

/// The greatest common divisor of two non-negative lengths, up to `tol`.
double common_divisor(double a, double b, double tol) {
  if (a < b) std::swap(a, b);
  for (int guard = 0; b > tol && guard < 200; ++guard) {
    double r = std::fmod(a, b);
    if (r > b - tol) r = 0;
    a = b;
    b = r;
  }
  return a;
}

/// The free vertices of the lattice and the steps between them.
struct Grid {
  Vec2 origin;
  double h = 0;
  std::int64_t i0 = 0, j0 = 0, nx = 0, ny = 0;
  std::vector<std::int32_t> index;  // per lattice point: its free vertex, or kNone
  std::vector<std::int64_t> cell;   // per free vertex: its lattice point
  std::vector<std::uint8_t> moves;  // per free vertex: bit d set when step d is free (+x, -x, +y, -y)

  static constexpr int kDx[4] = {1, -1, 0, 0};
  static constexpr int kDy[4] = {0, 0, 1, -1};

  std::size_t size() const { return cell.size(); }
  Vec2 point(std::int32_t v) const {
    const std::int64_t c = cell[v];
    return {origin.x + static_cast<double>(i0 + c % nx) * h, origin.y + static_cast<double>(j0 + c / nx) * h};
  }
  /// The vertex one step in direction d from v (v must have that step).
  std::int32_t step(std::int32_t v, int d) const {
    const std::int64_t c = cell[v];
    return index[static_cast<std::size_t>(c + kDx[d] + kDy[d] * nx)];
  }
  /// The direction of the step from u to its neighbour v.
  int direction(std::int32_t u, std::int32_t v) const {
    const std::int64_t d = cell[v] - cell[u];
    return d == 1 ? 0 : d == -1 ? 1 : d == nx ? 2 : 3;
  }
};

struct Located {
  std::int32_t start = kNone, goal = kNone;
};

/// PIBT as LaCAM's configuration generator: from one configuration (a vertex per robot) the next,
/// with some robots' next vertices fixed in advance (LaCAM's constraints) and the others chosen
/// by PIBT in priority order.
class Pibt {
 public:
  Pibt(const Grid& grid, const std::vector<Located>& robots, const std::vector<std::vector<std::int32_t>>& dist,
       bool side_following, std::uint64_t seed)
      : grid_(grid), robots_(robots), dist_(dist), side_following_(side_following), rng_(seed) {
    const std::size_t n = robots_.size();
    next_.assign(n, kNone);
    occupied_now_.assign(grid_.size(), kNone);
    occupied_next_.assign(grid_.size(), kNone);
    held_.assign(grid_.size(), 0);
  }

  /// The configuration after `from`: robot fixed[k].first to fixed[k].second, the others by
  /// PIBT in `order`. False where the fixed moves clash, or a robot finds no vertex.
  bool next(const std::vector<std::int32_t>& from, const std::vector<std::int32_t>& order,
            const std::vector<std::pair<std::int32_t, std::int32_t>>& fixed, std::vector<std::int32_t>& to) {
    cur_ = &from;
    const std::size_t n = robots_.size();
    for (std::size_t i = 0; i < n; ++i) occupied_now_[from[i]] = static_cast<std::int32_t>(i);
    bool ok = true;
    for (const auto& [i, v] : fixed) {
      if (occupied_next_[v] != kNone) {
        ok = false;
        break;
      }
      next_[i] = v;
      occupied_next_[v] = i;
    }
    for (std::size_t q = 0; ok && q < n; ++q) {
      const std::int32_t i = order[q];
      if (next_[i] == kNone && !choose(i, kNone)) ok = false;
    }
    // The whole step checked once more: no two robots at one vertex, no swaps, and a robot
    // entering an occupied vertex only behind its robot, as allowed (the fixed moves are not
    // chosen with these in view).
    for (std::size_t i = 0; ok && i < n; ++i) {
      const std::int32_t u = from[i], v = next_[i];
      if (v == kNone || occupied_next_[v] != static_cast<std::int32_t>(i)) {
        ok = false;
        break;
      }
      if (v == u) continue;
      if (!(grid_.moves[u] & (1u << grid_.direction(u, v)))) ok = false;
      const std::int32_t k = occupied_now_[v];
      if (k != kNone && (next_[k] == u || next_[k] == v || !may_follow(u, v, next_[k]))) ok = false;
    }
    if (ok) to.assign(next_.begin(), next_.end());
    for (std::size_t i = 0; i < n; ++i) {
      occupied_now_[from[i]] = kNone;
      if (next_[i] != kNone) occupied_next_[next_[i]] = kNone;
      next_[i] = kNone;
    }
    return ok;
  }

 private:
  /// PIBT(i, parent): robot i's next vertex, best first; a robot in the way inherits i's priority
  /// and moves first. False (i stays) when no vertex works out. Where robots may not follow
  /// others at right angles, a pushed robot may still step aside, but i then waits for the next
  /// step; and while i waits for the robots it pushes, none of them may take i's vertex (no
  /// rotations), so that i can always stay where it is.
  bool choose(std::int32_t i, std::int32_t parent) {
    const std::vector<std::int32_t>& cur = *cur_;
    const std::int32_t here = cur[i];
    std::int32_t candidates[5];
    int count = 0;
    candidates[count++] = here;
    const std::uint8_t moves = grid_.moves[here];
    for (int d = 0; d < 4; ++d) {
      if (moves & (1u << d)) candidates[count++] = grid_.step(here, d);
    }
    // Ties broken at random (PIBT's remedy against robots that block each other for ever).
    std::shuffle(candidates, candidates + count, rng_);
    const std::vector<std::int32_t>& to_goal = dist_[i];
    std::stable_sort(candidates, candidates + count, [&](std::int32_t a, std::int32_t b) { return to_goal[a] < to_goal[b]; });
    // LaCAM2's swap (Okumura, IJCAI 2023): where i and the robot in its way must pass each other
    // in a corridor, i backs away towards the nearest place to pass and pulls the other along.
    std::int32_t swapper = kNone;
    if (candidates[0] != here) {
      const std::int32_t j = occupied_now_[candidates[0]];
      if (j != kNone && next_[j] == kNone && swap_required(i, j, here, cur[j]) && swap_possible(cur[j], here)) {
        swapper = j;
      } else {
        // Or a robot behind i must pass it to where i wants to go (LaCAM2's "clear").
        for (int d = 0; d < 4 && swapper == kNone; ++d) {
          if (!(moves & (1u << d))) continue;
          const std::int32_t u = grid_.step(here, d), k = occupied_now_[u];
          if (k == kNone || u == candidates[0] || next_[k] != kNone) continue;
          if (swap_required(k, i, here, candidates[0]) && swap_possible(candidates[0], here)) swapper = k;
        }
      }
    }
    if (swapper != kNone) std::reverse(candidates, candidates + count);
    for (int c = 0; c < count; ++c) {
      const std::int32_t v = candidates[c];
      if (occupied_next_[v] != kNone || held_[v]) continue;
      if (parent != kNone && v == cur[parent]) continue;  // a swap
      if (swapper != kNone && v == cur[swapper]) continue;
      const std::int32_t k = occupied_now_[v];
      if (k != kNone && k != i && next_[k] != kNone) {
        // k has chosen already (it leaves v: else v would be taken): no swap, and following it
        // only where allowed.
        if (next_[k] == here || !may_follow(here, v, next_[k])) continue;
      }
      occupied_next_[v] = i;
      next_[i] = v;
      if (k != kNone && k != i && next_[k] == kNone) {
        if (!side_following_) held_[here] = 1;
        const bool moved = choose(k, i);
        held_[here] = 0;
        if (!moved) continue;  // k stays at v (and holds it)
        if (!may_follow(here, v, next_[k])) {
          // k stepped aside at right angles: v is free from the next step on, not now.
          occupied_next_[v] = kNone;
          next_[i] = kNone;
          continue;
        }
      }
      // The pull: the robot to pass follows i into its vertex (straight on, unless robots may
      // follow at right angles; else it comes a step later).
      if (c == 0 && swapper != kNone && next_[swapper] == kNone && occupied_next_[here] == kNone && !held_[here] &&
          may_follow(cur[swapper], here, v)) {
        next_[swapper] = here;
        occupied_next_[here] = swapper;
      }
      return true;
    }
    if (occupied_next_[here] != kNone && occupied_next_[here] != i && (parent == kNone || occupied_next_[here] != parent)) {
      return false;  // a fixed move takes i's vertex: no step
    }
    next_[i] = here;
    occupied_next_[here] = i;
    return false;
  }

  /// From `from` into `at`: the ways on (not back, and not into a dead end where a robot sits
  /// at its own goal), one of them in `on`.
  int ways_on(std::int32_t from, std::int32_t at, std::int32_t& on) const {
    int count = 0;
    for (int d = 0; d < 4; ++d) {
      if (!(grid_.moves[at] & (1u << d))) continue;
      const std::int32_t u = grid_.step(at, d);
      if (u == from) continue;
      const std::int32_t a = occupied_now_[u];
      if (std::popcount(grid_.moves[u]) == 1 && a != kNone && robots_[a].goal == u) continue;
      on = u;
      ++count;
    }
    return count;
  }
  /// Whether the pusher (at v_pusher, wanting the puller's v_puller) and the puller must pass
  /// each other: along the corridor beyond the puller there is no place to pass while the
  /// pusher's way runs on through it, and each wants the other's side.
  bool swap_required(std::int32_t pusher, std::int32_t puller, std::int32_t v_pusher, std::int32_t v_puller) const {
    const std::vector<std::int32_t>& dp = dist_[pusher];
    const std::vector<std::int32_t>& dq = dist_[puller];
    for (std::size_t guard = 0; guard < grid_.size() && dp[v_puller] < dp[v_pusher]; ++guard) {
      std::int32_t on = kNone;
      const int ways = ways_on(v_pusher, v_puller, on);
      if (ways >= 2) return false;  // room to pass there
      if (ways == 0) break;
      v_pusher = v_puller;
      v_puller = on;
    }
    return dq[v_pusher] < dq[v_puller] && (dp[v_pusher] == 0 || dp[v_puller] < dp[v_pusher]);
  }
  /// Whether the puller, backing away from the pusher, reaches a place to pass (a vertex with
  /// two ways on) before a dead end.
  bool swap_possible(std::int32_t v_pusher, std::int32_t v_puller) const {
    const std::int32_t origin = v_pusher;
    for (std::size_t guard = 0; guard < grid_.size() && v_puller != origin; ++guard) {
      std::int32_t on = kNone;
      const int ways = ways_on(v_pusher, v_puller, on);
      if (ways >= 2) return true;
      if (ways == 0) return false;
      v_pusher = v_puller;
      v_puller = on;
    }
    return false;
  }

  /// Whether a robot may move from u into v while the robot there moves on to w.
  bool may_follow(std::int32_t u, std::int32_t v, std::int32_t w) const {
    if (side_following_) return true;
    return grid_.direction(u, v) == grid_.direction(v, w);
  }

  const Grid& grid_;
  const std::vector<Located>& robots_;
  const std::vector<std::vector<std::int32_t>>& dist_;
  bool side_following_;
  std::mt19937_64 rng_;
  const std::vector<std::int32_t>* cur_ = nullptr;
  std::vector<std::int32_t> next_, occupied_now_, occupied_next_;
  std::vector<char> held_;  // vertices the robots being pushed may not take
};

/// LaCAM (Okumura, "LaCAM: search-based algorithm for quick multi-agent pathfinding", AAAI 2023):
/// a depth-first search over configurations whose successors PIBT generates lazily, one at a
/// time, under a growing tree of constraints (robot r's next vertex is v): complete where PIBT
/// alone cycles (corridors, trees), and PIBT's speed where it does not.
class Lacam {
 public:
  Lacam(const Grid& grid, const std::vector<Located>& robots, const std::vector<std::vector<std::int32_t>>& dist,
        bool side_following, std::uint64_t seed, std::size_t max_stored, std::size_t max_successors)
      : grid_(grid), robots_(robots), dist_(dist), pibt_(grid, robots, dist, side_following, seed), rng_(mix_seed(seed, 1)),
        max_stored_(max_stored), max_successors_(max_successors) {}

  /// The configurations from the starts to the goals, or nothing (`outcome` says why).
  std::vector<std::vector<std::int32_t>> solve(const Termination& termination, Outcome& outcome) {
    const std::size_t n = robots_.size();
    std::vector<std::int32_t> start(n), goal(n);
    std::int32_t longest = 1;
    for (std::size_t i = 0; i < n; ++i) {
      start[i] = robots_[i].start;
      goal[i] = robots_[i].goal;
      longest = std::max(longest, dist_[i][start[i]]);
    }
    std::vector<double> priority(n);
    // The fractional part: a robot far from its goal first among equals (Okumura et al.).
    for (std::size_t i = 0; i < n; ++i) priority[i] = static_cast<double>(dist_[i][start[i]]) / (longest + 1.0);
    add(std::move(start), kNone, std::move(priority));
    std::vector<std::int32_t> open{0};
    std::vector<std::pair<std::int32_t, std::int32_t>> fixed;
    std::vector<std::int32_t> to;
    std::size_t generated = 0;
    while (!open.empty()) {
      if ((++generated & 15) == 0 && termination.should_stop()) {
        outcome = Outcome::kTimeout;
        return {};
      }
      const std::int32_t id = open.back();
      Node& node = nodes_[id];
      if (node.config == goal) {
        outcome = Outcome::kSolved;
        std::vector<std::vector<std::int32_t>> out;
        for (std::int32_t k = id; k != kNone; k = nodes_[k].parent) out.push_back(nodes_[k].config);
        std::reverse(out.begin(), out.end());
        return out;
      }
      if (node.tree.empty()) {
        open.pop_back();
        release(node);
        continue;
      }
      const std::int32_t c = node.tree.front();
      node.tree.pop_front();
      const Constraint constraint = constraints_[c];
      if (constraint.depth < n) {
        // The constraint's children: the next robot in the order, each of its next vertices.
        const std::int32_t r = node.order[constraint.depth];
        const std::int32_t here = node.config[r];
        std::int32_t choices[5];
        int count = 0;
        choices[count++] = here;
        for (int d = 0; d < 4; ++d) {
          if (grid_.moves[here] & (1u << d)) choices[count++] = grid_.step(here, d);
        }
        std::shuffle(choices, choices + count, rng_);
        for (int q = 0; q < count; ++q) {
          constraints_.push_back({c, r, choices[q], constraint.depth + 1});
          node.tree.push_back(static_cast<std::int32_t>(constraints_.size() - 1));
        }
      }
      fixed.clear();
      for (std::int32_t k = c; constraints_[k].depth > 0; k = constraints_[k].parent) {
        fixed.push_back({constraints_[k].who, constraints_[k].where});
      }
      if (++successors_ > max_successors_) {
        outcome = Outcome::kNotFound;
        out_of_memory_ = true;
        return {};
      }
      if (!pibt_.next(node.config, node.order, fixed, to)) continue;
      if (seen_.count(to)) continue;
      // Configurations and constraints (six entries each) within the memory allowed.
      if (stored_ + n + 6 * constraints_.size() > max_stored_) {
        outcome = Outcome::kNotFound;
        out_of_memory_ = true;
        return {};
      }
      std::vector<double> priority = node.priority;
      for (std::size_t i = 0; i < n; ++i) {
        if (to[i] == goal[i]) {
          priority[i] -= std::floor(priority[i]);
        } else {
          priority[i] += 1;
        }
      }
      add(to, id, std::move(priority));
      open.push_back(static_cast<std::int32_t>(nodes_.size() - 1));
    }
    outcome = Outcome::kNotFound;  // every configuration the lattice's rules reach, searched
    return {};
  }

 private:
  struct Constraint {
    std::int32_t parent = kNone, who = kNone, where = kNone;
    std::size_t depth = 0;
  };
  struct Node {
    std::vector<std::int32_t> config, order;
    std::vector<double> priority;
    std::int32_t parent = kNone;
    std::deque<std::int32_t> tree;  // constraints still to try, breadth first
  };
  struct Hash {
    std::size_t operator()(const std::vector<std::int32_t>& c) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ull;
      for (std::int32_t v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 0x100000001b3ull;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };

  void add(std::vector<std::int32_t> config, std::int32_t parent, std::vector<double> priority) {
    Node node;
    node.order.resize(config.size());
    std::iota(node.order.begin(), node.order.end(), 0);
    std::stable_sort(node.order.begin(), node.order.end(), [&](std::int32_t a, std::int32_t b) { return priority[a] > priority[b]; });
    node.config = std::move(config);
    node.priority = std::move(priority);
    node.parent = parent;
    constraints_.push_back({kNone, kNone, kNone, 0});
    node.tree.push_back(static_cast<std::int32_t>(constraints_.size() - 1));
    seen_.insert(node.config);
    stored_ += node.config.size();
    nodes_.push_back(std::move(node));
  }
  /// A node off the stack keeps its configuration (for the way back) and drops the rest.
  void release(Node& node) {
    std::vector<std::int32_t>().swap(node.order);
    std::vector<double>().swap(node.priority);
    std::deque<std::int32_t>().swap(node.tree);
  }

  const Grid& grid_;
  const std::vector<Located>& robots_;
  const std::vector<std::vector<std::int32_t>>& dist_;
  Pibt pibt_;
  std::mt19937_64 rng_;
  std::size_t max_stored_, max_successors_;
  std::size_t stored_ = 0, successors_ = 0;
  std::vector<Node> nodes_;
  std::vector<Constraint> constraints_;
  std::unordered_set<std::vector<std::int32_t>, Hash> seen_;

 public:
  bool out_of_memory_ = false;  ///< kNotFound because the memory or the successors allowed ran out (else: all searched)
  std::size_t successors() const { return successors_; }
};

/// The lattice's independent loops: edges - vertices + components (0: a forest, a perfect maze).
std::size_t loops(const Grid& grid) {
  std::size_t edges = 0, components = 0;
  for (const std::uint8_t m : grid.moves) edges += static_cast<std::size_t>(std::popcount(m));
  edges /= 2;
  std::vector<char> seen(grid.size(), 0);
  std::vector<std::int32_t> stack;
  for (std::size_t v0 = 0; v0 < grid.size(); ++v0) {
    if (seen[v0]) continue;
    ++components;
    seen[v0] = 1;
    stack.assign(1, static_cast<std::int32_t>(v0));
    while (!stack.empty()) {
      const std::int32_t x = stack.back();
      stack.pop_back();
      for (int d = 0; d < 4; ++d) {
        if (!(grid.moves[x] & (1u << d))) continue;
        const std::int32_t u = grid.step(x, d);
        if (!seen[u]) {
          seen[u] = 1;
          stack.push_back(u);
        }
      }
    }
  }
  return edges + components - std::min(edges + components, grid.size());
}

/// Fewer than one loop per four vertices: 0 on a perfect maze, 0.57-0.78 per vertex on the
/// benchmark's rooms, random grids and warehouses.
bool few_loops(std::size_t loops, std::size_t vertices) { return 4 * loops < vertices; }
bool few_loops(const Grid& grid) { return few_loops(loops(grid), grid.size()); }

/// MAPF-LNS2 (Li, Chen, Harabor, Stuckey, Koenig, "MAPF-LNS2: Fast repairing for multi-agent path
/// finding via large neighborhood search", AAAI 2022) on the lattice, for where LaCAM does not
/// finish (a perfect maze: every corridor one robot wide, robots meeting head on must back away
/// into a branch): every robot first gets the path with the fewest collisions against those
/// planned before it, then groups of robots around a collision are replanned so, and a group's
/// new paths are kept where the collisions do not grow, until none is left. A collision is a
/// break of PIBT's step rules (two robots at a vertex, a swap, following at right angles where
/// not allowed). Each search is safe-interval path planning with collisions counted, not
/// forbidden (in the spirit of LNS2's SIPPS): a vertex's time line splits into runs, free or
/// taken, and a robot waits within a run at no cost (a taken one costs a collision a step; one
/// with the make-way move's robot to keep clear of, kHeavy). Collisions are counted exactly on
/// the whole plan; the search's own count is a guide.
class LatticeRepair {
 public:
  LatticeRepair(const Grid& grid, const std::vector<Located>& robots, const std::vector<std::vector<std::int32_t>>& dist,
                bool side_following, bool corridors)
      : grid_(grid), robots_(robots), dist_(dist), side_following_(side_following), corridors_(corridors) {
    bound_stamp_.assign(grid_.size(), 0);
    bound_.assign(grid_.size(), 0);
    occupants_.resize(grid_.size());
    home_since_.assign(grid_.size(), kUnreached);
    goal_owner_.assign(grid_.size(), kNone);
    for (std::size_t i = 0; i < robots_.size(); ++i) goal_owner_[robots_[i].goal] = static_cast<std::int32_t>(i);
    paths_.resize(robots_.size());
    runs_.resize(grid_.size());
    runs_stamp_.assign(grid_.size(), 0);
  }

  /// The repair in steps: `begin` plans every robot (the first pass), then each `advance`
  /// replans one group of `group` robots, until no collision is left (`solved`), `iterations`
  /// neighbourhoods are spent, `stall` in a row lowered the collisions not at all, or the
  /// termination fires; `delayed`: the delayed robot's groups where stalled (on few loops);
  /// `forest_bound`: the search's bound of the collisions to come (the lattice a forest only).
  /// Deterministic for a seed.
  void begin(int iterations, int stall, std::size_t group, int growth, bool delayed, bool forest_bound, std::uint64_t seed,
             const Termination& termination) {
    iterations_left_ = iterations;
    delayed_ = delayed;
    tree_ = forest_bound;
    stall_ = stall;
    group_ = group;
    growth_ = growth;
    rng_.seed(seed);
    idle_ = 0;
    step_ = 0;
    // Where the lattice has few loops and the collisions stop dropping, the plan is stuck in
    // its order's local minimum (on a perfect maze: two robots meeting head on in a trunk
    // corridor, every pocket before it taken): planned again from scratch, in the other order,
    // or in this one with its ties drawn anew. (Not on open maps: with 1,000 robots there the
    // repair's progress comes in long idle stretches, and a new start lost it.)
    restart_after_ = corridors_ ? 64 : stall + 1;
    const std::vector<std::int32_t> order = planning_order(rng_, corridors_);
    for (std::int32_t r : order) {
      if (termination.should_stop() || outrun()) return;  // not planned: not solved
      plan(r, termination);
      put(r);
    }
    total_ = count_collisions(partners_, events_);
    first_collisions_ = collisions_ = total_;
    first_work_ = work_;
    planned_ = true;
  }

  /// One neighbourhood of the repair (after one that lowered the collisions not at all, a
  /// make-way move; or a new first pass where it stalled); false once it is over: no collision
  /// left, its neighbourhoods spent, stalled, or the termination fired.
  bool advance(const Termination& termination) {
    const auto n = static_cast<std::int32_t>(robots_.size());
    if (!planned_ || total_ == 0 || step_ >= iterations_left_ || idle_ >= stall_ || termination.should_stop() || outrun()) {
      return false;
    }
    ++step_;
    std::mt19937_64& rng = rng_;
    std::vector<std::vector<std::int32_t>>& partners = partners_;
    long& total = total_;
    int& idle = idle_;
    // (Where the groups grow: by the first size every `growth_` neighbourhoods in a row that
    // lowered the collisions not at all, up to four times it.)
    const std::size_t group =
        growth_ > 0 ? std::min<std::size_t>(group_ * (1 + static_cast<std::size_t>(idle / growth_)), 4 * group_) : group_;
    const int it = step_ - 1;
    if (idle > 0 && idle % restart_after_ == 0 && idle + restart_after_ <= stall_) {
      ++restarts_;
      for (std::int32_t r = 0; r < n; ++r) take_out(r);
      const std::vector<std::int32_t> order = planning_order(rng, restarts_ % 2 == 0 ? corridors_ : !corridors_);
      for (std::int32_t r : order) {
        if (termination.should_stop()) break;
        plan(r, termination);
        put(r);
      }
      total = count_collisions(partners, events_);
      collisions_ = total;
      ++idle;
      return total > 0;
    }
    ++iterations_;
    std::vector<std::int32_t> colliding;
    for (std::int32_t i = 0; i < n; ++i) {
      if (!partners[i].empty()) colliding.push_back(i);
    }
    if (idle % 2 == 1) {
      make_way(colliding, termination);
      return total > 0;
    }
    if (delayed_ && corridors_ && idle % 4 == 2) {
      delayed_group(colliding, group, termination);
      return total > 0;
    }
    // The group: a colliding robot at random, then robots it collides with (and theirs, by a
    // breadth-first walk over the collisions), then robots at random.
    std::vector<std::int32_t> members;
    std::vector<char> in(static_cast<std::size_t>(n), 0);
    auto take = [&](std::int32_t r) {
      if (!in[r] && members.size() < group) {
        in[r] = 1;
        members.push_back(r);
      }
    };
    take(colliding[rng() % colliding.size()]);
    for (std::size_t q = 0; q < members.size() && members.size() < group; ++q) {
      std::vector<std::int32_t> next = partners[members[q]];
      std::shuffle(next.begin(), next.end(), rng);
      for (std::int32_t k : next) take(k);
    }
    // Then, every other time, the robots near the first one's collision: breadth first from
    // its vertex up to kNearby steps, whoever rests there or passes from 4 kNearby steps
    // before until kNearby after (those who took the pockets where one of the pair could
    // have waited).
    if (it % 2 == 1 && hit_[members[0]].first >= 0) {
      const auto [when, where_hit] = hit_[members[0]];
      if (near_depth_.size() < grid_.size()) near_depth_.assign(grid_.size(), -1);
      near_depth_[where_hit] = 0;
      std::vector<std::int32_t> queue{where_hit};
      for (std::size_t q = 0; q < queue.size() && members.size() < group; ++q) {
        const std::int32_t x = queue[q];
        const std::int32_t resting = home_owner(x, when + kNearby);
        if (resting != kNone) take(resting);
        const auto& list = occupants_[x];
        for (auto e = std::lower_bound(list.begin(), list.end(), std::pair{when - 4 * kNearby, kNone});
             e != list.end() && e->first <= when + kNearby; ++e) {
          take(e->second);
        }
        if (near_depth_[x] == kNearby) continue;
        for (int d = 0; d < 4; ++d) {
          if (!(grid_.moves[x] & (1u << d))) continue;
          const std::int32_t u = grid_.step(x, d);
          if (near_depth_[u] < 0) {
            near_depth_[u] = near_depth_[x] + 1;
            queue.push_back(u);
          }
        }
      }
      for (const std::int32_t x : queue) near_depth_[x] = -1;
    }
    // Then the robots near a collision of one of them, in space and time: a random walk from
    // it (LNS2's way to fill a small group), taking whoever is there then.
    for (int walk = 0; walk < 4 && members.size() < group; ++walk) {
      const std::int32_t m = members[rng() % members.size()];
      if (hit_[m].first < 0) continue;
      auto [t, v] = hit_[m];
      for (int step = 0; step < 64 && members.size() < group; ++step) {
        const std::int32_t k = one_at(t, v);
        if (k != kNone) take(k);
        const int d = static_cast<int>(rng() % 5);
        if (d < 4 && (grid_.moves[v] & (1u << d))) v = grid_.step(v, d);
        t = std::max(0, t + ((rng() & 1) ? 1 : -1));
      }
    }
    while (members.size() < std::min<std::size_t>(group, static_cast<std::size_t>(n))) take(static_cast<std::int32_t>(rng() % n));
    Replanned group_paths = replan(members, rng, termination);
    settle(members, group_paths, group_paths.new_sum <= group_paths.old_sum);
    return total > 0;
  }

  /// Where the collisions stopped dropping on a lattice with few loops, every other group (after
  /// the make-way move): MAPF-LNS's agent-based neighbourhood (Li et al. 2021), the most delayed
  /// of a colliding robot and its partners, x, then the robots in the way of x's shortest way
  /// timed as if x were alone (there within a step of when x would pass), then x's partners;
  /// planned in that order, x first, and kept as any group is. The last collisions of a stalled
  /// maze plan are often a robot held up so long that it meets one resting at its goal, or
  /// passes a pocket after another took it; groups drawn around the collision never take the
  /// robots that held it up. (The tests' maze family, 100 robots, maps 1-24 x seeds 1-3: the
  /// longest repair 5.6 -> 1.5 s, the mean 0.70 -> 0.56 s.)
  void delayed_group(const std::vector<std::int32_t>& colliding, std::size_t group, const Termination& termination) {
    const std::int32_t first = colliding[rng_() % colliding.size()];
    auto delay = [&](std::int32_t r) { return static_cast<std::int32_t>(paths_[r].size()) - 1 - dist_[r][robots_[r].start]; };
    std::int32_t x = first;
    for (const std::int32_t k : partners_[first]) {
      if (delay(k) > delay(x)) x = k;
    }
    std::vector<std::int32_t> members{x};
    std::vector<char> in(robots_.size(), 0);
    in[x] = 1;
    std::vector<std::int32_t> blockers;
    const std::vector<std::int32_t> way = shortest_way(x);
    for (std::size_t i = 0; i < way.size(); ++i) {
      for (std::int32_t t = std::max<std::int32_t>(0, static_cast<std::int32_t>(i) - 1); t <= static_cast<std::int32_t>(i) + 1; ++t) {
        const std::int32_t k = one_at(t, way[i]);
        if (k != kNone && !in[k]) {
          in[k] = 1;
          blockers.push_back(k);
        }
      }
    }
    std::shuffle(blockers.begin(), blockers.end(), rng_);
    for (const std::int32_t k : partners_[x]) {
      if (!in[k]) blockers.push_back(k);
    }
    for (std::size_t q = 0; q < blockers.size() && members.size() < group; ++q) members.push_back(blockers[q]);
    Replanned out;
    for (const std::int32_t r : members) lift(r, out);
    replant_all(members, out, total_, events_, termination);
    settle(members, out, out.new_sum <= out.old_sum);
  }

  /// Where the collisions stopped dropping (on perfect mazes: two robots head on in a corridor,
  /// whose pockets others take when one would wait there): a colliding robot x and one it
  /// collides with, y; x planned anew with a collision with y counted as kHeavy with others, so
  /// that it keeps out of y's way at the others' cost; then the robots x's new path collides
  /// with (those in the pockets) planned anew around it; kept as any group is.
  void make_way(const std::vector<std::int32_t>& colliding, const Termination& termination) {
    std::mt19937_64& rng = rng_;
    const std::int32_t x = colliding[rng() % colliding.size()];
    const std::int32_t y = partners_[x][rng() % partners_[x].size()];
    std::vector<std::int32_t> members{x};
    Replanned out;
    lift(x, out);
    // Every other time y first waits at its start (1, 2, 4, ..., 32 steps in turn: the shortest
    // hold first) and is planned anew without x: where x must flee ahead of y from the start
    // (two robots side by side in a corridor, each to go through the other's start; one in a
    // corridor's pocket while the other waits), x cannot keep out of a y that leaves at once.
    const std::uint32_t move = make_ways_++;
    const bool held = (move & 1) != 0;
    if (held) {
      members.push_back(y);
      lift(y, out);
      hold_ = std::int32_t{1} << (move / 2 % 6);
      replant(y, out, termination);
      hold_ = 0;
    }
    weigh_heavy(y);
    replant(x, out, termination);
    weigh_heavy(kNone);
    std::vector<std::vector<std::int32_t>> trial;
    std::vector<long> trial_events;
    // (Where settle() below puts the earlier paths back, this leaves `hit_` as this trial's,
    // x replanned and the robots in its way not yet: the next groups are drawn around those
    // places. Keeping the plan's own instead changed 11 of the 72 maze runs of `maze_growth`,
    // 6 neighbourhoods more in all, the longest 21 -> 30: left so.)
    const long trial_collisions = count_collisions(trial, trial_events);
    std::vector<std::int32_t> blockers = trial[x];
    if (held) blockers.erase(std::remove(blockers.begin(), blockers.end(), y), blockers.end());
    std::shuffle(blockers.begin(), blockers.end(), rng);
    if (blockers.size() > 2 * group_) blockers.resize(2 * group_);
    for (const std::int32_t r : blockers) {
      members.push_back(r);
      lift(r, out);
    }
    replant_all(blockers, out, trial_collisions, trial_events, termination);
    settle(members, out, true);
  }

  /// No collision left (after `begin` and `advance`).
  bool solved() const { return planned_ && collisions_ == 0; }
  /// The work done so far: the searches' expansions and the collision counts' robot-steps / 32,
  /// a clock that does not depend on the machine or the threads (a portfolio's winner is the
  /// repair that finished with the least of it).
  std::uint64_t work() const { return work_; }
  /// The work of the first pass.
  std::uint64_t first_work() const { return first_work_; }
  /// A portfolio's bound: the least work of a repair that has finished (this one gives up once
  /// its work exceeds it: it cannot win), or nullptr.
  void race_against(const std::atomic<std::uint64_t>* finished) { finished_ = finished; }
  /// Groups that stop where they can no longer lower the collisions (Params::repair_cutoff).
  void cut_off_hopeless(bool on) { cutoff_ = on; }

  /// The order of the first pass (ties drawn by `rng`). `by_goals` (where the lattice has few
  /// loops): a robot whose goal lies on another's shortest way after that one, as far as these
  /// come without a cycle (a robot resting at its goal blocks those who pass it for ever; in a
  /// tree of corridors there is no way round), cycles broken where the fewest wait; among
  /// equals, and without `by_goals`, robots whose starts many ways pass first (they get out of
  /// the way) and those whose goals many pass last. (On perfect mazes with 100 robots the first
  /// pass then leaves 3-10 collisions instead of 57-98; on open maps the repair's sums came out
  /// 3-4% higher, so there it stays the second choice.)
  std::vector<std::int32_t> planning_order(std::mt19937_64& rng, bool by_goals) const {
    const auto n = static_cast<std::int32_t>(robots_.size());
    std::vector<std::int32_t> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::vector<std::int32_t>> ways(static_cast<std::size_t>(n));
    std::vector<std::int32_t> passing(grid_.size(), 0);
    for (std::int32_t r = 0; r < n; ++r) {
      ways[r] = shortest_way(r);
      for (const std::int32_t v : ways[r]) ++passing[v];
    }
    std::vector<std::int32_t> key(static_cast<std::size_t>(n));
    for (std::int32_t r = 0; r < n; ++r) key[r] = passing[robots_[r].goal] - passing[robots_[r].start];
    std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
    if (!by_goals) return order;
    // after[b]: the robots whose goals b's way passes; Kahn's order, by (robots still to come
    // before, rank in the order above).
    std::vector<std::int32_t> goal_of(grid_.size(), kNone);
    for (std::int32_t r = 0; r < n; ++r) goal_of[robots_[r].goal] = r;
    std::vector<std::vector<std::int32_t>> after(static_cast<std::size_t>(n));
    std::vector<std::int32_t> before(static_cast<std::size_t>(n), 0), rank(static_cast<std::size_t>(n));
    for (std::int32_t b = 0; b < n; ++b) {
      for (const std::int32_t v : ways[b]) {
        const std::int32_t a = goal_of[v];
        if (a != kNone && a != b) {
          after[b].push_back(a);
          ++before[a];
        }
      }
    }
    for (std::int32_t q = 0; q < n; ++q) rank[order[q]] = q;
    std::set<std::pair<std::int32_t, std::int32_t>> ready;  // (before, rank)
    for (std::int32_t r = 0; r < n; ++r) ready.insert({before[r], rank[r]});
    std::vector<std::int32_t> out;
    out.reserve(static_cast<std::size_t>(n));
    while (!ready.empty()) {
      const std::int32_t r = order[ready.begin()->second];
      ready.erase(ready.begin());
      out.push_back(r);
      before[r] = kNone;
      for (const std::int32_t a : after[r]) {
        if (before[a] == kNone) continue;
        ready.erase({before[a], rank[a]});
        ready.insert({--before[a], rank[a]});
      }
    }
    return out;
  }

  /// MAPF-LNS (Li, Chen, Harabor, Stuckey, Koenig, "Anytime multi-agent path finding via large
  /// neighborhood search", IJCAI 2021) on a plan without collisions (`paths`), with this
  /// class's search, which needs memory for the paths only (no time table: a perfect maze's
  /// ways are thousands of steps long). Groups of `group`: the most delayed robot not tried
  /// lately and the robots on its shortest way at the times it would pass, or, every other
  /// time, robots at random; kept where no collision comes back and the sum of arrival steps
  /// drops. Deterministic for a seed. (A time-expanded A* with a table of every vertex at
  /// every step did as well on room-400, 27,523 against 27,638 arrival steps from the
  /// repair's 28,755 in 10 s, and worse elsewhere: warehouse-400 54,403 against 53,756, a
  /// perfect maze with 100 robots 221,958, nothing kept, against 207,321.)
  void improve(std::vector<std::vector<std::int32_t>> paths, int iterations, int stall, std::size_t group, std::uint64_t seed,
               const Termination& termination) {
    const auto n = static_cast<std::int32_t>(robots_.size());
    for (std::int32_t r = 0; r < n; ++r) {
      if (!paths_[r].empty()) take_out(r);
    }
    paths_ = std::move(paths);
    for (std::int32_t r = 0; r < n; ++r) put(r);
    if (n < 2) return;
    std::mt19937_64 rng(seed);
    std::vector<int> tabu(static_cast<std::size_t>(n), -1000000);
    int idle = 0;
    for (int it = 0; it < iterations && idle < stall; ++it) {
      if (termination.should_stop()) return;
      std::vector<std::int32_t> members;
      std::vector<char> in(static_cast<std::size_t>(n), 0);
      auto take = [&](std::int32_t r) {
        if (r != kNone && !in[r] && members.size() < group) {
          in[r] = 1;
          members.push_back(r);
        }
      };
      if (it % 2 == 0) {
        std::int32_t worst = kNone;
        long best_delay = 0;
        for (std::int32_t i = 0; i < n; ++i) {
          const long delay = static_cast<long>(paths_[i].size()) - 1 - dist_[i][robots_[i].start];
          if (it - tabu[i] < std::min(n, 2 * static_cast<int>(group)) || delay <= best_delay) continue;
          best_delay = delay;
          worst = i;
        }
        if (worst == kNone) {
          ++idle;
          continue;
        }
        tabu[worst] = it;
        take(worst);
        const std::vector<std::int32_t> way = shortest_way(worst);
        for (std::size_t t = 0; t < way.size() && members.size() < group; ++t) take(one_at(static_cast<std::int32_t>(t), way[t]));
      }
      while (members.size() < std::min<std::size_t>(group, static_cast<std::size_t>(n))) take(static_cast<std::int32_t>(rng() % n));
      Replanned group_paths = replan(members, rng, termination, false);
      const long old_sum = group_paths.old_sum, new_sum = group_paths.new_sum;
      ++iterations_;
      std::vector<std::vector<std::int32_t>> partners;
      std::vector<long> events;
      if (new_sum < old_sum && count_collisions(partners, events) == 0) {
        idle = 0;
        ++kept_;
      } else {
        restore(members, group_paths.before);
        ++idle;
      }
    }
  }

  const std::vector<std::vector<std::int32_t>>& paths() const { return paths_; }
  std::size_t iterations() const { return iterations_; }
  std::size_t kept() const { return kept_; }
  std::size_t restarts() const { return restarts_; }
  long collisions() const { return collisions_; }
  long first_collisions() const { return first_collisions_; }

 private:
  /// Outrun: another repair of the portfolio finished with less work than this one has done
  /// (plus `extra`, the search's own so far).
  bool outrun(std::uint64_t extra = 0) const {
    return finished_ != nullptr && work_ + extra > finished_->load(std::memory_order_relaxed);
  }
  static constexpr std::int32_t kForever = std::numeric_limits<std::int32_t>::max() / 4;  // room to add to
  /// A run of a vertex's time line, [from, to] (to kForever: for good), free (cost 0) or taken:
  /// cost a step there, 1 (`kHeavy` where the robot there is `heavy_`).
  struct Run {
    std::int32_t from = 0, to = kForever;
    int cost = 0;
    std::int32_t node = kNone;  // the search's node in this run, if any (or an earlier search's: see plan())
  };
  /// A search node: a vertex's run, its arrival time and collisions, and the node before.
  struct Node {
    std::int32_t v, run, t, parent;
    int collisions;
  };

  /// Collisions with r weigh kHeavy in the searches from now on (kNone: none); the time lines
  /// built so far are then stale.
  void weigh_heavy(std::int32_t r) {
    heavy_ = r;
    ++runs_epoch_;
  }
  /// The robot resting at v (its goal) from time t on, if any.
  std::int32_t home_owner(std::int32_t v, std::int32_t t) const {
    const std::int32_t since = home_since_[v];
    return since != kUnreached && since <= t ? goal_owner_[v] : kNone;
  }
  /// One robot at v at time t, if any.
  std::int32_t one_at(std::int32_t t, std::int32_t v) const {
    const auto& list = occupants_[v];
    const auto it = std::lower_bound(list.begin(), list.end(), std::pair{t, kNone});
    if (it != list.end() && it->first == t) return it->second;
    return home_owner(v, t);
  }
  std::int32_t where(std::int32_t k, std::int32_t t) const {
    const std::vector<std::int32_t>& p = paths_[k];
    return static_cast<std::size_t>(t) < p.size() ? p[static_cast<std::size_t>(t)] : p.back();
  }
  bool may_follow(std::int32_t u, std::int32_t v, std::int32_t w) const {
    return side_following_ || grid_.direction(u, v) == grid_.direction(v, w);
  }
  void put(std::int32_t r) {
    const std::vector<std::int32_t>& p = paths_[r];
    for (std::size_t t = 0; t + 1 < p.size(); ++t) {
      auto& list = occupants_[p[t]];
      const std::pair<std::int32_t, std::int32_t> entry{static_cast<std::int32_t>(t), r};
      list.insert(std::upper_bound(list.begin(), list.end(), entry), entry);
      runs_stamp_[p[t]] = 0;
    }
    home_since_[robots_[r].goal] = static_cast<std::int32_t>(p.size() - 1);
    runs_stamp_[robots_[r].goal] = 0;
  }
  void take_out(std::int32_t r) {
    const std::vector<std::int32_t>& p = paths_[r];
    for (std::size_t t = 0; t + 1 < p.size(); ++t) {
      auto& list = occupants_[p[t]];
      const auto it = std::lower_bound(list.begin(), list.end(), std::pair{static_cast<std::int32_t>(t), r});
      if (it != list.end() && it->second == r) list.erase(it);
      runs_stamp_[p[t]] = 0;
    }
    home_since_[robots_[r].goal] = kUnreached;
    runs_stamp_[robots_[r].goal] = 0;
  }
  /// A group's paths before it was replanned, and the sums of its paths' lengths before and after.
  struct Replanned {
    std::vector<std::vector<std::int32_t>> before;
    long old_sum = 0, new_sum = 0;
    long at_least = 0;      // the collisions the group leaves, at least (see replant_all)
    bool hopeless = false;  // at_least above the plan's: stopped
  };
  /// Replans `members` one after another in random order, each against everyone else;
  /// `bounded`: in the repair, stopped where it cannot lower the collisions (see replant_all).
  Replanned replan(std::vector<std::int32_t>& members, std::mt19937_64& rng, const Termination& termination, bool bounded = true) {
    Replanned out;
    std::shuffle(members.begin(), members.end(), rng);
    for (std::int32_t r : members) lift(r, out);
    if (bounded) {
      replant_all(members, out, total_, events_, termination);
    } else {
      for (std::int32_t r : members) replant(r, out, termination);
    }
    return out;
  }
  /// Plans `rs` (lifted) anew one after another, each against everyone placed; stops where the
  /// collisions the group will leave can no longer come below the plan's (`total_`): at least
  /// `collisions` (the plan's with `rs` in it, `events`: each robot's in it) less those of `rs`,
  /// plus the collisions each replanned robot's search took (a lower bound of those its path
  /// has with the robots placed before it). settle() then puts the earlier paths back without
  /// counting, as it would have after counting: the same plans, less work. (A search stops as
  /// soon as every state it has left would exceed it, its open list being ordered by collisions
  /// first; one that would have run out of its expansions and fallen back to the shortest way
  /// stops so too: the only case where a plan may differ.)
  void replant_all(const std::vector<std::int32_t>& rs, Replanned& group, long collisions, const std::vector<long>& events,
                   const Termination& termination) {
    if (!cutoff_) {
      for (const std::int32_t r : rs) replant(r, group, termination);
      return;
    }
    group.at_least = collisions;
    for (const std::int32_t r : rs) group.at_least -= events[r];
    for (const std::int32_t r : rs) {
      replant(r, group, termination, total_ - group.at_least);
      if (group.hopeless) return;
      group.at_least += searched_collisions_;
      if (group.at_least > total_) {
        group.hopeless = true;
        return;
      }
    }
  }
  /// Takes r out to be planned anew, its path kept in `group` to be put back.
  void lift(std::int32_t r, Replanned& group) {
    group.before.push_back(paths_[r]);
    group.old_sum += static_cast<long>(paths_[r].size());
    take_out(r);
  }
  /// Plans r anew against everyone placed, and places it.
  void replant(std::int32_t r, Replanned& group, const Termination& termination, long ceiling = kNoCeiling) {
    if (!plan(r, termination, ceiling)) {
      group.hopeless = true;  // (r left out: settle() puts the earlier paths back)
      return;
    }
    put(r);
    group.new_sum += static_cast<long>(paths_[r].size());
  }
  /// Puts the group's earlier paths back.
  void restore(const std::vector<std::int32_t>& members, std::vector<std::vector<std::int32_t>>& before) {
    for (std::int32_t r : members) take_out(r);
    for (std::size_t q = 0; q < members.size(); ++q) {
      paths_[members[q]] = std::move(before[q]);
      put(members[q]);
    }
  }
  /// A replanned group's new paths kept where they leave fewer collisions (or as many, where
  /// `keep_equal`), else its earlier paths put back; idle counted where none went.
  void settle(const std::vector<std::int32_t>& members, Replanned& group, bool keep_equal) {
    if (group.hopeless) {
      ++idle_;
      restore(members, group.before);
      collisions_ = total_;
      return;
    }
    std::vector<std::vector<std::int32_t>> new_partners;
    std::vector<long> new_events;
    std::vector<std::pair<std::int32_t, std::int32_t>> hits_before = hit_;
    const long now = count_collisions(new_partners, new_events);
    idle_ = now < total_ ? 0 : idle_ + 1;
    if (now < total_ || (now == total_ && keep_equal)) {
      total_ = now;
      partners_ = std::move(new_partners);
      events_ = std::move(new_events);
    } else {
      hit_ = std::move(hits_before);
      restore(members, group.before);
    }
    collisions_ = total_;
  }
  /// Robot r's shortest way (down its distance field, the first direction on ties).
  std::vector<std::int32_t> shortest_way(std::int32_t r) const {
    const std::vector<std::int32_t>& h = dist_[r];
    std::vector<std::int32_t> p{robots_[r].start};
    for (std::int32_t v = robots_[r].start; v != robots_[r].goal;) {
      std::int32_t next = v;
      for (int d = 0; d < 4; ++d) {
        if (!(grid_.moves[v] & (1u << d))) continue;
        const std::int32_t u = grid_.step(v, d);
        if (h[u] < h[next]) next = u;
      }
      v = next;
      p.push_back(v);
    }
    return p;
  }
  /// The runs of v's time line against everyone placed (cached until somebody's path there, or
  /// heavy_, changes: between two searches of a group most of the maze stays as it was).
  std::vector<Run>& runs(std::int32_t v) {
    if (runs_stamp_[v] == runs_epoch_) return runs_[v];
    runs_stamp_[v] = runs_epoch_;
    std::vector<Run>& out = runs_[v];
    out.clear();
    const std::int32_t home = home_since_[v];
    std::int32_t t = 0;
    auto add = [&](std::int32_t from, std::int32_t to, int cost) {
      if (from > to) return;
      if (!out.empty() && out.back().to >= from) {
        // Two robots there at one time (the step `from`, the last run's last): the dearer counts.
        if (out.back().cost >= cost) return;
        if (out.back().from == from) {
          out.pop_back();
        } else {
          out.back().to = from - 1;
        }
      }
      if (!out.empty() && out.back().cost == cost && out.back().to + 1 >= from) {
        out.back().to = std::max(out.back().to, to);
      } else {
        out.push_back({from, to, cost, kNone});
      }
    };
    for (const auto& [when, who] : occupants_[v]) {
      if (home != kUnreached && when >= home) break;
      add(t, when - 1, 0);
      add(when, when, who == heavy_ ? kHeavy : 1);
      t = when + 1;
    }
    if (home != kUnreached) {
      add(t, home - 1, 0);
      add(std::max(t, home), kForever, heavy_ != kNone && goal_owner_[v] == heavy_ ? kHeavy : 1);
    } else {
      add(t, kForever, 0);
    }
    return out;
  }
  /// On a forest (a perfect maze), the latest t + h[v] at which a robot at v (h: its distance
  /// field, goal its goal) can still pass every vertex w on its one way to the goal before the
  /// robot resting at w arrives there (min over those w after v of home_since(w) + h[w]); a
  /// robot at v at a later t meets one of them: at least one collision more (cached for one
  /// search: `stamp_`).
  std::int32_t latest(std::int32_t v, const std::vector<std::int32_t>& h, std::int32_t goal) {
    chain_.clear();
    std::int32_t x = v;
    while (x != goal && bound_stamp_[x] != stamp_) {
      chain_.push_back(x);
      std::int32_t next = x;
      for (int d = 0; d < 4; ++d) {
        if ((grid_.moves[x] & (1u << d)) && h[grid_.step(x, d)] < h[next]) next = grid_.step(x, d);
      }
      if (next == x) break;  // (not reached from the goal: no bound)
      x = next;
    }
    std::int32_t above = x == goal || bound_stamp_[x] != stamp_ ? kForever : bound_[x];
    if (x == goal) {
      bound_stamp_[x] = stamp_;
      bound_[x] = kForever;
    }
    for (auto k = chain_.size(); k-- > 0;) {
      const std::int32_t w = chain_[k];
      // x: the vertex after w on the way (its bound `above` known); x == w only at the end of
      // a walk that found no way on (no bound there).
      if (x != w) {
        const std::int32_t home = home_since_[x];
        if (home != kUnreached && x != goal) above = std::min(above, home + h[x]);
      }
      bound_stamp_[w] = stamp_;
      bound_[w] = above;
      x = w;
    }
    return bound_stamp_[v] == stamp_ ? bound_[v] : kForever;
  }
  /// Swaps and following at right angles of a step from v (at t) to u (at t + 1).
  int edge_collisions(std::int32_t i, std::int32_t v, std::int32_t u, std::int32_t t) const {
    int c = 0;
    const std::int32_t k = one_at(t, u);
    if (k != kNone && k != i) {
      const std::int32_t w = where(k, t + 1);
      if (w == v || (w != u && !may_follow(v, u, w))) c += k == heavy_ ? kHeavy : 1;
    }
    const std::int32_t m = one_at(t + 1, v);
    if (m != kNone && m != i) {
      const std::int32_t x = where(m, t);
      if (x != u && x != v && !may_follow(x, v, u)) c += m == heavy_ ? kHeavy : 1;
    }
    return c;
  }
  /// Robot r's path with the fewest collisions against everyone placed and, among those, the
  /// earliest arrival (one label per run: a guide, not an exact optimum), arriving by
  /// `t_max`; else r's shortest way regardless. False, r's path left as it was, where every
  /// path left to it would have more collisions than `ceiling` (see replant_all).
  bool plan(std::int32_t r, const Termination& termination, long ceiling = kNoCeiling) {
    ++stamp_;
    const std::int32_t start = robots_[r].start, goal = robots_[r].goal;
    const std::vector<std::int32_t>& h = dist_[r];
    // Collisions at the goal after an arrival: the taken steps after it.
    const std::vector<Run>& at_goal = runs(goal);
    // Arrivals by t_max: room for detours, and to arrive after the last robot that passes the goal.
    const std::int32_t last_passing = at_goal.size() >= 2 ? at_goal[at_goal.size() - 2].to : 0;
    const std::int32_t t_max = 4 * h[start] + 256 + last_passing;
    auto rest_after = [&](std::int32_t t) {
      int c = 0;
      for (const Run& q : at_goal) {
        if (q.cost > 0 && q.to > t) c += q.cost * (q.to - std::max(q.from, t + 1) + 1);
      }
      return c;
    };
    std::vector<Node>& nodes = nodes_;
    nodes.clear();
    // Collisions first (on a forest, plus one where one more is certain: latest()), then
    // f = t + h (both in one key), later arrivals first among equals.
    // Where the way is 256 steps or longer, f is rounded up to a quantum of h / 128 steps and
    // taken no sooner than the step after the last robot passes the goal (an arrival before it
    // costs a collision), and among equals the node nearest the goal comes first: a robot that
    // must wait long (on a perfect maze, for dozens to pass its goal) then heads for the goal
    // within a quantum instead of expanding every node a step earlier (on perfect mazes with
    // 100 robots half the expansions), for at most a quantum of arrival steps.
    // Items as one 128-bit number ordered as (key, tie-break, node) would be (node: or -1 - node,
    // an arrival): one comparison instead of three (the queue took a fifth of the search).
    using Item = unsigned __int128;
    auto item = [](std::int64_t key, std::int32_t tie, std::int32_t node) {
      const auto hi = static_cast<std::uint64_t>(key) ^ (std::uint64_t{1} << 63);
      const std::uint64_t lo = (std::uint64_t{static_cast<std::uint32_t>(tie) ^ 0x80000000u} << 32) |
                               (static_cast<std::uint32_t>(node) ^ 0x80000000u);
      return (static_cast<Item>(hi) << 64) | lo;
    };
    constexpr std::int64_t W = std::int64_t{1} << 32;
    const std::int64_t quantum = std::max<std::int32_t>(1, h[start] / 128);
    const bool long_way = quantum > 1;
    const std::int64_t earliest = long_way ? last_passing + 1 : 0;
    auto rounded = [&](std::int64_t f) { return (f + quantum - 1) / quantum * quantum; };
    OpenList& open = open_;
    open.clear();
    auto push = [&](std::vector<Run>& at, std::int32_t v, std::int32_t q, std::int32_t t, int c, std::int32_t parent) {
      std::int32_t& slot = at[static_cast<std::size_t>(q)].node;
      // (A node of an earlier search left in the run's slot is none: not one of this search at
      // this run. One of this search there is the run's latest: each new one took the slot.)
      if (slot != kNone && static_cast<std::size_t>(slot) < nodes.size() && nodes[slot].v == v && nodes[slot].run == q &&
          std::tie(nodes[slot].collisions, nodes[slot].t) <= std::tie(c, t)) {
        return;
      }
      slot = static_cast<std::int32_t>(nodes.size());  // (a new node where bettered: the old one's children keep theirs)
      nodes.push_back({v, q, t, parent, c});
      const int ahead = tree_ && t + h[v] > latest(v, h, goal) ? 1 : 0;  // (a lower bound of the collisions still to come)
      open.push(item(W * (c + ahead) + rounded(std::max<std::int64_t>(t + h[v], earliest)), long_way ? h[v] : -t, slot));
    };
    {
      // At the start until `hold_` (0 unless a make-way move holds r there): the taken steps
      // until then count.
      std::vector<Run>& here = runs(start);
      std::int32_t q = 0;
      int c = 0;
      for (; here[q].to < hold_; ++q) c += here[q].cost * (here[q].to - std::max(here[q].from, 0) + 1);
      c += here[q].cost * (hold_ - std::max(here[q].from, 0) + 1);
      push(here, start, q, hold_, c, kNone);
    }
    std::int32_t done = kNone;
    std::size_t expansions = 0;
    while (!open.empty()) {
      if ((++expansions & 255) == 0 && (termination.should_stop() || outrun(expansions))) break;
      if (expansions > kMaxExpansions) break;
      const auto id = static_cast<std::int32_t>(static_cast<std::uint32_t>(open.top()) ^ 0x80000000u);
      // The collisions (with those still to come, known) of every path left: above `ceiling`, stop.
      if (static_cast<long>((static_cast<std::uint64_t>(open.top() >> 64) ^ (std::uint64_t{1} << 63)) >> 32) > ceiling) {
        work_ += expansions;
        return false;
      }
      open.pop();
      if (id < 0) {
        done = -1 - id;
        break;
      }
      const Node node = nodes[id];
      const int c = node.collisions;
      const std::vector<Run>& here = runs(node.v);  // (runs(u) below leaves v's in place)
      const Run run = here[static_cast<std::size_t>(node.run)];
      if (run.node != id) continue;  // bettered since
      // Arriving at the goal and staying: the collisions of the taken steps after.
      if (node.v == goal) open.push(item(W * (c + rest_after(node.t)) + rounded(node.t), long_way ? -1 : -node.t, -1 - id));
      for (int d = 0; d < 4; ++d) {
        if (!(grid_.moves[node.v] & (1u << d))) continue;
        const std::int32_t u = grid_.step(node.v, d);
        std::vector<Run>& next = runs(u);
        // The runs of u from the one at node.t + 1 on (they are ordered, and end one before the next).
        const auto first = std::partition_point(next.begin(), next.end(), [&](const Run& q) { return q.to < node.t + 1; });
        for (auto q = static_cast<std::int32_t>(first - next.begin()); q < static_cast<std::int32_t>(next.size()); ++q) {
          const Run& target = next[q];
          if (target.from > run.to + 1 || target.from > t_max) break;
          // The earliest departure into the run, and the first without a swap or following
          // (a few steps on at most).
          std::int32_t depart = std::max(node.t, target.from - 1);
          const std::int32_t last = std::min(run.to, target.to - 1);
          if (depart > last || depart + 1 + h[u] > t_max) continue;
          // Nobody at u as r leaves v and nobody at v as r reaches u (both runs free): no swap
          // and no following, known without looking the robots up.
          const int u_then = depart >= target.from ? target.cost : next[q - 1].cost;
          const int v_then = depart + 1 <= run.to ? run.cost : here[node.run + 1].cost;
          int edge = u_then == 0 && v_then == 0 ? 0 : edge_collisions(r, node.v, u, depart);
          for (int tries = 0; edge > 0 && tries < 8 && depart < last; ++tries) {
            const int later = edge_collisions(r, node.v, u, depart + 1);
            ++depart;
            edge = later;
          }
          push(next, u, q, depart + 1, c + run.cost * (depart - node.t) + edge + target.cost, id);
        }
      }
    }
    work_ += expansions;
    // (Collisions with `heavy_` weigh kHeavy: no count.)
    searched_collisions_ = done == kNone || heavy_ != kNone ? 0 : nodes[done].collisions + rest_after(nodes[done].t);
    std::vector<std::int32_t>& p = paths_[r];
    if (done == kNone) {
      p = shortest_way(r);  // regardless of the others
      return true;
    }
    // Back along the parents: each node's vertex from its arrival until the next departure.
    std::vector<std::int32_t> chain;
    for (std::int32_t k = done; k != kNone; k = nodes[k].parent) chain.push_back(k);
    std::reverse(chain.begin(), chain.end());
    p.assign(static_cast<std::size_t>(nodes[chain[0]].t), start);  // (held there until then)
    for (std::size_t q = 0; q < chain.size(); ++q) {
      const Node& node = nodes[chain[q]];
      const std::int32_t until = q + 1 < chain.size() ? nodes[chain[q + 1]].t - 1 : node.t;
      for (std::int32_t t = node.t; t <= until; ++t) p.push_back(node.v);
    }
    return true;
  }

  /// The collisions of the whole plan, exactly (each pair's each step once), and each robot's
  /// partners in them.
  long count_collisions(std::vector<std::vector<std::int32_t>>& partners, std::vector<long>& events) {
    const std::size_t n = robots_.size();
    partners.assign(n, {});
    events.assign(n, 0);
    std::size_t longest = 0;
    for (const auto& p : paths_) longest = std::max(longest, p.size());
    work_ += longest * n / 32;
    if (head_.size() < grid_.size()) head_.assign(grid_.size(), kNone);
    next_.assign(n, kNone);
    hit_.assign(n, {-1, kNone});
    long total = 0;
    // The robots' vertices, time major, a tile of kTile steps at a time (read robot by robot,
    // each path's stretch in a row): the scans below read each step's row in order instead of
    // a hundred paths a step apart (the count's time went mostly to those reads).
    constexpr std::size_t kTile = 64;
    tile_.resize((kTile + 1) * n);
    const std::int32_t* at_t = nullptr;   // the robots' vertices at t
    const std::int32_t* at_t1 = nullptr;  // and at t + 1
    auto note = [&](std::int32_t a, std::int32_t b, std::int32_t t) {
      ++total;
      ++events[a];
      ++events[b];
      hit_[a] = hit_[b] = {t, at_t1[a]};
      if (std::find(partners[a].begin(), partners[a].end(), b) == partners[a].end()) {
        partners[a].push_back(b);
        partners[b].push_back(a);
      }
    };
    std::vector<std::int32_t> touched;
    // The robots by vertex (`at`: each robot's), as lists from head_ through next_, the vertices
    // in `touched`; and each pair sharing a vertex noted.
    auto bucket = [&](const std::int32_t* at) {
      touched.clear();
      for (std::size_t k = 0; k < n; ++k) {
        const std::int32_t v = at[k];
        if (head_[v] == kNone) touched.push_back(v);
        next_[k] = head_[v];
        head_[v] = static_cast<std::int32_t>(k);
      }
    };
    auto note_shared = [&](std::int32_t t) {
      for (std::int32_t v : touched) {
        for (std::int32_t a = head_[v]; a != kNone; a = next_[a]) {
          for (std::int32_t b = next_[a]; b != kNone; b = next_[b]) note(a, b, t);
        }
      }
    };
    for (std::size_t t0 = 0; t0 + 1 < longest; t0 += kTile) {
      const std::size_t t1 = std::min(t0 + kTile, longest - 1);  // steps t0 .. t1 - 1: vertices t0 .. t1
      for (std::size_t k = 0; k < n; ++k) {
        const std::vector<std::int32_t>& p = paths_[k];
        for (std::size_t t = t0; t <= t1; ++t) tile_[(t - t0) * n + k] = t < p.size() ? p[t] : p.back();
      }
      for (std::size_t step = t0; step < t1; ++step) {
        const auto t = static_cast<std::int32_t>(step);
        at_t = &tile_[(step - t0) * n];
        at_t1 = at_t + n;
        bucket(at_t);  // robots by vertex at t
        if (t == 0) note_shared(t);
        // Each robot entering a vertex at t + 1 against those there at t: swaps, following.
        for (std::size_t j = 0; j < n; ++j) {
          const auto jj = static_cast<std::int32_t>(j);
          const std::int32_t from = at_t[j], to = at_t1[j];
          if (from == to) continue;
          for (std::int32_t k = head_[to]; k != kNone; k = next_[k]) {
            if (k == jj) continue;
            const std::int32_t w = at_t1[k];
            if (w == from) {
              if (jj < k) note(jj, k, t);  // a swap, seen from both sides
            } else if (w != to && !may_follow(from, to, w)) {
              note(jj, k, t);
            }
          }
        }
        for (std::int32_t v : touched) head_[v] = kNone;
        bucket(at_t1);  // robots by vertex at t + 1: two at one vertex
        note_shared(t);
        for (std::int32_t v : touched) head_[v] = kNone;
      }
    }
    return total;
  }

  /// The search's open list: a 4-ary heap (its pops, sifting down through 16-byte items, took a
  /// quarter of the search as a binary heap), kept between searches for its memory.
  using OpenList = boost::heap::d_ary_heap<unsigned __int128, boost::heap::arity<4>, boost::heap::compare<std::greater<unsigned __int128>>>;
  OpenList open_;
  static constexpr std::size_t kMaxExpansions = 200'000;
  static constexpr long kNoCeiling = std::numeric_limits<long>::max();
  static constexpr int kHeavy = 1024;  // a collision with `heavy_`, in collisions with others
  static constexpr std::int32_t kNearby = 16;  // the nearby neighbourhood's reach, steps
  const Grid& grid_;
  const std::vector<Located>& robots_;
  const std::vector<std::vector<std::int32_t>>& dist_;
  bool side_following_;
  std::vector<std::vector<std::int32_t>> paths_;
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> occupants_;  // per vertex: (t, robot) before the robots' paths end, by t
  std::vector<std::int32_t> home_since_;  // per goal vertex: from when its robot rests there
  std::vector<std::int32_t> goal_owner_;  // per vertex: the robot whose goal it is
  std::vector<std::vector<Run>> runs_;
  std::vector<std::uint32_t> runs_stamp_;  // per vertex: runs_epoch_ where runs_ holds its time line
  std::uint32_t runs_epoch_ = 1;  // (new with each change of heavy_)
  std::vector<Node> nodes_;
  std::vector<std::int32_t> head_, next_, tile_;
  std::vector<std::int32_t> near_depth_;  // per vertex: steps from the collision (the nearby neighbourhood)
  std::vector<std::pair<std::int32_t, std::int32_t>> hit_;  // per robot: (t, vertex) of one of its collisions, or t -1
  std::vector<long> events_;  // per robot: its collisions in the plan (each pair's each step once)
  long searched_collisions_ = 0;  // the last search's collisions (0 where it found none, or weighed heavy_'s)
  std::uint32_t stamp_ = 0;
  std::int32_t hold_ = 0;  // steps the robot `plan` plans waits at its start first (make-way moves)
  std::uint32_t make_ways_ = 0;  // make-way moves so far (every other one holds)
  std::int32_t heavy_ = kNone;  // the robot whose collisions count kHeavy in `plan` (make-way moves), or none
  bool delayed_ = false;  // the delayed robot's groups where stalled (Params::maze_delayed)
  bool tree_ = false;  // a forest: collisions still to come bounded below (see latest())
  std::vector<std::uint32_t> bound_stamp_;
  std::vector<std::int32_t> bound_, chain_;  // per vertex: latest(), for one search; latest()'s walk
  bool corridors_;  // few loops (`few_loops`): the first pass in the goals' order, new first passes where it stalls
  std::size_t iterations_ = 0, kept_ = 0, restarts_ = 0;
  long collisions_ = 0, first_collisions_ = 0;
  std::uint64_t work_ = 0, first_work_ = 0;  // see work()
  const std::atomic<std::uint64_t>* finished_ = nullptr;  // see race_against()
  // The repair's state between `begin` and `advance`.
  std::mt19937_64 rng_;
  std::vector<std::vector<std::int32_t>> partners_;
  long total_ = 0;
  int idle_ = 0, step_ = 0, iterations_left_ = 0, stall_ = 1, restart_after_ = 1;
  std::size_t group_ = 1;
  int growth_ = 0;  // idle neighbourhoods per growth of the groups (0: they stay `group_`)
  bool planned_ = false;  // the first pass done
  bool cutoff_ = true;  // see replant_all()
};

}  // namespace

namespace {

/// The lattice every start and goal of `scenario` lies on, with its vertices and steps (see
/// `plan_pibt`); nullopt where there is none (or the termination fired), `result` then saying
/// why; else `result.vertices` and `result.spacing` filled.
struct Built {
  Grid grid;
  double h = 0, r_max = 0, v_min = 0;
  Vec2 origin;
};
std::optional<Built> build_lattice(const Scenario& scenario, const Params& params, const Termination& termination, Result& result) {
  const std::vector<Robot>& robots = scenario.robots;
  const std::size_t n = robots.size();
  auto not_applicable = [&](std::string why) -> std::optional<Built> {
    result.outcome = Outcome::kNotApplicable;
    result.why = std::move(why);
    return std::nullopt;
  };
  if (n == 0) return not_applicable("no robots");
  double r_max = 0, v_min = std::numeric_limits<double>::infinity();
  for (const Robot& r : robots) {
    if (r.path) return not_applicable("a robot has a given path");
    if (r.max_accel && *r.max_accel > 0) return not_applicable("a robot has an acceleration limit");
    r_max = std::max(r_max, r.radius);
    v_min = std::min(v_min, r.max_speed);
  }
  // The lattice: through robot 0's start, its spacing the largest that every start and goal
  // lies on (a common divisor of their offsets) and, where that is still wider than the robots,
  // that the obstacles' corners fit too (on a map of cells, the cell: two robots alone in a
  // corridor would else see a lattice of two vertices).
  const Box& bounds = scenario.workspace.bounds;
  const double extent = std::max({bounds.max.x - bounds.min.x, bounds.max.y - bounds.min.y, 1e-300});
  const double tol = 1e-9 * extent;
  const Vec2 origin = robots[0].start;
  auto fold = [&](double h, double offset) { return offset <= tol ? h : h == 0 ? offset : common_divisor(h, offset, 1e3 * tol); };
  double h = 0;
  for (const Robot& r : robots) {
    for (const Vec2 p : {r.start, r.goal}) h = fold(fold(h, std::abs(p.x - origin.x)), std::abs(p.y - origin.y));
  }
  if (!(h > 0)) return not_applicable("every start and goal is one point");
  double with_corners = h;
  std::optional<Vec2> corner0;
  for (const Shape& shape : scenario.workspace.obstacles) {
    if (std::holds_alternative<CircleShape>(shape)) continue;
    for (const Vec2 q : shape_ring(shape, 8)) {
      if (!corner0) corner0 = q;
      with_corners = fold(fold(with_corners, std::abs(q.x - corner0->x)), std::abs(q.y - corner0->y));
    }
  }
  if (with_corners > 2 * r_max * (1 + 1e-6)) h = with_corners;
  // The divisor's rounding undone: the largest offset a whole number of spacings.
  double largest = 0;
  for (const Robot& r : robots) {
    for (const Vec2 p : {r.start, r.goal}) largest = std::max({largest, std::abs(p.x - origin.x), std::abs(p.y - origin.y)});
  }
  if (largest > 0 && std::round(largest / h) >= 1) h = largest / std::round(largest / h);
  // Starts and goals on the lattice within a tenth of the verifier's slack (1e-8 of the extent):
  // the trajectories begin and end exactly there, the others pass the lattice's points.
  for (const Robot& r : robots) {
    for (const Vec2 p : {r.start, r.goal}) {
      for (const double offset : {p.x - origin.x, p.y - origin.y}) {
        if (std::abs(offset - std::round(offset / h) * h) > tol) return not_applicable("the starts and goals lie on no lattice");
      }
    }
  }
  if (!(h > 2 * r_max * (1 + 1e-6))) {
    return not_applicable(fmt::format("the lattice of the starts and goals (spacing {:g}) is no wider than the largest robot ({:g})", h, 2 * r_max));
  }
  Built built;
  Grid& grid = built.grid;
  grid.origin = origin;
  grid.h = h;
  const double lo_i = std::ceil((bounds.min.x - origin.x) / h - 1e-9), hi_i = std::floor((bounds.max.x - origin.x) / h + 1e-9);
  const double lo_j = std::ceil((bounds.min.y - origin.y) / h - 1e-9), hi_j = std::floor((bounds.max.y - origin.y) / h + 1e-9);
  if (!(hi_i >= lo_i && hi_j >= lo_j) || (hi_i - lo_i + 1) * (hi_j - lo_j + 1) > static_cast<double>(params.max_vertices)) {
    return not_applicable("the lattice has too many vertices");
  }
  grid.i0 = static_cast<std::int64_t>(lo_i);
  grid.j0 = static_cast<std::int64_t>(lo_j);
  grid.nx = static_cast<std::int64_t>(hi_i - lo_i) + 1;
  grid.ny = static_cast<std::int64_t>(hi_j - lo_j) + 1;
  grid.index.assign(static_cast<std::size_t>(grid.nx * grid.ny), kNone);
  const ExactObstacles obstacles(scenario.workspace);
  // Clearance for the largest robot (a point robot: a disc a hair wide).
  const double clearance = std::max(r_max, 1e-9 * h);
  auto at = [&](std::int64_t c) {
    return Vec2{origin.x + static_cast<double>(grid.i0 + c % grid.nx) * h, origin.y + static_cast<double>(grid.j0 + c / grid.nx) * h};
  };
  for (std::int64_t c = 0; c < grid.nx * grid.ny; ++c) {
    if ((c & 1023) == 0 && termination.should_stop()) {
      result.outcome = Outcome::kTimeout;
      return std::nullopt;
    }
    const Vec2 p = at(c);
    if (obstacles.disc_clear(p, p, clearance, 0.0)) {
      grid.index[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(grid.cell.size());
      grid.cell.push_back(c);
    }
  }
  grid.moves.assign(grid.size(), 0);
  for (std::size_t v = 0; v < grid.size(); ++v) {
    const std::int64_t c = grid.cell[v];
    const std::int64_t i = c % grid.nx, j = c / grid.nx;
    for (int d = 0; d < 4; ++d) {
      const std::int64_t ii = i + Grid::kDx[d], jj = j + Grid::kDy[d];
      if (ii < 0 || jj < 0 || ii >= grid.nx || jj >= grid.ny) continue;
      const std::int64_t cc = ii + jj * grid.nx;
      if (grid.index[static_cast<std::size_t>(cc)] == kNone) continue;
      if (obstacles.disc_clear(at(c), at(cc), clearance, 0.0)) grid.moves[v] |= static_cast<std::uint8_t>(1u << d);
    }
  }
  result.vertices = grid.size();
  result.spacing = h;
  built.h = h;
  built.r_max = r_max;
  built.v_min = v_min;
  built.origin = origin;
  return built;
}

}  // namespace

Survey survey(const Scenario& scenario, const Params& params, const Termination& termination) {
  Survey out;
  Result result;
  const std::optional<Built> built = build_lattice(scenario, params, termination, result);
  if (!built) {
    out.why = result.outcome == Outcome::kTimeout ? "the time limit ran out while the lattice was built" : result.why;
    return out;
  }
  out.applicable = true;
  out.few_loops = few_loops(built->grid);
  const Grid& g = built->grid;
  out.walled_maze = out.few_loops && 4 * (g.nx - 1) * (g.ny - 1) >= g.nx * g.ny;
  out.vertices = built->grid.size();
  return out;
}

Result plan_pibt(const Scenario& scenario, const Params& params, const Termination& given) {
  for (const double share : {params.share, params.maze_share}) {
    if (!(share > 0 && share <= 1)) throw std::invalid_argument("lattice::Params: share and maze_share must be in (0, 1]");
  }
  if (params.neighbourhood < 1 || params.maze_neighbourhood < 1) {
    throw std::invalid_argument("lattice::Params: neighbourhood and maze_neighbourhood must be >= 1");
  }
  if (params.maze_portfolio < 1 || params.maze_portfolio > 64) throw std::invalid_argument("lattice::Params: maze_portfolio must be in [1, 64]");
  if (params.maze_growth < 0) throw std::invalid_argument("lattice::Params: maze_growth must be >= 0");
  // The lattice is built within the larger share (which one applies is known only then).
  const auto t_start = std::chrono::steady_clock::now();
  const double seconds_left = given.remaining_seconds();
  Termination termination = given.within(std::max(params.share, params.maze_share) * seconds_left);
  Result result;
  const std::vector<Robot>& robots = scenario.robots;
  const std::size_t n = robots.size();
  auto not_applicable = [&](std::string why) {
    result.outcome = Outcome::kNotApplicable;
    result.why = std::move(why);
    return result;
  };
  std::optional<Built> built = build_lattice(scenario, params, termination, result);
  if (!built) return result;
  const Grid& grid = built->grid;
  const double h = built->h, v_min = built->v_min, r_max = built->r_max;
  const Vec2 origin = built->origin;
  const std::size_t grid_loops = loops(grid);
  const bool maze = few_loops(grid_loops, grid.size());
  termination = given.within((maze ? params.maze_share : params.share) * seconds_left -
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
  if (static_cast<double>(n) * static_cast<double>(grid.size()) > static_cast<double>(params.max_table)) {
    return not_applicable("the distance tables would be too large");
  }
  std::vector<Located> located(n);
  auto vertex_of = [&](Vec2 p) {
    const std::int64_t i = std::llround((p.x - origin.x) / h) - grid.i0, j = std::llround((p.y - origin.y) / h) - grid.j0;
    if (i < 0 || j < 0 || i >= grid.nx || j >= grid.ny) return kNone;
    return grid.index[static_cast<std::size_t>(i + j * grid.nx)];
  };
  std::vector<std::int32_t> goal_owner(grid.size(), kNone), start_owner(grid.size(), kNone);
  for (std::size_t k = 0; k < n; ++k) {
    located[k] = {vertex_of(robots[k].start), vertex_of(robots[k].goal)};
    if (located[k].start == kNone || located[k].goal == kNone) return not_applicable(fmt::format("{}'s start or goal is not clear for the largest robot", robots[k].name));
    if (start_owner[located[k].start] != kNone || goal_owner[located[k].goal] != kNone) return not_applicable("two robots share a start or a goal");
    start_owner[located[k].start] = goal_owner[located[k].goal] = static_cast<std::int32_t>(k);
  }
  // Distances to each goal, in steps (breadth-first).
  std::vector<std::vector<std::int32_t>> dist(n);
  std::int32_t longest = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (termination.should_stop()) {
      result.outcome = Outcome::kTimeout;
      return result;
    }
    std::vector<std::int32_t>& d = dist[k];
    d.assign(grid.size(), kUnreached);
    std::vector<std::int32_t> queue{located[k].goal};
    d[located[k].goal] = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::int32_t u = queue[q];
      for (int dir = 0; dir < 4; ++dir) {
        if (!(grid.moves[u] & (1u << dir))) continue;
        const std::int32_t w = grid.step(u, dir);
        if (d[w] != kUnreached) continue;
        d[w] = d[u] + 1;
        queue.push_back(w);
      }
    }
    if (d[located[k].start] == kUnreached) return not_applicable(fmt::format("the lattice joins no way from {}'s start to its goal", robots[k].name));
    longest = std::max(longest, d[located[k].start]);
  }
  // Side following (a robot entering the vertex another leaves at right angles) keeps discs
  // apart only when the diameters fit within h / sqrt(2).
  result.side_following = 2 * r_max < h / std::sqrt(2.0) * (1 - 1e-6);
  std::vector<std::vector<std::int32_t>> paths;
  if (params.start_from) {
    // A plan of an earlier run on this lattice, to improve: checked to be one (each robot from
    // its start to its goal, a step or a wait at a time).
    paths = *params.start_from;
    bool fits = paths.size() == n;
    for (std::size_t k = 0; fits && k < n; ++k) {
      const auto& p = paths[k];
      fits = !p.empty() && p.front() == located[k].start && p.back() == located[k].goal;
      for (std::size_t t = 0; fits && t < p.size(); ++t) fits = p[t] >= 0 && static_cast<std::size_t>(p[t]) < grid.size();
      for (std::size_t t = 1; fits && t < p.size(); ++t) {
        const int d = grid.direction(p[t - 1], p[t]);  // (3 for any vertex not next to it: checked by the step)
        fits = p[t] == p[t - 1] || ((grid.moves[p[t - 1]] & (1u << d)) && grid.step(p[t - 1], d) == p[t]);
      }
    }
    if (!fits) throw std::invalid_argument("lattice::plan_pibt: start_from is not a plan of this scenario's lattice");
  } else {
    // The repair, its figures in `result`: its paths where it leaves no collision.
    auto repair = [&]() -> std::optional<std::vector<std::vector<std::int32_t>>> {
      // On lattices with few loops, a portfolio: independent repairs with their own seeds race
      // side by side on the cores, and the one that leaves no collision with the least work
      // (`LatticeRepair::work`, the lowest-numbered among equals) is kept; a repair gives up
      // once its work exceeds that of one finished (it cannot win). The winner does not depend
      // on the thread count or the machine's speed, only where the termination fires. (On
      // perfect mazes with 100 robots the time one repair takes varies 0.3-5 s with the seed,
      // and the slow runs stall on their last collisions: the least of two is much less often
      // slow.)
      const std::size_t count = maze ? static_cast<std::size_t>(params.maze_portfolio) : 1;
      const std::size_t group = maze ? params.maze_neighbourhood : params.neighbourhood;
      std::vector<std::unique_ptr<LatticeRepair>> members;
      std::atomic<std::uint64_t> finished{std::numeric_limits<std::uint64_t>::max()};
      for (std::size_t k = 0; k < count; ++k) {
        members.push_back(std::make_unique<LatticeRepair>(grid, located, dist, result.side_following, maze));
        if (count > 1) members.back()->race_against(&finished);
        members.back()->cut_off_hopeless(params.repair_cutoff);
      }
      auto run = [&](std::size_t k) {
        LatticeRepair& member = *members[k];
        member.begin(params.repair_iterations, params.repair_stall, group, maze ? params.maze_growth : 0, params.maze_delayed,
                     params.maze_bound && grid_loops == 0, mix_seed(params.seed, 0x2e9a + k), termination);
        while (!member.solved() && member.advance(termination)) {
        }
        if (!member.solved()) return;
        for (std::uint64_t least = finished.load(); member.work() < least && !finished.compare_exchange_weak(least, member.work());) {
        }
      };
      if (count == 1) {
        run(0);
      } else {
        tbb::parallel_for(std::size_t{0}, count, [&](std::size_t k) { run(k); }, tbb::simple_partitioner{});
      }
      std::size_t winner = 0;
      bool repaired = false;
      for (std::size_t k = 0; k < count; ++k) {
        if (members[k]->solved() && (!repaired || members[k]->work() < members[winner]->work())) {
          winner = k;
          repaired = true;
        }
      }
      const LatticeRepair& repair = *members[winner];
      result.repair_iterations = repair.iterations();
      result.repair_collisions = static_cast<std::size_t>(repair.collisions());
      result.repair_restarts = repair.restarts();
      result.repair_first_collisions = static_cast<std::size_t>(repair.first_collisions());
      result.repair_work = repair.work();
      result.repair_first_work = repair.first_work();
      result.repair_member = winner;
      if (!repaired) return std::nullopt;
      for (const auto& p : repair.paths()) {
        result.repair_sum += p.size() - 1;
        result.repair_steps = std::max(result.repair_steps, p.size() - 1);
      }
      return repair.paths();
    };
    Outcome outcome = Outcome::kNotFound;
    // Where the lattice has few loops (mazes) the repair first: there LaCAM runs out of its
    // successors (on perfect mazes with 20 robots as with 100, 0.2-0.4 s spent for nothing),
    // and it runs only where the repair gives up.
    const bool repair_first = maze && params.repair_iterations > 0;
    if (repair_first) {
      if (auto repaired = repair()) {
        paths = std::move(*repaired);
        outcome = Outcome::kSolved;
        result.repaired = true;
      }
    }
    // LaCAM within its successors; then the repair, where LaCAM ran out of them (or of
    // memory), and also where it solved (unless told not to): the repair's plan is kept where
    // its sum of arrival steps is lower, if it finishes in time.
    const std::size_t budget = params.lacam_successors > 0 ? params.lacam_successors : 10'000 + 20 * static_cast<std::size_t>(longest);
    if (outcome != Outcome::kSolved && !termination.should_stop()) {
      Lacam lacam(grid, located, dist, result.side_following, mix_seed(params.seed, 0x9b1b7), params.max_stored, budget);
      const std::vector<std::vector<std::int32_t>> configs = lacam.solve(termination, outcome);
      result.lacam_successors = lacam.successors();
      if (outcome == Outcome::kSolved) {
        // Each robot's path: its vertex at every step until its last arrival at its goal.
        paths.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
          std::size_t last = configs.size() - 1;
          while (last > 0 && configs[last - 1][k] == located[k].goal) --last;
          for (std::size_t t = 0; t <= last; ++t) paths[k].push_back(configs[t][k]);
          result.lacam_sum += paths[k].size() - 1;
        }
        result.lacam_steps = configs.size() - 1;
      }
      const bool ran_out = outcome == Outcome::kNotFound && lacam.out_of_memory_;
      if (!repair_first && params.repair_iterations > 0 && (ran_out || (outcome == Outcome::kSolved && params.repair_when_solved)) &&
          !termination.should_stop()) {
        if (auto repaired = repair()) {
          if (outcome != Outcome::kSolved || result.repair_sum < result.lacam_sum) {
            paths = std::move(*repaired);
            outcome = Outcome::kSolved;
            result.repaired = true;
          }
        } else if (outcome != Outcome::kSolved && !termination.should_stop()) {
          result.why = fmt::format("no way on the lattice: LaCAM ran out of its {} successors, and the repair left {} collisions after {} neighbourhoods",
                                   budget, result.repair_collisions, result.repair_iterations);
        }
      } else if (outcome == Outcome::kNotFound) {
        result.why = repair_first ? fmt::format("no way on the lattice: the repair left {} collisions after {} neighbourhoods, and LaCAM {}",
                                                result.repair_collisions, result.repair_iterations,
                                                lacam.out_of_memory_ ? fmt::format("ran out of its {} successors", budget)
                                                                     : std::string("searched every configuration its step rules reach"))
                     : lacam.out_of_memory_ ? "LaCAM found no way on the lattice within its memory and successors"
                                            : "no way on the lattice: LaCAM searched every configuration its step rules reach";
      }
    }
    if (outcome != Outcome::kSolved && termination.should_stop()) outcome = Outcome::kTimeout;
    if (outcome != Outcome::kSolved) {
      result.outcome = outcome;
      return result;
    }
  }
  if (params.lns_iterations > 0) {
    LatticeRepair lns(grid, located, dist, result.side_following, maze);
    lns.improve(std::move(paths), params.lns_iterations, params.lns_stall, params.neighbourhood, mix_seed(params.seed, 0x1a77), termination);
    paths = lns.paths();
    result.lns_iterations = lns.iterations();
    result.lns_kept = lns.kept();
  }
  result.paths = paths;
  std::int64_t steps = 0;
  for (const auto& p : paths) steps = std::max<std::int64_t>(steps, static_cast<std::int64_t>(p.size()) - 1);
  // Each robot's positions, as (step, vertex) at every move's end (and the start).
  std::vector<std::vector<std::pair<std::int64_t, std::int32_t>>> moves(n);
  for (std::size_t k = 0; k < n; ++k) {
    moves[k].push_back({0, located[k].start});
    for (std::size_t t = 1; t < paths[k].size(); ++t) {
      if (paths[k][t] != moves[k].back().second) moves[k].push_back({static_cast<std::int64_t>(t), paths[k][t]});
    }
  }
  result.steps = static_cast<std::size_t>(steps);
  // Every robot at the slowest one's speed (a hair under it, against rounding).
  const double tau = h / v_min * (1 + 1e-12);
  result.step_time = tau;
  result.trajectories.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& m = moves[k];
    Trajectory& out = result.trajectories[k];
    auto position = [&](std::int32_t v) {
      if (v == located[k].start) return robots[k].start;
      if (v == located[k].goal) return robots[k].goal;
      return grid.point(v);
    };
    out.push_back({0.0, position(m[0].second)});
    for (std::size_t q = 1; q < m.size(); ++q) {
      const std::int64_t departed = m[q].first - 1;
      // A wait before the move, unless the robot arrived at the step before.
      if (departed > m[q - 1].first) out.push_back({static_cast<double>(departed) * tau, position(m[q - 1].second)});
      // The move straight on from the previous one, at the same speed: the knot between is not needed.
      const bool straight_on = q >= 2 && departed == m[q - 1].first &&
                               grid.direction(m[q - 2].second, m[q - 1].second) == grid.direction(m[q - 1].second, m[q].second) &&
                               out.size() >= 2 && m[q - 1].second != located[k].start && m[q - 1].second != located[k].goal;
      if (straight_on) out.pop_back();
      out.push_back({static_cast<double>(m[q].first) * tau, position(m[q].second)});
    }
  }
  result.outcome = Outcome::kSolved;
  return result;
}

}  // namespace cpsm::lattice
