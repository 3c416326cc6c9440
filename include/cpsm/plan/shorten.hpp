#pragma once
// Local shortening of a collision-free polyline, keeping it collision-free: greedy shortcuts
// (drop waypoints whose neighbours see each other) and vertex relaxation (pull each waypoint
// towards the chord of its neighbours as far as the free space allows). Every step only shortens
// the path and every new segment is tested, so the result is never longer and stays free. It
// stays in the path's homotopy class, so it cannot fix a path that goes round the wrong side.
#include <cpsm/geometry/environment.hpp>
#include <cpsm/plan/path.hpp>

namespace cpsm {

struct ShortenParams {
  int passes = 8;            ///< relaxation sweeps over the waypoints, >= 0
  int bisection_steps = 24;  ///< per waypoint and sweep, >= 1
};

Path shorten_path(const Environment& env, Path path, const ShortenParams& params = {});

}  // namespace cpsm
