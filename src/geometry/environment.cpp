#include <cpsm/geometry/environment.hpp>
#include <cpsm/geometry/limits.hpp>

// Boost.Geometry's buffer trips GCC 12's -Wmaybe-uninitialized inside its own headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <algorithm>
#include <array>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <tbb/parallel_for.h>
#include <tuple>
#include <type_traits>

namespace cpsm {

namespace bg = boost::geometry;

namespace {

/// Which edges a query has met already (an edge is listed in every cell it touches): a stamp
/// per edge, bumped per query, so that nothing is cleared between queries. One per call site
/// and thread, since queries nest (a sweep asks point_free).
struct EdgeMarks {
  std::vector<std::uint32_t> mark;
  std::uint32_t stamp = 0;
  void start(std::size_t edges) {
    if (mark.size() < edges) mark.assign(edges, 0);
    if (++stamp == 0) {
      std::fill(mark.begin(), mark.end(), 0);
      stamp = 1;
    }
  }
  bool first_visit(std::uint32_t edge) {
    if (mark[edge] == stamp) return false;
    mark[edge] = stamp;
    return true;
  }
};

using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise, closed
using BMulti = bg::model::multi_polygon<BPolygon>;

BPolygon to_boost(const Ring& ring) {
  BPolygon poly;
  for (const Vec2& p : ring) poly.outer().emplace_back(p.x, p.y);
  bg::correct(poly);
  return poly;
}

Ring from_boost(const bg::model::ring<BPoint>& ring) {
  Ring out;
  for (const auto& p : ring) out.push_back({p.x(), p.y()});
  return normalized_ccw(std::move(out));
}

Region make_region(Ring outer, std::vector<Ring> holes = {}) {
  Region region{std::move(outer), std::move(holes), {}};
  region.box = bounding_box(region.outer);
  return region;
}

std::vector<Region> from_boost(const BMulti& multi) {
  std::vector<Region> regions;
  for (const BPolygon& poly : multi) {
    std::vector<Ring> holes;
    for (const auto& inner : poly.inners()) holes.push_back(from_boost(inner));
    Ring outer = from_boost(poly.outer());
    if (outer.size() >= 3) regions.push_back(make_region(std::move(outer), std::move(holes)));
  }
  return regions;
}

/// Buffers any geometry by `radius` (negative shrinks) with circumscribed round joins and ends:
/// the chords are tangent to the circle of radius |radius|, so the result contains the exact
/// offset (chords at |radius| / cos(pi / n) * cos(pi / n)).
template <typename Geometry>
BMulti buffer_circumscribed(const Geometry& input, double radius, int segments) {
  const double grown = radius / std::cos(std::numbers::pi / segments);
  BMulti output;
  bg::strategy::buffer::distance_symmetric<double> distance(grown);
  bg::strategy::buffer::side_straight side;
  bg::strategy::buffer::join_round join(segments);
  bg::strategy::buffer::end_round end(segments);
  bg::strategy::buffer::point_circle circle(segments);
  bg::buffer(input, output, distance, side, join, end, circle);
  return output;
}

BMulti offset(const Ring& ring, double radius, int segments) {
  return buffer_circumscribed(BMulti{to_boost(ring)}, radius, segments);
}

std::size_t vertex_count(const BMulti& multi) {
  std::size_t n = 0;
  for (const BPolygon& poly : multi) {
    n += poly.outer().size();
    for (const auto& inner : poly.inners()) n += inner.size();
  }
  return n;
}

/// Inflates one obstacle polygon by `radius` into regions that together cover exactly what
/// offset() covers. A polygon of many vertices is cut into tiles first and each tile's part
/// inflated alone: the Minkowski sum of a union is the union of the sums, so the parts'
/// inflations (which overlap at the seams; free space is outside all of them) cover the same
/// set. Boost.Geometry's buffer meets every pair of nearby offset pieces, and on one large
/// polygon with fine detail (teeth far narrower than the robot) that grows as about n^1.8; in
/// tiles of at most kTileVertices vertices it stays near linear. The tiles are split in two
/// until the part in each is small enough (a k-d split, so that dense detail gets small
/// tiles), and are inflated in parallel, kept in the order of the split.
std::vector<Region> inflate_polygon(const Ring& ring, double radius, int segments, const std::function<bool()>& stop) {
  auto check = [&] {
    if (stop && stop()) throw InflationStopped("the free space was not finished: stopped while a polygon was inflated");
  };
  constexpr std::size_t kTileFrom = 4096, kTileVertices = 512;
  constexpr int kMaxDepth = 24;
  std::vector<Region> out;
  if (ring.size() < kTileFrom) {
    for (Region& r : from_boost(offset(ring, radius, segments))) out.push_back(std::move(r));
    return out;
  }
  using BBox = bg::model::box<BPoint>;
  std::vector<BMulti> leaves;
  // Depth first; a tile's halves share their cut exactly, so nothing is lost between them.
  auto split = [&](auto&& self, BMulti part, BBox box, int depth) -> void {
    if (part.empty()) return;
    check();
    if (vertex_count(part) <= kTileVertices || depth >= kMaxDepth) {
      leaves.push_back(std::move(part));
      return;
    }
    // Cut at the median vertex along the axis whose cut line crosses fewer edges: the cost of
    // an intersection grows with the crossings (a comb cut across its teeth crosses all of
    // them), and the median keeps the halves balanced.
    double cut[2];
    std::size_t crossings[2] = {0, 0};
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double> coords;
      auto coord = [axis](const BPoint& p) { return axis == 0 ? p.x() : p.y(); };
      auto each_ring = [&](auto&& f) {
        for (const BPolygon& poly : part) {
          f(poly.outer());
          for (const auto& inner : poly.inners()) f(inner);
        }
      };
      each_ring([&](const auto& r) {
        for (const BPoint& p : r) coords.push_back(coord(p));
      });
      std::nth_element(coords.begin(), coords.begin() + static_cast<std::ptrdiff_t>(coords.size() / 2), coords.end());
      cut[axis] = coords[coords.size() / 2];
      const double lo_edge = axis == 0 ? box.min_corner().x() : box.min_corner().y();
      const double hi_edge = axis == 0 ? box.max_corner().x() : box.max_corner().y();
      if (!(cut[axis] > lo_edge && cut[axis] < hi_edge)) cut[axis] = 0.5 * (lo_edge + hi_edge);
      each_ring([&](const auto& r) {
        for (std::size_t i = 0; i + 1 < r.size(); ++i) {
          if ((coord(r[i]) < cut[axis]) != (coord(r[i + 1]) < cut[axis])) ++crossings[axis];
        }
      });
    }
    const int axis = crossings[0] <= crossings[1] ? 0 : 1;
    BBox lo = box, hi = box;
    if (axis == 0) {
      lo.max_corner().x(cut[0]);
      hi.min_corner().x(cut[0]);
    } else {
      lo.max_corner().y(cut[1]);
      hi.min_corner().y(cut[1]);
    }
    BMulti a, b;
    bg::intersection(part, lo, a);
    bg::intersection(part, hi, b);
    part.clear();
    self(self, std::move(a), lo, depth + 1);
    self(self, std::move(b), hi, depth + 1);
  };
  BMulti whole{to_boost(ring)};
  BBox box = bg::return_envelope<BBox>(whole);
  split(split, std::move(whole), box, 0);
  std::vector<BMulti> parts(leaves.size());
  tbb::parallel_for(std::size_t{0}, leaves.size(), [&](std::size_t k) {
    check();
    parts[k] = buffer_circumscribed(leaves[k], radius, segments);
  });
  for (const BMulti& part : parts) {
    for (Region& r : from_boost(part)) out.push_back(std::move(r));
  }
  return out;
}

/// Simplifies a ring of an inflated region outward: a run of vertices is replaced by the chord
/// between its ends only where every vertex of the run lies on the blocked side of the chord
/// (or on it) and within `delta` of it, so the blocked set only grows, by at most `delta`.
/// Inflating fine detail (teeth far narrower than the robot) leaves long ripples of tiny arcs,
/// nearly collinear corners that every visibility test grazes; the chords remove them. The
/// greedy walk keeps, per run, the window of chord directions that satisfies every vertex so
/// far (an interval of angles), so a run costs one pass. The first vertex stays. A vertex may
/// lie up to `slack` on the free side (rounding: the circumscribed joins of a row of equal
/// teeth leave collinear runs whose vertices wobble by 1e-13 either way).
Ring simplified_outward(const Ring& ring, bool blocked_left, double delta, double slack) {
  const std::size_t n = ring.size();
  if (n < 4 || !(delta > 0)) return ring;
  Ring out;
  out.push_back(ring[0]);
  std::size_t i = 0;
  while (i < n) {
    const Vec2 o = ring[i];
    const Vec2 ref = ring[(i + 1) % n] - o;
    // Directions as angles from `ref`, positive counter-clockwise; blocked side on the left
    // means a vertex must not be to the right of the chord: chord angle <= vertex angle.
    auto angle = [&](Vec2 v) { return std::atan2(cross(ref, v), dot(ref, v)); };
    double lo = -std::numbers::pi, hi = std::numbers::pi, farthest = 0.0;
    std::size_t best = i + 1;
    for (std::size_t j = i + 1; j <= n && j - i <= 4096; ++j) {
      const Vec2 v = ring[j % n] - o;
      const double d = std::sqrt(dot(v, v));
      if (!(d > 0)) break;
      if (d < farthest) break;  // the run must move away from o, so that each vertex projects onto the chord
      farthest = d;
      const double a = angle(v);
      if (a >= lo && a <= hi) best = j;
      // This vertex as an intermediate one for longer chords.
      const double inward = d > delta ? std::asin(delta / d) : std::numbers::pi / 2;
      const double outward = d > slack ? std::asin(slack / d) : std::numbers::pi / 2;
      if (blocked_left) {
        hi = std::min(hi, a + outward);
        lo = std::max(lo, a - inward);
      } else {
        lo = std::max(lo, a - outward);
        hi = std::min(hi, a + inward);
      }
      if (lo > hi || std::abs(a) > std::numbers::pi / 2) break;  // no chord, or the run turns back
    }
    if (best >= n) break;
    out.push_back(ring[best]);
    i = best;
  }
  return out.size() >= 3 ? out : ring;
}

/// How much a simplified inflated ring may exceed the unsimplified one, as a share of the radius.
constexpr double kSimplifyExcess = 0.004;

/// A large region of an inflated map simplified outward (simplified_outward on each ring), kept
/// only if the result is still a valid polygon (a chord never crosses another part of the
/// ring, checked by Boost.Geometry's is_valid); small rings are left as they are.
void simplify_region(Region& region, bool obstacle, double delta, double slack) {
  constexpr std::size_t kSimplifyFrom = 256;
  std::size_t total = region.outer.size();
  for (const Ring& h : region.holes) total += h.size();
  if (total < kSimplifyFrom) return;
  // Regions hold every ring counter-clockwise: an obstacle is blocked left of its outer ring
  // and right of its holes, a container (free inside) the other way round.
  Region simpler{simplified_outward(region.outer, obstacle, delta, slack), {}, region.box};
  for (const Ring& h : region.holes) simpler.holes.push_back(simplified_outward(h, !obstacle, delta, slack));
  BPolygon poly = to_boost(simpler.outer);
  for (const Ring& h : simpler.holes) {
    BPolygon hole = to_boost(h);
    poly.inners().emplace_back(hole.outer().rbegin(), hole.outer().rend());
  }
  bg::correct(poly);
  if (!bg::is_valid(poly)) return;
  simpler.box = bounding_box(simpler.outer);
  region = std::move(simpler);
}

struct Edge {
  Vec2 a, b;
  double length;
};

void add_corners(const Ring& ring, bool free_inside, std::vector<Corner>& out) {
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 prev = ring[(i + n - 1) % n], p = ring[i], next = ring[(i + 1) % n];
    const double turn = cross(p - prev, next - p);  // > 0: left turn on a CCW ring = convex
    if (free_inside ? turn < 0 : turn > 0) out.push_back({p, prev, next});
  }
}

