#pragma once
// Timing for robots on fixed paths: a passing order at every conflict zone, then the earliest
// times that honour all orders, as a simple temporal network (difference constraints between
// the times robots pass points of their paths; Dechter, Meiri & Pearl 1991), solved by a
// longest-path pass in topological order. A cycle in the network is a deadlock and is reported,
// never looped on. The orders follow the paper's CPSM (Section III.B): a robot whose float can
// absorb a conflict yields; among equals the one with the larger total float passes first; the
// critical robot keeps its full speed wherever the others' floats allow it. Where those orders
// cycle (fleets of hundreds of crossing robots), a prioritized pass gives orders without a
// cycle: the critical robots first at full speed, each other robot passing first wherever it
// clears a zone before the more critical one comes (src/schedule/priority_pass.hpp).
// Paper: "Path Planning for Multi-robot Systems Using PSO and Critical Path Schedule Method"
// (docs/PAPER.md).
#include <cpsm/plan/progress.hpp>
#include <cpsm/plan/termination.hpp>
#include <cpsm/plan/timing.hpp>
#include <cpsm/schedule/conflicts.hpp>

#include <optional>
#include <string>

namespace cpsm {

enum class ConflictModel {
  kContinuous,  ///< discs apart at every instant (default), ST on top where given
  kNodes,       ///< the paper's model: only ST between passes of each crossing point
};

struct ScheduleParams {
  std::optional<double> safe_time;  ///< ST, >= 0
  ConflictModel model = ConflictModel::kContinuous;
  ConflictParams conflicts;
  /// Rounds of deciding the orders again on the times the schedule gives, keeping an improved
  /// makespan, >= 0.
  int improvement_rounds = 4;
  /// After the orders are chosen: local search over the orders of each crowded point (three or
  /// more robots whose zones meet within their sizes): the robots' passing sequence there is
  /// re-ordered (one robot moved at a time) and every zone of the point ordered by it, keeping
  /// a change only where the makespan drops, or the sum of arrival times at an equal makespan.
  /// At most this many schedules are evaluated (each a solve of the timing network), >= 0; 0:
  /// none. Fewer on large networks: at most 4 M node visits in all, so that the search never
  /// costs more than a few hundred milliseconds (none past about 400 k nodes), and never past
  /// the termination.
  int order_search_evaluations = 2000;
};

enum class ScheduleStatus {
  kSolved,
  kInfeasible,  ///< two robots must pass where neither can wait (culprits: the pair)
  kDeadlock,    ///< every order cpsm tried waits on itself (culprits: the robots in the cycle)
  kTimeout,     ///< the termination fired before the orders were settled (no schedule)
};
const char* to_string(ScheduleStatus status);

/// How the passing orders were first found (before the improvement rounds and the search).
enum class OrderMethod {
  kFloatRule,       ///< CPSM's float rule at every zone (no cycle)
  kOnlineOrder,     ///< the float rule zone by zone, flipped where it would close a cycle
  kPrioritized,     ///< the prioritized pass: critical robots first, the others in their gaps
  kGlobalPriority,  ///< one global priority (last resort)
};
const char* to_string(OrderMethod method);

struct PassingDecision {
  std::size_t zone = 0;
  std::size_t first = 0, second = 0;  ///< robots
  bool forced = false;                ///< only this order was possible
  double first_time = 0, second_time = 0;  ///< when each passes the zone's crossing point
};

struct ScheduleResult {
  ScheduleStatus status = ScheduleStatus::kSolved;
  std::vector<Trajectory> trajectories;  ///< per robot, in the plan format's knots
  std::vector<double> arrival;           ///< per robot
  std::vector<double> waiting;           ///< total waiting per robot
  std::vector<double> free_time;         ///< each robot's time alone at full speed
  double makespan = 0.0;
  ConflictZones zones;
  std::vector<PassingDecision> decisions;
  OrderMethod order_method = OrderMethod::kFloatRule;
  /// Wall-clock seconds of each step (for benchmarks; not part of any output file).
  struct Seconds {
    double conflicts = 0, network = 0, orders = 0, rounds = 0, search = 0, trajectories = 0;
  } seconds;
  bool rounds_cut = false;               ///< the termination stopped the improvement rounds
  std::size_t order_evaluations = 0;     ///< schedules the order search evaluated
  std::size_t order_improvements = 0;    ///< of those, kept
  std::string message;                   ///< why, when not solved
  std::vector<std::size_t> culprits;     ///< robots involved, when not solved
  Vec2 where;                            ///< where, when not solved
};

/// `termination` bounds the whole call: when it fires during conflict detection or before the
/// first schedule, the result is kTimeout; during the improvement rounds, the best schedule so
/// far is kept (and `rounds_cut` set). `progress`, when set, hears of conflict detection
/// ("scheduling", robots done of all) from this thread.
ScheduleResult schedule_paths(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                              const ScheduleParams& params, const Termination& termination = {},
                              const ProgressFn& progress = {});

}  // namespace cpsm
