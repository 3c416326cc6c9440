#include "safe_time.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <map>

namespace cpsm::detail {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BPoint = bg::model::d2::point_xy<double>;
using BBox = bg::model::box<BPoint>;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// One piece of a robot's motion: from (t0, a) to (t1, b) at constant velocity; a wait where
/// a == b (t0 may be -inf before the first knot, t1 +inf after the last).
struct Piece {
  std::size_t robot;
  double t0, t1;
  Vec2 a, b;
};

std::vector<Piece> pieces_of(const PlanFile& plan) {
  std::vector<Piece> out;
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const Trajectory& k = plan.robots[i].trajectory;
    out.push_back({i, -kInf, k.front().t, k.front().p, k.front().p});
    for (std::size_t n = 1; n < k.size(); ++n) {
      if (k[n].t == k[n - 1].t && k[n].p == k[n - 1].p) continue;
      out.push_back({i, k[n - 1].t, k[n].t, k[n - 1].p, k[n].p});
    }
    out.push_back({i, k.back().t, kInf, k.back().p, k.back().p});
  }
  return out;
}

/// The time a moving piece is at its point with parameter u in [0, 1].
double time_at(const Piece& p, double u) { return p.t0 + (p.t1 - p.t0) * u; }

/// The parameter of the point of [a, b] nearest q.
double param(Vec2 a, Vec2 b, Vec2 q) {
  const Vec2 d = b - a;
  const double l2 = dot(d, d);
  return l2 > 0 ? std::clamp(dot(q - a, d) / l2, 0.0, 1.0) : 0.0;
}

/// The smallest time gap between two pieces at the points they share (within `tol`), with
/// where and when; nothing when they share none.
struct Meeting {
  double gap, first, second;
  Vec2 where;
};

/// Time gap of the intervals [a0, a1] and [b0, b1] (0 where they overlap), the two times that
/// realise it.
Meeting interval_gap(double a0, double a1, double b0, double b1, Vec2 where) {
  if (a1 < b0) return {b0 - a1, a1, b0, where};
  if (b1 < a0) return {a0 - b1, a0, b1, where};
  const double t = std::max(a0, b0);
  return {0.0, t, t, where};
}

std::optional<Meeting> meet(const Piece& p, const Piece& q, double tol) {
  const bool p_waits = p.a == p.b, q_waits = q.a == q.b;
  if (p_waits && q_waits) {
    if (norm(p.a - q.a) > tol) return std::nullopt;
    return interval_gap(p.t0, p.t1, q.t0, q.t1, p.a);
  }
  if (p_waits || q_waits) {
    const Piece& wait = p_waits ? p : q;
    const Piece& move = p_waits ? q : p;
    const double u = param(move.a, move.b, wait.a);
    const Vec2 on = move.a + (move.b - move.a) * u;
    if (norm(on - wait.a) > tol) return std::nullopt;
    const double t = time_at(move, u);
    Meeting m = interval_gap(wait.t0, wait.t1, t, t, wait.a);
    if (!p_waits) std::swap(m.first, m.second);
    return m;
  }
  // Both moving: the common points of two segments (within tol) form one point or a stretch;
  // the time difference is linear along a stretch, so its least magnitude is at an end or 0.
  const Vec2 r = p.b - p.a, s = q.b - q.a;
  const double lr = norm(r), ls = norm(s);
  const double cross_rs = r.x * s.y - r.y * s.x;
  auto at_p = [&](double u) {
    const Vec2 x = p.a + r * u;
    const double w = param(q.a, q.b, x);
    return std::pair{norm(q.a + s * w - x), Meeting{std::abs(time_at(q, w) - time_at(p, u)), time_at(p, u), time_at(q, w), x}};
  };
  std::vector<double> candidates;
  if (std::abs(cross_rs) > 1e-12 * lr * ls) {
    // A crossing: the lines meet at one point, kept if it lies on both (within tol).
    const Vec2 d = q.a - p.a;
    const double u = (d.x * s.y - d.y * s.x) / cross_rs;
    candidates.push_back(std::clamp(u, 0.0, 1.0));
  }
  // A shared stretch (or a crossing at an end): the ends of either projected on the other.
  candidates.push_back(0.0);
  candidates.push_back(1.0);
  candidates.push_back(param(p.a, p.b, q.a));
  candidates.push_back(param(p.a, p.b, q.b));
  std::optional<Meeting> best;
  std::optional<std::pair<double, double>> signed_at;  // (u, signed gap) of a shared point
  for (const double u : candidates) {
    const auto [distance, m] = at_p(u);
    if (distance > tol) continue;
    const double signed_gap = m.second - m.first;
    if (signed_at && signed_at->second * signed_gap < 0) {
      // The order changes along the stretch: where the linear difference is 0, both pass at once.
      const double zero = signed_at->first + (u - signed_at->first) * signed_at->second / (signed_at->second - signed_gap);
      const double t = time_at(p, zero);
      return Meeting{0.0, t, t, p.a + r * zero};
    }
    if (signed_gap != 0) signed_at = {u, signed_gap};
    if (!best || m.gap < best->gap) best = m;
  }
  return best;
}

}  // namespace

std::vector<SafeTimeMiss> safe_time_misses(const PlanFile& plan, double safe_time, const std::vector<double>& tol) {
  const std::vector<Piece> pieces = pieces_of(plan);
  using Entry = std::pair<BBox, std::size_t>;
  std::vector<Entry> entries;
  entries.reserve(pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& p = pieces[k];
    const double pad = tol[p.robot];
    entries.push_back({BBox(BPoint(std::min(p.a.x, p.b.x) - pad, std::min(p.a.y, p.b.y) - pad),
                            BPoint(std::max(p.a.x, p.b.x) + pad, std::max(p.a.y, p.b.y) + pad)),
                       k});
  }
  const bgi::rtree<Entry, bgi::rstar<16>> tree(entries.begin(), entries.end());
  std::map<std::pair<std::size_t, std::size_t>, SafeTimeMiss> worst;
  std::vector<Entry> near;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& p = pieces[k];
    near.clear();
    tree.query(bgi::intersects(entries[k].first), std::back_inserter(near));
    for (const Entry& e : near) {
      const Piece& q = pieces[e.second];
      if (q.robot <= p.robot) continue;
      const auto m = meet(p, q, std::max(tol[p.robot], tol[q.robot]));
      if (!m) continue;
      // Times are compared with a slack of their own rounding and a part in 1e9 of ST.
      const double slack = 1e-9 * safe_time + 16 * std::numeric_limits<double>::epsilon() *
                                                   std::max({1.0, std::abs(m->first), std::abs(m->second)});
      if (!(m->gap < safe_time - slack)) continue;
      const auto key = std::pair{p.robot, q.robot};
      const auto it = worst.find(key);
      if (it == worst.end() || m->gap < it->second.gap) worst[key] = {p.robot, q.robot, m->where, m->first, m->second, m->gap};
    }
  }
  std::vector<SafeTimeMiss> out;
  for (const auto& [key, miss] : worst) out.push_back(miss);
  return out;
}

}  // namespace cpsm::detail
