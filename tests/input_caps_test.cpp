// Every reader caps what it reads before it costs memory or time: counts checked while the YAML
// is parsed (no node tree of a 26 MB scenario), nesting capped, aliases refused.
#include <cpsm/geometry/environment.hpp>
#include <cpsm/scenario/scenario.hpp>
#include <cpsm/solve.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <string>

#include "scenes.hpp"

namespace cpsm {
namespace {

double seconds_to_refuse(const std::string& text, const std::string& field, const std::string& why) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)parse_scenario(text, "big.yaml");
    ADD_FAILURE() << field << ": accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 0) << e.what();
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(InputCaps, ObstacleVerticesAreCountedWhileReading) {
  // 130,000 rectangles (520,000 vertices), as block and as flow YAML; polygons of 40,000 points.
  for (const bool flow : {false, true}) {
    std::string text = "bounds: [0, 0, 1000, 1000]\nobstacles:\n";
    for (int k = 0; k < 130'000; ++k) {
      const double x = k % 300, y = k / 300;
      text += flow ? fmt::format("  - {{rectangle: {{min: [{}, {}], max: [{}, {}]}}}}\n", x, y, x + 0.5, y + 0.5)
                   : fmt::format("  - rectangle:\n      min: [{}, {}]\n      max: [{}, {}]\n", x, y, x + 0.5, y + 0.5);
    }
    text += "robots:\n  - {start: [0.7, 0.7], goal: [0.7, 0.7]}\n";
    const double s = seconds_to_refuse(text, "obstacles", "vertices in all");
    RecordProperty(flow ? "flow_seconds" : "block_seconds", std::to_string(s));
  }
  std::string polygons = "bounds: [0, 0, 1000, 1000]\nobstacles:\n";
  for (int p = 0; p < 13; ++p) {
    polygons += "  - polygon: [";
    for (int k = 0; k < 40'000; ++k) polygons += fmt::format("{}[{}, {}]", k ? ", " : "", p, k);
    polygons += "]\n";
  }
  polygons += "robots: []\n";
  seconds_to_refuse(polygons, "obstacles", "vertices in all");
}

TEST(InputCaps, RobotsAreCountedWhileReading) {
  std::string text = "bounds: [0, 0, 1000, 1000]\nrobots:\n";
  for (int k = 0; k < 100'001; ++k) text += fmt::format("  - {{start: [{}, 1], goal: [{}, 2]}}\n", k % 1000, k % 1000);
  seconds_to_refuse(text, "robots", "at most 100000");
}

TEST(InputCaps, DeepNestingAndAliasesAreRefused) {
  const std::string deep = "bounds: [0, 0, 10, 10]\nrobots: " + std::string(5000, '[') + std::string(5000, ']') + "\n";
  seconds_to_refuse(deep, "", "nested deeper than");
  // A few lines of aliases stand for billions of nodes.
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'k'; ++c) {
    bomb += fmt::format("{}: &{} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n", c, c, fmt::arg("p", std::string(1, c - 1)));
  }
  bomb += "bounds: [0, 0, 10, 10]\nrobots: *k\n";
  seconds_to_refuse(bomb, "", "aliases");
}

/// A saw blade of `teeth` teeth across a 1000 x 1000 map (a polygon of teeth + 2 vertices).
Workspace saw_blade(int teeth) {
  Workspace w;
  w.bounds = {{0, 0}, {1000, 1000}};
  Ring ring;
  for (int k = 0; k < teeth; ++k) ring.push_back({50 + 900.0 * k / (teeth - 1), 500.0 + (k % 2 ? 100 : -100)});
  ring.push_back({950, 300});
  ring.push_back({50, 300});
  w.obstacles.push_back(PolygonShape{ring});
  return w;
}

TEST(InputCaps, BuildingAFreeSpaceStopsWhenAsked) {
  const Workspace w = saw_blade(20'000);
  InflationParams params;
  int asked = 0;
  params.stop = [&] { return ++asked > 3; };  // after a few tiles
  EXPECT_THROW(Environment(w, 1.0, params), InflationStopped);
  EXPECT_GT(asked, 3);
  params.stop = [] { return false; };
  EXPECT_NO_THROW(Environment(w, 1.0, params));
  // Through solve: the limit's share (here the cancel flag) ends the planning phase, nothing
  // else: a timeout naming every robot, no plan.
  Scenario s;
  s.workspace = w;
  s.robots.push_back(scenes::make_robot("a", {10, 10}, {990, 990}, 1.0));
  std::atomic<bool> cancel{true};
  SolveOptions options = SolveOptions::from(s);
  options.cancel = &cancel;
  const SolveResult r = solve(s, options);
  EXPECT_EQ(r.status, SolveStatus::kTimeout) << r.message;
  EXPECT_FALSE(r.plan);
}

}  // namespace
}  // namespace cpsm
