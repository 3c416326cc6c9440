#include <cpsm/geometry/limits.hpp>
#include <cpsm/io/output.hpp>
#include <cpsm/io/plan_file.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cpsm {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

namespace {

ordered point(Vec2 p) { return ordered::array({p.x, p.y}); }
ordered points(const std::vector<Vec2>& ps) {
  ordered a = ordered::array();
  for (const Vec2& p : ps) a.push_back(point(p));
  return a;
}

ordered shape_json(const Shape& shape) {
  ordered o;
  if (const auto* poly = std::get_if<PolygonShape>(&shape)) {
    o["type"] = "polygon";
    o["points"] = points(poly->points);
  } else if (const auto* c = std::get_if<CircleShape>(&shape)) {
    o["type"] = "circle";
    o["center"] = point(c->center);
    o["radius"] = c->radius;
  } else {
    const auto& r = std::get<RectangleShape>(shape);
    o["type"] = "rectangle";
    o["min"] = point(r.min);
    o["max"] = point(r.max);
  }
  return o;
}

ordered project_json(const PlanProject& project) {
  ordered pj;
  const bool events = project.kind == "events";
  pj["kind"] = project.kind;
  pj["nodes"] = ordered::array();
  for (const PlanProject::Node& v : project.nodes) {
    ordered node{{"name", v.name}, {"at", point(v.at)}, {"robots", v.robots}, {"ET", v.et}, {"LT", v.lt}};
    if (events) node["place"] = v.place;
    pj["nodes"].push_back(node);
  }
  pj["activities"] = ordered::array();
  for (const PlanProject::Activity& a : project.activities) {
    ordered act{{"robot", a.robot}, {"from", a.from}, {"to", a.to}, {"duration", a.duration},
                {"TF", a.total_float}, {"MLT_from", a.mlt_from}};
    if (events) act["wait"] = a.wait;
    pj["activities"].push_back(act);
  }
  if (events) {
    pj["orders"] = ordered::array();
    for (const PlanProject::Order& o : project.orders) pj["orders"].push_back({{"from", o.from}, {"to", o.to}, {"lag", o.lag}});
  }
  pj["critical_path"] = project.critical_path;
  pj["critical_robot"] = project.critical_robot;
  pj["project_time"] = project.project_time;
  pj["case5_corrected"] = project.case5_corrected;
  pj["passing"] = ordered::array();
  for (const PlanProject::Passing& p : project.passing) {
    pj["passing"].push_back({{"robots", {p.robots[0], p.robots[1]}},
                             {"at", point(p.at)},
                             {"times", {p.times[0], p.times[1]}},
                             {"forced", p.forced}});
  }
  return pj;
}

}  // namespace

namespace {

/// Collects problems up to a cap; `number` and `point` check finiteness and the ranges.
struct ProblemList {
  std::vector<PlanProblem> list;
  std::size_t cap;
  bool full() const { return list.size() >= cap; }
  void add(std::string field, std::string message) {
    if (!full()) list.push_back({std::move(field), std::move(message)});
  }
  bool coordinate(double v, const std::string& field) {
    if (!std::isfinite(v)) {
      add(field, "expected a finite number");
      return false;
    }
    if (std::abs(v) > limits::kMaxCoordinate) {
      add(field, fmt::format("{} is beyond the supported range of +-{:g}", v, limits::kMaxCoordinate));
      return false;
    }
    return true;
  }
  bool point(Vec2 p, const std::string& field) {
    const bool x = coordinate(p.x, field + "[0]");
    const bool y = coordinate(p.y, field + "[1]");
    return x && y;
  }
  void ring(const Ring& ring, const std::string& field) {
    bool finite = true;
    for (std::size_t i = 0; i < ring.size(); ++i) finite = point(ring[i], fmt::format("{}[{}]", field, i)) && finite;
    if (ring.size() < 3) {
      add(field, "a polygon needs at least three points");
    } else if (finite && !is_simple(ring)) {
      add(field, "the polygon is not simple (it intersects itself, has repeated points or no area)");
    }
  }
};

}  // namespace

