#include <cpsm/schedule/solve.hpp>

#include <algorithm>
#include <fmt/format.h>

namespace cpsm {

std::vector<PathGeometry> path_geometries(const Scenario& scenario, const std::vector<RobotPath>& paths) {
  std::vector<PathGeometry> out;
  for (std::size_t i = 0; i < paths.size(); ++i) out.push_back(PathGeometry::of(paths[i].path, scenario.robots[i].radius));
  return out;
}

std::vector<MotionLimits> motion_limits(const Scenario& scenario) {
  std::vector<MotionLimits> out;
  for (const Robot& r : scenario.robots) out.push_back({r.max_speed, r.max_accel});
  return out;
}

namespace {

/// Replans `robot` so that it keeps clear of `other`'s path, except near its own start and goal
/// (where the two may have to share room and the passing order settles who goes first).
std::optional<Path> reroute(const Scenario& scenario, const std::vector<RobotPath>& paths, std::size_t robot,
                            std::size_t other, const PlannerOptions& options) {
  const Robot& r = scenario.robots[robot];
  const Robot& o = scenario.robots[other];
  const PathGeometry g = PathGeometry::of(paths[other].path, o.radius);
  const double keep = r.radius + o.radius;
  const double clear = 2.0 * keep + 1e-6;  // leave the ends near r's start and goal open
  // The stretches of the other's path farther than `clear` from r's start and goal.
  std::vector<std::vector<Vec2>> pieces;
  const double step = std::max(keep / 4.0, g.length() / 2000.0);
  std::vector<Vec2> current;
  for (double s = 0.0;; s = std::min(g.length(), s + step)) {
    const Vec2 p = g.at(s);
    const bool open = distance(p, r.start) < clear || distance(p, r.goal) < clear;
    if (!open) {
      current.push_back(p);
    } else if (!current.empty()) {
      pieces.push_back(current);
      current.clear();
    }
    if (s >= g.length()) break;
  }
  if (!current.empty()) pieces.push_back(current);
  Workspace ws = scenario.workspace;
  // Keep off every other robot's start and goal too, where that is possible, so that the new
  // path does not run into robots waiting there (which would make new impasses).
  for (std::size_t k = 0; k < scenario.robots.size(); ++k) {
    if (k == robot) continue;
    const Robot& q = scenario.robots[k];
    for (const Vec2 p : {q.start, q.goal}) {
      const double need = q.radius + r.radius;
      if (distance(p, r.start) <= need + 1e-6 || distance(p, r.goal) <= need + 1e-6) continue;
      ws.obstacles.push_back(CircleShape{p, std::max(q.radius, 1e-6)});
    }
  }
  for (const auto& piece : pieces) {
    for (Ring& ring : thicken_polyline(piece, std::max(o.radius, 1e-6))) ws.obstacles.push_back(PolygonShape{ring});
  }
  const Environment env(ws, r.radius, options.inflation);
  if (!env.point_free(r.start) || !env.point_free(r.goal)) return std::nullopt;
  const VisibilityResult v = plan_visibility(env, r.start, r.goal);
  if (v.status != PlanStatus::kOptimal) return std::nullopt;
  return v.path;
}

/// The direction of travel at arc position s.
Vec2 heading(const PathGeometry& g, double s) {
  const double h = std::min(1e-3 * std::max(1.0, g.length()), g.length() / 2);
  const Vec2 a = g.at(std::max(0.0, s - h)), b = g.at(std::min(g.length(), s + h));
  const double len = distance(a, b);
  return len > 0 ? (b - a) / len : Vec2{};
}

void improve(const Scenario& scenario, const SolveOptions& options, const std::vector<MotionLimits>& limits,
             SolveResult& result) {
  const std::size_t n = scenario.robots.size();
  const int attempts = options.improvement_attempts >= 0 ? options.improvement_attempts : 3 * static_cast<int>(n);
  std::vector<std::pair<std::size_t, std::size_t>> tried;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const std::vector<PathGeometry> geometry = path_geometries(scenario, result.paths);
    // The longest stretch two robots share head-on, not tried yet.
    double best_len = 0;
    const ConflictZone* pick = nullptr;
    for (const ConflictZone& z : result.schedule.zones) {
      if (std::find(tried.begin(), tried.end(), std::pair{z.i, z.j}) != tried.end()) continue;
      const double along = std::min(z.bi - z.ai, z.bj - z.aj);
      const double need = 2 * (scenario.robots[z.i].radius + scenario.robots[z.j].radius) + 1e-9;
      if (along < need) continue;
      if (dot(heading(geometry[z.i], z.ci), heading(geometry[z.j], z.cj)) > -0.2) continue;
      if (along > best_len) {
        best_len = along;
        pick = &z;
      }
    }
    if (!pick) return;
    const std::size_t a = pick->i, b = pick->j;
    tried.push_back({a, b});
    const auto via_a = reroute(scenario, result.paths, a, b, options.planner);
    const auto via_b = reroute(scenario, result.paths, b, a, options.planner);
    const double cost_a = via_a ? path_length(*via_a) - result.paths[a].length : INFINITY;
    const double cost_b = via_b ? path_length(*via_b) - result.paths[b].length : INFINITY;
    if (!via_a && !via_b) continue;
    const bool pick_a = cost_a <= cost_b;
    const std::size_t robot = pick_a ? a : b;
    std::vector<RobotPath> paths = result.paths;
    paths[robot].path = pick_a ? *via_a : *via_b;
    paths[robot].length = path_length(paths[robot].path);
    paths[robot].method = "repaired";
    paths[robot].status = PlanStatus::kFeasible;
    ScheduleResult next = schedule_paths(path_geometries(scenario, paths), limits, options.schedule);
    // Keep it when the makespan drops, or stays and the robots' total time (travel and waiting)
    // drops (which often opens the way for the next change to shorten the makespan).
    auto waiting = [](const ScheduleResult& r) {
      double w = 0;
      for (double x : r.waiting) w += x;
      return w;
    };
    if (next.status != ScheduleStatus::kSolved) continue;
    const double eps = 1e-9 * std::max(1.0, result.schedule.makespan);
    const bool shorter = next.makespan < result.schedule.makespan - eps;
    // Waiting saved must outweigh the rerouted robot's extra travel time: total robot time drops.
    const double extra_travel = (paths[robot].length - result.paths[robot].length) / scenario.robots[robot].max_speed;
    const bool calmer = next.makespan <= result.schedule.makespan + eps &&
                        waiting(result.schedule) - waiting(next) > extra_travel + eps;
    if (!shorter && !calmer) continue;
    result.repairs.push_back({robot, pick_a ? b : a, result.paths[robot].length, paths[robot].length, true});
    result.paths = std::move(paths);
    result.schedule = std::move(next);
  }
}

}  // namespace

