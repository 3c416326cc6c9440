#include <cpsm/verify/verify.hpp>

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>

namespace cpsm {

const char* to_string(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::kMalformed: return "malformed";
    case ViolationKind::kRobotOverlap: return "robot_overlap";
    case ViolationKind::kObstacle: return "obstacle";
    case ViolationKind::kBoundary: return "boundary";
    case ViolationKind::kBounds: return "bounds";
    case ViolationKind::kSpeed: return "speed";
    case ViolationKind::kAcceleration: return "acceleration";
    case ViolationKind::kStart: return "start";
    case ViolationKind::kGoal: return "goal";
  }
  return "?";
}

namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;
using BSegment = bg::model::segment<BPoint>;
using BLine = bg::model::linestring<BPoint>;
constexpr double kInf = std::numeric_limits<double>::infinity();

BPoint bp(Vec2 p) { return {p.x, p.y}; }

BPolygon polygon_of(const std::vector<Vec2>& ring) {
  BPolygon poly;
  for (const Vec2& p : ring) poly.outer().push_back(bp(p));
  bg::correct(poly);
  return poly;
}

/// Parameter in [0, 1] of the point of segment [a, b] closest to segment [c, d].
double closest_param(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  // Minimise over a fine set of candidates: the four endpoint projections and the crossing.
  auto project = [](Vec2 p, Vec2 s0, Vec2 s1) {
    const Vec2 v = s1 - s0;
    const double l2 = v.x * v.x + v.y * v.y;
    return l2 > 0 ? std::clamp(((p.x - s0.x) * v.x + (p.y - s0.y) * v.y) / l2, 0.0, 1.0) : 0.0;
  };
  auto at = [](Vec2 s0, Vec2 s1, double t) { return Vec2{s0.x + (s1.x - s0.x) * t, s0.y + (s1.y - s0.y) * t}; };
  auto dist_to_cd = [&](double t) {
    const Vec2 p = at(a, b, t);
    const double u = project(p, c, d);
    const Vec2 q = at(c, d, u);
    return std::hypot(p.x - q.x, p.y - q.y);
  };
  std::vector<double> candidates{0.0, 1.0, project(c, a, b), project(d, a, b)};
  const Vec2 r{b.x - a.x, b.y - a.y}, s{d.x - c.x, d.y - c.y};
  const double denom = r.x * s.y - r.y * s.x;
  if (denom != 0) {
    const double t = ((c.x - a.x) * s.y - (c.y - a.y) * s.x) / denom;
    if (t >= 0 && t <= 1) candidates.push_back(t);
  }
  double best = 0, best_d = kInf;
  for (double t : candidates) {
    const double dd = dist_to_cd(t);
    if (dd < best_d) {
      best_d = dd;
      best = t;
    }
  }
  return best;
}

struct Motion {
  const Trajectory* knots;
  Vec2 at(double t) const {
    const Trajectory& k = *knots;
    if (t <= k.front().t) return k.front().p;
    if (t >= k.back().t) return k.back().p;
    auto it = std::upper_bound(k.begin(), k.end(), t, [](double v, const Knot& n) { return v < n.t; });
    const Knot& b = *it;
    const Knot& a = *(it - 1);
    if (b.t == a.t) return b.p;
    const double u = (t - a.t) / (b.t - a.t);
    return {a.p.x + (b.p.x - a.p.x) * u, a.p.y + (b.p.y - a.p.y) * u};
  }
};

