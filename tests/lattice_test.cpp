// The lattice planner (LaCAM over PIBT, src/plan/lattice.hpp): every plan it returns passes the
// continuous-time verifier, across the MAPF map families, fleet sizes up to 1,000, radii from 0
// to 0.49 cell (with and without following at right angles), robots starting on each other's
// goals, maps scaled and moved; and it declines what it cannot carry.
#include <cmath>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>
#include "plan/lattice.hpp"
#include "scenes.hpp"
#include <chrono>
#include <fmt/format.h>
#include <random>
#include <set>
#include <tbb/global_control.h>
#include <variant>

namespace cpsm {
namespace {

VerifyReport verified(const Scenario& s, const std::vector<Trajectory>& trajectories) {
  return scenes::verify_trajectories(s, trajectories, "lattice");
}

#define EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r)                                                              \
  do {                                                                                                       \
    ASSERT_EQ((r).outcome, lattice::Outcome::kSolved) << (s).source << ": " << (r).why;                      \
    const VerifyReport report_ = verified((s), (r).trajectories);                                            \
    EXPECT_TRUE(report_.ok()) << (s).source << ": " << (report_.ok() ? "" : report_.violations.front().message); \
  } while (0)

scenes::MapfParams params(int robots, double radius_min, double radius_max, std::uint64_t seed = 1) {
  scenes::MapfParams p;
  p.robots = robots;
  p.min_radius = radius_min;
  p.max_radius = radius_max;
  p.seed = seed;
  return p;
}

/// LaCAM's plan alone (the improvement has its own test).
lattice::Params quick() {
  lattice::Params p;
  p.lns_iterations = 0;
  return p;
}

/// The repair alone: LaCAM gives way at once.
lattice::Params repair_only() {
  lattice::Params p = quick();
  p.lacam_successors = 1;
  return p;
}

/// `s` planned with `a` and with `b` (60 s each), both checked solved and verified.
void plan_both_verified(const Scenario& s, const lattice::Params& a, const lattice::Params& b, lattice::Result& ra,
                        lattice::Result& rb) {
  ra = lattice::plan_pibt(s, a, Termination::after_seconds(60));
  rb = lattice::plan_pibt(s, b, Termination::after_seconds(60));
  EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, ra);
  EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, rb);
}

/// Every robot's goal another's start (a random permutation without fixed points): each starts
/// in another's way.
Scenario goals_on_starts(Scenario s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::size_t n = s.robots.size();
  std::vector<std::size_t> perm(n);
  for (std::size_t i = 0; i < n; ++i) perm[i] = (i + 1) % n;  // a cycle, then shuffled in pairs
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const std::size_t j = k + rng() % (n - k);
    if (perm[k] != j && perm[j] != k) std::swap(perm[k], perm[j]);
  }
  std::vector<Vec2> starts;
  for (const Robot& r : s.robots) starts.push_back(r.start);
  for (std::size_t i = 0; i < n; ++i) s.robots[i].goal = starts[perm[i]];
  s.source += "-goals-on-starts";
  return s;
}

/// The scenario with every coordinate and length times `k`, moved by `shift`.
Scenario scaled(Scenario s, double k, Vec2 shift) {
  auto map = [&](Vec2 p) { return Vec2{p.x * k + shift.x, p.y * k + shift.y}; };
  s.workspace.bounds = {map(s.workspace.bounds.min), map(s.workspace.bounds.max)};
  for (Shape& shape : s.workspace.obstacles) {
    if (auto* r = std::get_if<RectangleShape>(&shape)) {
      r->min = map(r->min);
      r->max = map(r->max);
    } else if (auto* c = std::get_if<CircleShape>(&shape)) {
      c->center = map(c->center);
      c->radius *= k;
    } else if (auto* p = std::get_if<PolygonShape>(&shape)) {
      for (Vec2& q : p->points) q = map(q);
    }
  }
  for (Robot& r : s.robots) {
    r.start = map(r.start);
    r.goal = map(r.goal);
    r.radius *= k;
    r.max_speed *= k;
  }
  s.source += fmt::format("-x{}", k);
  return s;
}

