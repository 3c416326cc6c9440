#include <cpsm/verify/verify.hpp>

#include <cpsm/geometry/limits.hpp>
#include <cpsm/io/plan_file.hpp>

#include "closest_approach.hpp"
#include "safe_time.hpp"

// Boost.Geometry's union trips GCC 12's -Wmaybe-uninitialized inside its own headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <memory>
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
    case ViolationKind::kSafeTime: return "safe_time";
  }
  return "?";
}

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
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

}  // namespace

/// Exact smallest centre distance of two piecewise-linear motions, and when. One walk over both
/// knot lists (each sorted by time, as the plan checks require): the times of either's knots in
/// order, and at each the piece of each motion that contains it (the first knot after it, as a
/// binary search would find), so that every value is the one Motion::at gives.
std::pair<double, double> detail::closest_approach(const Trajectory& ta, const Trajectory& tb) {
  std::size_t ia = 0, ib = 0;  // pieces: knots [i, i + 1] contain the current time
  auto position = [](const Trajectory& k, std::size_t& i, double t) {
    if (t <= k.front().t) return k.front().p;
    if (t >= k.back().t) return k.back().p;
    while (i + 1 < k.size() && !(t < k[i + 1].t)) ++i;  // k[i + 1]: the first knot after t
    const Knot& b = k[i + 1];
    const Knot& a = k[i];
    if (b.t == a.t) return b.p;
    const double u = (t - a.t) / (b.t - a.t);
    return Vec2{a.p.x + (b.p.x - a.p.x) * u, a.p.y + (b.p.y - a.p.y) * u};
  };
  std::size_t na = 0, nb = 0;  // the next knot time of each to merge
  auto next_time = [&](double& t) {
    const bool more_a = na < ta.size(), more_b = nb < tb.size();
    if (!more_a && !more_b) return false;
    t = !more_b || (more_a && ta[na].t <= tb[nb].t) ? ta[na].t : tb[nb].t;
    while (na < ta.size() && ta[na].t == t) ++na;
    while (nb < tb.size() && tb[nb].t == t) ++nb;
    return true;
  };
  double t0 = 0;
  next_time(t0);
  double best = kInf, when = t0;
  auto consider = [&](double d, double t) {
    if (d < best) {
      best = d;
      when = t;
    }
  };
  Vec2 pa0 = position(ta, ia, t0), pb0 = position(tb, ib, t0);
  consider(std::hypot(pa0.x - pb0.x, pa0.y - pb0.y), t0);
  for (double t1 = 0; next_time(t1); t0 = t1) {
    const double dt = t1 - t0;
    // Inside (t0, t1) both move linearly, so the relative position is linear too.
    const Vec2 pa1 = position(ta, ia, t1), pb1 = position(tb, ib, t1);
    const Vec2 rel0{pa0.x - pb0.x, pa0.y - pb0.y};
    const Vec2 rel1{pa1.x - pb1.x, pa1.y - pb1.y};
    const Vec2 dv{rel1.x - rel0.x, rel1.y - rel0.y};
    const double dv2 = dv.x * dv.x + dv.y * dv.y;
    double u = dv2 > 0 ? -(rel0.x * dv.x + rel0.y * dv.y) / dv2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    consider(std::hypot(rel0.x + dv.x * u, rel0.y + dv.y * u), t0 + u * dt);
    pa0 = pa1;
    pb0 = pb1;
  }
  return {best, when};
}

