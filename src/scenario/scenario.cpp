#include <cpsm/geometry/environment.hpp>
#include <cpsm/geometry/limits.hpp>
#include <cpsm/scenario/map_import.hpp>
#include <cpsm/scenario/scenario.hpp>

#include "yaml_strict.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // Boost.Geometry's R-tree, GCC 12
#endif

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

namespace cpsm {

ScenarioError::ScenarioError(std::string file, std::string field, int line,
                             const std::string& message)
    : std::runtime_error(fmt::format("{}{}: {}{}", file, line > 0 ? fmt::format(":{}", line) : "",
                                     field.empty() ? "" : field + ": ", message)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(message),
      line_(line) {}

const char* to_string(PlannerMethod method) {
  switch (method) {
    case PlannerMethod::kAuto: return "auto";
    case PlannerMethod::kPso: return "pso";
    case PlannerMethod::kVisibility: return "visibility";
  }
  return "?";
}

const char* to_string(CoordinationMethod method) {
  switch (method) {
    case CoordinationMethod::kAuto: return "auto";
    case CoordinationMethod::kCpsm: return "cpsm";
    case CoordinationMethod::kSpaceTime: return "space-time";
  }
  return "?";
}

std::optional<CoordinationMethod> coordination_method_from_string(const std::string& text) {
  if (text == "auto") return CoordinationMethod::kAuto;
  if (text == "cpsm") return CoordinationMethod::kCpsm;
  if (text == "space-time") return CoordinationMethod::kSpaceTime;
  return std::nullopt;
}

std::optional<PlannerMethod> planner_method_from_string(const std::string& text) {
  if (text == "auto") return PlannerMethod::kAuto;
  if (text == "pso") return PlannerMethod::kPso;
  if (text == "visibility") return PlannerMethod::kVisibility;
  return std::nullopt;
}

namespace {

/// Lines of the fields read, so that checks made after parsing can still name a line.
using LineMap = std::map<std::string, int>;

class Reader {
 public:
  Reader(std::string source, LineMap& lines) : source_(std::move(source)), lines_(lines) {}

  [[noreturn]] void fail(const std::string& field, const YAML::Node& node,
                         const std::string& message) const {
    throw ScenarioError(source_, field, line_of(node), message);
  }
  static int line_of(const YAML::Node& node) {
    if (!node.IsDefined()) return 0;
    const YAML::Mark mark = node.Mark();
    return mark.line >= 0 ? mark.line + 1 : 0;
  }
  void remember(const std::string& field, const YAML::Node& node) {
    lines_[field] = line_of(node);
  }

  void require_map(const std::string& field, const YAML::Node& node) const {
    if (!node.IsMap()) fail(field, node, "expected a mapping");
  }
  void reject_unknown(const std::string& field, const YAML::Node& node,
                      std::initializer_list<const char*> known) const {
    for (const auto& item : node) {
      const std::string key = item.first.as<std::string>();
      bool ok = false;
      for (const char* k : known) ok = ok || key == k;
      if (!ok) {
        fail(field.empty() ? key : field + "." + key, item.first, "unknown field");
      }
    }
  }

  double number(const std::string& field, const YAML::Node& node) {
    remember(field, node);
    if (!node.IsScalar()) fail(field, node, "expected a number");
    // A quoted scalar ("10") is a string, in YAML as in JSON: not a number.
    if (node.Tag() != "?") fail(field, node, fmt::format("expected a number, got the string \"{}\"", node.Scalar()));
    double value;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, node, fmt::format("expected a number, got '{}'", node.Scalar()));
    }
    if (!std::isfinite(value)) fail(field, node, "expected a finite number");
    return value;
  }
  /// A coordinate or a length: finite and within limits::kMaxCoordinate.
  double coordinate(const std::string& field, const YAML::Node& node) {
    const double value = number(field, node);
    if (std::abs(value) > limits::kMaxCoordinate) {
      fail(field, node, fmt::format("{} is beyond the supported range of +-{:g}", value, limits::kMaxCoordinate));
    }
    return value;
  }
  /// A speed or an acceleration within [lowest, limits::kMaxRate].
  double rate(const std::string& field, const YAML::Node& node, double lowest, const char* what) {
    const double value = number(field, node);
    if (!(value >= lowest && value <= limits::kMaxRate)) {
      fail(field, node, fmt::format("{} must be in [{:g}, {:g}]", what, lowest, limits::kMaxRate));
    }
    return value;
  }
  long long integer(const std::string& field, const YAML::Node& node) {
    const double value = number(field, node);
    if (value != std::floor(value) || std::abs(value) > 9e15) {
      fail(field, node, "expected a whole number");
    }
    return static_cast<long long>(value);
  }
  Vec2 point(const std::string& field, const YAML::Node& node) {
    remember(field, node);
    if (!node.IsSequence() || node.size() != 2) {
      fail(field, node, "expected a point [x, y] of two finite numbers");
    }
    return {coordinate(field + "[0]", node[0]), coordinate(field + "[1]", node[1])};
  }
  Ring ring(const std::string& field, const YAML::Node& node) {
    remember(field, node);
    if (!node.IsSequence()) fail(field, node, "expected a list of points");
    Ring out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(point(fmt::format("{}[{}]", field, i), node[i]));
    }
    if (out.size() < 3) fail(field, node, "a polygon needs at least three points");
    if (!is_simple(out)) {
      fail(field, node, "the polygon is not simple (it intersects itself or has repeated points)");
    }
    return out;
  }
  std::string string(const std::string& field, const YAML::Node& node) {
    remember(field, node);
    if (!node.IsScalar()) fail(field, node, "expected a string");
    return node.Scalar();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
  LineMap& lines_;
};

Shape read_obstacle(Reader& in, const std::string& field, const YAML::Node& node) {
  in.require_map(field, node);
  in.remember(field, node);
  if (node.size() != 1) {
    in.fail(field, node, "expected exactly one of polygon, circle, rectangle");
  }
  if (node["polygon"]) return PolygonShape{in.ring(field + ".polygon", node["polygon"])};
  if (const YAML::Node c = node["circle"]) {
    const std::string f = field + ".circle";
    in.require_map(f, c);
    in.reject_unknown(f, c, {"center", "radius"});
    if (!c["center"]) in.fail(f + ".center", c, "missing field");
    if (!c["radius"]) in.fail(f + ".radius", c, "missing field");
    CircleShape circle{in.point(f + ".center", c["center"]), in.coordinate(f + ".radius", c["radius"])};
    if (circle.radius <= 0) in.fail(f + ".radius", c["radius"], "the radius must be > 0");
    return circle;
  }
  if (const YAML::Node r = node["rectangle"]) {
    const std::string f = field + ".rectangle";
    in.require_map(f, r);
    in.reject_unknown(f, r, {"min", "max"});
    if (!r["min"]) in.fail(f + ".min", r, "missing field");
    if (!r["max"]) in.fail(f + ".max", r, "missing field");
    RectangleShape rect{in.point(f + ".min", r["min"]), in.point(f + ".max", r["max"])};
    if (!(rect.min.x < rect.max.x && rect.min.y < rect.max.y)) {
      in.fail(f, r, "min must be below and left of max");
    }
    return rect;
  }
  in.fail(field, node, "expected exactly one of polygon, circle, rectangle");
}

Robot read_robot(Reader& in, const std::string& field, const YAML::Node& node, std::size_t index) {
  in.require_map(field, node);
  in.remember(field, node);
  in.reject_unknown(field, node,
                    {"name", "start", "goal", "radius", "max_speed", "max_accel", "path"});
  Robot robot;
  robot.name = node["name"] ? in.string(field + ".name", node["name"])
                            : fmt::format("r{}", index + 1);
  if (const std::string why = limits::name_problem(robot.name); !why.empty()) {
    in.fail(field + ".name", node["name"], why);
  }
  if (!node["start"]) in.fail(field + ".start", node, "missing field");
  if (!node["goal"]) in.fail(field + ".goal", node, "missing field");
  robot.start = in.point(field + ".start", node["start"]);
  robot.goal = in.point(field + ".goal", node["goal"]);
  if (node["radius"]) {
    robot.radius = in.coordinate(field + ".radius", node["radius"]);
    if (robot.radius < 0) in.fail(field + ".radius", node["radius"], "the radius must be >= 0");
  }
  if (node["max_speed"]) {
    const double v = in.number(field + ".max_speed", node["max_speed"]);
    if (!(v > 0)) in.fail(field + ".max_speed", node["max_speed"], "the speed must be > 0");
    robot.max_speed = in.rate(field + ".max_speed", node["max_speed"], limits::kMinRate, "the speed");
  }
  if (node["max_accel"] && !node["max_accel"].IsNull()) {
    const double a = in.number(field + ".max_accel", node["max_accel"]);
    if (a < 0) in.fail(field + ".max_accel", node["max_accel"], "the acceleration must be >= 0");
    if (a > 0) robot.max_accel = in.rate(field + ".max_accel", node["max_accel"], limits::kMinRate, "the acceleration");
  }
  if (node["path"]) {
    const std::string f = field + ".path";
    const YAML::Node p = node["path"];
    in.remember(f, p);
    if (!p.IsSequence() || p.size() < 2) in.fail(f, p, "expected a list of at least two points");
    std::vector<Vec2> path;
    for (std::size_t i = 0; i < p.size(); ++i) {
      path.push_back(in.point(fmt::format("{}[{}]", f, i), p[i]));
    }
    robot.path = std::move(path);
  }
  return robot;
}

void read_planner(Reader& in, const YAML::Node& node, PlannerSettings& planner) {
  in.require_map("planner", node);
  in.reject_unknown("planner", node,
                    {"method", "particles", "iterations", "m", "seed", "inertia", "cognitive",
                     "social", "stall_iterations", "time_limit"});
  if (node["method"]) {
    const auto method = planner_method_from_string(in.string("planner.method", node["method"]));
    if (!method) in.fail("planner.method", node["method"], "expected auto, pso or visibility");
    planner.method = *method;
  }
  auto positive_int = [&](const char* key, int& out, long long min) {
    if (!node[key]) return;
    const std::string f = std::string("planner.") + key;
    const long long v = in.integer(f, node[key]);
    if (v < min || v > 100'000'000) {
      in.fail(f, node[key], fmt::format("must be a whole number >= {}", min));
    }
    out = static_cast<int>(v);
  };
  positive_int("particles", planner.particles, 1);
  positive_int("iterations", planner.iterations, 1);
  positive_int("stall_iterations", planner.stall_iterations, 1);
  if (const YAML::Node m = node["m"]) {
    in.remember("planner.m", m);
    if (!m.IsSequence() || m.size() != 2) in.fail("planner.m", m, "expected [m_min, m_max]");
    const long long lo = in.integer("planner.m[0]", m[0]), hi = in.integer("planner.m[1]", m[1]);
    if (!paper::valid_m_range(lo, hi)) {
      in.fail("planner.m", m, fmt::format("expected 1 <= m_min <= m_max <= {} (the range is empty)", paper::kMLimit));
    }
    planner.m_min = static_cast<int>(lo);
    planner.m_max = static_cast<int>(hi);
  }
  if (node["time_limit"]) {
    const double seconds = in.number("planner.time_limit", node["time_limit"]);
    if (!(seconds > 0 && seconds <= 1e6)) {
      in.fail("planner.time_limit", node["time_limit"], "expected seconds in (0, 1e6]");
    }
    planner.time_limit = seconds;
  }
  if (node["seed"]) {
    const long long seed = in.integer("planner.seed", node["seed"]);
    if (seed < 0) in.fail("planner.seed", node["seed"], "the seed must be >= 0");
    planner.seed = static_cast<std::uint64_t>(seed);
  }
  auto coefficient = [&](const char* key, double& out) {
    if (!node[key]) return;
    const std::string f = std::string("planner.") + key;
    out = in.number(f, node[key]);
    if (out < 0 || out > 10) in.fail(f, node[key], "must be in [0, 10]");
  };
  coefficient("inertia", planner.inertia);
  coefficient("cognitive", planner.cognitive);
  coefficient("social", planner.social);
}

struct Located {
  std::string field;
  const LineMap* lines;
  int line() const {
    if (!lines) return 0;
    auto it = lines->find(field);
    return it == lines->end() ? 0 : it->second;
  }
};

/// The first pair of robots (i < j, least i, then least j) whose discs at `where(robot)`
/// overlap (touching is allowed; point robots may not share a point). Behind an R-tree of the
/// discs' boxes: O(n log n) for fleets of 100,000.
template <typename Where>
std::optional<std::pair<std::size_t, std::size_t>> first_overlap(const std::vector<Robot>& robots, Where where) {
  namespace bg = boost::geometry;
  namespace bgi = bg::index;
  using BPoint = bg::model::d2::point_xy<double>;
  using BBox = bg::model::box<BPoint>;
  using Entry = std::pair<BBox, std::size_t>;
  auto box_of = [&](std::size_t i) {
    const Vec2 p = where(robots[i]);
    const double r = robots[i].radius;
    return BBox(BPoint(p.x - r, p.y - r), BPoint(p.x + r, p.y + r));
  };
  std::vector<Entry> entries;
  entries.reserve(robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) entries.push_back({box_of(i), i});
  const bgi::rtree<Entry, bgi::rstar<16>> tree(entries.begin(), entries.end());
  std::vector<Entry> near;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    near.clear();
    tree.query(bgi::intersects(entries[i].first), std::back_inserter(near));
    std::optional<std::size_t> first;
    for (const Entry& e : near) {
      const std::size_t j = e.second;
      if (j <= i || (first && j >= *first)) continue;
      const double need = robots[i].radius + robots[j].radius;
      const double tol = 1e-9 * std::max(1.0, need);
      const Vec2 a = where(robots[i]), b = where(robots[j]);
      if (distance(a, b) < need - tol || (need == 0 && a == b)) first = j;
    }
    if (first) return std::pair{i, *first};
  }
  return std::nullopt;
}