TEST(Lattice, MapFamiliesAndFleetSizesVerified) {
  struct Case {
    scenes::MapFamily family;
    int robots;
    double radius_min, radius_max;
    double loops;
  };
  const std::vector<Case> cases = {
      {scenes::MapFamily::kRoom, 20, 0.4, 0.49, 0},     {scenes::MapFamily::kRoom, 100, 0.4, 0.4, 0},
      {scenes::MapFamily::kRoom, 400, 0.4, 0.49, 0},    {scenes::MapFamily::kRoom, 300, 0.0, 0.0, 0},
      {scenes::MapFamily::kRoom, 300, 0.3, 0.35, 0},    {scenes::MapFamily::kRandom, 100, 0.4, 0.49, 0},
      {scenes::MapFamily::kRandom, 400, 0.4, 0.4, 0},   {scenes::MapFamily::kWarehouse, 200, 0.4, 0.49, 0},
      {scenes::MapFamily::kMaze, 20, 0.4, 0.49, 0},     {scenes::MapFamily::kMaze, 100, 0.4, 0.49, 0.1},
  };
  for (const Case& c : cases) {
    for (const std::uint64_t seed : {1, 2}) {
      scenes::MapfParams p = params(c.robots, c.radius_min, c.radius_max, seed);
      p.maze_loops = c.loops;
      const Scenario s = scenes::mapf_scene(c.family, p);
      const lattice::Result r = lattice::plan_pibt(s, quick(), {});
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
      EXPECT_EQ(r.spacing, 1.0) << s.source;
      // Following at right angles only where two diameters fit within h / sqrt(2).
      EXPECT_EQ(r.side_following, c.radius_max < 0.3535) << s.source;
    }
  }
}

TEST(Lattice, ThousandRobotsOnDenseMapsVerified) {
  // Where prioritized planning runs out of room: 1,000 robots of radius 0.4 on the 64 x 64
  // room map (30% of its cells) and on the random one.
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom}) {
    const Scenario s = scenes::mapf_scene(family, params(1000, 0.4, 0.4));
    ASSERT_EQ(s.robots.size(), 1000u);
    lattice::Params p = quick();
    p.repair_when_solved = false;  // LaCAM's plan (the repair's: below)
    const lattice::Result r = lattice::plan_pibt(s, p, Termination::after_seconds(60));
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
  }
}

TEST(Lattice, RepairOnAThousandRobotsSlow) {
  // The repair alone with 1,000 robots on the room and random maps (20 s and 6 s here).
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom}) {
    const Scenario s = scenes::mapf_scene(family, params(1000, 0.4, 0.4));
    const lattice::Result r = lattice::plan_pibt(s, repair_only(), Termination::after_seconds(300));
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    EXPECT_TRUE(r.repaired) << s.source;
  }
}

TEST(Lattice, RobotsStartingOnEachOthersGoals) {
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
    for (const int robots : {2, 30, 300}) {
      const Scenario s = goals_on_starts(scenes::mapf_scene(family, params(robots, 0.4, 0.49, 3)), 7);
      const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(60));
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    }
  }
}

TEST(Lattice, ScaledAndMovedMapsVerified) {
  // Units: cells of 0.05 (a ROS map in metres), 1 and 25, the map far from the origin.
  const Scenario base = scenes::mapf_scene(scenes::MapFamily::kRoom, params(150, 0.4, 0.49, 4));
  for (const double k : {0.05, 25.0}) {
    const Scenario s = scaled(base, k, {-1234.5, 987.25});
    const lattice::Result r = lattice::plan_pibt(s, quick(), {});
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    EXPECT_NEAR(r.spacing, k, 1e-9 * k) << s.source;
    // The step takes a cell at the slowest robot's speed (here k per second): a second.
    EXPECT_NEAR(r.step_time, 1.0, 1e-9) << s.source;
  }
}

/// Two robots swapping the ends of a corridor one cell wide, `length` cells long, with one
/// pocket cell beside cell `pocket` (none where it is negative).
Scenario corridor_swap(double length, int pocket, double radius) {
  Scenario s;
  s.source = fmt::format("corridor-{}-pocket-{}-r{}", length, pocket, radius);
  s.workspace.bounds = {{0, 0}, {length, pocket >= 0 ? 3.0 : 1.0}};
  if (pocket >= 0) {
    s.workspace.obstacles.push_back(RectangleShape{{0, 0}, {length, 1}});
    if (pocket > 0) s.workspace.obstacles.push_back(RectangleShape{{0, 2}, {static_cast<double>(pocket), 3}});
    if (pocket + 1 < length) s.workspace.obstacles.push_back(RectangleShape{{pocket + 1.0, 2}, {length, 3}});
  }
  const double y = pocket >= 0 ? 1.5 : 0.5;
  s.robots.push_back(scenes::make_robot("a", {0.5, y}, {length - 0.5, y}, radius));
  s.robots.push_back(scenes::make_robot("b", {length - 0.5, y}, {0.5, y}, radius));
  return s;
}

