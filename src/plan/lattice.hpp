#pragma once
// Many robots on a lattice: where every start and goal lies on one square lattice whose spacing
// exceeds the largest robot's diameter (the MAPF benchmark maps, MovingAI instances, any map of
// unit cells), robots can be moved one lattice step at a time, all in step, by PIBT: Priority
// Inheritance with Backtracking (Okumura, Machida, Defago, Tamura, "Priority inheritance with
// backtracking for iterative multi-agent path finding", IJCAI 2019 / Artificial Intelligence
// 2022). Each step, robots choose their next vertex in priority order (the longer a robot has
// been away from its goal, the higher); a robot that wants a vertex another occupies lends that
// one its priority, which then moves first, and backtracks when it cannot. PIBT scales to
// thousands of robots on dense maps, where planning one robot after another (prioritized
// planning) runs out of room or time. PIBT alone can cycle for ever (two robots facing each
// other in a corridor); LaCAM (Okumura, AAAI 2023) searches over configurations depth first,
// with PIBT generating each successor under constraints (robot r's next vertex is v) added one
// at a time, which makes the whole complete; and PIBT's swap (LaCAM2, Okumura, IJCAI 2023)
// lets a robot back away to the nearest place to pass, pulling the other along.
//
// Continuous-time safety, not only at the lattice's vertices: every robot moves one step in the
// same time (the slowest robot's), at constant speed. Two robots on distinct vertices, moving or
// not, never come closer than the spacing h, with one exception: a robot entering the vertex
// another leaves at right angles comes within h / sqrt(2). So a robot may follow another into its
// vertex only straight on, unless the diameters fit within h / sqrt(2); swaps are never allowed.
// Robots with an acceleration limit are left to the other planners (they cannot change speed at
// once at each step).
//
// Where LaCAM runs out of its successors (a perfect maze: every corridor one robot wide, robots
// meeting head on must back away into a branch, which PIBT's pushing does not find), and also
// after it solved, the repair of MAPF-LNS2 (Li, Chen, Harabor, Stuckey, Koenig, AAAI 2022) plans
// on the same lattice under the same step rules: prioritized planning in which each robot takes
// the path with the fewest collisions against those before it (safe-interval planning with
// collisions counted), robots whose starts many others' ways pass first and those whose goals
// many pass last; then groups around a collision replanned until none is left. Where a
// neighbourhood left the collisions as they were, the next is a make-way move (cpsm's): one
// robot of a colliding pair planned anew to keep out of the other's way at any others' cost,
// every other time with the other held at its start for 1-32 steps first, then the robots it
// now runs into (those in the pockets it needs) planned anew around it; that settles what
// groups of robots planned one after another rarely find: two robots head on in a corridor
// whose pockets others take, or side by side at their starts, each to pass the other's (on
// perfect mazes with 100 robots the repair's longest runs went from 164-264 neighbourhoods to
// 38; with 1,000 robots on the room map from 630 to 365). Its plan is kept where LaCAM has
// none or where its sum of arrival steps is lower. On maps with few loops (mazes) the repair
// runs first, with robots planned after those whose ways pass their goals, and LaCAM only
// where it gives up; there, while the collisions stop dropping, the groups grow (up to four
// times their size, `Params::maze_growth`) and every other one is MAPF-LNS's agent-based
// neighbourhood (Li et al., IJCAI 2021: the most delayed robot of a collision and the robots
// in its shortest way, `Params::maze_delayed`); on perfect mazes the search counts a collision
// that has become certain (a robot resting on the one way ahead, reached too late) before it
// happens (`Params::maze_bound`); and repairs with their own seeds can race side by
// side (a portfolio, `Params::maze_portfolio`), the one finished with the least work kept.
#include <cpsm/geometry/trajectory.hpp>
#include <cpsm/plan/termination.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace cpsm::lattice {

