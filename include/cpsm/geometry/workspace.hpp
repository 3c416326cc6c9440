#pragma once
// The static world of a scenario: where centres may go, the walls, the obstacles as given.
#include <cpsm/geometry/shapes.hpp>

namespace cpsm {

struct Workspace {
  Box bounds;                    ///< where robot centres may go (not a wall)
  std::optional<Ring> boundary;  ///< a wall: every disc stays inside this simple polygon
  std::vector<Shape> obstacles;  ///< as given, never inflated
};

}  // namespace cpsm