std::vector<PlanProblem> plan_problems(const PlanFile& plan, std::size_t max_problems) {
  ProblemList out{{}, std::max<std::size_t>(1, max_problems)};
  const Box& b = plan.workspace.bounds;
  const bool bounds_ok = out.point(b.min, "bounds.min") && out.point(b.max, "bounds.max");
  if (bounds_ok && !(b.min.x < b.max.x && b.min.y < b.max.y)) {
    out.add("bounds", "inverted or empty bounds: expected xmin < xmax and ymin < ymax");
  }
  SceneScale scene = scene_scale(plan.workspace);
  if (plan.workspace.boundary) out.ring(*plan.workspace.boundary, "boundary");
  for (std::size_t i = 0; i < plan.workspace.obstacles.size() && !out.full(); ++i) {
    const std::string f = fmt::format("obstacles[{}]", i);
    const Shape& shape = plan.workspace.obstacles[i];
    if (const auto* poly = std::get_if<PolygonShape>(&shape)) {
      out.ring(poly->points, f + ".points");
    } else if (const auto* c = std::get_if<CircleShape>(&shape)) {
      out.point(c->center, f + ".center");
      if (out.coordinate(c->radius, f + ".radius") && !(c->radius > 0)) out.add(f + ".radius", "the radius must be > 0");
    } else {
      const auto& r = std::get<RectangleShape>(shape);
      if (out.point(r.min, f + ".min") && out.point(r.max, f + ".max") &&
          !(r.min.x < r.max.x && r.min.y < r.max.y)) {
        out.add(f, "min must be below and left of max");
      }
    }
  }
  if (plan.robots.empty()) out.add("robots", "no robots");
  if (plan.robots.size() > limits::kMaxRobots) {
    out.add("robots", fmt::format("{} robots: at most {} are accepted", plan.robots.size(), limits::kMaxRobots));
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < plan.robots.size() && !out.full(); ++i) {
    const PlanRobot& r = plan.robots[i];
    const std::string f = fmt::format("robots[{}]", i);
    if (const std::string why = limits::name_problem(r.name); !why.empty()) {
      out.add(f + ".name", why);
    } else if (!names.insert(r.name).second) {
      out.add(f + ".name", fmt::format("two robots are named '{}'", r.name));
    }
    if (out.coordinate(r.radius, f + ".radius")) {
      if (r.radius < 0) out.add(f + ".radius", "the radius must be >= 0");
      scene.add_length(r.radius);
    }
    if (!std::isfinite(r.max_speed) || r.max_speed < limits::kMinRate || r.max_speed > limits::kMaxRate) {
      out.add(f + ".max_speed", fmt::format("expected a speed in [{:g}, {:g}]", limits::kMinRate, limits::kMaxRate));
    }
    if (r.max_accel && (!std::isfinite(*r.max_accel) || *r.max_accel < 0 || *r.max_accel > limits::kMaxRate)) {
      out.add(f + ".max_accel", fmt::format("expected null or an acceleration in [0, {:g}]", limits::kMaxRate));
    }
    if (out.point(r.start, f + ".start")) scene.add(r.start);
    if (out.point(r.goal, f + ".goal")) scene.add(r.goal);
    for (std::size_t k = 0; k < r.path.size(); ++k) out.point(r.path[k], fmt::format("{}.path[{}]", f, k));
    if (r.trajectory.empty()) out.add(f + ".trajectory", "the trajectory is empty");
    for (std::size_t k = 0; k < r.trajectory.size() && !out.full(); ++k) {
      const Knot& kn = r.trajectory[k];
      const std::string fk = fmt::format("{}.trajectory[{}]", f, k);
      if (!std::isfinite(kn.t) || kn.t < 0 || kn.t > limits::kMaxTime) {
        out.add(fk + "[0]", fmt::format("expected a finite time in [0, {:g}]", limits::kMaxTime));
      } else if (k > 0 && std::isfinite(r.trajectory[k - 1].t) && kn.t < r.trajectory[k - 1].t) {
        out.add(fk + "[0]", fmt::format("time decreases ({} after {})", kn.t, r.trajectory[k - 1].t));
      }
      if (out.coordinate(kn.p.x, fk + "[1]") && out.coordinate(kn.p.y, fk + "[2]")) scene.add(kn.p);
    }
  }
  if (!std::isfinite(plan.makespan)) out.add("makespan", "expected a finite number");
  if (plan.safe_time && !(std::isfinite(*plan.safe_time) && *plan.safe_time >= 0)) {
    out.add("schedule.safe_time", "expected a finite number >= 0");
  }
  if (out.list.empty() && scene.extent() > 0 &&
      scene.magnitude > limits::kMaxMagnitudeOverExtent * scene.extent()) {
    out.add("(coordinates)", fmt::format("coordinates up to {:g} for a scene {:g} across: doubles cannot resolve "
                                         "its features there (at most {:g} times the extent); move it nearer the origin",
                                         scene.magnitude, scene.extent(), limits::kMaxMagnitudeOverExtent));
  }
  return out.list;
}

