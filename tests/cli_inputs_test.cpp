// What a run reads is never replaced, never blocks and is never echoed; a plan that no robot can
// follow is not simulated, drawn or exported (docs/FORMATS.md, "Output files" and "Plan").
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "cli_support.hpp"

namespace cpsm {
namespace {

namespace fs = std::filesystem;
using namespace cpsm::testing_support;

const fs::path kExamples = fs::path(CPSM_SOURCE_DIR) / "examples";

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// Every regular file under `dir` with its contents.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read(e.path());
  }
  return out;
}

/// A copy of the office scenario (scenario, map YAML, image) and of the MovingAI rooms
/// (.scen, .map) in a scratch directory of its own.
fs::path copy_of_the_examples(const std::string& name) {
  const fs::path dir = temp(name);
  fs::remove_all(dir);
  fs::create_directories(dir / "maps");
  for (const char* f : {"office.yaml", "maps/office.yaml", "maps/office.pgm", "maps/rooms-32.scen", "maps/rooms-32.map"}) {
    fs::copy_file(kExamples / f, dir / f);
  }
  return dir;
}

TEST(Outputs, NoOutputFlagReplacesAnyFileTheRunReads) {
  const fs::path dir = copy_of_the_examples("inputs_never_outputs");
  const auto before = contents(dir);
  struct Run {
    std::string command;                 // with {} for the output
    std::vector<std::string> inputs;     // every file it reads
  };
  const std::vector<Run> runs = {
      {"solve {dir}/office.yaml --quiet {flag} {out}", {"office.yaml", "maps/office.yaml", "maps/office.pgm"}},
      {"solve {dir}/maps/rooms-32.scen --agents 4 --quiet {flag} {out}", {"maps/rooms-32.scen", "maps/rooms-32.map"}},
  };
  const std::vector<std::string> flags = {"-o", "--svg", "--html", "--sweep-svg", "--csv", "--mrp"};
  for (const Run& r : runs) {
    for (const std::string& flag : flags) {
      for (const std::string& input : r.inputs) {
        std::string command = r.command;
        const std::string extra = flag == "-o" ? "" : fmt::format(" -o {}/p.json", dir.string());
        command.replace(command.find("{dir}"), 5, dir.string());
        command.replace(command.find("{flag}"), 6, flag);
        command.replace(command.find("{out}"), 5, (dir / input).string() + extra);
        const CommandResult res = run(command);
        EXPECT_EQ(res.status, 2) << command << ": " << res.output;
        EXPECT_NE(res.output.find("is also an input"), std::string::npos) << command << ": " << res.output;
        EXPECT_EQ(contents(dir), before) << command << ": an input was changed or something written";
      }
    }
  }
  // cpsm import: the map's image and a .scen's map are inputs as well.
  for (const auto& [input, out] : {std::pair{"maps/office.yaml", "maps/office.pgm"}, std::pair{"maps/office.yaml", "maps/office.yaml"},
                                   std::pair{"maps/rooms-32.scen", "maps/rooms-32.map"}}) {
    const CommandResult res = run(fmt::format("import {} -o {}", (dir / input).string(), (dir / out).string()));
    EXPECT_EQ(res.status, 2) << input << " -> " << out << ": " << res.output;
    EXPECT_EQ(contents(dir), before) << input << " -> " << out;
  }
}

TEST(Outputs, CsvAndMrpToStandardOutput) {
  const fs::path dir = temp("csv_to_stdout");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = (kExamples / "first.yaml").string();
  const CommandResult csv = run_command(fmt::format("cd {} && {} solve {} -o p.json --csv - 2>/dev/null", dir.string(),
                                                    CPSM_BINARY, scenario));
  ASSERT_EQ(csv.status, 0) << csv.output;
  EXPECT_EQ(csv.output.rfind("time,robot,x,y,heading,speed\n", 0), 0u) << csv.output.substr(0, 200);
  const CommandResult mrp = run_command(fmt::format("cd {} && {} solve {} -o p.json --mrp - 2>/dev/null", dir.string(),
                                                    CPSM_BINARY, scenario));
  ASSERT_EQ(mrp.status, 0) << mrp.output;
  EXPECT_EQ(mrp.output.rfind("statistics:", 0), 0u) << mrp.output.substr(0, 200);
  EXPECT_FALSE(fs::exists(dir / "-"));
  EXPECT_EQ(run(fmt::format("solve {} -o - --csv -", scenario)).status, 2);
}

