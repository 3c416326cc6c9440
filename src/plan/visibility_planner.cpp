#include <cpsm/plan/visibility_planner.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace cpsm {

namespace {

/// The termination fired inside a search round.
struct Stopped {};

}  // namespace

VisibilityResult plan_visibility(const Environment& env, Vec2 start, Vec2 goal, const Termination& termination,
                                 const VisibilityOptions& options) {
  VisibilityResult result;
  const Environment* extra = options.extra;
  const double at_least = options.at_least, at_most = options.at_most;

  // The free space is env's, less extra's obstacles when given.
  auto point_free = [&](Vec2 p) { return env.point_free(p) && (!extra || extra->point_free(p)); };
  auto segment_free = [&](Vec2 a, Vec2 b) {
    ++result.segment_checks;
    return env.segment_free(a, b) && (!extra || extra->segment_free(a, b));
  };
  if (!point_free(start) || !point_free(goal)) return result;  // infeasible
  if (std::max(distance(start, goal), at_least) > at_most) {
    result.status = PlanStatus::kNotFound;  // nothing can be short enough
    return result;
  }
  if (segment_free(start, goal)) {
    result.status = PlanStatus::kOptimal;
    result.path = {start, goal};
    result.length = distance(start, goal);
    return result;
  }
  // Vertex 0 is the start, 1 the goal, then env's corners, then extra's. A corner of one layer
  // inside the other's obstacles cannot be on a path; where the layers' boundaries cross, the
  // free space has a notch, never a corner a shortest path bends around.
  struct Vertex {
    const Corner* corner;
    const Environment* owner;
    std::uint32_t index;  // in its owner's corners
  };
  std::vector<Vertex> vertices{{nullptr, nullptr, 0}, {nullptr, nullptr, 0}};
  std::vector<std::uint32_t> env_vertex(env.corners().size(), 0);  // 0: not a vertex
  const std::vector<Corner>& corners = env.corners();
  for (std::uint32_t k = 0; k < corners.size(); ++k) {
    if (extra && !extra->point_free(corners[k].point)) continue;
    env_vertex[k] = static_cast<std::uint32_t>(vertices.size());
    vertices.push_back({&corners[k], &env, k});
  }
  const std::size_t first_extra = vertices.size();
  if (extra) {
    for (std::uint32_t k = 0; k < extra->corners().size(); ++k) {
      if (env.point_free(extra->corners()[k].point)) vertices.push_back({&extra->corners()[k], extra, k});
    }
  }
  const std::size_t n = vertices.size();
  auto point = [&](std::size_t i) { return i == 0 ? start : (i == 1 ? goal : vertices[i].corner->point); };
  // Through f: the sum of a corner's distances to start and goal; a path no longer than L
  // only visits corners with f <= L (the ellipse of foci start and goal).
  std::vector<double> focal(n);
  for (std::size_t v = 0; v < n; ++v) focal[v] = distance(start, point(v)) + distance(point(v), goal);
  const double direct = distance(start, goal);
  // The rounds' bounds grow in excess over what no path can beat: the straight line, or the
  // caller's longer lower bound (a round below it could only fail).
  const double floor = std::max(direct, std::isfinite(at_least) ? at_least : 0.0);
  constexpr double kInf = std::numeric_limits<double>::infinity();

  // Rounds of A* (lazy: a segment is tested only when it would improve the vertex it reaches)
  // on the corners inside a growing ellipse: a path found no longer than the round's bound L is
  // the shortest of all, since every shorter path lies inside the ellipse too; otherwise the
  // bound grows fourfold in excess over the floor. On open maps the first rounds, with
  // a thin ellipse, hold a handful of corners of the thousands.
  std::vector<double> g(n);
  std::vector<std::uint32_t> parent(n);
  std::vector<char> closed(n);
  std::vector<std::uint32_t> inside;
  using Entry = std::pair<double, std::uint32_t>;
  // Env's shared visibility lists pay off where many corners are searched again and again
  // (mazes, warehouses, repeated queries); a list costs a scan of all corners, so on rounds
  // with few corners the lazy scan of those is cheaper - except on walled maps, where a list
  // floods only the cells its corner sees (a warehouse of 28,800 corners: all lists in 1 s),
  // and a scan of a few thousand corners per expansion costs more (its paths planned in 1.3 s
  // instead of 1.5 s, its repairs' detours some 15% faster).
  // A list scans all of env's corners once, then serves every later round and robot (6,000
  // crossing slivers, 95,000 corners: 34 s -> 7.6 s for 5 robots, the same paths). On a map of
  // more than kListsAlways corners the first two rounds are scanned lazily: a list costs a scan of
  // every corner, which pays only when corners are expanded again (later rounds, other
  // robots), and where the first ellipse holds the path (an open field of 5,000 squares) they
  // are not. Beyond kListsUpTo corners the lists' memory is not worth it.
  constexpr std::size_t kListsFrom = 4096, kListsAlways = 40000, kListsUpTo = 200000;
  const std::function<void()> stop_if_due = [&] {
    if (termination.should_stop()) throw Stopped{};
  };
  try {
    for (double excess = 0.01;; excess *= 4) {
      const double bound = excess > 1e6 ? kInf : floor * (1 + excess) + 4 * env.tolerance();
      // No path longer than at_most is wanted: the round that reaches it is the last, and
      // nothing beyond it is pushed. The round's corners stay those of its bound, so that the
      // path found (where one is) is the one the search without at_most finds.
      const bool last = bound >= at_most;
      const double limit = std::min(bound, at_most);
      inside.clear();
      std::vector<char> in_round(n, 0);
      for (std::size_t v = 2; v < n; ++v) {
        if (focal[v] <= bound) {
          inside.push_back(static_cast<std::uint32_t>(v));
          in_round[v] = 1;
        }
      }
      in_round[0] = in_round[1] = 1;
      // The round's vertices as plain arrays (position, distance to the goal), so that the scan
      // over them per expansion rejects most by the bound without a square root or a pointer.
      std::vector<double> xs(inside.size()), ys(inside.size()), to_goal(inside.size());
      for (std::size_t k = 0; k < inside.size(); ++k) {
        const Vec2 p = point(inside[k]);
        xs[k] = p.x;
        ys[k] = p.y;
        to_goal[k] = distance(p, goal);
      }
      // inside is in vertex order: extra's corners are its tail.
      const std::size_t first_extra_inside = static_cast<std::size_t>(
          std::lower_bound(inside.begin(), inside.end(), static_cast<std::uint32_t>(first_extra)) - inside.begin());
      const bool lists = (inside.size() >= kListsFrom || env.walled()) && corners.size() <= kListsUpTo &&
                         (corners.size() <= kListsAlways || excess > 0.05);
      std::fill(g.begin(), g.end(), kInf);
      std::fill(closed.begin(), closed.end(), 0);
      std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
      g[0] = 0;
      open.push({direct, 0});
      while (!open.empty()) {
        if (termination.should_stop()) throw Stopped{};
        const std::uint32_t u = open.top().second;  // (a plain name: lambdas below capture it)
        open.pop();
        if (closed[u]) continue;
        closed[u] = 1;
        ++result.expanded;
        if (u == 1) break;
        const Vec2 pu = point(u);
        // known: env's visibility lists already say the segment is tangent at both ends and
        // free in env (extra may still block it).
        auto relax = [&](std::size_t v, bool known) {
          if (closed[v] || v == u || !in_round[v]) return;
          const Vec2 pv = point(v);
          const double tentative = g[u] + distance(pu, pv);
          if (tentative >= g[v] || tentative + distance(pv, goal) > limit) return;
          if (known) {
            if (extra && !extra->segment_free(pu, pv)) return;
          } else {
            if (v >= 2 && !vertices[v].owner->tangent_at(pu, *vertices[v].corner)) return;
            if (u >= 2 && !vertices[u].owner->tangent_at(pv, *vertices[u].corner)) return;
            if (!segment_free(pu, pv)) return;
          }
          g[v] = tentative;
          parent[v] = static_cast<std::uint32_t>(u);
          open.push({tentative + distance(pv, goal), static_cast<std::uint32_t>(v)});
        };
        relax(1, false);
        // The round's vertices inside[from...] one by one; what relax() would refuse by length
        // alone (the bound, or no better than g[v]) is skipped here, with a margin so that
        // relax() alone decides every close case.
        auto scan = [&](std::size_t from) {
          const double budget = limit - g[u];
          for (std::size_t k = from; k < inside.size(); ++k) {
            const std::uint32_t v = inside[k];
            if (closed[v]) continue;
            const double reach = std::min(budget - to_goal[k], g[v] - g[u]);
            if (reach < 0) continue;
            const double dx = xs[k] - pu.x, dy = ys[k] - pu.y;
            if (dx * dx + dy * dy > reach * reach * (1 + 1e-9) + 1e-300) continue;
            relax(v, false);
          }
        };
        if (lists && u >= 2 && vertices[u].owner == &env) {
          for (const std::uint32_t j : env.corner_neighbours(vertices[u].index, stop_if_due)) {
            if (env_vertex[j] != 0) relax(env_vertex[j], true);
          }
          scan(first_extra_inside);  // extra's corners (a detour's obstacles) have no lists
        } else {
          scan(0);
        }
      }
      if (closed[1]) break;          // the shortest path, no longer than the bound
      if (bound == kInf) return result;  // the goal is unreachable
      if (last) {
        result.status = PlanStatus::kNotFound;  // none within at_most
        return result;
      }
    }
  } catch (const Stopped&) {
    result.status = PlanStatus::kTimeout;
    return result;
  }
  for (std::size_t v = 1; v != 0; v = parent[v]) result.path.push_back(point(v));
  result.path.push_back(start);
  std::reverse(result.path.begin(), result.path.end());
  result.length = g[1];
  result.status = PlanStatus::kOptimal;
  return result;
}

}  // namespace cpsm