struct Params {
  /// Seed of the tie-breaks among equally good vertices (PIBT's randomness).
  std::uint64_t seed = 1;
  /// Most lattice vertices, >= 1; a finer lattice is not tried.
  std::size_t max_vertices = 4'000'000;
  /// Most entries of the robots' distance tables (robots x vertices), >= 1.
  std::size_t max_table = 200'000'000;
  /// The improvement of LaCAM's plan (MAPF-LNS in discrete time on the lattice): most
  /// neighbourhoods, >= 0 (0: none); it ends after `lns_stall` in a row gained nothing, >= 1;
  /// robots replanned together, >= 1.
  int lns_iterations = 2000;
  int lns_stall = 200;
  std::size_t neighbourhood = 8;
  /// Most vertex entries LaCAM's search may store (configurations x robots), >= 1.
  std::size_t max_stored = 50'000'000;
  /// Most successor configurations LaCAM asks PIBT for before it gives way to the repair, >= 0
  /// (0: 10,000 plus 20 per step of the longest robot's shortest way; PIBT's first run, one
  /// successor a step, reaches the goals within that wherever LaCAM solves an instance quickly).
  std::size_t lacam_successors = 0;
  /// The repair (MAPF-LNS2, below) where LaCAM runs out of successors or memory: most
  /// neighbourhoods, >= 0 (0: no repair); it gives up after `repair_stall` in a row left as
  /// many collisions, >= 1 (on perfect mazes with 100 robots, up to some 300 in a row before
  /// the last collision went).
  int repair_iterations = 100'000;
  int repair_stall = 2000;
  /// The repair also where LaCAM solved, its plan kept where its sum of arrival steps is lower
  /// (measured: room-400 28,755 against LaCAM's 52,042, room-1000 139,701 against 389,428), if
  /// it finishes before the termination fires.
  bool repair_when_solved = true;
  /// A group of the repair stops where the collisions it will leave can no longer come below
  /// the plan's (the plan's own less those of its robots, plus each replanned robot's search's
  /// collisions, a lower bound of those its path adds), and its earlier paths go back, as they
  /// would have after counting: the same plans with less work (on perfect mazes with 100
  /// robots, 168 runs: 3.5% less in all, up to 27% in a run). Off: every group planned whole.
  bool repair_cutoff = true;
  /// On lattices with few loops (mazes, see `maze_share`): robots the repair replans together,
  /// >= 1 (on perfect mazes with 100 robots 4 took a median 1.1 s against 1.9 s with 8, over
  /// 16 runs), and independent repairs with their own seeds that race side by side, in
  /// [1, 64]: the one that leaves no collision with the least work (its searches' expansions
  /// and its collision counts, not the clock; the lowest-numbered among equals) is kept, and a
  /// repair gives up once its work exceeds that of one finished, so the plan does not depend
  /// on the thread count or the machine. Give it no more than the cores: the repairs beyond
  /// them wait, and must then still reach the winner's work. One by default. Measured on the
  /// tests' perfect mazes with 100 robots, maps 1-24, the lattice planner alone: one repair
  /// median 0.44 s, mean 0.52 s, the slowest 1.02 s, 4 over 0.8 s; two, 0.43, 0.47, 0.98 s and
  /// 3 (map 13 0.97 -> 0.30 s); three on the two cores 0.80, 0.86, 1.73 s (a later rerun, the
  /// host's second core unsteady: two 0.65, 0.69, 1.41 s against one's 0.46, 0.53, 1.04 s;
  /// `bench/lattice_alone`). Inside `solve` at a
  /// 1 s limit two solve 22 of those 24 mazes where one solves 20-21, but on the 48 mazes of
  /// `bench/probes.py` (all solved either way) the first lattice plan takes a median 0.56 s
  /// instead of 0.39 s and at most 0.90 s instead of 0.74 s: the roadmaps' environments are
  /// built beside it there (0.15-0.18 s), the second repair falls behind, and the race waits
  /// for it to reach the winner's work. Again with `maze_bound`: inside `solve` at 1 s two
  /// solve 23 of the 24 where one solves 22, the probes' 48 either way, their planning at
  /// most 0.90 s against 0.83 s.
  std::size_t maze_neighbourhood = 4;
  int maze_portfolio = 1;
  /// On lattices with few loops: where the repair's neighbourhoods in a row lowered the
  /// collisions not at all, its groups grow by `maze_neighbourhood` every `maze_growth` of them,
  /// up to four times that, >= 0 (0: they stay). The last collision of a stalled maze plan is
  /// often settled only by moving robots that are in no collision (those resting in the
  /// pockets the pair needs, those about to take them); a larger group takes more of them at
  /// once. (Perfect mazes with 100 robots, `bench/probes.py`'s 72 runs: the longest repair 38
  /// -> 21 neighbourhoods and 1.96 -> 0.89 s, the median unchanged; 5 runs changed, 3 shorter
  /// by 3-26 neighbourhoods, 2 longer by 1. The tests' maze family, seeds 1-24: 3 changed, 28
  /// -> 17, 24 -> 22, 18 -> 25. On open maps, where the repair's progress comes in long idle
  /// stretches, the groups stay.)
  int maze_growth = 6;
  /// On lattices with few loops: where the collisions stopped dropping, every other group is
  /// MAPF-LNS's agent-based neighbourhood (the most delayed robot of a collision and those in
  /// its shortest way), not one drawn around the collision. (The tests' perfect mazes with 100
  /// robots, maps 1-24 x seeds 1-3, the lattice planner alone: the slowest repair 5.6 -> 1.5 s
  /// and 134 -> 43 neighbourhoods, the mean 0.70 -> 0.56 s, the median 0.50 -> 0.48 s, the sum
  /// of arrival steps +0.02%; but on `bench/probes.py`'s mazes, seeds 1-2, 4 runs over 0.8 s
  /// against 3 without; `bench/lattice_alone --no-delayed`, docs/BENCHMARKS.md §7.)
  bool maze_delayed = true;
  /// On lattices without a loop (perfect mazes): the repair's search orders its states by their
  /// collisions plus a lower bound of those still to come (one, where the robot can no longer
  /// pass every robot that comes to rest on its one way to the goal before it arrives there),
  /// so that it no longer searches every collision-free state before it takes a collision that
  /// it cannot avoid. (The lattice planner alone, the tests' perfect mazes with 100 robots,
  /// maps 1-24 x seeds 1-3: median 0.50 -> 0.45 s, mean 0.60 -> 0.51 s, runs over 0.9 s 12 ->
  /// 5; `bench/probes.py`'s, maps 1-48 x seeds 1-2: 0.37 -> 0.34 s, 0.47 -> 0.38 s, the
  /// slowest 6.2 -> 1.1 s; sums of arrival steps 0.1-0.2% lower; `bench/lattice_alone
  /// --no-bound`.)
  bool maze_bound = true;
  /// The share of the termination's time left that one call may use, in (0, 1]; on lattices
  /// with few loops (mazes: fewer than one per four vertices) `maze_share`.
  double share = 1.0;
  double maze_share = 1.0;
  /// A plan of an earlier result on the same scenario (`Result::paths`) to improve instead of
  /// planning anew; nullptr: plan.
  const std::vector<std::vector<std::int32_t>>* start_from = nullptr;
};