namespace {

/// A ring edge, for distances to a polygon's boundary.
struct Edge {
  Vec2 a, b;
};

double point_edge_distance(Vec2 p, const Edge& e) {
  const Vec2 v{e.b.x - e.a.x, e.b.y - e.a.y};
  const double l2 = v.x * v.x + v.y * v.y;
  const double u = l2 > 0 ? std::clamp(((p.x - e.a.x) * v.x + (p.y - e.a.y) * v.y) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - e.a.x - v.x * u, p.y - e.a.y - v.y * u);
}

/// The largest distance to the edges over the segment [p, q], which lies on one side of them
/// (wholly inside a polygon, or wholly outside the boundary): its depth. Each point-to-edge
/// distance is convex along the segment, so on an interval it is at most the larger of its end
/// values; branch and bound on that bound converges to the exact maximum. Returns the depth
/// found (a lower bound), an upper bound within `eps` of it, and the parameter where.
struct DepthResult {
  double depth = 0, upper = 0, t = 0;
};
DepthResult max_edge_distance(Vec2 p, Vec2 q, const std::vector<Edge>& all_edges, double eps) {
  const BSegment piece(bp(p), bp(q));
  auto at = [&](double t) { return Vec2{p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t}; };
  // Only edges that can be the nearest somewhere on the piece matter: those no farther from
  // the piece than the smallest max-of-end-distances bound.
  double bound0 = kInf;
  std::size_t argmin = 0;
  for (std::size_t e = 0; e < all_edges.size(); ++e) {
    const double b = std::max(point_edge_distance(p, all_edges[e]), point_edge_distance(q, all_edges[e]));
    if (b < bound0) {
      bound0 = b;
      argmin = e;
    }
  }
  std::vector<Edge> edges;
  for (std::size_t e = 0; e < all_edges.size(); ++e) {
    const Edge& ed = all_edges[e];
    if (e == argmin || bg::distance(piece, BSegment(bp(ed.a), bp(ed.b))) <= bound0 * (1 + 1e-12)) edges.push_back(ed);
  }
  if (edges.empty()) return {};
  struct Interval {
    double ta, tb;
    std::vector<double> fa, fb;
  };
  auto eval = [&](double t, std::vector<double>& f) {
    const Vec2 x = at(t);
    f.resize(edges.size());
    double m = kInf;
    for (std::size_t e = 0; e < edges.size(); ++e) m = std::min(m, f[e] = point_edge_distance(x, edges[e]));
    return m;
  };
  auto upper_of = [&](const Interval& in) {
    double u = kInf;
    for (std::size_t e = 0; e < edges.size(); ++e) u = std::min(u, std::max(in.fa[e], in.fb[e]));
    return u;
  };
  DepthResult best;
  Interval root{0.0, 1.0, {}, {}};
  const double f0 = eval(0.0, root.fa), f1 = eval(1.0, root.fb);
  best.depth = std::max(f0, f1);
  best.t = f0 >= f1 ? 0.0 : 1.0;
  std::vector<Interval> stack{std::move(root)};
  double unresolved = best.depth;  // largest upper bound of intervals dropped unrefined
  int budget = 20000;
  while (!stack.empty()) {
    Interval in = std::move(stack.back());
    stack.pop_back();
    const double u = upper_of(in);
    if (u <= best.depth + eps) continue;
    if (--budget < 0 || in.tb - in.ta < 1e-15) {
      unresolved = std::max(unresolved, u);
      continue;
    }
    const double tm = 0.5 * (in.ta + in.tb);
    std::vector<double> fm;
    const double m = eval(tm, fm);
    if (m > best.depth) {
      best.depth = m;
      best.t = tm;
    }
    stack.push_back({in.ta, tm, std::move(in.fa), fm});
    stack.push_back({tm, in.tb, std::move(fm), std::move(in.fb)});
  }
  best.upper = std::max(best.depth + eps, unresolved);
  return best;
}

/// The parts of the segment [a, b] that lie in `area` (intersection) or outside it
/// (difference), as sub-segments (pairs of end points).
template <bool Inside>
std::vector<std::pair<Vec2, Vec2>> pieces(Vec2 a, Vec2 b, const BPolygon& area) {
  bg::model::multi_linestring<BLine> out;
  const BLine line{bp(a), bp(b)};
  if constexpr (Inside) {
    bg::intersection(line, area, out);
  } else {
    bg::difference(line, area, out);
  }
  std::vector<std::pair<Vec2, Vec2>> result;
  for (const BLine& l : out) {
    for (std::size_t k = 0; k + 1 < l.size(); ++k) {
      result.push_back({{l[k].x(), l[k].y()}, {l[k + 1].x(), l[k + 1].y()}});
    }
  }
  return result;
}

double param_on(Vec2 a, Vec2 b, Vec2 p) {
  const Vec2 v{b.x - a.x, b.y - a.y};
  const double l2 = v.x * v.x + v.y * v.y;
  return l2 > 0 ? std::clamp(((p.x - a.x) * v.x + (p.y - a.y) * v.y) / l2, 0.0, 1.0) : 0.0;
}

/// The least signed distance from the segment [a, b] to a region (negative inside: the depth)
/// and where along the segment; `upper_depth` bounds the depth (-distance) from above, so that
/// the decision errs towards failing where the search for the deepest point stopped short.
struct SignedDistance {
  double distance = kInf;
  double u = 0;
  double upper_depth = 0;
};

std::vector<Edge> edges_of(const BPolygon& poly) {
  std::vector<Edge> edges;
  auto add = [&](const auto& ring) {
    for (std::size_t k = 0; k + 1 < ring.size(); ++k) {
      edges.push_back({{ring[k].x(), ring[k].y()}, {ring[k + 1].x(), ring[k + 1].y()}});
    }
  };
  add(poly.outer());
  for (const auto& inner : poly.inners()) add(inner);
  return edges;
}

/// The nearest point of [a, b] to the edges, as a parameter, and the distance (ties: the first
/// edge in order).
/// Keeps in (best, u) the nearer of what they hold and edge e's nearest point of [a, b].
void consider_edge(Vec2 a, Vec2 b, const Edge& e, double& best, double& u) {
  const double t = closest_param(a, b, e.a, e.b);
  const Vec2 p{a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
  const double d = point_edge_distance(p, e);
  if (d < best) {
    best = d;
    u = t;
  }
}

std::pair<double, double> nearest_to_edges(Vec2 a, Vec2 b, const std::vector<Edge>& edges) {
  double best = kInf, u = 0;
  for (const Edge& e : edges) consider_edge(a, b, e, best, u);
  return {best, u};
}

/// A polygon's edges, behind an R-tree when there are many (a maze's walls united are one
/// polygon of thousands of edges, met by every trajectory segment).
struct EdgeSet {
  using EdgeBox = bg::model::box<BPoint>;
  using Tree = bgi::rtree<std::pair<EdgeBox, std::uint32_t>, bgi::rstar<16>>;
  static constexpr std::size_t kIndexFrom = 64;
  std::vector<Edge> edges;
  EdgeBox box;
  std::shared_ptr<const Tree> tree;  // when edges.size() >= kIndexFrom

  explicit EdgeSet(std::vector<Edge> all) : edges(std::move(all)) {
    std::vector<std::pair<EdgeBox, std::uint32_t>> boxes;
    box = EdgeBox(BPoint(kInf, kInf), BPoint(-kInf, -kInf));
    for (std::uint32_t k = 0; k < edges.size(); ++k) {
      const Edge& e = edges[k];
      const EdgeBox b(BPoint(std::min(e.a.x, e.b.x), std::min(e.a.y, e.b.y)),
                      BPoint(std::max(e.a.x, e.b.x), std::max(e.a.y, e.b.y)));
      bg::expand(box, b);
      boxes.push_back({b, k});
    }
    if (edges.size() >= kIndexFrom) tree = std::make_shared<Tree>(boxes.begin(), boxes.end());
  }

  /// As nearest_to_edges over all the edges, same result: the edges are searched in growing
  /// boxes around the segment, and an edge at distance d has its box within d of the
  /// segment's, so once the best found is within the box's reach no edge outside can beat it.
  std::pair<double, double> nearest(Vec2 a, Vec2 b) const {
    if (!tree) return nearest_to_edges(a, b, edges);
    const EdgeBox seg(BPoint(std::min(a.x, b.x), std::min(a.y, b.y)), BPoint(std::max(a.x, b.x), std::max(a.y, b.y)));
    const double extent = std::max(box.max_corner().x() - box.min_corner().x(), box.max_corner().y() - box.min_corner().y());
    double reach = std::max({bg::distance(seg, box), distance(a, b), extent / 1024, 1e-300});
    std::vector<std::pair<EdgeBox, std::uint32_t>> hits;
    std::vector<std::uint32_t> order;
    for (;;) {
      const EdgeBox grown(BPoint(seg.min_corner().x() - reach, seg.min_corner().y() - reach),
                          BPoint(seg.max_corner().x() + reach, seg.max_corner().y() + reach));
      hits.clear();
      tree->query(bgi::intersects(grown), std::back_inserter(hits));
      const bool everything = bg::covered_by(box, grown);
      order.clear();
      for (const auto& h : hits) order.push_back(h.second);
      std::sort(order.begin(), order.end());  // ties as in edge order
      double best = kInf, u = 0;
      for (std::uint32_t k : order) consider_edge(a, b, edges[k], best, u);
      if (everything || best <= reach) return {best, u};
      reach *= 4;
    }
  }

  /// Whether p lies inside the polygon (an odd number of edges cross the ray to its right),
  /// for a point not within `margin` of any edge, where the count is unambiguous.
  bool contains(Vec2 p) const {
    std::size_t crossings = 0;
    auto count = [&](const Edge& e) {
      if ((e.a.y > p.y) == (e.b.y > p.y)) return;
      const double x = e.a.x + (p.y - e.a.y) * (e.b.x - e.a.x) / (e.b.y - e.a.y);
      if (x > p.x) ++crossings;
    };
    if (!tree) {
      for (const Edge& e : edges) count(e);
    } else {
      const EdgeBox ray(BPoint(p.x, p.y), BPoint(std::max(p.x, box.max_corner().x()) + 1, p.y));
      for (auto it = tree->qbegin(bgi::intersects(ray)); it != tree->qend(); ++it) count(edges[it->second]);
    }
    return crossings % 2 == 1;
  }
};

/// A polygonal obstacle (a union of obstacles that touch or overlap) and its edges.
struct PolygonObstacle {
  BPolygon polygon;
  EdgeSet edges{{}};
  bg::model::box<BPoint> box;
  std::vector<std::size_t> sources;  ///< indices into the plan's obstacles
  /// The parts would not unite (a Boost.Geometry failure): `polygon` is their hull, only for
  /// telling that a point robot near them cannot be verified.
  bool union_failed = false;
};

/// Whether [a, b] meets the polygon (touching included), knowing its distance d to the edges:
/// clear of the edges by more than `eps`, the segment lies wholly inside or wholly outside, and
/// one point decides (indexed); closer, Boost.Geometry decides.
bool meets(Vec2 a, Vec2 b, double d, double eps, const BPolygon& polygon, const EdgeSet& edges) {
  if (d > eps && d > 0) return edges.contains(a);
  return a == b ? bg::covered_by(bp(a), polygon) : bg::intersects(BSegment(bp(a), bp(b)), polygon);
}

SignedDistance to_obstacle(Vec2 a, Vec2 b, const PolygonObstacle& ob, double eps) {
  SignedDistance sd;
  const bool point = a == b;
  const auto [d, u] = ob.edges.nearest(a, b);
  const bool enters = meets(a, b, d, eps, ob.polygon, ob.edges);
  if (!enters) return {d, u, -d};
  sd = {0.0, u, 0.0};  // touching at least
  const auto inside = point ? std::vector<std::pair<Vec2, Vec2>>{{a, a}} : pieces<true>(a, b, ob.polygon);
  for (const auto& [p, q] : inside) {
    const DepthResult r = max_edge_distance(p, q, ob.edges.edges, eps);
    sd.upper_depth = std::max(sd.upper_depth, r.upper);
    if (-r.depth < sd.distance) {
      sd.distance = -r.depth;
      sd.u = param_on(a, b, Vec2{p.x + (q.x - p.x) * r.t, p.y + (q.y - p.y) * r.t});
    }
  }
  return sd;
}

/// The least signed distance from [a, b] to the outside of the boundary (negative outside).
SignedDistance to_boundary_wall(Vec2 a, Vec2 b, const BPolygon& boundary, const EdgeSet& edges, double eps) {
  const bool point = a == b;
  const auto [d, u] = edges.nearest(a, b);
  // Inside: covered by the boundary, which clear of its edges is "the point is inside".
  const bool inside = d > eps && d > 0 ? edges.contains(a)
                      : point          ? bg::covered_by(bp(a), boundary)
                                       : bg::covered_by(BLine{bp(a), bp(b)}, boundary);
  if (inside) return {d, u, -d};
  SignedDistance sd{0.0, u, 0.0};
  const auto outside = point ? std::vector<std::pair<Vec2, Vec2>>{{a, a}} : pieces<false>(a, b, boundary);
  for (const auto& [p, q] : outside) {
    const DepthResult r = max_edge_distance(p, q, edges.edges, eps);
    sd.upper_depth = std::max(sd.upper_depth, r.upper);
    if (-r.depth < sd.distance) {
      sd.distance = -r.depth;
      sd.u = param_on(a, b, Vec2{p.x + (q.x - p.x) * r.t, p.y + (q.y - p.y) * r.t});
    }
  }
  return sd;
}

/// The Morton (Z-order) code of a cell: the bits of x and y interleaved.
std::uint64_t morton(std::uint32_t x, std::uint32_t y) {
  auto spread = [](std::uint64_t v) {
    v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
    v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
    v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    v = (v | (v << 1)) & 0x5555555555555555ull;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

/// Groups the polygonal obstacles whose boxes meet and unites each group (Boost.Geometry
/// union_): obstacles that touch or overlap are one obstacle, so a point robot cannot pass
/// along the edge two of them share. Every part is checked on its own as well, which decides
/// every disc of radius above the tolerance (a disc overlaps a union exactly when it overlaps
/// one of its parts); so without point robots only groups of up to kUniteAlways parts are
/// united (for the depth of an overlap), and a thousand crossing slivers are not.
std::vector<PolygonObstacle> united(std::vector<std::pair<BPolygon, std::size_t>> polygons, double tol,
                                    bool point_robots) {
  constexpr std::size_t kUniteAlways = 64, kUniteOneByOne = 256;
  const std::size_t n = polygons.size();
  std::vector<bg::model::box<BPoint>> boxes(n);
  for (std::size_t i = 0; i < n; ++i) boxes[i] = bg::return_envelope<bg::model::box<BPoint>>(polygons[i].first);
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<std::size_t> by_x(n);
  std::iota(by_x.begin(), by_x.end(), 0);
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) {
    return boxes[a].min_corner().x() < boxes[b].min_corner().x();
  });
  for (std::size_t k = 0; k < n; ++k) {
    const auto& a = boxes[by_x[k]];
    for (std::size_t l = k + 1; l < n && boxes[by_x[l]].min_corner().x() <= a.max_corner().x() + tol; ++l) {
      const auto& b = boxes[by_x[l]];
      if (b.min_corner().y() <= a.max_corner().y() + tol && a.min_corner().y() <= b.max_corner().y() + tol &&
          bg::distance(polygons[by_x[k]].first, polygons[by_x[l]].first) <= tol) {
        parent[find(by_x[l])] = find(by_x[k]);
      }
    }
  }
  std::vector<std::vector<std::size_t>> groups(n);
  for (std::size_t i = 0; i < n; ++i) groups[find(i)].push_back(i);
  std::vector<PolygonObstacle> out;
  auto add = [&](BPolygon poly, std::vector<std::size_t> sources, bool unverified) {
    PolygonObstacle o;
    o.edges = EdgeSet(edges_of(poly));
    o.box = bg::return_envelope<bg::model::box<BPoint>>(poly);
    o.polygon = std::move(poly);
    o.sources = std::move(sources);
    o.union_failed = unverified;
    out.push_back(std::move(o));
  };
  using Multi = bg::model::multi_polygon<BPolygon>;
  // Boost.Geometry's union can fail on degenerate contacts (collinear edges meeting at a
  // vertex) and drop a part: the result must hold every vertex of every part.
  auto holds_all = [&](const Multi& result, const std::vector<std::size_t>& group) {
    std::vector<EdgeSet> sets;
    std::vector<bg::model::box<BPoint>> boxes_of;
    for (const BPolygon& poly : result) {
      sets.emplace_back(edges_of(poly));
      boxes_of.push_back(bg::return_envelope<bg::model::box<BPoint>>(poly));
    }
    for (std::size_t i : group) {
      for (const BPoint& v : polygons[i].first.outer()) {
        const Vec2 p{v.x(), v.y()};
        bool held = false;
        for (std::size_t k = 0; k < sets.size() && !held; ++k) {
          if (bg::distance(v, boxes_of[k]) > tol) continue;
          held = sets[k].nearest(p, p).first <= tol || sets[k].contains(p);
        }
        if (!held) return false;
      }
    }
    return true;
  };
  for (const auto& group : groups) {
    if (group.empty()) continue;
    std::vector<std::size_t> sources;
    for (std::size_t i : group) sources.push_back(polygons[i].second);
    if (group.size() == 1) {
      add(polygons[group[0]].first, sources, false);
      continue;
    }
    if (!point_robots && group.size() > kUniteAlways) {
      for (std::size_t i : group) add(polygons[i].first, {polygons[i].second}, false);
      continue;
    }
    // United pairwise, level by level, neighbours first: the group in Morton order of the boxes'
    // centres, so that each union meets parts near each other and the cost stays near linear.
    std::vector<std::pair<std::uint64_t, std::size_t>> order;
    {
      bg::model::box<BPoint> all = boxes[group[0]];
      for (std::size_t i : group) bg::expand(all, boxes[i]);
      const double w = std::max(all.max_corner().x() - all.min_corner().x(), 1e-300);
      const double h = std::max(all.max_corner().y() - all.min_corner().y(), 1e-300);
      for (std::size_t i : group) {
        BPoint c;
        bg::centroid(boxes[i], c);
        const auto cell = [](double f) {
          return static_cast<std::uint32_t>(std::clamp(f, 0.0, 1.0) * 65535.0);
        };
        order.push_back({morton(cell((c.x() - all.min_corner().x()) / w), cell((c.y() - all.min_corner().y()) / h)), i});
      }
      std::sort(order.begin(), order.end());
    }
    std::vector<Multi> level;
    for (const auto& [code, i] : order) level.push_back(Multi{polygons[i].first});
    while (level.size() > 1) {
      std::vector<Multi> up((level.size() + 1) / 2);
      for (std::size_t k = 0; k < level.size() / 2; ++k) bg::union_(level[2 * k], level[2 * k + 1], up[k]);
      if (level.size() % 2 == 1) up.back() = std::move(level.back());
      level = std::move(up);
    }
    Multi whole = std::move(level.front());
    if (!holds_all(whole, group) && group.size() <= kUniteOneByOne) {  // once more, one part at a time
      whole.clear();
      for (std::size_t i : group) {
        Multi next;
        bg::union_(whole, Multi{polygons[i].first}, next);
        whole = std::move(next);
      }
    }
    const bool failed = !holds_all(whole, group);
    // The parts themselves are always checked too, so that a union that lost one cannot hide
    // an overlap with it; the union adds what only it can show (a point robot passing along the
    // edge two parts share, the full depth inside).
    if (!failed) {
      for (BPolygon& poly : whole) add(std::move(poly), sources, false);
    } else {
      // Not united: point robots near these parts cannot be verified (reported as such).
      BPolygon hull;
      bg::model::multi_point<BPoint> points;
      for (std::size_t i : group) {
        for (const BPoint& v : polygons[i].first.outer()) points.push_back(v);
      }
      bg::convex_hull(points, hull);
      add(std::move(hull), sources, true);
    }
    for (std::size_t i : group) add(polygons[i].first, {polygons[i].second}, false);
  }
  return out;
}

std::string obstacle_name(const std::vector<std::size_t>& sources) {
  if (sources.size() == 1) return fmt::format("obstacles[{}]", sources[0]);
  std::string list;
  for (std::size_t i : sources) list += (list.empty() ? "" : ", ") + std::to_string(i);
  return fmt::format("obstacles[{}] (touching: one obstacle)", list);
}

/// The verifier's own measure of a plan's scale: the extent of everything in it that a robot
/// inside the bounds can reach (obstacles, boundary, starts, goals, every knot, clipped to the
/// bounds, where every centre must stay) or its largest radius, and the largest coordinate of
/// that, so that its tolerance follows the scene, not the bounds nor geometry far outside them.
std::pair<double, double> plan_scale(const PlanFile& plan) {
  const Box& bounds = plan.workspace.bounds;
  double lo_x = kInf, lo_y = kInf, hi_x = -kInf, hi_y = -kInf, magnitude = 0, longest = 0;
  auto add = [&](Vec2 p) {
    p = {std::clamp(p.x, bounds.min.x, bounds.max.x), std::clamp(p.y, bounds.min.y, bounds.max.y)};
    lo_x = std::min(lo_x, p.x);
    lo_y = std::min(lo_y, p.y);
    hi_x = std::max(hi_x, p.x);
    hi_y = std::max(hi_y, p.y);
    magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y)});
  };
  auto reachable = [&](const Box& b) {
    return !(b.max.x < bounds.min.x || b.min.x > bounds.max.x || b.max.y < bounds.min.y || b.min.y > bounds.max.y);
  };
  for (const Shape& s : plan.workspace.obstacles) {
    const Box b = bounding_box(s);
    if (!reachable(b)) continue;
    if (const auto* poly = std::get_if<PolygonShape>(&s)) {
      for (const Vec2& p : poly->points) add(p);
    } else {
      add(b.min);
      add(b.max);
    }
  }
  if (plan.workspace.boundary) {
    for (const Vec2& p : *plan.workspace.boundary) add(p);
  }
  for (const PlanRobot& r : plan.robots) {
    longest = std::max(longest, r.radius);
    add(r.start);
    add(r.goal);
    for (const Knot& k : r.trajectory) add(k.p);
  }
  const double extent = std::max({hi_x - lo_x, hi_y - lo_y, longest, 0.0});
  return {extent, magnitude};
}

}  // namespace

