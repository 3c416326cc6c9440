// Fuzz target: the scenario reader. Any input is either a scenario or a ScenarioError that
// names the file; any other exception, crash, hang or sanitizer report is a defect.
#include <cpsm/scenario/scenario.hpp>

#include <cstdint>
#include <string>

#include "bytes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const cpsm::Scenario s = cpsm::parse_scenario(text, "fuzz.yaml");
    if (s.robots.empty()) cpsm::fuzz::defect("a scenario without robots was accepted");
  } catch (const cpsm::ScenarioError& e) {
    if (std::string(e.what()).find("fuzz.yaml") == std::string::npos) cpsm::fuzz::defect("an error without the file");
  }
  return 0;
}
