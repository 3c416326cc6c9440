// The plan reader (docs/FORMATS.md, "Plan"): strict JSON, only the format's keys, every field
// that decides safety present; each refusal names the file, the line and the field.
#include <cpsm/io/plan_file.hpp>
#include <gtest/gtest.h>

#include <cctype>
#include <fmt/format.h>
#include <string>
#include <vector>

namespace cpsm {
namespace {

TEST(PlanReader, IsStrict) {
  const std::string head = R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], "obstacles": [], "robots": [)";
  const std::string fields = R"("max_speed": 1, "max_accel": null, "start": [1, 1], "goal": [1, 1], "trajectory": [[0, 1, 1]]})";
  const std::string robot = R"({"name": "a", "radius": 0, )" + fields;
  EXPECT_NO_THROW(plan_from_json(head + robot + "]}", "ok.json"));
  struct Case {
    const char* name;
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"quoted number", R"({"format": "cpsm-plan/1", "bounds": [0, 0, "100", 100], "obstacles": [], "robots": [)" + robot + "]}",
       "bounds[2]"},
      {"duplicate key", R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], "bounds": [0, 0, 1, 1], "robots": [)" + robot + "]}",
       "bounds: the key appears twice"},
      {"duplicate robots list", head + robot + R"(], "robots": [)" + robot + "]}", "robots: the key appears twice"},
      {"duplicate nested key", head + R"({"name": "a", "radius": 1, "radius": -1, )" + fields + "]}",
       "robots[0].radius: the key appears twice"},
      {"number overflow", R"({"format": "cpsm-plan/1", "bounds": [0, 0, 1e400, 100], "obstacles": [], "robots": [)" + robot + "]}",
       "1e400"},
      {"negative radius", head + R"({"name": "a", "radius": -1, )" + fields + "]}", "robots[0].radius"},
      {"name not a string", head + R"({"name": 5, "radius": 0, )" + fields + "]}", "robots[0].name"},
      {"no robots", R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], "obstacles": [], "robots": []})", "robots: no robots"},
      {"unknown robot in the project", head + robot + R"(], "project": {"passing": [{"robots": ["a", "zz"]}]}})",
       "project.passing[0].robots[1]"},
      {"trailing document", head + robot + "]} {}", "syntax"},
      {"unknown format", R"({"format": "cpsm-plan/9", "bounds": [0, 0, 100, 100], "obstacles": [], "robots": [)" + robot + "]}",
       "format: 'cpsm-plan/9' is not a format"},
      {"a circle with points", R"({"format": "cpsm-plan/1", "bounds": [0, 0, 100, 100], "obstacles": [)"
                               R"({"type": "circle", "center": [5, 5], "radius": 1, "points": []}], "robots": [)" + robot + "]}",
       "obstacles[0].points: unknown key"},
      {"nested too deep", head + robot + R"(], "project": )" + std::string(40, '[') + std::string(40, ']') + "}",
       "nested deeper than"},
  };
  for (const Case& c : cases) {
    try {
      plan_from_json(c.text, "p.json");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const PlanFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("p.json"), std::string::npos) << c.name;
    }
  }
}