void validate_with(const Scenario& s, const LineMap* lines) {
  auto fail = [&](const std::string& field, const std::string& message) {
    throw ScenarioError(s.source, field, Located{field, lines}.line(), message);
  };
  const Box& b = s.workspace.bounds;
  if (!(b.min.x < b.max.x && b.min.y < b.max.y)) {
    fail("bounds", "inverted or empty bounds: expected xmin < xmax and ymin < ymax");
  }
  if (s.robots.empty()) fail("robots", "no robots");
  if (s.robots.size() > limits::kMaxRobots) {
    fail("robots", fmt::format("{} robots: at most {} are accepted", s.robots.size(), limits::kMaxRobots));
  }
  {
    std::size_t total = 0;
    for (std::size_t k = 0; k < s.workspace.obstacles.size(); ++k) {
      const Shape& o = s.workspace.obstacles[k];
      std::size_t vertices = 32;
      if (const auto* poly = std::get_if<PolygonShape>(&o)) vertices = poly->points.size();
      if (std::holds_alternative<RectangleShape>(o)) vertices = 4;
      if (vertices > limits::kMaxPolygonVertices) {
        fail(fmt::format("obstacles[{}]", k), fmt::format("{} vertices: a polygon may have at most {}", vertices,
                                                          limits::kMaxPolygonVertices));
      }
      total += vertices;
    }
    if (s.workspace.boundary && s.workspace.boundary->size() > limits::kMaxPolygonVertices) {
      fail("boundary", fmt::format("{} vertices: a polygon may have at most {}", s.workspace.boundary->size(),
                                   limits::kMaxPolygonVertices));
    }
    if (total > limits::kMaxObstacleVertices) {
      fail("obstacles", fmt::format("{} vertices in all (a rectangle counts 4, a circle 32): at most {} are accepted",
                                    total, limits::kMaxObstacleVertices));
    }
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    if (!names.insert(s.robots[i].name).second) {
      fail(fmt::format("robots[{}].name", i),
           fmt::format("two robots are named '{}'", s.robots[i].name));
    }
  }
  const PlannerSettings& p = s.planner;
  if (p.particles < 1) fail("planner.particles", "no particles: must be >= 1");
  if (p.iterations < 1) fail("planner.iterations", "must be >= 1");
  if (!paper::valid_m_range(p.m_min, p.m_max)) {
    fail("planner.m", fmt::format("the m range is empty or beyond {}", paper::kMLimit));
  }
  if (s.schedule.safe_time && *s.schedule.safe_time < 0) {
    fail("schedule.safe_time", "must be >= 0");
  }

  // Numbers in range (the reader checks them as it reads; scenarios built in code too), and
  // coordinates that doubles still resolve at the scene's extent.
  auto in_range = [](double v) { return std::isfinite(v) && std::abs(v) <= limits::kMaxCoordinate; };
  for (const double v : {b.min.x, b.min.y, b.max.x, b.max.y}) {
    if (!in_range(v)) fail("bounds", fmt::format("expected finite numbers within +-{:g}", limits::kMaxCoordinate));
  }
  SceneScale scene = scene_scale(s.workspace);
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const Robot& r = s.robots[i];
    const std::string f = fmt::format("robots[{}]", i);
    if (const std::string why = limits::name_problem(r.name); !why.empty()) fail(f + ".name", why);
    for (const auto& [which, p] : {std::pair{"start", r.start}, std::pair{"goal", r.goal}}) {
      if (!in_range(p.x) || !in_range(p.y)) {
        fail(f + "." + which, fmt::format("expected finite numbers within +-{:g}", limits::kMaxCoordinate));
      }
      scene.add(p);
    }
    if (!in_range(r.radius)) fail(f + ".radius", fmt::format("expected a finite number within {:g}", limits::kMaxCoordinate));
    scene.add_length(r.radius);
    if (!(r.max_speed >= limits::kMinRate && r.max_speed <= limits::kMaxRate)) {
      fail(f + ".max_speed", fmt::format("the speed must be in [{:g}, {:g}]", limits::kMinRate, limits::kMaxRate));
    }
    if (r.max_accel && !(*r.max_accel >= 0 && *r.max_accel <= limits::kMaxRate)) {
      fail(f + ".max_accel", fmt::format("must be in [0, {:g}]", limits::kMaxRate));
    }
    if (r.path) {
      for (std::size_t k = 0; k < r.path->size(); ++k) {
        if (!in_range((*r.path)[k].x) || !in_range((*r.path)[k].y)) {
          fail(fmt::format("{}.path[{}]", f, k), fmt::format("expected finite numbers within +-{:g}", limits::kMaxCoordinate));
        }
        scene.add((*r.path)[k]);
      }
    }
  }
  if (scene.extent() > 0 && scene.magnitude > limits::kMaxMagnitudeOverExtent * scene.extent()) {
    fail("", fmt::format("coordinates up to {:g} for a scene {:g} across: doubles cannot resolve its features "
                         "there (at most {:g} times its extent); move the scene nearer the origin",
                         scene.magnitude, scene.extent(), limits::kMaxMagnitudeOverExtent));
  }

  // Starts and goals against the obstacles as given, for every size by one index; the
  // inflated free space (one per radius) only for robots that bring their own path.
  // (Point robots need the radius-0 free space, where touching obstacles are one.)
  const ExactObstacles exact(s.workspace);
  const double tolerance = scene.tolerance();
  std::optional<Environment> points;
  std::map<double, Environment> environments;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const Robot& r = s.robots[i];
    const std::string f = fmt::format("robots[{}]", i);
    if (!(r.radius >= 0)) fail(f + ".radius", "the radius must be >= 0");
    if (!(r.max_speed > 0)) fail(f + ".max_speed", "the speed must be > 0");
    if (r.max_accel && *r.max_accel < 0) fail(f + ".max_accel", "must be >= 0");
    for (const auto& [which, point] : {std::pair{"start", r.start}, std::pair{"goal", r.goal}}) {
      if (!b.contains(point)) fail(f + "." + which, "the centre is outside the bounds");
      if (s.workspace.boundary && locate(point, *s.workspace.boundary, tolerance) == Side::kOutside) {
        fail(f + "." + which, "the centre is outside the boundary");
      }
      // Exact: refused only where the disc truly overlaps an obstacle or leaves the boundary
      // (the planners' inflation is larger by up to 0.5% of the radius; they step out of it).
      const bool clear = r.radius > 0
                             ? exact.disc_clear(point, point, r.radius,
                                                std::max(scene.tolerance(r.radius), limits::kRelativeTolerance * r.radius))
                             : (points ? *points : points.emplace(s.workspace, 0.0)).point_free(point);
      if (!clear) {
        fail(f + "." + which,
             r.radius > 0 ? fmt::format("the disc (radius {}) overlaps an obstacle or the boundary",
                                        r.radius)
                          : "the point is inside an obstacle");
      }
    }
    if (r.path) {
      const Environment& env = environments.try_emplace(r.radius, s.workspace, r.radius).first->second;
      const auto& path = *r.path;
      if (!(path.front() == r.start)) fail(f + ".path[0]", "the path must begin at start");
      if (!(path.back() == r.goal)) {
        fail(fmt::format("{}.path[{}]", f, path.size() - 1), "the path must end at goal");
      }
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const bool end_segment = k == 0 || k + 2 == path.size();
        if (!env.segment_free(path[k], path[k + 1]) &&
            !(end_segment && env.segment_clear_exactly(path[k], path[k + 1]))) {
          fail(fmt::format("{}.path[{}]", f, k + 1),
               fmt::format("the path from point {} to point {} leaves the free space for radius {}",
                           k, k + 1, r.radius));
        }
      }
    }
  }
  // Discs may touch but not overlap at their starts, nor at their goals. The first pair (i, j)
  // in the order of the robots is reported, its starts before its goals.
  const auto starts = first_overlap(s.robots, [](const Robot& r) { return r.start; });
  const auto goals = first_overlap(s.robots, [](const Robot& r) { return r.goal; });
  if (starts && (!goals || *starts <= *goals)) {
    fail(fmt::format("robots[{}].start", starts->second),
         fmt::format("overlaps the start of robots[{}] ('{}')", starts->first, s.robots[starts->first].name));
  }
  if (goals) {
    fail(fmt::format("robots[{}].goal", goals->second),
         fmt::format("overlaps the goal of robots[{}] ('{}')", goals->first, s.robots[goals->first].name));
  }
}

