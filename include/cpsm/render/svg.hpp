#pragma once
// Pictures of plans as self-contained SVG text (no fonts or scripts fetched).
#include <cpsm/io/plan_file.hpp>

#include <string>

namespace cpsm {

struct SvgOptions {
  double pixels_per_unit = 3.0;  ///< scale of the map, > 0
  bool show_inflation = true;    ///< outline each obstacle inflated by each robot radius
  std::string title;             ///< drawn above the map when not empty
};

/// The environment (obstacles, their inflation, boundary, bounds), every path with its
/// waypoints, starts and goals (discs to scale), labelled; axes in world units.
std::string render_plan_svg(const PlanFile& plan, const SvgOptions& options = {});

/// The paper's Fig. 2: best path length against m, one line per robot planned by PSO.
/// Empty string when no robot has a PSO sweep.
std::string render_sweep_svg(const PlanFile& plan);

}  // namespace cpsm
