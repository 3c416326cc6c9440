#include <cpsm/schedule/solve.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace cpsm {

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kNoPath: return "no path";
    case SolveStatus::kNoSchedule: return "no schedule";
    case SolveStatus::kTimeout: return "timeout";
  }
  return "?";
}

void SolveOptions::validate() const {
  planner.validate();
  if (!(time_limit > 0)) throw std::invalid_argument("SolveOptions.time_limit must be > 0 seconds");
  if (schedule.safe_time && !(*schedule.safe_time >= 0)) {
    throw std::invalid_argument("SolveOptions.schedule.safe_time must be >= 0");
  }
  if (schedule.improvement_rounds < 0) throw std::invalid_argument("SolveOptions.schedule.improvement_rounds must be >= 0");
  if (!(schedule.conflicts.margin > 0)) throw std::invalid_argument("SolveOptions.schedule.conflicts.margin must be > 0");
  if (schedule.conflicts.max_slices < 1) throw std::invalid_argument("SolveOptions.schedule.conflicts.max_slices must be >= 1");
  if (max_repairs < -1) throw std::invalid_argument("SolveOptions.max_repairs must be >= -1");
  if (improvement_attempts < -1) throw std::invalid_argument("SolveOptions.improvement_attempts must be >= -1");
}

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
VisibilityResult reroute(const Scenario& scenario, const std::vector<RobotPath>& paths, std::size_t robot,
                         std::size_t other, const PlannerOptions& options, const Termination& termination,
                         const Environments& environments) {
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
  // What the detour must avoid, on top of the map (whose environment and visibility lists are
  // kept from the planning): the other's path thickened, every other robot's start and goal.
  Workspace ws;
  ws.bounds = scenario.workspace.bounds;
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
  const Environment& env = environments.at(r.radius);
  std::optional<Environment> extra;
  if (!ws.obstacles.empty()) extra.emplace(ws, r.radius, options.inflation);
  if (termination.should_stop()) {
    VisibilityResult timed_out;
    timed_out.status = PlanStatus::kTimeout;
    return timed_out;
  }
  // Starts and goals inside the inflation's excess are left and reached by an exactly checked
  // step, as in plan_robot; the detour's own obstacles keep clear of them.
  const std::optional<Vec2> start = env.free_point_near(r.start), goal = env.free_point_near(r.goal);
  if (!start || !goal) return {};
  if (extra && (!extra->point_free(*start) || !extra->point_free(*goal) || !extra->segment_free(r.start, *start) ||
                !extra->segment_free(*goal, r.goal))) {
    return {};
  }
  VisibilityResult v = plan_visibility(env, *start, *goal, termination, extra ? &*extra : nullptr);
  if (v.status != PlanStatus::kOptimal) return v;
  if (!(*start == r.start)) v.path.insert(v.path.begin(), r.start);
  if (!(*goal == r.goal)) v.path.push_back(r.goal);
  v.length = path_length(v.path);
  return v;
}

/// The direction of travel at arc position s.
Vec2 heading(const PathGeometry& g, double s) {
  const double h = std::min(1e-3 * std::max(1.0, g.length()), g.length() / 2);
  const Vec2 a = g.at(std::max(0.0, s - h)), b = g.at(std::min(g.length(), s + h));
  const double len = distance(a, b);
  return len > 0 ? (b - a) / len : Vec2{};
}