enum class Outcome {
  kSolved,         ///< every robot at its goal, trajectories below
  kNotApplicable,  ///< no lattice carries this scenario (`why` says what)
  kNotFound,       ///< the search's memory ran out first, or it searched every configuration
  kTimeout,        ///< the termination fired first
};

struct Result {
  Outcome outcome = Outcome::kNotApplicable;
  std::vector<Trajectory> trajectories;  ///< per robot, when solved
  std::string why;                       ///< for kNotApplicable / kNotFound
  double spacing = 0;                    ///< the lattice's spacing h
  double step_time = 0;                  ///< seconds per step
  std::size_t vertices = 0;              ///< free lattice vertices
  std::size_t steps = 0;                 ///< steps until every robot was at its goal
  std::size_t lacam_steps = 0, lacam_sum = 0;  ///< LaCAM's plan, where it solved: steps, sum of arrival steps
  std::size_t repair_steps = 0, repair_sum = 0;  ///< the repair's plan, where it solved: the same
  std::size_t lns_iterations = 0, lns_kept = 0;  ///< the improvement's neighbourhoods, and those kept
  bool side_following = false;           ///< robots may follow others at right angles
  std::size_t lacam_successors = 0;      ///< successor configurations LaCAM asked PIBT for
  bool repaired = false;                 ///< the repair's plan kept (before the improvement)
  std::size_t repair_iterations = 0, repair_collisions = 0;  ///< the repair's neighbourhoods, and collisions left
  std::size_t repair_restarts = 0;       ///< first passes planned again where the repair stalled
  std::size_t repair_first_collisions = 0;  ///< collisions the repair's first pass left
  std::uint64_t repair_work = 0;         ///< the kept repair's work: its searches' expansions and its collision counts' robot-steps / 32
  std::uint64_t repair_first_work = 0;   ///< the part of it its first pass did
  std::size_t repair_member = 0;         ///< the portfolio's repair whose figures these are (the one kept, else the first)
  std::vector<std::vector<std::int32_t>> paths;  ///< per robot, its lattice vertex at each step (for `Params::start_from`)
};

/// Whether a lattice carries `scenario`'s starts and goals, and what kind, without planning
/// (the lattice built as `plan_pibt` builds it; `plan_pibt` may still find the robots' own
/// starts, goals or ways unfit).
struct Survey {
  bool applicable = false;  ///< a lattice carries every start and goal (`why` where not)
  bool few_loops = false;   ///< fewer than one loop per four vertices (mazes)
  /// few_loops where the lattice's whole rectangle would have one loop per four points or
  /// more: the walls closed the loops (a maze), not the map's shape (a strip, or a lattice of
  /// two points between two robots' starts on an open map).
  bool walled_maze = false;
  std::size_t vertices = 0;
  std::string why;
};
Survey survey(const Scenario& scenario, const Params& params, const Termination& termination);

/// Plans every robot of `scenario` on the lattice its starts and goals lie on (see above).
/// Deterministic for a seed; checks `termination` once a step.
Result plan_pibt(const Scenario& scenario, const Params& params, const Termination& termination);

}  // namespace cpsm::lattice
