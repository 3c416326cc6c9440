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
  /// The picture's width in pixels, in [200, 20000]: the scale follows from it and from the
  /// map's extent (whatever its units), and the text, line and marker sizes from it, so that a
  /// map in metres and the same map in centimetres give the same picture. A tall map is scaled
  /// down so that it is at most 1.25 times as high as wide.
  double width = 1000.0;
  /// Pixels per world unit; 0 (default): chosen from `width`. When set, `width` only sets the
  /// text and line sizes.
  double pixels_per_unit = 0.0;
  /// Each distinct robot radius's inflated obstacles outlined in the colour of the robots of
  /// that radius (up to 8 radii; beyond, only the robots' own discs are drawn).
  bool show_inflation = true;
  std::string title;             ///< drawn above the map when not empty
  std::vector<MapLabel> labels;  ///< nodes to mark and name (like the paper's Fig. 6)
  /// The failure picture: lines of text under the title (why there is no plan), red rings
  /// with labels where it failed (a conflict, a collision: robots, place, time), and the robots
  /// involved drawn with thick paths.
  std::vector<std::string> notes;
  std::vector<MapLabel> failures;
  std::vector<std::string> highlight;
};

/// The environment (obstacles, their inflation, boundary, bounds), every path with its
/// waypoints, starts and goals (discs to scale), labelled; axes in world units.
std::string render_plan_svg(const PlanFile& plan, const SvgOptions& options = {});

/// The paper's Fig. 2: best path length against m, one line per robot planned by PSO.
/// Empty string when no robot has a PSO sweep.
std::string render_sweep_svg(const PlanFile& plan);

}  // namespace cpsm
