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

}  // namespace cpsm::detail
