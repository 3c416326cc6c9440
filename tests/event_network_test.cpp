// The paper's CPM on every team: where the node diagram cannot give one consistent set of times
// (crossed orders, negative floats, a project time that is not the makespan), the tables are of
// the solved schedule's own event network. Pinned on random teams of 12 (seeds), a mixed open
// team, space-time plans of a room swap and a door swap, and a crossing where one robot waits;
// the paper's own example keeps its node diagram.
#include "scenes.hpp"

#include <cpsm/io/plan_file.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

namespace cpsm {
namespace {

/// The checks the issue states, on one solved team's diagram.
void expect_consistent(const SolveResult& r, const std::string& what) {
  ASSERT_EQ(r.status, SolveStatus::kSolved) << what << ": " << r.message;
  const ProjectDiagram& d = *r.project;
  const double makespan = r.plan->makespan;
  const double eps = 1e-6 * std::max(1.0, makespan);
  EXPECT_NEAR(d.project_time, makespan, eps) << what;
  for (const Activity& a : d.activities) EXPECT_GE(a.total_float, -eps) << what;
  for (const ProjectNode& v : d.nodes) EXPECT_GE(v.lt, v.et - eps) << what << " " << v.name;
  ASSERT_GE(d.critical_path.size(), 2u) << what;
  for (std::size_t v : d.critical_path) EXPECT_NEAR(d.nodes[v].lt, d.nodes[v].et, eps) << what << " " << d.nodes[v].name;
  // The path ends at the last arrival and starts at a start.
  EXPECT_NEAR(d.nodes[d.critical_path.back()].et, makespan, eps) << what;
  EXPECT_EQ(d.nodes[d.critical_path.front()].et, 0.0) << what;
  // No row of zeros: every goal at its robot's arrival (positive for a robot that moves); a
  // node event at 0 only where the schedule passes it at 0 (checked below for events).
  const std::size_t robots = r.plan->robots.size();
  for (std::size_t k = 0; k < robots; ++k) {
    EXPECT_NEAR(d.nodes[robots + k].et, r.plan->robots[k].trajectory.back().t, eps) << what;
    if (r.plan->robots[k].start != r.plan->robots[k].goal) {
      EXPECT_GT(d.nodes[robots + k].et, 0.0) << what;
    }
  }
  // The plan file carries the same, and reads back byte for byte.
  const std::string json = plan_to_json(*r.plan);
  EXPECT_EQ(plan_to_json(plan_from_json(json, what)), json) << what;
  if (d.kind == ProjectKind::kEvents) {
    EXPECT_EQ(r.plan->project->kind, "events");
    EXPECT_EQ(r.plan->project->orders.size(), d.orders.size());
    // Every event is at the time the schedule passes it.
    for (const Activity& a : d.activities) {
      if (d.nodes[a.to].place.empty()) continue;
      EXPECT_NEAR(d.nodes[a.to].et, time_reaching(r.plan->robots[a.robot].trajectory, a.to_s), eps) << what;
    }
  }
}

TEST(EventNetwork, RandomTeamsOfTwelveHaveConsistentTables) {
  int events = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Scenario s = scenes::random_team(seed, 12);
    SolveOptions o = SolveOptions::from(s);
    o.method = CoordinationMethod::kCpsm;
    const SolveResult r = solve(s, o);
    expect_consistent(r, fmt::format("random team seed {}", seed));
    if (r.project && r.project->kind == ProjectKind::kEvents) ++events;
  }
  EXPECT_GT(events, 0) << "no team of the family needed the event network: the test tests nothing";
}

TEST(EventNetwork, MixedTeamsAndTheSpaceTimePlannersPlans) {
  for (const auto& [what, scenario, method] :
       {std::tuple{"random team of 7", scenes::random_team(3, 7), CoordinationMethod::kAuto},
        std::tuple{"open mixed 16", scenes::open_mixed_scene(2, 16), CoordinationMethod::kAuto},
        std::tuple{"rooms swap", scenes::rooms_swap_scene(2), CoordinationMethod::kSpaceTime},
        std::tuple{"door swap", scenes::door_swap_scene(1.0, 0.45), CoordinationMethod::kSpaceTime}}) {
    SolveOptions o = SolveOptions::from(scenario);
    o.method = method;
    o.time_limit = 30;
    expect_consistent(solve(scenario, o), what);
  }
}

TEST(EventNetwork, TheCriticalPathGoesThroughTheRobotItWaitedFor) {
  // Two robots reaching one crossing almost together (b at 48, a at 50, ST 3): one waits for
  // the other, and that wait makes the last arrival, so the critical path runs through both.
  Scenario s;
  s.workspace.bounds = {{0, 0}, {100, 100}};
  s.robots = {scenes::make_robot("a", {0, 50}, {100, 50}, 2.0), scenes::make_robot("b", {50, 2}, {50, 98}, 2.0)};
  s.schedule.safe_time = 3.0;
  SolveOptions o = SolveOptions::from(s);
  o.method = CoordinationMethod::kCpsm;
  const SolveResult r = solve(s, o);
  expect_consistent(r, "crossing");
  const ProjectDiagram& d = *r.project;
  ASSERT_EQ(d.kind, ProjectKind::kEvents) << "the node diagram's project time is a's 100, the makespan more";
  EXPECT_GT(r.plan->makespan, 100.0);
  std::vector<std::size_t> robots_on_path;
  for (std::size_t v : d.critical_path) robots_on_path.push_back(d.nodes[v].robots.front());
  EXPECT_NE(std::find(robots_on_path.begin(), robots_on_path.end(), 0u), robots_on_path.end());
  EXPECT_NE(std::find(robots_on_path.begin(), robots_on_path.end(), 1u), robots_on_path.end());
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(EventNetwork, ThePapersOwnExampleKeepsItsNodeDiagram) {
  const Scenario s = load_scenario(std::string(CPSM_SOURCE_DIR) + "/examples/paper_table1.yaml");
  const SolveResult r = solve(s);
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
  EXPECT_EQ(r.project->kind, ProjectKind::kNodes);
  EXPECT_EQ(r.plan->project->kind, "nodes");
  EXPECT_NEAR(r.project->project_time, 345.77, 0.01);
  std::string path;
  for (std::size_t v : r.project->critical_path) path += (path.empty() ? "" : "-") + r.project->nodes[v].name;
  EXPECT_EQ(path, "S1-B-C-G1");
}

}  // namespace
}  // namespace cpsm
