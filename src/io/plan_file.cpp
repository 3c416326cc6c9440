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
      if (!std::isfinite(kn.t) || std::abs(kn.t) > limits::kMaxTime) {
        out.add(fk + "[0]", fmt::format("expected a finite time within +-{:g}", limits::kMaxTime));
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

/// cpsm's `project` section names robots; a name that is not one of the plan's is malformed.
void check_robot_references(const json& root, const PlanFile& plan, const JsonReader& in) {
  if (!root.contains("project") || !root["project"].is_object()) return;
  std::set<std::string> names;
  for (const PlanRobot& r : plan.robots) names.insert(r.name);
  auto check = [&](const json& name, const std::string& field) {
    if (!name.is_string() || !names.count(name.get<std::string>())) {
      in.fail(field, fmt::format("names no robot of the plan ({})", name.dump()));
    }
  };
  const json& project = root["project"];
  auto each = [&](const char* list, auto&& f) {
    if (project.contains(list) && project[list].is_array()) {
      for (std::size_t i = 0; i < project[list].size(); ++i) f(project[list][i], fmt::format("project.{}[{}]", list, i));
    }
  };
  each("nodes", [&](const json& node, const std::string& f) {
    if (node.is_object() && node.contains("robots") && node["robots"].is_array()) {
      for (std::size_t k = 0; k < node["robots"].size(); ++k) check(node["robots"][k], fmt::format("{}.robots[{}]", f, k));
    }
  });
  each("activities", [&](const json& a, const std::string& f) {
    if (a.is_object() && a.contains("robot")) check(a["robot"], f + ".robot");
  });
  each("passing", [&](const json& p, const std::string& f) {
    if (p.is_object() && p.contains("robots") && p["robots"].is_array()) {
      for (std::size_t k = 0; k < p["robots"].size(); ++k) check(p["robots"][k], fmt::format("{}.robots[{}]", f, k));
    }
  });
  if (project.contains("critical_robot")) check(project["critical_robot"], "project.critical_robot");
}

/// cpsm's `project` section as written by plan_to_json; nothing where any part of it is not
/// (other tools may use the name differently).
std::optional<PlanProject> read_project(const json& j) {
  auto num = [](const json& v, double& out) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
    out = v.get<double>();
    return true;
  };
  auto str = [](const json& v, std::string& out) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
    return true;
  };
  auto pt = [&](const json& v, Vec2& out) { return v.is_array() && v.size() == 2 && num(v[0], out.x) && num(v[1], out.y); };
  auto strings = [&](const json& v, std::vector<std::string>& out) {
    if (!v.is_array()) return false;
    for (const json& e : v) {
      if (!str(e, out.emplace_back())) return false;
    }
    return true;
  };
  auto has = [](const json& o, std::initializer_list<const char*> keys) {
    if (!o.is_object()) return false;
    for (const char* k : keys) {
      if (!o.contains(k)) return false;
    }
    return true;
  };
  if (!has(j, {"nodes", "activities", "critical_path", "critical_robot", "project_time", "case5_corrected", "passing"}) ||
      !j["nodes"].is_array() || !j["activities"].is_array() || !j["passing"].is_array() || !j["case5_corrected"].is_boolean()) {
    return std::nullopt;
  }
  PlanProject p;
  if (j.contains("kind") && (!str(j["kind"], p.kind) || (p.kind != "nodes" && p.kind != "events"))) return std::nullopt;
  const bool events = p.kind == "events";
  for (const json& v : j["nodes"]) {
    PlanProject::Node& n = p.nodes.emplace_back();
    if (!has(v, {"name", "at", "robots", "ET", "LT"}) || !str(v["name"], n.name) || !pt(v["at"], n.at) ||
        !strings(v["robots"], n.robots) || !num(v["ET"], n.et) || !num(v["LT"], n.lt) ||
        (events && (!v.contains("place") || !str(v["place"], n.place)))) {
      return std::nullopt;
    }
  }
  for (const json& v : j["activities"]) {
    PlanProject::Activity& a = p.activities.emplace_back();
    if (!has(v, {"robot", "from", "to", "duration", "TF", "MLT_from"}) || !str(v["robot"], a.robot) ||
        !str(v["from"], a.from) || !str(v["to"], a.to) || !num(v["duration"], a.duration) ||
        !num(v["TF"], a.total_float) || !num(v["MLT_from"], a.mlt_from) ||
        (events && (!v.contains("wait") || !num(v["wait"], a.wait)))) {
      return std::nullopt;
    }
  }
  if (events) {
    if (!j.contains("orders") || !j["orders"].is_array()) return std::nullopt;
    for (const json& v : j["orders"]) {
      PlanProject::Order& o = p.orders.emplace_back();
      if (!has(v, {"from", "to", "lag"}) || !str(v["from"], o.from) || !str(v["to"], o.to) || !num(v["lag"], o.lag)) {
        return std::nullopt;
      }
    }
  }
  for (const json& v : j["passing"]) {
    PlanProject::Passing& q = p.passing.emplace_back();
    if (!has(v, {"robots", "at", "times", "forced"}) || !v["robots"].is_array() || v["robots"].size() != 2 ||
        !str(v["robots"][0], q.robots[0]) || !str(v["robots"][1], q.robots[1]) || !pt(v["at"], q.at) ||
        !v["times"].is_array() || v["times"].size() != 2 || !num(v["times"][0], q.times[0]) ||
        !num(v["times"][1], q.times[1]) || !v["forced"].is_boolean()) {
      return std::nullopt;
    }
    q.forced = v["forced"].get<bool>();
  }
  if (!strings(j["critical_path"], p.critical_path) || !str(j["critical_robot"], p.critical_robot) ||
      !num(j["project_time"], p.project_time)) {
    return std::nullopt;
  }
  p.case5_corrected = j["case5_corrected"].get<bool>();
  return p;
}

}  // namespace

