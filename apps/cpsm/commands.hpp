#pragma once
// The subcommands of the cpsm program; each returns the process's exit status:
// 0 success, 1 no collision-free plan (or a failed check), 2 bad input.
#include <cpsm/io/output.hpp>
#include <cpsm/io/plan_file.hpp>
#include <cpsm/scenario/scenario.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/verify/verify.hpp>

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace cpsm::cli {

/// How much to say: --quiet, default, --verbose; --json replaces the text on stdout.
struct Output {
  bool quiet = false, verbose = false, json = false;
};

/// How a MovingAI .scen file becomes a scenario (solve and import).
struct ScenArgs {
  std::optional<std::size_t> agents;
  std::optional<double> radius, cell_size;
  std::string map;
};

struct SolveArgs {
  std::string scenario, out, svg, html, sweep_svg, planner, method, conflicts = "continuous";
  std::optional<double> safe_time, time_limit;
  bool no_repair = false, tables = false, allow_collisions = false;
  ScenArgs scen;
  std::string csv, mrp;  ///< exports written beside the plan (empty: not wanted)
  double csv_step = 0.1;
  double width = 1000;   ///< the map picture's width, pixels
  bool png = false;      ///< PNG beside every SVG
  std::optional<int> particles, iterations, m_min, m_max, threads;
  std::optional<std::uint64_t> seed;
  Output output;
};

struct SimulateArgs {
  std::string plan, out;
  std::vector<std::string> delays;
  int random_delays = 0;
  std::uint64_t seed = 1;
  double max_delay = 0.2;
  Output output;
};

struct ExportArgs {
  std::string plan, csv, mrp;
  double step = 0.1;
  Output output;
};

struct ImportArgs {
  std::string input, out, unknown = "obstacle";
  double tolerance = 0.0;
  ScenArgs scen;
  Output output;
};

struct RenderArgs {
  std::string plan, out_dir, prefix;
  bool png = false;
  double width = 1000;
  std::optional<double> safe_time;
  Output output;
};

/// Where to write pictures of a plan; empty: not wanted.
struct PictureFiles {
  std::string map, sweep, project, schedule, html;
  bool png = false;  ///< also FILE.png beside every SVG
  /// map = STEM.svg and the charts STEM-sweep.svg, STEM-project.svg, STEM-schedule.svg.
  static PictureFiles beside(const std::string& map_svg);
};

/// Reserves the wanted pictures' paths in `out` (PNGs beside the SVGs where asked), before any
/// work; throws OutputError naming `option` for a path that cannot be written.
void reserve_pictures(OutputSet& out, const PictureFiles& files, const std::string& option);
/// Draws the wanted pictures and stages them in `out` (written by its commit()).
void stage_pictures(OutputSet& out, const PlanFile& plan, const ProjectDiagram& project,
                    const PictureFiles& files, std::optional<double> safe_time, const std::string& title,
                    double width = 1000);

/// Where solve found no plan: the map with what was planned, the robots involved, the place
/// and, for a deadlock, the zones of the cycle (files.map, PNG beside it where asked) and a page
/// with the same (files.html). The charts are not drawn: there is no schedule.
void stage_failure_pictures(OutputSet& out, const Scenario& scenario, const SolveResult& solved,
                            const PictureFiles& files, const std::string& title, double width);

int run_solve(const SolveArgs& args);
int run_verify(const std::string& path, const Output& output);
int run_simulate(const SimulateArgs& args);
int run_render(const RenderArgs& args);
int run_import(const ImportArgs& args);
int run_export(const ExportArgs& args);

/// A scenario file, or a MovingAI .scen file with `scen`'s choices. Throws ScenarioError.
Scenario read_scenario(const std::string& path, const ScenArgs& scen);

/// Prints "cpsm: message" on stderr and returns 2 (bad input).
int fail_input(const std::string& message);
/// Loads a plan file; on failure says why (file and field) on stderr and returns false.
bool read_plan(const std::string& path, PlanFile& plan);
/// read_plan, then the verifier: a plan that no robot can follow (VerifyReport::first_impossible)
/// is refused (exit 2, the violation named); a colliding one too with `refuse_collisions`, else
/// it is read with a warning on standard error.
bool read_followable_plan(const std::string& path, PlanFile& plan, bool refuse_collisions);
void print_verify(const VerifyReport& report, const PlanFile& plan, std::ostream& out);

}  // namespace cpsm::cli