/// Obstacles that touch or overlap are one obstacle: a point robot must not slip along the edge
/// two of them share. Groups the regions whose boxes meet (sweep over x, union-find) and
/// replaces each group of two or more by the union of its members.
std::vector<Region> merge_touching(std::vector<Region> regions, double tol) {
  const std::size_t n = regions.size();
  std::vector<std::size_t> parent(n), order(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = order[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return regions[a].box.min.x < regions[b].box.min.x;
  });
  bool any = false;
  for (std::size_t k = 0; k < n; ++k) {
    const Box& a = regions[order[k]].box;
    for (std::size_t l = k + 1; l < n && regions[order[l]].box.min.x <= a.max.x + tol; ++l) {
      const Box& b = regions[order[l]].box;
      if (b.min.y <= a.max.y + tol && a.min.y <= b.max.y + tol) {
        parent[find(order[l])] = find(order[k]);
        any = true;
      }
    }
  }
  if (!any) return regions;
  std::vector<std::vector<std::size_t>> groups(n);
  for (std::size_t i = 0; i < n; ++i) groups[find(i)].push_back(i);
  std::vector<Region> out;
  for (const auto& group : groups) {
    if (group.size() == 1) out.push_back(std::move(regions[group[0]]));
    if (group.size() < 2) continue;
    // Cascaded: unite in pairs, then the pairs in pairs, so that a large group costs
    // O(n log n) unions of small shapes, not n unions with an ever larger one.
    std::vector<BMulti> parts;
    for (std::size_t i : group) {
      BPolygon poly = to_boost(regions[i].outer);
      for (const Ring& h : regions[i].holes) {
        BPolygon hole = to_boost(h);
        poly.inners().emplace_back(hole.outer().rbegin(), hole.outer().rend());
      }
      bg::correct(poly);
      parts.push_back(BMulti{std::move(poly)});
    }
    while (parts.size() > 1) {
      std::vector<BMulti> next;
      for (std::size_t k = 0; k + 1 < parts.size(); k += 2) {
        BMulti both;
        bg::union_(parts[k], parts[k + 1], both);
        next.push_back(std::move(both));
      }
      if (parts.size() % 2 == 1) next.push_back(std::move(parts.back()));
      parts = std::move(next);
    }
    for (Region& r : from_boost(parts.front())) out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

std::vector<Ring> thicken_polyline(const std::vector<Vec2>& polyline, double radius,
                                   int segments_per_circle) {
  bg::model::linestring<BPoint> line;
  for (const Vec2& p : polyline) line.emplace_back(p.x, p.y);
  const BMulti output = buffer_circumscribed(line, radius, segments_per_circle);
  std::vector<Ring> rings;
  for (const Region& r : from_boost(output)) rings.push_back(r.outer);
  return rings;
}

void InflationParams::validate() const {
  if (segments_per_circle < 8 || segments_per_circle > 1024) {
    throw std::invalid_argument("InflationParams.segments_per_circle must be in 8..1024");
  }
}

/// A uniform grid over the bounds: each cell lists the edges and the obstacle regions whose
/// (padded) boxes meet it. Segments walk the cells they cross (Amanatides & Woo 1987), which on
/// these maps is several times faster than R-tree queries and needs no allocation.
struct Environment::Index {
  std::vector<Edge> edges;
  Box domain;
  int nx = 1, ny = 1;
  double cell = 1.0;
  std::vector<std::uint32_t> edge_start, edge_items;      // CSR: cell -> edges
  std::vector<std::uint32_t> region_start, region_items;  // CSR: cell -> regions
  /// Per cell: no edge comes within the padding of it and its centre is blocked, so all of it
  /// is blocked, deeper than the tolerance: a segment that enters it is not free.
  std::vector<char> solid;
  /// Each region's edges (outer ring and holes) as a range of `edges`.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> obstacle_edges, container_edges;

  // Clamped as doubles first: a point far outside the grid (the bounds may be far larger than
  // the obstacles) must not overflow an int.
  static int cell_of(double offset, double cell, int n) {
    return static_cast<int>(std::clamp(offset / cell, 0.0, static_cast<double>(n - 1)));
  }
  int cx(double x) const { return cell_of(x - domain.min.x, cell, nx); }
  int cy(double y) const { return cell_of(y - domain.min.y, cell, ny); }

  template <typename BoxOf>
  static void fill(const Index& g, std::size_t count, BoxOf box_of, std::vector<std::uint32_t>& start,
                   std::vector<std::uint32_t>& items) {
    const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
    std::vector<std::uint32_t> counts(cells + 1, 0);
    auto each_cell = [&](std::size_t i, auto&& f) {
      const Box b = box_of(i);
      if (b.max.x < g.domain.min.x || b.min.x > g.domain.max.x || b.max.y < g.domain.min.y ||
          b.min.y > g.domain.max.y) {
        return;
      }
      for (int y = g.cy(b.min.y); y <= g.cy(b.max.y); ++y) {
        for (int x = g.cx(b.min.x); x <= g.cx(b.max.x); ++x) f(static_cast<std::size_t>(y) * g.nx + x);
      }
    };
    for (std::size_t i = 0; i < count; ++i) each_cell(i, [&](std::size_t c) { ++counts[c + 1]; });
    for (std::size_t c = 0; c < cells; ++c) counts[c + 1] += counts[c];
    start = counts;
    items.assign(counts.back(), 0);
    std::vector<std::uint32_t> cursor(counts.begin(), counts.end() - 1);
    for (std::size_t i = 0; i < count; ++i) {
      each_cell(i, [&](std::size_t c) { items[cursor[c]++] = static_cast<std::uint32_t>(i); });
    }
  }
};

/// The per-corner visibility lists, filled on first use, and the corners of each grid cell.
struct Environment::Visibility {
  explicit Visibility(std::size_t corners) : once(corners), lists(corners) {}
  std::vector<std::once_flag> once;
  std::vector<std::vector<std::uint32_t>> lists;
  std::vector<std::uint32_t> corner_start, corner_items;  // CSR: cell -> corners
  bool any_solid = false;
};

namespace {

/// Directions as pseudo-angles: a monotone stand-in for the angle of (dx, dy) in [0, 4), a
/// quarter turn per unit, without a trigonometric call (the flood below takes five a cell).
inline double pseudo_angle(double dx, double dy) {
  const double s = std::abs(dx) + std::abs(dy);
  if (s == 0) return 0;
  if (dy >= 0) return dx >= 0 ? dy / s : 1 - dx / s;
  return dx < 0 ? 2 - dy / s : 3 + dx / s;
}

/// Directions (pseudo-angles, of period 4), as closed intervals of [-2, 2], covered by solid
/// cells: the directions in which a ray from the corner being listed is blocked.
class AngleCover {
 public:
  void clear() { parts_.clear(); }
  /// [a, b] with a <= b, b - a < 4, any offset of 4.
  bool covers(double a, double b) const {
    return split(a, b, [&](double x, double y) { return covers_part(x, y); });
  }
  void add(double a, double b) {
    split(a, b, [&](double x, double y) {
      add_part(x, y);
      return true;
    });
  }

 private:
  template <class F>
  static bool split(double a, double b, F&& f) {
    constexpr double half = 2, period = 4;
    while (a < -half) a += period, b += period;
    while (a >= half) a -= period, b -= period;
    if (b <= half) return f(a, b);
    return f(a, half) && f(-half, b - period);
  }
  bool covers_part(double a, double b) const {
    auto it = std::upper_bound(parts_.begin(), parts_.end(), a, [](double x, const auto& p) { return x < p.first; });
    if (it == parts_.begin()) return false;
    --it;
    return it->first <= a && b <= it->second;
  }
  void add_part(double a, double b) {
    auto it = std::lower_bound(parts_.begin(), parts_.end(), a, [](const auto& p, double x) { return p.second < x; });
    auto last = it;
    while (last != parts_.end() && last->first <= b) {
      a = std::min(a, last->first);
      b = std::max(b, last->second);
      ++last;
    }
    it = parts_.erase(it, last);
    parts_.insert(it, {a, b});
  }
  std::vector<std::pair<double, double>> parts_;  // disjoint, sorted
};

/// Covers the directions from corner c in which no listed segment can leave it: those whose
/// line through c has c's two ring neighbours strictly on opposite sides (it cuts into the
/// material at c: tangent_at is false). What is left is a double wedge as wide as the corner's
/// exterior angle (11.25 degrees at a vertex of a 32-gon's arc), so the flood from c only
/// enters the cells that wedge meets. Each arc between the four directions along and against
/// c's two edges is covered or not as a whole, shrunk at both ends by more than tangent_at's
/// tolerance allows (lines within `tol` of a neighbour count as not cutting). Degenerate
/// corners (a neighbour on the corner, or both edges on one line) cover nothing.
void cover_untangent_directions(const Corner& c, double tol, AngleCover& cover) {
  const Vec2 dp = c.prev - c.point, dn = c.next - c.point;
  const double lp = norm(dp), ln = norm(dn);
  if (!(lp > 100 * tol && ln > 100 * tol)) return;
  // A pseudo-angle changes by at most one unit per radian: this margin in radians is one in
  // pseudo-angle too, and the slack of tangent_at's tolerance is at most tol / edge radians.
  const double margin = 10 * tol / std::min(lp, ln) + 1e-12;
  const Vec2 ep = dp / lp, en = dn / ln;
  std::array<std::pair<double, Vec2>, 4> around{{{pseudo_angle(ep.x, ep.y), ep},
                                                 {pseudo_angle(-ep.x, -ep.y), -ep},
                                                 {pseudo_angle(en.x, en.y), en},
                                                 {pseudo_angle(-en.x, -en.y), -en}}};
  std::sort(around.begin(), around.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& [a, va] = around[i];
    const auto& [b0, vb] = around[(i + 1) % 4];
    const double b = i == 3 ? b0 + 4 : b0;
    // Each arc is under half a turn (the four directions are two opposite pairs); its middle
    // direction is the sum of its ends' (unless the edges are on one line: an arc of half a turn).
    const Vec2 mid = va + vb;
    if (norm(mid) < 1e-6) return;
    const double cp = cross(mid, dp), cn = cross(mid, dn);
    const bool cuts = (cp > 0 && cn < 0) || (cp < 0 && cn > 0);
    if (cuts && a + margin < b - margin) cover.add(a + margin, b - margin);
  }
}

/// Scratch space of one thread's floods (lists are made from several threads at once).
struct FloodScratch {
  std::vector<std::uint32_t> seen;
  std::uint32_t stamp = 0;
  AngleCover cover;
  std::vector<std::pair<double, std::size_t>> frontier;  // (nearest distance, cell), a min-heap
  std::vector<std::tuple<double, double, double>> pending;  // (farthest distance, span), a min-heap
};

}  // namespace

Environment::Environment(const Workspace& workspace, double radius, const InflationParams& params)
    : radius_(radius), workspace_(workspace), bounds_(workspace.bounds), index_(std::make_unique<Index>()) {
  params.validate();
  if (!(radius >= 0.0)) throw std::invalid_argument("Environment: radius must be >= 0");
  // Tolerances follow what the scene holds, not its bounds (which may be far larger).
  SceneScale scene = scene_scale(workspace);
  scene.add_length(radius);
  tolerance_ = std::max(scene.tolerance(radius), std::numeric_limits<double>::min());
  const double scale = std::max(scene.extent(), tolerance_);
  const int n = params.segments_per_circle;
  // An obstacle farther than the radius outside the bounds can touch no disc whose centre is
  // inside them: it is not part of this free space (nor of its index).
  const double reach = radius + 16 * tolerance_;
  auto out_of_reach = [&](const Shape& shape) {
    const Box b = bounding_box(shape);
    return b.max.x < bounds_.min.x - reach || b.min.x > bounds_.max.x + reach || b.max.y < bounds_.min.y - reach ||
           b.min.y > bounds_.max.y + reach;
  };

  std::size_t seen = 0;
  for (const Shape& shape : workspace.obstacles) {
    if (params.stop && (seen++ & 63) == 0 && params.stop()) {
      throw InflationStopped("the free space was not finished: stopped while the obstacles were inflated");
    }
    if (out_of_reach(shape)) continue;
    Ring ring = shape_ring(shape, n);
    if (const auto* circle = std::get_if<CircleShape>(&shape)) {
      // Inflating a circle is exact: a larger circle, again circumscribed, with enough sides
      // that its excess stays within 0.5% of the robot radius (0.1% of the circle for points).
      const double big = circle->radius + radius;
      const double allowed = radius > 0 ? 0.005 * radius : 0.001 * circle->radius;
      const int sides =
          limits::clamped_count(std::ceil(std::numbers::pi / std::acos(1.0 / (1.0 + allowed / big))), n, 4096);
      ring = shape_ring(CircleShape{circle->center, big}, sides);
      obstacles_.push_back(make_region(std::move(ring)));
    } else if (radius == 0.0) {
      obstacles_.push_back(make_region(std::move(ring)));
    } else {
      for (Region& r : inflate_polygon(ring, radius, n, params.stop)) obstacles_.push_back(std::move(r));
    }
  }
  if (radius == 0.0) obstacles_ = merge_touching(std::move(obstacles_), tolerance_);
  if (workspace.boundary) {
    has_boundary_ = true;
    Ring ring = normalized_ccw(*workspace.boundary);
    if (radius == 0.0) {
      containers_.push_back(make_region(std::move(ring)));
    } else {
      containers_ = from_boost(offset(ring, -radius, n));
    }
  }
  if (radius > 0.0) {
    // Large inflated rings lose their ripples, growing by at most kSimplifyExcess of the radius
    // (on top of the circumscribed joins' 0.5%).
    for (Region& r : obstacles_) simplify_region(r, /*obstacle=*/true, kSimplifyExcess * radius, tolerance_);
    for (Region& r : containers_) simplify_region(r, /*obstacle=*/false, kSimplifyExcess * radius, tolerance_);
  }

  // Edges of every ring that separates free from blocked, plus the bounds box.
  auto add_ring_edges = [&](const Ring& ring) {
    for (std::size_t i = 0, m = ring.size(); i < m; ++i) {
      index_->edges.push_back({ring[i], ring[(i + 1) % m], distance(ring[i], ring[(i + 1) % m])});
    }
  };
  for (const Region& r : obstacles_) {
    const auto first = static_cast<std::uint32_t>(index_->edges.size());
    add_ring_edges(r.outer);
    for (const Ring& h : r.holes) add_ring_edges(h);
    index_->obstacle_edges.push_back({first, static_cast<std::uint32_t>(index_->edges.size())});
    add_corners(r.outer, /*free_inside=*/false, corners_);
    for (const Ring& h : r.holes) add_corners(h, /*free_inside=*/true, corners_);
  }
  for (const Region& r : containers_) {
    const auto first = static_cast<std::uint32_t>(index_->edges.size());
    add_ring_edges(r.outer);
    for (const Ring& h : r.holes) add_ring_edges(h);
    index_->container_edges.push_back({first, static_cast<std::uint32_t>(index_->edges.size())});
    add_corners(r.outer, /*free_inside=*/true, corners_);
    for (const Ring& h : r.holes) add_corners(h, /*free_inside=*/false, corners_);
  }
  Index& g = *index_;
  const double pad = std::max(tolerance_ * 16, 1e-6 * scale);
  // The grid covers the edges (the bounds are clipped analytically in sweep()).
  Box edge_box{{0.0, 0.0}, {0.0, 0.0}};
  if (!g.edges.empty()) {
    edge_box = {g.edges[0].a, g.edges[0].a};
    for (const Edge& e : g.edges) {
      for (const Vec2 p : {e.a, e.b}) {
        edge_box.min = {std::min(edge_box.min.x, p.x), std::min(edge_box.min.y, p.y)};
        edge_box.max = {std::max(edge_box.max.x, p.x), std::max(edge_box.max.y, p.y)};
      }
    }
  }
  g.domain = {{edge_box.min.x - pad, edge_box.min.y - pad}, {edge_box.max.x + pad, edge_box.max.y + pad}};
  // About two cells per edge, square cells (no edges: one cell).
  const double area = g.domain.width() * g.domain.height();
  const double cells = std::clamp(2.0 * static_cast<double>(g.edges.size()), 16.0, 4.0e6);
  const double side = std::max(g.domain.width(), g.domain.height());
  g.cell = g.edges.empty() || !(side > 0) ? 1.0 : std::max(std::sqrt(area / cells), side / 2048.0);
  g.nx = limits::clamped_count(std::ceil(g.domain.width() / g.cell), 1, 4096);
  g.ny = limits::clamped_count(std::ceil(g.domain.height() / g.cell), 1, 4096);
  Index::fill(g, g.edges.size(), [&](std::size_t i) {
    const Edge& e = g.edges[i];
    return Box{{std::min(e.a.x, e.b.x) - pad, std::min(e.a.y, e.b.y) - pad},
               {std::max(e.a.x, e.b.x) + pad, std::max(e.a.y, e.b.y) + pad}};
  }, g.edge_start, g.edge_items);
  Index::fill(g, obstacles_.size(), [&](std::size_t i) {
    const Box& b = obstacles_[i].box;
    return Box{{b.min.x - pad, b.min.y - pad}, {b.max.x + pad, b.max.y + pad}};
  }, g.region_start, g.region_items);
  // A corner is only useful where a centre may stand.
  std::erase_if(corners_, [&](const Corner& c) { return !point_free(c.point); });
  // Which ring neighbours are corners too (the same point copied, so equal bits).
  for (const Corner& c : corners_) corner_points_.push_back({c.point.x, c.point.y});
  std::sort(corner_points_.begin(), corner_points_.end());
  for (Corner& c : corners_) {
    c.prev_is_corner = is_corner_point(c.prev);
    c.next_is_corner = is_corner_point(c.next);
  }
  // Solid cells: edge-free, wholly inside the bounds, centre blocked. Neighbouring edge-free
  // cells share their status (no boundary runs between them), so one point test per connected
  // group of them decides the group.
  g.solid.assign(static_cast<std::size_t>(g.nx) * g.ny, 0);
  if (!g.edges.empty()) {
    const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
    auto candidate = [&](std::size_t c) {
      if (g.edge_start[c] != g.edge_start[c + 1]) return false;
      const int x = static_cast<int>(c % g.nx), y = static_cast<int>(c / g.nx);
      const Vec2 lo{g.domain.min.x + x * g.cell, g.domain.min.y + y * g.cell};
      return lo.x >= bounds_.min.x + pad && lo.y >= bounds_.min.y + pad && lo.x + g.cell <= bounds_.max.x - pad &&
             lo.y + g.cell <= bounds_.max.y - pad;
    };
    std::vector<char> seen(cells, 0);
    std::vector<std::size_t> group, stack;
    for (std::size_t c0 = 0; c0 < cells; ++c0) {
      if (seen[c0] || !candidate(c0)) continue;
      group.clear();
      stack.assign(1, c0);
      seen[c0] = 1;
      while (!stack.empty()) {
        const std::size_t c = stack.back();
        stack.pop_back();
        group.push_back(c);
        const int x = static_cast<int>(c % g.nx), y = static_cast<int>(c / g.nx);
        const std::size_t next[4] = {x > 0 ? c - 1 : cells, x + 1 < g.nx ? c + 1 : cells,
                                     y > 0 ? c - g.nx : cells, y + 1 < g.ny ? c + g.nx : cells};
        for (const std::size_t d : next) {
          if (d < cells && !seen[d] && candidate(d)) {
            seen[d] = 1;
            stack.push_back(d);
          }
        }
      }
      const int x = static_cast<int>(c0 % g.nx), y = static_cast<int>(c0 / g.nx);
      const bool blocked = !point_free({g.domain.min.x + (x + 0.5) * g.cell, g.domain.min.y + (y + 0.5) * g.cell});
      if (blocked) {
        for (const std::size_t c : group) g.solid[c] = 1;
      }
    }
  }
  exact_.emplace(workspace_);
  visibility_ = std::make_unique<Visibility>(corners_.size());
  {
    Visibility& v = *visibility_;
    const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
    std::vector<std::uint32_t> counts(cells + 1, 0);
    auto cell_of = [&](Vec2 p) { return static_cast<std::size_t>(g.cy(p.y)) * g.nx + g.cx(p.x); };
    for (const Corner& c : corners_) ++counts[cell_of(c.point) + 1];
    for (std::size_t c = 0; c < cells; ++c) counts[c + 1] += counts[c];
    v.corner_start = counts;
    v.corner_items.assign(corners_.size(), 0);
    std::vector<std::uint32_t> cursor(counts.begin(), counts.end() - 1);
    for (std::size_t k = 0; k < corners_.size(); ++k) v.corner_items[cursor[cell_of(corners_[k].point)]++] = static_cast<std::uint32_t>(k);
    v.any_solid = std::find(g.solid.begin(), g.solid.end(), 1) != g.solid.end();
  }
}

bool Environment::corner_pair_listed(std::size_t k, std::size_t j) const {
  if (j == k) return false;
  const Corner& u = corners_[k];
  const Corner& w = corners_[j];
  if (!tangent_at(u.point, w) || !tangent_at(w.point, u)) return false;
  return sweep(u.point, w.point, /*stop_at_first=*/true, nullptr, /*direct_only=*/true) == 0.0;
}

bool Environment::visible_candidates(std::size_t k, std::vector<std::uint32_t>& out,
                                     const std::function<void()>& stop) const {
  // A flood over the grid's cells from the corner's, nearest cells first. A cell whose
  // directions (the rays from u that meet it) are all blocked by solid cells nearer than it is
  // hidden: not entered, its corners not tried. Why nothing visible is lost: a free segment from
  // u to w meets a chain of closed cells joined by their sides (through a grid vertex it touches
  // both side neighbours), none of them solid (a solid cell is blocked up to its border), each
  // meeting the ray towards w; a solid cell nearer than one of them that blocked that ray would
  // lie on the segment, which then would not be free. So every cell of the chain is open when
  // reached, and w's cell is entered. Gives up (false) after a quarter as many cells as there
  // are corners, where plain scanning costs less (open maps with few solid cells).
  const Index& g = *index_;
  const Visibility& v = *visibility_;
  const Vec2 u = corners_[k].point;
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  thread_local FloodScratch scratch;
  FloodScratch& f = scratch;
  if (f.seen.size() != cells) {
    f.seen.assign(cells, 0);
    f.stamp = 0;
  }
  if (++f.stamp == 0) {
    std::fill(f.seen.begin(), f.seen.end(), 0);
    f.stamp = 1;
  }
  f.cover.clear();
  f.frontier.clear();
  f.pending.clear();
  cover_untangent_directions(corners_[k], tolerance_ * 10, f.cover);
  const std::size_t budget = corners_.size() / 4 + 64;
  std::size_t popped = 0;
  // Distances are compared squared (only their order matters).
  auto nearest = [&](int x, int y) {
    const double lx = g.domain.min.x + x * g.cell, ly = g.domain.min.y + y * g.cell;
    const double dx = std::max({lx - u.x, 0.0, u.x - (lx + g.cell)}), dy = std::max({ly - u.y, 0.0, u.y - (ly + g.cell)});
    return dx * dx + dy * dy;
  };
  // The directions of the rays from u that meet cell (x, y), as [a, b] (u outside the cell):
  // the corners' directions, relative to the centre's, so that the span does not wrap.
  auto span = [&](int x, int y, double& a, double& b) {
    const double lx = g.domain.min.x + x * g.cell - u.x, ly = g.domain.min.y + y * g.cell - u.y;
    const double centre = pseudo_angle(lx + 0.5 * g.cell, ly + 0.5 * g.cell);
    double lo = 0, hi = 0;
    for (const Vec2 q : {Vec2{lx, ly}, Vec2{lx + g.cell, ly}, Vec2{lx, ly + g.cell}, Vec2{lx + g.cell, ly + g.cell}}) {
      double d = pseudo_angle(q.x, q.y) - centre;
      if (d > 2) d -= 4;
      if (d < -2) d += 4;
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    a = centre + lo;
    b = centre + hi;
  };
  auto farthest = [&](int x, int y) {
    const double lx = g.domain.min.x + x * g.cell, ly = g.domain.min.y + y * g.cell;
    const double dx = std::max(std::abs(lx - u.x), std::abs(lx + g.cell - u.x));
    const double dy = std::max(std::abs(ly - u.y), std::abs(ly + g.cell - u.y));
    return dx * dx + dy * dy;
  };
  const int ux = g.cx(u.x), uy = g.cy(u.y);
  const std::size_t home = static_cast<std::size_t>(uy) * g.nx + ux;
  f.seen[home] = f.stamp;
  f.frontier.push_back({0.0, home});
  const auto by_first = [](const auto& p, const auto& q) { return std::get<0>(p) > std::get<0>(q); };
  while (!f.frontier.empty()) {
    std::pop_heap(f.frontier.begin(), f.frontier.end(), by_first);
    const auto [dist, c] = f.frontier.back();
    f.frontier.pop_back();
    if (++popped > budget) return false;
    if (stop && (popped & 255) == 0) stop();
    // Blockers that end before this cell begins.
    while (!f.pending.empty() && std::get<0>(f.pending.front()) <= dist) {
      std::pop_heap(f.pending.begin(), f.pending.end(), by_first);
      f.cover.add(std::get<1>(f.pending.back()), std::get<2>(f.pending.back()));
      f.pending.pop_back();
    }
    const int x = static_cast<int>(c % g.nx), y = static_cast<int>(c / g.nx);
    const bool contains_u = dist == 0.0;  // u in it or on its border: every direction
    if (!contains_u) {
      double a = 0, b = 0;
      span(x, y, a, b);
      if (f.cover.covers(a, b)) continue;  // hidden
      if (g.solid[c]) {
        f.pending.push_back({farthest(x, y), a, b});
        std::push_heap(f.pending.begin(), f.pending.end(), by_first);
        continue;  // no free segment enters it
      }
    }
    for (std::uint32_t i = v.corner_start[c]; i < v.corner_start[c + 1]; ++i) out.push_back(v.corner_items[i]);
    static constexpr int kSides[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& side : kSides) {
      const int nx = x + side[0], ny = y + side[1];
      if (nx < 0 || ny < 0 || nx >= g.nx || ny >= g.ny) continue;
      const std::size_t d = static_cast<std::size_t>(ny) * g.nx + nx;
      if (f.seen[d] == f.stamp) continue;
      f.seen[d] = f.stamp;
      f.frontier.push_back({nearest(nx, ny), d});
      std::push_heap(f.frontier.begin(), f.frontier.end(), by_first);
    }
  }
  return true;
}

const std::vector<std::uint32_t>& Environment::corner_neighbours(std::size_t k, const std::function<void()>& stop) const {
  Visibility& v = *visibility_;
  // An exception from `stop` leaves the flag unset (call_once), so a later call makes the list.
  std::call_once(v.once[k], [&] {
    std::vector<std::uint32_t>& out = v.lists[k];
    out.clear();
    // The clock is read every 16 segment tests (one can be dear on huge maps) and every 1024
    // corners, not for every corner: on maps of many corners the tangency tests are most of the
    // work, and a clock read per 16 of them cost a tenth of it.
    std::size_t sweeps = 0;
    auto consider = [&](std::size_t j) {
      if (j == k) return;
      const Corner& w = corners_[j];
      if (!tangent_at(corners_[k].point, w) || !tangent_at(w.point, corners_[k])) return;
      if (stop && (++sweeps & 15) == 0) stop();
      if (sweep(corners_[k].point, w.point, /*stop_at_first=*/true, nullptr, /*direct_only=*/true) == 0.0) {
        out.push_back(static_cast<std::uint32_t>(j));
      }
    };
    // Where solid cells hide most of the map (mazes, warehouses, rooms), only the corners of the
    // cells a flood can see are tried; elsewhere every corner.
    std::vector<std::uint32_t> candidates;
    if (v.any_solid && visible_candidates(k, candidates, stop)) {
      std::sort(candidates.begin(), candidates.end());
      for (std::uint32_t j : candidates) consider(j);
    } else {
      for (std::size_t j = 0; j < corners_.size(); ++j) {
        if (stop && (j & 1023) == 0) stop();
        consider(j);
      }
    }
    out.shrink_to_fit();
  });
  return v.lists[k];
}

Environment::~Environment() = default;
Environment::Environment(Environment&&) noexcept = default;
Environment& Environment::operator=(Environment&&) noexcept = default;

std::size_t Environment::edge_count() const { return index_->edges.size(); }

bool Environment::walled() const { return visibility_->any_solid; }

namespace {
/// Calls f(cell, t_exit) for every grid cell the segment [a, b] passes through (clipped to the
/// domain), in order from a; t_exit is the segment parameter (0 at a, 1 at b) where the walk
/// leaves that cell.
template <typename Grid, typename F>
void visit_cells(const Grid& g, Vec2 a, Vec2 b, F&& f) {
  // Clip to the domain (Liang-Barsky); outside it there are no cells.
  const Vec2 d = b - a;
  double lo = 0.0, hi = 1.0;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - g.domain.min.x, g.domain.max.x - a.x, a.y - g.domain.min.y,
                       g.domain.max.y - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0.0) lo = std::max(lo, t);
      else hi = std::min(hi, t);
    }
  }
  if (lo > hi) return;
  const Vec2 s = a + d * lo, e = a + d * hi;
  int x = g.cx(s.x), y = g.cy(s.y);
  const int x_end = g.cx(e.x), y_end = g.cy(e.y);
  const int step_x = d.x > 0 ? 1 : -1, step_y = d.y > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dx = std::abs(e.x - s.x), dy = std::abs(e.y - s.y);
  const double delta_x = dx > 0 ? g.cell / dx : inf, delta_y = dy > 0 ? g.cell / dy : inf;
  auto boundary_t = [&](double pos, double origin, int cellidx, int step, double span) {
    if (span <= 0) return inf;
    const double edge = origin + (cellidx + (step > 0 ? 1 : 0)) * g.cell;
    return std::abs(edge - pos) / span;
  };
  double t_x = boundary_t(s.x, g.domain.min.x, x, step_x, dx);
  double t_y = boundary_t(s.y, g.domain.min.y, y, step_y, dy);
  const int max_steps = g.nx + g.ny + 2;
  for (int steps = 0; steps <= max_steps; ++steps) {
    const bool last = x == x_end && y == y_end;
    const double t_exit = last ? 1.0 : lo + std::min({t_x, t_y, 1.0}) * (hi - lo);
    // f may return false to stop the walk.
    if (!f(static_cast<std::size_t>(y) * g.nx + x, t_exit)) return;
    if (last) break;
    if (t_x < t_y) {
      x += step_x;
      t_x += delta_x;
    } else {
      y += step_y;
      t_y += delta_y;
    }
    if (x < 0 || x >= g.nx || y < 0 || y >= g.ny) break;
  }
}

bool in_region(Vec2 p, const Region& r, double tol, bool boundary_counts) {
  const Side outer = locate(p, r.outer, tol);
  if (outer == Side::kOutside) return false;
  if (outer == Side::kBoundary) return boundary_counts;
  for (const Ring& h : r.holes) {
    const Side s = locate(p, h, tol);
    if (s == Side::kInside) return false;
    if (s == Side::kBoundary) return boundary_counts;
  }
  return true;
}
}  // namespace

