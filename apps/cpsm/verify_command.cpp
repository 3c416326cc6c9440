#include "commands.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

int fail_input(const std::string& message) {
  std::cerr << "cpsm: " << message << "\n";
  return 2;
}

void print_verify(const VerifyReport& report, const PlanFile& plan, std::ostream& out) {
  if (report.closest_pair) {
    const PairGap& g = *report.closest_pair;
    out << fmt::format("closest pair: {} and {}, gap {:.6g} at t={:.6g}\n", plan.robots[g.a].name,
                       plan.robots[g.b].name, g.gap, g.time);
  }
  if (std::isfinite(report.min_obstacle_clearance)) {
    out << fmt::format("smallest obstacle clearance: {:.6g} ({})\n", report.min_obstacle_clearance,
                       report.min_obstacle_robot);
  }
  if (std::isfinite(report.min_boundary_clearance)) {
    out << fmt::format("smallest boundary clearance: {:.6g}\n", report.min_boundary_clearance);
  }
  for (const PairGap& g : report.pair_gaps) {
    out << fmt::format("  pair {} and {}: smallest gap {:.6g} at t={:.6g}\n", plan.robots[g.a].name,
                       plan.robots[g.b].name, g.gap, g.time);
  }
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    out << fmt::format("  {:<10} arrives at {:.6g}\n", plan.robots[i].name, report.arrival[i]);
  }
  out << fmt::format("makespan: {:.6g}\n", report.makespan);
  for (const Violation& v : report.violations) {
    out << fmt::format("VIOLATION {}: {}\n", to_string(v.kind), v.message);
  }
}

bool read_plan(const std::string& path, PlanFile& plan) {
  try {
    plan = load_plan(path);
    return true;
  } catch (const PlanFormatError& e) {
    fail_input(e.what());
    return false;
  }
}

bool read_followable_plan(const std::string& path, PlanFile& plan, bool refuse_collisions) {
  if (!read_plan(path, plan)) return false;
  const VerifyReport report = verify_plan(plan);
  if (const Violation* v = report.first_impossible()) {
    fail_input(fmt::format("{}: no robot can follow this plan: {} ('cpsm verify {}' lists every violation)", path,
                           v->message, path));
    return false;
  }
  if (!report.ok()) {
    const std::string what = fmt::format("{}: the plan is not collision-free: {}", path, report.violations.front().message);
    if (refuse_collisions) {
      fail_input(what + fmt::format(" ('cpsm verify {}' lists every violation)", path));
      return false;
    }
    std::cerr << "cpsm: warning: " << what << "\n";
  }
  return true;
}

int run_verify(const std::string& path, const Output& output) {
  const bool json = output.json;
  PlanFile plan;
  if (!read_plan(path, plan)) return 2;
  VerifyOptions options;
  options.all_pairs = output.verbose;  // every pair's smallest gap, not only the closest pair
  const VerifyReport report = verify_plan(plan, options);
  if (json) {
    nlohmann::ordered_json j;
    j["ok"] = report.ok();
    j["makespan"] = report.makespan;
    j["arrival"] = report.arrival;
    if (report.closest_pair) {
      j["closest_pair"] = {{"robots", {plan.robots[report.closest_pair->a].name, plan.robots[report.closest_pair->b].name}},
                           {"gap", report.closest_pair->gap},
                           {"time", report.closest_pair->time}};
    }
    for (const PairGap& g : report.pair_gaps) {
      j["pairs"].push_back({{"robots", {plan.robots[g.a].name, plan.robots[g.b].name}}, {"gap", g.gap}, {"time", g.time}});
    }
    j["violations"] = nlohmann::ordered_json::array();
    for (const Violation& v : report.violations) {
      j["violations"].push_back({{"kind", to_string(v.kind)}, {"robots", v.robots}, {"time", v.time},
                                 {"where", {v.where.x, v.where.y}}, {"amount", v.amount},
                                 {"message", v.message}});
    }
    std::cout << j.dump(2) << "\n";
  } else {
    if (output.quiet && report.ok()) return 0;
    print_verify(report, plan, std::cout);
    std::cout << (report.ok() ? "OK: collision-free and within limits\n" : "FAILED\n");
  }
  return report.ok() ? 0 : 1;
}

}  // namespace cpsm::cli
