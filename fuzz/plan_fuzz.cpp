// Fuzz target: the plan reader and the verifier behind it. Any input is either a plan (which
// the verifier then checks without throwing, and whose written form reads back the same) or a
// PlanFormatError naming the file; anything else is a defect.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>

#include <cstdint>
#include <string>

#include "bytes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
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