TEST(Lattice, OneCellCorridorWithAPocket) {
  // Two robots swap the ends of a corridor one cell wide with one pocket cell beside it, for
  // corridors of 9 and 14 cells, the pocket beside each inner cell, robots of radius 0, 0.3
  // and 0.45: one robot must wait in the pocket while the other waits a step (robots planned
  // one after the other never find this). A tree: the repair first, whose make-way moves find
  // it (the other held at its start while the first flees into the pocket); LaCAM not needed.
  for (const double length : {9.0, 14.0}) {
    for (int pocket = 1; pocket + 1 < length; ++pocket) {
      for (const double radius : {0.0, 0.3, 0.45}) {
        const Scenario s = corridor_swap(length, pocket, radius);
        const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(10));
        EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
        // length - 1 steps each alone; one waits in the pocket for the other (no more than 3x).
        const auto alone = static_cast<std::size_t>(length - 1);
        EXPECT_GT(r.steps, alone) << s.source;
        EXPECT_LE(r.steps, 3 * alone) << s.source;
        EXPECT_TRUE(r.repaired) << s.source;
        EXPECT_EQ(r.lacam_successors, 0u) << s.source;
      }
    }
  }
}

TEST(Lattice, RepairFirstOnMazesLacamFirstOnOpenMaps) {
  // Mazes (perfect, and with 10% of the walls opened) of 20 and 60 robots: the repair solves,
  // LaCAM never runs. Rooms, random grids and warehouses: LaCAM first.
  for (const double loops : {0.0, 0.1}) {
    for (const int robots : {20, 60}) {
      scenes::MapfParams mp = params(robots, 0.4, 0.49, 3);
      mp.maze_loops = loops;
      const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, mp);
      const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(120));
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
      EXPECT_TRUE(r.repaired) << s.source;
      EXPECT_EQ(r.lacam_successors, 0u) << s.source;
    }
  }
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
    const Scenario s = scenes::mapf_scene(family, params(40, 0.4, 0.49, 3));
    const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(60));
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    EXPECT_GT(r.lacam_successors, 0u) << s.source;
  }
}

TEST(Lattice, DeclinesWhatNoLatticeCarries) {
  const Scenario base = scenes::mapf_scene(scenes::MapFamily::kRoom, params(20, 0.4, 0.4));
  {
    Scenario s = base;
    s.robots[3].max_accel = 0.5;
    EXPECT_EQ(lattice::plan_pibt(s, quick(), {}).outcome, lattice::Outcome::kNotApplicable);
    s.robots[3].max_accel = 0.0;  // 0: no limit
    EXPECT_EQ(lattice::plan_pibt(s, quick(), {}).outcome, lattice::Outcome::kSolved);
  }
  {
    Scenario s = base;
    s.robots[5].goal.x += 0.25;  // off the cells' centres
    const lattice::Result r = lattice::plan_pibt(s, quick(), {});
    EXPECT_EQ(r.outcome, lattice::Outcome::kNotApplicable);
    EXPECT_NE(r.why.find("lattice"), std::string::npos) << r.why;
  }
  {
    Scenario s = base;
    s.robots[0].radius = 0.5;  // discs as wide as the cells
    EXPECT_EQ(lattice::plan_pibt(s, quick(), {}).outcome, lattice::Outcome::kNotApplicable);
  }
  {
    Scenario s = base;
    s.robots[1].path = std::vector<Vec2>{s.robots[1].start, s.robots[1].goal};
    EXPECT_EQ(lattice::plan_pibt(s, quick(), {}).outcome, lattice::Outcome::kNotApplicable);
  }
  {
    // Two robots in a closed tube too narrow to pass: every configuration searched, none found.
    const Scenario s = scenes::closed_tube_scene();
    const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(10));
    EXPECT_EQ(r.outcome, lattice::Outcome::kNotFound);
    EXPECT_NE(r.why.find("every configuration"), std::string::npos) << r.why;
  }
}

TEST(Lattice, SameSeedSameTrajectories) {
  // LaCAM and the repair on a room map, the repair alone on a perfect maze.
  const std::pair<Scenario, lattice::Params> runs[] = {
      {scenes::mapf_scene(scenes::MapFamily::kRoom, params(300, 0.4, 0.49, 5)), quick()},
      {scenes::mapf_scene(scenes::MapFamily::kMaze, params(40, 0.4, 0.49, 5)), repair_only()},
  };
  for (auto [s, p] : runs) {
    p.seed = 9;
    const lattice::Result a = lattice::plan_pibt(s, p, {}), b = lattice::plan_pibt(s, p, {});
    ASSERT_EQ(a.outcome, lattice::Outcome::kSolved) << s.source << ": " << a.why;
    ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
    for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
      ASSERT_EQ(a.trajectories[i].size(), b.trajectories[i].size());
      for (std::size_t k = 0; k < a.trajectories[i].size(); ++k) {
        EXPECT_EQ(a.trajectories[i][k].t, b.trajectories[i][k].t);
        EXPECT_EQ(a.trajectories[i][k].p, b.trajectories[i][k].p);
      }
    }
  }
}

