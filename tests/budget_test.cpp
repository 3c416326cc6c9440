// The solve's time limit, its shares and the cancel flag; and the pieces made linear for large
// inputs, each pinned against the plain computation it replaced.
#include <cpsm/geometry/limits.hpp>
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/assemble.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <tbb/global_control.h>

#include "cli_support.hpp"
#include "scenes.hpp"

namespace cpsm {
namespace {

using testing_support::run;
using testing_support::scratch_dir;

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const PhaseReport* phase(const SolveResult& r, const std::string& name) {
  for (const PhaseReport& p : r.phases) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

/// The verifier's own judgement of the plan solve returned.
VerifyReport verified(const SolveResult& r) { return verify_plan(r.plan.value()); }

TEST(Budget, ImprovementIsCutBySmallLimitsAndThePlanStillVerifies) {
  // 40 robots in 16 aisles: planned in some 10 ms, CPSM's 120 improvement attempts take some
  // 0.9 s (Release, 2 cores), so 0.3 s cuts them; under ASan the larger limits do.
  const Scenario s = scenes::aisle_scene(1, 16, 40);
  int cut_and_written = 0;
  for (const double limit : {0.3, 1.0, 8.0}) {  // 8 s: room to plan even under ASan
    SolveOptions options;
    options.time_limit = limit;
    options.method = CoordinationMethod::kCpsm;  // CPSM's own improvement (the space-time one: space_time_test)
    SolveResult r;
    const double took = seconds_of([&] { r = solve(s, options); });
    if (r.status == SolveStatus::kTimeout) {
      // A required phase may be cut at the smallest limit on a slow machine; then it says so.
      EXPECT_FALSE(r.cut_phase.empty());
      EXPECT_FALSE(r.message.empty());
      continue;
    }
    ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
    const PhaseReport* improving = phase(r, "improving");
    ASSERT_NE(improving, nullptr);
    // Cut, with attempts left; or (a larger limit) all of them made.
    if (improving->cut) {
      EXPECT_LT(improving->done, improving->total) << "limit " << limit;
      ++cut_and_written;
    } else {
      EXPECT_EQ(improving->done, improving->total) << "limit " << limit;
    }
    EXPECT_LT(took, 1.5 * limit + 2.0) << "the solve overran its limit of " << limit << " s";
    EXPECT_TRUE(verified(r).ok());
  }
  EXPECT_GE(cut_and_written, 1) << "no limit left planning room and cut the improvement";
}

// auto's summary says what it did at every limit: where it says CPSM's plan is within some
// ratio of the lower bounds (each robot alone on its shortest path), it is. Small warehouses
// (grid maps: the space-time probe, won and lost) and random teams (open maps: CPSM's
// improvement first; within 1.01 before it, within 1.1 after it, above 1.1), limits from
// "barely planned" to ample: the claims 1.01 and 1.1 are both checked, 11 times in all.
TEST(Budget, AutoSaysWhatItDidAtEveryLimit) {
  std::vector<Scenario> family;
  for (const std::uint64_t seed : {1, 2}) {
    scenes::MapfParams w{.robots = 20, .seed = seed};
    w.shelf_columns = 6;
    w.shelf_rows = 12;
    family.push_back(scenes::mapf_scene(scenes::MapFamily::kWarehouse, w));
  }
  family.push_back(scenes::random_team(2, 20));
  family.push_back(scenes::random_team(3, 8));
  family.push_back(scenes::random_team(1, 12));
  int claims = 0;
  for (const Scenario& s : family) {
    const auto [lb_makespan, lb_sum] = scenes::lower_bounds(s);
    for (const double limit : {0.15, 0.4, 1.0, 30.0}) {
      SolveOptions options;
      options.time_limit = limit;
      const SolveResult r = solve(s, options);
      if (r.status != SolveStatus::kSolved) {
        EXPECT_FALSE(r.message.empty()) << limit;
        continue;
      }
      EXPECT_TRUE(verified(r).ok()) << limit;
      EXPECT_FALSE(r.method_note.empty()) << limit;
      const std::string claim = "are within ";
      const std::size_t at = r.method_note.find(claim);
      if (at == std::string::npos || r.method != "cpsm") continue;
      const double ratio = std::stod(r.method_note.substr(at + claim.size()));
      ++claims;
      double makespan = 0, sum = 0;
      for (double a : r.schedule.arrival) {
        makespan = std::max(makespan, a);
        sum += a;
      }
      EXPECT_LE(makespan, ratio * lb_makespan * (1 + 1e-9)) << limit << ": " << r.method_note;
      EXPECT_LE(sum, ratio * lb_sum * (1 + 1e-9)) << limit << ": " << r.method_note;
    }
  }
  EXPECT_GE(claims, 6) << "too few summaries claimed anything to check";
}

// CPSM's improvement searches the two robots' detours side by side on two cores, and one after
// the other (the second bounded by the first's cost) on one: the same plan either way, over
// small warehouses whose improvement keeps reroutings, every plan verified.
TEST(Budget, ImprovementGivesTheSameBytesWithOneAndTwoThreads) {
  std::size_t kept = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    scenes::MapfParams params{.robots = 20, .seed = seed};
    params.shelf_columns = 6;
    params.shelf_rows = 12;
    const Scenario s = scenes::mapf_scene(scenes::MapFamily::kWarehouse, params);
    std::string one, two;
    for (const int threads : {1, 2}) {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
      SolveOptions options;
      options.method = CoordinationMethod::kCpsm;
      options.time_limit = 600;  // never reached: the attempts end the improvement
      const SolveResult r = solve(s, options);
      ASSERT_EQ(r.status, SolveStatus::kSolved) << "seed " << seed << ": " << r.message;
      const PhaseReport* improving = phase(r, "improving");
      ASSERT_NE(improving, nullptr);
      EXPECT_FALSE(improving->cut);
      EXPECT_TRUE(verified(r).ok());
      if (threads == 1) {
        for (const Repair& x : r.repairs) kept += x.optional;
      }
      (threads == 1 ? one : two) = plan_to_json(r.plan.value());
    }
    EXPECT_TRUE(one == two) << "seed " << seed << ": the plans differ between 1 and 2 threads";
  }
  EXPECT_GE(kept, 3u) << "the improvement kept too few reroutings to compare anything";
}

TEST(Budget, SlowTheSameSceneFinishesWithinTheDefaultLimit) {
  const Scenario s = scenes::aisle_scene(1, 16, 40);
  SolveOptions options;  // the default limit
  SolveResult r;
  const double took = seconds_of([&] { r = solve(s, options); });
  EXPECT_LT(took, kDefaultTimeLimit);
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
  EXPECT_TRUE(verified(r).ok());
  for (const PhaseReport& p : r.phases) EXPECT_FALSE(p.cut) << p.name;
}

TEST(Budget, BelowTheLimitTheResultDoesNotDependOnIt) {
  // Same seed, limits far apart (never reached): the same plan, byte for byte.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario s = scenes::random_team(seed, 8);
    std::string first;
    for (const double limit : {1e4, std::numeric_limits<double>::infinity()}) {
      SolveOptions options;
      options.time_limit = limit;
      const SolveResult r = solve(s, options);
      if (r.status != SolveStatus::kSolved) {
        EXPECT_NE(r.status, SolveStatus::kTimeout);
        continue;
      }
      for (const PhaseReport& p : r.phases) EXPECT_FALSE(p.cut);
      const std::string json = plan_to_json(r.plan.value());
      if (first.empty()) first = json;
      else EXPECT_EQ(json, first) << "seed " << seed;
    }
  }
}

TEST(Budget, CancelStopsTheSolveAsARequiredPhaseCut) {
  const Scenario s = scenes::random_team(3, 6);
  std::atomic<bool> cancel{true};
  SolveOptions options;
  options.cancel = &cancel;
  const SolveResult r = solve(s, options);
  EXPECT_EQ(r.status, SolveStatus::kTimeout);
  EXPECT_EQ(r.cut_phase, "planning");
  EXPECT_FALSE(r.culprits.empty());
}

TEST(Budget, AutoHandsOverToTheSpaceTimePlannerWhereThePlanningIsCut) {
  // A warehouse with 200 robots at a 1 s limit: the visibility paths need more than their 0.6
  // of it, and CPSM cannot go on without every path; auto then lets the space-time planner plan
  // in the time left instead of stopping there. Where that is too little too, the cut is still
  // the planning phase's, and the message says what the space-time planner found. (Mazes, where
  // the paths took longest, are planned in space and time first: see SpaceTime tests.)
  scenes::MapfParams p;
  p.robots = 200;
  const Scenario s = scenes::mapf_scene(scenes::MapFamily::kWarehouse, p);
  SolveOptions options;
  options.time_limit = 1.0;
  const SolveResult r = solve(s, options);
  const PhaseReport* planning = phase(r, "planning");
  ASSERT_NE(planning, nullptr);
  ASSERT_TRUE(planning->cut) << "the paths fit in the limit: the scene no longer cuts the planning phase";
  // (Where the paths took the whole limit, as under the sanitizers, there is no time left to
  // hand over: the solve stops at the cut as before.)
  const PhaseReport* space_time = phase(r, "space-time");
  if (planning->seconds < 0.95 * options.time_limit) {
    ASSERT_NE(space_time, nullptr) << r.message;
  } else if (space_time == nullptr) {
    EXPECT_EQ(r.status, SolveStatus::kTimeout);
    EXPECT_EQ(r.cut_phase, "planning");
    EXPECT_EQ(r.message.find("took over"), std::string::npos) << r.message;
  }
  if (space_time != nullptr && r.status == SolveStatus::kSolved) {
    EXPECT_NE(r.method_note.find("the space-time planner took over"), std::string::npos) << r.method_note;
    EXPECT_TRUE(r.verification.ok());
    for (const std::string& m : r.trajectory_method) EXPECT_EQ(m, "space-time");
  } else if (space_time != nullptr) {
    EXPECT_EQ(r.status, SolveStatus::kTimeout);
    EXPECT_EQ(r.cut_phase, "planning");
    EXPECT_FALSE(r.culprits.empty());
    EXPECT_NE(r.message.find("the space-time planner took over"), std::string::npos) << r.message;
  }
  // Held to the paper's CPSM, it stops at the cut as before.
  options.method = CoordinationMethod::kCpsm;
  const SolveResult cpsm = solve(s, options);
  EXPECT_EQ(cpsm.status, SolveStatus::kTimeout);
  EXPECT_EQ(cpsm.cut_phase, "planning");
  EXPECT_EQ(phase(cpsm, "space-time"), nullptr);
}

TEST(Budget, OptionsAreValidated) {
  SolveOptions options;
  options.time_limit = 0;
  EXPECT_THROW(solve(scenes::random_team(1, 2), options), std::invalid_argument);
  options.time_limit = -1;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options.time_limit = std::nan("");
  EXPECT_THROW(options.validate(), std::invalid_argument);
}

TEST(Budget, CliCutsARequiredPhaseWithExitOneAndWritesNothing) {
  const auto dir = scratch_dir();
  const auto scenario = dir / "budget-aisles.yaml";
  {
    const Scenario s = scenes::aisle_scene(1, 16, 40);
    std::ofstream out(scenario);
    out << "bounds: [0, 0, " << s.workspace.bounds.max.x << ", " << s.workspace.bounds.max.y << "]\nobstacles:\n";
    for (const Shape& o : s.workspace.obstacles) {
      const auto& r = std::get<RectangleShape>(o);
      out << "  - rectangle: {min: [" << r.min.x << ", " << r.min.y << "], max: [" << r.max.x << ", " << r.max.y << "]}\n";
    }
    out << "robots:\n";
    for (const Robot& r : s.robots) {
      out << "  - {name: " << r.name << ", start: [" << r.start.x << ", " << r.start.y << "], goal: [" << r.goal.x
          << ", " << r.goal.y << "], radius: 1}\n";
    }
  }
  const auto plan = dir / "budget-plan.json";
  std::filesystem::remove(plan);
  // A thousandth of a second: planning (the first phase) cannot finish.
  const auto cut = run("solve " + scenario.string() + " --time-limit 0.001 -o " + plan.string());
  EXPECT_EQ(cut.status, 1) << cut.output;
  EXPECT_NE(cut.output.find("cut the planning phase"), std::string::npos) << cut.output;
  EXPECT_NE(cut.output.find("nothing written"), std::string::npos) << cut.output;
  EXPECT_FALSE(std::filesystem::exists(plan));
  // planner.time_limit in the scenario does the same; --time-limit overrides it.
  const auto with_limit = dir / "budget-limit.yaml";
  {
    std::ifstream in(scenario);
    std::stringstream text;
    text << in.rdbuf() << "planner:\n  time_limit: 0.001\n";
    std::ofstream(with_limit) << text.str();
  }
  const auto from_file = run("solve " + with_limit.string() + " -o " + plan.string());
  EXPECT_EQ(from_file.status, 1) << from_file.output;
  EXPECT_FALSE(std::filesystem::exists(plan));
  // A small limit that planning fits in: the plan is written, the summary says what was cut.
  const auto json = run("solve " + scenario.string() + " --method cpsm --time-limit 0.3 --json -o " + plan.string());
  if (json.status == 0) {
    const auto summary = nlohmann::json::parse(json.output.substr(json.output.find('{')));
    bool cut_improvement = false;
    for (const auto& p : summary["phases"]) cut_improvement |= p["phase"] == "improving" && p["cut"] == true;
    EXPECT_TRUE(cut_improvement) << json.output;
    EXPECT_TRUE(std::filesystem::exists(plan));
    EXPECT_EQ(run("verify " + plan.string()).status, 0);
  } else {
    EXPECT_EQ(json.status, 1) << json.output;  // a slow machine: a required phase was cut, and said so
    EXPECT_NE(json.output.find("time limit"), std::string::npos) << json.output;
  }
  // Out of range.
  EXPECT_EQ(run("solve " + scenario.string() + " --time-limit 0 -o " + plan.string()).status, 2);
  {
    std::ifstream in(scenario);
    std::stringstream text;
    text << in.rdbuf() << "planner:\n  time_limit: -3\n";
    std::ofstream(with_limit) << text.str();
  }
  const auto bad = run("solve " + with_limit.string() + " -o " + plan.string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("planner.time_limit"), std::string::npos) << bad.output;
}

TEST(Linear, ConflictZonesAreThoseOfEachPairAlone) {
  // The broad phase (an R-tree, per robot) finds exactly what checking each pair alone finds.
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scenario s = scenes::random_team(seed, 7);
    SolveOptions options;
    options.repair = false;
    const std::vector<RobotPath> paths = plan_paths(s, options.planner);
    const std::vector<PathGeometry> all = path_geometries(s, paths);
    const ConflictZones zones = find_conflicts(all);
    ConflictZones pairwise;
    for (std::size_t i = 0; i < all.size(); ++i) {
      for (std::size_t j = i + 1; j < all.size(); ++j) {
        for (ConflictZone z : find_conflicts({all[i], all[j]})) {
          z.i = i;
          z.j = j;
          pairwise.push_back(z);
        }
      }
    }
    ASSERT_EQ(zones.size(), pairwise.size()) << "seed " << seed;
    for (std::size_t k = 0; k < zones.size(); ++k) {
      EXPECT_EQ(zones[k].i, pairwise[k].i);
      EXPECT_EQ(zones[k].j, pairwise[k].j);
      EXPECT_DOUBLE_EQ(zones[k].ai, pairwise[k].ai);
      EXPECT_DOUBLE_EQ(zones[k].bj, pairwise[k].bj);
      EXPECT_EQ(zones[k].i_slices().size(), pairwise[k].i_slices().size());
    }
  }
}

