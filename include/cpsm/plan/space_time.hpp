#pragma once
// Planning in space and time, for where fixed paths cannot work: one robot must leave another's
// way (step into a room or a pocket, wait, go on later), as in doors, corridors, aisles, mazes
// and warehouses.
//
// - One robot among moving ones: safe-interval path planning in continuous time (SIPP,
//   Phillips & Likhachev, ICRA 2011; its continuous-time any-angle forms AA-SIPP(m), Yakovlev &
//   Andreychuk, ICAPS 2017, and CCBS, Andreychuk et al., AIJ 2022) over the robot's roadmap
//   (roadmap.hpp). A vertex's safe intervals and an edge's unsafe departure times against the
//   other robots' trajectories are computed in closed form: both move piecewise linearly, so for
//   one piece of each the times at which the discs overlap form a convex set in the plane of
//   (departure time, time along the edge), whose projection is found exactly from its
//   boundary (the vertices of the feasible parallelogram, its edges' crossings with the ellipse
//   of overlap, and the ellipse's own extreme points). Robots wait at vertices; a move goes along
//   one edge, or on through every vertex with exactly two neighbours (a corridor one robot
//   wide, where no one can pass: one state of the search instead of one per cell, waiting at
//   its ends); a robot with an acceleration limit moves rest to rest along each move (the
//   timing of timing.hpp).
// - Prioritized planning (Erdmann & Lozano-Perez 1987) with the usual remedies: a robot that has
//   arrived stays where it is for ever; a robot not planned yet is kept clear of where it
//   waits (its start) as long as that leaves a way, and ignored otherwise; the priority order
//   is a topological order of "must go first" (a robot whose route passes another's goal goes
//   before it, one whose start lies on another's route too), cycles broken where fewest such
//   rules are unmet; when a robot finds no plan, it is planned as if the robots parked at their
//   goals were not there, and those in its way make room: each leaves its goal before the robot
//   comes, waits where it is out of everyone's way and comes back (or is planned again from its
//   start); failing that, the planned robots in its way (parked on its
//   route, or running over its start) step back, it is placed, and they are placed again after
//   it (priority inversion); failing that, it is placed where it collides with the fewest
//   robots (safe-interval search with soft constraints after SIPPS, Li et al., AAAI 2022: each
//   robot met costs as much as the robot's trip alone), and once every robot is
//   placed the collisions are repaired as in MAPF-LNS2 (Li et al., AAAI 2022): a group of
//   colliding robots (a component of the collision graph, or a random walk in it) is replanned
//   the same way, one at a time in a random order, and kept unless the colliding pairs grow.
//   Without the repair, prioritized planning starts again with the failed robot first.
// - Anytime improvement by large-neighbourhood search (MAPF-LNS, Li et al., IJCAI 2021): groups
//   of robots (the most delayed one and those in its way, those around one place, random ones)
//   are replanned against all others, and the result kept when it lowers the sum of arrival
//   times without raising the makespan, or the makespan without raising the sum.
// Deterministic: a seed in, the same trajectories out, whatever the thread count, unless the
// termination fires.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/path.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/plan/progress.hpp>
#include <cpsm/plan/roadmap.hpp>
#include <cpsm/plan/termination.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cpsm {

