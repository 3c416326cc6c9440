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

namespace cpsm {

std::string render_animation_html(const PlanFile& plan, const ProjectDiagram& diagram,
                                  const std::string& title = "");

}  // namespace cpsm
