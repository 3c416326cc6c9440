// The pictures and the delay simulation as a user runs them: cpsm solve --svg/--html, cpsm render,
// cpsm simulate. Every SVG must be well-formed XML and hold one path per robot.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"

namespace cpsm {
namespace {

namespace fs = std::filesystem;
namespace pt = boost::property_tree;
using namespace cpsm::testing_support;

const std::string kPaper = std::string(CPSM_SOURCE_DIR) + "/examples/paper.yaml";
const std::string kTable1 = std::string(CPSM_SOURCE_DIR) + "/examples/paper_table1.yaml";

/// Parses the SVG as XML (throws on malformed input) and counts elements whose class is `cls`.
int count_class(const std::string& svg, const std::string& cls) {
  std::istringstream in(svg);
  pt::ptree tree;
  pt::read_xml(in, tree);
  int count = 0;
  std::function<void(const pt::ptree&)> walk = [&](const pt::ptree& node) {
    for (const auto& [name, child] : node) {
      if (name == "<xmlattr>") {
        if (child.get<std::string>("class", "") == cls) ++count;
      } else {
        walk(child);
      }
    }
  };
  walk(tree);
  return count;
}

void expect_pictures(const fs::path& map, const fs::path& project, const fs::path& schedule, int robots) {
  ASSERT_TRUE(fs::exists(map)) << map;
  ASSERT_TRUE(fs::exists(project)) << project;
  ASSERT_TRUE(fs::exists(schedule)) << schedule;
  EXPECT_EQ(count_class(read(map), "path"), robots) << map;
  EXPECT_GE(count_class(read(map), "node"), 3) << map;  // A, B, C labelled
  EXPECT_GE(count_class(read(project), "activity"), robots) << project;
  EXPECT_EQ(count_class(read(schedule), "row"), robots) << schedule;
}

TEST(Pictures, SolveWritesMapChartsAndAnimation) {
  const fs::path plan = temp("pic_paper.json"), svg = temp("pic_paper.svg"), html = temp("pic_paper.html");
  for (const char* f : {"pic_paper.svg", "pic_paper-sweep.svg", "pic_paper-project.svg", "pic_paper-schedule.svg"}) {
    fs::remove(temp(f));
  }
  const CommandResult r =
      run("solve " + kPaper + " --out " + plan.string() + " --svg " + svg.string() + " --html " + html.string());
  ASSERT_EQ(r.status, 0) << r.output;
  expect_pictures(svg, temp("pic_paper-project.svg"), temp("pic_paper-schedule.svg"), 3);
  // The default planner is the visibility graph: no PSO sweep, so no Fig. 2 chart.
  EXPECT_FALSE(fs::exists(temp("pic_paper-sweep.svg")));
  const std::string page = read(html);
  EXPECT_NE(page.find("<!DOCTYPE html>"), std::string::npos);
  // Nothing fetched: the only URL in the page is the SVG namespace name.
  for (auto at = page.find("http"); at != std::string::npos; at = page.find("http", at + 1)) {
    EXPECT_EQ(page.compare(at, 26, "http://www.w3.org/2000/svg"), 0) << page.substr(at, 60);
  }
}

TEST(Pictures, SweepChartForPso) {
  const fs::path plan = temp("pic_pso.json"), svg = temp("pic_pso.svg");
  const CommandResult r = run("solve " + kPaper + " --planner pso --particles 20 --iterations 40 --m-max 8 --out " +
                              plan.string() + " --svg " + svg.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string sweep = read(temp("pic_pso-sweep.svg"));
  EXPECT_EQ(count_class(sweep, "sweep"), 3);
}

TEST(Pictures, RenderWritesEveryPictureAndPng) {
  const fs::path plan = temp("pic_t1.json"), dir = temp("render_out");
  fs::remove_all(dir);
  ASSERT_EQ(run("solve " + kTable1 + " --out " + plan.string() + " -q").status, 0);
  const CommandResult r = run("render " + plan.string() + " --png -d " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  expect_pictures(dir / "pic_t1-map.svg", dir / "pic_t1-project.svg", dir / "pic_t1-schedule.svg", 3);
  for (const char* png : {"pic_t1-map.png", "pic_t1-project.png", "pic_t1-schedule.png"}) {
    const std::string bytes = read(dir / png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  EXPECT_TRUE(fs::exists(dir / "pic_t1.html"));
  // ST of the scenario (5) is carried by the plan into the Gantt chart.
  EXPECT_NE(read(dir / "pic_t1-schedule.svg").find("ST = 5"), std::string::npos);
  EXPECT_EQ(run("render " + temp("missing.json").string()).status, 2);
}

TEST(Pictures, CommittedPicturesAreWellFormed) {
  const fs::path docs = fs::path(CPSM_SOURCE_DIR) / "docs" / "pictures";
  expect_pictures(docs / "paper-map.svg", docs / "paper-project.svg", docs / "paper-schedule.svg", 3);
  expect_pictures(docs / "table1-map.svg", docs / "table1-project.svg", docs / "table1-schedule.svg", 3);
}

TEST(Pictures, SimulateWithDelays) {
  const fs::path plan = temp("sim_t1.json"), executed = temp("sim_t1_exec.json");
  fs::remove(executed);
  ASSERT_EQ(run("solve " + kTable1 + " --out " + plan.string() + " -q").status, 0);
  const CommandResult r = run("simulate " + plan.string() + " --delay r2:15@40 --out " + executed.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no collision, no deadlock, every robot arrived"), std::string::npos) << r.output;
  const PlanFile p = load_plan(executed.string());
  EXPECT_EQ(p.schedule, "executed");
  EXPECT_TRUE(verify_plan(p).ok());
  // r2 stops for 15 before its first node (A at about 145), so it arrives 15 late.
  const CommandResult j = run("simulate " + plan.string() + " --delay r2:15@40 --random-delays 3 --seed 7 --json");
  ASSERT_EQ(j.status, 0) << j.output;
  const auto doc = nlohmann::json::parse(j.output);
  EXPECT_EQ(doc["delays"].size(), 4u);
  EXPECT_TRUE(doc["collision_free"].get<bool>());
  EXPECT_FALSE(doc["deadlock"].get<bool>());
  const CommandResult one = run("simulate " + plan.string() + " --delay r2:15@40 --json");
  const auto d1 = nlohmann::json::parse(one.output);
  EXPECT_NEAR(d1["robots"][1]["arrival"].get<double>() - d1["robots"][1]["planned_arrival"].get<double>(), 15.0, 1e-6);
  // Bad delays: exit 2, nothing written.
  fs::remove(executed);
  for (const char* bad : {"r9:15@40", "r2:15", "r2:-3@40"}) {
    const CommandResult b = run("simulate " + plan.string() + " --delay " + bad + " --out " + executed.string());
    EXPECT_EQ(b.status, 2) << bad << ": " << b.output;
    EXPECT_FALSE(fs::exists(executed)) << bad;
  }
}

}  // namespace
}  // namespace cpsm
