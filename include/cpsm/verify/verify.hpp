#pragma once
// The continuous-time check of a plan: analytic closest approach of piecewise-linear motions,
// no sampling. It reads only the plan format and shares no code with the planners or the
// scheduler (its geometry is Boost.Geometry's and its own), so it can judge them.
#include <cpsm/io/plan_file.hpp>

#include <string>
#include <vector>

namespace cpsm {

enum class ViolationKind {
  kMalformed,      ///< not a plan that can be checked (io's plan_problems): nothing else is checked
  kRobotOverlap,   ///< two discs overlap
  kObstacle,       ///< a disc overlaps an obstacle (amount: radius + depth of the centre inside)
  kBoundary,       ///< a disc leaves the boundary polygon (amount: radius + distance outside)
  kBounds,         ///< a centre leaves the bounds
  kSpeed,          ///< faster than max_speed
  kAcceleration,   ///< speed changes faster than max_accel
  kStart,          ///< the first knot is not the start
  kGoal,           ///< the last knot is not the goal
  kSafeTime,       ///< two robots pass a point their paths share less than the plan's safe_time apart
};
const char* to_string(ViolationKind kind);

struct Violation {
  ViolationKind kind;
  std::vector<std::string> robots;
  double time = 0.0;  ///< when (the worst instant)
  Vec2 where;         ///< where (a robot's centre then)
  double amount = 0;  ///< by how much (overlap depth, excess speed, ...)
  std::string message;
};

struct VerifyOptions {
  /// Slack for rounding, relative to the scene's extent: the absolute tolerance is
  /// tolerance * extent + 16 * DBL_EPSILON * magnitude, where the extent is the larger side of
  /// the box around everything in the plan that a robot inside the bounds can reach (obstacles,
  /// boundary, starts, goals, every knot, clipped to the bounds; not the bounds themselves) or
  /// the largest radius if larger, and the magnitude is its largest coordinate. For a robot of
  /// radius r > 0 the extent counts at most limits::kExtentPerRadius * r (its slack is at most
  /// 1e-5 of its radius plus rounding); a pair takes the larger of its two robots' slacks.
  /// Overlaps, penetrations, bound and speed excesses up to it are taken as rounding. The
  /// default is ten times the planners' own slack for "touching" (limits::kRelativeTolerance),
  /// so that a path that touches an obstacle passes and nothing measurably deeper does.
  double tolerance = 1e-8;
  /// At most this many violations are recorded (the report is still not ok() beyond them).
  std::size_t max_violations = 1000;
  /// Also compute every pair's smallest gap exactly (else pairs whose swept boxes are farther
  /// apart than the closest pair found are only bounded), into VerifyReport::pair_gaps.
  bool all_pairs = false;
};

struct PairGap {
  std::size_t a = 0, b = 0;
  double gap = 0.0;   ///< centre distance minus both radii (< 0: overlap)
  double time = 0.0;
};

struct VerifyReport {
  std::vector<Violation> violations;
  bool ok() const { return violations.empty(); }
  /// The first violation that no robot could execute (a malformed plan, a trajectory that does
  /// not begin at the start or end at the goal, too fast, too sudden, outside the bounds), as
  /// opposed to a collision; nullptr when there is none. `simulate`, `render` and `export`
  /// refuse such a plan.
  const Violation* first_impossible() const;
  std::optional<PairGap> closest_pair;       ///< smallest gap over all pairs and times
  std::vector<PairGap> pair_gaps;            ///< every pair's smallest gap, with all_pairs
  double min_obstacle_clearance = 0.0;       ///< over robots and time; +inf with no obstacles
  std::string min_obstacle_robot;
  double min_boundary_clearance = 0.0;       ///< +inf without a boundary
  std::vector<double> arrival;               ///< last-knot time per robot
  double makespan = 0.0;
  double tolerance = 0.0;                    ///< the scene's absolute tolerance (VerifyOptions; a robot's may be less)
};

VerifyReport verify_plan(const PlanFile& plan, const VerifyOptions& options = {});

}  // namespace cpsm
