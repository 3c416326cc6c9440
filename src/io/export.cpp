// Exports of a plan: CSV samples and libMultiRobotPlanning's schedule YAML (see the header).
#include <cpsm/io/export.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace cpsm {

namespace {

struct Sample {
  Vec2 p;
  double heading = 0.0, speed = 0.0;
};

/// The state at `t` on a trajectory, walking forward from `segment` (the index of the knot that
/// starts the segment under way, kept between calls since times only grow).
Sample sample(const Trajectory& tr, double t, std::size_t& segment, double& heading) {
  while (segment + 1 < tr.size() && tr[segment + 1].t <= t) {
    const Vec2 d = tr[segment + 1].p - tr[segment].p;
    if (d.x != 0 || d.y != 0) heading = std::atan2(d.y, d.x);
    ++segment;
  }
  if (tr.empty()) return {};
  if (t < tr.front().t || segment + 1 >= tr.size()) return {tr[segment].p, heading, 0.0};
  const Knot& a = tr[segment];
  const Knot& b = tr[segment + 1];
  const Vec2 d = b.p - a.p;
  const double dt = b.t - a.t;
  if (dt <= 0 || (d.x == 0 && d.y == 0)) return {a.p, heading, 0.0};
  const double u = (t - a.t) / dt;
  return {a.p + d * u, std::atan2(d.y, d.x), std::hypot(d.x, d.y) / dt};
}

/// The heading before any motion: that of the first motion, 0 for a robot that never moves.
double first_heading(const Trajectory& tr) {
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    const Vec2 d = tr[k + 1].p - tr[k].p;
    if (d.x != 0 || d.y != 0) return std::atan2(d.y, d.x);
  }
  return 0.0;
}

}  // namespace

std::string trajectories_csv(const PlanFile& plan, double step) {
  if (!(step > 0) || !std::isfinite(step)) throw std::invalid_argument("the CSV time step must be > 0");
  const double end = plan.makespan;
  const double steps = std::floor(end / step) + 2;
  if (steps * static_cast<double>(plan.robots.size()) > static_cast<double>(kMaxCsvRows)) {
    throw std::invalid_argument(fmt::format("a step of {:g} over a makespan of {:g} gives more than {} rows: take a "
                                            "larger step",
                                            step, end, kMaxCsvRows));
  }
  std::string out = "time,robot,x,y,heading,speed\n";
  std::vector<std::size_t> segment(plan.robots.size(), 0);
  std::vector<double> heading(plan.robots.size());
  for (std::size_t r = 0; r < plan.robots.size(); ++r) heading[r] = first_heading(plan.robots[r].trajectory);
  const nlohmann::json names = [&] {
    nlohmann::json n = nlohmann::json::array();
    for (const PlanRobot& r : plan.robots) {
      // RFC 4180: a name holding a comma, a quote or a line break is quoted, quotes doubled.
      std::string q = r.name;
      if (q.find_first_of(",\"\r\n") != std::string::npos) {
        std::string e = "\"";
        for (char c : q) e += c == '"' ? std::string("\"\"") : std::string(1, c);
        q = e + "\"";
      }
      n.push_back(q);
    }
    return n;
  }();
  for (long long k = 0;; ++k) {
    double t = static_cast<double>(k) * step;
    const bool last = t >= end;
    if (last) t = end;
    for (std::size_t r = 0; r < plan.robots.size(); ++r) {
      const Sample s = sample(plan.robots[r].trajectory, t, segment[r], heading[r]);
      out += fmt::format("{:.10g},{},{:.10g},{:.10g},{:.10g},{:.10g}\n", t, names[r].get<std::string>(), s.p.x, s.p.y, s.heading, s.speed);
    }
    if (last) break;
  }
  return out;
}

std::string schedule_mrp_yaml(const PlanFile& plan, double runtime) {
  double cost = 0;
  for (const PlanRobot& r : plan.robots) cost += r.trajectory.empty() ? 0.0 : r.trajectory.back().t;
  std::string out = fmt::format("statistics:\n  cost: {}\n  makespan: {}\n  runtime: {}\n  planner: cpsm\n",
                                cost, plan.makespan, runtime);
  out += "schedule:\n";
  for (const PlanRobot& r : plan.robots) {
    out += fmt::format("  {}:\n", nlohmann::json(r.name).dump());
    for (const Knot& k : r.trajectory) out += fmt::format("    - x: {}\n      y: {}\n      t: {}\n", k.p.x, k.p.y, k.t);
  }
  return out;
}

}  // namespace cpsm
