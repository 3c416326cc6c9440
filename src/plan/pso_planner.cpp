#include <cpsm/plan/pso_planner.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tbb/parallel_for.h>

namespace cpsm {

void PsoPlannerParams::validate() const {
  pso.validate();
  if (m_min < 1 || m_max < m_min || m_max > 1000) {
    throw std::invalid_argument("PsoPlannerParams: need 1 <= m_min <= m_max <= 1000");
  }
  if (!(penalty_weight >= 0)) throw std::invalid_argument("PsoPlannerParams.penalty_weight < 0");
}

namespace {

/// The S-X'Y' frame of eq. (2): x' along S->G, y' to its left.
struct Frame {
  Vec2 origin, along, lateral;
  double length;
  Vec2 to_world(double x, double y) const { return origin + along * x + lateral * y; }
};

Frame make_frame(Vec2 start, Vec2 goal) {
  const double length = distance(start, goal);
  const Vec2 along = length > 0 ? (goal - start) / length : Vec2{1, 0};
  return {start, along, perp(along), length};
}

}  // namespace

PsoSweepPoint plan_pso_for_m(const Environment& env, Vec2 start, Vec2 goal, int m,
                             const PsoPlannerParams& params, std::uint64_t seed, Path* best_path,
                             Path* polished_path, const Termination& termination) {
  PsoSweepPoint point;
  point.m = m;
  const Frame frame = make_frame(start, goal);
  const double d = frame.length / (m + 1);  // d_1 of eq. (5)
  // y'min / y'max of each line: where the perpendicular line is inside bounds and boundary.
  const Box& b = env.bounds();
  const double reach = std::hypot(b.width(), b.height()) + frame.length;
  PsoBounds bounds;
  double widest = 0.0;
  for (int j = 1; j <= m; ++j) {
    const Vec2 centre = frame.to_world(j * d, 0.0);
    const auto extent = env.extent_along(centre - frame.lateral * reach,
                                         centre + frame.lateral * reach, 0.0, 1.0);
    if (!extent) return point;  // a line outside the space: no path for this m
    const double lo = (extent->first - 0.5) * 2.0 * reach;
    const double hi = (extent->second - 0.5) * 2.0 * reach;
    bounds.lower.push_back(lo);
    bounds.upper.push_back(hi);
    widest = std::max({widest, std::abs(lo), std::abs(hi)});
  }
  // No feasible path is longer than this, so every infeasible particle scores worse.
  const double upper = (m + 1) * std::hypot(d, 2.0 * widest) + 1.0;

  auto waypoint = [&](std::span<const double> y, int j) {
    if (j == 0) return start;
    if (j == m + 1) return goal;
    return frame.to_world(j * d, y[j - 1]);
  };
  const Fitness fitness = [&](std::span<const double> y) {
    double length = 0.0, blocked = 0.0;
    double previous = 0.0;
    for (int j = 0; j <= m; ++j) {
      const double next = j < m ? y[j] : 0.0;
      length += std::sqrt(d * d + (next - previous) * (next - previous));  // eq. (5)
      previous = next;
      blocked += env.blocked_length(waypoint(y, j), waypoint(y, j + 1));
    }
    return blocked == 0.0 ? length : upper + length + params.penalty_weight * blocked;
  };

  PsoParams pso = params.pso;
  pso.seed = seed;
  // Plausible starting paths: S -> one or two random via points -> G, read off on the lines.
  // Shortest paths among polygons are such few-segment polylines far more often than the
  // zig-zags that uniform sampling produces, so this seeds the swarm in many homotopy classes.
  double y_lo = 0, y_hi = 0;
  for (int j = 0; j < m; ++j) {
    y_lo = std::min(y_lo, bounds.lower[j]);
    y_hi = std::max(y_hi, bounds.upper[j]);
  }
  // The free gaps of every line, as y' intervals.
  std::vector<std::vector<std::pair<double, double>>> line_gaps(m);
  for (int j = 1; j <= m; ++j) {
    const Vec2 lo = frame.to_world(j * d, bounds.lower[j - 1]);
    const Vec2 hi = frame.to_world(j * d, bounds.upper[j - 1]);
    const double span = bounds.upper[j - 1] - bounds.lower[j - 1];
    for (const auto& [t0, t1] : env.free_intervals(lo, hi)) {
      line_gaps[j - 1].push_back({bounds.lower[j - 1] + t0 * span, bounds.lower[j - 1] + t1 * span});
    }
  }
  const Sampler sampler = [&](std::span<double> out, const std::function<double()>& u) {
    if (u() < 0.5) {
      // A random walk through free space: on each line pick one of its free gaps, uniformly by
      // gap (so narrow passages are drawn as often as wide ones), and a point in it, retrying
      // until the segment from the previous waypoint is free. The paths are feasible or nearly
      // so, in whichever homotopy class the draws lead to.
      Vec2 previous = start;
      for (int j = 1; j <= m; ++j) {
        const auto& gaps = line_gaps[j - 1];
        double y = 0.0;
        for (int attempt = 0; attempt < 8; ++attempt) {
          if (gaps.empty()) {
            y = bounds.lower[j - 1] + (bounds.upper[j - 1] - bounds.lower[j - 1]) * u();
          } else {
            const auto& gap = gaps[std::min(gaps.size() - 1, static_cast<std::size_t>(u() * gaps.size()))];
            y = gap.first + (gap.second - gap.first) * u();
          }
          if (env.segment_free(previous, frame.to_world(j * d, y))) break;
        }
        out[j - 1] = y;
        previous = frame.to_world(j * d, y);
      }
      return;
    }
    const int vias = u() < 0.5 ? 1 : 2;
    double vx[4] = {0, 0, 0, frame.length}, vy[4] = {0, 0, 0, 0};
    for (int k = 1; k <= vias; ++k) {
      vx[k] = u() * frame.length;
      vy[k] = y_lo + (y_hi - y_lo) * u();
    }
    if (vias == 2 && vx[1] > vx[2]) {
      std::swap(vx[1], vx[2]);
      std::swap(vy[1], vy[2]);
    }
    const int last = vias + 1;
    vx[last] = frame.length;
    vy[last] = 0;
    for (int j = 1; j <= m; ++j) {
      const double xj = j * d;
      int k = 0;
      while (k + 1 < last && vx[k + 1] < xj) ++k;
      const double span = vx[k + 1] - vx[k];
      const double t = span > 0 ? (xj - vx[k]) / span : 0.0;
      out[j - 1] = vy[k] + (vy[k + 1] - vy[k]) * t;
    }
  };
  const PsoResult result = minimize_pso(fitness, bounds, pso, termination, {}, sampler);
  point.iterations = result.iterations;
  point.evaluations = result.evaluations;
  point.converged = result.converged;
  point.feasible = result.best_fitness < upper;
  if (!point.feasible) return point;
  point.length = result.best_fitness;
  auto to_path = [&](const std::vector<double>& y) {
    Path path;
    for (int j = 0; j <= m + 1; ++j) path.push_back(waypoint(y, j));
    return path;
  };
  if (best_path) *best_path = to_path(result.best);
  point.polished_length = point.length;
  if (params.polish && polished_path) {
    // Each basin's best may lie in another homotopy class; the one whose polished path is
    // shortest wins, which the raw lengths (bent by the fixed lines) would not always show.
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < result.basin_bests.size(); ++b) {
      if (!(result.basin_best_fitness[b] < upper)) continue;
      Path polished = shorten_path(env, to_path(result.basin_bests[b]));
      const double len = path_length(polished);
      if (len < best) {
        best = len;
        *polished_path = std::move(polished);
      }
    }
    point.polished_length = best;
  } else if (polished_path) {
    *polished_path = to_path(result.best);
  }
  return point;
}

