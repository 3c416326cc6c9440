// The space-time planner: the closed-form overlap times against brute force, and the families
// of cases where robots must make room for each other (every plan through the verifier).
#include <cpsm/plan/assemble.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include "plan/motion_overlap.hpp"
#include "scenes.hpp"

#include <chrono>
#include <iostream>
#include <fmt/format.h>
#include <numeric>
#include <random>
#include <tbb/global_control.h>

namespace cpsm {
namespace {

/// The smallest distance between the piece's disc centre (departing at `depart`) and the
/// segment's over the times both exist, by the closest approach of a linear relative motion.
double min_gap(const detail::Piece& q, const detail::Segment& s, double depart) {
  const double from = std::max(depart + q.ta, s.t0), to = std::min(depart + q.tb, s.t1);
  if (from > to) return INFINITY;
  auto rel = [&](double t) { return (q.pa + q.v * (t - depart - q.ta)) - (s.p0 + s.v * (t - s.t0)); };
  const Vec2 d0 = rel(from), dv = q.v - s.v;
  double best = norm(d0);
  const double a = dot(dv, dv);
  if (a > 0 && std::isfinite(to)) {
    const double tau = std::clamp(-dot(d0, dv) / a, 0.0, to - from);
    best = std::min(best, norm(d0 + dv * tau));
  } else if (a > 0) {
    best = std::min(best, norm(d0 + dv * std::max(0.0, -dot(d0, dv) / a)));
  }
  return best;
}

TEST(MotionOverlap, UnsafeDeparturesAgreeWithBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5, 5), pos(0, 10);
  int bad_seen = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    detail::Piece q{pos(rng) * 0.2, 0, {u(rng), u(rng)}, {u(rng) * 0.3, u(rng) * 0.3}};
    q.tb = q.ta + 0.1 + pos(rng) * 0.5;
    detail::Segment s{pos(rng), 0, {u(rng), u(rng)}, {u(rng) * 0.3, u(rng) * 0.3}, 0.5, 0};
    s.t1 = s.t0 + 0.1 + pos(rng) * 0.5;
    if (trial % 5 == 0) s.v = {};                       // resting
    if (trial % 7 == 0) s.v = q.v;                      // same velocity
    if (trial % 11 == 0) s.v = q.v * 0.5;               // parallel
    if (trial % 13 == 0) {  // resting for ever (only a resting robot's segment is unbounded)
      s.v = {};
      s.t1 = INFINITY;
    }
    const double reach = 1.0 + pos(rng) * 0.2;
    const auto iv = detail::unsafe_departures(q, s, reach);
    for (int k = 0; k <= 400; ++k) {
      const double depart = -15 + 40.0 * k / 400;
      const double gap = min_gap(q, s, depart);
      const bool inside = iv && depart >= iv->first - 1e-9 && depart <= iv->second + 1e-9;
      if (gap < reach - 1e-7) {
        ++bad_seen;
        EXPECT_TRUE(inside) << "trial " << trial << " depart " << depart << " gap " << gap;
      }
      if (gap > reach + 1e-7) {
        EXPECT_FALSE(iv && depart > iv->first + 1e-7 && depart < iv->second - 1e-7) << "trial " << trial << " depart " << depart;
      }
    }
  }
  EXPECT_GT(bad_seen, 1000);
}

TEST(MotionOverlap, UnsafeTimesAtAPointAgreeWithBruteForce) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-5, 5), pos(0, 10);
  for (int trial = 0; trial < 2000; ++trial) {
    detail::Segment s{pos(rng), 0, {u(rng), u(rng)}, {u(rng), u(rng)}, 0.5, 0};
    s.t1 = s.t0 + pos(rng);
    if (trial % 4 == 0) s.v = {};
    const Vec2 p{u(rng), u(rng)};
    const double reach = 1.5;
    const auto iv = detail::unsafe_at(p, s, reach);
    for (int k = 0; k <= 200; ++k) {
      const double t = s.t0 + (s.t1 - s.t0) * k / 200;
      const double gap = distance(p, s.p0 + s.v * (t - s.t0));
      if (gap < reach - 1e-9) {
        EXPECT_TRUE(iv && t >= iv->first - 1e-9 && t <= iv->second + 1e-9);
      }
      if (gap > reach + 1e-9) {
        EXPECT_FALSE(iv && t > iv->first && t < iv->second);
      }
    }
  }
}

TEST(MotionOverlap, SegmentsMeetAgreesWithBruteForce) {
  // The repair's collision count: closest approach of two linear motions over their common
  // times, against sampling, with resting, parallel, same-velocity, for-ever and disjoint cases.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5, 5), pos(0, 10);
  int met = 0, missed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    detail::Segment a{pos(rng), 0, {u(rng), u(rng)}, {u(rng) * 0.5, u(rng) * 0.5}, 0.5, 0};
    detail::Segment b{pos(rng), 0, {u(rng), u(rng)}, {u(rng) * 0.5, u(rng) * 0.5}, 0.5, 1};
    a.t1 = a.t0 + 0.1 + pos(rng);
    b.t1 = b.t0 + 0.1 + pos(rng);
    if (trial % 5 == 0) b.v = {};
    if (trial % 7 == 0) b.v = a.v;
    if (trial % 11 == 0) b.v = a.v * 0.5;
    if (trial % 13 == 0) {
      b.v = {};
      b.t1 = INFINITY;
    }
    const double reach = 1.0 + pos(rng) * 0.2;
    const double from = std::max(a.t0, b.t0), to = std::min(a.t1, b.t1);
    double gap = INFINITY;
    if (from <= to) {
      const double end = std::isfinite(to) ? to : from + 100;
      for (int k = 0; k <= 4000; ++k) {
        const double t = from + (end - from) * k / 4000;
        gap = std::min(gap, distance(a.p0 + a.v * (t - a.t0), b.p0 + b.v * (t - b.t0)));
      }
    }
    const bool meet = detail::segments_meet(a, b, reach);
    if (gap < reach - 1e-3) {
      EXPECT_TRUE(meet) << "trial " << trial << " gap " << gap;
    }
    if (gap > reach + 1e-2) {
      EXPECT_FALSE(meet) << "trial " << trial << " gap " << gap;
    }
    (meet ? met : missed)++;
  }
  EXPECT_GT(met, 150);  // both outcomes well covered (238 and 2,762 of 3,000)
  EXPECT_GT(missed, 150);
}