/// A scenario's `map:` entry: a file name, or {file, unknown, tolerance, cell_size}; the file
/// relative to the scenario's directory.
OccupancyGrid read_map(Reader& in, const YAML::Node& node, const std::string& source, MapImportOptions& options) {
  in.remember("map", node);
  // (Not `file = node["file"]`: assigning a yaml-cpp node writes through to the node it refers to.)
  const YAML::Node file = node.IsMap() ? node["file"] : node;
  if (node.IsMap()) {
    in.reject_unknown("map", node, {"file", "unknown", "tolerance", "cell_size"});
    if (!file) in.fail("map.file", node, "missing field");
    if (const YAML::Node u = node["unknown"]) {
      const std::string v = in.string("map.unknown", u);
      if (v != "obstacle" && v != "free") in.fail("map.unknown", u, "expected obstacle or free");
      options.unknown = v == "free" ? UnknownCells::kFree : UnknownCells::kObstacle;
    }
    if (const YAML::Node t = node["tolerance"]) {
      options.tolerance = in.coordinate("map.tolerance", t);
      if (options.tolerance < 0) in.fail("map.tolerance", t, "must be >= 0");
    }
    if (const YAML::Node c = node["cell_size"]) {
      options.cell_size = in.coordinate("map.cell_size", c);
      if (!(options.cell_size > 0)) in.fail("map.cell_size", c, "must be > 0");
    }
  }
  std::filesystem::path path = in.string(node.IsMap() ? "map.file" : "map", file);
  if (path.is_relative()) path = std::filesystem::path(source).parent_path() / path;
  return load_map(path.string(), options.cell_size);
}

