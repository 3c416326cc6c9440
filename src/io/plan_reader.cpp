// Reading the plan format (docs/FORMATS.md, "Plan"): strict JSON (no key twice in one object,
// nesting capped), only the keys the format describes, every field that decides safety present
// (a misspelt radius must not become radius 0), then plan_problems. Errors name the source, the
// line and the field.
#include <cpsm/geometry/limits.hpp>
#include <cpsm/io/plan_file.hpp>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

namespace cpsm {

using nlohmann::json;

namespace {

/// Deepest nesting of arrays and objects a plan may have (a plan needs 5: root, robots, a robot,
/// its trajectory, a knot); deeper input is refused before it costs memory.
constexpr std::size_t kMaxNesting = 32;

/// The 1-based line of a 1-based byte position.
std::size_t line_at(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(text.size(), byte > 0 ? byte - 1 : 0);
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

/// The field path of every parse event ("robots[2].radius"), as nlohmann's callback parser
/// reports them, for naming fields while parsing and for finding a field's line afterwards.
struct PathTracker {
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key, path;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  std::size_t keys_seen = 0;

  std::string child_path() const {
    if (stack.empty()) return "";
    const Frame& top = stack.back();
    if (top.array) return fmt::format("{}[{}]", top.path, top.index);
    return top.path.empty() ? top.key : top.path + "." + top.key;
  }
  void element_done() {
    if (!stack.empty() && stack.back().array) ++stack.back().index;
  }
  /// Follows one event; returns the path it concerns (the opened container's or the key's).
  std::string on(json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        Frame f;
        f.array = event == json::parse_event_t::array_start;
        f.path = child_path();
        stack.push_back(std::move(f));
        return stack.back().path;
      }
      case json::parse_event_t::key:
        stack.back().key = parsed.get<std::string>();
        ++keys_seen;
        return child_path();
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        element_done();
        return "";
      case json::parse_event_t::value:
        element_done();
        return "";
    }
    return "";
  }
};

/// Byte offsets of the object keys of a valid JSON text, in document order.
std::vector<std::size_t> key_offsets(const std::string& text) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    const std::size_t open = i;
    for (++i; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\') ++i;
    }
    std::size_t j = i + 1;
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\n' || text[j] == '\r')) ++j;
    if (j < text.size() && text[j] == ':') out.push_back(open);
  }
  return out;
}

/// The line of a field of a valid JSON text: of its key, or, for a list element or a field that
/// is not there, of the nearest enclosing key (an object's first key for the object itself).
/// 0 when none is found. Parses the text again: for error messages only.
std::size_t line_of(const std::string& text, const std::string& field) {
  std::vector<std::string> candidates{field};
  for (std::string f = field; !f.empty();) {
    const std::size_t cut = f.find_last_of(".[");
    f = cut == std::string::npos ? "" : f.substr(0, cut);
    if (!f.empty()) candidates.push_back(f);
  }
  std::map<std::string, std::size_t> key_index;  // candidate -> ordinal of its key (0-based)
  PathTracker tracker;
  json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    const bool opens = event == json::parse_event_t::object_start;
    const std::string path = tracker.on(event, parsed);
    if ((event == json::parse_event_t::key || opens) && !key_index.count(path) &&
        std::find(candidates.begin(), candidates.end(), path) != candidates.end()) {
      key_index[path] = event == json::parse_event_t::key ? tracker.keys_seen - 1 : tracker.keys_seen;
    }
    return true;
  };
  try {
    const json parsed = json::parse(text, callback);
    (void)parsed;
  } catch (const json::exception&) {
    return 0;
  }
  const std::vector<std::size_t> offsets = key_offsets(text);
  for (const std::string& c : candidates) {
    const auto it = key_index.find(c);
    if (it != key_index.end() && it->second < offsets.size()) return line_at(text, offsets[it->second] + 1);
  }
  return 0;
}

