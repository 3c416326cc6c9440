// cpsm import: a ROS map_server map, a MovingAI map or a MovingAI .scen as a scenario file that a
// user can edit (bounds, boundary, obstacles, robots, every setting).
#include "commands.hpp"

#include <cpsm/scenario/map_import.hpp>

#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

int run_import(const ImportArgs& args) {
  const bool to_stdout = args.out == "-";
  OutputSet output({args.input});
  if (!to_stdout) {
    try {
      output.reserve(args.out, "--out");
    } catch (const OutputError& e) {
      return fail_input(e.what());
    }
  }
  Scenario scenario;
  std::string comment;
  try {
    const std::string ext = std::filesystem::path(args.input).extension().string();
    if (ext == ".scen") {
      scenario = read_scenario(args.input, args.scen);
      comment = fmt::format("cpsm import of the MovingAI scenario {} ({} agents): cells of {}, row 0 of the map at the "
                            "top, robots at cell centres moving one cell per time unit",
                            args.input, scenario.robots.size(), args.scen.cell_size.value_or(1.0));
    } else {
      if (args.scen.agents || args.scen.radius || !args.scen.map.empty()) {
        return fail_input("--agents, --radius and --map are for MovingAI .scen files");
      }
      MapImportOptions options;
      options.unknown = args.unknown == "free" ? UnknownCells::kFree : UnknownCells::kObstacle;
      options.tolerance = args.tolerance;
      options.cell_size = args.scen.cell_size.value_or(1.0);
      const OccupancyGrid grid = load_map(args.input, options.cell_size);
      scenario.input_files = grid.files;
      scenario.workspace.boundary = grid_outline(grid);
      const Ring& outline = *scenario.workspace.boundary;
      scenario.workspace.bounds = bounding_box(outline);
      scenario.workspace.obstacles = trace_obstacles(grid, options);
      comment = fmt::format(
          "cpsm import of {}: {} x {} cells of {} (occupied{} cells as {} rectangles, tolerance {}); "
          "the map's outline is the boundary. Add the robots below.",
          args.input, grid.width, grid.height, grid.resolution,
          options.unknown == UnknownCells::kObstacle ? " and unknown" : "", scenario.workspace.obstacles.size(),
          options.tolerance);
    }
    output.add_inputs(scenario.input_files);  // a map's image is an input too
  } catch (const ScenarioError& e) {
    return fail_input(e.what());
  } catch (const OutputError& e) {
    return fail_input(e.what());
  } catch (const std::invalid_argument& e) {
    return fail_input(e.what());
  }
  const std::string text = scenario_to_yaml(scenario, comment);
  if (to_stdout) {
    std::cout << text << std::flush;
    return 0;
  }
  try {
    write_file_atomically(args.out, text);
  } catch (const OutputError& e) {
    std::cerr << "cpsm: " << e.what() << "\n";
    return 1;
  }
  if (args.output.json) {
    std::cout << nlohmann::json{{"input", args.input}, {"written", args.out}, {"robots", scenario.robots.size()},
                                {"obstacles", scenario.workspace.obstacles.size()}}
                     .dump(2)
              << "\n";
  } else if (!args.output.quiet) {
    std::cout << fmt::format("wrote {}: {} obstacle(s), {} robot(s){}\n", args.out, scenario.workspace.obstacles.size(),
                             scenario.robots.size(), scenario.robots.empty() ? " (add the robots to solve it)" : "");
  }
  return 0;
}

}  // namespace cpsm::cli
