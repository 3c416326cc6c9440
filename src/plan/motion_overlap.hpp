#pragma once
// When two moving discs overlap, in closed form (internal to the space-time planner; tested on
// its own). Both robots move piecewise linearly, so everything reduces to quadratics.
#include <cpsm/geometry/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace cpsm::detail {

using Interval = std::pair<double, double>;
inline constexpr double kForever = std::numeric_limits<double>::infinity();

/// One linear piece of a robot's motion: p(t) = p0 + v (t - t0) for t in [t0, t1] (t1 may be
/// infinite for a robot resting at its goal for ever).
struct Segment {
  double t0 = 0, t1 = 0;
  Vec2 p0, v;
  double radius = 0;
  std::uint32_t robot = 0;
};

/// The times in [s.t0, s.t1] at which s's disc comes within `reach` of the point p.
inline std::optional<Interval> unsafe_at(Vec2 p, const Segment& s, double reach) {
  const Vec2 d = s.p0 - p;
  const double a = dot(s.v, s.v), c = dot(d, d) - reach * reach;
  if (!(a > 0)) {
    if (c <= 0) return Interval{s.t0, s.t1};
    return std::nullopt;
  }
  const double b = 2 * dot(d, s.v), disc = b * b - 4 * a * c;
  if (!(disc > 0)) return std::nullopt;
  const double root = std::sqrt(disc);
  const double q = -0.5 * (b + (b >= 0 ? root : -root));
  double t1 = q / a, t2 = c / q;
  if (t1 > t2) std::swap(t1, t2);
  const double lo = std::max(s.t0, s.t0 + t1), hi = std::min(s.t1, s.t0 + t2);
  if (lo > hi) return std::nullopt;
  return Interval{lo, hi};
}

/// Whether the two segments' centres come closer than `reach` while both exist (the closest
/// approach of their relative linear motion over the common times).
inline bool segments_meet(const Segment& a, const Segment& b, double reach) {
  const double t0 = std::max(a.t0, b.t0), t1 = std::min(a.t1, b.t1);
  if (t0 > t1) return false;
  const Vec2 d0 = (a.p0 + a.v * (t0 - a.t0)) - (b.p0 + b.v * (t0 - b.t0)), w = a.v - b.v;
  const double ww = dot(w, w);
  const double tau = ww > 0 ? std::clamp(-dot(d0, w) / ww, 0.0, t1 - t0) : 0.0;
  const Vec2 d = d0 + w * tau;
  return dot(d, d) < reach * reach;
}

/// A piece of the planned robot's move along an edge, relative to its departure: at time
/// depart + tau in [ta, tb] it is at pa + v (tau - ta).
struct Piece {
  double ta = 0, tb = 0;
  Vec2 pa, v;
};

/// The roots in [0, 1] of |d0 + lambda e|^2 = r^2.
template <class F>
void crossings(Vec2 d0, Vec2 e, double r, F&& f) {
  const double a = dot(e, e), b = 2 * dot(d0, e), c = dot(d0, d0) - r * r;
  if (!(a > 0)) return;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return;
  const double root = std::sqrt(disc);
  for (double l : {(-b - root) / (2 * a), (-b + root) / (2 * a)}) {
    if (l >= 0 && l <= 1) f(l);
  }
}

/// The departure times at which the piece's disc comes within `reach` of the segment's: a
/// closed interval (the projection of a convex set), or nothing.
inline std::optional<Interval> unsafe_departures(const Piece& q, const Segment& s, double reach) {
  // u = depart - s.t0, sigma = time since departure. Relative position:
  // d(u, sigma) = K + A sigma - W u, with sigma in [ta, tb] and u + sigma in [0, T].
  const Vec2 K = q.pa - q.v * q.ta - s.p0, W = s.v, A = q.v - s.v;
  const double r2 = reach * reach;
  if (W.x == 0 && W.y == 0) {
    // The other rests: the times along the piece at which it is too close, then every
    // departure that puts one of them inside [t0, t1].
    double sa = q.ta, sb = q.tb;
    const Vec2 V = q.v;
    const double a = dot(V, V), c = dot(K, K) - r2;
    if (!(a > 0)) {
      if (c > 0) return std::nullopt;
    } else {
      const double b = 2 * dot(K, V), disc = b * b - 4 * a * c;
      if (disc < 0) return std::nullopt;
      const double root = std::sqrt(disc);
      sa = std::max(sa, (-b - root) / (2 * a));
      sb = std::min(sb, (-b + root) / (2 * a));
      if (sa > sb) return std::nullopt;
    }
    return Interval{s.t0 - sb, s.t1 - sa};
  }
  const double T = s.t1 - s.t0;
  if (!std::isfinite(T)) return std::nullopt;  // a moving segment is always finite
  double lo = kForever, hi = -kForever;
  auto d_at = [&](double u, double sigma) { return K + A * sigma - W * u; };
  auto consider = [&](double u) {
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  };
  // The parallelogram's vertices, in order around it.
  const double us[4] = {-q.ta, T - q.ta, T - q.tb, -q.tb};
  const double ss[4] = {q.ta, q.ta, q.tb, q.tb};
  for (int k = 0; k < 4; ++k) {
    const Vec2 d = d_at(us[k], ss[k]);
    if (dot(d, d) <= r2) consider(us[k]);
  }
  for (int k = 0; k < 4; ++k) {
    const int j = (k + 1) % 4;
    const Vec2 d0 = d_at(us[k], ss[k]), d1 = d_at(us[j], ss[j]);
    crossings(d0, d1 - d0, reach, [&](double l) { consider(us[k] + l * (us[j] - us[k])); });
  }
  // The ellipse's own extreme points in u, where they lie inside the parallelogram.
  const double m11 = -W.x, m12 = A.x, m21 = -W.y, m22 = A.y;
  const double det = m11 * m22 - m12 * m21;
  if (std::abs(det) > 1e-12 * (norm(W) * norm(A)) && det != 0) {
    const Vec2 g{m22 / det, -m12 / det}, row2{-m21 / det, m11 / det};
    const double gn = norm(g);
    for (double sign : {-1.0, 1.0}) {
      const Vec2 y = g * (sign * reach / gn) - K;
      const double u = dot(g, y), sigma = dot(row2, y);
      const double slack = 1e-12 * (std::abs(T) + q.tb + 1);
      if (sigma >= q.ta - slack && sigma <= q.tb + slack && u + sigma >= -slack && u + sigma <= T + slack) consider(u);
    }
  }
  if (lo > hi) return std::nullopt;
  return Interval{s.t0 + lo, s.t0 + hi};
}

