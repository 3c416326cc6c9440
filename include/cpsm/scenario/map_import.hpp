#pragma once
// The maps people already have, as cpsm obstacles: ROS map_server occupancy grids (a YAML file
// beside a PGM or PNG image) and the MovingAI benchmark files of the MAPF community (`.map`
// grids and `.scen` agent lists; Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012;
// Stern et al., SoCS 2019). See docs/FORMATS.md, "Maps".
//
// Occupied cells become axis-aligned rectangles in the map's frame: each a maximal stack of
// identical runs of occupied cells in consecutive rows. The rectangles cover exactly the
// occupied cells (free cells enclosed by occupied ones, the holes, stay free), and touching
// rectangles are one obstacle to every planner and to the verifier. A tolerance t > 0 first
// coarsens the grid into blocks of floor(t / cell) + 1 cells, a block being occupied when any
// of its cells is: obstacles never shrink, and they grow by at most t along each axis.
#include <cpsm/geometry/shapes.hpp>
#include <cpsm/geometry/vec2.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cpsm {

/// What a grid cell holds.
enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

/// An occupancy grid in the map's frame: cell (column, row) spans
/// [column, column + 1] x [row, row + 1] times `resolution`, row 0 at the bottom (the image's
/// last row), then rotated by `yaw` about the origin and moved to `origin`.
struct OccupancyGrid {
  int width = 0;
  int height = 0;
  double resolution = 1.0;  ///< length of a cell's side, in world units (> 0)
  Vec2 origin;              ///< world position of the grid's lower-left corner
  double yaw = 0.0;         ///< rotation of the grid about `origin`, radians
  std::vector<Cell> cells;  ///< width * height, row by row from row 0
  std::vector<std::string> files;  ///< the files it was read from (a ROS map's YAML and image, a .map)

  Cell at(int column, int row) const { return cells[static_cast<std::size_t>(row) * width + column]; }
  /// The world position of a point given in grid units (cells).
  Vec2 to_world(double column, double row) const;
  /// The world position of the centre of cell (column, row).
  Vec2 cell_centre(int column, int row) const { return to_world(column + 0.5, row + 0.5); }
};

/// What becomes of cells that are neither free nor occupied (ROS maps: between the thresholds,
/// or transparent in scale mode).
enum class UnknownCells { kObstacle, kFree };

/// How a map becomes obstacles (a scenario's `map:` entry).
struct MapImportOptions {
  UnknownCells unknown = UnknownCells::kObstacle;
  /// Coarsening, world units, >= 0: obstacles grow by at most this much along each axis.
  double tolerance = 0.0;
  /// MovingAI maps: a cell's side in world units (> 0). ROS maps carry their own resolution.
  double cell_size = 1.0;
};

/// Reads a ROS map_server map: the YAML (image, resolution, origin [x, y, yaw], negate,
/// occupied_thresh, free_thresh, mode trinary|scale|raw) and its image (PGM P2/P5 or PNG),
/// relative to the YAML's directory. Throws ScenarioError naming the file and the field.
OccupancyGrid load_ros_map(const std::string& yaml_path);
/// Reads a MovingAI `.map` (`type`, `height`, `width`, `map`; `@ O T W` blocked, `. G S` free),
/// `cell_size` world units per cell, row 0 of the file at the top of the picture.
OccupancyGrid load_movingai_map(const std::string& path, double cell_size = 1.0);
/// By the file's name: `.map` is MovingAI, `.yaml`/`.yml` ROS map_server.
OccupancyGrid load_map(const std::string& path, double cell_size = 1.0);

/// The grid's occupied cells (and unknown ones unless `unknown` is kFree) as obstacles:
/// rectangles, or polygons where the grid is rotated. See the file comment.
std::vector<Shape> trace_obstacles(const OccupancyGrid& grid, const MapImportOptions& options = {});
/// The grid's outline in the world (counter-clockwise).
Ring grid_outline(const OccupancyGrid& grid);

/// One agent of a MovingAI `.scen` file (cells counted from the map's top-left corner).
struct ScenAgent {
  int bucket = 0;
  std::string map;
  int map_width = 0, map_height = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;
  double optimal_length = 0.0;  ///< octile distance on the grid, in cells
};
/// Reads a `.scen` file ("version 1" and one agent per line). Throws ScenarioError naming the
/// file and the line.
std::vector<ScenAgent> load_movingai_scen(const std::string& path);

/// A scenario from a `.scen` file: its first `agents` agents (0: all) on its map (found beside
/// the `.scen` unless `map_path` names it), each a disc of `radius` (default 0.4 cell) at the
/// centres of its cells, moving one cell per time unit. The map's outline is the boundary.
struct ScenImportOptions {
  std::size_t agents = 0;
  std::optional<double> radius{};
  double cell_size = 1.0;
  std::string map_path{};
};
Scenario scenario_from_scen(const std::string& scen_path, const ScenImportOptions& options = {});

/// The scenario as YAML in the scenario format, for a user to edit: bounds, boundary,
/// obstacles, robots and every setting. parse_scenario of the text gives the same scenario.
std::string scenario_to_yaml(const Scenario& scenario, const std::string& comment = "");

}  // namespace cpsm
