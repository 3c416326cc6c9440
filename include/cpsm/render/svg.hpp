#pragma once
// Pictures of plans as self-contained SVG text (no fonts or scripts fetched).
#include <cpsm/io/plan_file.hpp>

#include <string>
#include <vector>

namespace cpsm {

/// A named point drawn on the map: a node of the project diagram (the paper's A, B, C).
struct MapLabel {
  std::string name;
  Vec2 at;
};

struct SvgOptions {
  double pixels_per_unit = 3.0;  ///< scale of the map, > 0
  bool show_inflation = true;    ///< outline each obstacle inflated by each robot radius
  std::string title;             ///< drawn above the map when not empty
  std::vector<MapLabel> labels;  ///< nodes to mark and name (like the paper's Fig. 6)
};

/// The environment (obstacles, their inflation, boundary, bounds), every path with its
/// waypoints, starts and goals (discs to scale), labelled; axes in world units.
std::string render_plan_svg(const PlanFile& plan, const SvgOptions& options = {});

/// The paper's Fig. 2: best path length against m, one line per robot planned by PSO.
/// Empty string when no robot has a PSO sweep.
std::string render_sweep_svg(const PlanFile& plan);

}  // namespace cpsm