std::string plan_to_json(const PlanFile& plan) {
  ordered o;
  o["format"] = plan.format;
  if (!plan.cpsm_version.empty()) o["cpsm_version"] = plan.cpsm_version;
  const Box& b = plan.workspace.bounds;
  o["bounds"] = ordered::array({b.min.x, b.min.y, b.max.x, b.max.y});
  if (plan.workspace.boundary) o["boundary"] = points(*plan.workspace.boundary);
  o["obstacles"] = ordered::array();
  for (const Shape& s : plan.workspace.obstacles) o["obstacles"].push_back(shape_json(s));
  o["robots"] = ordered::array();
  for (const PlanRobot& r : plan.robots) {
    ordered j;
    j["name"] = r.name;
    j["radius"] = r.radius;
    j["max_speed"] = r.max_speed;
    j["max_accel"] = r.max_accel ? ordered(*r.max_accel) : ordered(nullptr);
    j["start"] = point(r.start);
    j["goal"] = point(r.goal);
    j["path"] = points(r.path);
    ordered traj = ordered::array();
    for (const Knot& k : r.trajectory) traj.push_back(ordered::array({k.t, k.p.x, k.p.y}));
    j["trajectory"] = std::move(traj);
    if (!r.planner.empty()) j["planner"] = r.planner;
    if (!r.status.empty()) j["status"] = r.status;
    j["length"] = r.length;
    if (!r.pso_sweep.empty()) {
      ordered sweep;
      sweep["best_m"] = r.best_m;
      ordered ms = ordered::array(), ls = ordered::array();
      for (const auto& [m, len] : r.pso_sweep) {
        ms.push_back(m);
        ls.push_back(len);
      }
      sweep["m"] = std::move(ms);
      sweep["length"] = std::move(ls);
      j["pso"] = std::move(sweep);
    }
    o["robots"].push_back(std::move(j));
  }
  o["makespan"] = plan.makespan;
  if (!plan.schedule.empty()) {
    o["schedule"] = {{"kind", plan.schedule}, {"note", plan.schedule_note}};
    if (plan.safe_time) o["schedule"]["safe_time"] = *plan.safe_time;
  }
  if (plan.seed) o["seed"] = *plan.seed;
  if (plan.project) o["project"] = project_json(*plan.project);
  if (plan.collision_free) o["collision_free"] = *plan.collision_free;
  return o.dump(1) + "\n";
}

void save_plan(const PlanFile& plan, const std::string& path) { write_file_atomically(path, plan_to_json(plan)); }

}  // namespace cpsm