PsoPathResult plan_pso(const Environment& env, Vec2 start, Vec2 goal,
                       const PsoPlannerParams& params, const Termination& termination) {
  params.validate();
  PsoPathResult result;
  const int count = params.m_max - params.m_min + 1;
  std::vector<PsoSweepPoint> sweep(count);
  std::vector<Path> paths(count), polished(count);
  auto run = [&](int i) {
    const int m = params.m_min + i;
    sweep[i] = plan_pso_for_m(env, start, goal, m, params, mix_seed(params.pso.seed, m), &paths[i],
                              &polished[i], termination);
  };
  if (params.parallel) {
    tbb::parallel_for(0, count, run);
  } else {
    for (int i = 0; i < count; ++i) run(i);
  }
  int best = -1;
  for (int i = 0; i < count; ++i) {
    result.evaluations += sweep[i].evaluations;
    if (sweep[i].feasible && (best < 0 || sweep[i].polished_length < sweep[best].polished_length)) {
      best = i;
    }
  }
  result.sweep = std::move(sweep);
  if (best >= 0) {
    result.status = PlanStatus::kFeasible;
    result.raw_path = std::move(paths[best]);
    result.path = std::move(polished[best]);
    result.length = path_length(result.path);
    result.best_m = result.sweep[best].m;
  } else {
    result.status = termination.should_stop() ? PlanStatus::kTimeout : PlanStatus::kNotFound;
  }
  return result;
}

}  // namespace cpsm