/// json::parse that refuses a key repeated in one object (JSON tools disagree on which one
/// wins, so a plan with one is ambiguous) and nesting deeper than kMaxNesting, naming the field.
json parse_strict(const std::string& text, const std::string& source) {
  struct Refused {
    std::string field, why;
  };
  PathTracker tracker;
  json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && !tracker.stack.back().keys.insert(parsed.get<std::string>()).second) {
      tracker.stack.back().key = parsed.get<std::string>();
      throw Refused{tracker.child_path(), "the key appears twice in one object"};
    }
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        tracker.stack.size() >= kMaxNesting) {
      throw Refused{tracker.child_path(), fmt::format("nested deeper than {} lists and objects", kMaxNesting)};
    }
    tracker.on(event, parsed);
    return true;
  };
  try {
    return json::parse(text, callback);
  } catch (const Refused& r) {
    throw PlanFormatError(fmt::format("{}: {}: {}", source, r.field.empty() ? "(root)" : r.field, r.why));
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

/// The keys of each object of the format (docs/FORMATS.md); `project` is cpsm's own section,
/// read where it has cpsm's layout and otherwise ignored (its keys are not checked).
const std::vector<std::string> kRootKeys{"format", "cpsm_version", "bounds", "boundary", "obstacles", "robots",
                                         "makespan", "schedule", "seed", "project", "collision_free"};
const std::vector<std::string> kRobotKeys{"name", "radius", "max_speed", "max_accel", "start", "goal", "path",
                                          "trajectory", "planner", "status", "length", "pso"};
const std::vector<std::string> kRequiredRobotKeys{"name", "radius", "max_speed", "max_accel", "start", "goal",
                                                  "trajectory"};
const std::vector<std::string> kScheduleKeys{"kind", "note", "safe_time"};
const std::vector<std::string> kPsoKeys{"best_m", "m", "length"};
const std::map<std::string, std::vector<std::string>> kShapeKeys{
    {"polygon", {"type", "points"}}, {"circle", {"type", "center", "radius"}}, {"rectangle", {"type", "min", "max"}}};

constexpr const char* kFormat = "cpsm-plan/1";

/// Levenshtein distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

/// Reads one plan text; every failure names the source, the line and the field.
struct JsonReader {
  const std::string& text;
  std::string source;

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    const std::size_t line = line_of(text, field);
    throw PlanFormatError(fmt::format("{}{}: {}: {}", source, line > 0 ? fmt::format(":{}", line) : "",
                                      field.empty() ? "(root)" : field, message));
  }
  std::string child(const std::string& field, const std::string& key) const {
    return field.empty() ? key : field + "." + key;
  }
  /// Refuses a key the format does not describe there (with the nearest one it does).
  void only(const json& object, const std::vector<std::string>& keys, const std::string& field) const {
    for (const auto& item : object.items()) {
      if (std::find(keys.begin(), keys.end(), item.key()) != keys.end()) continue;
      const auto nearest = std::min_element(keys.begin(), keys.end(), [&](const std::string& a, const std::string& b) {
        return edit_distance(item.key(), a) < edit_distance(item.key(), b);
      });
      const std::string hint = edit_distance(item.key(), *nearest) <= std::max<std::size_t>(2, item.key().size() / 3)
                                   ? fmt::format("did you mean '{}'? ", *nearest)
                                   : "";
      fail(child(field, item.key()), fmt::format("unknown key ({}the keys here are {})", hint, joined(keys)));
    }
  }
  void required(const json& object, const std::vector<std::string>& keys, const std::string& field) const {
    for (const std::string& k : keys) {
      if (!object.contains(k)) fail(child(field, k), "missing field (the plan must state it: it decides safety)");
    }
  }
  const json& object(const json& j, const std::string& field) const {
    if (!j.is_object()) fail(field, "expected an object");
    return j;
  }
  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "expected a finite number");
    return v;
  }
  std::string string(const json& j, const std::string& field) const {
    if (!j.is_string()) fail(field, "expected a string");
    return j.get<std::string>();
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
  const json& list(const json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "expected a list");
    return j;
  }
};

Shape read_shape(const json& o, const std::string& f, const JsonReader& in) {
  in.object(o, f);
  in.only(o, {"type", "points", "center", "radius", "min", "max"}, f);
  in.required(o, {"type"}, f);
  const std::string type = in.string(o["type"], f + ".type");
  const auto keys = kShapeKeys.find(type);
  if (keys == kShapeKeys.end()) in.fail(f + ".type", "expected polygon, circle or rectangle");
  in.only(o, keys->second, f);
  in.required(o, keys->second, f);
  if (type == "polygon") return PolygonShape{in.points(o["points"], f + ".points")};
  if (type == "circle") return CircleShape{in.point(o["center"], f + ".center"), in.number(o["radius"], f + ".radius")};
  return RectangleShape{in.point(o["min"], f + ".min"), in.point(o["max"], f + ".max")};
}