struct SpaceTimeParams {
  RoadmapParams roadmap;
  /// The paper's safe time ST (>= 0, 0: none): two robots pass a point their paths share at
  /// least this far apart in time (docs/FORMATS.md), besides the discs kept apart. With ST > 0
  /// the lattice planner, which counts in steps of the lattice, is not used.
  double safe_time = 0;
  /// Times prioritized planning starts again (the robot that failed first) before giving up, >= 0.
  /// Used only without `repair_collisions`.
  int restarts = 8;
  /// Where prioritized planning finds no plan for a robot, place it where it collides with the
  /// fewest robots and then repair the collisions (MAPF-LNS2, Li et al., AAAI 2022) instead of
  /// starting again: groups of colliding robots are replanned, each where it collides least,
  /// and kept when the number of colliding pairs does not grow, until none is left or the time
  /// runs out.
  bool repair_collisions = true;
  /// The repair gives up (not found, no proof) after this many groups in a row left the
  /// colliding pairs no fewer than their fewest so far, >= 0 (0: only the time limit ends it).
  /// The repairs that settled every collision in the tests took at most 28 in a row; two robots
  /// that cannot pass in a closed tube took 47,000 groups (the whole 9 s) before.
  int repair_stall = 1000;
  /// Most neighbourhoods the improvement replans, >= 0 (0: no improvement).
  int lns_iterations = 200;
  /// The improvement ends after this many neighbourhoods in a row brought nothing, >= 1.
  int lns_stall = 30;
  /// ... or once the makespan and the sum of arrival times are both within this fraction of
  /// their lower bounds (each robot alone on its graph's shortest route), >= 0.
  double lns_target = 0.01;
  /// Robots replanned together, >= 1.
  int neighbourhood = 8;
  /// States one robot's search may expand before it gives up, >= 1000.
  std::size_t max_expansions = 400'000;
  /// Before prioritized planning searches a robot's way around everyone, a search of its graph
  /// alone (no time) with the starts of the robots not planned yet closed: where those cut
  /// every way to the goal (a maze, a corridor), the search around everyone, which would close
  /// every state it can reach before it gives up, is skipped. Exact: the same plans either
  /// way (false only to check that).
  bool skip_cut_off_searches = true;
  /// Where a vertex's last safe interval (it lasts for ever) is left, the move's departures
  /// that meet other robots are looked up from the earliest on, in windows that start at this
  /// many times the move's duration and double until the departure sought is found, instead of
  /// to the end of the plan at once; and a vertex's safe intervals only from the earliest time
  /// the search can still arrive there. >= 0; 0: every lookup over all time, at once. Exact:
  /// the same plans for every value.
  double lookup_window = 8.0;
  /// Where every start and goal lies on one square lattice wider than the largest robot and no
  /// robot has an acceleration limit (the MAPF benchmark maps, MovingAI instances), plan the
  /// robots on that lattice first, all in step (LaCAM over PIBT, Okumura 2023, and MAPF-LNS2's
  /// repair where LaCAM runs out), within `lattice_share` of the time left: a plan kept where
  /// prioritized planning fails or runs out of `prioritized_share` of the time then left (dense
  /// maps: 1,000 robots on a 64 x 64 room map; perfect mazes), or where its sum of arrival
  /// times is lower.
  bool lattice = true;
  /// Shares of the time left, in (0, 1]. The lattice's is half: it ends early wherever it
  /// finishes (0.1 s for 100 robots on the room map), and the repair on a perfect 128 x 128
  /// maze with 100 robots takes 0.5-10 s of the 45 s that `auto` leaves it at the default
  /// limit. On lattices with few loops (mazes: fewer than one per four vertices)
  /// `lattice_maze_share`, where prioritized planning on the roadmap fails (on the perfect
  /// maze with 100 robots after 12.7 s): all of it (at a limit of 1 s the repair there needs
  /// 0.5-0.75 s on most seeds, and nothing after it can use the rest; at 10 s the plans were
  /// the same with 0.9).
  double lattice_share = 0.5;
  double lattice_maze_share = 1.0;
  double prioritized_share = 0.5;
  /// Slices of each speed ramp of an acceleration-limited robot's move along an edge, >= 1.
  int ramp_slices = 4;
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

enum class SpaceTimeStatus {
  kSolved,
  kNotFound,  ///< prioritized planning found no plan for every robot (not a proof of infeasibility)
  kTimeout,   ///< the termination fired before every robot had a plan
};
const char* to_string(SpaceTimeStatus status);

struct SpaceTimeResult {
  SpaceTimeStatus status = SpaceTimeStatus::kNotFound;
  std::vector<Trajectory> trajectories;  ///< per robot (all of them when solved)
  /// Per robot: its trajectory is the space-time planner's (false: kept from `initial`).
  std::vector<bool> planned;
  double makespan = 0.0, sum_of_arrivals = 0.0;
  std::size_t restarts = 0;          ///< prioritized planning started again this often
  std::size_t placed_colliding = 0;  ///< robots prioritized planning placed with collisions (repair)
  std::size_t made_room = 0;         ///< robots prioritized planning placed by having parked robots make room
  std::size_t stepped_aside = 0;     ///< parked robots that made room (stepped aside from their goals, or planned again)
  std::size_t departed_later = 0;    ///< robots placed once those running over their starts departed later
  /// Searches around everyone that the check of skip_cut_off_searches found cut off by the
  /// waiting robots' starts: skipped (or, with the skip off, run all the same).
  std::size_t searches_skipped = 0;
  /// With skip_cut_off_searches off: of those, searches that found a plan all the same (0
  /// wherever the check is right).
  std::size_t cut_off_but_found = 0;
  std::size_t colliding_pairs = 0;   ///< pairs of robots that collided before the repair
  std::size_t repair_iterations = 0; ///< groups the repair replanned
  std::size_t repair_kept = 0;       ///< of those, kept
  /// The lattice planner (SpaceTimeParams::lattice): "solved", "not applicable: why",
  /// "not found", "timeout", or empty where it did not run.
  std::string lattice_outcome;
  bool lattice_plan = false;         ///< the plan before the improvement is the lattice planner's
  double lattice_seconds = 0;        ///< wall time of the lattice planner, its plan's improvement included
  double lattice_plan_seconds = 0;   ///< of that, its first plan (the improvement runs on into the time left)
  /// Where the lattice plan stands alone (prioritized planning failed or ran out): its
  /// improvement on the lattice, neighbourhoods replanned and kept.
  std::size_t lattice_lns_iterations = 0, lattice_lns_kept = 0;
  /// The neighbourhoods of the lattice planner's repair (MAPF-LNS2; it runs where LaCAM runs
  /// out of its successors, as on a perfect maze, and beside LaCAM's plan) until no collision
  /// was left, or until it stopped.
  std::size_t lattice_repair_iterations = 0;
  std::size_t lns_iterations = 0;    ///< neighbourhoods replanned
  std::size_t lns_improvements = 0;  ///< of those, kept
  bool improvement_cut = false;      ///< the improvement's termination fired
  std::size_t failed_robot = 0;      ///< kNotFound / kTimeout: a robot without a plan
  std::string message;
  double roadmap_seconds = 0, planning_seconds = 0, repair_seconds = 0, improving_seconds = 0;  ///< wall time, not deterministic
  std::size_t roadmap_nodes = 0, roadmap_edges = 0;  ///< summed over the robot sizes
};

/// The roadmaps and every robot's graph (with its distances to the goal) for one scenario, kept
/// between runs of plan_space_time: the auto method runs prioritized planning and then the
/// improvement from the better plan, and the second run need not build them again. Pass the
/// same object only with the same scenario, environments, routes and roadmap parameters.
class SpaceTimeMaps {
 public:
  SpaceTimeMaps();
  ~SpaceTimeMaps();
  SpaceTimeMaps(SpaceTimeMaps&&) noexcept;
  SpaceTimeMaps& operator=(SpaceTimeMaps&&) noexcept;
  struct Impl;  ///< internal
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Plans every robot of `scenario` in space and time. `environments` holds one per radius (as
/// build_environments gives). `required` bounds the roadmaps and the prioritized planning,
/// `improvement` the large-neighbourhood search. With `initial` (collision-free trajectories
/// for every robot, for example CPSM's), prioritized planning is skipped and the improvement
/// starts from them. With `routes` (a free path per robot, for example its shortest), each
/// robot's graph also holds its route's vertices, joined along the route and to the roadmap
/// around them: a robot that need not give way follows its exact any-angle path. Robots with a
/// given path are not supported (status kNotFound, message saying so). `progress` hears of
/// robots planned ("space-time") and neighbourhoods ("improving"). With `maps`, the roadmaps
/// and graphs are built into it on the first call and reused on the next (roadmap_seconds is
/// then the time to look them up).
SpaceTimeResult plan_space_time(const Scenario& scenario, const Environments& environments,
                                const SpaceTimeParams& params, const Termination& required = {},
                                const Termination& improvement = {}, const std::vector<Trajectory>* initial = nullptr,
                                const ProgressFn& progress = {}, const std::vector<Path>* routes = nullptr,
                                SpaceTimeMaps* maps = nullptr);

}  // namespace cpsm