/// Exact smallest centre distance of two piecewise-linear motions, and when.
std::pair<double, double> closest_approach(const Trajectory& ta, const Trajectory& tb) {
  std::vector<double> times;
  times.reserve(ta.size() + tb.size());
  for (const Knot& k : ta) times.push_back(k.t);
  for (const Knot& k : tb) times.push_back(k.t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  const Motion ma{&ta}, mb{&tb};
  double best = kInf, when = times.front();
  auto consider = [&](double d, double t) {
    if (d < best) {
      best = d;
      when = t;
    }
  };
  {
    const Vec2 p = ma.at(times.front()), q = mb.at(times.front());
    consider(std::hypot(p.x - q.x, p.y - q.y), times.front());
  }
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    const double t0 = times[i], t1 = times[i + 1], dt = t1 - t0;
    // Inside (t0, t1) both move linearly, so the relative position is linear too.
    const Vec2 pa0 = ma.at(t0), pb0 = mb.at(t0), pa1 = ma.at(t1), pb1 = mb.at(t1);
    const Vec2 rel0{pa0.x - pb0.x, pa0.y - pb0.y};
    const Vec2 rel1{pa1.x - pb1.x, pa1.y - pb1.y};
    const Vec2 dv{rel1.x - rel0.x, rel1.y - rel0.y};
    const double dv2 = dv.x * dv.x + dv.y * dv.y;
    double u = dv2 > 0 ? -(rel0.x * dv.x + rel0.y * dv.y) / dv2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    consider(std::hypot(rel0.x + dv.x * u, rel0.y + dv.y * u), t0 + u * dt);
  }
  return {best, when};
}

struct Obstacle {
  bool circle = false;
  Vec2 center;
  double radius = 0;
  BPolygon polygon;
  std::vector<Vec2> ring;
};

}  // namespace

