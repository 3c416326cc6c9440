#pragma once
// cpsm's front door: solve(scenario) runs the whole pipeline and returns the finished, verified
// plan, the same that `cpsm solve` writes (io's plan_to_json / save_plan write it).
//
// The whole method: a path for every robot (the paper's Step 1), a schedule by CPSM (Step 2),
// and, beyond the paper, path repair where no schedule can exist for the paths as planned (two
// robots meeting head-on where neither can wait out of the other's way): one robot of the pair is
// replanned around the other's path, the cheaper of the two, and the schedule is made again.
//
// The whole solve runs within one wall-clock budget (`time_limit`), shared out between the
// phases: planning may use up to 60% of it, planning, scheduling and repair together up to 90%,
// and the optional improvement stops at 80%, so that a caller keeps at least a tenth for
// verifying and writing. A phase cut short is reported in `SolveResult::phases`; a required one
// (planning, scheduling, repair) makes the result kTimeout, the optional improvement keeps the
// best schedule found so far. Below the limit nothing depends on the clock: the same seed gives
// the same result.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/plan/space_time.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/schedule/scheduler.hpp>
#include <cpsm/verify/verify.hpp>
#include <cpsm/version.hpp>

#include <atomic>

namespace cpsm {

/// The default `time_limit` (seconds): every instance of the benchmark sizes in
/// docs/BENCHMARKS.md finishes or is cut within it on a 2-core machine.
inline constexpr double kDefaultTimeLimit = 60.0;

/// What a caller (the command line, the Python package, a program) overrides of a scenario's
/// own settings; unset fields keep the scenario's.
struct SolveOverrides {
  std::optional<PlannerMethod> planner;
  std::optional<int> particles, iterations, m_min, m_max;
  std::optional<std::uint64_t> seed;
  std::optional<double> time_limit, safe_time;
  std::optional<CoordinationMethod> method;
  std::optional<ConflictModel> conflicts;
  std::optional<bool> repair;
  std::optional<bool> allow_collisions;
};

struct SolveOptions {
  PlannerOptions planner;
  ScheduleParams schedule;
  /// kAuto: CPSM first (up to 45% of the time limit for its schedule and repairs, 25% on grid
  /// maps, defined below, where its repairs rarely find a schedule that needs robots to make
  /// room and the space-time planner needs the time). Its schedule
  /// stands (and is improved, up to 40%) where its makespan and sum of arrival times are within
  /// 1 + space_time.lns_target (1%) of their lower bounds (each robot alone on its shortest
  /// path, not on the detour a repair gave it). Otherwise, on grid maps (1,000 obstacle corners
  /// or more for one robot size, where CPSM's improvement is slow), the space-time planner's
  /// prioritized plan from scratch is a probe: where its sum is lower than CPSM's at a makespan
  /// within that target of CPSM's, the large-neighbourhood search runs next (from the fresh plan
  /// where it is better in both, else from CPSM's trajectories) and CPSM's improvement after it,
  /// unless the space-time plan is within the target of the bounds. Elsewhere (open maps, or
  /// where the probe loses) CPSM's improvement runs first, and the search only where CPSM's
  /// improved plan exceeds `auto_ratio` times the bounds. The space-time plan is kept only when
  /// neither its makespan nor its sum of arrival times is higher than CPSM's. The paper's node
  /// model (ConflictModel::kNodes), robots with given paths and `repair` off (no path may
  /// change) make kAuto use CPSM alone; kSpaceTime with the node model is refused (validate()).
  /// Two exceptions to CPSM first: where the time limit cuts the paths, the space-time planner
  /// plans every robot in the time left; and on a maze (every start and goal on a lattice whose
  /// walls closed its loops, lattice::Survey::walled_maze), where fixed paths meet head on in
  /// corridors one robot wide, the space-time planner plans first, and the paper's method runs
  /// only where it found no plan before the limit.
  CoordinationMethod method = CoordinationMethod::kAuto;
  double auto_ratio = 1.1;  ///< >= 1
  SpaceTimeParams space_time;
  bool repair = true;
  /// The paper's node model separates robots at crossing nodes only, so its plans may collide
  /// between nodes. Such a plan is a result only when this is set (status kSolved, the plan
  /// marked collision_free: false); otherwise the status is kCollides. Never needed by the
  /// continuous model, whose plans always pass the verifier.
  bool allow_collisions = false;
  int max_repairs = -1;  ///< -1: twice the number of robots
  /// After a schedule is found: try rerouting one robot of a long head-on shared stretch around
  /// the other (side by side), keeping each change only if the makespan drops (or stays while the
  /// robots' total travel and waiting time drops). Attempts, >= 0; -1: three times the number
  /// of robots. Needs `repair`.
  int improvement_attempts = -1;
  /// Wall-clock budget of the whole solve in seconds, > 0; infinity: none.
  double time_limit = kDefaultTimeLimit;
  /// When set, a caller (any thread) may store true to stop the solve as if the time ran out.
  const std::atomic<bool>* cancel = nullptr;
  /// Hears of each robot planned, the scheduling, each repair and each improvement attempt
  /// (thread-safe, see progress.hpp).
  ProgressFn progress;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
  /// The options the scenario's own settings ask for (its `planner:` section: method, PSO
  /// parameters, seed, time limit; its `schedule:` section: safe time, method), with
  /// `overrides` on top. solve(scenario) uses them without overrides. Throws
  /// std::invalid_argument naming the field for settings out of range (as validate() does).
  static SolveOptions from(const Scenario& scenario, const SolveOverrides& overrides = {});
};

/// What one phase did: "planning" (robots), "scheduling" (1: the first schedule), "repairing"
/// (repairs made), "improving" (attempts made of those planned), "space-time" (robots planned),
/// "verifying" (1: the finished plan verified).
struct PhaseReport {
  std::string name;
  double seconds = 0.0;
  std::size_t done = 0, total = 0;
  bool cut = false;  ///< stopped by the time limit or the cancel flag
};

struct Repair {
  std::size_t robot = 0;        ///< rerouted
  std::size_t around = 0;       ///< the robot it was rerouted around
  double old_length = 0, new_length = 0;
  bool optional = false;        ///< made to shorten the makespan, not because no schedule existed
};

enum class SolveStatus {
  kSolved,
  kNoPath,      ///< culprits: the robots without a path
  kNoSchedule,  ///< culprits: the robots that cannot pass each other
  kTimeout,     ///< a required phase was cut (`cut_phase`); culprits: the robots it had not settled
  /// The verifier refused the finished plan: a defect in cpsm (please report it with the
  /// scenario). `plan` and `verification` say what is wrong; the command line writes nothing.
  kUnverified,
  /// The paper's node model (ConflictModel::kNodes) gave a plan whose discs collide between the
  /// nodes, and `allow_collisions` is off: `plan` and `verification` say where.
  kCollides,
};
const char* to_string(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::kSolved;
  /// Which coordination produced the schedule: "cpsm" or "space-time"; and why (auto).
  std::string method = "cpsm";
  std::string method_note;
  /// Per robot, what produced its trajectory: "cpsm" or "space-time" (within a space-time plan,
  /// robots the improvement left alone keep CPSM's); empty where no plan was found.
  std::vector<std::string> trajectory_method;
  /// The space-time planner's run, when it ran (its trajectories moved into `schedule`).
  std::optional<SpaceTimeResult> space_time;
  std::vector<RobotPath> paths;
  ScheduleResult schedule;
  std::vector<Repair> repairs;
  std::string message;
  std::vector<std::size_t> culprits;
  Vec2 where;
  std::vector<PhaseReport> phases;  ///< in the order they ran
  std::string cut_phase;            ///< kTimeout: the required phase the limit cut

  /// kSolved (and kUnverified, kCollides): the finished plan, all that the plan file holds: paths,
  /// trajectories, the schedule's kind and safe time, the passing orders and the project
  /// diagram (`plan->project`), `collision_free`, the seed and cpsm's version.
  std::optional<PlanFile> plan;
  /// The project diagram of the schedule (the paper's Tables II-IV), where `plan` is set.
  std::optional<ProjectDiagram> project;
  /// The continuous-time verifier's report on `plan` (empty where there is no plan). Not ok()
  /// only for kUnverified, kCollides and the node model with allow_collisions.
  VerifyReport verification;
};

/// Solves with the scenario's own settings (SolveOptions::from).
SolveResult solve(const Scenario& scenario);
/// Solves with the given options (start from SolveOptions::from(scenario) to keep the
/// scenario's settings). Throws std::invalid_argument for options out of range; every expected
/// outcome (no path, no schedule, the time limit) is a status, not an exception.
SolveResult solve(const Scenario& scenario, const SolveOptions& options);

/// The geometry and limits of each robot on its current path.
std::vector<PathGeometry> path_geometries(const Scenario& scenario, const std::vector<RobotPath>& paths);
std::vector<MotionLimits> motion_limits(const Scenario& scenario);

}  // namespace cpsm