struct Outcome {
  SolveResult result;
  PlanFile plan;
  VerifyReport report;
  double seconds = 0;
  double soc = 0, makespan = 0;
};

/// Solves and, when solved, assembles the plan file and runs the continuous-time verifier.
Outcome solve_checked(const Scenario& s, CoordinationMethod method = CoordinationMethod::kAuto, double limit = kDefaultTimeLimit) {
  SolveOptions options;
  options.method = method;
  options.planner.method = PlannerMethod::kVisibility;
  options.time_limit = limit;
  Outcome out;
  const auto t0 = std::chrono::steady_clock::now();
  out.result = solve(s, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (out.result.status != SolveStatus::kSolved) return out;
  out.plan = *out.result.plan;
  out.report = verify_plan(out.plan);
  for (double a : out.result.schedule.arrival) {
    out.soc += a;
    out.makespan = std::max(out.makespan, a);
  }
  return out;
}

#define EXPECT_SOLVED_AND_VERIFIED(o, what)                                                               \
  do {                                                                                                    \
    ASSERT_EQ((o).result.status, SolveStatus::kSolved) << (what) << ": " << (o).result.message;           \
    EXPECT_TRUE((o).report.ok()) << (what) << ": " << (o).report.violations.front().message;             \
  } while (0)

TEST(SpaceTime, DoorOneRobotWideSwapFamily) {
  // Robots starting in the two rooms on each other's line; doors from barely wider than one
  // robot to 1.6 m for 0.3 m robots, walls thin and thick: one must wait in its room.
  for (const double radius : {0.3, 1.0, 2.5}) {
    for (const double slack : {0.02, 0.3, 1.0}) {
      for (const double wall : {0.2, 1.0, 4.0}) {
        const double door = 2 * radius + slack * radius;
        const Outcome o = solve_checked(scenes::door_swap_scene(door, radius, wall));
        EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("door {} radius {} wall {}", door, radius, wall));
      }
    }
  }
  const Outcome o = solve_checked(scenes::door_swap_scene(1.6, 0.3, 0.2));
  EXPECT_SOLVED_AND_VERIFIED(o, "door 1.6 m, robots 0.3 m");
  // CPSM alone cannot: its fixed paths meet head-on in the door.
  EXPECT_NE(solve_checked(scenes::door_swap_scene(2.1, 1.0), CoordinationMethod::kCpsm).result.status, SolveStatus::kSolved);
}

TEST(SpaceTime, CorridorSwapsSideBySideAndOneWaitingOutside) {
  // Discs of diameter 5 in corridors 12 wide (they pass side by side) and 8 wide (one waits
  // outside), of several lengths; each starts in the open room on the other's line.
  for (const double width : {12.0, 8.0, 5.2}) {
    for (const double length : {10.0, 30.0, 60.0}) {
      const Outcome o = solve_checked(scenes::corridor_swap_scene(width, 2.5, length));
      EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("corridor {} x {}", width, length));
    }
  }
}

TEST(SpaceTime, CorridorMovesWithAccelerationLimitsAndMixedSpeeds) {
  // A corridor one robot wide is searched as one move (its vertices have two neighbours each),
  // rest to rest for an acceleration-limited robot: swaps through such corridors and wider ones,
  // robots of different speeds and accelerations, every plan through the verifier.
  for (const double width : {5.2, 8.0}) {
    for (const double length : {10.0, 60.0}) {
      for (const double accel : {0.2, 2.0}) {
        Scenario s = scenes::corridor_swap_scene(width, 2.5, length);
        s.robots[0].max_speed = 1.0;
        s.robots[0].max_accel = accel;
        s.robots[1].max_speed = 2.5;
        s.robots[1].max_accel = 4 * accel;
        validate(s);
        const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
        EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("corridor {} x {}, accel {}", width, length, accel));
      }
    }
  }
}

TEST(SpaceTime, RoomsSwapThroughOneDoor) {
  for (const int per_room : {1, 2, 4}) {
    const Outcome o = solve_checked(scenes::rooms_swap_scene(per_room));
    EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("{} per room", per_room));
  }
}

TEST(SpaceTime, AislesWithParkedRobotsSlow) {
  for (const int robots : {10, 15, 20}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const Outcome o = solve_checked(scenes::parked_aisles_scene(seed, robots));
      EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("{} robots, seed {}", robots, seed));
    }
  }
}

TEST(SpaceTime, CollisionsRepairedWherePrioritizedPlanningFails) {
  // Parked aisles: robots parked at goals inside aisles block those planned after them, so
  // prioritized planning fails on most seeds. With the repair (the default) the failed robot is
  // placed where it meets the fewest others and the collisions are repaired (MAPF-LNS2), with no
  // restart; every plan verified. Without it, restarts solve the same seeds.
  int repaired = 0;
  for (const int robots : {12, 15}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const Scenario s = scenes::parked_aisles_scene(seed, robots);
      const std::string what = fmt::format("{} robots, seed {}", robots, seed);
      const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
      EXPECT_SOLVED_AND_VERIFIED(o, what);
      ASSERT_TRUE(o.result.space_time) << what;
      const SpaceTimeResult& st = *o.result.space_time;
      EXPECT_EQ(st.restarts, 0u) << what;
      if (st.placed_colliding > 0) {
        ++repaired;
        EXPECT_GT(st.colliding_pairs, 0u) << what;
        EXPECT_GE(st.repair_iterations, 1u) << what;
        EXPECT_GE(st.repair_kept, 1u) << what;
      }
    }
  }
  EXPECT_GE(repaired, 3) << "the family no longer makes prioritized planning fail";
}

TEST(SpaceTime, ParkedRobotsStepAsideIntoAPocket) {
  // Each robot's only way passes the other's goal in a corridor one robot wide: whichever is
  // placed second may find the first parked in its way for ever (where it cannot slip past the
  // goal before the first arrives, ducking into a pocket as the first goes by). The parked one
  // then makes room (leaves its goal for a pocket before the other comes, and comes back)
  // instead of the two being placed where they collide and repaired; every plan verified.
  int stepped = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scenario s = scenes::pocket_corridor_scene(seed);
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
    EXPECT_SOLVED_AND_VERIFIED(o, s.source);
    ASSERT_TRUE(o.result.space_time) << s.source;
    const SpaceTimeResult& st = *o.result.space_time;
    EXPECT_EQ(st.placed_colliding, 0u) << s.source;
    EXPECT_EQ(st.restarts, 0u) << s.source;
    if (st.made_room > 0) {
      ++stepped;
      EXPECT_EQ(st.stepped_aside, 1u) << s.source;
    }
    // Someone waits for the other to pass, but not for more than a trip or two.
    double alone = 0;
    for (double t : o.result.schedule.free_time) alone = std::max(alone, t);
    EXPECT_LT(o.makespan, 3 * alone) << s.source;
  }
  EXPECT_GE(stepped, 4) << "the family no longer needs a parked robot to make room";  // 6 of 12
}

