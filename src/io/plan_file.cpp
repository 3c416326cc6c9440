#include <cpsm/io/plan_file.hpp>

#include <cmath>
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

}  // namespace

std::string plan_to_json(const PlanFile& plan) {
  ordered o;
  o["format"] = plan.format;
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
  return o.dump(1) + "\n";
}

namespace {

struct JsonReader {
  std::string source;
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw PlanFormatError(fmt::format("{}: {}: {}", source, field, message));
  }
  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "expected a finite number");
    return v;
  }
  Vec2 point(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 2) fail(field, "expected a point [x, y]");
    return {number(j[0], field + "[0]"), number(j[1], field + "[1]")};
  }
  std::vector<Vec2> points(const json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "expected a list of points");
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < j.size(); ++i) out.push_back(point(j[i], fmt::format("{}[{}]", field, i)));
    return out;
  }
  const json& at(const json& j, const char* key, const std::string& field) const {
    if (!j.is_object() || !j.contains(key)) fail(field.empty() ? key : field + "." + key, "missing field");
    return j.at(key);
  }
};

}  // namespace

PlanFile plan_from_json(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw PlanFormatError(fmt::format("{}: JSON syntax error: {}", source, e.what()));
  }
  JsonReader in{source};
  PlanFile plan;
  if (!root.is_object()) in.fail("(root)", "expected an object");
  if (root.contains("format") && root["format"].is_string()) plan.format = root["format"];
  const json& b = in.at(root, "bounds", "");
  if (!b.is_array() || b.size() != 4) in.fail("bounds", "expected [xmin, ymin, xmax, ymax]");
  plan.workspace.bounds = {{in.number(b[0], "bounds[0]"), in.number(b[1], "bounds[1]")},
                           {in.number(b[2], "bounds[2]"), in.number(b[3], "bounds[3]")}};
  if (root.contains("boundary")) plan.workspace.boundary = in.points(root["boundary"], "boundary");
  if (root.contains("obstacles")) {
    const json& obs = root["obstacles"];
    if (!obs.is_array()) in.fail("obstacles", "expected a list");
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const std::string f = fmt::format("obstacles[{}]", i);
      const json& o = obs[i];
      const json& type = in.at(o, "type", f);
      if (type == "polygon") {
        plan.workspace.obstacles.push_back(PolygonShape{in.points(in.at(o, "points", f), f + ".points")});
      } else if (type == "circle") {
        plan.workspace.obstacles.push_back(CircleShape{in.point(in.at(o, "center", f), f + ".center"),
                                                       in.number(in.at(o, "radius", f), f + ".radius")});
      } else if (type == "rectangle") {
        plan.workspace.obstacles.push_back(RectangleShape{in.point(in.at(o, "min", f), f + ".min"),
                                                          in.point(in.at(o, "max", f), f + ".max")});
      } else {
        in.fail(f + ".type", "expected polygon, circle or rectangle");
      }
    }
  }
  const json& robots = in.at(root, "robots", "");
  if (!robots.is_array()) in.fail("robots", "expected a list");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string f = fmt::format("robots[{}]", i);
    const json& r = robots[i];
    PlanRobot robot;
    robot.name = r.contains("name") && r["name"].is_string() ? r["name"].get<std::string>()
                                                              : fmt::format("r{}", i + 1);
    robot.radius = r.contains("radius") ? in.number(r["radius"], f + ".radius") : 0.0;
    robot.max_speed = r.contains("max_speed") ? in.number(r["max_speed"], f + ".max_speed") : 1.0;
    if (r.contains("max_accel") && !r["max_accel"].is_null()) {
      robot.max_accel = in.number(r["max_accel"], f + ".max_accel");
    }
    robot.start = in.point(in.at(r, "start", f), f + ".start");
    robot.goal = in.point(in.at(r, "goal", f), f + ".goal");
    if (r.contains("path")) robot.path = in.points(r["path"], f + ".path");
    const json& traj = in.at(r, "trajectory", f);
    if (!traj.is_array() || traj.empty()) in.fail(f + ".trajectory", "expected a non-empty list of [t, x, y]");
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const std::string fk = fmt::format("{}.trajectory[{}]", f, k);
      if (!traj[k].is_array() || traj[k].size() != 3) in.fail(fk, "expected [t, x, y]");
      robot.trajectory.push_back({in.number(traj[k][0], fk + "[0]"),
                                  {in.number(traj[k][1], fk + "[1]"), in.number(traj[k][2], fk + "[2]")}});
    }
    if (r.contains("planner") && r["planner"].is_string()) robot.planner = r["planner"];
    if (r.contains("status") && r["status"].is_string()) robot.status = r["status"];
    if (r.contains("length") && r["length"].is_number()) robot.length = r["length"];
    // cpsm's own additions are read where well-formed and otherwise ignored, as other tools may
    // use those names differently.
    if (r.contains("pso") && r["pso"].is_object()) {
      const json& sweep = r["pso"];
      if (sweep.contains("best_m") && sweep["best_m"].is_number_integer()) robot.best_m = sweep["best_m"];
      if (sweep.contains("m") && sweep.contains("length") && sweep["m"].is_array() && sweep["length"].is_array() &&
          sweep["m"].size() == sweep["length"].size()) {
        for (std::size_t k = 0; k < sweep["m"].size(); ++k) {
          if (sweep["m"][k].is_number_integer() && sweep["length"][k].is_number()) {
            robot.pso_sweep.push_back({sweep["m"][k].get<int>(), sweep["length"][k].get<double>()});
          }
        }
      }
    }
    plan.robots.push_back(std::move(robot));
  }
  if (root.contains("makespan")) plan.makespan = in.number(root["makespan"], "makespan");
  if (root.contains("schedule") && root["schedule"].is_object()) {
    const json& sched = root["schedule"];
    if (sched.contains("kind") && sched["kind"].is_string()) plan.schedule = sched["kind"];
    if (sched.contains("note") && sched["note"].is_string()) plan.schedule_note = sched["note"];
    if (sched.contains("safe_time") && sched["safe_time"].is_number()) plan.safe_time = sched["safe_time"].get<double>();
  }
  if (root.contains("seed") && root["seed"].is_number_unsigned()) plan.seed = root["seed"].get<std::uint64_t>();
  return plan;
}

PlanFile load_plan(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw PlanFormatError(path + ": cannot open the file");
  std::ostringstream text;
  text << file.rdbuf();
  return plan_from_json(text.str(), path);
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  const std::filesystem::path target(path);
  std::filesystem::path temp = target;
  temp += ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write the file");
    out << contents;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temp, ignored);
      throw std::runtime_error(path + ": write failed");
    }
  }
  std::filesystem::rename(temp, target);
}

}  // namespace cpsm