TEST(Lattice, ImprovementLowersTheSumAndStaysVerified) {
  // MAPF-LNS on the lattice: fewer arrival steps in all than LaCAM's plan it starts from (the
  // repair's, near the bounds here, is left out), never more, on each family; verified; the
  // same trajectories twice (a fixed number of neighbourhoods).
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
    const Scenario s = scenes::mapf_scene(family, params(120, 0.4, 0.49, 6));
    lattice::Params p;
    p.lns_iterations = 60;
    p.repair_when_solved = false;
    const lattice::Result a = lattice::plan_pibt(s, p, {}), b = lattice::plan_pibt(s, p, {});
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, a);
    std::size_t steps = 0;
    for (const Trajectory& t : a.trajectories) steps += static_cast<std::size_t>(std::llround(t.back().t / a.step_time));
    const std::size_t before = a.lacam_sum;
    EXPECT_FALSE(a.repaired) << s.source;
    EXPECT_LT(steps, before) << s.source;
    EXPECT_GT(a.lns_kept, 0u) << s.source;
    p.lns_iterations = 0;
    const lattice::Result plain = lattice::plan_pibt(s, p, {});
    std::size_t plain_steps = 0;
    for (const Trajectory& t : plain.trajectories) plain_steps += static_cast<std::size_t>(std::llround(t.back().t / plain.step_time));
    EXPECT_EQ(plain_steps, before) << s.source;
    ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
    for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
      ASSERT_EQ(a.trajectories[i].size(), b.trajectories[i].size());
      for (std::size_t k = 0; k < a.trajectories[i].size(); ++k) EXPECT_EQ(a.trajectories[i][k].p, b.trajectories[i][k].p);
    }
  }
}

TEST(Lattice, RepairAloneAcrossFamiliesVerified) {
  // MAPF-LNS2 on the lattice, from scratch: prioritized planning with collisions counted, then
  // neighbourhoods repaired until none is left. Every family, radius 0 to 0.49 (with and
  // without following at right angles), perfect mazes and mazes with loops, robots starting on
  // each other's goals; every plan verified in continuous time.
  struct Case {
    scenes::MapFamily family;
    int robots;
    double radius_min, radius_max, loops;
    bool goals_on_starts;
  };
  const std::vector<Case> cases = {
      {scenes::MapFamily::kRoom, 100, 0.4, 0.49, 0, false},     {scenes::MapFamily::kRoom, 60, 0.0, 0.0, 0, false},
      {scenes::MapFamily::kRoom, 60, 0.3, 0.35, 0, false},      {scenes::MapFamily::kRandom, 100, 0.4, 0.49, 0, false},
      {scenes::MapFamily::kWarehouse, 50, 0.4, 0.49, 0, false}, {scenes::MapFamily::kMaze, 20, 0.4, 0.49, 0, false},
      {scenes::MapFamily::kMaze, 60, 0.4, 0.49, 0.1, false},    {scenes::MapFamily::kRoom, 30, 0.4, 0.49, 0, true},
      {scenes::MapFamily::kRandom, 30, 0.4, 0.49, 0, true},
  };
  for (const Case& c : cases) {
    for (const std::uint64_t seed : {1, 2}) {
      scenes::MapfParams p = params(c.robots, c.radius_min, c.radius_max, seed);
      p.maze_loops = c.loops;
      Scenario s = scenes::mapf_scene(c.family, p);
      if (c.goals_on_starts) s = goals_on_starts(s, seed + 10);
      const lattice::Result r = lattice::plan_pibt(s, repair_only(), Termination::after_seconds(60));
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
      EXPECT_TRUE(r.repaired) << s.source;
      EXPECT_EQ(r.repair_collisions, 0u) << s.source;
      EXPECT_EQ(r.lacam_sum, 0u) << s.source;
      EXPECT_EQ(r.steps, r.repair_steps) << s.source;
    }
  }
}

TEST(Lattice, RepairKeptOnlyWhereItsSumIsLower) {
  // Where LaCAM solves too, the repair's plan is kept only where its sum of arrival steps is
  // lower; told not to, LaCAM's plan stands.
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
    for (const int robots : {40, 300}) {
      const Scenario s = scenes::mapf_scene(family, params(robots, 0.4, 0.49, 5));
      const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(60));
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
      ASSERT_GT(r.lacam_sum, 0u) << s.source;
      if (r.repaired) {
        EXPECT_LT(r.repair_sum, r.lacam_sum) << s.source;
      } else if (r.repair_sum > 0) {
        EXPECT_GE(r.repair_sum, r.lacam_sum) << s.source;
      }
      lattice::Params no_repair = quick();
      no_repair.repair_when_solved = false;
      const lattice::Result plain = lattice::plan_pibt(s, no_repair, Termination::after_seconds(60));
      EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, plain);
      EXPECT_FALSE(plain.repaired) << s.source;
      EXPECT_EQ(plain.repair_iterations, 0u) << s.source;
      EXPECT_EQ(plain.lacam_sum, r.lacam_sum) << s.source;
    }
  }
}

