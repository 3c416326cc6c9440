#include <cpsm/plan/shorten.hpp>

#include <algorithm>

namespace cpsm {

namespace {

Path shortcut(const Environment& env, const Path& path) {
  Path out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !env.segment_free(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace

Path shorten_path(const Environment& env, Path path, const ShortenParams& params) {
  if (path.size() < 3) return path;
  path = shortcut(env, path);
  for (int pass = 0; pass < params.passes && path.size() >= 3; ++pass) {
    bool moved = false;
    for (std::size_t k = 1; k + 1 < path.size(); ++k) {
      const Vec2 u = path[k - 1], v = path[k], w = path[k + 1];
      // Target: the point of the chord u-w closest to v. Moving v towards it shortens both
      // neighbouring segments' sum (triangle inequality) monotonically.
      const Vec2 uw = w - u;
      const double len2 = dot(uw, uw);
      const double t = len2 > 0 ? std::clamp(dot(v - u, uw) / len2, 0.0, 1.0) : 0.0;
      const Vec2 target = u + uw * t;
      double lo = 0.0, hi = 1.0;
      if (env.segment_free(u, target) && env.segment_free(target, w)) {
        lo = 1.0;
      } else {
        for (int s = 0; s < params.bisection_steps; ++s) {
          const double mid = 0.5 * (lo + hi);
          const Vec2 c = lerp(v, target, mid);
          if (env.segment_free(u, c) && env.segment_free(c, w)) lo = mid;
          else hi = mid;
        }
      }
      if (lo > 0.0) {
        const Vec2 c = lerp(v, target, lo);
        if (distance(u, c) + distance(c, w) < distance(u, v) + distance(v, w)) {
          path[k] = c;
          moved = true;
        }
      }
    }
    path = shortcut(env, path);
    if (!moved) break;
  }
  return path;
}

}  // namespace cpsm
