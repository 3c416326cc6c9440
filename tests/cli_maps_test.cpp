// Black-box runs of `cpsm import`, `cpsm export`, `cpsm help`, `-o -`, the complete `--json`,
// and the messages for a file given where the other kind belongs.
#include "cli_support.hpp"

#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace cpsm {
namespace {

using testing_support::CommandResult;
using testing_support::read;
using testing_support::run;
using testing_support::run_command;
using testing_support::temp;
namespace fs = std::filesystem;

/// A ROS map: a 4 x 3 m room at 0.1 m (the wall one cell thick), a block in the middle; origin
/// (2, -1), saved as plain PGM.
void write_ros_room(const fs::path& dir) {
  std::ofstream pgm(dir / "room.pgm");
  pgm << "P2\n40 30\n255\n";
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 40; ++x) {
      const bool wall = x == 0 || y == 0 || x == 39 || y == 29 || (x >= 18 && x < 22 && y >= 12 && y < 18);
      pgm << (wall ? 0 : 254) << (x == 39 ? "\n" : " ");
    }
  }
  std::ofstream(dir / "room.yaml") << "image: room.pgm\nresolution: 0.1\norigin: [2.0, -1.0, 0.0]\nnegate: 0\n"
                                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
}

void write_movingai(const fs::path& dir) {
  std::ofstream(dir / "grid.map") << "type octile\nheight 5\nwidth 7\nmap\n"
                                     ".......\n"
                                     ".@@.@@.\n"
                                     ".......\n"
                                     ".@@.@@.\n"
                                     ".......\n";
  std::ofstream(dir / "grid.scen") << "version 1\n"
                                      "0\tgrid.map\t7\t5\t0\t0\t6\t4\t7.65685425\n"
                                      "0\tgrid.map\t7\t5\t6\t4\t0\t0\t7.65685425\n"
                                      "0\tgrid.map\t7\t5\t0\t4\t6\t0\t7.65685425\n"
                                      "0\tgrid.map\t7\t5\t6\t0\t0\t4\t7.65685425\n";
}

/// Two robots that must pass each other inside a corridor too narrow for two, both starting in it.
void write_narrow_corridor(const fs::path& path) {
  std::ofstream(path) << "bounds: [0, 0, 100, 10]\nobstacles:\n"
                             "  - rectangle: {min: [0, 0], max: [100, 3]}\n"
                             "  - rectangle: {min: [0, 7], max: [100, 10]}\n"
                             "robots:\n"
                             "  - {name: a, start: [20, 5], goal: [80, 5], radius: 1.5}\n"
                             "  - {name: b, start: [80, 5], goal: [20, 5], radius: 1.5}\n"
                             "planner: {time_limit: 10}\n";
}