TEST(Lattice, MakeWayMovesSettlePerfectMazesInFewNeighbourhoods) {
  // Perfect mazes with 100 robots where the repair's groups alone stalled on their last
  // collisions for 190-1,891 neighbourhoods (two robots head on in a corridor whose pockets
  // others take; two side by side at their starts, each to pass the other's): with the
  // make-way moves at most 20 here (43 over seeds 1-24); 16, 22 and 17 with the search's
  // collision bound (`maze_bound`). Verified, and the same twice.
  for (const std::uint64_t seed : {7, 17, 19}) {
    const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, seed));
    const lattice::Result r = lattice::plan_pibt(s, repair_only(), Termination::after_seconds(60));
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    EXPECT_TRUE(r.repaired) << s.source;
    EXPECT_LE(r.repair_iterations, 24u) << s.source;
    EXPECT_EQ(lattice::plan_pibt(s, repair_only(), Termination::after_seconds(60)).paths, r.paths) << s.source;
  }
}

TEST(Lattice, GroupsGrowWhereTheLastCollisionsStall) {
  // A perfect maze with 100 robots whose repair stalls on its last collisions: with groups of
  // 4 throughout it takes 28 neighbourhoods; groups that grow while the collisions stop
  // dropping (by 4 every 6 idle ones) take in the robots resting in the pockets the pair
  // needs sooner: 17. Both verified. (Groups drawn around the collision alone, the search
  // without its collision bound, as when this was measured: the delayed robot's groups, below,
  // settle this one as soon either way, 22 and 22; with the bound it stalls no longer, 11.)
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, 9));
  lattice::Params around = repair_only();
  around.maze_delayed = false;
  around.maze_bound = false;
  lattice::Params fixed = around;
  fixed.maze_growth = 0;
  lattice::Result grown, stayed;
  ASSERT_NO_FATAL_FAILURE(plan_both_verified(s, around, fixed, grown, stayed));
  EXPECT_LE(grown.repair_iterations, 20u);
  EXPECT_GT(stayed.repair_iterations, 24u);
}

TEST(Lattice, DelayedRobotsGroupsSettleTheLastCollision) {
  // Perfect mazes with 100 robots whose repairs stall for long on their last collision: a robot
  // held up so long that it meets one resting at its goal, or a pocket taken. Groups drawn
  // around the collision never take the robots that held it up (map 4 with planner seed 2:
  // 118 neighbourhoods, a new first pass after 64 idle ones); every other group after a stall
  // being the most delayed robot and those in its shortest way, 8. Both verified. (The search
  // without its collision bound, as when this was measured; with it, this repair does not
  // stall: 13 neighbourhoods even without the delayed groups.)
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, 4));
  lattice::Params delayed = repair_only();
  delayed.seed = 2;
  delayed.maze_bound = false;
  lattice::Params around = delayed;
  around.maze_delayed = false;
  lattice::Result with, without;
  ASSERT_NO_FATAL_FAILURE(plan_both_verified(s, delayed, around, with, without));
  EXPECT_LE(with.repair_iterations, 30u);
  EXPECT_GT(without.repair_iterations, 64u);
  EXPECT_GT(without.repair_restarts, 0u);
}

TEST(Lattice, CollisionBoundCutsTheRepairsSearchOnPerfectMazes) {
  // Perfect mazes with 100 robots (maps 1-6): where a robot can no longer pass one that comes
  // to rest on its one way before it arrives, its search takes the collision as certain
  // instead of first searching every collision-free state. The first passes' work (expansions
  // and collision counts, independent of the machine) over the family: 5.79 M with the bound
  // against 6.12 M without (the whole repairs' 13.7 M against 14.5 M; the gain is largest in
  // the stalled repairs, docs/BENCHMARKS.md §7). Every plan verified.
  std::uint64_t with = 0, without = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, seed));
    lattice::Params unbounded = repair_only();
    unbounded.maze_bound = false;
    lattice::Result a, b;
    ASSERT_NO_FATAL_FAILURE(plan_both_verified(s, repair_only(), unbounded, a, b));
    with += a.repair_first_work;
    without += b.repair_first_work;
  }
  EXPECT_LT(static_cast<double>(with), 0.97 * static_cast<double>(without));
}