VerifyReport verify_plan(const PlanFile& plan, const VerifyOptions& options) {
  VerifyReport report;
  const Box& bounds = plan.workspace.bounds;
  const double scale = std::max({1.0, bounds.max.x - bounds.min.x, bounds.max.y - bounds.min.y});
  const double tol = options.tolerance * scale;
  auto add = [&](Violation v) {
    if (report.violations.size() < options.max_violations) report.violations.push_back(std::move(v));
  };

  std::vector<Obstacle> obstacles;
  for (const Shape& s : plan.workspace.obstacles) {
    Obstacle o;
    if (const auto* c = std::get_if<CircleShape>(&s)) {
      o.circle = true;
      o.center = c->center;
      o.radius = c->radius;
    } else if (const auto* r = std::get_if<RectangleShape>(&s)) {
      o.ring = {r->min, {r->max.x, r->min.y}, r->max, {r->min.x, r->max.y}};
      o.polygon = polygon_of(o.ring);
    } else {
      o.ring = std::get<PolygonShape>(s).points;
      o.polygon = polygon_of(o.ring);
    }
    obstacles.push_back(std::move(o));
  }
  std::optional<BPolygon> boundary;
  BLine boundary_line;
  if (plan.workspace.boundary) {
    boundary = polygon_of(*plan.workspace.boundary);
    boundary_line.assign(boundary->outer().begin(), boundary->outer().end());
  }

  report.min_obstacle_clearance = kInf;
  report.min_boundary_clearance = kInf;
  std::vector<char> well_formed(plan.robots.size(), 1);
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const PlanRobot& r = plan.robots[i];
    const Trajectory& k = r.trajectory;
    if (k.empty()) {
      well_formed[i] = 0;
      add({ViolationKind::kMalformed, {r.name}, 0, {}, 0, fmt::format("{}: empty trajectory", r.name)});
      report.arrival.push_back(0);
      continue;
    }
    report.arrival.push_back(k.back().t);
    report.makespan = std::max(report.makespan, k.back().t);
    if (std::hypot(k.front().p.x - r.start.x, k.front().p.y - r.start.y) > tol) {
      add({ViolationKind::kStart, {r.name}, k.front().t, k.front().p,
           std::hypot(k.front().p.x - r.start.x, k.front().p.y - r.start.y),
           fmt::format("{} begins at ({}, {}), not at its start ({}, {})", r.name, k.front().p.x,
                       k.front().p.y, r.start.x, r.start.y)});
    }
    if (std::hypot(k.back().p.x - r.goal.x, k.back().p.y - r.goal.y) > tol) {
      add({ViolationKind::kGoal, {r.name}, k.back().t, k.back().p,
           std::hypot(k.back().p.x - r.goal.x, k.back().p.y - r.goal.y),
           fmt::format("{} ends at ({}, {}), not at its goal ({}, {})", r.name, k.back().p.x,
                       k.back().p.y, r.goal.x, r.goal.y)});
    }
    double prev_speed = 0.0, prev_dt = 0.0;
    for (std::size_t n = 0; n < k.size(); ++n) {
      const Knot& kn = k[n];
      if (!bounds.contains(kn.p) &&
          (kn.p.x < bounds.min.x - tol || kn.p.x > bounds.max.x + tol || kn.p.y < bounds.min.y - tol ||
           kn.p.y > bounds.max.y + tol)) {
        add({ViolationKind::kBounds, {r.name}, kn.t, kn.p, 0,
             fmt::format("{} is outside the bounds at t={} ({}, {})", r.name, kn.t, kn.p.x, kn.p.y)});
      }
      if (n == 0) continue;
      const Knot& a = k[n - 1];
      const double dt = kn.t - a.t;
      const double len = std::hypot(kn.p.x - a.p.x, kn.p.y - a.p.y);
      if (dt < 0) {
        well_formed[i] = 0;
        add({ViolationKind::kMalformed, {r.name}, kn.t, kn.p, -dt,
             fmt::format("{}: time decreases at knot {} ({} after {})", r.name, n, kn.t, a.t)});
        continue;
      }
      if (dt == 0) {
        if (len > tol) {
          add({ViolationKind::kSpeed, {r.name}, a.t, a.p, kInf,
               fmt::format("{} jumps {} in no time at t={}", r.name, len, a.t)});
        }
        continue;
      }
      const double speed = len / dt;
      if (speed > r.max_speed * (1 + 1e-9) + tol / dt) {
        add({ViolationKind::kSpeed, {r.name}, a.t, a.p, speed - r.max_speed,
             fmt::format("{} moves at {} > max_speed {} from t={} to t={}", r.name, speed,
                         r.max_speed, a.t, kn.t)});
      }
      if (r.max_accel) {
        const double allowed = *r.max_accel * 0.5 * (prev_dt + dt) * (1 + 1e-6) + tol / dt;
        if (std::abs(speed - prev_speed) > allowed) {
          add({ViolationKind::kAcceleration, {r.name}, a.t, a.p, std::abs(speed - prev_speed),
               fmt::format("{} changes speed from {} to {} at t={}, more than max_accel {} allows",
                           r.name, prev_speed, speed, a.t, *r.max_accel)});
        }
      }
      prev_speed = speed;
      prev_dt = dt;
    }
    if (r.max_accel && prev_speed > *r.max_accel * 0.5 * prev_dt * (1 + 1e-6) + tol / std::max(prev_dt, 1e-300)) {
      add({ViolationKind::kAcceleration, {r.name}, k.back().t, k.back().p, prev_speed,
           fmt::format("{} stops from speed {} at its goal at t={}, more than max_accel {} allows",
                       r.name, prev_speed, k.back().t, *r.max_accel)});
    }

    // Obstacles and boundary, segment by segment.
    for (std::size_t n = 0; n < k.size(); ++n) {
      const Vec2 a = n == 0 ? k[0].p : k[n - 1].p, b = k[n].p;
      if (n > 0 && a == b) continue;
      const BSegment seg(bp(a), bp(b));
      const double t0 = n == 0 ? k[0].t : k[n - 1].t, t1 = k[n].t;
      for (std::size_t o = 0; o < obstacles.size(); ++o) {
        const Obstacle& ob = obstacles[o];
        double dist, u;
        if (ob.circle) {
          const Vec2 v{b.x - a.x, b.y - a.y};
          const double l2 = v.x * v.x + v.y * v.y;
          u = l2 > 0 ? std::clamp(((ob.center.x - a.x) * v.x + (ob.center.y - a.y) * v.y) / l2, 0.0, 1.0) : 0.0;
          dist = std::hypot(a.x + v.x * u - ob.center.x, a.y + v.y * u - ob.center.y) - ob.radius;
          dist = std::max(dist, 0.0) - std::max(0.0, -dist);  // negative inside: depth
        } else {
          dist = bg::distance(seg, ob.polygon);
          u = 0;
          double best = kInf;
          for (std::size_t e = 0; e < ob.ring.size(); ++e) {
            const Vec2 c = ob.ring[e], d = ob.ring[(e + 1) % ob.ring.size()];
            const double t = closest_param(a, b, c, d);
            const BPoint p(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t);
            const double dd = bg::distance(p, BSegment(bp(c), bp(d)));
            if (dd < best) {
              best = dd;
              u = t;
            }
          }
        }
        const double clearance = dist - r.radius;
        if (clearance < report.min_obstacle_clearance) {
          report.min_obstacle_clearance = clearance;
          report.min_obstacle_robot = r.name;
        }
        if (clearance < -tol) {
          const double t = t0 + (t1 - t0) * u;
          const Vec2 where{a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u};
          add({ViolationKind::kObstacle, {r.name}, t, where, -clearance,
               fmt::format("{} overlaps obstacles[{}] by {:.6g} at t={:.6g} near ({:.6g}, {:.6g})",
                           r.name, o, -clearance, t, where.x, where.y)});
        }
      }
      if (boundary) {
        BLine line{bp(a), bp(b)};
        const bool inside = n == 0 ? bg::covered_by(bp(a), *boundary) : bg::covered_by(line, *boundary);
        const double dist = bg::distance(seg, boundary_line);
        const double clearance = inside ? dist - r.radius : -(dist + r.radius);
        report.min_boundary_clearance = std::min(report.min_boundary_clearance, clearance);
        if (clearance < -tol) {
          add({ViolationKind::kBoundary, {r.name}, t0, a, -clearance,
               fmt::format("{} leaves the boundary by {:.6g} between t={:.6g} and t={:.6g}", r.name,
                           -clearance, t0, t1)});
        }
      }
    }
  }

  // Pairs: exact closest approach; pairs whose swept boxes are far apart are only bounded.
  const std::size_t n = plan.robots.size();
  std::vector<Box> boxes(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!well_formed[i]) continue;
    Box b{plan.robots[i].trajectory.front().p, plan.robots[i].trajectory.front().p};
    for (const Knot& kn : plan.robots[i].trajectory) {
      b.min.x = std::min(b.min.x, kn.p.x);
      b.min.y = std::min(b.min.y, kn.p.y);
      b.max.x = std::max(b.max.x, kn.p.x);
      b.max.y = std::max(b.max.y, kn.p.y);
    }
    boxes[i] = b;
  }
  auto box_gap = [&](std::size_t i, std::size_t j) {
    const double dx = std::max({0.0, boxes[i].min.x - boxes[j].max.x, boxes[j].min.x - boxes[i].max.x});
    const double dy = std::max({0.0, boxes[i].min.y - boxes[j].max.y, boxes[j].min.y - boxes[i].max.y});
    return std::hypot(dx, dy) - plan.robots[i].radius - plan.robots[j].radius;
  };
  std::vector<std::pair<std::size_t, std::size_t>> deferred;
  auto exact = [&](std::size_t i, std::size_t j) {
    const auto [d, t] = closest_approach(plan.robots[i].trajectory, plan.robots[j].trajectory);
    const double gap = d - plan.robots[i].radius - plan.robots[j].radius;
    if (!report.closest_pair || gap < report.closest_pair->gap) report.closest_pair = PairGap{i, j, gap, t};
    if (options.all_pairs) report.pair_gaps.push_back(PairGap{i, j, gap, t});
    if (gap < -tol) {
      const Vec2 where = Motion{&plan.robots[i].trajectory}.at(t);
      add({ViolationKind::kRobotOverlap, {plan.robots[i].name, plan.robots[j].name}, t, where, -gap,
           fmt::format("{} and {} overlap by {:.6g} at t={:.6g} near ({:.6g}, {:.6g})",
                       plan.robots[i].name, plan.robots[j].name, -gap, t, where.x, where.y)});
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!well_formed[i] || !well_formed[j]) continue;
      if (options.all_pairs || box_gap(i, j) <= 0) exact(i, j);
      else deferred.emplace_back(i, j);
    }
  }
  for (const auto& [i, j] : deferred) {
    if (!report.closest_pair || box_gap(i, j) < report.closest_pair->gap) exact(i, j);
  }
  std::sort(report.pair_gaps.begin(), report.pair_gaps.end(),
            [](const PairGap& a, const PairGap& b) { return a.a < b.a || (a.a == b.a && a.b < b.b); });
  std::stable_sort(report.violations.begin(), report.violations.end(),
                   [](const Violation& a, const Violation& b) { return a.time < b.time; });
  return report;
}

}  // namespace cpsm