/// Every key of a complete plan (one robot with a PSO sweep, a schedule, every obstacle type),
/// spelt wrong in each of the usual ways, is refused naming the misspelt key and its line; every
/// key a safety decision needs, left out, is refused naming it.
TEST(PlanReader, EveryMisspeltOrMissingPlanKeyIsRefusedWithItsLine) {
  const std::string text = R"({
 "format": "cpsm-plan/1",
 "cpsm_version": "0.1.0",
 "bounds": [0, 0, 100, 100],
 "boundary": [[0, 0], [100, 0], [100, 100], [0, 100]],
 "obstacles": [
  {"type": "polygon", "points": [[40, 60], [60, 60], [60, 70]]},
  {"type": "circle", "center": [50, 20], "radius": 5},
  {"type": "rectangle", "min": [80, 80], "max": [90, 90]}
 ],
 "robots": [
  {"name": "a", "radius": 1, "max_speed": 1, "max_accel": null, "start": [10, 10], "goal": [10, 10],
   "path": [[10, 10], [10, 10]], "trajectory": [[0, 10, 10]], "planner": "pso", "status": "feasible",
   "length": 0, "pso": {"best_m": 2, "m": [2], "length": [0]}}
 ],
 "makespan": 0,
 "schedule": {"kind": "single", "note": "n", "safe_time": 1},
 "seed": 3,
 "collision_free": true
})";
  ASSERT_NO_THROW(plan_from_json(text, "p.json"));
  // Every key, with the line it is on.
  std::vector<std::pair<std::string, std::size_t>> keys;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
    if (text[i] != '"') continue;
    const std::size_t end = text.find('"', i + 1);
    if (text.find_first_not_of(' ', end + 1) != std::string::npos && text[text.find_first_not_of(' ', end + 1)] == ':') {
      keys.push_back({text.substr(i + 1, end - i - 1), line});
    }
    i = end;
  }
  ASSERT_GT(keys.size(), 30u);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const auto& [key, on_line] = keys[k];
    std::string upper = key;
    upper[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(upper[0])));
    for (const std::string& wrong : {upper, key + "s", key.substr(0, key.size() - 1), "_" + key}) {
      // Replace the k-th key only.
      std::string spoilt = text;
      std::size_t at = 0;
      for (std::size_t seen = 0;; ++seen) {
        at = spoilt.find('"' + key + "\":", at);
        ASSERT_NE(at, std::string::npos);
        std::size_t before = 0;
        for (std::size_t j = 0; j < k; ++j) before += keys[j].first == key;
        if (seen == before) break;
        ++at;
      }
      spoilt.replace(at + 1, key.size(), wrong);
      try {
        plan_from_json(spoilt, "p.json");
        ADD_FAILURE() << key << " -> " << wrong << ": accepted";
      } catch (const PlanFormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(fmt::format("p.json:{}:", on_line)), std::string::npos) << key << " -> " << wrong << ": " << what;
        EXPECT_NE(what.find(wrong), std::string::npos) << key << " -> " << wrong << ": " << what;
      }
    }
  }
  const std::vector<std::pair<std::string, std::string>> required = {
      {R"( "format": "cpsm-plan/1",)", "format"}, {R"( "bounds": [0, 0, 100, 100],)", "bounds"},
      {R"("name": "a", )", "robots[0].name"},     {R"("radius": 1, )", "robots[0].radius"},
      {R"("max_speed": 1, )", "robots[0].max_speed"}, {R"("max_accel": null, )", "robots[0].max_accel"},
      {R"("start": [10, 10], )", "robots[0].start"}, {R"("goal": [10, 10],)", "robots[0].goal"},
      {R"("trajectory": [[0, 10, 10]], )", "robots[0].trajectory"}, {R"("center": [50, 20], )", "obstacles[1].center"},
  };
  for (const auto& [cut, field] : required) {
    std::string spoilt = text;
    const std::size_t at = spoilt.find(cut);
    ASSERT_NE(at, std::string::npos) << cut;
    spoilt.erase(at, cut.size());
    try {
      plan_from_json(spoilt, "p.json");
      ADD_FAILURE() << field << " left out: accepted";
    } catch (const PlanFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(field + ": missing field"), std::string::npos) << e.what();
    }
  }
  std::string no_obstacles = text;
  no_obstacles.erase(no_obstacles.find(R"( "obstacles": [)"), no_obstacles.find(R"( "robots")") - no_obstacles.find(R"( "obstacles": [)"));
  EXPECT_THROW(plan_from_json(no_obstacles, "p.json"), PlanFormatError);
}

}  // namespace
}  // namespace cpsm