/// in_region for a region with many edges (one huge polygon, a maze's walls united): the edges
/// near p from p's grid cell (edges are listed in every cell their padded box meets, so any
/// edge within the tolerance is there) and the crossing number of the ray to +x from the cells
/// of p's row, instead of every edge of the region.
bool Environment::in_region_indexed(Vec2 p, std::pair<std::uint32_t, std::uint32_t> range, const Box& box,
                                    double tol, bool boundary_counts) const {
  const Index& g = *index_;
  if (p.y < g.domain.min.y || p.y > g.domain.max.y || p.x < g.domain.min.x || p.x > g.domain.max.x) {
    return false;  // no edge near
  }
  const int row = g.cy(p.y), column = g.cx(p.x);
  auto ours = [&](std::uint32_t e) { return e >= range.first && e < range.second; };
  {
    const std::size_t c = static_cast<std::size_t>(row) * g.nx + column;
    for (std::uint32_t k = g.edge_start[c]; k < g.edge_start[c + 1]; ++k) {
      const std::uint32_t e = g.edge_items[k];
      if (ours(e) && point_segment_distance(p, g.edges[e].a, g.edges[e].b) <= tol) return boundary_counts;
    }
  }
  // Crossing number along the ray that leaves the region's box soonest (right, left, up or
  // down), walking the grid row or column the ray runs in: a point deep in one huge region
  // meets only the edges between it and the nearest side of the box.
  const double reach[4] = {box.max.x - p.x, p.x - box.min.x, box.max.y - p.y, p.y - box.min.y};
  const int dir = static_cast<int>(std::min_element(reach, reach + 4) - reach);
  if (reach[dir] < 0) return false;
  const bool horizontal = dir < 2;
  const int step = dir % 2 == 0 ? 1 : -1;
  const int end = horizontal ? (step > 0 ? g.cx(box.max.x + tol) + 1 : g.cx(box.min.x - tol) - 1)
                             : (step > 0 ? g.cy(box.max.y + tol) + 1 : g.cy(box.min.y - tol) - 1);
  thread_local EdgeMarks seen;
  seen.start(g.edges.size());
  bool inside = false;
  for (int i = horizontal ? column : row; i != end; i += step) {
    const std::size_t c = horizontal ? static_cast<std::size_t>(row) * g.nx + i : static_cast<std::size_t>(i) * g.nx + column;
    for (std::uint32_t k = g.edge_start[c]; k < g.edge_start[c + 1]; ++k) {
      const std::uint32_t e = g.edge_items[k];
      if (!ours(e) || !seen.first_visit(e)) continue;
      const Vec2 a = g.edges[e].a, b = g.edges[e].b;
      if (horizontal) {
        if ((a.y > p.y) != (b.y > p.y)) {
          const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
          if (step > 0 ? p.x < x : p.x > x) inside = !inside;
        }
      } else if ((a.x > p.x) != (b.x > p.x)) {
        const double y = a.y + (p.x - a.x) * (b.y - a.y) / (b.x - a.x);
        if (step > 0 ? p.y < y : p.y > y) inside = !inside;
      }
    }
  }
  return inside;
}