/// The paper's safe time ST (Definition 8) as docs/FORMATS.md states it: two robots pass a point
/// their centres' paths share at least ST apart. `tol` is the distance within which two paths
/// count as sharing a point (the planner's pad: more than the verifier's slack).

/// The parameter in [0, 1] of the point of [a, b] nearest q.
inline double nearest_param(Vec2 a, Vec2 b, Vec2 q) {
  const Vec2 d = b - a;
  const double l2 = dot(d, d);
  return l2 > 0 ? std::clamp(dot(q - a, d) / l2, 0.0, 1.0) : 0.0;
}

/// The times at which s's centre is at its path's point nearest x, where that is within `tol`
/// of x: one time for a moving segment, its whole span for a resting one.
inline std::optional<Interval> passing_times(const Segment& s, Vec2 x, double tol) {
  if (!(dot(s.v, s.v) > 0)) {
    if (norm(s.p0 - x) > tol) return std::nullopt;
    return Interval{s.t0, s.t1};
  }
  const Vec2 p1 = s.p0 + s.v * (s.t1 - s.t0);
  const double w = nearest_param(s.p0, p1, x);
  if (norm(s.p0 + (p1 - s.p0) * w - x) > tol) return std::nullopt;
  const double t = s.t0 + (s.t1 - s.t0) * w;
  return Interval{t, t};
}

/// ST at a point: the times at which a robot may not be at p, because s passes p (or rests
/// there) less than st before or after.
inline std::optional<Interval> safe_time_at(Vec2 p, const Segment& s, double st, double tol) {
  const auto times = passing_times(s, p, tol);
  if (!times) return std::nullopt;
  return Interval{times->first - st, times->second + st};
}

/// The points of [a, b] where it may share a point with the path from c to d: its ends, the
/// projections of c and d, and where the lines cross (a shared stretch has its ends among these).
inline std::vector<double> shared_point_candidates(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  std::vector<double> u{0.0, 1.0, nearest_param(a, b, c), nearest_param(a, b, d)};
  const Vec2 r = b - a, s = d - c;
  const double cross_rs = r.x * s.y - r.y * s.x;
  if (std::abs(cross_rs) > 1e-12 * norm(r) * norm(s)) {
    const Vec2 e = c - a;
    u.push_back(std::clamp((e.x * s.y - e.y * s.x) / cross_rs, 0.0, 1.0));
  }
  return u;
}

/// ST along a piece of a move: the departure times at which the piece and s pass a point they
/// share less than st apart. The difference of their times is linear along a shared stretch, so
/// the extreme departures come from the candidate points.
inline std::optional<Interval> safe_time_departures(const Piece& q, const Segment& s, double st, double tol) {
  const Vec2 b = q.pa + q.v * (q.tb - q.ta);
  const Vec2 c = s.p0, d = dot(s.v, s.v) > 0 ? s.p0 + s.v * (s.t1 - s.t0) : s.p0;
  double lo = kForever, hi = -kForever;
  for (const double u : shared_point_candidates(q.pa, b, c, d)) {
    const Vec2 x = q.pa + (b - q.pa) * u;
    const auto times = passing_times(s, x, tol);
    if (!times) continue;
    const double sigma = q.ta + (q.tb - q.ta) * u;  // the piece is at x this long after departing
    lo = std::min(lo, times->first - sigma - st);
    hi = std::max(hi, times->second - sigma + st);
  }
  if (lo > hi) return std::nullopt;
  return Interval{lo, hi};
}

/// Whether the two segments pass a point their paths share less than st apart.
inline bool segments_miss_safe_time(const Segment& a, const Segment& b, double st, double tol) {
  const bool a_moves = dot(a.v, a.v) > 0;
  if (!a_moves) {
    const auto iv = safe_time_at(a.p0, b, st, tol);
    return iv && iv->first < a.t1 && a.t0 < iv->second;
  }
  const Piece piece{0.0, a.t1 - a.t0, a.p0, a.v};
  const auto departures = safe_time_departures(piece, b, st, tol);
  return departures && departures->first < a.t0 && a.t0 < departures->second;
}

}  // namespace cpsm::detail
