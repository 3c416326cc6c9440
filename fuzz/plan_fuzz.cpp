// Fuzz target: the plan reader and the verifier behind it. Any input is either a plan (which
// the verifier then checks without throwing, and whose written form reads back the same) or a
// PlanFormatError naming the file; anything else is a defect. The input's first bytes also
// misspell one key of a complete plan (a letter changed, dropped, doubled or its case flipped):
// that plan must be refused, naming the misspelt key.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>

#include <cctype>
#include <cstdint>
#include <string>
#include <vector>

#include "bytes.hpp"

namespace {

constexpr const char* kCompletePlan = R"({"format": "cpsm-plan/1", "cpsm_version": "0.1.0", "bounds": [0, 0, 100, 100],
 "boundary": [[0, 0], [100, 0], [100, 100], [0, 100]],
 "obstacles": [{"type": "polygon", "points": [[40, 60], [60, 60], [60, 70]]},
  {"type": "circle", "center": [50, 20], "radius": 5}, {"type": "rectangle", "min": [80, 80], "max": [90, 90]}],
 "robots": [{"name": "a", "radius": 1, "max_speed": 1, "max_accel": null, "start": [10, 10], "goal": [20, 10],
  "path": [[10, 10], [20, 10]], "trajectory": [[0, 10, 10], [10, 20, 10]], "planner": "pso", "status": "feasible",
  "length": 10, "pso": {"best_m": 2, "m": [2], "length": [10]}}],
 "makespan": 10, "schedule": {"kind": "single", "note": "n", "safe_time": 1}, "seed": 3, "collision_free": true})";

/// The byte ranges of the complete plan's keys (inside the quotes).
std::vector<std::pair<std::size_t, std::size_t>> key_ranges(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    const std::size_t end = text.find('"', i + 1);
    if (end + 1 < text.size() && text[end + 1] == ':') out.push_back({i + 1, end - i - 1});
    i = end;
  }
  return out;
}

/// One key of the complete plan spelt wrong, as the bytes choose; refused or a defect.
void misspelt_key_is_refused(cpsm::fuzz::Bytes& bytes) {
  const std::string text = kCompletePlan;
  static const std::vector<std::pair<std::size_t, std::size_t>> keys = key_ranges(text);
  const auto [at, size] = keys[static_cast<std::size_t>(bytes.range(0, static_cast<int>(keys.size()) - 1))];
  std::string key = text.substr(at, size);
  const std::size_t where = static_cast<std::size_t>(bytes.range(0, static_cast<int>(size) - 1));
  switch (bytes.range(0, 3)) {
    case 0: key[where] = static_cast<char>(key[where] == 'z' ? 'y' : 'z'); break;
    case 1: key.erase(where, 1); break;
    case 2: key.insert(where, 1, key[where]); break;
    default: key[where] = static_cast<char>(std::toupper(static_cast<unsigned char>(key[where]))); break;
  }
  if (key.empty() || key == text.substr(at, size) || key == "_") return;
  std::string spoilt = text;
  spoilt.replace(at, size, key);
  try {
    (void)cpsm::plan_from_json(spoilt, "misspelt.json");
  } catch (const cpsm::PlanFormatError& e) {
    if (std::string(e.what()).find(key) == std::string::npos) cpsm::fuzz::defect("a misspelt key refused without its name");
    return;
  }
  cpsm::fuzz::defect("a misspelt key accepted");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cpsm::fuzz::Bytes bytes(data, size);
  misspelt_key_is_refused(bytes);
  const std::string text(reinterpret_cast<const char*>(data), size);
  cpsm::PlanFile plan;
  try {
    plan = cpsm::plan_from_json(text, "fuzz.json");
  } catch (const cpsm::PlanFormatError& e) {
    if (std::string(e.what()).find("fuzz.json") == std::string::npos) cpsm::fuzz::defect("an error without the file");
    return 0;
  }
  const cpsm::VerifyReport report = cpsm::verify_plan(plan);
  if (report.arrival.size() != plan.robots.size()) cpsm::fuzz::defect("a report without every robot");
  // What cpsm writes, it reads back, to the same plan and the same verdict.
  const std::string written = cpsm::plan_to_json(plan);
  const cpsm::PlanFile again = cpsm::plan_from_json(written, "written.json");
  if (cpsm::plan_to_json(again) != written) cpsm::fuzz::defect("the written plan does not read back the same");
  if (cpsm::verify_plan(again).ok() != report.ok()) cpsm::fuzz::defect("the verdict changed on reading back");
  return 0;
}