Scenario parse_yaml(const YAML::Node& root, const std::string& source, LineMap& lines) {
  Reader in(source, lines);
  if (!root.IsDefined() || root.IsNull()) throw ScenarioError(source, "", 0, "the file is empty");
  if (!root.IsMap()) in.fail("", root, "expected a mapping with bounds, obstacles and robots");
  if (root["image"] && root["resolution"]) {
    in.fail("", root, "this is a ROS map_server map, not a scenario: name it in a scenario's map: entry, "
                      "or run 'cpsm import' on it");
  }
  if (root["format"] && root["format"].IsScalar() && root["format"].Scalar().rfind("cpsm-plan", 0) == 0) {
    in.fail("", root, "this is a plan file, not a scenario: 'cpsm verify', 'simulate' and 'render' read plans");
  }
  in.reject_unknown("", root, {"bounds", "boundary", "obstacles", "map", "robots", "planner", "schedule"});
  Scenario s;
  s.source = source;
  std::optional<OccupancyGrid> grid;
  MapImportOptions map_options;
  if (const YAML::Node m = root["map"]) {
    grid = read_map(in, m, source, map_options);
    s.input_files = grid->files;
  }
  if (root["boundary"]) {
    s.workspace.boundary = in.ring("boundary", root["boundary"]);
  } else if (grid && !root["bounds"]) {
    s.workspace.boundary = grid_outline(*grid);  // nothing is known beyond the map: a wall
  }
  if (const YAML::Node b = root["bounds"]) {
    in.remember("bounds", b);
    if (!b.IsSequence() || b.size() != 4) in.fail("bounds", b, "expected [xmin, ymin, xmax, ymax]");
    s.workspace.bounds = {{in.coordinate("bounds[0]", b[0]), in.coordinate("bounds[1]", b[1])},
                          {in.coordinate("bounds[2]", b[2]), in.coordinate("bounds[3]", b[3])}};
    if (!(s.workspace.bounds.min.x < s.workspace.bounds.max.x &&
          s.workspace.bounds.min.y < s.workspace.bounds.max.y)) {
      in.fail("bounds", b, "inverted or empty bounds: expected xmin < xmax and ymin < ymax");
    }
  } else if (s.workspace.boundary) {
    s.workspace.bounds = bounding_box(*s.workspace.boundary);
  } else {
    in.fail("bounds", root, "missing field (needed where there is no boundary)");
  }
  if (const YAML::Node obstacles = root["obstacles"]) {
    if (!obstacles.IsNull()) {
      if (!obstacles.IsSequence()) in.fail("obstacles", obstacles, "expected a list");
      for (std::size_t i = 0; i < obstacles.size(); ++i) {
        s.workspace.obstacles.push_back(
            read_obstacle(in, fmt::format("obstacles[{}]", i), obstacles[i]));
      }
    }
  }
  if (grid) {
    std::vector<Shape> traced = trace_obstacles(*grid, map_options);
    s.workspace.obstacles.insert(s.workspace.obstacles.end(), std::make_move_iterator(traced.begin()),
                                 std::make_move_iterator(traced.end()));
  }
  const YAML::Node robots = root["robots"];
  if (!robots) in.fail("robots", root, "missing field");
  in.remember("robots", robots);
  if (!robots.IsSequence() || robots.size() == 0) in.fail("robots", robots, "no robots");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    s.robots.push_back(read_robot(in, fmt::format("robots[{}]", i), robots[i], i));
  }
  if (const YAML::Node planner = root["planner"]) read_planner(in, planner, s.planner);
  if (const YAML::Node schedule = root["schedule"]) {
    in.require_map("schedule", schedule);
    in.reject_unknown("schedule", schedule, {"safe_time", "method"});
    if (schedule["method"]) {
      const auto method = coordination_method_from_string(in.string("schedule.method", schedule["method"]));
      if (!method) in.fail("schedule.method", schedule["method"], "expected auto, cpsm or space-time");
      s.schedule.method = *method;
    }
    if (schedule["safe_time"] && !schedule["safe_time"].IsNull()) {
      const double st = in.number("schedule.safe_time", schedule["safe_time"]);
      if (st < 0 || st > limits::kMaxTime) {
        in.fail("schedule.safe_time", schedule["safe_time"], fmt::format("must be in [0, {:g}]", limits::kMaxTime));
      }
      s.schedule.safe_time = st;
    }
  }
  return s;
}

}  // namespace