/// A fast robot and a slow one that starts just clear of it, on its way out: the fast one in a
/// corner of the bounds, against one wall, or in the open; the slow one's goal on the fast
/// one's start, or beyond it, or elsewhere. Scales from a hundredth to a hundred, shifted far
/// from the origin; the slow one of radius 0 up to the fast one's, with or without
/// acceleration limits.
Scenario slow_beside_fast_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto pick = [&](std::initializer_list<double> v) { return *(v.begin() + rng() % v.size()); };
  std::uniform_real_distribution<double> unit(0, 1);
  const double L = pick({0.01, 1.0, 100.0});
  const Vec2 shift = seed % 2 ? Vec2{12345.678, -1e6} * L : Vec2{};
  Scenario s;
  s.source = fmt::format("slow beside fast, seed {}", seed);
  s.workspace.bounds = {shift, shift + Vec2{100, 100} * L};
  const int place = static_cast<int>(rng() % 3);  // corner, wall, open
  const Vec2 start = place == 0 ? Vec2{0, 0} : place == 1 ? Vec2{50, 0} : Vec2{50, 50};
  const double R = pick({2.0, 3.5, 5.0});
  const double r = pick({0.0, 0.3, 1.0}) * R;
  // The slow one sits between the fast one and its goal, off its line by up to 32 degrees.
  const double towards = place == 2 ? 2 * M_PI * unit(rng) : M_PI / 6 + unit(rng) * M_PI / 3;
  const Vec2 to{std::cos(towards), std::sin(towards)};
  const double off = (unit(rng) - 0.5) * 0.8 * M_PI / 2.25;
  const Vec2 side{std::cos(towards + off), std::sin(towards + off)};
  const Vec2 slow = start + side * (R + r + pick({0.01, 0.05, 0.3}));
  const Vec2 far = start + to * 70;
  Robot fast;
  fast.name = "fast";
  fast.start = start * L + shift;
  fast.goal = far * L + shift;
  fast.radius = R * L;
  fast.max_speed = 2.0 * L;
  if (rng() % 2) fast.max_accel = 1.0 * L;
  const int goal = static_cast<int>(rng() % 3);  // its start, beyond it, elsewhere
  const Vec2 slow_goal = goal == 0 ? start : goal == 1 ? start - side * (R + 2 * r + 1) : start + Vec2{side.y, -side.x} * (2 * R + 2 * r + 1);
  Robot slow_robot;
  slow_robot.name = "slow";
  slow_robot.start = slow * L + shift;
  slow_robot.goal = slow_goal * L + shift;
  slow_robot.radius = r * L;
  slow_robot.max_speed = pick({0.25, 0.5}) * L;
  if (rng() % 2) slow_robot.max_accel = 0.2 * L;
  for (Robot* robot : {&fast, &slow_robot}) {
    robot->goal.x = std::clamp(robot->goal.x, s.workspace.bounds.min.x, s.workspace.bounds.max.x);
    robot->goal.y = std::clamp(robot->goal.y, s.workspace.bounds.min.y, s.workspace.bounds.max.y);
  }
  s.robots = {fast, slow_robot};
  return s;
}

TEST(SpaceTime, FastRobotDepartsLaterForASlowOneBesideIt) {
  // Every way out of the fast robot's start runs over the slow one's (its roadmap is coarse:
  // it is large), and the slow one cannot get out of the way of a fast robot leaving at once.
  // The fast one then waits at its start while the slow one steps aside (or goes first), or the
  // slow one waits while the fast one gets out of its way; every plan verified, by the
  // space-time planner alone and by the whole pipeline (auto).
  int later = 0, valid = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Scenario s = slow_beside_fast_scene(seed);
    try {
      validate(s);
    } catch (const ScenarioError&) {
      continue;  // a goal the clamp put on the other robot's start, or a start off the bounds
    }
    ++valid;
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime, 10.0);
    if (o.result.status != SolveStatus::kSolved) {
      ADD_FAILURE() << s.source << ": " << o.result.message;
      continue;
    }
    EXPECT_TRUE(o.report.ok()) << s.source << ": " << o.report.violations.front().message;
    ASSERT_TRUE(o.result.space_time) << s.source;
    later += o.result.space_time->departed_later > 0;
    if (seed <= 10) {
      const Outcome a = solve_checked(s, CoordinationMethod::kAuto, 10.0);
      EXPECT_SOLVED_AND_VERIFIED(a, s.source + " (auto)");
    }
  }
  EXPECT_GE(valid, 30);  // 39 of 40
  // 13 of the 39; 80 of 290 in seeds 1-300, as many as were refused before robots could
  // depart later (prioritized planning placed one where they collide, and the repair went
  // round in circles until the limit).
  EXPECT_GE(later, 6) << "the family no longer needs a robot to depart later";
}

TEST(SpaceTime, RepairGivesTheSameBytesWithOneAndTwoThreads) {
  const Scenario s = scenes::parked_aisles_scene(6, 15);
  std::string one, two;
  for (const int threads : {1, 2}) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
    ASSERT_EQ(o.result.status, SolveStatus::kSolved);
    ASSERT_TRUE(o.result.space_time);
    EXPECT_GT(o.result.space_time->placed_colliding, 0u);
    (threads == 1 ? one : two) = plan_to_json(o.plan);
  }
  EXPECT_EQ(one, two);
}

TEST(SpaceTime, FortyMixedRobotsOnAnOpenMap) {
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const Outcome o = solve_checked(scenes::open_mixed_scene(seed, 40));
    EXPECT_SOLVED_AND_VERIFIED(o, fmt::format("seed {}", seed));
  }
}

