#pragma once
// Paths for every robot of a scenario: the chosen method per robot, robots and PSO's m values run
// in parallel on the TBB pool, results in robot order and independent of the thread count.
#include <cpsm/plan/progress.hpp>
#include <cpsm/plan/pso_planner.hpp>
#include <cpsm/plan/visibility_planner.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cpsm {

struct PlannerOptions {
  PlannerMethod method = PlannerMethod::kAuto;
  PsoPlannerParams pso;
  InflationParams inflation;
  /// auto: the visibility planner's budget before it falls back to PSO (seconds, > 0). Large
  /// enough that it never fires on maps of a few thousand edges, so results stay deterministic.
  double visibility_budget_seconds = 30.0;
  void validate() const;
};

/// The options a scenario's `planner:` section asks for.
PlannerOptions planner_options(const PlannerSettings& settings);

struct RobotPath {
  std::string method;       ///< "pso", "visibility" or "given"
  PlanStatus status = PlanStatus::kNotFound;
  Path path;
  double length = 0.0;
  double seconds = 0.0;     ///< wall time spent on this robot (not deterministic)
  /// The termination fired while this robot was planned: its path, if any, is the best found
  /// by then (PSO's best so far), not what an unlimited run gives.
  bool cut = false;
  std::optional<PsoPathResult> pso;  ///< the sweep over m, when PSO ran
  std::optional<double> optimal_length;  ///< the visibility optimum, when it was computed
};

/// One environment per distinct robot radius, each built on its first use (safe from any
/// thread: the others wait for it), then shared read-only (their visibility lists fill as they
/// are used). Lazy because not every solve needs them: a maze's lattice plan needs none, and on
/// a 128 x 128 maze building the three radii's took 0.13 s of a 1 s limit.
class Environments {
 public:
  Environments() = default;
  Environments(const Workspace& workspace, const std::vector<double>& radii, const InflationParams& inflation);
  Environments(Environments&&) noexcept;
  Environments& operator=(Environments&&) noexcept;
  ~Environments();

  /// The environment of `radius` (one of the radii given), built now if it was not yet;
  /// std::out_of_range for any other radius.
  const Environment& at(double radius) const;
  /// The radii given, ascending.
  std::vector<double> radii() const;
  /// Every radius's environment (those not built yet built now, in parallel), by radius.
  std::map<double, const Environment*> all() const;

 private:
  struct Slot;
  std::shared_ptr<const Workspace> workspace_;
  InflationParams inflation_;
  std::map<double, std::unique_ptr<Slot>> slots_;
};
/// The environments of `scenario`'s robot radii (built as they are used).
Environments build_environments(const Scenario& scenario, const InflationParams& inflation);

/// Plans each robot alone (the paper's Step 1). Robots with a given path keep it.
/// `progress`, when set, hears of every robot finished (from worker threads).
std::vector<RobotPath> plan_paths(const Scenario& scenario, const PlannerOptions& options,
                                  const Termination& termination = {}, const ProgressFn& progress = {});
/// The same with the environments built already (build_environments).
std::vector<RobotPath> plan_paths(const Scenario& scenario, const PlannerOptions& options,
                                  const Environments& environments, const Termination& termination,
                                  const ProgressFn& progress);

/// One robot, with an environment already built for its radius.
RobotPath plan_robot(const Environment& env, Vec2 start, Vec2 goal, const PlannerOptions& options,
                     std::uint64_t seed, const Termination& termination = {});

}  // namespace cpsm
