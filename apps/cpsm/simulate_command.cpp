#include "commands.hpp"

#include <cpsm/geometry/limits.hpp>

#include <cpsm/sim/simulate.hpp>

#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

int run_simulate(const SimulateArgs& args) {
  OutputSet outputs({args.plan});
  const bool plan_to_stdout = args.out == "-";
  if (!args.out.empty() && !plan_to_stdout) {
    try {
      outputs.reserve(args.out, "--out");
    } catch (const OutputError& e) {
      return fail_input(e.what());
    }
  }
  PlanFile plan;
  if (!read_followable_plan(args.plan, plan, /*refuse_collisions=*/false)) return 2;
  SimulateOptions options;
  if (args.delays.size() + static_cast<std::size_t>(std::max(args.random_delays, 0)) > limits::kMaxDelays) {
    return fail_input(fmt::format("--delay/--random-delays: at most {} delays in one simulation", limits::kMaxDelays));
  }
  try {
    for (const std::string& text : args.delays) options.delays.push_back(parse_delay(text));
  } catch (const std::invalid_argument& e) {
    return fail_input(std::string("--delay: ") + e.what());
  }
  if (args.random_delays > 0) {
    const auto drawn = random_delays(plan, args.random_delays, args.seed, args.max_delay);
    options.delays.insert(options.delays.end(), drawn.begin(), drawn.end());
  }
  SimulationResult sim;
  try {
    sim = simulate(plan, options);
  } catch (const std::invalid_argument& e) {
    return fail_input(args.plan + ": " + e.what());
  }
  const bool completed = sim.status == SimulationStatus::kCompleted;
  VerifyReport report;
  if (completed) report = verify_plan(sim.executed);
  const bool ok = completed && report.ok();
  std::size_t effective = 0;
  for (const AppliedDelay& d : sim.delays) effective += d.effective ? 1 : 0;

  if (args.output.json) {
    nlohmann::ordered_json j;
    j["plan"] = args.plan;
    j["status"] = to_string(sim.status);
    j["collision_free"] = completed && report.ok();
    j["deadlock"] = !completed;
    j["planned_makespan"] = sim.planned_makespan;
    if (completed) {
      j["makespan"] = sim.makespan;
      j["extra_makespan"] = sim.makespan - sim.planned_makespan;
    }
    j["zones"] = sim.zones;
    j["orders_read"] = sim.orders_read;
    j["orders_inferred"] = sim.orders_inferred;
    j["effective_delays"] = effective;
    j["delays"] = nlohmann::ordered_json::array();
    for (const AppliedDelay& d : sim.delays) {
      j["delays"].push_back({{"robot", d.delay.robot}, {"at", d.delay.at}, {"duration", d.delay.duration},
                             {"effective", d.effective}, {"where", {d.where.x, d.where.y}}});
    }
    j["robots"] = nlohmann::ordered_json::array();
    for (std::size_t r = 0; r < plan.robots.size(); ++r) {
      nlohmann::ordered_json rj{{"name", plan.robots[r].name}, {"planned_arrival", sim.planned_arrival[r]}};
      if (completed) {
        rj["arrival"] = sim.arrival[r];
        rj["waiting"] = sim.waiting[r];
      }
      j["robots"].push_back(rj);
    }
    if (!completed) j["culprits"] = sim.culprits;
    j["violations"] = nlohmann::ordered_json::array();
    for (const Violation& v : report.violations) j["violations"].push_back(v.message);
    std::cout << j.dump(2) << "\n";
  } else if (!args.output.quiet || !ok) {
    std::ostream& out = ok && !plan_to_stdout ? std::cout : std::cerr;
    out << fmt::format("{}: {} robot(s), {} conflict zone(s); passing orders read off the plan: {} exact, {} by "
                       "crossing time\n",
                       args.plan, plan.robots.size(), sim.zones, sim.orders_read, sim.orders_inferred);
    for (const AppliedDelay& d : sim.delays) {
      if (d.effective) {
        out << fmt::format("  delay: {} stops for {:.2f} at t={:.2f} at ({:.2f}, {:.2f})\n", d.delay.robot,
                           d.delay.duration, d.delay.at, d.where.x, d.where.y);
      } else {
        out << fmt::format("  delay: {} at t={:.2f}: no effect (it had arrived by then)\n", d.delay.robot, d.delay.at);
      }
    }
    if (!sim.delays.empty() && effective == 0) {
      out << fmt::format("  none of the {} delay(s) had an effect: each came after its robot had arrived, so the "
                         "execution is the plan itself\n",
                         sim.delays.size());
    }
    if (!completed) {
      std::string names;
      for (const auto& n : sim.culprits) names += (names.empty() ? "" : ", ") + n;
      out << "DEADLOCK: " << sim.message << ": " << names << "\n";
    } else {
      out << fmt::format("  {:<10} {:>10} {:>10} {:>9} {:>9}\n", "robot", "planned", "executed", "late",
                         "waiting");
      for (std::size_t r = 0; r < plan.robots.size(); ++r) {
        out << fmt::format("  {:<10} {:>10.2f} {:>10.2f} {:>+9.2f} {:>9.2f}\n", plan.robots[r].name,
                           sim.planned_arrival[r], sim.arrival[r], sim.arrival[r] - sim.planned_arrival[r],
                           sim.waiting[r]);
      }
      out << fmt::format("makespan: planned {:.2f}, executed {:.2f} ({:+.2f})\n", sim.planned_makespan,
                         sim.makespan, sim.makespan - sim.planned_makespan);
      if (args.output.verbose) print_verify(report, sim.executed, out);
      for (const Violation& v : report.violations) out << "VIOLATION " << to_string(v.kind) << ": " << v.message << "\n";
      out << (report.ok() ? "no collision, no deadlock, every robot arrived (verified)\n"
                          : "the executed trajectories FAIL the check\n");
    }
  }
  if (ok && plan_to_stdout) {
    std::cout << plan_to_json(sim.executed) << std::flush;
  } else if (ok && !args.out.empty()) {
    try {
      outputs.stage(args.out, plan_to_json(sim.executed));
      outputs.commit();
    } catch (const std::exception& e) {
      std::cerr << "cpsm: " << e.what() << "\n";
      return 1;
    }
  }
  return ok ? 0 : 1;
}

}  // namespace cpsm::cli