bool Environment::point_free(Vec2 p) const {
  const double tol = tolerance_;
  if (p.x < bounds_.min.x - tol || p.x > bounds_.max.x + tol || p.y < bounds_.min.y - tol ||
      p.y > bounds_.max.y + tol) {
    return false;
  }
  const Index& g = *index_;
  constexpr std::uint32_t kIndexedFrom = 64;  // edges; below, the plain ring test is cheaper
  auto inside = [&](const Region& r, std::pair<std::uint32_t, std::uint32_t> range, bool boundary_counts) {
    return range.second - range.first >= kIndexedFrom ? in_region_indexed(p, range, r.box, tol, boundary_counts)
                                                      : in_region(p, r, tol, boundary_counts);
  };
  if (has_boundary_) {
    bool in = false;
    for (std::size_t k = 0; k < containers_.size() && !in; ++k) {
      in = inside(containers_[k], g.container_edges[k], /*boundary_counts=*/true);
    }
    if (!in) return false;
  }
  const std::size_t c = static_cast<std::size_t>(g.cy(p.y)) * g.nx + g.cx(p.x);
  for (std::uint32_t k = g.region_start[c]; k < g.region_start[c + 1]; ++k) {
    const Region& r = obstacles_[g.region_items[k]];
    if (p.x < r.box.min.x - tol || p.x > r.box.max.x + tol || p.y < r.box.min.y - tol ||
        p.y > r.box.max.y + tol) {
      continue;
    }
    if (inside(r, g.obstacle_edges[g.region_items[k]], /*boundary_counts=*/false)) return false;
  }
  return true;
}