TEST(Linear, ModifiedLateTimesInOnePassMatchTheDefinition) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scenario s = scenes::random_team(seed, 6);
    const SolveResult r = solve(s, {});
    if (r.status != SolveStatus::kSolved) continue;
    const ProjectDiagram d = build_project(path_geometries(s, r.paths), motion_limits(s), r.schedule.zones);
    const std::vector<double> mlt = d.modified_late_times();
    ASSERT_EQ(mlt.size(), d.activities.size());
    for (std::size_t k = 0; k < d.activities.size(); ++k) {
      EXPECT_DOUBLE_EQ(mlt[k], d.modified_late_time(d.activities[k].robot, d.activities[k].from)) << seed;
    }
  }
}

TEST(Linear, StartOverlapsAmongThousandsAreFoundFirstPairFirst) {
  // 5,000 robots in a row, touching: accepted; one pushed into its neighbour: that pair named,
  // and of two such pairs the first in robot order.
  Scenario s;
  s.workspace.bounds = {{0, 0}, {10010, 10}};
  for (int i = 0; i < 5000; ++i) {
    s.robots.push_back(scenes::make_robot(fmt::format("r{}", i), {1 + 2.0 * i, 5}, {1 + 2.0 * i, 3}, 1.0));
  }
  EXPECT_NO_THROW(validate(s));
  s.robots[3001].start.x -= 0.5;
  s.robots[4001].start.x -= 0.5;
  try {
    validate(s);
    FAIL() << "overlap not found";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("robots[3001].start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("robots[3000]"), std::string::npos) << e.what();
  }
}

TEST(Linear, DocumentedMaximaAreRefusedUpFrontWithTheFieldNamed) {
  auto message = [](const Scenario& s) {
    try {
      validate(s);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Scenario s;
  s.workspace.bounds = {{0, 0}, {1000, 1000}};
  s.robots.push_back(scenes::make_robot("r1", {1, 1}, {999, 999}, 0.5));
  // One polygon of kMaxPolygonVertices + 1 vertices (a fine star).
  Ring star;
  const std::size_t n = limits::kMaxPolygonVertices + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    const double r = k % 2 ? 100 : 110;
    star.push_back({500 + r * std::cos(a), 500 + r * std::sin(a)});
  }
  s.workspace.obstacles.push_back(PolygonShape{star});
  EXPECT_NE(message(s).find("obstacles[0]"), std::string::npos) << message(s);
  EXPECT_NE(message(s).find("at most 50000"), std::string::npos) << message(s);
  s.workspace.obstacles.clear();
  // kMaxRobots + 1 robots.
  s.workspace.bounds = {{0, 0}, {4.0 * limits::kMaxRobots + 10, 10}};
  s.robots.clear();
  for (std::size_t i = 0; i <= limits::kMaxRobots; ++i) {
    s.robots.push_back(scenes::make_robot(fmt::format("r{}", i), {2.0 + 4.0 * i, 5}, {2.0 + 4.0 * i, 3}, 1.0));
  }
  EXPECT_NE(message(s).find("robots"), std::string::npos);
  EXPECT_NE(message(s).find("at most 100000"), std::string::npos) << message(s);
  s.robots.pop_back();
  EXPECT_EQ(message(s), "");  // exactly the maximum is accepted
}

}  // namespace
}  // namespace cpsm
