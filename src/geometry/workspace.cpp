#include <cpsm/geometry/limits.hpp>
#include <cpsm/geometry/workspace.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cpsm {

void SceneScale::add(Vec2 p) {
  if (empty()) {
    box = {p, p};
  } else {
    box.min = {std::min(box.min.x, p.x), std::min(box.min.y, p.y)};
    box.max = {std::max(box.max.x, p.x), std::max(box.max.y, p.y)};
  }
  magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y)});
}

void SceneScale::add(const Shape& shape) {
  if (const auto* poly = std::get_if<PolygonShape>(&shape)) {
    for (const Vec2& p : poly->points) add(p);
  } else if (const auto* c = std::get_if<CircleShape>(&shape)) {
    add(c->center - Vec2{c->radius, c->radius});
    add(c->center + Vec2{c->radius, c->radius});
  } else {
    const auto& r = std::get<RectangleShape>(shape);
    add(r.min);
    add(r.max);
  }
}

void SceneScale::add_length(double length) { longest_length = std::max(longest_length, std::abs(length)); }

double SceneScale::extent() const {
  const double box_side = empty() ? 0.0 : std::max(box.width(), box.height());
  return std::max(box_side, longest_length);
}

double SceneScale::tolerance() const {
  return limits::kRelativeTolerance * extent() +
         limits::kUlpsOfMagnitude * std::numeric_limits<double>::epsilon() * magnitude;
}

SceneScale scene_scale(const Workspace& workspace) {
  SceneScale s;
  for (const Shape& shape : workspace.obstacles) s.add(shape);
  if (workspace.boundary) {
    for (const Vec2& p : *workspace.boundary) s.add(p);
  }
  return s;
}

}  // namespace cpsm