namespace {

/// One verification: the plan, the tolerance, the report being filled.
struct Check {
  const PlanFile& plan;
  const VerifyOptions& options;
  double tol = 0, depth_eps = 0;  ///< the scene's (the polygons' union)
  VerifyReport& report;
  std::vector<double> robot_tol = {};  ///< per robot: the scene's, at most a part of its radius
  double rounding = 0;                 ///< the rounding of the plan's largest coordinate

  void add(Violation v) {
    if (report.violations.size() < options.max_violations) report.violations.push_back(std::move(v));
  }

  /// Start, goal, bounds, speed and acceleration of robot i's trajectory.
  void motion(std::size_t i) {
    const double tol = robot_tol[i];
    const Box& bounds = plan.workspace.bounds;
    const PlanRobot& r = plan.robots[i];
    const Trajectory& k = r.trajectory;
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
      if (kn.p.x < bounds.min.x - tol || kn.p.x > bounds.max.x + tol || kn.p.y < bounds.min.y - tol ||
          kn.p.y > bounds.max.y + tol) {
        add({ViolationKind::kBounds, {r.name}, kn.t, kn.p, 0,
             fmt::format("{} is outside the bounds at t={} ({}, {})", r.name, kn.t, kn.p.x, kn.p.y)});
      }
      if (n == 0) continue;
      const Knot& a = k[n - 1];
      const double dt = kn.t - a.t;
      const double len = std::hypot(kn.p.x - a.p.x, kn.p.y - a.p.y);
      // Compared as distances (len against speed * dt), never divided by a tiny dt.
      if (len > r.max_speed * dt * (1 + 1e-9) + tol) {
        const double speed = dt > 0 ? len / dt : kInf;
        add({ViolationKind::kSpeed, {r.name}, a.t, a.p, speed - r.max_speed,
             dt > 0 ? fmt::format("{} moves at {} > max_speed {} from t={} to t={}", r.name, speed,
                                  r.max_speed, a.t, kn.t)
                    : fmt::format("{} jumps {} in no time at t={}", r.name, len, a.t)});
      }
      if (dt == 0) continue;
      const double speed = len / dt;
      if (r.max_accel) {
        // |v - v_prev| <= a (dt_prev + dt) / 2, multiplied through by dt.
        const double allowed = *r.max_accel * 0.5 * (prev_dt + dt) * (1 + 1e-6);
        if (std::abs(len - prev_speed * dt) > allowed * dt + tol) {
          add({ViolationKind::kAcceleration, {r.name}, a.t, a.p, std::abs(speed - prev_speed),
               fmt::format("{} changes speed from {} to {} at t={}, more than max_accel {} allows",
                           r.name, prev_speed, speed, a.t, *r.max_accel)});
        }
      }
      prev_speed = speed;
      prev_dt = dt;
    }
    if (r.max_accel && prev_speed * prev_dt > *r.max_accel * 0.5 * prev_dt * prev_dt * (1 + 1e-6) + tol) {
      add({ViolationKind::kAcceleration, {r.name}, k.back().t, k.back().p, prev_speed,
           fmt::format("{} stops from speed {} at its goal at t={}, more than max_accel {} allows",
                       r.name, prev_speed, k.back().t, *r.max_accel)});
    }

  }

