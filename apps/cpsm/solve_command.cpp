#include "commands.hpp"
#include "progress_bar.hpp"

#include <cpsm/io/export.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/render/svg.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/scenario/map_import.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

namespace {

using Json = nlohmann::ordered_json;

/// Where the summary goes: standard output, or standard error when the plan itself goes there.
/// Where the summary goes: standard error when standard output carries a file (the plan, the
/// CSV or the libMultiRobotPlanning YAML).
std::ostream& info(const SolveArgs& args) {
  return args.out == "-" || args.csv == "-" || args.mrp == "-" ? std::cerr : std::cout;
}

Json phase_json(const PhaseReport& p) {
  return Json{{"phase", p.name}, {"seconds", p.seconds}, {"done", p.done}, {"total", p.total}, {"cut", p.cut}};
}

/// The summary `--json` prints: per robot what planned it, the phases, the method, and for a
/// solved team the schedule's measures.
Json summary_json(const SolveArgs& args, const Scenario& scenario, const SolveResult& solved, double seconds,
                  double time_limit) {
  Json summary;
  summary["scenario"] = args.scenario;
  summary["robots"] = Json::array();
  for (std::size_t i = 0; i < solved.paths.size(); ++i) {
    const RobotPath& p = solved.paths[i];
    const Robot& r = scenario.robots[i];
    Json j;
    j["name"] = r.name;
    j["planner"] = p.method;
    j["status"] = to_string(p.status);
    if (has_path(p.status)) j["length"] = p.length;
    j["straight_line"] = distance(r.start, r.goal);
    if (p.pso) {
      j["best_m"] = p.pso->best_m;
      j["evaluations"] = p.pso->evaluations;
    }
    j["seconds"] = p.seconds;
    if (i < solved.trajectory_method.size()) j["trajectory"] = solved.trajectory_method[i];
    summary["robots"].push_back(j);
  }
  summary["planning_seconds"] = seconds;
  summary["time_limit"] = time_limit;
  summary["phases"] = Json::array();
  for (const PhaseReport& p : solved.phases) summary["phases"].push_back(phase_json(p));
  summary["status"] = to_string(solved.status);
  if (solved.status != SolveStatus::kSolved) {
    summary["message"] = solved.message;
    Json culprits = Json::array();
    for (std::size_t r : solved.culprits) culprits.push_back(scenario.robots[r].name);
    summary["culprits"] = culprits;
    if (solved.status == SolveStatus::kNoSchedule) summary["where"] = {solved.where.x, solved.where.y};
    if (!solved.cut_phase.empty()) summary["cut_phase"] = solved.cut_phase;
  }
  summary["method"] = solved.method;
  if (!solved.method_note.empty()) summary["method_note"] = solved.method_note;
  if (solved.space_time) {
    const SpaceTimeResult& st = *solved.space_time;
    summary["space_time"] = {{"status", to_string(st.status)},
                             {"roadmap_nodes", st.roadmap_nodes},
                             {"roadmap_edges", st.roadmap_edges},
                             {"restarts", st.restarts},
                             {"placed_colliding", st.placed_colliding},
                             {"made_room", st.made_room},
                             {"stepped_aside", st.stepped_aside},
                             {"departed_later", st.departed_later},
                             {"searches_skipped", st.searches_skipped},
                             {"colliding_pairs", st.colliding_pairs},
                             {"repair_iterations", st.repair_iterations},
                             {"repair_kept", st.repair_kept},
                             {"lattice", st.lattice_outcome},
                             {"lattice_plan", st.lattice_plan},
                             {"lattice_seconds", st.lattice_seconds},
                             {"lattice_plan_seconds", st.lattice_plan_seconds},
                             {"lattice_lns_iterations", st.lattice_lns_iterations},
                             {"lattice_lns_kept", st.lattice_lns_kept},
                             {"lattice_repair_iterations", st.lattice_repair_iterations},
                             {"lns_iterations", st.lns_iterations},
                             {"lns_improvements", st.lns_improvements},
                             {"roadmap_seconds", st.roadmap_seconds},
                             {"planning_seconds", st.planning_seconds},
                             {"repair_seconds", st.repair_seconds},
                             {"improving_seconds", st.improving_seconds}};
  }
  if (!solved.plan) return summary;
  for (const Repair& r : solved.repairs) {
    summary["repairs"].push_back({{"robot", scenario.robots[r.robot].name},
                                  {"around", scenario.robots[r.around].name},
                                  {"old_length", r.old_length},
                                  {"new_length", r.new_length}});
  }
  summary["collision_free"] = solved.verification.ok();
  if (!solved.verification.ok()) {
    Json v = Json::array();
    for (const Violation& x : solved.verification.violations) v.push_back(x.message);
    summary["violations"] = v;
  }
  summary["makespan"] = solved.plan->makespan;
  double arrivals = 0, alone = 0, alone_sum = 0, waiting = 0;
  for (std::size_t i = 0; i < solved.schedule.arrival.size(); ++i) {
    arrivals += solved.schedule.arrival[i];
    alone = std::max(alone, solved.schedule.free_time[i]);
    alone_sum += solved.schedule.free_time[i];
    if (i < solved.schedule.waiting.size()) waiting += solved.schedule.waiting[i];
    if (i < summary["robots"].size()) {
      summary["robots"][i]["arrival"] = solved.schedule.arrival[i];
      summary["robots"][i]["alone"] = solved.schedule.free_time[i];
      if (i < solved.schedule.waiting.size()) summary["robots"][i]["waiting"] = solved.schedule.waiting[i];
    }
  }
  summary["conflict_zones"] = solved.schedule.zones.size();
  summary["total_waiting"] = waiting;
  summary["sum_of_arrival_times"] = arrivals;
  summary["longest_alone"] = alone;
  summary["sum_alone"] = alone_sum;
  summary["schedule"] = solved.plan->schedule;
  return summary;
}

/// The table of robots (and with --verbose each one's exact length and PSO sweep), or the JSON.
void print_summary(const SolveArgs& args, const Scenario& scenario, PlannerMethod planner, const SolveResult& solved,
                   const Json& summary) {
  if (args.output.quiet) return;
  if (args.output.json) {
    info(args) << summary.dump(2) << "\n";
    return;
  }
  const std::vector<RobotPath>& paths = solved.paths;
  info(args) << fmt::format("{}: {} robot(s), planner {}\n", args.scenario, paths.size(), to_string(planner));
  info(args) << fmt::format("  {:<10} {:<10} {:<9} {:>6} {:>10} {:>10} {:>9}\n", "robot", "planner", "status", "m",
                           "length", "straight", "seconds");
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const RobotPath& p = paths[i];
    info(args) << fmt::format("  {:<10} {:<10} {:<9} {:>6} {:>10.2f} {:>10.2f} {:>9.3f}\n", scenario.robots[i].name,
                             p.method, to_string(p.status), p.pso ? std::to_string(p.pso->best_m) : "-", p.length,
                             distance(scenario.robots[i].start, scenario.robots[i].goal), p.seconds);
  }
  if (!args.output.verbose) return;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const RobotPath& p = paths[i];
    if (p.optimal_length) info(args) << fmt::format("  {}: exact shortest length {:.4f}\n", scenario.robots[i].name, *p.optimal_length);
    if (!p.pso) continue;
    std::string sweep;
    for (const PsoSweepPoint& pt : p.pso->sweep) {
      sweep += pt.feasible ? fmt::format(" {}:{:.2f}", pt.m, pt.polished_length) : fmt::format(" {}:-", pt.m);
    }
    info(args) << fmt::format("  {}: PSO {} evaluations; best length per m (m:length){}\n", scenario.robots[i].name,
                             p.pso->evaluations, sweep);
  }
}

