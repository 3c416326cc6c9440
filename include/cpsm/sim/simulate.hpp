#pragma once
// Execution of a plan when robots are late. Each robot follows its path as fast as its limits
// allow, but at every conflict zone it waits for the robots that the plan lets pass first
// (event-driven, like an action dependency graph; Hönig et al., "Persistent and Robust Execution
// of MAPF Schedules in Warehouses", RA-L 2019) instead of for clock times. The orders are read
// off the plan's own trajectories, so any plan file works, not only cpsm's.
//
// Why this is safe: a passing order is a set of coordination-space rectangles (conflicts.hpp)
// "the second robot does not reach a before the first has reached b", which holds whatever the
// speeds; and holding robots back never adds an edge to the network of orders, so a plan whose
// orders are acyclic cannot deadlock under any delays. The executed trajectories are checked by
// the independent verifier all the same.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/schedule/conflicts.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cpsm {

/// Robot `robot` (a name in the plan) stops for `duration` at time `at`: it is held where it is
/// then (an acceleration-limited robot brakes to rest there) and moves on no earlier than
/// at + duration.
struct Delay {
  std::string robot;
  double at = 0.0;        ///< >= 0
  double duration = 0.0;  ///< >= 0
};

/// "r2:15@40": robot r2 stops for 15 at time 40. Throws std::invalid_argument saying why.
Delay parse_delay(const std::string& text);

/// `count` delays of robots drawn uniformly, at times uniform over the plan's makespan, each
/// lasting between 2% and `max_fraction` of the makespan; reproducible from `seed`. `count` in
/// [0, limits::kMaxDelays], `max_fraction` in [limits::kMinDelayFraction,
/// limits::kMaxDelayFraction]; otherwise throws std::invalid_argument naming the argument.
std::vector<Delay> random_delays(const PlanFile& plan, int count, std::uint64_t seed,
                                 double max_fraction = 0.2);

struct SimulateOptions {
  std::vector<Delay> delays;
  ConflictParams conflicts;
  /// Slack, relative to max(1, makespan), when reading a passing order off the plan's times.
  double order_tolerance = 1e-6;
};

enum class SimulationStatus { kCompleted, kDeadlock };
const char* to_string(SimulationStatus status);

struct AppliedDelay {
  Delay delay;
  std::size_t robot = 0;
  bool effective = false;  ///< false: the robot had already arrived
  double s = 0.0;          ///< arc position where it was held
  Vec2 where;
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  PlanFile executed;  ///< the plan with the executed trajectories (schedule "executed")
  std::vector<double> planned_arrival, arrival;
  double planned_makespan = 0.0, makespan = 0.0;
  std::vector<double> waiting;  ///< per robot, executed, delays included
  std::vector<AppliedDelay> delays;  ///< in time order
  std::size_t zones = 0;
  std::size_t orders_read = 0;      ///< orders the plan's times state exactly
  std::size_t orders_inferred = 0;  ///< plan's times fit no order exactly: first at the crossing
  std::string message;              ///< why, on deadlock
  std::vector<std::string> culprits;
};

/// Throws std::invalid_argument for a delay naming no robot of the plan or a negative time, and
/// for a plan whose trajectories are empty.
SimulationResult simulate(const PlanFile& plan, const SimulateOptions& options = {});

}  // namespace cpsm
