#include <cpsm/geometry/limits.hpp>
#include <cpsm/geometry/workspace.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cpsm {

void SceneScale::add(Vec2 p) {
  if (clip) p = {std::clamp(p.x, clip->min.x, clip->max.x), std::clamp(p.y, clip->min.y, clip->max.y)};
  if (empty()) {
    box = {p, p};
  } else {
    box.min = {std::min(box.min.x, p.x), std::min(box.min.y, p.y)};
    box.max = {std::max(box.max.x, p.x), std::max(box.max.y, p.y)};
  }
  magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y)});
}

void SceneScale::add(const Shape& shape) {
  if (const auto* poly = std::get_if<PolygonShape>(&shape); poly && poly->points.empty()) return;
  if (clip) {
    const Box b = bounding_box(shape);
    if (b.max.x < clip->min.x || b.min.x > clip->max.x || b.max.y < clip->min.y || b.min.y > clip->max.y) return;
  }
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

double SceneScale::tolerance(double radius) const {
  const double relative = radius > 0 ? std::min(extent(), limits::kExtentPerRadius * radius) : extent();
  return limits::kRelativeTolerance * relative +
         limits::kUlpsOfMagnitude * std::numeric_limits<double>::epsilon() * magnitude;
}

SceneScale scene_scale(const Workspace& workspace) {
  SceneScale s;
  if (workspace.bounds.min.x <= workspace.bounds.max.x && workspace.bounds.min.y <= workspace.bounds.max.y) {
    s.clip = workspace.bounds;
  }
  for (const Shape& shape : workspace.obstacles) s.add(shape);
  if (workspace.boundary) {
    for (const Vec2& p : *workspace.boundary) s.add(p);
  }
  return s;
}

}  // namespace cpsm