/// Why there is no plan, on stderr; the exit status (1, or 3 for a plan the verifier refused).
int report_no_plan(const Scenario& scenario, const SolveResult& solved, double time_limit) {
  auto robot_list = [&](const std::vector<std::size_t>& robots, const char* separator) {
    std::string names;
    const std::size_t shown = std::min<std::size_t>(robots.size(), 10);
    for (std::size_t k = 0; k < shown; ++k) names += (k ? separator : "") + scenario.robots[robots[k]].name;
    if (robots.size() > shown) names += fmt::format(" and {} more", robots.size() - shown);
    return names;
  };
  switch (solved.status) {
    case SolveStatus::kTimeout:
      std::cerr << fmt::format("cpsm: the time limit ({} s) cut the {} phase short ({}): {}; nothing written; "
                               "raise it with --time-limit or planner.time_limit\n",
                               time_limit, solved.cut_phase, robot_list(solved.culprits, ", "), solved.message);
      return 1;
    case SolveStatus::kNoPath:
      std::cerr << "cpsm: no path found for " << robot_list(solved.culprits, ", ") << "; nothing written\n";
      return 1;
    case SolveStatus::kUnverified:
      std::cerr << "cpsm: the plan is not collision-free (a defect in cpsm: please report it with the scenario); "
                   "nothing written\n";
      print_verify(solved.verification, *solved.plan, std::cerr);
      return 3;
    case SolveStatus::kCollides:
      std::cerr << "cpsm: the paper's node model (--conflicts nodes) separates robots at crossing nodes only, and "
                   "its plan collides between them; nothing written. Pass --allow-collisions to write it anyway "
                   "(marked \"collision_free\": false), or drop --conflicts nodes for a collision-free plan\n";
      print_verify(solved.verification, *solved.plan, std::cerr);
      return 1;
    case SolveStatus::kNoSchedule:
    case SolveStatus::kSolved:
      break;
  }
  std::string names;
  for (std::size_t r : solved.culprits) names += (names.empty() ? "" : " and ") + scenario.robots[r].name;
  std::cerr << fmt::format("cpsm: no collision-free schedule: {} near ({:.2f}, {:.2f}): {}; nothing written\n", names,
                           solved.where.x, solved.where.y, solved.message);
  return 1;
}