TEST(Outputs, InputsThatAreNotRegularFilesAreRefusedAtOnce) {
  const fs::path dir = copy_of_the_examples("inputs_not_files");
  ASSERT_EQ(::mkfifo((dir / "fifo.pgm").c_str(), 0600), 0);
  fs::create_symlink(dir / "fifo.pgm", dir / "fifo");
  fs::create_symlink(dir / "fifo.pgm", dir / "fifo.map");
  // The office's image, a .scen's map and the scenario itself as a FIFO nobody writes to.
  std::string map_yaml = read(dir / "maps/office.yaml");
  map_yaml.replace(map_yaml.find("office.pgm"), 10, "../fifo.pgm");
  write(dir / "maps/fifo-map.yaml", map_yaml);
  std::string scenario = read(dir / "office.yaml");
  scenario.replace(scenario.find("map: maps/office.yaml"), 21, "map: maps/fifo-map.yaml");
  write(dir / "fifo-image.yaml", scenario);
  const std::vector<std::string> commands = {
      "solve " + (dir / "fifo").string() + " -o " + (dir / "p.json").string(),
      "solve " + (dir / "fifo-image.yaml").string() + " -o " + (dir / "p.json").string(),
      "solve " + (dir / "maps/rooms-32.scen").string() + " --map " + (dir / "fifo.map").string() + " -o " + (dir / "p.json").string(),
      "import " + (dir / "maps/fifo-map.yaml").string() + " -o " + (dir / "s.yaml").string(),
      "verify " + (dir / "fifo").string(),
      "verify /dev/zero",
      "solve /dev/zero -o " + (dir / "p.json").string(),
      "solve " + dir.string() + " -o " + (dir / "p.json").string(),
      "render " + (dir / "maps").string(),
  };
  for (const std::string& c : commands) {
    // `timeout` turns a block into status 124.
    const CommandResult r = run_command(fmt::format("timeout 20 {} {}", CPSM_BINARY, c));
    EXPECT_EQ(r.status, 2) << c << ": " << r.output;
    EXPECT_TRUE(r.output.find("not a regular file") != std::string::npos ||
                r.output.find("a directory, not a file") != std::string::npos)
        << c << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir / "p.json")) << c;
  }
}

TEST(Outputs, AFileNamedAsAMapIsNeverEchoed) {
  const fs::path dir = temp("map_not_echoed");
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "secret.txt", "password=hunter2 do-not-print\nmore\n");
  const CommandResult r = run("solve " + (kExamples / "maps/rooms-32.scen").string() + " --agents 2 --map " +
                              (dir / "secret.txt").string() + " -o " + (dir / "p.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output.find("hunter2"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("password"), std::string::npos) << r.output;
}

TEST(Outputs, PathsThatCannotBeWrittenAreRefusedBeforeAnyWork) {
  const std::string scenario = (kExamples / "first.yaml").string();
  const std::string long_name = (temp("long") / std::string(300, 'a')).string() + ".json";
  fs::create_directories(temp("long"));
  for (const std::string& out : {std::string("/proc/cpsm-plan.json"), long_name}) {
    const CommandResult r = run(fmt::format("solve {} -o {}", scenario, out));
    EXPECT_EQ(r.status, 2) << out << ": " << r.output;
    EXPECT_EQ(r.output.find("makespan"), std::string::npos) << out << ": planned before refusing: " << r.output;
  }
  const fs::path dir = temp("prefix_escape");
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  ASSERT_EQ(run(fmt::format("solve {} -q -o {}", scenario, (dir / "p.json").string())).status, 0);
  for (const char* prefix : {"../x", "a/b", "..", "/tmp/x"}) {
    const CommandResult r = run(fmt::format("render {} --out-dir {} --prefix {}", (dir / "p.json").string(),
                                            (dir / "out").string(), prefix));
    EXPECT_EQ(r.status, 2) << prefix << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "x-map.svg"));
  EXPECT_TRUE(fs::is_empty(dir / "out"));
}