double Environment::sweep(Vec2 a, Vec2 b, bool stop_at_first, std::vector<std::pair<double, double>>* free_out,
                          bool direct_only) const {
  const Vec2 r = b - a;
  const double len2 = dot(r, r);
  const double len = std::sqrt(len2);
  if (len <= tolerance_) {
    const bool free = point_free(a);
    if (free && free_out) free_out->push_back({0.0, 1.0});
    return free ? 0.0 : len;
  }

  // Parameters where the segment meets a free-space boundary; between two consecutive ones the
  // segment is either wholly free or wholly blocked, decided by the midpoint.
  thread_local std::vector<double> cuts;
  cuts.clear();
  cuts.push_back(0.0);
  cuts.push_back(1.0);
  const double tol = tolerance_;
  const Index& g = *index_;
  // Edges seen in this sweep already (an edge may be listed in several cells).
  thread_local EdgeMarks seen;
  seen.start(g.edges.size());
  bool through_vertex = false;  // runs along an edge whose end lies strictly inside the segment
  auto test_edge = [&](std::uint32_t index) {
    if (!seen.first_visit(index)) return;
    const Edge& e = g.edges[index];
    const Vec2 s = e.b - e.a;
    const Vec2 q = e.a - a;
    const double denom = cross(r, s);
    const double slen = e.length;
    if (std::abs(denom) > 1e-12 * len * slen) {
      const double t = cross(q, s) / denom;
      const double u = cross(q, r) / denom;
      const double et = tol / len, eu = tol / std::max(slen, tol);
      if (t >= -et && t <= 1.0 + et && u >= -eu && u <= 1.0 + eu) {
        cuts.push_back(std::clamp(t, 0.0, 1.0));
      }
    } else if (std::abs(cross(q, r)) <= tol * len) {
      // Collinear: the overlap's ends are cuts.
      const double t0 = dot(q, r) / len2, t1 = dot(e.b - a, r) / len2;
      const double lo = std::max(0.0, std::min(t0, t1)), hi = std::min(1.0, std::max(t0, t1));
      if (lo <= hi) {
        cuts.push_back(lo);
        cuts.push_back(hi);
        if (direct_only) {
          // An end of the edge strictly inside the segment, and a corner.
          const double m = 2 * tol / len;
          for (const Vec2 end : {e.a, e.b}) {
            const double t = dot(end - a, r) / len2;
            if (t > m && t < 1 - m && is_corner_point(end)) through_vertex = true;
          }
        }
      }
    }
  };
  // Where the segment crosses the bounds (not walls, so not edges of the index).
  {
    const double p[4] = {-r.x, r.x, -r.y, r.y};
    const double q[4] = {a.x - bounds_.min.x, bounds_.max.x - a.x, a.y - bounds_.min.y, bounds_.max.y - a.y};
    for (int i = 0; i < 4; ++i) {
      if (p[i] == 0.0) continue;
      const double t = q[i] / p[i];
      if (t > 0.0 && t < 1.0) cuts.push_back(t);
    }
  }
  if (stop_at_first && !free_out) {
    // Whether any point is blocked, settled cell by cell along the walk so that a blocked segment
    // stops near where it is first blocked. Every edge meeting the segment inside a cell is
    // listed in that cell, so once the walk has left a cell (with a margin of one cell) the cuts
    // before it are all known and the pieces between them are final. A blocked midpoint is a
    // blocked point whatever is found later, so stopping early never changes the answer.
    const double min_gap = tol / len;
    double settled = 0.0;  // the last cut whose piece before it has been decided
    std::size_t pending = 2;  // cuts[pending..] are not yet settled (cuts[1] is the end, 1.0)
    auto settle_up_to = [&](double safe) {
      std::sort(cuts.begin() + static_cast<std::ptrdiff_t>(pending), cuts.end());
      while (pending < cuts.size() && cuts[pending] <= safe) {
        const double t = std::max(cuts[pending++], settled);
        if (t - settled > min_gap && !point_free(lerp(a, b, 0.5 * (settled + t)))) return true;
        settled = t;
      }
      return false;
    };
    bool blocked = false;
    double safe = 0.0;
    visit_cells(g, a, b, [&](std::size_t c, double t_exit) {
      if (g.solid[c]) {
        blocked = true;
        return false;
      }
      for (std::uint32_t k = g.edge_start[c]; k < g.edge_start[c + 1]; ++k) test_edge(g.edge_items[k]);
      if ((direct_only && through_vertex) || (pending < cuts.size() && settle_up_to(safe - 2.0 * min_gap))) {
        blocked = true;
        return false;
      }
      safe = t_exit;
      return true;
    });
    if (blocked) return len;  // how much is not asked when stopping at the first
    if (settle_up_to(1.0)) return len;
    return 1.0 - settled > min_gap && !point_free(lerp(a, b, 0.5 * (settled + 1.0))) ? len : 0.0;
  }
  visit_cells(g, a, b, [&](std::size_t c, double) {
    for (std::uint32_t k = g.edge_start[c]; k < g.edge_start[c + 1]; ++k) test_edge(g.edge_items[k]);
    return true;
  });
  if (cuts.size() == 2) {
    const bool free = point_free(lerp(a, b, 0.5));
    if (free && free_out) free_out->push_back({0.0, 1.0});
    return free ? 0.0 : len;
  }
  std::sort(cuts.begin(), cuts.end());
  double blocked = 0.0;
  const double min_gap = tol / len;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double t0 = cuts[i], t1 = cuts[i + 1];
    if (t1 - t0 <= min_gap) continue;
    if (!point_free(lerp(a, b, 0.5 * (t0 + t1)))) {
      blocked += (t1 - t0) * len;
      if (stop_at_first) return blocked;
    } else if (free_out) {
      if (!free_out->empty() && free_out->back().second >= t0 - min_gap) {
        free_out->back().second = t1;  // merge across a touching point
      } else {
        free_out->push_back({t0, t1});
      }
    }
  }
  return blocked;
}