/// Seconds since t0.
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The optional improvement; stops when `termination` fires, keeping the best verified-by-
/// construction schedule so far (each change is kept only once its whole schedule is made).
PhaseReport improve(const Scenario& scenario, const SolveOptions& options, const std::vector<MotionLimits>& limits,
                    const Termination& termination, const Environments& environments, SolveResult& result) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = scenario.robots.size();
  PhaseReport phase{"improving"};
  const int attempts = options.improvement_attempts >= 0 ? options.improvement_attempts : 3 * static_cast<int>(n);
  phase.total = static_cast<std::size_t>(attempts);
  std::vector<std::pair<std::size_t, std::size_t>> tried;
  auto finish = [&](bool cut) {
    phase.cut = cut;
    phase.seconds = since(t0);
    return phase;
  };
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (termination.should_stop()) return finish(true);
    if (options.progress) options.progress({"improving", phase.done, phase.total});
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
    if (!pick) break;
    const std::size_t a = pick->i, b = pick->j;
    tried.push_back({a, b});
    const VisibilityResult via_a = reroute(scenario, result.paths, a, b, options.planner, termination, environments);
    const VisibilityResult via_b = reroute(scenario, result.paths, b, a, options.planner, termination, environments);
    if (termination.should_stop()) return finish(true);
    ++phase.done;
    const bool ok_a = via_a.status == PlanStatus::kOptimal, ok_b = via_b.status == PlanStatus::kOptimal;
    if (!ok_a && !ok_b) continue;
    const double cost_a = ok_a ? via_a.length - result.paths[a].length : INFINITY;
    const double cost_b = ok_b ? via_b.length - result.paths[b].length : INFINITY;
    const bool pick_a = cost_a <= cost_b;
    const std::size_t robot = pick_a ? a : b;
    std::vector<RobotPath> paths = result.paths;
    paths[robot].path = pick_a ? via_a.path : via_b.path;
    paths[robot].length = path_length(paths[robot].path);
    paths[robot].method = "repaired";
    paths[robot].status = PlanStatus::kFeasible;
    ScheduleResult next = schedule_paths(path_geometries(scenario, paths), limits, options.schedule, termination);
    if (next.status == ScheduleStatus::kTimeout || next.rounds_cut) return finish(true);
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
  return finish(false);
}

}  // namespace