namespace {

/// The 1-based line of a 1-based byte position.
std::size_t line_at(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(text.size(), byte > 0 ? byte - 1 : 0);
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

/// json::parse that refuses a key repeated in one object (JSON tools disagree on which one
/// wins, so a plan with one is ambiguous), naming the field.
json parse_strict(const std::string& text, const std::string& source) {
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key, path;
    std::set<std::string> keys;
  };
  struct Duplicate {
    std::string field;
  };
  std::vector<Frame> stack;
  auto child_path = [&]() -> std::string {
    if (stack.empty()) return "";
    const Frame& top = stack.back();
    if (top.array) return fmt::format("{}[{}]", top.path, top.index);
    return top.path.empty() ? top.key : top.path + "." + top.key;
  };
  auto element_done = [&] {
    if (!stack.empty() && stack.back().array) ++stack.back().index;
  };
  json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        Frame f;
        f.array = event == json::parse_event_t::array_start;
        f.path = child_path();
        stack.push_back(std::move(f));
        break;
      }
      case json::parse_event_t::key: {
        Frame& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) throw Duplicate{child_path()};
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, callback);
  } catch (const Duplicate& d) {
    throw PlanFormatError(fmt::format("{}: {}: the key appears twice in one object", source, d.field));
  } catch (const json::parse_error& e) {
    throw PlanFormatError(fmt::format("{}:{}: JSON syntax error: {}", source, line_at(text, e.byte), e.what()));
  } catch (const json::out_of_range& e) {
    // A number too large for a double ("1e400"): the message quotes it, so find its line.
    const std::string what = e.what();
    const auto open = what.find('\''), close = what.rfind('\'');
    const std::string literal = open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "";
    const auto at = literal.empty() ? std::string::npos : text.find(literal);
    throw PlanFormatError(fmt::format("{}{}: the number {} is out of the range of a double", source,
                                      at == std::string::npos ? "" : fmt::format(":{}", line_at(text, at + 1)),
                                      literal.empty() ? "(unknown)" : literal));
  } catch (const json::exception& e) {
    throw PlanFormatError(fmt::format("{}: {}", source, e.what()));
  }
}

}  // namespace

/// True when the text reads as a scenario (a YAML mapping with bounds, obstacles or robots at
/// its top level), so that a scenario given where a plan belongs gets a message that says so.
bool looks_like_scenario_yaml(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line(text.data() + start, end - start);
    for (const char* key : {"bounds:", "boundary:", "obstacles:", "robots:", "map:"}) {
      if (line.rfind(key, 0) == 0) return true;
    }
    start = end + 1;
  }
  return false;
}

constexpr const char* kScenarioNotPlan =
    "this is a scenario, not a plan: 'cpsm solve SCENARIO -o PLAN.json' makes the plan that "
    "'verify', 'simulate' and 'render' read";

PlanFile plan_from_json(const std::string& text, const std::string& source) {
  json root;
  try {
    root = parse_strict(text, source);
  } catch (const PlanFormatError&) {
    if (looks_like_scenario_yaml(text)) throw PlanFormatError(fmt::format("{}: {}", source, kScenarioNotPlan));
    throw;
  }
  JsonReader in{source};
  PlanFile plan;
  if (!root.is_object()) in.fail("(root)", "expected an object");
  if (!root.contains("format") && root.contains("robots") && root["robots"].is_array() && !root["robots"].empty() &&
      root["robots"][0].is_object() && !root["robots"][0].contains("trajectory")) {
    throw PlanFormatError(fmt::format("{}: {}", source, kScenarioNotPlan));
  }
  if (root.contains("format") && root["format"].is_string()) plan.format = root["format"];
  if (root.contains("cpsm_version") && root["cpsm_version"].is_string()) plan.cpsm_version = root["cpsm_version"];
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
    if (!r.is_object()) in.fail(f, "expected an object");
    if (r.contains("name") && !r["name"].is_string()) in.fail(f + ".name", "expected a string");
    robot.name = r.contains("name") ? r["name"].get<std::string>() : fmt::format("r{}", i + 1);
    robot.radius = r.contains("radius") ? in.number(r["radius"], f + ".radius") : 0.0;
    robot.max_speed = r.contains("max_speed") ? in.number(r["max_speed"], f + ".max_speed") : 1.0;
    if (r.contains("max_accel") && !r["max_accel"].is_null()) {
      robot.max_accel = in.number(r["max_accel"], f + ".max_accel");
    }
    robot.start = in.point(in.at(r, "start", f), f + ".start");
    robot.goal = in.point(in.at(r, "goal", f), f + ".goal");
    if (r.contains("max_accel") && !r["max_accel"].is_null() && !r["max_accel"].is_number()) {
      in.fail(f + ".max_accel", "expected null or a number");
    }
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
  if (const auto problems = plan_problems(plan, 1); !problems.empty()) {
    in.fail(problems.front().field, problems.front().message);
  }
  check_robot_references(root, plan, in);
  if (root.contains("project")) plan.project = read_project(root["project"]);
  if (root.contains("collision_free") && root["collision_free"].is_boolean()) {
    plan.collision_free = root["collision_free"].get<bool>();
  }
  return plan;
}

PlanFile load_plan(const std::string& path) {
  std::string text, why;
  if (!limits::read_input(path, text, why)) throw PlanFormatError(path + ": " + why);
  return plan_from_json(text, path);
}

void save_plan(const PlanFile& plan, const std::string& path) { write_file_atomically(path, plan_to_json(plan)); }

}  // namespace cpsm