/// After the plan is written: Tables II-IV (--tables, --verbose), the schedule's measures, what
/// the time limit cut, the repairs, and the files written.
void print_schedule(const SolveArgs& args, const Scenario& scenario, const SolveResult& solved, double time_limit,
                    const std::vector<std::string>& pictures) {
  if (args.output.quiet || args.output.json) return;
  const PlanFile& plan = *solved.plan;
  std::vector<std::string> names;
  for (const Robot& r : scenario.robots) names.push_back(r.name);
  if (args.tables || args.output.verbose) {
    info(args) << format_tables(*solved.project, names);
    info(args) << "TABLE IV  passing order at each conflict (time each robot passes the crossing point)\n";
    for (const PassingDecision& d : solved.schedule.decisions) {
      const Vec2 p = solved.schedule.zones[d.zone].point;
      info(args) << fmt::format("  near ({:7.2f}, {:7.2f}): {} at {:8.2f}, then {} at {:8.2f}{}\n", p.x, p.y,
                               names[d.first], d.first_time, names[d.second], d.second_time, d.forced ? " (forced)" : "");
    }
  }
  double longest = 0, waiting = 0, arrivals = 0;
  for (std::size_t i = 0; i < solved.paths.size(); ++i) {
    longest = std::max(longest, solved.schedule.free_time[i]);
    waiting += solved.schedule.waiting[i];
  }
  for (double a : solved.schedule.arrival) arrivals += a;
  info(args) << fmt::format("schedule: {}, {} conflict zone(s), makespan {:.2f} (longest robot alone {:.2f}), "
                           "sum of arrival times {:.2f}, total waiting {:.2f}\n",
                           plan.schedule, solved.schedule.zones.size(), plan.makespan, longest, arrivals, waiting);
  if (!solved.method_note.empty()) info(args) << "method: " << solved.method << ": " << solved.method_note << "\n";
  for (const PhaseReport& p : solved.phases) {
    if (!p.cut) continue;
    if (p.name == "improving") {
      info(args) << fmt::format("improvement: cut by the time limit ({} s) after {} of {} attempt(s); the plan is "
                               "the best verified schedule found by then\n",
                               time_limit, p.done, p.total);
    } else if (p.name == "planning") {
      info(args) << fmt::format("planning: cut by the time limit ({} s); some robots keep the best path found by then\n",
                               time_limit);
    }
  }
  for (const Repair& r : solved.repairs) {
    info(args) << fmt::format("repaired: {} rerouted around {}, length {:.2f} -> {:.2f}\n", scenario.robots[r.robot].name,
                             scenario.robots[r.around].name, r.old_length, r.new_length);
  }
  info(args) << (solved.verification.ok() ? "verified collision-free; wrote "
                                           : "NOT collision-free (the paper's node model, --allow-collisions); wrote ")
              << (args.out == "-" ? "the plan to standard output" : args.out);
  for (const std::string& f : pictures) info(args) << ", " << f;
  info(args) << "\n";
}

}  // namespace

