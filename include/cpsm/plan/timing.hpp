#pragma once
// Time along a path: the fastest rest-to-rest motion under a speed limit and, where set, an
// acceleration limit (trapezoidal or triangular speed profile), as knots of the plan format.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/path.hpp>

#include <optional>
#include <vector>

namespace cpsm {

struct MotionLimits {
  double max_speed = 1.0;           ///< > 0
  std::optional<double> max_accel;  ///< > 0, or none: speed may change at once
};

/// Shortest time to cover `distance` from rest to rest.
double travel_time(double distance, const MotionLimits& limits);

/// Time at which the fastest rest-to-rest motion over `total` reaches arc length s.
double profile_time_at(double s, double total, const MotionLimits& limits);

/// Knots for the path starting at rest at `start_time`. With an acceleration limit the ramps are
/// cut into `ramp_slices` time slices each (>= 1), and every path vertex is a knot too: each
/// piece moves at the average speed of the continuous profile over it, so the speed changes by
/// max_accel * (mean of the two pieces' durations) between pieces, and the knot times are exact.
Trajectory time_path(const Path& path, const MotionLimits& limits, double start_time = 0.0,
                     int ramp_slices = 16);

/// The first time at which a trajectory has covered arc length s of its path (its last knot's
/// time beyond the end).
double time_reaching(const Trajectory& trajectory, double s);

/// The last time at which it is still at or before arc length s: when it moves on from s (its
/// last knot's time at or beyond the end).
double time_leaving(const Trajectory& trajectory, double s);

/// time_reaching and time_leaving for many queries on one trajectory: the distance covered at
/// each knot is summed once, so that each query is a binary search instead of a walk over the
/// knots (a fleet's plan asks twice per conflict zone). The two functions are one query each.
class TrajectoryClock {
 public:
  explicit TrajectoryClock(const Trajectory& trajectory);
  double reaching(double s) const;  ///< = time_reaching(trajectory, s)
  double leaving(double s) const;   ///< = time_leaving(trajectory, s)

 private:
  const Trajectory* trajectory_;
  std::vector<double> covered_;  // per knot: arc length covered on arriving there
};

/// The path a trajectory moves along: its knots without repeats (waits) and without the knots in
/// the middle of straight stretches (acceleration ramps are cut into many), so that conflicts
/// found on it are those of the geometric path. A trajectory that never moves traces its one
/// point twice (start and goal), as the single-robot planners write a robot already at its goal.
Path traced_path(const Trajectory& trajectory);

/// A plan robot's limits (a max_accel of 0 or none: speed may change at once).
MotionLimits motion_limits(const PlanRobot& robot);

}  // namespace cpsm