bool Environment::is_corner_point(Vec2 p) const {
  return std::binary_search(corner_points_.begin(), corner_points_.end(), std::pair{p.x, p.y});
}

bool Environment::segment_free(Vec2 a, Vec2 b) const { return sweep(a, b, true) == 0.0; }

double Environment::blocked_length(Vec2 a, Vec2 b) const { return sweep(a, b, false); }

std::vector<std::pair<double, double>> Environment::free_intervals(Vec2 a, Vec2 b) const {
  std::vector<std::pair<double, double>> out;
  sweep(a, b, false, &out);
  return out;
}

std::optional<std::pair<double, double>> Environment::extent_along(Vec2 a, Vec2 b, double t0,
                                                                   double t1) const {
  // Clip against the bounds box (Liang-Barsky), then against the boundary pieces.
  const Vec2 d = b - a;
  double lo = t0, hi = t1;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - bounds_.min.x, bounds_.max.x - a.x, a.y - bounds_.min.y,
                       bounds_.max.y - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return std::nullopt;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0.0) lo = std::max(lo, t);
      else hi = std::min(hi, t);
    }
  }
  if (lo > hi) return std::nullopt;
  if (!has_boundary_) return std::pair{lo, hi};
  // Inside the boundary: the hull of the parts of [lo, hi] inside some piece.
  std::vector<double> cuts{lo, hi};
  const double len2 = dot(d, d);
  for (const Region& region : containers_) {
    auto add = [&](const Ring& ring) {
      for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
        const Vec2 e0 = ring[i], s = ring[(i + 1) % n] - e0;
        const double denom = cross(d, s);
        if (denom == 0.0) {
          if (cross(e0 - a, d) == 0.0 && len2 > 0) {
            cuts.push_back(dot(e0 - a, d) / len2);
            cuts.push_back(dot(e0 + s - a, d) / len2);
          }
          continue;
        }
        const double t = cross(e0 - a, s) / denom, u = cross(e0 - a, d) / denom;
        if (u >= 0.0 && u <= 1.0) cuts.push_back(t);
      }
    };
    add(region.outer);
    for (const Ring& h : region.holes) add(h);
  }
  std::sort(cuts.begin(), cuts.end());
  double first = 0, last = 0;
  bool found = false;
  auto inside = [&](double t) {
    const Vec2 p = lerp(a, b, t);
    return std::any_of(containers_.begin(), containers_.end(), [&](const Region& r) {
      return in_region(p, r, tolerance_, true);
    });
  };
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    const double t = cuts[i];
    if (t < lo || t > hi) continue;
    if (inside(t)) {
      if (!found) first = t;
      last = t;
      found = true;
    }
  }
  if (!found) return std::nullopt;
  return std::pair{first, last};
}