Scenario read_scenario(const std::string& path, const ScenArgs& scen) {
  const bool is_scen = std::filesystem::path(path).extension() == ".scen";
  if (!is_scen) {
    if (scen.agents || scen.radius || scen.cell_size || !scen.map.empty()) {
      throw ScenarioError(path, "", 0, "--agents, --radius, --cell-size and --map are for MovingAI .scen files");
    }
    if (std::filesystem::path(path).extension() == ".map") {
      throw ScenarioError(path, "", 0,
                          "a MovingAI map holds no robots: give its .scen file (with --agents K), or name the map in "
                          "a scenario's map: entry ('cpsm import' writes one)");
    }
    return load_scenario(path);
  }
  ScenImportOptions options;
  options.agents = scen.agents.value_or(0);
  options.radius = scen.radius;
  options.cell_size = scen.cell_size.value_or(1.0);
  options.map_path = scen.map;
  return scenario_from_scen(path, options);
}

/// Reserves every output the command line names (`-`: standard output, one at most); the
/// reason where one cannot be written, else "".
std::string reserve_outputs(const SolveArgs& args, const PictureFiles& files, OutputSet& outputs) {
  if ((args.out == "-" ? 1 : 0) + (args.csv == "-" ? 1 : 0) + (args.mrp == "-" ? 1 : 0) > 1) {
    return "only one of --out, --csv and --mrp can be - (standard output)";
  }
  try {
    if (args.out != "-") outputs.reserve(args.out, "--out");
    reserve_pictures(outputs, files, "--svg/--html");
    if (!args.csv.empty() && args.csv != "-") outputs.reserve(args.csv, "--csv");
    if (!args.mrp.empty() && args.mrp != "-") outputs.reserve(args.mrp, "--mrp");
  } catch (const OutputError& e) {
    return e.what();
  }
  return "";
}

