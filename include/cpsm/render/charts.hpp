#pragma once
// Charts of a schedule as self-contained SVG: the paper's project diagram (Fig. 7) and a Gantt
// chart of the plan's timing (moves, waits, node passes, the Step 4 windows and ST).
#include <cpsm/io/plan_file.hpp>
#include <cpsm/schedule/project.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cpsm {

/// Fig. 7: nodes placed by their early time ET (left to right) and by the robots that pass them
/// (one lane per robot), each labelled with its name and ET / LT; one arc per activity with its
/// duration and total float, the critical path drawn heavy; the dummy activities from the start
/// and to the finish dashed. `names`: robot names, in the diagram's robot order.
std::string render_project_svg(const ProjectDiagram& diagram, const std::vector<std::string>& names);

struct ScheduleChartOptions {
  std::optional<double> safe_time;  ///< ST: gaps shorter than it at a node are drawn red
};

/// A Gantt chart: one row per robot over time, moving and waiting stretches of its trajectory,
/// the time it passes each shared node of `diagram`, the paper's Step 4 window for that pass
/// (when the diagram is acyclic), and at each node the gap between consecutive robots.
std::string render_schedule_svg(const PlanFile& plan, const ProjectDiagram& diagram,
                                const ScheduleChartOptions& options = {});

}  // namespace cpsm