  /// The obstacles as the verifier sees them: circles exactly, polygons united where they touch
  /// (so that no robot slips between touching pieces), behind an R-tree, and the boundary.
  struct Obstacles {
    std::vector<std::pair<Vec2, double>> circles;  // centre, radius
    std::vector<std::size_t> circle_sources;
    std::vector<PolygonObstacle> polygons;
    bgi::rtree<std::pair<bg::model::box<BPoint>, std::size_t>, bgi::rstar<16>> tree;
    std::optional<BPolygon> boundary;
    EdgeSet boundary_edges{{}};
  };

  Obstacles obstacles_of() const {
    Obstacles o;
    std::vector<std::pair<BPolygon, std::size_t>> polygons;
    for (std::size_t i = 0; i < plan.workspace.obstacles.size(); ++i) {
      const Shape& s = plan.workspace.obstacles[i];
      if (const auto* c = std::get_if<CircleShape>(&s)) {
        o.circles.push_back({c->center, c->radius});
        o.circle_sources.push_back(i);
      } else if (const auto* r = std::get_if<RectangleShape>(&s)) {
        polygons.push_back({polygon_of({r->min, {r->max.x, r->min.y}, r->max, {r->min.x, r->max.y}}), i});
      } else {
        polygons.push_back({polygon_of(std::get<PolygonShape>(s).points), i});
      }
    }
    const bool point_robots =
        std::any_of(plan.robots.begin(), plan.robots.end(), [&](const PlanRobot& r) { return r.radius <= tol; });
    o.polygons = united(std::move(polygons), tol, point_robots);
    std::vector<std::pair<bg::model::box<BPoint>, std::size_t>> boxes;
    for (std::size_t k = 0; k < o.polygons.size(); ++k) boxes.push_back({o.polygons[k].box, k});
    o.tree = decltype(o.tree)(boxes.begin(), boxes.end());
    if (plan.workspace.boundary) {
      o.boundary = polygon_of(*plan.workspace.boundary);
      o.boundary_edges = EdgeSet(edges_of(*o.boundary));
    }
    return o;
  }

