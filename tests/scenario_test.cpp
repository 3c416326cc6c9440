// Every kind of bad input the scenario format lists is refused with the file, the field and the
// line; good input is read as written.
#include <cpsm/scenario/scenario.hpp>
#include <gtest/gtest.h>

#include <string>

namespace cpsm {
namespace {

const char* kGood = R"(bounds: [0, 0, 300, 200]
obstacles:
  - polygon: [[40, 60], [60, 60], [60, 70], [40, 70]]
  - circle: {center: [150, 100], radius: 12}
  - rectangle: {min: [200, 20], max: [230, 60]}
robots:
  - name: r1
    start: [0, 180]
    goal: [280, 20]
    radius: 2.5
    max_speed: 1.0
    max_accel: 0.5
  - start: [20, 120]
    goal: [300, 80]
    path: [[20, 120], [160, 150], [300, 80]]
planner:
  particles: 50
  iterations: 200
  m: [3, 9]
  seed: 7
schedule:
  safe_time: 5
)";

TEST(Scenario, ReadsEveryField) {
  const Scenario s = parse_scenario(kGood, "good.yaml");
  EXPECT_EQ(s.workspace.obstacles.size(), 3u);
  ASSERT_EQ(s.robots.size(), 2u);
  EXPECT_EQ(s.robots[0].name, "r1");
  EXPECT_EQ(s.robots[1].name, "r2");  // default name by position
  EXPECT_DOUBLE_EQ(s.robots[0].radius, 2.5);
  EXPECT_DOUBLE_EQ(*s.robots[0].max_accel, 0.5);
  EXPECT_FALSE(s.robots[1].max_accel);
  EXPECT_DOUBLE_EQ(s.robots[1].max_speed, 1.0);
  ASSERT_TRUE(s.robots[1].path);
  EXPECT_EQ(s.robots[1].path->size(), 3u);
  EXPECT_EQ(s.planner.particles, 50);
  EXPECT_EQ(s.planner.m_min, 3);
  EXPECT_EQ(s.planner.m_max, 9);
  EXPECT_EQ(s.planner.seed, 7u);
  EXPECT_DOUBLE_EQ(*s.schedule.safe_time, 5.0);
}

TEST(Scenario, JsonIsAccepted) {
  const Scenario s = parse_scenario(
      R"({"bounds": [0, 0, 10, 10], "robots": [{"start": [1, 1], "goal": [9, 9]}]})", "s.json");
  EXPECT_EQ(s.robots.size(), 1u);
}

TEST(Scenario, BoundaryGivesDefaultBounds) {
  const Scenario s = parse_scenario(R"(boundary: [[0, 0], [50, 0], [50, 40], [0, 40]]
robots: [{start: [5, 5], goal: [45, 35], radius: 1}]
)", "b.yaml");
  EXPECT_DOUBLE_EQ(s.workspace.bounds.max.x, 50);
  EXPECT_DOUBLE_EQ(s.workspace.bounds.max.y, 40);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string field;  // expected field path ("" for file-level errors)
  int line;           // expected line, 0 = do not check
};

std::string robots_tail = "robots:\n  - {start: [10, 10], goal: [90, 90]}\n";

std::vector<BadCase> bad_cases() {
  const std::string b = "bounds: [0, 0, 100, 100]\n";
  return {
      {"empty file", "", "", 0},
      {"yaml syntax", "bounds: [0, 0, 100\nrobots: [", "", 0},
      {"missing robots", b, "robots", 0},
      {"no robots", b + "robots: []\n", "robots", 2},
      {"missing start", b + "robots:\n  - {goal: [1, 1]}\n", "robots[0].start", 3},
      {"point with one number", b + "robots:\n  - {start: [1], goal: [2, 2]}\n", "robots[0].start", 3},
      {"string for number", b + "robots:\n  - {start: [a, 1], goal: [2, 2]}\n", "robots[0].start[0]", 3},
      {"nan", b + "robots:\n  - {start: [.nan, 1], goal: [2, 2]}\n", "robots[0].start[0]", 3},
      {"infinite", b + "robots:\n  - {start: [1, 1], goal: [.inf, 2]}\n", "robots[0].goal[0]", 3},
      {"inverted bounds", "bounds: [0, 0, -5, 100]\n" + robots_tail, "bounds", 1},
      {"polygon with two points", b + "obstacles:\n  - polygon: [[1, 1], [2, 2]]\n" + robots_tail,
       "obstacles[0].polygon", 3},
      {"self-intersecting polygon",
       b + "obstacles:\n  - polygon: [[20, 20], [40, 40], [40, 20], [20, 40]]\n" + robots_tail,
       "obstacles[0].polygon", 3},
      {"circle radius zero", b + "obstacles:\n  - circle: {center: [50, 50], radius: 0}\n" + robots_tail,
       "obstacles[0].circle.radius", 3},
      {"duplicate names",
       b + "robots:\n  - {name: a, start: [10, 10], goal: [90, 90]}\n  - {name: a, start: [20, 10], goal: [80, 90]}\n",
       "robots[1].name", 4},
      {"negative radius", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: -1}\n",
       "robots[0].radius", 3},
      {"zero speed", b + "robots:\n  - {start: [10, 10], goal: [90, 90], max_speed: 0}\n",
       "robots[0].max_speed", 3},
      {"negative accel", b + "robots:\n  - {start: [10, 10], goal: [90, 90], max_accel: -1}\n",
       "robots[0].max_accel", 3},
      {"start in obstacle",
       b + "obstacles:\n  - rectangle: {min: [5, 5], max: [15, 15]}\n" + robots_tail,
       "robots[0].start", 5},
      {"goal in inflated obstacle",
       b + "obstacles:\n  - circle: {center: [95, 90], radius: 3}\nrobots:\n  - {start: [10, 10], goal: [90, 90], radius: 2.5}\n",
       "robots[0].goal", 5},
      {"centre outside bounds", b + "robots:\n  - {start: [-1, 10], goal: [90, 90]}\n", "robots[0].start", 3},
      {"disc outside boundary",
       "boundary: [[0, 0], [100, 0], [100, 100], [0, 100]]\nrobots:\n  - {start: [1, 50], goal: [50, 50], radius: 2}\n",
       "robots[0].start", 3},
      {"starts overlap",
       b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 2}\n  - {start: [13, 10], goal: [50, 90], radius: 2}\n",
       "robots[1].start", 4},
      {"goals overlap",
       b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 2}\n  - {start: [50, 10], goal: [90, 93], radius: 2}\n",
       "robots[1].goal", 4},
      {"no particles", b + robots_tail + "planner: {particles: 0}\n", "planner.particles", 4},
      {"non-positive iterations", b + robots_tail + "planner: {iterations: 0}\n", "planner.iterations", 4},
      {"empty m range", b + robots_tail + "planner: {m: [5, 2]}\n", "planner.m", 4},
      {"path not at start",
       b + "robots:\n  - {start: [10, 10], goal: [90, 90], path: [[11, 10], [90, 90]]}\n",
       "robots[0].path[0]", 3},
      {"path not at goal",
       b + "robots:\n  - {start: [10, 10], goal: [90, 90], path: [[10, 10], [90, 91]]}\n",
       "robots[0].path[1]", 3},
      {"path through obstacle",
       b + "obstacles:\n  - rectangle: {min: [40, 40], max: [60, 60]}\nrobots:\n  - {start: [10, 10], goal: [90, 90], path: [[10, 10], [90, 90]]}\n",
       "robots[0].path[1]", 5},
      {"unknown field", b + "robots:\n  - {start: [10, 10], goal: [90, 90], max_sped: 2}\n",
       "robots[0].max_sped", 3},
      // A strict reader: strings are not numbers, keys and documents are not repeated.
      {"quoted number", b + "robots:\n  - {start: [10, \"10\"], goal: [90, 90]}\n", "robots[0].start[1]", 3},
      {"single-quoted number", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: '2'}\n",
       "robots[0].radius", 3},
      {"quoted number in JSON", R"({"bounds": [0, 0, "100", 100], "robots": [{"start": [1, 1], "goal": [2, 2]}]})",
       "bounds[2]", 1},
      {"quoted exponent", b + "robots:\n  - {start: [10, 10], goal: [\"9e1\", 90]}\n", "robots[0].goal[0]", 3},
      {"duplicate key", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 1, radius: 2}\n",
       "robots[0].radius", 3},
      {"second robots list", b + robots_tail + "robots:\n  - {start: [20, 20], goal: [80, 80]}\n", "robots", 4},
      {"duplicate key in JSON",
       R"({"bounds": [0, 0, 100, 100], "bounds": [0, 0, 1, 1], "robots": [{"start": [1, 1], "goal": [2, 2]}]})",
       "bounds", 1},
      {"second document", b + robots_tail + "---\n" + b + robots_tail, "", 4},
      // Numbers beyond what doubles resolve for the scene, and names that would break outputs.
      {"huge radius", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 1e100}\n", "robots[0].radius", 3},
      {"radius near overflow", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 1.8e308}\n",
       "robots[0].radius", 3},
      {"bounds 1e11", "bounds: [0, 0, 1e11, 200]\n" + robots_tail, "bounds[2]", 1},
      {"bounds -1e308", "bounds: [-1e308, 0, 300, 200]\n" + robots_tail, "bounds[0]", 1},
      {"scene far from the origin for its size",
       "bounds: [999999990, 999999990, 1000000000, 1000000000]\nrobots:\n"
       "  - {start: [999999995, 999999995], goal: [999999995.5, 999999995]}\n",
       "", 0},
      {"invalid UTF-8 name", b + "robots:\n  - {name: \"a\xff\", start: [10, 10], goal: [90, 90]}\n", "robots[0].name", 3},
      {"raw invalid UTF-8 name", b + "robots:\n  - {name: a\xc3\x28, start: [10, 10], goal: [90, 90]}\n", "robots[0].name", 3},
      {"control character in name", b + "robots:\n  - {name: \"a\\u0007\", start: [10, 10], goal: [90, 90]}\n",
       "robots[0].name", 3},
      {"tiny speed", b + "robots:\n  - {start: [10, 10], goal: [90, 90], max_speed: 1e-300}\n", "robots[0].max_speed", 3},
  };
}

TEST(Scenario, RefusesBadInput) {
  for (const BadCase& c : bad_cases()) {
    try {
      parse_scenario(c.text, "bad.yaml");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), "bad.yaml") << c.name;
      EXPECT_EQ(e.field(), c.field) << c.name << ": " << e.what();
      if (c.line > 0) {
        EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      }
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << c.name;
    }
  }
}

TEST(Scenario, MissingFileNamesIt) {
  try {
    load_scenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/x.yaml");
  }
}

}  // namespace
}  // namespace cpsm