/// cpsm's PSO sweep of one robot (the paper's Fig. 2).
void read_pso(const json& sweep, const std::string& f, const JsonReader& in, PlanRobot& robot) {
  in.object(sweep, f);
  in.only(sweep, kPsoKeys, f);
  if (sweep.contains("best_m")) {
    if (!sweep["best_m"].is_number_integer()) in.fail(f + ".best_m", "expected an integer");
    robot.best_m = sweep["best_m"].get<int>();
  }
  if (sweep.contains("m") != sweep.contains("length")) in.fail(f, "expected both m and length");
  if (!sweep.contains("m")) return;
  const json& ms = in.list(sweep["m"], f + ".m");
  const json& lengths = in.list(sweep["length"], f + ".length");
  if (ms.size() != lengths.size()) in.fail(f + ".length", "expected as many lengths as values of m");
  for (std::size_t k = 0; k < ms.size(); ++k) {
    if (!ms[k].is_number_integer()) in.fail(fmt::format("{}.m[{}]", f, k), "expected an integer");
    robot.pso_sweep.push_back({ms[k].get<int>(), in.number(lengths[k], fmt::format("{}.length[{}]", f, k))});
  }
}

PlanRobot read_robot(const json& r, const std::string& f, const JsonReader& in) {
  in.object(r, f);
  in.only(r, kRobotKeys, f);
  in.required(r, kRequiredRobotKeys, f);
  PlanRobot robot;
  robot.name = in.string(r["name"], f + ".name");
  robot.radius = in.number(r["radius"], f + ".radius");
  robot.max_speed = in.number(r["max_speed"], f + ".max_speed");
  if (!r["max_accel"].is_null()) robot.max_accel = in.number(r["max_accel"], f + ".max_accel");
  robot.start = in.point(r["start"], f + ".start");
  robot.goal = in.point(r["goal"], f + ".goal");
  if (r.contains("path")) robot.path = in.points(r["path"], f + ".path");
  const json& traj = r["trajectory"];
  if (!traj.is_array() || traj.empty()) in.fail(f + ".trajectory", "expected a non-empty list of [t, x, y]");
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const std::string fk = fmt::format("{}.trajectory[{}]", f, k);
    if (!traj[k].is_array() || traj[k].size() != 3) in.fail(fk, "expected [t, x, y]");
    robot.trajectory.push_back({in.number(traj[k][0], fk + "[0]"),
                                {in.number(traj[k][1], fk + "[1]"), in.number(traj[k][2], fk + "[2]")}});
  }
  if (r.contains("planner")) robot.planner = in.string(r["planner"], f + ".planner");
  if (r.contains("status")) robot.status = in.string(r["status"], f + ".status");
  if (r.contains("length")) robot.length = in.number(r["length"], f + ".length");
  if (r.contains("pso")) read_pso(r["pso"], f + ".pso", in, robot);
  return robot;
}

/// The format's own keys at the top level: the format, the workspace, the robots.
void read_scene(const json& root, const JsonReader& in, PlanFile& plan) {
  in.object(root, "");
  in.only(root, kRootKeys, "");
  in.required(root, {"format"}, "");
  plan.format = in.string(root["format"], "format");
  if (plan.format != kFormat) {
    in.fail("format", fmt::format("'{}' is not a format this reader knows (expected '{}')", plan.format, kFormat));
  }
  in.required(root, {"bounds", "obstacles", "robots"}, "");
  if (root.contains("cpsm_version")) plan.cpsm_version = in.string(root["cpsm_version"], "cpsm_version");
  const json& b = root["bounds"];
  if (!b.is_array() || b.size() != 4) in.fail("bounds", "expected [xmin, ymin, xmax, ymax]");
  plan.workspace.bounds = {{in.number(b[0], "bounds[0]"), in.number(b[1], "bounds[1]")},
                           {in.number(b[2], "bounds[2]"), in.number(b[3], "bounds[3]")}};
  if (root.contains("boundary")) plan.workspace.boundary = in.points(root["boundary"], "boundary");
  const json& obstacles = in.list(root["obstacles"], "obstacles");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    plan.workspace.obstacles.push_back(read_shape(obstacles[i], fmt::format("obstacles[{}]", i), in));
  }
  const json& robots = in.list(root["robots"], "robots");
  if (robots.size() > limits::kMaxRobots) {
    in.fail("robots", fmt::format("{} robots: at most {} are accepted", robots.size(), limits::kMaxRobots));
  }
  for (std::size_t i = 0; i < robots.size(); ++i) plan.robots.push_back(read_robot(robots[i], fmt::format("robots[{}]", i), in));
}