TEST(SpaceTime, MapfFamiliesSlow) {
  struct Case {
    scenes::MapFamily family;
    int robots;
    double radius_min, radius_max, loops;
  };
  for (const Case& c : {Case{scenes::MapFamily::kRoom, 100, 0.4, 0.4, 0}, Case{scenes::MapFamily::kRandom, 60, 0.4, 0.49, 0},
                        Case{scenes::MapFamily::kWarehouse, 50, 0.4, 0.49, 0},
                        Case{scenes::MapFamily::kMaze, 100, 0.4, 0.49, 0.1}}) {
    scenes::MapfParams p;
    p.robots = c.robots;
    p.min_radius = c.radius_min;
    p.max_radius = c.radius_max;
    p.maze_loops = c.loops;
    const Scenario s = scenes::mapf_scene(c.family, p);
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
    EXPECT_SOLVED_AND_VERIFIED(o, s.source);
  }
}

TEST(SpaceTime, PerfectMazeWithAHundredRobotsSlow) {
  // A perfect 128 x 128 maze (every corridor one cell wide, no loops) with 100 robots of mixed
  // radii, by auto (the space-time planner first on mazes): solved within the default limit, by
  // the lattice planner's repair (prioritized planning leaves pairs colliding there).
  scenes::MapfParams p;
  p.robots = 100;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, p);
  const Outcome o = solve_checked(s, CoordinationMethod::kAuto);
  EXPECT_SOLVED_AND_VERIFIED(o, s.source);
  ASSERT_TRUE(o.result.space_time);
  EXPECT_TRUE(o.result.space_time->lattice_plan);
  EXPECT_GT(o.result.space_time->lattice_repair_iterations, 0u);
  EXPECT_GT(o.result.space_time->lattice_plan_seconds, 0.0);
  EXPECT_LE(o.result.space_time->lattice_plan_seconds, o.result.space_time->lattice_seconds);
  // The plan states the passing order of each of its conflict zones (the lattice plan's
  // improvement stops with the improvement's share, leaving the listing its time).
  EXPECT_GT(o.result.schedule.zones.size(), 1000u);
  EXPECT_EQ(o.result.schedule.decisions.size(), o.result.schedule.zones.size());
  EXPECT_EQ(o.result.method_note.find("no passing orders"), std::string::npos) << o.result.method_note;
}

/// The tests' maze family: `robots` robots, a planner seed, a share of the walls opened.
Scenario maze_scene(int robots, std::uint64_t seed, double loops) {
  scenes::MapfParams p;
  p.robots = robots;
  p.seed = seed;
  p.maze_loops = loops;
  return scenes::mapf_scene(scenes::MapFamily::kMaze, p);
}

TEST(SpaceTime, MazeRoutesPlannedAfterTheLatticePlanWhereTimeIsLeftSlow) {
  // On mazes the lattice planner plans first without routes (for speed); where its improvement
  // ends before the improvement's share, the visibility routes are planned and the roadmap's
  // plan along them is kept where it is no worse in either and better in one (the lattice's
  // corners are turned cell by cell). Perfect and with 5% of the walls opened, two seeds.
  int along = 0;
  for (const double loops : {0.0, 0.05}) {
    for (const std::uint64_t seed : {1, 2}) {
      const Scenario s = maze_scene(20, seed, loops);
      const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime, 30.0);
      EXPECT_SOLVED_AND_VERIFIED(o, s.source);
      if (o.result.method_note.find("along the visibility routes") != std::string::npos) {
        ++along;
        ASSERT_TRUE(o.result.space_time);
        EXPECT_FALSE(o.result.space_time->lattice_plan) << s.source;
        EXPECT_EQ(o.result.space_time->lattice_outcome, "solved") << s.source;
      }
    }
  }
  EXPECT_GE(along, 1) << "the roadmap's plan along the routes no longer beats the lattice's on any maze of the family";
}

TEST(SpaceTime, MazesPlannedWithoutRoutesFirst) {
  // On mazes the lattice planner plans first and needs no routes: the space-time method there
  // spends no time on the visibility planner's paths (no "planning" phase), perfect and with 5%
  // of the walls opened, every robot's trajectory is the space-time planner's and the lattice
  // planner solved (its plan, or the roadmap's where that came out lower, kept). auto too plans
  // in space and time first there (fixed paths meet head on in corridors one robot wide), and
  // says so; held to CPSM, the paths come first. On a room map (many loops) the routes come
  // first as before, and auto plans the paper's paths first.
  auto has_planning = [](const SolveResult& r) {
    return std::any_of(r.phases.begin(), r.phases.end(), [](const PhaseReport& p) { return p.name == "planning"; });
  };
  for (const double loops : {0.0, 0.05}) {
    for (const std::uint64_t seed : {1, 2}) {
      const Scenario s = maze_scene(30, seed, loops);
      for (const auto method : {CoordinationMethod::kSpaceTime, CoordinationMethod::kAuto}) {
        const std::string what = fmt::format("{} by {}", s.source, to_string(method));
        const Outcome o = solve_checked(s, method, 20.0);
        EXPECT_SOLVED_AND_VERIFIED(o, what);
        EXPECT_FALSE(has_planning(o.result)) << what;
        EXPECT_EQ(std::count(o.result.trajectory_method.begin(), o.result.trajectory_method.end(), "space-time"), 30) << what;
        ASSERT_TRUE(o.result.space_time);
        EXPECT_EQ(o.result.space_time->lattice_outcome, "solved") << what;
        if (method == CoordinationMethod::kAuto) {
          EXPECT_NE(o.result.method_note.find("auto plans in space and time first"), std::string::npos) << o.result.method_note;
        }
      }
      if (seed == 1) {
        const Outcome cpsm = solve_checked(s, CoordinationMethod::kCpsm, 2.0);
        ASSERT_FALSE(cpsm.result.phases.empty());
        EXPECT_EQ(cpsm.result.phases.front().name, "planning") << s.source;
      }
    }
  }
  scenes::MapfParams p;
  p.robots = 20;
  const Scenario room_scene = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  const Outcome room = solve_checked(room_scene, CoordinationMethod::kSpaceTime, 20.0);
  EXPECT_SOLVED_AND_VERIFIED(room, "room-20");
  EXPECT_TRUE(has_planning(room.result));
  const Outcome room_auto = solve_checked(room_scene, CoordinationMethod::kAuto, 20.0);
  EXPECT_SOLVED_AND_VERIFIED(room_auto, "room-20 by auto");
  ASSERT_FALSE(room_auto.result.phases.empty());
  EXPECT_EQ(room_auto.result.phases.front().name, "planning");
}