  /// Robot i against the obstacles and the boundary, segment by segment, by signed distance
  /// (negative inside).
  void obstacles(std::size_t i, const Obstacles& o) {
    const double tol = robot_tol[i], depth_eps = tol / 8;
    const PlanRobot& r = plan.robots[i];
    const Trajectory& k = r.trajectory;
    const auto& circles = o.circles;
    const auto& circle_sources = o.circle_sources;
    const auto& obstacles = o.polygons;
    const auto& obstacle_tree = o.tree;
    const auto& boundary = o.boundary;
    const auto& boundary_edges = o.boundary_edges;
    std::vector<std::pair<double, std::size_t>> candidates;  // box distance, obstacle
  for (std::size_t n = 0; n < k.size(); ++n) {
    const Vec2 a = n == 0 ? k[0].p : k[n - 1].p, b = k[n].p;
    if (n > 0 && a == b) continue;
    const double t0 = n == 0 ? k[0].t : k[n - 1].t, t1 = k[n].t;
    auto report_obstacle = [&](double clearance, double upper_overlap, double u, const std::string& what) {
      if (clearance < report.min_obstacle_clearance) {
        report.min_obstacle_clearance = clearance;
        report.min_obstacle_robot = r.name;
      }
      if (-clearance > tol || upper_overlap > tol) {
        const double t = t0 + (t1 - t0) * u;
        const Vec2 where{a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u};
        add({ViolationKind::kObstacle, {r.name}, t, where, -clearance,
             fmt::format("{} overlaps {} by {:.6g} at t={:.6g} near ({:.6g}, {:.6g})", r.name, what,
                         -clearance, t, where.x, where.y)});
      }
    };
    const bg::model::box<BPoint> seg_box(BPoint(std::min(a.x, b.x), std::min(a.y, b.y)),
                                         BPoint(std::max(a.x, b.x), std::max(a.y, b.y)));
    for (std::size_t c = 0; c < circles.size(); ++c) {
      const auto [centre, radius] = circles[c];
      const double u = param_on(a, b, centre);
      const double d = std::hypot(a.x + (b.x - a.x) * u - centre.x, a.y + (b.y - a.y) * u - centre.y) - radius;
      report_obstacle(d - r.radius, -(d - r.radius), u, fmt::format("obstacles[{}]", circle_sources[c]));
    }
    // The obstacles in order of their boxes' distance from the segment's, until one is too far
    // to be a violation or the smallest clearance (and so are all after it). Once a clearance is
    // known, only the boxes within it (or the tolerance) can matter: those come from a range
    // query on the segment's box grown by that much and are sorted here, which gives the same
    // obstacles in the same order as the nearest query, without ranking thousands of others
    // (a maze's walls are thousands of parts) for every segment.
    candidates.clear();
    if (std::isfinite(report.min_obstacle_clearance)) {
      const double pad = std::max(tol, report.min_obstacle_clearance) + r.radius + tol;
      const bg::model::box<BPoint> grown(BPoint(seg_box.min_corner().x() - pad, seg_box.min_corner().y() - pad),
                                         BPoint(seg_box.max_corner().x() + pad, seg_box.max_corner().y() + pad));
      for (auto it = obstacle_tree.qbegin(bgi::intersects(grown)); it != obstacle_tree.qend(); ++it) {
        candidates.push_back({bg::distance(seg_box, it->first), it->second});
      }
      std::sort(candidates.begin(), candidates.end());
    } else {
      for (auto it = obstacle_tree.qbegin(bgi::nearest(seg_box, static_cast<unsigned>(obstacles.size())));
           it != obstacle_tree.qend(); ++it) {
        candidates.push_back({bg::distance(seg_box, it->first), it->second});  // the first segment only
      }
    }
    for (const auto& [box_distance, index] : candidates) {
      const PolygonObstacle& ob = obstacles[index];
      const double lower = box_distance - r.radius;
      if (lower > tol && lower > report.min_obstacle_clearance) break;
      if (ob.union_failed) {
        if (r.radius <= tol && lower <= tol) {
          add({ViolationKind::kObstacle, {r.name}, t0, a, 0.0,
               fmt::format("{} passes near {}, which touch but could not be united (a Boost.Geometry "
                           "failure): a point robot there cannot be verified", r.name, obstacle_name(ob.sources))});
        }
        continue;
      }
      const SignedDistance sd = to_obstacle(a, b, ob, depth_eps);
      report_obstacle(sd.distance - r.radius, sd.upper_depth + r.radius, sd.u, obstacle_name(ob.sources));
    }
    if (boundary) {
      const SignedDistance sd = to_boundary_wall(a, b, *boundary, boundary_edges, depth_eps);
      const double clearance = sd.distance - r.radius;
      report.min_boundary_clearance = std::min(report.min_boundary_clearance, clearance);
      if (-clearance > tol || sd.upper_depth + r.radius > tol) {
        const double t = t0 + (t1 - t0) * sd.u;
        const Vec2 where{a.x + (b.x - a.x) * sd.u, a.y + (b.y - a.y) * sd.u};
        add({ViolationKind::kBoundary, {r.name}, t, where, -clearance,
             fmt::format("{} leaves the boundary by {:.6g} at t={:.6g} near ({:.6g}, {:.6g})", r.name,
                         -clearance, t, where.x, where.y)});
      }
    }
  }
  }

