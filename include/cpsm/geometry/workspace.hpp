#pragma once
// The static world of a scenario: where centres may go, the walls, the obstacles as given.
#include <cpsm/geometry/shapes.hpp>

#include <optional>

namespace cpsm {

struct Workspace {
  Box bounds;                    ///< where robot centres may go (not a wall)
  std::optional<Ring> boundary;  ///< a wall: every disc stays inside this simple polygon
  std::vector<Shape> obstacles;  ///< as given, never inflated
};

/// The size of what a scene holds (obstacles, boundary, robots), so that tolerances and indexes
/// follow the scene itself, not its bounds (which may be far larger than anything in them),
/// nor geometry no robot can reach: with `clip` set (the bounds, where every centre stays),
/// what lies outside it counts only up to the clip box (a shape entirely outside it, not at all).
struct SceneScale {
  Box box{{1.0, 1.0}, {-1.0, -1.0}};  ///< empty until something is added
  double magnitude = 0.0;             ///< largest |coordinate|
  double longest_length = 0.0;        ///< largest radius added
  std::optional<Box> clip;            ///< what may count (unset: everything)

  void add(Vec2 p);
  void add(const Shape& shape);
  void add_length(double length);
  bool empty() const { return box.min.x > box.max.x; }
  /// The larger side of the box, or the longest length if that is larger (0 when empty).
  double extent() const;
  /// limits::kRelativeTolerance of the extent plus the rounding of the largest coordinate.
  double tolerance() const;
  /// The tolerance of a robot of this radius: as tolerance(), but the relative part at most
  /// limits::kRelativeTolerance * limits::kExtentPerRadius * radius (for radius > 0), so that
  /// a small robot in a large scene is not allowed a rounding slack of its own size.
  double tolerance(double radius) const;
};

/// The scale of the obstacles and the boundary (not the bounds), clipped to the bounds.
SceneScale scene_scale(const Workspace& workspace);

}  // namespace cpsm
