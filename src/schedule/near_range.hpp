#pragma once
// Where two straight moves come closer than d (internal to the conflict finder): the parameter
// interval of one segment near another, in closed form.
#include <cpsm/geometry/vec2.hpp>

#include <algorithm>
#include <cmath>

namespace cpsm::detail {

/// The parameter interval [lo, hi] of [p0, p1] whose points are closer than d to segment [a, b],
/// if any, in closed form: the capsule around [a, b] is two discs and a rectangle, each cut by
/// the line in one interval, and their union is one interval because the capsule is convex.
/// With best_t, also the parameter of the point of [p0, p1] closest to [a, b].
inline bool near_interval(Vec2 p0, Vec2 p1, Vec2 a, Vec2 b, double d, double& lo, double& hi, double* best_t) {
  const Vec2 v = p1 - p0;
  double l = INFINITY, h = -INFINITY;
  auto add = [&](double x, double y) {
    x = std::max(x, 0.0);
    y = std::min(y, 1.0);
    if (x <= y) {
      l = std::min(l, x);
      h = std::max(h, y);
    }
  };
  auto disc = [&](Vec2 c) {  // |p0 + t v - c|^2 < d^2
    const Vec2 w = p0 - c;
    const double A = dot(v, v), B = 2 * dot(v, w), C = dot(w, w) - d * d;
    if (A == 0) {
      if (C < 0) add(0, 1);
      return;
    }
    const double disc = B * B - 4 * A * C;
    if (disc <= 0) return;
    const double root = std::sqrt(disc);
    add((-B - root) / (2 * A), (-B + root) / (2 * A));
  };
  disc(a);
  disc(b);
  const Vec2 ab = b - a;
  const double len = norm(ab);
  if (len > 0) {
    const Vec2 e = ab / len;
    // along(t) = dot(p0 + t v - a, e) in [0, len]; across(t) = cross(e, p0 + t v - a) in (-d, d).
    double x = -INFINITY, y = INFINITY;
    auto linear = [&](double c0, double c1, double min, double max) {  // min <= c0 + c1 t <= max
      if (c1 == 0) {
        if (c0 < min || c0 > max) x = INFINITY;
        return;
      }
      double t0 = (min - c0) / c1, t1 = (max - c0) / c1;
      if (t0 > t1) std::swap(t0, t1);
      x = std::max(x, t0);
      y = std::min(y, t1);
    };
    linear(dot(p0 - a, e), dot(v, e), 0.0, len);
    linear(cross(e, p0 - a), cross(e, v), -d, d);
    if (x < y) add(x, y);
  }
  if (!(l <= h)) return false;
  lo = l;
  hi = h;
  if (!best_t) return true;
  // The closest point: the distance along the line is convex and piecewise smooth; its minimum
  // is at an end, a projection of a or b, or the crossing.
  auto dist = [&](double t) { return point_segment_distance(lerp(p0, p1, t), a, b); };
  const double vv = dot(v, v);
  double candidates[5] = {0.0, 1.0};
  std::size_t count = 2;
  if (vv > 0) {
    candidates[count++] = std::clamp(dot(a - p0, v) / vv, 0.0, 1.0);
    candidates[count++] = std::clamp(dot(b - p0, v) / vv, 0.0, 1.0);
  }
  const double den = cross(v, ab);
  if (den != 0) {
    const double t = cross(a - p0, ab) / den;
    if (t >= 0 && t <= 1) candidates[count++] = t;
  }
  *best_t = 0;
  double best = INFINITY;
  for (std::size_t c = 0; c < count; ++c) {
    const double t = candidates[c];
    const double dd = dist(t);
    if (dd < best) {
      best = dd;
      *best_t = t;
    }
  }
  return true;
}

/// For one moving segment S(u) = s0 + u (s1 - s0) and another, W(t) = o0 + t (o1 - o0), u and t
/// in [0, 1], the lowest t of the other's points closer than d to S([u0, u1]), for many
/// sub-ranges [u0, u1] of one pair (the slices of a conflict zone), at one square root each.
///
/// With q(u) = S(u) - o0 and |W|^2 = w, the points of the other within d of S(u) are the chord
/// t in m(u) -+ h(u), m(u) = W.q(u) / w, h(u) = sqrt(w d^2 - (W x q(u))^2) / w (Lagrange's
/// identity), where m and W x q are linear in u. The chord's lower end m - h is convex in u, so
/// over [u0, u1] its minimum is at the one stationary point (found once per pair) clamped into
/// the range; its upper end m + h is concave, and the same holds for its maximum. The same set
/// as near_interval(o0, o1, S(u0), S(u1)) gives, which cuts a capsule for every sub-range.
class SweptNearRange {
 public:
  SweptNearRange() = default;
  /// The other segment must have length (a robot standing still is not a segment: use
  /// near_interval).
  SweptNearRange(Vec2 s0, Vec2 s1, Vec2 o0, Vec2 o1, double d) {
    const Vec2 c = s0 - o0, U = s1 - s0, W = o1 - o0;
    w_ = dot(W, W);
    r2_ = w_ * d * d;
    const double r = std::sqrt(r2_);
    alpha_ = cross(W, c);
    beta_ = cross(W, U);
    m0_ = dot(W, c) / w_;
    m1_ = dot(W, U) / w_;
    const double uu = dot(U, U);
    // Parallel (or S a point): the chord's width does not change with u, and m is linear.
    parallel_ = !(std::abs(beta_) > 1e-12 * std::sqrt(w_ * uu));
    if (parallel_) {
      feasible_lo_ = std::abs(alpha_) < r ? -INFINITY : INFINITY;
      feasible_hi_ = -feasible_lo_;
      return;
    }
    // |alpha + beta u| < r: the u whose chord is not empty.
    const double ua = (-r - alpha_) / beta_, ub = (r - alpha_) / beta_;
    feasible_lo_ = std::min(ua, ub);
    feasible_hi_ = std::max(ua, ub);
    // Stationary points: (m - h)' = 0 where beta z = -D sqrt(r^2 - z^2), z = alpha + beta u,
    // D = W.U; squared, z^2 = D^2 d^2 / |U|^2, with the sign that makes beta z and D opposite.
    const double D = dot(W, U);
    const double z = std::abs(D) * d / std::sqrt(uu);
    const double z_low = (D > 0) == (beta_ > 0) ? -z : z;
    u_low_ = (z_low - alpha_) / beta_;
    u_high_ = (-z_low - alpha_) / beta_;
  }

