// Black-box tests of the cpsm program: run it, read what it wrote.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_support.hpp"

namespace cpsm {
namespace {

namespace fs = std::filesystem;

using namespace cpsm::testing_support;

const std::string kExample = std::string(CPSM_SOURCE_DIR) + "/examples/paper.yaml";

/// Where two polylines cross: the arc length along the first.
std::vector<double> crossings_along(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  std::vector<double> out;
  double s = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    const Vec2 p = a[i], r = a[i + 1] - a[i];
    for (std::size_t j = 0; j + 1 < b.size(); ++j) {
      const Vec2 q = b[j], u = b[j + 1] - b[j];
      const double den = cross(r, u);
      if (den == 0) continue;
      const double t = cross(q - p, u) / den, v = cross(q - p, r) / den;
      if (t >= 0 && t <= 1 && v >= 0 && v <= 1) out.push_back(s + t * norm(r));
    }
    s += norm(r);
  }
  return out;
}

TEST(Cli, PaperExampleWritesAVerifiedPlanAndPicture) {
  const fs::path plan = temp("paper.json"), svg = temp("paper.svg");
  fs::remove(plan);
  fs::remove(svg);
  const CommandResult r = run(kExample + " --out " + plan.string() + " --svg " + svg.string());
  ASSERT_EQ(r.status, 2) << "solve is a subcommand: without it the call is refused";
  const CommandResult ok = run("solve " + kExample + " --out " + plan.string() + " --svg " + svg.string());
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("r1"), std::string::npos);
  const PlanFile p = load_plan(plan.string());
  ASSERT_EQ(p.robots.size(), 3u);
  EXPECT_EQ(p.format, "cpsm-plan/1");
  EXPECT_TRUE(verify_plan(p).ok());
  const std::string picture = read(svg);
  EXPECT_NE(picture.find("<svg"), std::string::npos);
  EXPECT_NE(picture.find("</svg>"), std::string::npos);
  // Fig. 6's crossings: r1 meets r3 (B) before r2 (C); r2 and r3 meet (A) before their other
  // crossing.
  const auto& r1 = p.robots[0].path;
  const auto& r2 = p.robots[1].path;
  const auto& r3 = p.robots[2].path;
  const auto b = crossings_along(r1, r3), c = crossings_along(r1, r2);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_LT(b[0], c[0]);
  const auto a2 = crossings_along(r2, r3), c2 = crossings_along(r2, r1);
  ASSERT_EQ(a2.size(), 1u);
  EXPECT_LT(a2[0], c2[0]);
  const auto a3 = crossings_along(r3, r2), b3 = crossings_along(r3, r1);
  ASSERT_EQ(a3.size(), 1u);
  EXPECT_LT(a3[0], b3[0]);
  // verify as a command agrees.
  EXPECT_EQ(run("verify " + plan.string()).status, 0);
}

TEST(Cli, SameSeedSameBytesWithOneAndTwoThreads) {
  const fs::path one = temp("one.json"), two = temp("two.json");
  const std::string args = "solve " + kExample + " --planner pso --particles 30 --iterations 60 --m-max 8";
  ASSERT_EQ(run(args + " --threads 1 --out " + one.string()).status, 0);
  ASSERT_EQ(run(args + " --threads 2 --out " + two.string()).status, 0);
  const std::string a = read(one), b = read(two);
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  // And the PSO sweep is in the plan (the data of Fig. 2).
  EXPECT_NE(a.find("\"pso\""), std::string::npos);
  const fs::path other = temp("other.json");
  ASSERT_EQ(run(args + " --seed 99 --out " + other.string()).status, 0);
  EXPECT_NE(read(other), a) << "a different seed should give a different PSO result";
}