TEST(SpaceTime, TrulyInfeasibleIsRefusedNamingTheRobotsAndThePlace) {
  // A closed tube too narrow for two, both robots inside it, each to the other's end: no plan
  // exists. Refused within the limit, both named, "not found" rather than a proof.
  const Scenario s = scenes::closed_tube_scene();
  validate(s);
  const Outcome o = solve_checked(s, CoordinationMethod::kAuto, 10.0);
  EXPECT_EQ(o.result.status, SolveStatus::kNoSchedule);
  EXPECT_EQ(o.result.culprits.size(), 2u);
  EXPECT_NE(o.result.message.find("found no plan"), std::string::npos) << o.result.message;
  EXPECT_LT(o.seconds, 10.0);
}

/// Two robots in a closed tube too narrow for them to pass, whose goals lie the other way
/// round: no plan exists. The tube 1 or 4 wide, 7 to 60 long, across or up the map, the robots
/// of radius 0.26 to 0.49 of its width (0.26: nearly two fit), their starts and goals anywhere
/// inside, on the map's unit cells (a lattice with no loop: a maze to auto) or not; scales
/// from a hundredth to a hundred, shifted far from the origin.
Scenario closed_tube_family(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto pick = [&](std::initializer_list<double> v) { return *(v.begin() + rng() % v.size()); };
  std::uniform_real_distribution<double> unit(0, 1);
  const double L = pick({0.01, 1.0, 100.0});
  const Vec2 shift = seed % 3 == 0 ? Vec2{-98765.4, 4321.0} * L : Vec2{};
  const double width = pick({1.0, 4.0}), length = pick({7.0, 20.0, 60.0}) * width;
  const double radius = pick({0.26, 0.35, 0.49}) * width;
  const bool cells = width == 1.0 && rng() % 2;  // starts and goals on cell centres
  const bool up = rng() % 2;
  auto at = [&](double along, double) {
    const Vec2 p = up ? Vec2{width / 2 + 1, along} : Vec2{along, width / 2 + 1};
    return p * L + shift;
  };
  // Four places along the tube, a radius from its ends and clear of each other: four sorted
  // draws, spread by the room each needs (on cells: four of the cells, two apart at least).
  std::vector<double> along(4);
  if (cells) {
    std::vector<int> pool(static_cast<std::size_t>(length) - 3);
    std::iota(pool.begin(), pool.end(), 0);
    std::shuffle(pool.begin(), pool.end(), rng);
    std::sort(pool.begin(), pool.begin() + 4);
    for (int k = 0; k < 4; ++k) along[k] = pool[k] + k + 0.5;
  } else {
    const double gap = 2.2 * radius, span = length - 2 * radius - 3 * gap;
    for (double& x : along) x = unit(rng) * span;
    std::sort(along.begin(), along.end());
    for (int k = 0; k < 4; ++k) along[k] += radius + k * gap;
  }
  // a left of b, a's goal right of b's: the order along the tube must flip, and it cannot.
  const int form = static_cast<int>(rng() % 3);
  const double sa = along[0], sb = form == 0 ? along[3] : along[1];
  const double gb = form == 0 ? along[1] : form == 1 ? along[0] : along[2];
  const double ga = form == 0 ? along[2] : form == 1 ? along[3] : along[3];
  Scenario s;
  s.source = fmt::format("closed tube, seed {}", seed);
  const Vec2 size = up ? Vec2{width + 2, length} : Vec2{length, width + 2};
  s.workspace.bounds = {shift, shift + size * L};
  const Vec2 wall = up ? Vec2{1, length} : Vec2{length, 1};
  const Vec2 across = up ? Vec2{width + 1, 0} : Vec2{0, width + 1};
  s.workspace.obstacles.push_back(RectangleShape{shift, shift + wall * L});
  s.workspace.obstacles.push_back(RectangleShape{shift + across * L, shift + (across + wall) * L});
  s.robots.push_back(scenes::make_robot("a", at(sa, 0), at(ga, 0), radius * L, L));
  s.robots.push_back(scenes::make_robot("b", at(sb, 0), at(gb, 0), radius * L, L));
  return s;
}

TEST(SpaceTime, TwoRobotsThatCannotPassInATubeAreRefusedWellWithinTheLimit) {
  // The space-time repair gives up where 1,000 groups in a row settle nothing (it spun until the
  // limit before), and auto then lets CPSM refuse, naming both robots and the place; by the
  // space-time method alone, "no plan found". Neither is a timeout.
  int space_time_first = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scenario s = closed_tube_family(seed);
    validate(s);
    for (const auto method : {CoordinationMethod::kAuto, CoordinationMethod::kSpaceTime}) {
      const Outcome o = solve_checked(s, method, 20.0);
      const std::string what = fmt::format("{} by {}", s.source, to_string(method));
      EXPECT_EQ(o.result.status, SolveStatus::kNoSchedule) << what << ": " << o.result.message;
      EXPECT_NE(o.result.message.find("not prove"), std::string::npos) << what << ": " << o.result.message;
      if (method == CoordinationMethod::kAuto) {
        EXPECT_EQ(o.result.culprits.size(), 2u) << what << ": " << o.result.message;
        ASSERT_FALSE(o.result.phases.empty()) << what;
        space_time_first += o.result.phases.front().name == "space-time";  // a lattice with no loop
      }
    }
  }
  EXPECT_GE(space_time_first, 2) << "the family no longer has tubes on a lattice";
  EXPECT_LE(space_time_first, 8) << "the family no longer has tubes off a lattice";
}

TEST(SpaceTime, SameBytesWithOneAndTwoThreads) {
  scenes::MapfParams p;
  p.robots = 40;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  std::string one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
    ASSERT_EQ(o.result.status, SolveStatus::kSolved);
    one = plan_to_json(o.plan);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime);
    ASSERT_EQ(o.result.status, SolveStatus::kSolved);
    two = plan_to_json(o.plan);
  }
  EXPECT_EQ(one, two);
}