TEST(Lattice, HopelessGroupsStopEarlyWithTheSamePlans) {
  // The tests' perfect mazes with 100 robots where the repair takes 9 and 18 neighbourhoods
  // (maps 4 and 13): a group that can no longer leave fewer collisions than the plan stops
  // (Params::repair_cutoff), and its earlier paths go back as they would have after counting.
  // The same paths to the step, with less work (expansions and collision counts: 1.29 M
  // against 1.51 M and 1.83 M against 2.30 M).
  std::uint64_t with = 0, without = 0;
  for (const std::uint64_t seed : {4, 13}) {
    const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, seed));
    lattice::Params whole = repair_only();
    whole.repair_cutoff = false;
    lattice::Result a, b;
    ASSERT_NO_FATAL_FAILURE(plan_both_verified(s, repair_only(), whole, a, b));
    EXPECT_EQ(a.paths, b.paths) << s.source;
    EXPECT_EQ(a.repair_iterations, b.repair_iterations) << s.source;
    EXPECT_EQ(a.repair_first_work, b.repair_first_work) << s.source;  // (the first pass has no group)
    with += a.repair_work;
    without += b.repair_work;
  }
  EXPECT_LT(static_cast<double>(with), 0.9 * static_cast<double>(without));
}

TEST(Lattice, RepairGivesUpHonestlyWhereBothMustGiveWay) {
  // A corridor one cell wide without a pocket, two robots swapping its ends, 3-12 cells long:
  // no plan exists. The repair alone gives up after its stall, quickly, saying so (not
  // "infeasible": that is LaCAM's to say, having searched every configuration, below).
  for (const double length : {3.0, 7.0, 12.0}) {
    const Scenario s = corridor_swap(length, -1, 0.45);
    const auto t0 = std::chrono::steady_clock::now();
    const lattice::Result r = lattice::plan_pibt(s, repair_only(), {});
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0) << s.source;
    EXPECT_EQ(r.outcome, lattice::Outcome::kNotFound) << s.source;
    // Every 64 idle neighbourhoods the first pass is planned again (in the other order, then in
    // this one with its ties drawn anew), and that counts as idle too.
    EXPECT_GT(r.repair_restarts, 0u) << s.source;
    EXPECT_EQ(r.repair_iterations + r.repair_restarts, static_cast<std::size_t>(repair_only().repair_stall)) << s.source;
    EXPECT_NE(r.why.find("repair left 1 collisions"), std::string::npos) << r.why;
  }
}

TEST(Lattice, FirstPassInTheGoalsOrderOnMazes) {
  // On mazes (a perfect one, and with 5% of the walls opened), a robot resting at its goal
  // blocks everyone whose way passes it: planned after those, the first pass of 100 robots
  // leaves few collisions (in the starts' and goals' counts alone: 57-98 on seeds 1-4).
  for (const double loops : {0.0, 0.05}) {
    for (const std::uint64_t seed : {1, 2, 3, 4}) {
      scenes::MapfParams mp = params(100, 0.4, 0.49, seed);
      mp.maze_loops = loops;
      const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, mp);
      lattice::Params p = repair_only();
      p.repair_iterations = 1;
      const lattice::Result r = lattice::plan_pibt(s, p, Termination::after_seconds(60));
      EXPECT_LE(r.repair_first_collisions, 20u) << s.source;
    }
  }
}

TEST(Lattice, SwapInACorridorWithoutPocketsNotFoundByEither) {
  // A corridor one cell wide and no pocket, two robots swapping its ends, for corridors of
  // several lengths: a tree, so the repair first, which gives up; then LaCAM, which searches
  // every configuration. Not found, both named, no timeout.
  for (const double length : {3.0, 6.0, 12.0}) {
    const Scenario s = corridor_swap(length, -1, 0.4);
    const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(30));
    EXPECT_EQ(r.outcome, lattice::Outcome::kNotFound) << s.source;
    EXPECT_NE(r.why.find("the repair left"), std::string::npos) << r.why;
    EXPECT_NE(r.why.find("LaCAM searched every configuration"), std::string::npos) << r.why;
  }
}

