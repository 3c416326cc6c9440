#pragma once
// The verifier's pair test, internal (exposed for its tests): the exact smallest distance
// between the centres of two piecewise-linear timed motions (knots sorted by time), and when.
#include <cpsm/geometry/trajectory.hpp>

#include <utility>

namespace cpsm::detail {

std::pair<double, double> closest_approach(const Trajectory& a, const Trajectory& b);

}  // namespace cpsm::detail