SolveResult solve(const Scenario& scenario, const SolveOptions& options) {
  SolveResult result;
  result.paths = plan_paths(scenario, options.planner, {}, options.progress);
  for (std::size_t i = 0; i < result.paths.size(); ++i) {
    if (!has_path(result.paths[i].status)) {
      result.status = SolveStatus::kNoPath;
      result.culprits.push_back(i);
    }
  }
  if (result.status == SolveStatus::kNoPath) {
    result.message = "no path";
    return result;
  }
  const std::vector<MotionLimits> limits = motion_limits(scenario);
  const int max_repairs = options.max_repairs >= 0 ? options.max_repairs : 2 * static_cast<int>(scenario.robots.size());
  for (int attempt = 0;; ++attempt) {
    if (options.progress) options.progress({attempt == 0 ? "scheduling" : "repairing", result.repairs.size(), 0});
    result.schedule = schedule_paths(path_geometries(scenario, result.paths), limits, options.schedule);
    if (result.schedule.status == ScheduleStatus::kSolved) {
      result.status = SolveStatus::kSolved;
      result.message.clear();
      result.culprits.clear();
      if (options.repair) {
        if (options.progress) options.progress({"improving", 0, 0});
        improve(scenario, options, limits, result);
      }
      return result;
    }
    result.culprits = result.schedule.culprits;
    result.where = result.schedule.where;
    result.message = result.schedule.message;
    result.status = SolveStatus::kNoSchedule;
    if (!options.repair || attempt >= max_repairs || result.schedule.status != ScheduleStatus::kInfeasible ||
        result.culprits.size() != 2) {
      return result;
    }
    const std::size_t a = result.culprits[0], b = result.culprits[1];
    auto tried = [&](std::size_t robot, std::size_t around) {
      for (const Repair& r : result.repairs) {
        if (r.robot == robot && r.around == around) return true;
      }
      return false;
    };
    const auto via_a = tried(a, b) ? std::nullopt : reroute(scenario, result.paths, a, b, options.planner);
    const auto via_b = tried(b, a) ? std::nullopt : reroute(scenario, result.paths, b, a, options.planner);
    const double cost_a = via_a ? path_length(*via_a) - result.paths[a].length : INFINITY;
    const double cost_b = via_b ? path_length(*via_b) - result.paths[b].length : INFINITY;
    if (!via_a && !via_b) {
      result.message += "; no path around the other robot exists for either of them, so cpsm gives up";
      return result;
    }
    const bool pick_a = cost_a <= cost_b;
    const std::size_t robot = pick_a ? a : b;
    Repair repair{robot, pick_a ? b : a, result.paths[robot].length, 0};
    result.paths[robot].path = pick_a ? *via_a : *via_b;
    result.paths[robot].length = path_length(result.paths[robot].path);
    result.paths[robot].method = "repaired";
    result.paths[robot].status = PlanStatus::kFeasible;
    repair.new_length = result.paths[robot].length;
    result.repairs.push_back(repair);
  }
}

}  // namespace cpsm
