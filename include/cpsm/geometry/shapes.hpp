#pragma once
// The obstacle shapes of the scenario format and the polygon helpers they need.
#include <cpsm/geometry/vec2.hpp>

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace cpsm {

/// A closed polygon ring, without a repeated closing point.
using Ring = std::vector<Vec2>;

struct PolygonShape {
  Ring points;  ///< simple polygon, either orientation, convex or not
};
struct CircleShape {
  Vec2 center;
  double radius = 0.0;  ///< > 0
};
struct RectangleShape {
  Vec2 min;
  Vec2 max;
};
using Shape = std::variant<PolygonShape, CircleShape, RectangleShape>;

/// Twice the signed area: > 0 for counter-clockwise rings.
double signed_area2(const Ring& ring);
/// True when no two non-adjacent edges of the ring meet and adjacent ones only share their vertex.
bool is_simple(const Ring& ring);
/// The ring counter-clockwise, with consecutive duplicate points removed.
Ring normalized_ccw(Ring ring);
/// Where a point lies with respect to a ring; `tolerance` is the width of the boundary band.
enum class Side { kOutside, kBoundary, kInside };
Side locate(Vec2 p, const Ring& ring, double tolerance);
Box bounding_box(const Ring& ring);
/// The box around a shape (a circle's, not its polygon's).
Box bounding_box(const Shape& shape);

/// The shape as a counter-clockwise ring. Circles become the regular polygon with
/// `circle_segments` sides circumscribed about the circle (so the ring contains the circle).
Ring shape_ring(const Shape& shape, int circle_segments);
/// The segment [a,b] against segment [c,d]: true when they share at least one point.
bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

}  // namespace cpsm
