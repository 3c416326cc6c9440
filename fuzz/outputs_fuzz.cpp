// Fuzz target: everything cpsm does with a plan file someone else wrote, past the reader: the
// project diagram, every picture, the animation and execution under a delay. None of it may
// throw (but simulate's documented std::invalid_argument), crash or trip a sanitizer, and every
// SVG must be one document.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/render/animation.hpp>
#include <cpsm/render/charts.hpp>
#include <cpsm/render/svg.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/sim/simulate.hpp>
#include <cpsm/verify/verify.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "bytes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cpsm;
  PlanFile plan;
  try {
    plan = plan_from_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const PlanFormatError&) {
    return 0;
  }
  const ProjectDiagram project = build_project(plan);
  std::vector<std::string> names;
  for (const PlanRobot& r : plan.robots) names.push_back(r.name);
  for (const std::string& svg : {render_plan_svg(plan), render_sweep_svg(plan), render_project_svg(project, names),
                                 render_schedule_svg(plan, project, {})}) {
    if (!svg.empty() && svg.find("</svg>") == std::string::npos) fuzz::defect("an SVG that does not end");
  }
  if (render_animation_html(plan, project).find("</html>") == std::string::npos) fuzz::defect("a page that does not end");
  SimulateOptions options;
  options.delays.push_back({plan.robots.front().name, 0.25 * plan.makespan, 0.1 * plan.makespan + 1});
  try {
    const SimulationResult sim = simulate(plan, options);
    if (sim.status == SimulationStatus::kCompleted) verify_plan(sim.executed);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
