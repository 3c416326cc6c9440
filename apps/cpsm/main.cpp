// cpsm: the command-line front end. Thin: parse options, call the library, print, exit.
// Exit status: 0 success, 1 no collision-free plan (or a failed check), 2 bad input, 3 a defect
// in cpsm (an internal error, or a plan of its own that its verifier refused).
#include "commands.hpp"

#include <cpsm/geometry/limits.hpp>
#include <cpsm/scenario/paper_defaults.hpp>
#include <cpsm/version.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <iostream>
#include <optional>
#include <tbb/global_control.h>

namespace {

void add_scen_options(CLI::App* cmd, cpsm::cli::ScenArgs& scen) {
  cmd->add_option("--agents", scen.agents, "MovingAI .scen: solve its first K agents (default: all)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--radius", scen.radius, "MovingAI .scen: every robot's radius, world units (default: 0.4 cell)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--cell-size", scen.cell_size, "MovingAI .map/.scen: a cell's side in world units (default: 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--map", scen.map, "MovingAI .scen: its .map file (default: the one it names, beside it)");
}

void add_output_flags(CLI::App* cmd, cpsm::cli::Output& out) {
  cmd->add_flag("--json", out.json, "print the summary as JSON (for programs)");
  cmd->add_flag("--quiet,-q", out.quiet, "print nothing on success");
  cmd->add_flag("--verbose,-v", out.verbose, "print more detail");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cpsm::cli;
  CLI::App app{"cpsm: collision-free paths and schedules for teams of robots (PSO + CPSM)"};
  app.set_version_flag("--version", std::string("cpsm ") + cpsm::kVersion);
  app.require_subcommand(0, 1);
  app.option_defaults()->always_capture_default();
  SolveArgs solve;
  auto* cmd = app.add_subcommand("solve", "plan paths for every robot, schedule them, check and write a plan");
  cmd->add_option("scenario", solve.scenario, "scenario file (YAML or JSON), or a MovingAI .scen file")->required();
  cmd->add_option("--out,-o", solve.out, "plan file to write (JSON); - for standard output (the summary then goes "
                                         "to standard error)")->required();
  cmd->add_option("--svg", solve.svg,
                  "also write the pictures: the map to this file, and beside it STEM-sweep.svg (length "
                  "against m), STEM-project.svg (project diagram), STEM-schedule.svg (Gantt chart)");
  cmd->add_option("--html", solve.html, "also write the animation (one self-contained HTML file)");
  cmd->add_option("--sweep-svg", solve.sweep_svg, "also write the length-against-m chart (SVG)");
  cmd->add_option("--width", solve.width, "the map picture's width in pixels (its scale, text and lines follow)")
      ->check(CLI::Range(cpsm::limits::kMinPictureWidth, cpsm::limits::kMaxPictureWidth));
  cmd->add_flag("--png", solve.png, "also write a PNG beside every SVG");
  cmd->add_option("--planner", solve.planner, "auto (default: the exact visibility planner, PSO where it runs out of its budget), pso (the paper's) or visibility")
      ->check(CLI::IsMember({"auto", "pso", "visibility"}));
  cmd->add_option("--particles", solve.particles, fmt::format("PSO swarm size n (default: the scenario's planner.particles, else {})", cpsm::paper::kParticles))->check(CLI::Range(1, 100000000));
  cmd->add_option("--iterations", solve.iterations, fmt::format("PSO iterations time_max (default: planner.iterations, else {})", cpsm::paper::kIterations))->check(CLI::Range(1, 100000000));
  cmd->add_option("--m-min", solve.m_min, fmt::format("smallest m swept (default: planner.m, else {})", cpsm::paper::kMMin))->check(CLI::Range(1, cpsm::paper::kMLimit));
  cmd->add_option("--m-max", solve.m_max, fmt::format("largest m swept (default: planner.m, else {})", cpsm::paper::kMMax))->check(CLI::Range(1, cpsm::paper::kMLimit));
  cmd->add_option("--seed", solve.seed, "random seed (default: planner.seed, else 1)");
  cmd->add_option("--threads", solve.threads, "worker threads (default: all cores)")->check(CLI::Range(1, cpsm::limits::kMaxThreads));
  cmd->add_option("--time-limit", solve.time_limit,
                  "wall-clock budget of the whole solve, seconds (overrides planner.time_limit; default 60)")
      ->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--safe-time", solve.safe_time, "the paper's ST (overrides schedule.safe_time; default: none, discs apart only)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--conflicts", solve.conflicts,
                  "continuous (default: discs apart at every instant) or nodes (the paper's model)")
      ->check(CLI::IsMember({"continuous", "nodes"}));
  cmd->add_option("--method", solve.method,
                  "how robots are coordinated: auto (default: CPSM, and the space-time planner where CPSM "
                  "refuses or waits long), cpsm (the paper's method alone) or space-time (overrides schedule.method)")
      ->check(CLI::IsMember({"auto", "cpsm", "space-time"}));
  cmd->add_flag("--tables", solve.tables, "print the paper's Tables II-IV (project diagram, CPM, passing)");
  cmd->add_flag("--no-repair", solve.no_repair, "report an impossible schedule instead of changing paths");
  cmd->add_flag("--allow-collisions", solve.allow_collisions,
                "with --conflicts nodes: write the node model's plan even where its discs collide between nodes "
                "(marked \"collision_free\": false); without it such a plan is refused (exit 1)");
  cmd->add_option("--csv", solve.csv, "also write the trajectories as CSV (time, robot, x, y, heading, speed)");
  cmd->add_option("--csv-step", solve.csv_step, "time step of the CSV samples")->check(CLI::PositiveNumber);
  cmd->add_option("--mrp", solve.mrp, "also write the schedule as libMultiRobotPlanning's YAML ({x, y, t} per robot)");
  add_scen_options(cmd, solve.scen);
  add_output_flags(cmd, solve.output);