/// What cpsm adds: the makespan, the schedule, the seed, collision_free.
void read_additions(const json& root, const JsonReader& in, PlanFile& plan) {
  if (root.contains("makespan")) plan.makespan = in.number(root["makespan"], "makespan");
  if (root.contains("schedule")) {
    const json& sched = in.object(root["schedule"], "schedule");
    in.only(sched, kScheduleKeys, "schedule");
    if (sched.contains("kind")) plan.schedule = in.string(sched["kind"], "schedule.kind");
    if (sched.contains("note")) plan.schedule_note = in.string(sched["note"], "schedule.note");
    if (sched.contains("safe_time")) plan.safe_time = in.number(sched["safe_time"], "schedule.safe_time");
  }
  if (root.contains("seed")) {
    if (!root["seed"].is_number_unsigned()) in.fail("seed", "expected an integer >= 0");
    plan.seed = root["seed"].get<std::uint64_t>();
  }
  if (root.contains("collision_free")) {
    if (!root["collision_free"].is_boolean()) in.fail("collision_free", "expected true or false");
    plan.collision_free = root["collision_free"].get<bool>();
  }
}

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
  auto names_in = [&](const json& o, const char* key, const std::string& f) {
    if (o.is_object() && o.contains(key) && o[key].is_array()) {
      for (std::size_t k = 0; k < o[key].size(); ++k) check(o[key][k], fmt::format("{}.{}[{}]", f, key, k));
    }
  };
  each("nodes", [&](const json& node, const std::string& f) { names_in(node, "robots", f); });
  each("activities", [&](const json& a, const std::string& f) {
    if (a.is_object() && a.contains("robot")) check(a["robot"], f + ".robot");
  });
  each("passing", [&](const json& p, const std::string& f) { names_in(p, "robots", f); });
  if (project.contains("critical_robot")) check(project["critical_robot"], "project.critical_robot");
}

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

/// A JSON scenario (robots without trajectories, no format) given where a plan belongs.
bool looks_like_scenario_json(const json& root) {
  return root.is_object() && !root.contains("format") && root.contains("robots") && root["robots"].is_array() &&
         !root["robots"].empty() && root["robots"][0].is_object() && !root["robots"][0].contains("trajectory");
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

constexpr const char* kScenarioNotPlan =
    "this is a scenario, not a plan: 'cpsm solve SCENARIO -o PLAN.json' makes the plan that "
    "'verify', 'simulate' and 'render' read";

}  // namespace

PlanFile plan_from_json(const std::string& text, const std::string& source) {
  json root;
  try {
    root = parse_strict(text, source);
  } catch (const PlanFormatError&) {
    if (looks_like_scenario_yaml(text)) throw PlanFormatError(fmt::format("{}: {}", source, kScenarioNotPlan));
    throw;
  }
  if (looks_like_scenario_json(root)) throw PlanFormatError(fmt::format("{}: {}", source, kScenarioNotPlan));
  const JsonReader in{text, source};
  PlanFile plan;
  read_scene(root, in, plan);
  read_additions(root, in, plan);
  if (const auto problems = plan_problems(plan, 1); !problems.empty()) {
    in.fail(problems.front().field, problems.front().message);
  }
  check_robot_references(root, plan, in);
  if (root.contains("project")) plan.project = read_project(root["project"]);
  return plan;
}

PlanFile load_plan(const std::string& path) {
  std::string text, why;
  if (!limits::read_input(path, text, why)) throw PlanFormatError(path + ": " + why);
  return plan_from_json(text, path);
}

}  // namespace cpsm