int run_solve(const SolveArgs& args) {
  // Every output path is checked before any work, so that a bad one costs nothing.
  OutputSet outputs({args.scenario});
  PictureFiles files = args.svg.empty() ? PictureFiles{} : PictureFiles::beside(args.svg);
  if (!args.sweep_svg.empty()) files.sweep = args.sweep_svg;
  files.html = args.html;
  files.png = args.png;
  const bool plan_to_stdout = args.out == "-";
  if (const std::string why = reserve_outputs(args, files, outputs); !why.empty()) return fail_input(why);
  Scenario scenario;
  const auto t_read = std::chrono::steady_clock::now();
  try {
    scenario = read_scenario(args.scenario, args.scen);
    outputs.add_inputs(scenario.input_files);  // the map and its image are inputs too
  } catch (const ScenarioError& e) {
    return fail_input(e.what());
  } catch (const OutputError& e) {
    return fail_input(e.what());
  }
  const double read_seconds = seconds_since(t_read);
  // The scenario's settings with the command line's on top; the library checks the ranges.
  SolveOverrides overrides;
  if (!args.planner.empty()) overrides.planner = planner_method_from_string(args.planner);
  overrides.particles = args.particles;
  overrides.iterations = args.iterations;
  overrides.m_min = args.m_min;
  overrides.m_max = args.m_max;
  overrides.seed = args.seed;
  overrides.time_limit = args.time_limit;
  overrides.safe_time = args.safe_time;
  if (!args.method.empty()) overrides.method = coordination_method_from_string(args.method);
  overrides.conflicts = args.conflicts == "nodes" ? ConflictModel::kNodes : ConflictModel::kContinuous;
  overrides.repair = !args.no_repair;
  overrides.allow_collisions = args.allow_collisions;
  SolveOptions solve_options;
  try {
    solve_options = SolveOptions::from(scenario, overrides);
  } catch (const std::invalid_argument& e) {
    return fail_input(e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar(!args.output.quiet && !args.output.json);
  solve_options.progress = bar.callback();
  const SolveResult solved = solve(scenario, solve_options);
  const double seconds = seconds_since(t0);
  Json summary = summary_json(args, scenario, solved, seconds, solve_options.time_limit);
  // Reading and checking the input comes before the limit's clock: reported on its own.
  summary["phases"].insert(summary["phases"].begin(), phase_json({"reading", read_seconds, 1, 1, false}));
  if (solved.status != SolveStatus::kSolved) {
    bar.finish();
    print_summary(args, scenario, solve_options.planner.method, solved, summary);
    const int status = report_no_plan(scenario, solved, solve_options.time_limit);
    // The picture of the failure (no plan file): what was planned and where it failed.
    try {
      OutputSet failure(scenario.input_files);
      PictureFiles wanted;
      wanted.map = files.map;
      wanted.html = files.html;
      wanted.png = files.png;
      if (!wanted.map.empty()) failure.reserve(wanted.map, "--svg");
      if (!wanted.map.empty() && wanted.png) failure.reserve(std::filesystem::path(wanted.map).replace_extension(".png").string(), "--png");
      if (!wanted.html.empty()) failure.reserve(wanted.html, "--html");
      stage_failure_pictures(failure, scenario, solved, wanted, args.scenario, args.width);
      for (const std::string& f : failure.commit()) std::cerr << "cpsm: drew the failure in " << f << "\n";
    } catch (const std::exception& e) {
      std::cerr << "cpsm: the failure picture: " << e.what() << "\n";
    }
    return status;
  }
  const auto t1 = std::chrono::steady_clock::now();
  bar.update({"writing", 0, 0});
  std::vector<std::string> pictures;
  try {
    if (!plan_to_stdout) outputs.stage(args.out, plan_to_json(*solved.plan));
    stage_pictures(outputs, *solved.plan, *solved.project, files, solve_options.schedule.safe_time, args.scenario,
                   args.width);
    const std::string csv = args.csv.empty() ? "" : trajectories_csv(*solved.plan, args.csv_step);
    const std::string mrp = args.mrp.empty() ? "" : schedule_mrp_yaml(*solved.plan, seconds);
    if (!args.csv.empty() && args.csv != "-") outputs.stage(args.csv, csv);
    if (!args.mrp.empty() && args.mrp != "-") outputs.stage(args.mrp, mrp);
    pictures = outputs.commit();
    if (!plan_to_stdout) pictures.erase(pictures.begin());  // the plan itself
    else std::cout << plan_to_json(*solved.plan) << std::flush;
    if (args.csv == "-") std::cout << csv << std::flush;
    if (args.mrp == "-") std::cout << mrp << std::flush;
  } catch (const std::exception& e) {
    bar.finish();
    std::cerr << "cpsm: " << e.what() << "\n";
    return 1;
  }
  bar.finish();
  summary["phases"].push_back(phase_json({"writing", seconds_since(t1), 1, 1, false}));
  print_summary(args, scenario, solve_options.planner.method, solved, summary);
  print_schedule(args, scenario, solved, solve_options.time_limit, pictures);
  return 0;
}

}  // namespace cpsm::cli