  /// The plan's safe time (the paper's ST) at every point two robots' paths share.
  void safe_time(double st) {
    // Points are shared where the paths meet up to rounding: a robot that waits a hair before
    // a crossing is not on the other's path (the safe time holds at the crossing itself).
    const std::vector<double> shared(plan.robots.size(), 4 * rounding);
    for (const detail::SafeTimeMiss& m : detail::safe_time_misses(plan, st, shared)) {
      add({ViolationKind::kSafeTime, {plan.robots[m.a].name, plan.robots[m.b].name}, std::min(m.first, m.second),
           m.where, st - m.gap,
           fmt::format("{} and {} pass ({:.6g}, {:.6g}) {:.6g} apart (at t={:.6g} and t={:.6g}), less than the safe "
                       "time {:.6g}",
                       plan.robots[m.a].name, plan.robots[m.b].name, m.where.x, m.where.y, m.gap, m.first, m.second, st)});
    }
  }

  /// Every pair of robots: exact closest approach; pairs whose swept boxes are far apart are
  /// only bounded.
  void pairs() {
    const std::size_t n = plan.robots.size();
    std::vector<Box> boxes(n);
    for (std::size_t i = 0; i < n; ++i) {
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
    // The closest approach of a pair, then its record: pairs are computed on both cores and
    // recorded in robot order, so the report does not depend on the thread count.
    auto record = [&](std::size_t i, std::size_t j, double d, double t) {
      const double gap = d - plan.robots[i].radius - plan.robots[j].radius;
      // Ties go to the first pair in robot order, so the report does not depend on search order.
      const auto& best = report.closest_pair;
      if (!best || gap < best->gap || (gap == best->gap && std::pair{i, j} < std::pair{best->a, best->b})) {
        report.closest_pair = PairGap{i, j, gap, t};
      }
      if (options.all_pairs) report.pair_gaps.push_back(PairGap{i, j, gap, t});
      if (gap < -std::max(robot_tol[i], robot_tol[j])) {
        const Vec2 where = Motion{&plan.robots[i].trajectory}.at(t);
        add({ViolationKind::kRobotOverlap, {plan.robots[i].name, plan.robots[j].name}, t, where, -gap,
             fmt::format("{} and {} overlap by {:.6g} at t={:.6g} near ({:.6g}, {:.6g})",
                         plan.robots[i].name, plan.robots[j].name, -gap, t, where.x, where.y)});
      }
    };
    auto exact = [&](std::size_t i, std::size_t j) {
      const auto [d, t] = detail::closest_approach(plan.robots[i].trajectory, plan.robots[j].trajectory);
      record(i, j, d, t);
    };
    auto exact_all = [&](const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
      std::vector<std::pair<double, double>> approach(pairs.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
          approach[k] = detail::closest_approach(plan.robots[pairs[k].first].trajectory, plan.robots[pairs[k].second].trajectory);
        }
      });
      for (std::size_t k = 0; k < pairs.size(); ++k) record(pairs[k].first, pairs[k].second, approach[k].first, approach[k].second);
    };
    if (options.all_pairs) {
      std::vector<std::pair<std::size_t, std::size_t>> pairs;  // a row at a time: memory linear in n
      for (std::size_t i = 0; i < n; ++i) {
        pairs.clear();
        for (std::size_t j = i + 1; j < n; ++j) pairs.push_back({i, j});
        exact_all(pairs);
      }
    } else {
      // Broad phase on an R-tree of the swept boxes (memory linear in the robots): every pair
      // whose boxes come within both radii is checked exactly (only those can overlap) ...
      namespace bgi = bg::index;
      using BBox = bg::model::box<BPoint>;
      using Entry = std::pair<BBox, std::size_t>;
      double max_radius = 0;
      std::vector<Entry> entries;
      for (std::size_t i = 0; i < n; ++i) {
        max_radius = std::max(max_radius, plan.robots[i].radius);
        entries.push_back({BBox(bp(boxes[i].min), bp(boxes[i].max)), i});
      }
      const bgi::rtree<Entry, bgi::rstar<16>> tree(entries.begin(), entries.end());
      std::vector<Entry> near;
      std::vector<std::size_t> partners;
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      for (std::size_t i = 0; i < n; ++i) {
        const double pad = plan.robots[i].radius + max_radius;
        const BBox grown(BPoint(boxes[i].min.x - pad, boxes[i].min.y - pad), BPoint(boxes[i].max.x + pad, boxes[i].max.y + pad));
        near.clear();
        tree.query(bgi::intersects(grown), std::back_inserter(near));
        partners.clear();
        for (const Entry& e : near) {
          if (e.second > i && box_gap(i, e.second) <= 0) partners.push_back(e.second);
        }
        std::sort(partners.begin(), partners.end());
        for (std::size_t j : partners) pairs.push_back({i, j});
      }
      exact_all(pairs);
      // ... and the closest pair among the rest comes from each robot's nearest boxes, taken in
      // order of distance until none can beat the smallest gap found.
      for (std::size_t i = 0; i < n; ++i) {
        for (auto it = tree.qbegin(bgi::nearest(entries[i].first, static_cast<unsigned>(n))); it != tree.qend(); ++it) {
          const std::size_t j = it->second;
          if (j == i) continue;
          const double lower = bg::distance(entries[i].first, it->first) - plan.robots[i].radius - max_radius;
          if (report.closest_pair && lower >= report.closest_pair->gap) break;
          if (box_gap(i, j) > 0 && (!report.closest_pair || box_gap(i, j) < report.closest_pair->gap)) {
            exact(std::min(i, j), std::max(i, j));
          }
        }
      }
    }
  }
};

}  // namespace