TEST(SpaceTime, MazeByAutoSameBytesWithOneAndTwoThreadsSlow) {
  // auto on a maze: the lattice planner first, its improvement, then the routes (planned in
  // parallel) and the roadmap's plan along them; the same bytes with one thread and two, well
  // within the limit.
  scenes::MapfParams p;
  p.robots = 20;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kMaze, p);
  std::string plans[2];
  for (const int threads : {1, 2}) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    const Outcome o = solve_checked(s, CoordinationMethod::kAuto, 120.0);
    EXPECT_SOLVED_AND_VERIFIED(o, s.source);
    EXPECT_NE(o.result.method_note.find("along the visibility routes"), std::string::npos) << o.result.method_note;
    plans[threads - 1] = plan_to_json(o.plan);
  }
  EXPECT_EQ(plans[0], plans[1]);
}

TEST(SpaceTime, RoadmapsKeptBetweenRunsGiveTheSamePlans) {
  // The auto method's two runs (prioritized planning, then the improvement from its plan) share
  // one SpaceTimeMaps: reusing it must change nothing but the time.
  for (const auto family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom}) {
    scenes::MapfParams p;
    p.robots = 30;
    const Scenario s = scenes::mapf_scene(family, p);
    const Environments envs = build_environments(s, {});
    SpaceTimeParams fresh;
    fresh.lns_iterations = 0;
    SpaceTimeMaps maps;
    const SpaceTimeResult a = plan_space_time(s, envs, fresh, {}, {}, nullptr, {}, nullptr, &maps);
    const SpaceTimeResult b = plan_space_time(s, envs, fresh, {}, {}, nullptr, {}, nullptr);
    ASSERT_EQ(a.status, SpaceTimeStatus::kSolved) << to_string(family) << ": " << a.message;
    ASSERT_EQ(b.status, SpaceTimeStatus::kSolved);
    const SpaceTimeParams improve;
    const SpaceTimeResult c = plan_space_time(s, envs, improve, {}, {}, &a.trajectories, {}, nullptr, &maps);
    const SpaceTimeResult d = plan_space_time(s, envs, improve, {}, {}, &b.trajectories, {}, nullptr);
    ASSERT_EQ(c.status, SpaceTimeStatus::kSolved);
    EXPECT_EQ(c.roadmap_nodes, d.roadmap_nodes);
    ASSERT_EQ(c.trajectories.size(), d.trajectories.size());
    for (std::size_t i = 0; i < c.trajectories.size(); ++i) {
      ASSERT_EQ(c.trajectories[i].size(), d.trajectories[i].size()) << to_string(family) << " robot " << i;
      for (std::size_t k = 0; k < c.trajectories[i].size(); ++k) {
        EXPECT_EQ(c.trajectories[i][k].t, d.trajectories[i][k].t);
        EXPECT_EQ(c.trajectories[i][k].p, d.trajectories[i][k].p);
      }
    }
  }
}

/// The plan `a` through the verifier, and `b` the same trajectories to the last bit (with the
/// same robots made room for and placed colliding).
void expect_verified_and_the_same(const Scenario& s, const SpaceTimeResult& a, const SpaceTimeResult& b) {
  const VerifyReport report = scenes::verify_trajectories(s, a.trajectories, "space-time");
  EXPECT_TRUE(report.ok()) << s.source << ": " << (report.ok() ? "" : report.violations.front().message);
  EXPECT_EQ(a.made_room, b.made_room) << s.source;
  EXPECT_EQ(a.placed_colliding, b.placed_colliding) << s.source;
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
    ASSERT_EQ(a.trajectories[i].size(), b.trajectories[i].size()) << s.source << " robot " << i;
    for (std::size_t k = 0; k < a.trajectories[i].size(); ++k) {
      EXPECT_EQ(a.trajectories[i][k].t, b.trajectories[i][k].t) << s.source << " robot " << i;
      EXPECT_EQ(a.trajectories[i][k].p, b.trajectories[i][k].p) << s.source << " robot " << i;
    }
  }
}

TEST(SpaceTime, SkippedCutOffSearchesChangeNoPlan) {
  // Where the robots waiting at their starts cut every way to a robot's goal (in a maze nearly
  // every robot's way passes others' starts), prioritized planning skips the search around
  // everyone. The skip is exact: the same trajectories with it and without it, on mazes (a tree
  // and one with loops, radii from 0 to 0.49), the parked aisles and a room map, while it fires
  // on every perfect maze; every plan passes the verifier.
  struct Case {
    Scenario scenario;
    bool must_skip;
  };
  std::vector<Case> cases;
  for (const double loops : {0.0, 0.1}) {
    for (const std::uint64_t seed : {1, 2}) {
      scenes::MapfParams p;
      p.robots = 30;
      p.seed = seed;
      p.maze_loops = loops;
      if (seed == 2) p.min_radius = p.max_radius = 0.0;
      cases.push_back({scenes::mapf_scene(scenes::MapFamily::kMaze, p), loops == 0.0});
    }
  }
  for (const std::uint64_t seed : {1, 2, 3}) cases.push_back({scenes::parked_aisles_scene(seed, 15), false});
  {
    scenes::MapfParams p;
    p.robots = 40;
    cases.push_back({scenes::mapf_scene(scenes::MapFamily::kRoom, p), false});
  }
  // Gaps one cell wide beside robots waiting one cell away: the check must not close them.
  for (const std::uint64_t seed : {1, 2}) {
    scenes::MapfParams p;
    p.robots = 40;
    p.seed = seed;
    p.blocked = 0.2;
    cases.push_back({scenes::mapf_scene(scenes::MapFamily::kRandom, p), false});
  }
  std::size_t skipped = 0;
  for (const Case& c : cases) {
    const Scenario& s = c.scenario;
    const Environments envs = build_environments(s, {});
    SpaceTimeParams with;
    with.lns_iterations = 0;
    SpaceTimeParams without = with;
    without.skip_cut_off_searches = false;
    SpaceTimeMaps maps;
    const SpaceTimeResult a = plan_space_time(s, envs, with, {}, {}, nullptr, {}, nullptr, &maps);
    const SpaceTimeResult b = plan_space_time(s, envs, without, {}, {}, nullptr, {}, nullptr, &maps);
    ASSERT_EQ(a.status, SpaceTimeStatus::kSolved) << s.source << ": " << a.message;
    ASSERT_EQ(b.status, SpaceTimeStatus::kSolved) << s.source << ": " << b.message;
    EXPECT_EQ(a.searches_skipped, b.searches_skipped) << s.source;
    EXPECT_EQ(b.cut_off_but_found, 0u) << s.source << ": the check said no way where the search found one";
    if (c.must_skip) {
      EXPECT_GT(a.searches_skipped, 0u) << s.source;
    }
    std::cout << s.source << ": " << a.searches_skipped << " skipped\n";
    skipped += a.searches_skipped;
    expect_verified_and_the_same(s, a, b);
  }
  std::cout << "searches skipped: " << skipped << "\n";
}

