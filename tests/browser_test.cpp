// The animation in a real browser: headless Chromium loads the self-contained page, is set to a
// time, takes a screenshot, and the positions it drew are read back from the page and compared
// with the plan's trajectories at that time. Skipped when Chromium is not installed, unless
// CPSM_REQUIRE_BROWSER=1 (as in .ci/run), where its absence is a failure.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/render/animation.hpp>
#include <cpsm/schedule/project.hpp>
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "sampled_check.hpp"
#include "scenes.hpp"

namespace cpsm {
namespace {

namespace fs = std::filesystem;
using namespace cpsm::testing_support;

std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    if (run_command(fmt::format("command -v {}", name), "cpsm_which.log").status == 0) return name;
  }
  return {};
}

std::string browser_flags() {
  return fmt::format("--headless --no-sandbox --disable-gpu --user-data-dir={} --virtual-time-budget=3000",
                     temp("chromium-profile").string());
}

/// Where the plan puts a robot at time t: the plan format's rule, written out independently of
/// the library (the fuzz targets' plain formula).
using fuzz::position;

/// The text of an element as the DOM dump prints it, with the entities undone.
std::string unescape_html(std::string s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '&') {
      for (const auto& [entity, c] : {std::pair{"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}}) {
        const std::string e = entity;
        if (s.compare(i, e.size(), e) == 0) {
          out += c;
          i += e.size() - 1;
          goto next;
        }
      }
    }
    out += s[i];
  next:;
  }
  return out;
}

/// The page's state (window.cpsmAnimation.state() as it wrote it into <pre id="state">) at
/// time `t`, read from headless Chromium's DOM dump; nothing (and a test failure) when the page
/// wrote none.
std::optional<nlohmann::json> player_state(const std::string& browser, const fs::path& html, double t,
                                           const std::string& log) {
  const CommandResult dom = run_command(
      fmt::format("timeout 120 {} {} --dump-dom 'file://{}#t={:.17g}'", browser, browser_flags(), html.string(), t),
      log);
  const std::string open = "<pre id=\"state\">";
  const auto a = dom.output.find(open);
  const auto b = a == std::string::npos ? a : dom.output.find("</pre>", a);
  if (dom.status != 0 || b == std::string::npos) {
    ADD_FAILURE() << "no state from the page (exit " << dom.status << "): " << dom.output.substr(0, 3000);
    return std::nullopt;
  }
  return nlohmann::json::parse(unescape_html(dom.output.substr(a + open.size(), b - a - open.size())));
}

TEST(Browser, AnimationDrawsThePlanAtTheChosenTime) {
  const std::string browser = chromium();
  if (browser.empty()) {
    const char* require = std::getenv("CPSM_REQUIRE_BROWSER");
    if (require && std::string(require) == "1") FAIL() << "Chromium is required (CPSM_REQUIRE_BROWSER=1) but not found";
    GTEST_SKIP() << "Chromium not installed";
  }
  const fs::path plan_file = temp("browser.json"), html = temp("browser.html");
  const CommandResult solved = run("solve " + std::string(CPSM_SOURCE_DIR) + "/examples/paper.yaml --out " +
                                   plan_file.string() + " --html " + html.string() + " -q");
  ASSERT_EQ(solved.status, 0) << solved.output;
  const PlanFile plan = load_plan(plan_file.string());
  for (const double fraction : {0.0, 0.31, 0.62, 1.0}) {
    const double t = fraction * plan.makespan;
    const auto found = player_state(browser, html, t, "cpsm_browser_dom.log");
    ASSERT_TRUE(found);
    const nlohmann::json& state = *found;
    EXPECT_NEAR(state["t"].get<double>(), t, 1e-9);
    ASSERT_EQ(state["robots"].size(), plan.robots.size());
    for (std::size_t r = 0; r < plan.robots.size(); ++r) {
      const Vec2 expected = position(plan.robots[r].trajectory, t);
      EXPECT_EQ(state["robots"][r]["name"], plan.robots[r].name);
      EXPECT_NEAR(state["robots"][r]["x"].get<double>(), expected.x, 1e-6) << plan.robots[r].name << " t=" << t;
      EXPECT_NEAR(state["robots"][r]["y"].get<double>(), expected.y, 1e-6) << plan.robots[r].name << " t=" << t;
    }
  }
  const fs::path shot = temp("browser.png");
  fs::remove(shot);
  const CommandResult screenshot =
      run_command(fmt::format("timeout 120 {} {} --window-size=1100,800 --screenshot={} 'file://{}#t={:.17g}'",
                              browser, browser_flags(), shot.string(), html.string(), 0.5 * plan.makespan),
                  "cpsm_browser_shot.log");
  ASSERT_EQ(screenshot.status, 0) << screenshot.output;
  const std::string png = read(shot);
  ASSERT_GT(png.size(), 10000u) << "screenshot too small to hold the map";
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

}  // namespace
}  // namespace cpsm

namespace cpsm {
namespace {

TEST(Browser, PlayerDrawsEveryRobotWhateverTheNames) {
  const std::string browser = chromium();
  if (browser.empty()) {
    const char* require = std::getenv("CPSM_REQUIRE_BROWSER");
    if (require && std::string(require) == "1") FAIL() << "Chromium is required (CPSM_REQUIRE_BROWSER=1) but not found";
    GTEST_SKIP() << "Chromium not installed";
  }
  // Names that once stopped the player (a comment opener followed by <script> keeps the data
  // element open to the end of the page) or that no reader would take (control characters):
  // built in code, as a library user could.
  const std::vector<std::string> names = {"<!--<script>", "</script>", "a\x01" "b\x1f", "]]>", "&amp;<b>x</b>",
                                          "</SCRIPT><script>alert(1)</script>"};
  const PlanFile plan = scenes::plan_with_names(names, 80);
  const fs::path html = temp("names.html");
  std::ofstream(html) << render_animation_html(plan, build_project(plan), "<!--<script> title");
  const auto found = player_state(browser, html, 40, "cpsm_browser_names.log");
  ASSERT_TRUE(found);
  const nlohmann::json& state = *found;
  ASSERT_EQ(state["robots"].size(), names.size()) << state.dump();
  for (std::size_t r = 0; r < names.size(); ++r) {
    EXPECT_EQ(state["robots"][r]["name"].get<std::string>(), names[r]);
    EXPECT_NEAR(state["robots"][r]["x"].get<double>(), 50, 1e-6) << r;
    EXPECT_NEAR(state["robots"][r]["y"].get<double>(), 10 + 12.0 * r, 1e-6) << r;
  }
}

}  // namespace
}  // namespace cpsm