  std::string verify_path;
  Output verify_output;
  auto* ver = app.add_subcommand("verify", "check a plan file in continuous time");
  ver->add_option("plan", verify_path, "plan file (JSON)")->required();
  add_output_flags(ver, verify_output);

  SimulateArgs sim;
  auto* simc = app.add_subcommand("simulate", "execute a plan with delayed robots, waiting for the passing orders");
  simc->add_option("plan", sim.plan, "plan file (JSON)")->required();
  simc->add_option("--delay", sim.delays, "ROBOT:DURATION@TIME, e.g. r2:15@40 (repeatable)");
  simc->add_option("--random-delays", sim.random_delays, "this many random delays (at most 10000)")
      ->check(CLI::Range(0, static_cast<int>(cpsm::limits::kMaxDelays)));
  simc->add_option("--seed", sim.seed, "seed of the random delays");
  simc->add_option("--max-delay", sim.max_delay, "longest random delay, as a fraction of the makespan")
      ->check(CLI::Range(cpsm::limits::kMinDelayFraction, cpsm::limits::kMaxDelayFraction));
  simc->add_option("--out,-o", sim.out, "write the executed trajectories as a plan (JSON); - for standard output");
  add_output_flags(simc, sim.output);

  RenderArgs render;
  auto* ren = app.add_subcommand("render", "draw a plan: map, length-against-m, project diagram, Gantt, animation");
  ren->add_option("plan", render.plan, "plan file (JSON)")->required();
  ren->add_option("--out-dir,-d", render.out_dir, "directory to write into (default: the plan's)");
  ren->add_option("--prefix", render.prefix, "file name stem (default: the plan's)");
  ren->add_flag("--png", render.png, "also write PNG files");
  ren->add_option("--width", render.width, "the map picture's width in pixels (its scale, text and lines follow)")
      ->check(CLI::Range(cpsm::limits::kMinPictureWidth, cpsm::limits::kMaxPictureWidth));
  ren->add_option("--safe-time", render.safe_time, "ST to draw in the Gantt chart")->check(CLI::NonNegativeNumber);
  add_output_flags(ren, render.output);

  ImportArgs import;
  auto* imp = app.add_subcommand("import", "turn a map into a scenario file to edit: ROS map_server (.yaml + PGM/PNG), "
                                           "MovingAI .map, or a MovingAI .scen with its agents");
  imp->add_option("map", import.input, "ROS map YAML, MovingAI .map or .scen")->required();
  imp->add_option("--out,-o", import.out, "scenario file to write (YAML); - for standard output")->required();
  imp->add_option("--unknown", import.unknown, "cells neither free nor occupied: obstacle or free")
      ->check(CLI::IsMember({"obstacle", "free"}));
  imp->add_option("--tolerance", import.tolerance,
                  "simplify by coarsening: obstacles grow by at most this much along each axis, world units "
                  "(0: exactly the occupied cells)")
      ->check(CLI::NonNegativeNumber);
  add_scen_options(imp, import.scen);
  add_output_flags(imp, import.output);

  ExportArgs exporting;
  auto* exp = app.add_subcommand("export", "write a plan's trajectories as CSV or its schedule as libMultiRobotPlanning YAML");
  exp->add_option("plan", exporting.plan, "plan file (JSON)")->required();
  exp->add_option("--csv", exporting.csv, "CSV file (time, robot, x, y, heading, speed); - for standard output");
  exp->add_option("--step", exporting.step, "time step of the CSV samples")->check(CLI::PositiveNumber);
  exp->add_option("--mrp", exporting.mrp, "libMultiRobotPlanning schedule YAML; - for standard output");
  add_output_flags(exp, exporting.output);

  std::string help_topic;
  auto* hlp = app.add_subcommand("help", "describe the commands, or one command");
  hlp->add_option("command", help_topic, "solve, verify, simulate, render, import or export");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*hlp || app.get_subcommands().empty()) {
    CLI::App* topic = &app;
    if (!help_topic.empty()) {
      try {
        topic = app.get_subcommand(help_topic);
      } catch (const CLI::OptionNotFound&) {
        std::cerr << "cpsm: help: no command '" << help_topic << "' (solve, verify, simulate, render, import, export)\n";
        return 2;
      }
    }
    (*hlp ? std::cout : std::cerr) << (topic == &app ? app.get_formatter()->make_help(&app, "cpsm", CLI::AppFormatMode::Normal)
                                                     : topic->help());
    return *hlp ? 0 : 2;
  }
  std::optional<tbb::global_control> threads;
  if (solve.threads) threads.emplace(tbb::global_control::max_allowed_parallelism, *solve.threads);
  try {
    if (*cmd) return run_solve(solve);
    if (*ver) return run_verify(verify_path, verify_output);
    if (*simc) return run_simulate(sim);
    if (*ren) return run_render(render);
    if (*imp) return run_import(import);
    if (*exp) return run_export(exporting);
  } catch (const std::exception& e) {
    std::cerr << "cpsm: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
