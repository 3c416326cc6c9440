#include <cpsm/geometry/shapes.hpp>

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <cmath>
#include <numbers>

namespace cpsm {

double signed_area2(const Ring& ring) {
  // Relative to the first vertex: far from the origin the plain shoelace sum cancels (a ring
  // 0.02 across at 1e6 has products of 1e12 and an area of 1e-4).
  if (ring.empty()) return 0.0;
  const Vec2 o = ring.front();
  double sum = 0.0;
  for (std::size_t i = 1, n = ring.size(); i + 1 < n; ++i) sum += cross(ring[i] - o, ring[i + 1] - o);
  return sum;
}

namespace {
int orientation(Vec2 a, Vec2 b, Vec2 c) {
  const double v = cross(b - a, c - a);
  const double scale = std::max({std::abs(b.x - a.x), std::abs(b.y - a.y), std::abs(c.x - a.x),
                                 std::abs(c.y - a.y), 1e-300});
  if (std::abs(v) <= 1e-12 * scale * scale) return 0;
  return v > 0 ? 1 : -1;
}
bool on_segment(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
}  // namespace

bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int o1 = orientation(a, b, c), o2 = orientation(a, b, d);
  const int o3 = orientation(c, d, a), o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

bool is_simple(const Ring& ring) {
  // Boost.Geometry's validity check (self-intersections and self-touching found by its
  // sectionalised sweep: O(n log n), where comparing every pair of edges took 40 s at 100,000
  // vertices), after the checks it leaves to us: no repeated consecutive points, a real area.
  const std::size_t n = ring.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(ring[i].x) || !std::isfinite(ring[i].y)) return false;
    if (ring[i] == ring[(i + 1) % n]) return false;  // zero-length edge
  }
  if (!(std::abs(signed_area2(ring)) > 0.0)) return false;
  namespace bg = boost::geometry;
  using BPoint = bg::model::d2::point_xy<double>;
  bg::model::polygon<BPoint> poly;
  for (const Vec2& p : ring) poly.outer().emplace_back(p.x, p.y);
  bg::correct(poly);
  bg::validity_failure_type failure;
  return bg::is_valid(poly, failure);
}

Ring normalized_ccw(Ring ring) {
  Ring out;
  out.reserve(ring.size());
  for (const Vec2& p : ring) {
    if (out.empty() || !(out.back() == p)) out.push_back(p);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (signed_area2(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

Side locate(Vec2 p, const Ring& ring, double tolerance) {
  bool inside = false;
  for (std::size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++) {
    const Vec2 a = ring[j], b = ring[i];
    const bool near = p.x >= std::min(a.x, b.x) - tolerance && p.x <= std::max(a.x, b.x) + tolerance &&
                      p.y >= std::min(a.y, b.y) - tolerance && p.y <= std::max(a.y, b.y) + tolerance;
    if (near && point_segment_distance(p, a, b) <= tolerance) return Side::kBoundary;
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside ? Side::kInside : Side::kOutside;
}

Box bounding_box(const Ring& ring) {
  Box box{ring.front(), ring.front()};
  for (const Vec2& p : ring) {
    box.min.x = std::min(box.min.x, p.x);
    box.min.y = std::min(box.min.y, p.y);
    box.max.x = std::max(box.max.x, p.x);
    box.max.y = std::max(box.max.y, p.y);
  }
  return box;
}

Box bounding_box(const Shape& shape) {
  if (const auto* poly = std::get_if<PolygonShape>(&shape)) return bounding_box(poly->points);
  if (const auto* c = std::get_if<CircleShape>(&shape)) {
    return {c->center - Vec2{c->radius, c->radius}, c->center + Vec2{c->radius, c->radius}};
  }
  const auto& r = std::get<RectangleShape>(shape);
  return {r.min, r.max};
}

Ring shape_ring(const Shape& shape, int circle_segments) {
  if (const auto* poly = std::get_if<PolygonShape>(&shape)) return normalized_ccw(poly->points);
  if (const auto* rect = std::get_if<RectangleShape>(&shape)) {
    return {rect->min, {rect->max.x, rect->min.y}, rect->max, {rect->min.x, rect->max.y}};
  }
  const auto& circle = std::get<CircleShape>(shape);
  const double step = 2.0 * std::numbers::pi / circle_segments;
  const double r = circle.radius / std::cos(step / 2.0);
  Ring ring;
  ring.reserve(circle_segments);
  for (int i = 0; i < circle_segments; ++i) {
    ring.push_back(circle.center + Vec2{std::cos(i * step), std::sin(i * step)} * r);
  }
  return ring;
}

}  // namespace cpsm