TEST(Lattice, MazePortfolioSameWithOneAndTwoThreads) {
  // On mazes two repairs with their own seeds can race (maze_portfolio 2; one by default), the
  // one that leaves no collision with the least work kept: the same paths (and the same repair
  // kept) with one thread and with two, perfect mazes
  // and with 5% of the walls opened, fleets of 30 and 50; each verified. Across the family both
  // repairs are kept somewhere (else the portfolio does nothing).
  std::set<std::size_t> kept;
  for (const double loops : {0.0, 0.05}) {
    for (const int robots : {30, 50}) {
      for (const std::uint64_t seed : {1, 2, 3}) {
        scenes::MapfParams mp = params(robots, 0.4, 0.49, seed);
        mp.maze_loops = loops;
        const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, mp);
        std::vector<lattice::Result> runs;
        for (const int threads : {1, 2}) {
          tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
          lattice::Params p = repair_only();
          p.maze_portfolio = 2;
          runs.push_back(lattice::plan_pibt(s, p, {}));
        }
        EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, runs[0]);
        EXPECT_TRUE(runs[0].repaired) << s.source;
        EXPECT_EQ(runs[0].paths, runs[1].paths) << s.source;
        EXPECT_EQ(runs[0].repair_member, runs[1].repair_member) << s.source;
        EXPECT_EQ(runs[0].repair_iterations, runs[1].repair_iterations) << s.source;
        kept.insert(runs[0].repair_member);
      }
    }
  }
  EXPECT_EQ(kept, (std::set<std::size_t>{0, 1}));
  // One repair alone: always the first.
  lattice::Params one = repair_only();
  one.maze_portfolio = 1;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(40, 0.4, 0.49, 2));
  const lattice::Result r = lattice::plan_pibt(s, one, {});
  EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
  EXPECT_EQ(r.repair_member, 0u);
  for (const int bad : {0, 65}) {
    lattice::Params p = repair_only();
    p.maze_portfolio = bad;
    EXPECT_THROW(lattice::plan_pibt(s, p, {}), std::invalid_argument) << bad;
  }
  lattice::Params p = repair_only();
  p.maze_neighbourhood = 0;
  EXPECT_THROW(lattice::plan_pibt(s, p, {}), std::invalid_argument);
  p = repair_only();
  p.maze_growth = -1;
  EXPECT_THROW(lattice::plan_pibt(s, p, {}), std::invalid_argument);
}

TEST(Lattice, SurveyTellsMazesFromOpenMaps) {
  // Mazes (perfect, and with 5% or 10% of the walls opened) have few loops; rooms, random
  // grids and warehouses many; a robot off the lattice: none, and why. At several fleet sizes
  // and seeds, and the survey agrees with what plan_pibt does (the repair first on mazes).
  for (const std::uint64_t seed : {1, 2}) {
    for (const double loops : {0.0, 0.05, 0.1}) {
      scenes::MapfParams mp = params(20, 0.4, 0.49, seed);
      mp.maze_loops = loops;
      const lattice::Survey v = lattice::survey(scenes::mapf_scene(scenes::MapFamily::kMaze, mp), {}, {});
      EXPECT_TRUE(v.applicable && v.few_loops && v.walled_maze) << loops << " " << v.why;
      EXPECT_GT(v.vertices, 5000u);
    }
    for (const auto family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
      const lattice::Survey v = lattice::survey(scenes::mapf_scene(family, params(30, 0.4, 0.49, seed)), {}, {});
      EXPECT_TRUE(v.applicable) << v.why;
      EXPECT_FALSE(v.few_loops);
      EXPECT_FALSE(v.walled_maze);
    }
  }
  // Few loops for the map's shape, not its walls: no maze. Two robots swapping on an open map
  // (the lattice through their starts: two or three points) at several scales, and a strip one
  // lattice point high; the same strip inside walls on a wider map is one.
  for (const double scale : {0.01, 1.0, 100.0}) {
    for (const double along : {20.0, 33.0}) {
      Scenario open;
      open.workspace.bounds = {{0, 0}, Vec2{100, 100} * scale};
      open.robots.push_back(scenes::make_robot("a", Vec2{50 - along, 50} * scale, Vec2{50 + along, 50} * scale, scale));
      open.robots.push_back(scenes::make_robot("b", Vec2{50 + along, 50} * scale, Vec2{50 - along, 50} * scale, scale));
      const lattice::Survey v = lattice::survey(open, {}, {});
      EXPECT_FALSE(v.walled_maze) << scale << " " << along;
    }
  }
  Scenario strip;
  strip.workspace.bounds = {{0, 0}, {12, 1}};
  strip.robots.push_back(scenes::make_robot("a", {0.5, 0.5}, {9.5, 0.5}, 0.4));
  strip.robots.push_back(scenes::make_robot("b", {11.5, 0.5}, {3.5, 0.5}, 0.4));
  const lattice::Survey flat = lattice::survey(strip, {}, {});
  EXPECT_TRUE(flat.applicable && flat.few_loops) << flat.why;
  EXPECT_FALSE(flat.walled_maze);
  strip.workspace.bounds = {{0, 0}, {12, 3}};
  strip.workspace.obstacles = {RectangleShape{{0, 0}, {12, 1}}, RectangleShape{{0, 2}, {12, 3}}};
  for (Robot& r : strip.robots) r.start.y = r.goal.y = 1.5;
  const lattice::Survey walled = lattice::survey(strip, {}, {});
  EXPECT_TRUE(walled.applicable && walled.walled_maze) << walled.why;
  Scenario off = scenes::mapf_scene(scenes::MapFamily::kMaze, params(20, 0.4, 0.49, 1));
  off.robots[3].goal.x += 0.3;  // the lattice through every start and goal: 0.1 apart
  const lattice::Survey v = lattice::survey(off, {}, {});
  EXPECT_FALSE(v.applicable);
  EXPECT_FALSE(v.few_loops);
  EXPECT_NE(v.why.find("no wider than the largest robot"), std::string::npos) << v.why;
}