bool Environment::segment_clear_exactly(Vec2 a, Vec2 b) const { return disc_clear_exactly(a, b, radius_); }

bool Environment::disc_clear_exactly(Vec2 a, Vec2 b, double radius) const {
  // A point robot's free space has no inflation margin: the conservative queries are exact.
  if (radius <= 0.0 && radius_ <= 0.0) return a == b ? point_free(a) : segment_free(a, b);
  if (!(radius > 0.0)) return false;
  return exact_->disc_clear(a, b, radius, std::max(tolerance_, limits::kRelativeTolerance * radius));
}

struct ExactObstacles::Data {
  using ShapeBox = bg::model::box<BPoint>;
  Workspace workspace;
  std::vector<BPolygon> polygons;  // per obstacle (empty for circles)
  bg::index::rtree<std::pair<ShapeBox, std::uint32_t>, bg::index::rstar<16>> tree;
  std::optional<BPolygon> wall;
};

ExactObstacles::ExactObstacles(const Workspace& workspace) {
  auto d = std::make_shared<Data>();
  d->workspace = workspace;
  std::vector<std::pair<Data::ShapeBox, std::uint32_t>> boxes;
  d->polygons.resize(workspace.obstacles.size());
  for (std::uint32_t k = 0; k < workspace.obstacles.size(); ++k) {
    const Shape& shape = workspace.obstacles[k];
    Box b;
    if (const auto* c = std::get_if<CircleShape>(&shape)) {
      b = {{c->center.x - c->radius, c->center.y - c->radius}, {c->center.x + c->radius, c->center.y + c->radius}};
    } else {
      const Ring ring = shape_ring(shape, 8);
      b = bounding_box(ring);
      d->polygons[k] = to_boost(ring);
    }
    boxes.push_back({Data::ShapeBox(BPoint(b.min.x, b.min.y), BPoint(b.max.x, b.max.y)), k});
  }
  d->tree = decltype(d->tree)(boxes.begin(), boxes.end());
  if (workspace.boundary) d->wall = to_boost(*workspace.boundary);
  data_ = std::move(d);
}