const Violation* VerifyReport::first_impossible() const {
  for (const Violation& v : violations) {
    switch (v.kind) {
      case ViolationKind::kRobotOverlap:
      case ViolationKind::kObstacle:
      case ViolationKind::kBoundary:
      case ViolationKind::kSafeTime:
        continue;
      default:
        return &v;
    }
  }
  return nullptr;
}

VerifyReport verify_plan(const PlanFile& plan, const VerifyOptions& options) {
  VerifyReport report;
  report.min_obstacle_clearance = kInf;
  report.min_boundary_clearance = kInf;
  for (const PlanRobot& r : plan.robots) {
    report.arrival.push_back(r.trajectory.empty() ? 0.0 : r.trajectory.back().t);
    if (std::isfinite(report.arrival.back())) report.makespan = std::max(report.makespan, report.arrival.back());
  }
  Check check{plan, options, 0, 0, report};
  // A malformed plan (negative radius, non-finite numbers, bad polygons, ...) is not verified.
  if (const auto problems = plan_problems(plan, options.max_violations); !problems.empty()) {
    for (const PlanProblem& p : problems) {
      check.add({ViolationKind::kMalformed, {}, 0, {}, 0, fmt::format("{}: {}", p.field, p.message)});
    }
    return report;
  }
  const auto [extent, magnitude] = plan_scale(plan);
  const double rounding = 16 * std::numeric_limits<double>::epsilon() * magnitude;
  check.rounding = rounding;
  check.tol = options.tolerance * extent + rounding;
  check.depth_eps = check.tol / 8;
  report.tolerance = check.tol;
  for (const PlanRobot& r : plan.robots) {
    // A robot's slack follows the robot: never more than a part of its radius (limits.hpp).
    const double own = r.radius > 0 ? std::min(extent, limits::kExtentPerRadius * r.radius) : extent;
    check.robot_tol.push_back(options.tolerance * own + rounding);
  }
  const Check::Obstacles obstacles = check.obstacles_of();
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    check.motion(i);
    check.obstacles(i, obstacles);
  }
  check.pairs();
  if (plan.safe_time && *plan.safe_time > 0) check.safe_time(*plan.safe_time);
  std::sort(report.pair_gaps.begin(), report.pair_gaps.end(),
            [](const PairGap& a, const PairGap& b) { return a.a < b.a || (a.a == b.a && a.b < b.b); });
  std::stable_sort(report.violations.begin(), report.violations.end(),
                   [](const Violation& a, const Violation& b) { return a.time < b.time; });
  return report;
}

}  // namespace cpsm