TEST(Cli, ImportARosMapAddRobotsAndSolve) {
  const fs::path dir = temp("ros_import");
  fs::create_directories(dir);
  write_ros_room(dir);
  const fs::path scenario = dir / "scenario.yaml";
  const CommandResult imp = run("import " + (dir / "room.yaml").string() + " -o " + scenario.string());
  ASSERT_EQ(imp.status, 0) << imp.output;
  EXPECT_NE(imp.output.find("add the robots"), std::string::npos) << imp.output;
  std::string text = read(scenario);
  EXPECT_NE(text.find("boundary: [[2, -1], [6, -1], [6, 2], [2, 2]]"), std::string::npos) << text;
  EXPECT_NE(text.find("rectangle"), std::string::npos);
  // Without robots the scenario says what is missing.
  const CommandResult empty = run("solve " + scenario.string() + " -o " + (dir / "p.json").string());
  EXPECT_EQ(empty.status, 2);
  EXPECT_NE(empty.output.find("robots"), std::string::npos) << empty.output;
  const std::string robots =
      "robots:\n  - {name: a, start: [2.5, -0.5], goal: [5.5, 1.5], radius: 0.2}\n"
      "  - {name: b, start: [5.5, 1.5], goal: [2.5, -0.5], radius: 0.2}\n";
  text.replace(text.find("robots: []"), text.find('\n', text.find("robots: []")) - text.find("robots: []") + 1, robots);
  std::ofstream(scenario) << text;
  const fs::path plan = dir / "plan.json";
  const CommandResult solved = run("solve " + scenario.string() + " -o " + plan.string());
  ASSERT_EQ(solved.status, 0) << solved.output;
  EXPECT_TRUE(verify_plan(load_plan(plan.string())).ok());
  // The same map by reference: `map:` in a scenario, relative to the scenario's directory.
  std::ofstream(dir / "by_reference.yaml") << "map: {file: room.yaml, unknown: obstacle, tolerance: 0}\n" << robots;
  const CommandResult ref = run("solve " + (dir / "by_reference.yaml").string() + " -o " + (dir / "ref.json").string());
  ASSERT_EQ(ref.status, 0) << ref.output;
  // Import to standard output; bad map input exits 2 naming the file and the field.
  const CommandResult out = run("import " + (dir / "room.yaml").string() + " -o -");
  ASSERT_EQ(out.status, 0);
  EXPECT_EQ(out.output.rfind("# cpsm import", 0), 0u) << out.output.substr(0, 200);
  std::ofstream(dir / "broken.yaml") << "image: room.pgm\nresolution: -1\norigin: [0, 0, 0]\n";
  const CommandResult bad = run("import " + (dir / "broken.yaml").string() + " -o " + (dir / "x.yaml").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("broken.yaml"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("resolution"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "x.yaml"));
}

TEST(Cli, SolveAMovingAiScenAndWriteThePlanToStandardOutput) {
  const fs::path dir = temp("movingai");
  fs::create_directories(dir);
  write_movingai(dir);
  const CommandResult r = run("solve " + (dir / "grid.scen").string() + " --agents 3 --radius 0.3 -o - --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const PlanFile plan = plan_from_json(r.output, "stdout");
  EXPECT_EQ(plan.robots.size(), 3u);
  EXPECT_EQ(plan.robots[0].name, "a0");
  EXPECT_DOUBLE_EQ(plan.robots[0].radius, 0.3);
  EXPECT_TRUE(verify_plan(plan).ok());
  // With the summary: it goes to standard error, the plan alone to standard output.
  const CommandResult split = run_command("(" + std::string(CPSM_BINARY) + " solve " + (dir / "grid.scen").string() +
                                          " -o - 2>/dev/null)");
  ASSERT_EQ(split.status, 0);
  EXPECT_EQ(plan_from_json(split.output, "stdout").robots.size(), 4u);
  // import of the .scen writes its robots; --agents beyond the file is refused.
  const CommandResult imp = run("import " + (dir / "grid.scen").string() + " --agents 2 -o " + (dir / "s.yaml").string());
  ASSERT_EQ(imp.status, 0) << imp.output;
  EXPECT_NE(read(dir / "s.yaml").find("name: \"a1\""), std::string::npos);
  const CommandResult many = run("solve " + (dir / "grid.scen").string() + " --agents 9 -o " + (dir / "p.json").string());
  EXPECT_EQ(many.status, 2);
  EXPECT_NE(many.output.find("agents"), std::string::npos) << many.output;
  const CommandResult map = run("solve " + (dir / "grid.map").string() + " -o " + (dir / "p.json").string());
  EXPECT_EQ(map.status, 2);
  EXPECT_NE(map.output.find(".scen"), std::string::npos) << map.output;
}

TEST(Cli, ExportCsvAndLibMultiRobotPlanningYaml) {
  const fs::path dir = temp("export");
  fs::create_directories(dir);
  write_movingai(dir);
  const fs::path plan = dir / "plan.json", csv = dir / "plan.csv", mrp = dir / "plan_mrp.yaml";
  const CommandResult r = run("solve " + (dir / "grid.scen").string() + " -o " + plan.string() + " --csv " +
                              csv.string() + " --csv-step 0.5 --mrp " + mrp.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string c = read(csv);
  EXPECT_EQ(c.rfind("time,robot,x,y,heading,speed\n0,a0,", 0), 0u) << c.substr(0, 100);
  EXPECT_NE(read(mrp).find("schedule:\n  \"a0\":\n    - x: 0.5\n      y: 4.5\n      t: 0\n"), std::string::npos)
      << read(mrp).substr(0, 300);
  // The same from the plan file, and to standard output.
  const CommandResult e = run("export " + plan.string() + " --csv - --step 0.5");
  ASSERT_EQ(e.status, 0);
  EXPECT_EQ(e.output, c);
  const CommandResult nothing = run("export " + plan.string());
  EXPECT_EQ(nothing.status, 2);
  EXPECT_NE(nothing.output.find("--csv"), std::string::npos);
}

TEST(Cli, HelpVersionAndDefaultsExplainThemselves) {
  const CommandResult help = run("help");
  EXPECT_EQ(help.status, 0);
  for (const char* command : {"solve", "verify", "simulate", "render", "import", "export"}) {
    EXPECT_NE(help.output.find(command), std::string::npos) << command;
  }
  const CommandResult solve_help = run("help solve");
  EXPECT_EQ(solve_help.status, 0);
  EXPECT_NE(solve_help.output.find("--allow-collisions"), std::string::npos);
  EXPECT_NE(solve_help.output.find("else 100"), std::string::npos) << solve_help.output;  // particles
  EXPECT_NE(solve_help.output.find("=continuous"), std::string::npos);
  EXPECT_NE(run("simulate --help").output.find("=0.2"), std::string::npos);  // --max-delay
  EXPECT_EQ(run("help nosuch").status, 2);
  const CommandResult version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.output.rfind("cpsm ", 0), 0u) << version.output;
  const CommandResult bare = run("");
  EXPECT_EQ(bare.status, 2);
  EXPECT_NE(bare.output.find("Subcommands"), std::string::npos) << bare.output;
}

TEST(Cli, AScenarioWhereAPlanBelongsAndAPlanWhereAScenarioBelongs) {
  const fs::path scenario = temp("kind.yaml"), plan = temp("kind.json");
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nrobots:\n  - {start: [10, 10], goal: [90, 90], radius: 1}\n"
                             "  - {start: [90, 10], goal: [10, 90], radius: 1}\n";
  ASSERT_EQ(run("solve " + scenario.string() + " -o " + plan.string() + " -q").status, 0);
  for (const char* command : {"verify", "simulate", "render", "export"}) {
    const std::string extra = std::string(command) == "export" ? " --csv " + temp("k.csv").string() : "";
    const CommandResult r = run(std::string(command) + " " + scenario.string() + extra);
    EXPECT_EQ(r.status, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("this is a scenario, not a plan"), std::string::npos) << command << ": " << r.output;
  }
  // A JSON scenario too.
  const fs::path json_scenario = temp("kind_scenario.json");
  std::ofstream(json_scenario) << R"({"bounds": [0, 0, 10, 10], "robots": [{"start": [1, 1], "goal": [9, 9]}]})";
  EXPECT_NE(run("verify " + json_scenario.string()).output.find("this is a scenario, not a plan"), std::string::npos);
  const CommandResult r = run("solve " + plan.string() + " -o " + temp("kind2.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("this is a plan file, not a scenario"), std::string::npos) << r.output;
}

TEST(Cli, JsonSummaryIsCompleteOnSuccessAndOnFailure) {
  const fs::path scenario = temp("json_summary.yaml"), plan = temp("json_summary.json");
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nrobots:\n"
                             "  - {name: a, start: [10, 50], goal: [90, 50], radius: 2}\n"
                             "  - {name: b, start: [50, 10], goal: [50, 90], radius: 2}\n";
  const CommandResult ok = run("solve " + scenario.string() + " -o " + plan.string() + " --json");
  ASSERT_EQ(ok.status, 0) << ok.output;
  const nlohmann::json j = nlohmann::json::parse(ok.output);
  EXPECT_EQ(j["status"], "solved");
  for (const char* key : {"makespan", "sum_of_arrival_times", "total_waiting", "conflict_zones", "collision_free"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const auto& robot : j["robots"]) {
    for (const char* key : {"arrival", "waiting", "alone", "length", "trajectory"}) EXPECT_TRUE(robot.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(j["sum_of_arrival_times"].get<double>(),
                   j["robots"][0]["arrival"].get<double>() + j["robots"][1]["arrival"].get<double>());
  // A head-on swap in a corridor too narrow for two, both starting inside it: refused, with the
  // status, the robots and the place.
  write_narrow_corridor(scenario);
  const CommandResult bad = run("solve " + scenario.string() + " -o " + temp("json_none.json").string() + " --json");
  EXPECT_EQ(bad.status, 1) << bad.output;
  const auto start = bad.output.find('{');
  ASSERT_NE(start, std::string::npos) << bad.output;
  const nlohmann::json f = nlohmann::json::parse(bad.output.substr(start, bad.output.rfind('}') - start + 1));
  EXPECT_NE(f["status"], "solved");
  EXPECT_TRUE(f.contains("message"));
  EXPECT_EQ(f["culprits"].size(), 2u) << f.dump();
  // No plan: no robot's trajectory is said to come from any method.
  for (const auto& robot : f["robots"]) EXPECT_FALSE(robot.contains("trajectory")) << robot.dump();
  EXPECT_FALSE(fs::exists(temp("json_none.json")));
}

TEST(Cli, SimulateSaysWhenADelayHadNoEffect) {
  const fs::path scenario = temp("late_delay.yaml"), plan = temp("late_delay.json");
  std::ofstream(scenario) << "bounds: [0, 0, 100, 100]\nrobots:\n"
                             "  - {name: a, start: [10, 50], goal: [90, 50], radius: 2}\n"
                             "  - {name: b, start: [50, 10], goal: [50, 30], radius: 2}\n";
  ASSERT_EQ(run("solve " + scenario.string() + " -o " + plan.string() + " -q").status, 0);
  const CommandResult r = run("simulate " + plan.string() + " --delay b:5@70");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no effect"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("none of the 1 delay(s) had an effect"), std::string::npos) << r.output;
  const CommandResult j = run("simulate " + plan.string() + " --delay b:5@70 --delay a:5@10 --json");
  EXPECT_EQ(nlohmann::json::parse(j.output)["effective_delays"], 1);
  // The executed plan to standard output.
  const CommandResult out =
      run_command("(" + std::string(CPSM_BINARY) + " simulate " + plan.string() + " --delay a:5@10 -o - 2>/dev/null)");
  EXPECT_TRUE(verify_plan(plan_from_json(out.output, "stdout")).ok());
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(Cli, AFailureIsDrawnAndNothingElseIsWritten) {
  // Two robots that must pass each other inside a corridor too narrow for two.
  const fs::path dir = temp("failure_picture");
  fs::create_directories(dir);
  const fs::path scenario = dir / "corridor.yaml";
  write_narrow_corridor(scenario);
  const CommandResult r = run("solve " + scenario.string() + " -o " + (dir / "plan.json").string() + " --svg " +
                              (dir / "why.svg").string() + " --html " + (dir / "why.html").string() +
                              " --png --width 800");
  EXPECT_EQ(r.status, 1) << r.output;  // the exit status of a refusal, unchanged
  EXPECT_FALSE(fs::exists(dir / "plan.json"));
  EXPECT_FALSE(fs::exists(dir / "why-schedule.svg"));  // no schedule, no Gantt chart
  const std::string svg = read(dir / "why.svg");
  EXPECT_NE(svg.find("width=\"800\""), std::string::npos);
  EXPECT_NE(svg.find("<g id=\"notes\""), std::string::npos);
  EXPECT_NE(svg.find("no plan (no schedule)"), std::string::npos);
  EXPECT_NE(svg.find("class=\"robot involved\" data-robot=\"a\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"robot involved\" data-robot=\"b\""), std::string::npos);
  EXPECT_NE(svg.find("<g class=\"failure\"><circle cx"), std::string::npos);
  EXPECT_NE(svg.find(">a / b</text>"), std::string::npos);
  EXPECT_GT(fs::file_size(dir / "why.png"), 1000u);
  const std::string html = read(dir / "why.html");
  EXPECT_NE(html.find("no plan"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(r.output.find("drew the failure in"), std::string::npos);

  // The node model's refused plan: its collisions are drawn (robots and time), nothing else.
  const fs::path swap = dir / "swap.yaml";
  std::ofstream(swap) << "bounds: [0, 0, 300, 300]\nrobots:\n"
                         "  - {start: [250, 150], goal: [50, 150], radius: 2.5}\n"
                         "  - {start: [150, 250], goal: [150, 50], radius: 2.5}\n"
                         "  - {start: [50, 150], goal: [250, 150], radius: 2.5}\n"
                         "  - {start: [150, 50], goal: [150, 250], radius: 2.5}\n";
  const CommandResult n = run("solve " + swap.string() + " --conflicts nodes --no-repair -o " +
                              (dir / "nodes.json").string() + " --svg " + (dir / "nodes.svg").string());
  EXPECT_EQ(n.status, 1) << n.output;
  EXPECT_FALSE(fs::exists(dir / "nodes.json"));
  const std::string nsvg = read(dir / "nodes.svg");
  EXPECT_NE(nsvg.find("no plan (collides)"), std::string::npos);
  EXPECT_NE(nsvg.find("t=100.00</text>"), std::string::npos) << nsvg.substr(0, 2000);
}

}  // namespace
}  // namespace cpsm
