#pragma once
// A plan as one self-contained HTML page (no network, no external files) that plays it: discs to
// scale on the map, the paths, the shared nodes lighting up as robots pass them, play/pause,
// speed, a time slider, the current time and the closest pair.
//
// For tests and scripts the page exposes window.cpsmAnimation = {setTime(t), pause(), play(),
// state()}, where state() reads the drawn discs back into world coordinates; opened with
// "#t=T" it pauses at time T and writes state() as JSON into <pre id="state">.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/schedule/project.hpp>

#include <string>
#include <vector>

namespace cpsm {

std::string render_animation_html(const PlanFile& plan, const ProjectDiagram& diagram,
                                  const std::string& title = "");

/// Where solving failed there is nothing to play: one page with the failure picture (`svg`,
/// from render_plan_svg with notes and failures) under the title and the reasons.
std::string render_failure_html(const std::string& svg, const std::string& title, const std::vector<std::string>& notes);

}  // namespace cpsm