TEST(Cli, BadInputExitsTwoAndWritesNothing) {
  const fs::path scenario = temp("bad.yaml"), plan = temp("bad_plan.json");
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nrobots:\n  - {start: [10, 10], goal: [90, .nan]}\n";
  fs::remove(plan);
  const CommandResult r = run("solve " + scenario.string() + " --out " + plan.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.yaml:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("robots[0].goal[1]"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(plan));
  EXPECT_EQ(run("solve /nonexistent.yaml --out " + plan.string()).status, 2);
  EXPECT_FALSE(fs::exists(plan));
  // Options the library refuses (an empty m range; the node model with the space-time method,
  // also when the method comes from the scenario) are bad input too, named, nothing written.
  const std::string paper = std::string(CPSM_SOURCE_DIR) + "/examples/paper.yaml";
  for (const std::string& options : {std::string("--m-min 5 --m-max 2"), std::string("--conflicts nodes --method space-time")}) {
    const CommandResult bad = run("solve " + paper + " --out " + plan.string() + " " + options);
    EXPECT_EQ(bad.status, 2) << options << ": " << bad.output;
    EXPECT_EQ(bad.output.find("internal error"), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(plan));
  }
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nrobots:\n  - {start: [10, 10], goal: [90, 90]}\n"
                             "schedule: {method: space-time}\n";
  const CommandResult nodes = run("solve " + scenario.string() + " --out " + plan.string() + " --conflicts nodes");
  EXPECT_EQ(nodes.status, 2) << nodes.output;
  EXPECT_NE(nodes.output.find("space-time"), std::string::npos) << nodes.output;
  EXPECT_FALSE(fs::exists(plan));
}

TEST(Cli, UnreachableGoalExitsOneAndWritesNothing) {
  const fs::path scenario = temp("walled.yaml"), plan = temp("walled.json");
  // The goal sits in a closed ring of walls.
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nobstacles:\n"
                             "  - rectangle: {min: [60, 60], max: [90, 62]}\n"
                             "  - rectangle: {min: [60, 88], max: [90, 90]}\n"
                             "  - rectangle: {min: [60, 60], max: [62, 90]}\n"
                             "  - rectangle: {min: [88, 60], max: [90, 90]}\n"
                             "robots:\n  - {start: [10, 10], goal: [75, 75]}\n";
  fs::remove(plan);
  const CommandResult r = run("solve " + scenario.string() + " --out " + plan.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("r1"), std::string::npos);
  EXPECT_FALSE(fs::exists(plan));
}

TEST(Cli, VerifyFlagsABadPlan) {
  const fs::path plan = temp("overlap.json");
  std::ofstream(plan) << R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], "obstacles": [],
    "robots": [
      {"name": "a", "radius": 2, "max_speed": 1, "max_accel": null, "start": [0, 50], "goal": [100, 50],
       "trajectory": [[0, 0, 50], [100, 100, 50]]},
      {"name": "b", "radius": 2, "max_speed": 1, "max_accel": null, "start": [50, 0], "goal": [50, 100],
       "trajectory": [[0, 50, 0], [100, 50, 100]]}], "makespan": 100})";
  const CommandResult r = run("verify " + plan.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("a and b overlap"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(Cli, PapersNodeModelSaysWhetherItIsCollisionFree) {
  // Four robots swapping through the centre: the paper's model (ST at nodes only) lets them meet
  // head-on; the plan says so. The default model gives a verified plan.
  const fs::path scenario = temp("swap4.yaml"), nodes = temp("swap4_nodes.json"), cont = temp("swap4.json");
  std::ofstream(scenario) << "bounds: [0, 0, 300, 300]\nrobots:\n"
                             "  - {start: [250, 150], goal: [50, 150], radius: 2.5}\n"
                             "  - {start: [150, 250], goal: [150, 50], radius: 2.5}\n"
                             "  - {start: [50, 150], goal: [250, 150], radius: 2.5}\n"
                             "  - {start: [150, 50], goal: [150, 250], radius: 2.5}\n";
  // Not asked for: refused (exit 1, the collision named, nothing written); asked for: written,
  // marked, exit 0.
  fs::remove(nodes);
  const CommandResult refused = run("solve " + scenario.string() + " --conflicts nodes --no-repair --out " + nodes.string());
  EXPECT_EQ(refused.status, 1) << refused.output;
  EXPECT_NE(refused.output.find("--allow-collisions"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("collide"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(nodes));
  const CommandResult json = run("solve " + scenario.string() + " --conflicts nodes --no-repair --json --out " + nodes.string());
  EXPECT_EQ(json.status, 1);
  EXPECT_NE(json.output.find("\"status\": \"collides\""), std::string::npos) << json.output;
  const CommandResult n = run("solve " + scenario.string() + " --conflicts nodes --no-repair --allow-collisions --out " +
                              nodes.string());
  EXPECT_EQ(n.status, 0) << n.output;
  EXPECT_NE(n.output.find("NOT collision-free"), std::string::npos) << n.output;
  EXPECT_NE(read(nodes).find("\"collision_free\": false"), std::string::npos);
  EXPECT_FALSE(verify_plan(load_plan(nodes.string())).ok());
  const CommandResult c = run("solve " + scenario.string() + " --out " + cont.string());
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_NE(read(cont).find("\"collision_free\": true"), std::string::npos);
  EXPECT_TRUE(verify_plan(load_plan(cont.string())).ok());
  // Without repair the head-on swap has no schedule: exit 1, the robots named, nothing written.
  const fs::path none = temp("swap4_none.json");
  fs::remove(none);
  const CommandResult r = run("solve " + scenario.string() + " --no-repair --out " + none.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("r1 and r3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(none));
}

}  // namespace
}  // namespace cpsm
