#include <cpsm/plan/visibility_planner.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace cpsm {

namespace {

/// True when the line through `from` and `corner` does not cut into the material at `corner`:
/// both ring neighbours lie on one side of the line (or on it).
bool tangent_at(Vec2 from, const Corner& c, double tol) {
  const Vec2 dir = c.point - from;
  const double len = norm(dir);
  if (len <= tol) return false;
  const double sp = cross(dir, c.prev - c.point) / len;
  const double sn = cross(dir, c.next - c.point) / len;
  return !(sp > tol && sn < -tol) && !(sp < -tol && sn > tol);
}

}  // namespace

VisibilityResult plan_visibility(const Environment& env, Vec2 start, Vec2 goal,
                                 const Termination& termination) {
  VisibilityResult result;
  if (!env.point_free(start) || !env.point_free(goal)) return result;  // infeasible
  ++result.segment_checks;
  if (env.segment_free(start, goal)) {
    result.status = PlanStatus::kOptimal;
    result.path = {start, goal};
    result.length = distance(start, goal);
    return result;
  }
  const std::vector<Corner>& corners = env.corners();
  // Vertex 0 is the start, 1 the goal, 2.. the corners.
  const std::size_t n = corners.size() + 2;
  auto point = [&](std::size_t i) {
    return i == 0 ? start : (i == 1 ? goal : corners[i - 2].point);
  };
  const double tol = env.tolerance() * 10;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> g(n, kInf);
  std::vector<std::uint32_t> parent(n, 0);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  g[0] = 0;
  open.push({distance(start, goal), 0});
  while (!open.empty()) {
    if (termination.should_stop()) {
      result.status = PlanStatus::kTimeout;
      return result;
    }
    const auto [f, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    ++result.expanded;
    if (u == 1) break;
    const Vec2 pu = point(u);
    for (std::size_t v = 1; v < n; ++v) {
      if (closed[v] || v == u) continue;
      const Vec2 pv = point(v);
      const double tentative = g[u] + distance(pu, pv);
      if (tentative >= g[v]) continue;
      if (v >= 2 && !tangent_at(pu, corners[v - 2], tol)) continue;
      if (u >= 2 && !tangent_at(pv, corners[u - 2], tol)) continue;
      ++result.segment_checks;
      if (!env.segment_free(pu, pv)) continue;
      g[v] = tentative;
      parent[v] = static_cast<std::uint32_t>(u);
      open.push({tentative + distance(pv, goal), static_cast<std::uint32_t>(v)});
    }
  }
  if (!closed[1]) return result;  // the goal is unreachable
  for (std::size_t v = 1; v != 0; v = parent[v]) result.path.push_back(point(v));
  result.path.push_back(start);
  std::reverse(result.path.begin(), result.path.end());
  result.length = g[1];
  result.status = PlanStatus::kOptimal;
  return result;
}

}  // namespace cpsm
