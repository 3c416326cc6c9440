// Black-box tests of what the cpsm program writes and refuses: every output path checked before
// any work, files never half-written (kill, planted symlink, two writers at once), bad input of
// every kind an exit 2 naming the field, never an "internal error".
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "cli_support.hpp"

namespace cpsm {
namespace {

namespace fs = std::filesystem;
using namespace cpsm::testing_support;

const std::string kExample = std::string(CPSM_SOURCE_DIR) + "/examples/paper_table1.yaml";

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// Every file in a directory, by name.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A scenario with many robots in non-crossing lanes: a plan file of several megabytes, written
/// after a short solve.
std::string lanes_scenario(int robots) {
  std::string s = fmt::format("bounds: [0, 0, 1000, {}]\nrobots:\n", 4 * robots + 10);
  for (int i = 0; i < robots; ++i) {
    s += fmt::format("  - {{start: [5, {}], goal: [995, {}], radius: 1}}\n", 5 + 4 * i, 5 + 4 * i);
  }
  return s;
}

TEST(Outputs, PathsAreCheckedBeforeAnyWork) {
  const fs::path dir = temp("outputs_checked");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "s.yaml";
  fs::copy_file(kExample, scenario);
  const std::string original = read(scenario);
  struct Case {
    const char* name;
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"svg into a missing directory", "--out " + (dir / "p.json").string() + " --svg " + (dir / "nope/p.svg").string(),
       "does not exist"},
      {"out is a directory", "--out " + dir.string(), "is a directory"},
      {"out in a missing directory", "--out " + (dir / "missing/p.json").string(), "does not exist"},
      {"out is the input", "--out " + scenario.string(), "is also an input"},
      {"out is the input by another name", "--out " + (dir / "." / "s.yaml").string(), "is also an input"},
      {"out equals html", "--out " + (dir / "p.json").string() + " --html " + (dir / "p.json").string(),
       "is also the output of --out"},
      {"out is a device", "--out /dev/null", "not a regular file"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run("solve " + scenario.string() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
    EXPECT_EQ(listing(dir), std::vector<std::string>{"s.yaml"}) << c.name << ": something was written";
    EXPECT_EQ(read(scenario), original) << c.name;
  }
  // simulate and render check theirs too.
  ASSERT_EQ(run("solve " + scenario.string() + " -q --out " + (dir / "p.json").string()).status, 0);
  const std::string plan = read(dir / "p.json");
  EXPECT_EQ(run("simulate " + (dir / "p.json").string() + " --out " + (dir / "p.json").string()).status, 2);
  EXPECT_EQ(run("simulate " + (dir / "p.json").string() + " --out " + (dir / "none/x.json").string()).status, 2);
  EXPECT_EQ(read(dir / "p.json"), plan);
  EXPECT_EQ(run("render " + (dir / "p.json").string() + " --prefix p --out-dir " + dir.string()).status, 0);
  EXPECT_TRUE(fs::exists(dir / "p-map.svg"));
  EXPECT_EQ(read(dir / "p.json"), plan);
  // No temporary is left behind by any of it.
  for (const std::string& name : listing(dir)) EXPECT_EQ(name.find(".cpsm-"), std::string::npos) << name;
}

TEST(Outputs, PlantedSymlinksAreNeverFollowed) {
  const fs::path dir = temp("outputs_symlink");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path victim = dir / "victim.txt", out = dir / "plan.json";
  write(victim, "precious\n");
  // Where a naive writer would put its temporary file.
  fs::create_symlink(victim, dir / "plan.json.tmp");
  fs::create_symlink(victim, dir / "plan.json~");
  const CommandResult r = run("solve " + kExample + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read(victim), "precious\n");
  EXPECT_TRUE(fs::is_symlink(dir / "plan.json.tmp"));
  EXPECT_TRUE(verify_plan(load_plan(out.string())).ok());
  // Written files are readable like any other (not the 0600 of a temporary).
  const auto perms = fs::status(out).permissions();
  EXPECT_NE(perms & fs::perms::owner_read, fs::perms::none);
  EXPECT_NE(perms & fs::perms::group_read, fs::perms::none);
}

TEST(Outputs, KilledWhileWritingLeavesTheOldPlanOrTheNewOne) {
  const fs::path dir = temp("outputs_kill");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "lanes.yaml", out = dir / "plan.json";
  write(scenario, lanes_scenario(1500));
  ASSERT_EQ(run("solve " + kExample + " -q --out " + out.string()).status, 0);
  const std::string old_plan = read(out);
  // Time a full run once, then kill runs at times spread over it (SIGKILL: no cleanup at all).
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path reference = dir / "reference.json";
  ASSERT_EQ(run("solve " + scenario.string() + " -q --out " + reference.string()).status, 0);
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string new_plan = read(reference);
  ASSERT_GT(new_plan.size(), 1'000'000u);
  for (int k = 0; k < 12; ++k) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string bin = CPSM_BINARY;
      execl(bin.c_str(), bin.c_str(), "solve", scenario.c_str(), "-q", "--out", out.c_str(), nullptr);
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(full * (0.5 + 0.05 * k)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string now = read(out);
    EXPECT_TRUE(now == old_plan || now == new_plan) << "kill " << k << ": a half-written plan of " << now.size() << " bytes";
    if (now == new_plan) write(out, old_plan);  // start the next one from the old plan again
  }
}

TEST(Outputs, TwoWritersAtOnceLeaveOneCompletePlan) {
  const fs::path dir = temp("outputs_two");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path a = dir / "a.yaml", b = dir / "b.yaml", out = dir / "plan.json";
  write(a, lanes_scenario(300));
  write(b, lanes_scenario(301));
  for (int round = 0; round < 3; ++round) {
    const CommandResult r = run_command(fmt::format("{0} solve {1} -q --out {3} & {0} solve {2} -q --out {3} & wait",
                                                    CPSM_BINARY, a.string(), b.string(), out.string()),
                                        "two_writers.log");
    EXPECT_EQ(r.status, 0) << r.output;
    const PlanFile plan = load_plan(out.string());  // parses: complete
    EXPECT_TRUE(plan.robots.size() == 300 || plan.robots.size() == 301);
    EXPECT_TRUE(verify_plan(plan).ok());
  }
  for (const std::string& name : listing(dir)) EXPECT_EQ(name.find(".cpsm-"), std::string::npos) << name;
}

TEST(Outputs, BadPlanFilesAreExitTwoNeverInternalErrors) {
  const fs::path dir = temp("outputs_bad_plans");
  fs::create_directories(dir);
  // Complete plans but for the one fault each.
  const std::string head = R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], )";
  const std::string fields = R"("max_speed": 1, "max_accel": null, "start": [1, 1], "goal": [1, 1], "trajectory": [[0, 1, 1]]})";
  const std::string robot = R"({"name": "a", "radius": 0, )" + fields;
  struct Case {
    const char* name;
    std::string text, field;
  };
  const std::vector<Case> cases = {
      {"no robots", head + R"("obstacles": [], "robots": []})", "robots"},
      {"1e400", R"({"format": "cpsm-plan/1", "bounds": [0, 0, 1e400, 100], "obstacles": [], "robots": [)" + robot + "]}", "1e400"},
      {"empty boundary", head + R"("boundary": [], "obstacles": [], "robots": [)" + robot + "]}", "boundary"},
      {"empty polygon", head + R"("obstacles": [{"type": "polygon", "points": []}], "robots": [)" + robot + "]}",
       "obstacles[0].points"},
      {"negative radius", head + R"("obstacles": [], "robots": [{"name": "a", "radius": -1, )" + fields + "]}",
       "robots[0].radius"},
      {"huge radius", head + R"("obstacles": [], "robots": [{"name": "a", "radius": 1e100, )" + fields + "]}",
       "robots[0].radius"},
      {"misspelt radius", head + R"("obstacles": [], "robots": [{"name": "a", "Radius": 5, )" + fields + "]}",
       "robots[0].Radius"},
      {"missing radius", head + R"("obstacles": [], "robots": [{"name": "a", )" + fields + "]}", "robots[0].radius"},
      {"invalid UTF-8 name",
       head + "\"obstacles\": [], \"robots\": [{\"name\": \"a\xff\", \"radius\": 0, " + fields + "]}",
       "JSON syntax error"},
      {"a scenario, not a plan", "bounds: [0, 0, 100, 100]\nrobots: []\n", "this is a scenario, not a plan"},
  };
  for (const Case& c : cases) {
    const fs::path file = dir / "plan.json";
    write(file, c.text);
    for (const char* command : {"verify", "simulate", "render"}) {
      const CommandResult r = run(fmt::format("{} {} --quiet", command, file.string()));
      EXPECT_EQ(r.status, 2) << c.name << " (" << command << "): " << r.output;
      EXPECT_NE(r.output.find(c.field), std::string::npos) << c.name << " (" << command << "): " << r.output;
      EXPECT_EQ(r.output.find("internal error"), std::string::npos) << c.name << " (" << command << ")";
    }
  }
}

TEST(Outputs, BadScenariosAreExitTwoNamingTheField) {
  const fs::path dir = temp("outputs_bad_scenarios");
  fs::create_directories(dir);
  const fs::path out = dir / "never.json";
  const std::string b = "bounds: [0, 0, 100, 100]\n";
  struct Case {
    const char* name;
    std::string text, field;
  };
  const std::vector<Case> cases = {
      {"radius 1e100", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 1e100}\n", "robots[0].radius"},
      {"radius 1.8e308", b + "robots:\n  - {start: [10, 10], goal: [90, 90], radius: 1.8e308}\n", "robots[0].radius"},
      {"invalid UTF-8 name", b + "robots:\n  - {name: \"r\xff\", start: [10, 10], goal: [90, 90]}\n", "robots[0].name"},
      {"bounds 1e11", "bounds: [0, 0, 1e11, 200]\nrobots:\n  - {start: [10, 10], goal: [90, 90]}\n", "bounds[2]"},
      {"bounds -1e308", "bounds: [-1e308, 0, 300, 200]\nrobots:\n  - {start: [10, 10], goal: [90, 90]}\n", "bounds[0]"},
      {"quoted number", b + "robots:\n  - {start: [10, \"10\"], goal: [90, 90]}\n", "robots[0].start[1]"},
  };
  for (const Case& c : cases) {
    const fs::path file = dir / "s.yaml";
    write(file, c.text);
    const CommandResult r = run(fmt::format("solve {} --out {}", file.string(), out.string()));
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.field), std::string::npos) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find("s.yaml:"), std::string::npos) << c.name << ": the file and line named: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