TEST(SpaceTime, WindowedLookupsChangeNoPlan) {
  // Leaving a vertex's last safe interval, a move's meetings with other robots are looked up
  // in windows that grow from the earliest departure, and a vertex's safe intervals from the
  // earliest time the search can still arrive there. Exact: the same trajectories as with
  // every motion over all time weighed at once, through prioritized planning, making room
  // and the improvement, on mazes (a tree and one with loops; radius 0 and 0.40-0.49), a room
  // map, random grids with 20% blocked, parked aisles, an open map of mixed sizes and speeds,
  // corridors with acceleration-limited robots, long waits behind a slow robot and rooms
  // swapping through one door.
  std::vector<Scenario> cases;
  for (const double loops : {0.0, 0.1}) {
    for (const std::uint64_t seed : {1, 2}) {
      scenes::MapfParams p;
      p.robots = loops > 0 ? 20 : 12;
      p.seed = seed;
      p.maze_loops = loops;
      if (seed == 2) p.min_radius = p.max_radius = 0.0;
      cases.push_back(scenes::mapf_scene(scenes::MapFamily::kMaze, p));
    }
  }
  for (const auto family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom}) {
    scenes::MapfParams p;
    p.robots = 60;
    if (family == scenes::MapFamily::kRandom) p.blocked = 0.2;
    cases.push_back(scenes::mapf_scene(family, p));
  }
  for (const std::uint64_t seed : {1, 2}) cases.push_back(scenes::parked_aisles_scene(seed, 20));
  cases.push_back(scenes::open_mixed_scene(1, 16));
  for (const double accel : {0.2, 2.0}) {
    Scenario s = scenes::corridor_swap_scene(5.2, 2.5, 30.0);
    s.robots[0].max_accel = accel;
    s.robots[1].max_speed = 2.5;
    s.robots[1].max_accel = 4 * accel;
    validate(s);
    cases.push_back(std::move(s));
  }
  // Long waits behind streams of motion: one must wait outside while a slow robot (a tenth
  // of the other's speed) crosses a corridor one robot wide, rooms swap through one door.
  for (const double length : {20.0, 60.0}) {
    Scenario s = scenes::corridor_swap_scene(5.2, 2.5, length);
    s.robots[0].max_speed = 0.1;
    validate(s);
    cases.push_back(std::move(s));
  }
  for (const int per_room : {2, 4}) cases.push_back(scenes::rooms_swap_scene(per_room));
  std::size_t improved = 0;
  for (const Scenario& s : cases) {
    const Environments envs = build_environments(s, {});
    SpaceTimeParams whole;
    whole.lns_iterations = 12;
    whole.lookup_window = 0;
    SpaceTimeMaps maps;
    const SpaceTimeResult b = plan_space_time(s, envs, whole, {}, {}, nullptr, {}, nullptr, &maps);
    ASSERT_EQ(b.status, SpaceTimeStatus::kSolved) << s.source << ": " << b.message;
    // The default window, and one so short (a hundredth of the move) that nearly every lookup
    // grows past the motions it first found.
    for (const double window : {SpaceTimeParams{}.lookup_window, 0.01}) {
      SpaceTimeParams windowed = whole;
      windowed.lookup_window = window;
      const SpaceTimeResult a = plan_space_time(s, envs, windowed, {}, {}, nullptr, {}, nullptr, &maps);
      ASSERT_EQ(a.status, SpaceTimeStatus::kSolved) << s.source << ": " << a.message;
      EXPECT_EQ(a.lns_improvements, b.lns_improvements) << s.source << ", window " << window;
      EXPECT_EQ(a.repair_iterations, b.repair_iterations) << s.source << ", window " << window;
      expect_verified_and_the_same(s, a, b);
      improved += a.lns_improvements;
    }
  }
  std::cout << "improvements " << improved << "\n";
  EXPECT_GT(improved, 0u);
}

TEST(SpaceTime, SmallLimitsCutTheImprovementAndThePlanStillVerifies) {
  scenes::MapfParams p;
  p.robots = 60;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  const Outcome o = solve_checked(s, CoordinationMethod::kSpaceTime, 1.5);
  if (o.result.status == SolveStatus::kTimeout) {
    EXPECT_FALSE(o.result.cut_phase.empty());
    return;
  }
  EXPECT_SOLVED_AND_VERIFIED(o, "60 robots in 1.5 s");
  EXPECT_LT(o.seconds, 1.5 * 1.5 + 1.0);
}

TEST(SpaceTime, AutoKeepsCpsmWhereItDoesWell) {
  // An open random team: CPSM's schedule is within 10% of the robots' own times, so it stays.
  const Scenario s = scenes::random_team(3, 8);
  const Outcome o = solve_checked(s);
  EXPECT_SOLVED_AND_VERIFIED(o, "random team");
  const Outcome c = solve_checked(s, CoordinationMethod::kCpsm);
  EXPECT_SOLVED_AND_VERIFIED(c, "random team, CPSM");
  EXPECT_LE(o.makespan, c.makespan + 1e-9);
  EXPECT_LE(o.soc, c.soc + 1e-9);
}