  /// Whether some point of the other within [0, 1] is closer than d to S([u0, u1]) (u0 <= u1,
  /// both in [0, 1]), and then the lowest such t.
  bool lowest(double u0, double u1, double& t) const {
    const double a = std::max(u0, feasible_lo_), b = std::min(u1, feasible_hi_);
    if (!(a <= b)) return false;
    double low, high;
    if (parallel_) {
      const double h = half_width(a);
      const double ma = m0_ + m1_ * a, mb = m0_ + m1_ * b;
      low = std::min(ma, mb) - h;
      high = std::max(ma, mb) + h;
    } else {
      const double u = std::clamp(u_low_, a, b);
      const double h = half_width(u), m = m0_ + m1_ * u;
      low = m - h;
      high = m + h;
      if (high <= 0) {  // the chord where the lower end is lowest lies below the segment: the highest upper end
        const double v = std::clamp(u_high_, a, b);
        high = m0_ + m1_ * v + half_width(v);
      }
    }
    // Open sets: a chord of width zero (a tangent) where the range is one u holds no point.
    if (a == b && !(low < high)) return false;
    if (low >= 1 || high <= 0) return false;
    t = std::max(low, 0.0);
    return true;
  }

 private:
  double half_width(double u) const {
    const double z = alpha_ + beta_ * u;
    return std::sqrt(std::max(0.0, r2_ - z * z)) / w_;
  }

  double w_ = 0, r2_ = 0, alpha_ = 0, beta_ = 0, m0_ = 0, m1_ = 0;
  double feasible_lo_ = 0, feasible_hi_ = 0, u_low_ = 0, u_high_ = 0;
  bool parallel_ = false;
};

}  // namespace cpsm::detail
