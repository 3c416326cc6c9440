// The paper's Section IV example from Table I's paths (examples/paper_table1.yaml): nodes A, B,
// C, Tables II and III within 1.5 of the paper, the critical path, the makespan, the passing
// orders and ST at every node.
#include <cpsm/plan/assemble.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/schedule/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

namespace cpsm {
namespace {

TEST(PaperExample, TableOnePathsGiveThePapersTables) {
  const Scenario s = load_scenario(std::string(CPSM_SOURCE_DIR) + "/examples/paper_table1.yaml");
  SolveOptions options;
  options.schedule.safe_time = s.schedule.safe_time;
  ASSERT_EQ(*options.schedule.safe_time, 5.0);
  const SolveResult r = solve(s, options);
  ASSERT_EQ(r.status, SolveStatus::kSolved);
  EXPECT_TRUE(r.repairs.empty());
  const ProjectDiagram d = build_project(path_geometries(s, r.paths), motion_limits(s), r.schedule.zones);
  auto node = [&](const std::string& name) -> const ProjectNode& {
    for (const ProjectNode& v : d.nodes) {
      if (v.name == name) return v;
    }
    throw std::runtime_error("no node " + name);
  };
  auto tf = [&](const std::string& from, const std::string& to) {
    for (const Activity& a : d.activities) {
      if (d.nodes[a.from].name == from && d.nodes[a.to].name == to) return a.total_float;
    }
    throw std::runtime_error("no activity " + from + to);
  };
  ASSERT_EQ(d.nodes.size(), 9u);  // S1..S3, G1..G3, A, B, C
  // Which robots meet where: A = (2, 3), B = (1, 3), C = (1, 2).
  EXPECT_EQ(node("A").robots, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(node("B").robots, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(node("C").robots, (std::vector<std::size_t>{0, 1}));
  EXPECT_NEAR(node("B").et, 216.94, 1.5);
  EXPECT_NEAR(node("C").et, 221.78, 1.5);
  EXPECT_NEAR(node("G1").et, 345.78, 1.5);
  EXPECT_NEAR(node("A").et, 150.7, 1.5);
  EXPECT_NEAR(node("A").lt, 191.94, 1.5);
  EXPECT_NEAR(node("S3").lt, 41.24, 1.5);
  EXPECT_NEAR(tf("S2", "A"), 46.14, 1.5);
  EXPECT_NEAR(tf("S3", "A"), 41.24, 1.5);
  EXPECT_NEAR(tf("A", "C"), 42.59, 1.5);
  EXPECT_NEAR(tf("C", "G2"), 15.45, 1.5);
  EXPECT_NEAR(tf("B", "G3"), 27.18, 1.5);
  EXPECT_EQ(d.critical_robot, 0u);
  std::vector<std::string> path;
  for (std::size_t v : d.critical_path) path.push_back(d.nodes[v].name);
  EXPECT_EQ(path, (std::vector<std::string>{"S1", "B", "C", "G1"}));
  EXPECT_FALSE(d.case5_corrected);

  const PlanFile plan = timed_plan(s, r.paths, r.schedule.trajectories, "cpsm", "");
  EXPECT_NEAR(plan.makespan, 345.78, 0.1);
  EXPECT_TRUE(verify_plan(plan).ok());
  // Passing orders: at A robot 2 before 3, at B 3 before 1, at C 2 before 1; ST apart.
  ASSERT_EQ(r.schedule.decisions.size(), 3u);
  for (const PassingDecision& p : r.schedule.decisions) {
    const ConflictZone& z = r.schedule.zones[p.zone];
    const std::pair<std::size_t, std::size_t> pair{z.i, z.j};
    if (pair == std::pair<std::size_t, std::size_t>{1, 2}) {
      EXPECT_EQ(p.first, 1u);
    } else if (pair == std::pair<std::size_t, std::size_t>{0, 2}) {
      EXPECT_EQ(p.first, 2u);
    } else {
      EXPECT_EQ(p.first, 1u);
    }
    EXPECT_GE(p.second_time - p.first_time, 5.0 - 1e-9);
  }
}

TEST(PaperExample, ModifiedFloatOfCaseOne) {
  // Case 1: ET(B) = 4, TF(B, C) = 0; the robot arranged to pass B before 2 has MTF(B, C) = 2.
  ProjectDiagram d;
  d.nodes = {{"S1", {}, {0}}, {"S2", {}, {1}}, {"G1", {}, {0}}, {"G2", {}, {1}}, {"A", {}, {0}}, {"B", {}, {1}},
             {"C", {}, {0, 1}}};
  d.activities = {{0, 0, 4, 4.0}, {0, 4, 6, 2.0}, {0, 6, 2, 1.0}, {1, 1, 5, 4.0}, {1, 5, 6, 2.0}, {1, 6, 3, 1.0}};
  compute_times(d, 2);
  EXPECT_DOUBLE_EQ(d.nodes[4].et, 4);
  EXPECT_DOUBLE_EQ(d.nodes[5].lt, 4);
  EXPECT_DOUBLE_EQ(d.nodes[6].et, 6);
  EXPECT_DOUBLE_EQ(d.activities[4].total_float, 0);
  EXPECT_DOUBLE_EQ(d.modified_float(d.activities[4], 2.0), 2.0);
}

TEST(PaperExample, CaseFiveCorrection) {
  // Case 5: S1-A takes 3, A-G1 1 (robot 1, 4 in all); S2-A 2, A-G2 5 (robot 2, 7 in all).
  // CPM's longest path S1-A-G2 (8) mixes robots; the correction gives ET(A) = LT(A) = 2,
  // ET(G2) = 7 and ET(G1) = 3.
  ProjectDiagram d;
  d.nodes = {{"S1", {}, {0}}, {"S2", {}, {1}}, {"G1", {}, {0}}, {"G2", {}, {1}}, {"A", {}, {0, 1}}};
  d.activities = {{0, 0, 4, 3.0}, {0, 4, 2, 1.0}, {1, 1, 4, 2.0}, {1, 4, 3, 5.0}};
  compute_times(d, 2);
  EXPECT_TRUE(d.case5_corrected);
  EXPECT_EQ(d.critical_robot, 1u);
  EXPECT_DOUBLE_EQ(d.nodes[4].et, 2);
  EXPECT_DOUBLE_EQ(d.nodes[4].lt, 2);
  EXPECT_DOUBLE_EQ(d.nodes[3].et, 7);
  EXPECT_DOUBLE_EQ(d.nodes[2].et, 3);
  EXPECT_DOUBLE_EQ(d.project_time, 7);
}

}  // namespace
}  // namespace cpsm