TEST(Outputs, LargeBoundsArePlannedExactlyAndVerified) {
  // Bounds far larger than what they hold: the index and tolerances follow the obstacles, so
  // the path keeps its clearance exactly (it once clipped the rectangle by 0.996).
  const fs::path dir = temp("outputs_large_bounds");
  fs::create_directories(dir);
  for (const char* xmax : {"1e9", "5e8", "1e6"}) {
    const fs::path file = dir / "big.yaml", out = dir / "big.json";
    write(file, fmt::format("bounds: [0, 0, {}, 200]\nobstacles:\n  - rectangle: {{min: [100, 50], max: [140, 150]}}\n"
                            "robots:\n  - {{start: [50, 100], goal: [200, 100], radius: 1}}\n",
                            xmax));
    const CommandResult r = run(fmt::format("solve {} -q --out {}", file.string(), out.string()));
    ASSERT_EQ(r.status, 0) << xmax << ": " << r.output;
    const PlanFile plan = load_plan(out.string());
    EXPECT_TRUE(verify_plan(plan).ok()) << xmax;
    // The test's own check: every segment's distance to the rectangle [100,140]x[50,150].
    const auto& path = plan.robots[0].path;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      // The rectangle's distance along a segment is convex: its least value by ternary search.
      auto rect_distance = [](Vec2 p) {
        const double dx = std::max({100 - p.x, 0.0, p.x - 140}), dy = std::max({50 - p.y, 0.0, p.y - 150});
        return std::hypot(dx, dy);
      };
      double lo = 0, hi = 1;
      for (int it = 0; it < 200; ++it) {
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        if (rect_distance(lerp(path[k], path[k + 1], m1)) < rect_distance(lerp(path[k], path[k + 1], m2))) hi = m2;
        else lo = m1;
      }
      EXPECT_GE(rect_distance(lerp(path[k], path[k + 1], lo)), 1 - 1e-7) << xmax << " segment " << k;
    }
    EXPECT_LT(plan.robots[0].length, 191) << xmax;  // the tight way round, not a wide detour
  }
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(Outputs, InputsOverTheSizeLimitAreReadOnlyToTheLimit) {
  // A regular file of 257 MiB (sparse: made at once): cpsm reads 256 MiB of it at most, then
  // refuses it as bad input. (/dev/zero, which never ends, is no regular file: refused unread.)
  const fs::path out = temp("big.json"), big = temp("big-input.yaml");
  {
    std::ofstream f(big, std::ios::binary);
    f.seekp((std::streamoff{257} << 20) - 1);
    f.put('\n');
  }
  for (const std::string& command : {"solve " + big.string() + " --out " + out.string(), "verify " + big.string()}) {
    const auto t0 = std::chrono::steady_clock::now();
    const CommandResult r = run(command);
    EXPECT_EQ(r.status, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("larger than 256 MiB"), std::string::npos) << r.output;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30) << command;
  }
  EXPECT_FALSE(fs::exists(out));
  fs::remove(big);
}

}  // namespace
}  // namespace cpsm