SolveResult solve(const Scenario& scenario, const SolveOptions& options) {
  options.validate();
  const std::size_t n = scenario.robots.size();
  Termination all;
  if (options.cancel) all.with_cancel(options.cancel);
  all = all.within(options.time_limit);
  const Termination planning_share = all.within(0.6 * options.time_limit);
  const Termination required_share = all.within(0.9 * options.time_limit);
  const Termination improvement_share = all.within(0.8 * options.time_limit);
  SolveResult result;
  auto stop = [&](const std::string& phase, std::vector<std::size_t> culprits, std::string message) {
    result.status = SolveStatus::kTimeout;
    result.cut_phase = phase;
    result.culprits = std::move(culprits);
    result.message = std::move(message);
    return result;
  };

  // Step 1: a path for every robot.
  auto t0 = std::chrono::steady_clock::now();
  const Environments environments = build_environments(scenario, options.planner.inflation);
  result.paths = plan_paths(scenario, options.planner, environments, planning_share, options.progress);
  PhaseReport planning{"planning", since(t0), 0, n};
  std::vector<std::size_t> unplanned, cut;
  for (std::size_t i = 0; i < n; ++i) {
    if (has_path(result.paths[i].status)) ++planning.done;
    else unplanned.push_back(i);
    if (result.paths[i].cut) cut.push_back(i);
  }
  planning.cut = !cut.empty();
  result.phases.push_back(planning);
  if (!unplanned.empty()) {
    bool timed_out = false;
    for (std::size_t i : unplanned) timed_out |= result.paths[i].cut;
    if (timed_out) {
      std::vector<std::size_t> culprits;
      for (std::size_t i : unplanned) {
        if (result.paths[i].cut) culprits.push_back(i);
      }
      return stop("planning", std::move(culprits),
                  fmt::format("the time limit ran out while planning: {} of {} robot(s) have no path yet",
                              culprits.size(), n));
    }
    result.status = SolveStatus::kNoPath;
    result.culprits = std::move(unplanned);
    result.message = "no path";
    return result;
  }

  // Step 2: the schedule, with repairs where no schedule exists for the paths as planned.
  const std::vector<MotionLimits> limits = motion_limits(scenario);
  const int max_repairs = options.max_repairs >= 0 ? options.max_repairs : 2 * static_cast<int>(n);
  t0 = std::chrono::steady_clock::now();
  PhaseReport scheduling{"scheduling", 0, 0, 1};
  PhaseReport repairing{"repairing"};
  auto close_phases = [&](bool cut_now) {
    // The first schedule is "scheduling"; everything after it, "repairing".
    (result.repairs.empty() ? scheduling : repairing).cut = cut_now;
    if (result.repairs.empty()) {
      scheduling.seconds = since(t0);
      result.phases.push_back(scheduling);
    } else {
      repairing.seconds = since(t0) - scheduling.seconds;
      repairing.done = result.repairs.size();
      result.phases.push_back(scheduling);
      result.phases.push_back(repairing);
    }
  };
  for (int attempt = 0;; ++attempt) {
    if (attempt == 1) scheduling.seconds = since(t0);
    if (options.progress) options.progress({attempt == 0 ? "scheduling" : "repairing", result.repairs.size(), 0});
    result.schedule = schedule_paths(path_geometries(scenario, result.paths), limits, options.schedule, required_share,
                                     attempt == 0 ? options.progress : ProgressFn{});
    if (result.schedule.status == ScheduleStatus::kTimeout) {
      close_phases(true);
      std::vector<std::size_t> everyone(n);
      for (std::size_t i = 0; i < n; ++i) everyone[i] = i;
      return stop(attempt == 0 ? "scheduling" : "repairing", attempt == 0 ? everyone : result.culprits,
                  result.schedule.message);
    }
    if (result.schedule.status == ScheduleStatus::kSolved) {
      scheduling.done = 1;
      close_phases(false);
      result.status = SolveStatus::kSolved;
      result.message.clear();
      result.culprits.clear();
      if (options.repair) result.phases.push_back(improve(scenario, options, limits, improvement_share, environments, result));
      return result;
    }
    result.culprits = result.schedule.culprits;
    result.where = result.schedule.where;
    result.message = result.schedule.message;
    result.status = SolveStatus::kNoSchedule;
    if (!options.repair || attempt >= max_repairs || result.schedule.status != ScheduleStatus::kInfeasible ||
        result.culprits.size() != 2) {
      close_phases(false);
      return result;
    }
    const std::size_t a = result.culprits[0], b = result.culprits[1];
    auto tried = [&](std::size_t robot, std::size_t around) {
      for (const Repair& r : result.repairs) {
        if (r.robot == robot && r.around == around) return true;
      }
      return false;
    };
    const VisibilityResult via_a =
        tried(a, b) ? VisibilityResult{} : reroute(scenario, result.paths, a, b, options.planner, required_share, environments);
    const VisibilityResult via_b =
        tried(b, a) ? VisibilityResult{} : reroute(scenario, result.paths, b, a, options.planner, required_share, environments);
    if (required_share.should_stop()) {
      close_phases(true);
      return stop(result.repairs.empty() ? "scheduling" : "repairing", {a, b},
                  "the time limit ran out while rerouting one robot around the other");
    }
    const bool ok_a = via_a.status == PlanStatus::kOptimal, ok_b = via_b.status == PlanStatus::kOptimal;
    if (!ok_a && !ok_b) {
      result.message += "; no path around the other robot exists for either of them, so cpsm gives up";
      close_phases(false);
      return result;
    }
    const double cost_a = ok_a ? via_a.length - result.paths[a].length : INFINITY;
    const double cost_b = ok_b ? via_b.length - result.paths[b].length : INFINITY;
    const bool pick_a = cost_a <= cost_b;
    const std::size_t robot = pick_a ? a : b;
    Repair repair{robot, pick_a ? b : a, result.paths[robot].length, 0};
    result.paths[robot].path = pick_a ? via_a.path : via_b.path;
    result.paths[robot].length = path_length(result.paths[robot].path);
    result.paths[robot].method = "repaired";
    result.paths[robot].status = PlanStatus::kFeasible;
    repair.new_length = result.paths[robot].length;
    result.repairs.push_back(repair);
  }
}

}  // namespace cpsm
