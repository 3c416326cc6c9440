// cpsm export: a plan file's trajectories as CSV, its schedule as libMultiRobotPlanning YAML.
#include "commands.hpp"

#include <cpsm/io/export.hpp>

#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

int run_export(const ExportArgs& args) {
  if (args.csv.empty() && args.mrp.empty()) return fail_input("export: nothing asked for (give --csv and/or --mrp)");
  if (args.csv == "-" && args.mrp == "-") return fail_input("export: only one of --csv and --mrp can be -");
  OutputSet outputs({args.plan});
  try {
    if (!args.csv.empty() && args.csv != "-") outputs.reserve(args.csv, "--csv");
    if (!args.mrp.empty() && args.mrp != "-") outputs.reserve(args.mrp, "--mrp");
  } catch (const OutputError& e) {
    return fail_input(e.what());
  }
  PlanFile plan;
  if (!read_followable_plan(args.plan, plan, /*refuse_collisions=*/true)) return 2;
  std::string csv, mrp;
  try {
    if (!args.csv.empty()) csv = trajectories_csv(plan, args.step);
    if (!args.mrp.empty()) mrp = schedule_mrp_yaml(plan);
  } catch (const std::invalid_argument& e) {
    return fail_input(std::string("--step: ") + e.what());
  }
  std::vector<std::string> written;
  try {
    if (!args.csv.empty() && args.csv != "-") outputs.stage(args.csv, csv);
    if (!args.mrp.empty() && args.mrp != "-") outputs.stage(args.mrp, mrp);
    written = outputs.commit();
  } catch (const std::exception& e) {
    std::cerr << "cpsm: " << e.what() << "\n";
    return 1;
  }
  if (args.csv == "-") std::cout << csv << std::flush;
  if (args.mrp == "-") std::cout << mrp << std::flush;
  const bool stdout_used = args.csv == "-" || args.mrp == "-";
  std::ostream& out = stdout_used ? std::cerr : std::cout;
  if (args.output.json && !stdout_used) {
    out << nlohmann::json{{"plan", args.plan}, {"written", written}}.dump(2) << "\n";
  } else if (!args.output.quiet) {
    for (const std::string& f : written) out << "wrote " << f << "\n";
  }
  return 0;
}

}  // namespace cpsm::cli