namespace {

/// A line holding something other than blanks and a comment.
bool content_line(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first != std::string_view::npos && line[first] != '#';
}

bool has_content(std::string_view text) {
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('\n', start), text.size());
    if (content_line(text.substr(start, end - start))) return true;
    start = end + 1;
  }
  return false;
}

/// The line of a second document ("---" after content, or content after "..."), or 0.
int second_document_line(std::string_view text) {
  bool content = false, ended = false;
  int number = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    ++number;
    auto marker = [&](std::string_view m) {
      return line.substr(0, 3) == m && (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    };
    if (marker("---")) {
      if (content || ended) return number;
      // "--- {bounds: ...}": the document starts on this line.
      content = content_line(line.substr(3));
    } else if (marker("...")) {
      ended = content;
    } else if (content_line(line)) {
      if (ended) return number;
      content = true;
    }
    start = end + 1;
  }
  return 0;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source) {
  YAML::Node root;
  if (const int line = second_document_line(text); line > 0) {
    throw ScenarioError(source, "", line, "a second YAML document: a scenario is one document");
  }
  try {
    // YAML::Load, not LoadAll: yaml-cpp 0.7's LoadAll loops for ever on some malformed input.
    // Counted from the parser's events before any tree is built (a second scan: 0.9 s of the
    // 5.4 s that 100,000 robots take to read; aliases and deep nesting never reach the tree).
    detail::precount(text, source);
    root = YAML::Load(text);
    if ((!root.IsDefined() || root.IsNull()) && has_content(text)) {
      throw ScenarioError(source, "", 1, "expected a mapping with bounds, obstacles and robots");
    }
    detail::reject_duplicate_keys(root, "", source);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
                        "YAML syntax error: " + e.msg);
  }
  LineMap lines;
  Scenario s;
  try {
    s = parse_yaml(root, source, lines);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  validate_with(s, &lines);
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::string text, why;
  if (!limits::read_input(path, text, why)) throw ScenarioError(path, "", 0, why);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ScenarioError(path, "", 0, "the file is empty");
  }
  Scenario s = parse_scenario(text, path);
  s.input_files.insert(s.input_files.begin(), path);
  return s;
}

void validate(const Scenario& scenario) { validate_with(scenario, nullptr); }

}  // namespace cpsm