bool ExactObstacles::disc_clear(Vec2 a, Vec2 b, double radius, double tol) const {
  const Data& d = *data_;
  const Box& bounds = d.workspace.bounds;
  const auto out = [&](Vec2 p) {
    return p.x < bounds.min.x - tol || p.x > bounds.max.x + tol || p.y < bounds.min.y - tol || p.y > bounds.max.y + tol;
  };
  if (out(a) || out(b)) return false;
  const bg::model::segment<BPoint> seg(BPoint(a.x, a.y), BPoint(b.x, b.y));
  // Only the obstacles whose boxes come within the radius of the segment's box.
  const Data::ShapeBox reach(BPoint(std::min(a.x, b.x) - radius, std::min(a.y, b.y) - radius),
                             BPoint(std::max(a.x, b.x) + radius, std::max(a.y, b.y) + radius));
  for (auto it = d.tree.qbegin(bg::index::intersects(reach)); it != d.tree.qend(); ++it) {
    const Shape& shape = d.workspace.obstacles[it->second];
    if (const auto* c = std::get_if<CircleShape>(&shape)) {
      if (point_segment_distance(c->center, a, b) - c->radius < radius - tol) return false;
      continue;
    }
    // bg::distance is 0 for a segment that enters the polygon, so this also refuses entering.
    if (bg::distance(seg, d.polygons[it->second]) < radius - tol) return false;
  }
  if (d.wall) {
    const bg::model::linestring<BPoint> line{BPoint(a.x, a.y), BPoint(b.x, b.y)};
    const bool inside = a == b ? bg::covered_by(BPoint(a.x, a.y), *d.wall) : bg::covered_by(line, *d.wall);
    if (!inside) return false;
    const bg::model::linestring<BPoint> ring(d.wall->outer().begin(), d.wall->outer().end());
    if (bg::distance(seg, ring) < radius - tol) return false;
  }
  return true;
}

std::optional<Vec2> Environment::free_point_near(Vec2 p) const {
  if (point_free(p)) return p;
  if (!segment_clear_exactly(p, p)) return std::nullopt;
  const double reach = 0.01 * radius_ + 100 * tolerance_;
  // Step out of whatever region holds the point (or back into the boundary), a few times, each
  // to the nearest point of that region's rings and a little beyond.
  Vec2 q = p;
  for (int step = 0; step < 4 && !point_free(q); ++step) {
    double best = std::numeric_limits<double>::infinity();
    Vec2 target = q;
    auto consider_ring = [&](const Ring& ring) {
      for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
        const Vec2 e0 = ring[i], e1 = ring[(i + 1) % n], d = e1 - e0;
        const double l2 = dot(d, d);
        const double t = l2 > 0 ? std::clamp(dot(q - e0, d) / l2, 0.0, 1.0) : 0.0;
        const Vec2 c = e0 + d * t;
        const double dist = distance(q, c);
        if (dist < best) {
          best = dist;
          // Beyond the edge by a few tolerances, along the way out (or the edge's normal).
          Vec2 away = dist > 0 ? (c - q) / dist : perp(d) / std::sqrt(l2);
          target = c + away * (8 * tolerance_);
        }
      }
    };
    for (const Region& r : obstacles_) {
      if (!in_region(q, r, tolerance_, false)) continue;
      consider_ring(r.outer);
      for (const Ring& h : r.holes) consider_ring(h);
    }
    if (has_boundary_ && std::none_of(containers_.begin(), containers_.end(),
                                      [&](const Region& r) { return in_region(q, r, tolerance_, true); })) {
      for (const Region& r : containers_) consider_ring(r.outer);
    }
    if (target == q) break;
    q = target;
  }
  if (!point_free(q) || distance(p, q) > reach || !segment_clear_exactly(p, q)) return std::nullopt;
  return q;
}

}  // namespace cpsm