// auto is never worse than CPSM alone in either measure, except where its plan is within the
// search's target (1%) of the lower bounds; and where CPSM's robots wait in aisles and at
// crossings (warehouses, random grids) it finds the space-time plan that is better in both.
// When auto judged CPSM only after CPSM's improvement, it kept CPSM's plan on every one of
// these (within 1.1 of the bounds), so `better` stayed 0.
TEST(SpaceTime, AutoIsNoWorseThanCpsmAloneAndTakesTheSpaceTimePlanWhereItPays) {
  std::vector<std::pair<std::string, Scenario>> family;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    scenes::MapfParams w{.robots = 20, .seed = seed};
    w.shelf_columns = 6;
    w.shelf_rows = 12;
    family.emplace_back(fmt::format("warehouse {}", seed), scenes::mapf_scene(scenes::MapFamily::kWarehouse, w));
    const int robots = 12 + 4 * static_cast<int>(seed);
    family.emplace_back(fmt::format("random team {} of {}", seed, robots), scenes::random_team(seed, robots));
  }
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    family.emplace_back(fmt::format("random grid {}", seed), scenes::mapf_scene(scenes::MapFamily::kRandom, {.robots = 30, .seed = seed}));
  }
  family.emplace_back("open mixed", scenes::open_mixed_scene(2, 20));
  int better = 0;
  for (const auto& [name, s] : family) {
    const Outcome a = solve_checked(s), c = solve_checked(s, CoordinationMethod::kCpsm);
    EXPECT_SOLVED_AND_VERIFIED(a, name + ", auto");
    EXPECT_SOLVED_AND_VERIFIED(c, name + ", CPSM alone");
    const auto [lb_makespan, lb_sum] = scenes::lower_bounds(s);
    const double eps = 1e-9 * c.soc;
    const bool near = a.makespan <= 1.01 * lb_makespan + eps && a.soc <= 1.01 * lb_sum + eps;
    if (!near) {
      EXPECT_LE(a.makespan, c.makespan + eps) << name << ": " << a.result.method_note;
      EXPECT_LE(a.soc, c.soc + eps) << name << ": " << a.result.method_note;
    }
    if (a.soc < 0.997 * c.soc) ++better;  // measured: 0.45% to 4.8% lower on four of them
    std::cout << fmt::format("{}: auto ({}) {:.4f}, {:.4f}; CPSM {:.4f}, {:.4f} of the bounds\n", name, a.result.method,
                             a.makespan / lb_makespan, a.soc / lb_sum, c.makespan / lb_makespan, c.soc / lb_sum);
  }
  EXPECT_GE(better, 4) << "auto kept CPSM's waiting where the space-time planner does better";
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(SpaceTime, LatticePlanWhereThePrioritizedPassRunsOutOfTime) {
  // Dense maps where prioritized planning has (almost) no time: the lattice planner's plan is
  // taken, the improvement starts from it and only lowers its sum, and every plan passes the
  // verifier.
  for (const scenes::MapFamily family : {scenes::MapFamily::kRoom, scenes::MapFamily::kRandom, scenes::MapFamily::kWarehouse}) {
    scenes::MapfParams p;
    p.robots = family == scenes::MapFamily::kWarehouse ? 100 : 200;
    const Scenario s = scenes::mapf_scene(family, p);
    const Environments envs = build_environments(s, {});
    SpaceTimeParams params;
    params.prioritized_share = 1e-9;
    params.lns_iterations = 0;
    const Termination limit = Termination::after_seconds(8);
    SpaceTimeMaps maps;
    const SpaceTimeResult first = plan_space_time(s, envs, params, limit, limit, nullptr, {}, nullptr, &maps);
    ASSERT_EQ(first.status, SpaceTimeStatus::kSolved) << s.source << ": " << first.message;
    EXPECT_TRUE(first.lattice_plan) << s.source;
    EXPECT_EQ(first.lattice_outcome, "solved") << s.source;
    // (Its improvement on the lattice, standing alone, is time-bounded here: its gains are pinned
    // by Lattice.ImprovementLowersTheSumAndStaysVerified.)
    const VerifyReport report = scenes::verify_trajectories(s, first.trajectories, "space-time");
    EXPECT_TRUE(report.ok()) << s.source << ": " << (report.ok() ? "" : report.violations.front().message);
    params.lns_iterations = 10;
    const SpaceTimeResult better = plan_space_time(s, envs, params, limit, limit, &first.trajectories, {}, nullptr, &maps);
    ASSERT_EQ(better.status, SpaceTimeStatus::kSolved) << s.source;
    EXPECT_LE(better.sum_of_arrivals, first.sum_of_arrivals * (1 + 1e-12)) << s.source;
    const VerifyReport improved = scenes::verify_trajectories(s, better.trajectories, "space-time");
    EXPECT_TRUE(improved.ok()) << s.source << ": " << (improved.ok() ? "" : improved.violations.front().message);
    // Off, it does not run (and prioritized planning has its whole time).
    params.lattice = false;
    params.lns_iterations = 0;
    const SpaceTimeResult without = plan_space_time(s, envs, params, Termination::after_seconds(0.05), limit, nullptr, {}, nullptr, &maps);
    EXPECT_TRUE(without.lattice_outcome.empty()) << s.source;
    EXPECT_FALSE(without.lattice_plan) << s.source;
  }
}

TEST(SpaceTime, LatticeStandsAsideWhereItDoesNotApply) {
  // Acceleration limits, starts off the cells' centres: the lattice planner says why it does
  // not apply, and prioritized planning plans as before.
  scenes::MapfParams p;
  p.robots = 12;
  Scenario accel = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  accel.robots[2].max_accel = 2.0;
  Scenario off = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  off.robots[4].start.x += 0.04;
  for (const Scenario* s : {&accel, &off}) {
    const Environments envs = build_environments(*s, {});
    const SpaceTimeResult r = plan_space_time(*s, envs, SpaceTimeParams{}, {}, {}, nullptr, {}, nullptr);
    ASSERT_EQ(r.status, SpaceTimeStatus::kSolved) << r.message;
    EXPECT_EQ(r.lattice_outcome.rfind("not applicable: ", 0), 0u) << r.lattice_outcome;
    EXPECT_FALSE(r.lattice_plan);
  }
  SpaceTimeParams bad;
  bad.lattice_share = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.lattice_maze_share = 1.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.prioritized_share = 1.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(SpaceTime, ThousandRobotsOnTheRoomMapWithinTheDefaultLimitSlow) {
  // Issue 10's goal: 1,000 robots of radius 0.4 on the 64 x 64 room map, solved by the front
  // door (auto) within the default time limit, verified.
  scenes::MapfParams p;
  p.robots = 1000;
  p.min_radius = p.max_radius = 0.4;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kRoom, p);
  ASSERT_EQ(s.robots.size(), 1000u);
  const Outcome o = solve_checked(s, CoordinationMethod::kAuto);
  EXPECT_SOLVED_AND_VERIFIED(o, s.source);
  EXPECT_LT(o.seconds, kDefaultTimeLimit * 1.05);
  ASSERT_TRUE(o.result.space_time);
  EXPECT_TRUE(o.result.space_time->lattice_plan);
}

}  // namespace
}  // namespace cpsm