/// A complete plan of one robot of radius 1 in a 200 x 200 field with these knots.
std::string one_robot_plan(const std::string& name, const std::string& trajectory, const std::string& start,
                           const std::string& goal) {
  return fmt::format(R"({{"name": "{}", "radius": 1, "max_speed": 1, "max_accel": null, "start": {}, "goal": {},
    "trajectory": {}}})",
                     name, start, goal, trajectory);
}

TEST(Outputs, PlansNoRobotCanFollowAreNotSimulatedDrawnOrExported) {
  const fs::path dir = temp("impossible_plans");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string head = R"({"format": "cpsm-plan/1", "bounds": [0, 0, 200, 200], "obstacles": [], "robots": [)";
  struct Case {
    const char* name;
    std::string robots;
    bool impossible;
  };
  const std::vector<Case> cases = {
      {"a 113-unit move in 5e-324 s", one_robot_plan("a", "[[0, 1, 1], [5e-324, 114, 1]]", "[1, 1]", "[114, 1]"), true},
      {"twice the speed", one_robot_plan("a", "[[0, 10, 10], [10, 30, 10]]", "[10, 10]", "[30, 10]"), true},
      {"not at its goal", one_robot_plan("a", "[[0, 10, 10], [20, 30, 10]]", "[10, 10]", "[40, 10]"), true},
      {"two robots through each other",
       one_robot_plan("a", "[[0, 10, 50], [80, 90, 50]]", "[10, 50]", "[90, 50]") + ", " +
           one_robot_plan("b", "[[0, 50, 10], [80, 50, 90]]", "[50, 10]", "[50, 90]"),
       false},
  };
  for (const Case& c : cases) {
    const fs::path plan = dir / "plan.json";
    write(plan, head + c.robots + "]}");
    const CommandResult verified = run("verify " + plan.string());
    EXPECT_EQ(verified.status, 1) << c.name << ": " << verified.output;
    const CommandResult exported = run(fmt::format("export {} --csv {}", plan.string(), (dir / "x.csv").string()));
    EXPECT_EQ(exported.status, 2) << c.name << ": " << exported.output;
    EXPECT_FALSE(fs::exists(dir / "x.csv")) << c.name;
    const CommandResult simulated = run(fmt::format("simulate {} -o {} --quiet", plan.string(), (dir / "x.json").string()));
    const CommandResult rendered = run(fmt::format("render {} --out-dir {} --prefix x", plan.string(), (dir / "out").string()));
    if (c.impossible) {
      EXPECT_EQ(simulated.status, 2) << c.name << ": " << simulated.output;
      EXPECT_NE(simulated.output.find("no robot can follow this plan"), std::string::npos) << c.name << ": " << simulated.output;
      EXPECT_EQ(rendered.status, 2) << c.name << ": " << rendered.output;
      EXPECT_FALSE(fs::exists(dir / "x.json")) << c.name;
      EXPECT_FALSE(fs::exists(dir / "out" / "x-map.svg")) << c.name;
    } else {
      // A colliding plan is drawn (the collision is what one wants to see), with a warning.
      EXPECT_EQ(rendered.status, 0) << c.name << ": " << rendered.output;
      EXPECT_NE(rendered.output.find("not collision-free"), std::string::npos) << c.name << ": " << rendered.output;
    }
    fs::remove_all(dir / "out");
    fs::remove(dir / "x.json");
  }
}

TEST(Outputs, SafeTimeOnTheCommandLineTakesWhatTheScenarioTakes) {
  const std::string scenario = (kExamples / "first.yaml").string();
  for (const char* st : {"1e300", "1e16", "-1", "inf", "nan"}) {
    const CommandResult r = run(fmt::format("solve {} -o {} --safe-time {}", scenario, temp("st.json").string(), st));
    EXPECT_EQ(r.status, 2) << st << ": " << r.output;
    EXPECT_FALSE(fs::exists(temp("st.json"))) << st;
  }
}

}  // namespace
}  // namespace cpsm