TEST(Lattice, PerfectMazeWithAHundredRobotsSlow) {
  // A perfect 128 x 128 maze (a tree of corridors one cell wide) with 100 robots: LaCAM runs
  // out of its successors, the repair finishes.
  for (const std::uint64_t seed : {1, 2, 3}) {
    const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, params(100, 0.4, 0.49, seed));
    const lattice::Result r = lattice::plan_pibt(s, quick(), Termination::after_seconds(60));
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, r);
    EXPECT_TRUE(r.repaired) << s.source;
    if (seed == 2) continue;
    // The improvement from the repair's plan (ways thousands of steps long), 60 neighbourhoods
    // (from the repair's plan of four robots a neighbourhood, seed 1 keeps none of its first
    // 30 and 6 of 60): fewer arrival steps, verified, the same twice.
    lattice::Params p = quick();
    p.lns_iterations = 60;
    p.start_from = &r.paths;
    const lattice::Result a = lattice::plan_pibt(s, p, {}), b = lattice::plan_pibt(s, p, {});
    EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, a);
    std::size_t sum = 0;
    for (const auto& path : a.paths) sum += path.size() - 1;
    EXPECT_LT(sum, r.repair_sum) << s.source;
    EXPECT_GT(a.lns_kept, 0u) << s.source;
    EXPECT_EQ(a.paths, b.paths) << s.source;
  }
}

TEST(Lattice, StartFromMustBeAPlanOfTheLattice) {
  // The improvement from an earlier result's paths; paths that are not a plan on this lattice
  // (a robot jumping, one robot too few, a path ending off its goal) are refused.
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kRoom, params(20, 0.4, 0.49));
  const lattice::Result first = lattice::plan_pibt(s, quick(), {});
  ASSERT_EQ(first.outcome, lattice::Outcome::kSolved);
  lattice::Params p = quick();
  p.lns_iterations = 5;
  p.start_from = &first.paths;
  EXPECT_LATTICE_SOLVED_AND_VERIFIED(s, lattice::plan_pibt(s, p, {}));
  std::size_t longest = 0;
  for (std::size_t k = 0; k < first.paths.size(); ++k) {
    if (first.paths[k].size() > first.paths[longest].size()) longest = k;
  }
  ASSERT_GE(first.steps, 10u);
  std::vector<std::vector<std::int32_t>> jump = first.paths, fewer = first.paths, off = first.paths;
  jump[longest].erase(jump[longest].begin() + 1, jump[longest].end() - 1);  // from its start straight to its goal
  fewer.pop_back();
  off[longest].pop_back();
  for (const auto* bad : {&jump, &fewer, &off}) {
    p.start_from = bad;
    EXPECT_THROW(lattice::plan_pibt(s, p, {}), std::invalid_argument);
  }
}

TEST(Lattice, SharesOfTheTimeLeft) {
  // A share of a thousandth of 30 s: 1,000 robots on the room map run out of it; a maze (few
  // loops) takes its own share, all of it, and 60 robots are solved (the lattice is built
  // within the larger share: which applies is known only then).
  lattice::Params p = quick();
  p.share = 1e-3;
  const Scenario room = scenes::mapf_scene(scenes::MapFamily::kRoom, params(1000, 0.4, 0.4));
  EXPECT_EQ(lattice::plan_pibt(room, p, Termination::after_seconds(30)).outcome, lattice::Outcome::kTimeout);
  const Scenario maze = scenes::mapf_scene(scenes::MapFamily::kMaze, params(60, 0.4, 0.49, 2));
  const lattice::Result r = lattice::plan_pibt(maze, p, Termination::after_seconds(30));
  EXPECT_LATTICE_SOLVED_AND_VERIFIED(maze, r);
  for (const double bad : {0.0, 1.5, std::nan("")}) {
    lattice::Params q = quick();
    q.share = bad;
    EXPECT_THROW(lattice::plan_pibt(maze, q, {}), std::invalid_argument);
    q = quick();
    q.maze_share = bad;
    EXPECT_THROW(lattice::plan_pibt(maze, q, {}), std::invalid_argument);
  }
}

TEST(Lattice, StopsWhenTold) {
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kRoom, params(1000, 0.4, 0.4));
  std::atomic<bool> stop{true};
  const lattice::Result r = lattice::plan_pibt(s, quick(), Termination{}.with_cancel(&stop));
  EXPECT_EQ(r.outcome, lattice::Outcome::kTimeout);
}

}  // namespace
}  // namespace cpsm
