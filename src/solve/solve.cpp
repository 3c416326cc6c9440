#include <cpsm/solve.hpp>

#include <cpsm/plan/assemble.hpp>
#include <cpsm/geometry/limits.hpp>
#include <cpsm/plan/path.hpp>

#include "plan/lattice.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

namespace cpsm {

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kNoPath: return "no path";
    case SolveStatus::kNoSchedule: return "no schedule";
    case SolveStatus::kTimeout: return "timeout";
    case SolveStatus::kUnverified: return "unverified";
    case SolveStatus::kCollides: return "collides";
  }
  return "?";
}

void SolveOptions::validate() const {
  planner.validate();
  if (!(time_limit > 0)) throw std::invalid_argument("SolveOptions.time_limit must be > 0 seconds");
  if (schedule.safe_time && !(*schedule.safe_time >= 0 && *schedule.safe_time <= limits::kMaxTime)) {
    throw std::invalid_argument(fmt::format("safe_time: must be in [0, {:g}] (as schedule.safe_time)", limits::kMaxTime));
  }
  if (schedule.improvement_rounds < 0) throw std::invalid_argument("SolveOptions.schedule.improvement_rounds must be >= 0");
  if (!(schedule.conflicts.margin > 0)) throw std::invalid_argument("SolveOptions.schedule.conflicts.margin must be > 0");
  if (schedule.conflicts.max_slices < 1 || schedule.conflicts.max_slices > ConflictParams::kMaxSlices) {
    throw std::invalid_argument("SolveOptions.schedule.conflicts.max_slices must be in 1..65535");
  }
  if (!(schedule.conflicts.slice_length > 0 && schedule.conflicts.slice_length <= 1)) {
    throw std::invalid_argument("SolveOptions.schedule.conflicts.slice_length must be in (0, 1]");
  }
  if (max_repairs < -1) throw std::invalid_argument("SolveOptions.max_repairs must be >= -1");
  if (improvement_attempts < -1) throw std::invalid_argument("SolveOptions.improvement_attempts must be >= -1");
  if (!(auto_ratio >= 1)) throw std::invalid_argument("SolveOptions.auto_ratio must be >= 1");
  if (schedule.model == ConflictModel::kNodes && method == CoordinationMethod::kSpaceTime) {
    throw std::invalid_argument("the node model (conflicts: nodes) is the paper's, scheduled by CPSM alone: it "
                                "cannot be combined with the space-time method");
  }
  space_time.validate();
}

SolveOptions SolveOptions::from(const Scenario& scenario, const SolveOverrides& o) {
  PlannerSettings s = scenario.planner;
  if (o.planner) s.method = *o.planner;
  if (o.particles) s.particles = *o.particles;
  if (o.iterations) s.iterations = *o.iterations;
  if (o.m_min) s.m_min = *o.m_min;
  if (o.m_max) s.m_max = *o.m_max;
  if (o.seed) s.seed = *o.seed;
  if (!paper::valid_m_range(s.m_min, s.m_max)) {
    throw std::invalid_argument(fmt::format("planner.m: need 1 <= m_min <= m_max <= {}", paper::kMLimit));
  }
  SolveOptions options;
  options.planner = planner_options(s);
  options.schedule.safe_time = o.safe_time ? o.safe_time : scenario.schedule.safe_time;
  options.schedule.model = o.conflicts.value_or(ConflictModel::kContinuous);
  options.method = o.method.value_or(scenario.schedule.method);
  options.repair = o.repair.value_or(true);
  options.allow_collisions = o.allow_collisions.value_or(false);
  options.space_time.seed = s.seed;
  options.time_limit = o.time_limit.value_or(s.time_limit.value_or(kDefaultTimeLimit));
  options.validate();
  return options;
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

/// The length of `robot`'s shortest path on the map: its own where that is the shortest, else
/// planned now (robots rerouted around others, or planned by PSO, have lost it); 0 where none
/// is found within the termination.
double shortest_length(const Scenario& scenario, const std::vector<RobotPath>& paths, std::size_t robot,
                       const Environments& environments, const Termination& termination) {
  if (paths[robot].status == PlanStatus::kOptimal) return paths[robot].length;
  const Robot& r = scenario.robots[robot];
  const Environment& env = environments.at(r.radius);
  const std::optional<Vec2> start = env.free_point_near(r.start), goal = env.free_point_near(r.goal);
  if (!start || !goal) return 0.0;
  const VisibilityResult alone = plan_visibility(env, *start, *goal, termination);
  if (alone.status != PlanStatus::kOptimal) return 0.0;
  return alone.length + distance(r.start, *start) + distance(*goal, r.goal);
}

/// Replans `robot` so that it keeps clear of `other`'s path, except near its own start and goal
/// (where the two may have to share room and the passing order settles who goes first).
VisibilityResult reroute(const Scenario& scenario, const std::vector<RobotPath>& paths, std::size_t robot,
                         std::size_t other, const PlannerOptions& options, const Termination& termination,
                         const Environments& environments, double at_most = INFINITY, double at_least = -1) {
  const Robot& r = scenario.robots[robot];
  const Robot& o = scenario.robots[other];
  const PathGeometry g = PathGeometry::of(paths[other].path, o.radius);
  const double keep = r.radius + o.radius;
  const double clear = 2.0 * keep + 1e-6;  // leave the ends near r's start and goal open
  // The stretches of the other's path farther than `clear` from r's start and goal: found by
  // sampling, then drawn through the path's own vertices (a polyline of samples would give the
  // thickened detour obstacle a corner per sample: thousands on a long path, each one a vertex
  // the detour's search scans at every expansion).
  std::vector<std::vector<Vec2>> pieces;
  const double step = std::max(keep / 4.0, g.length() / 2000.0);
  auto piece = [&](double from, double to) {
    std::vector<Vec2> points{g.at(from)};
    for (std::size_t k = 0; k < g.path.size(); ++k) {
      if (g.arc[k] > from && g.arc[k] < to) points.push_back(g.path[k]);
    }
    if (to > from) points.push_back(g.at(to));
    pieces.push_back(std::move(points));
  };
  std::optional<double> first;  // where the current stretch began
  double last = 0;
  for (double s = 0.0;; s = std::min(g.length(), s + step)) {
    const Vec2 p = g.at(s);
    const bool open = distance(p, r.start) < clear || distance(p, r.goal) < clear;
    if (!open) {
      if (!first) first = s;
      last = s;
    } else if (first) {
      piece(*first, last);
      first.reset();
    }
    if (s >= g.length()) break;
  }
  if (first) piece(*first, last);
  // What the detour must avoid, on top of the map (whose environment and visibility lists are
  // kept from the planning): the other's path, every other robot's start and goal, already
  // grown by r's radius (so the layer is built for a point).
  Workspace ws;
  ws.bounds = scenario.workspace.bounds;
  // Keep off every other robot's start and goal too, where that is possible, so that the new
  // path does not run into robots waiting there (which would make new impasses). These are
  // preferences, not constraints (the schedule keeps the robots apart): an octagon about the
  // disc of the two radii does, where the map's exact circle would give each disc some 45
  // corners, each scanned at every expansion of the detour's search.
  for (std::size_t k = 0; k < scenario.robots.size(); ++k) {
    if (k == robot) continue;
    const Robot& q = scenario.robots[k];
    for (const Vec2 p : {q.start, q.goal}) {
      const double need = q.radius + r.radius;
      if (distance(p, r.start) <= need + 1e-6 || distance(p, r.goal) <= need + 1e-6) continue;
      ws.obstacles.push_back(PolygonShape{shape_ring(CircleShape{p, std::max(need, 1e-6)}, 8)});
    }
  }
  for (const auto& piece : pieces) {
    for (Ring& ring : thicken_polyline(piece, std::max(keep, 1e-6), options.inflation.segments_per_circle)) {
      ws.obstacles.push_back(PolygonShape{ring});
    }
  }
  const Environment& env = environments.at(r.radius);
  std::optional<Environment> extra;
  if (!ws.obstacles.empty()) extra.emplace(ws, 0.0, options.inflation);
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
  // The robot's shortest path without the detour's obstacles (given, or its own where it has
  // kept it) is a length no detour beats.
  if (at_least < 0) at_least = paths[robot].status == PlanStatus::kOptimal ? paths[robot].length : 0.0;
  const double ends = distance(r.start, *start) + distance(*goal, r.goal);
  VisibilityResult v = plan_visibility(
      env, *start, *goal, termination,
      {.extra = extra ? &*extra : nullptr, .at_least = (at_least - ends) * (1 - 1e-9), .at_most = at_most - ends});
  if (!has_path(v.status)) return v;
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

/// Maps with at least this many obstacle corners (for one robot size) count as grid maps in
/// auto's choice of what to run first (see schedule_and_coordinate).
constexpr std::size_t kManyCorners = 1000;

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
  // The reroutings are compared on schedules without the order search (one search per attempt
  // would cost more than the attempt); the search runs once more on the paths finally kept,
  // which replace the searched schedule only where they beat it.
  ScheduleParams quick = options.schedule;
  quick.order_search_evaluations = 0;
  SolveResult current = result;  // paths, and their schedule without the search
  std::vector<Repair> repairs;
  bool unsearched = false;  // current.schedule was made without the order search
  auto finish = [&](bool cut) {
    if (!repairs.empty() && !termination.should_stop()) {
      ScheduleResult searched = schedule_paths(path_geometries(scenario, current.paths), limits, options.schedule, termination);
      if (searched.status == ScheduleStatus::kSolved && !searched.rounds_cut) current.schedule = std::move(searched);
    }
    const double eps = 1e-9 * std::max(1.0, result.schedule.makespan);
    auto total = [](const ScheduleResult& r) {
      double t = 0;
      for (double a : r.arrival) t += a;
      return t;
    };
    if (!repairs.empty() &&
        (current.schedule.makespan < result.schedule.makespan - eps ||
         (current.schedule.makespan <= result.schedule.makespan + eps && total(current.schedule) < total(result.schedule) - eps))) {
      result.paths = std::move(current.paths);
      result.schedule = std::move(current.schedule);
      result.repairs.insert(result.repairs.end(), repairs.begin(), repairs.end());
    }
    phase.cut = cut;
    phase.seconds = since(t0);
    return phase;
  };
  if (options.schedule.order_search_evaluations > 0) {
    ScheduleResult base = schedule_paths(path_geometries(scenario, result.paths), limits, quick, termination);
    if (base.status != ScheduleStatus::kSolved || base.rounds_cut) return finish(true);
    current.schedule = std::move(base);
    unsearched = true;
  }
  auto waiting = [](const ScheduleResult& r) {
    double w = 0;
    for (double x : r.waiting) w += x;
    return w;
  };
  // Each robot's shortest path on the map, the floor of its detours' searches: its own path
  // where that is still the shortest, else planned once (robots rerouted to undo a deadlock
  // have lost theirs; without the floor, their detours' searches start from the straight line).
  std::vector<double> floors(n, -1.0);
  auto shortest = [&](std::size_t robot) {
    if (floors[robot] < 0) floors[robot] = shortest_length(scenario, current.paths, robot, environments, termination);
    return floors[robot];
  };
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (termination.should_stop()) return finish(true);
    if (options.progress) options.progress({"improving", phase.done, phase.total});
    const std::vector<PathGeometry> geometry = path_geometries(scenario, current.paths);
    // The longest stretch two robots share head-on, not tried yet.
    double best_len = 0;
    const ConflictZone* pick = nullptr;
    for (const ConflictZone& z : current.schedule.zones) {
      if (std::find(tried.begin(), tried.end(), std::pair<std::size_t, std::size_t>{z.i, z.j}) != tried.end()) continue;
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
    // Only a detour that can be kept is worth finding: one on which the robot's own travel
    // time still undercuts the makespan (it may shorten it), or whose extra travel time is less
    // than all the waiting there is (it may be calmer; see below). And b's detour is wanted
    // only where it costs less than a's. The searches stop at these lengths: on a warehouse
    // the long detours around a whole aisle are most of the search time.
    const double makespan = current.schedule.makespan;
    const double all_waiting = waiting(current.schedule);
    auto useful = [&](std::size_t robot) {
      const double v = scenario.robots[robot].max_speed;
      return std::max(makespan * v, current.paths[robot].length + all_waiting * v) * (1 + 1e-9);
    };
    // With two threads or more the two searches run side by side, b's without a's cost as its
    // limit; the same robot and detour are chosen either way (a search with a limit finds what
    // the one without finds, where that is within the limit), so the plan does not depend on
    // the thread count.
    const double floor_a = shortest(a), floor_b = shortest(b);
    VisibilityResult via_a, via_b;
    auto detour_a = [&] {
      via_a = reroute(scenario, current.paths, a, b, options.planner, termination, environments, useful(a), floor_a);
    };
    auto detour_b = [&](double at_most) {
      via_b = reroute(scenario, current.paths, b, a, options.planner, termination, environments, at_most, floor_b);
    };
    const std::size_t cores = std::min(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
                                       tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    if (cores > 1) {
      tbb::parallel_invoke(detour_a, [&] { detour_b(useful(b)); });
    } else {
      detour_a();
      const double cost_a = has_path(via_a.status) ? via_a.length - current.paths[a].length : INFINITY;
      detour_b(std::min(useful(b), current.paths[b].length + cost_a));
    }
    const bool ok_a = has_path(via_a.status);
    const double cost_a = ok_a ? via_a.length - current.paths[a].length : INFINITY;
    if (termination.should_stop()) return finish(true);
    ++phase.done;
    const bool ok_b = has_path(via_b.status);
    if (!ok_a && !ok_b) continue;
    const double cost_b = ok_b ? via_b.length - current.paths[b].length : INFINITY;
    const bool pick_a = cost_a <= cost_b;
    const std::size_t robot = pick_a ? a : b;
    std::vector<RobotPath> paths = current.paths;
    paths[robot].path = pick_a ? via_a.path : via_b.path;
    paths[robot].length = path_length(paths[robot].path);
    paths[robot].method = "repaired";
    paths[robot].status = PlanStatus::kFeasible;
    ScheduleResult next = schedule_paths(path_geometries(scenario, paths), limits, unsearched ? quick : options.schedule, termination);
    if (next.status == ScheduleStatus::kTimeout || next.rounds_cut) return finish(true);
    // Keep it when the makespan drops, or stays and the robots' total time (travel and waiting)
    // drops (which often opens the way for the next change to shorten the makespan).
    if (next.status != ScheduleStatus::kSolved) continue;
    const double eps = 1e-9 * std::max(1.0, current.schedule.makespan);
    const bool shorter = next.makespan < current.schedule.makespan - eps;
    // Waiting saved must outweigh the rerouted robot's extra travel time: total robot time drops.
    const double extra_travel = (paths[robot].length - current.paths[robot].length) / scenario.robots[robot].max_speed;
    const bool calmer = next.makespan <= current.schedule.makespan + eps &&
                        waiting(current.schedule) - waiting(next) > extra_travel + eps;
    if (!shorter && !calmer) continue;
    repairs.push_back({robot, pick_a ? b : a, current.paths[robot].length, paths[robot].length, true});
    current.paths = std::move(paths);
    current.schedule = std::move(next);
  }
  return finish(false);
}

/// The paper's Step 2 (CPSM) with cpsm's repairs; sets result.status, schedule, repairs.
void schedule_cpsm(const Scenario& scenario, const SolveOptions& options, const Termination& required_share,
                   const Termination& improvement_share, const Environments& environments, SolveResult& result,
                   bool then_improve = true) {
  const std::size_t n = scenario.robots.size();
  auto stop = [&](const std::string& phase, std::vector<std::size_t> culprits, std::string message) {
    result.status = SolveStatus::kTimeout;
    result.cut_phase = phase;
    result.culprits = std::move(culprits);
    result.message = std::move(message);
  };
  const std::vector<MotionLimits> limits = motion_limits(scenario);
  const int max_repairs = options.max_repairs >= 0 ? options.max_repairs : 2 * static_cast<int>(n);
  const auto t0 = std::chrono::steady_clock::now();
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
      stop(attempt == 0 ? "scheduling" : "repairing", attempt == 0 ? everyone : result.culprits,
           result.schedule.message);
      return;
    }
    if (result.schedule.status == ScheduleStatus::kSolved) {
      scheduling.done = 1;
      close_phases(false);
      result.status = SolveStatus::kSolved;
      result.message.clear();
      result.culprits.clear();
      if (options.repair && then_improve) {
        result.phases.push_back(improve(scenario, options, limits, improvement_share, environments, result));
      }
      return;
    }
    result.culprits = result.schedule.culprits;
    result.where = result.schedule.where;
    result.message = result.schedule.message;
    result.status = SolveStatus::kNoSchedule;
    if (!options.repair || attempt >= max_repairs || result.schedule.status != ScheduleStatus::kInfeasible ||
        result.culprits.size() != 2) {
      close_phases(false);
      return;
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
      stop(result.repairs.empty() ? "scheduling" : "repairing", {a, b},
           "the time limit ran out while rerouting one robot around the other");
      return;
    }
    const bool ok_a = via_a.status == PlanStatus::kOptimal, ok_b = via_b.status == PlanStatus::kOptimal;
    if (!ok_a && !ok_b) {
      result.message += "; no path around the other robot exists for either of them, so cpsm gives up";
      close_phases(false);
      return;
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

/// Space-time trajectories as the result's schedule: arrival, waiting and time alone per robot,
/// the conflict zones of the traced paths and the order in which the trajectories pass each
/// (read off their times, as simulate does), so that the project diagram, the pictures and
/// delayed execution work on it as on CPSM's.
void adopt_space_time(const Scenario& scenario, const SolveOptions& options, SpaceTimeResult st,
                      const Termination& termination, SolveResult& result) {
  const std::size_t n = scenario.robots.size();
  ScheduleResult sched;
  result.trajectory_method.assign(n, "cpsm");
  const std::vector<MotionLimits> limits = motion_limits(scenario);
  for (std::size_t i = 0; i < n; ++i) {
    const Trajectory& t = st.trajectories[i];
    RobotPath& p = result.paths[i];
    if (st.planned[i]) {
      p.path = traced_path(t);
      p.length = path_length(p.path);
      p.method = "space-time";
      p.status = PlanStatus::kFeasible;
      p.pso.reset();
      result.trajectory_method[i] = "space-time";
    }
    const double alone = time_path(p.path, limits[i]).back().t;
    sched.arrival.push_back(t.back().t);
    sched.free_time.push_back(alone);
    sched.waiting.push_back(std::max(0.0, t.back().t - alone));
    sched.makespan = std::max(sched.makespan, t.back().t);
  }
  sched.zones = find_conflicts(path_geometries(scenario, result.paths), options.schedule.conflicts, termination);
  if (termination.should_stop()) {
    sched.zones.clear();
    result.method_note += "; the time limit ran out before the conflict zones were listed, so the plan states no passing orders";
  }
  const std::vector<TrajectoryClock> clocks(st.trajectories.begin(), st.trajectories.end());
  for (std::size_t z = 0; z < sched.zones.size(); ++z) {
    const ConflictZone& zone = sched.zones[z];
    const double ti = clocks[zone.i].reaching(zone.ci), tj = clocks[zone.j].reaching(zone.cj);
    PassingDecision d;
    d.zone = z;
    d.first = ti <= tj ? zone.i : zone.j;
    d.second = ti <= tj ? zone.j : zone.i;
    d.first_time = std::min(ti, tj);
    d.second_time = std::max(ti, tj);
    sched.decisions.push_back(d);
  }
  sched.trajectories = std::move(st.trajectories);
  st.trajectories.clear();
  result.schedule = std::move(sched);
  result.space_time = std::move(st);
  result.method = "space-time";
  result.status = SolveStatus::kSolved;
  result.message.clear();
  result.culprits.clear();
  result.cut_phase.clear();
}

std::vector<Path> routes_of(const std::vector<RobotPath>& paths) {
  std::vector<Path> out;
  for (const RobotPath& p : paths) out.push_back(has_path(p.status) ? p.path : Path{});
  return out;
}

PhaseReport space_time_phase(const SpaceTimeResult& st, double seconds, std::size_t robots) {
  PhaseReport p{"space-time", seconds, st.status == SpaceTimeStatus::kSolved ? robots : 0, robots};
  p.cut = st.status == SpaceTimeStatus::kTimeout || st.improvement_cut;
  return p;
}

/// The lattice planner's figures of one space-time run carried over to the run that replaced it.
void copy_lattice_figures(const SpaceTimeResult& from, SpaceTimeResult& to) {
  to.lattice_outcome = from.lattice_outcome;
  to.lattice_seconds = from.lattice_seconds;
  to.lattice_plan_seconds = from.lattice_plan_seconds;
  to.lattice_repair_iterations = from.lattice_repair_iterations;
  to.lattice_lns_iterations = from.lattice_lns_iterations;
  to.lattice_lns_kept = from.lattice_lns_kept;
}

/// The note of a plan by the space-time planner that the method asked for.
constexpr const char* kAsAsked = "the space-time planner, as asked";

/// Step 2 and what cpsm adds: CPSM, and the space-time planner where the method says so.
void schedule_and_coordinate(const Scenario& scenario, const SolveOptions& options, const Termination& all,
                             std::chrono::steady_clock::time_point started, const Environments& environments,
                             SolveResult& result) {
  const std::size_t n = scenario.robots.size();
  const double limit = options.time_limit;
  // A share of the whole solve's budget, counted from the solve's start.
  auto until = [&](double share) { return all.within(share * limit - since(started)); };
  const Termination required_share = until(0.9);
  const Termination improvement_share = until(0.8);
  CoordinationMethod method = options.schedule.model == ConflictModel::kNodes ? CoordinationMethod::kCpsm : options.method;
  const bool given = std::any_of(scenario.robots.begin(), scenario.robots.end(), [](const Robot& r) { return r.path.has_value(); });
  // Given paths are kept as given, and without repair no path may change: CPSM alone.
  if ((given || !options.repair) && method == CoordinationMethod::kAuto) method = CoordinationMethod::kCpsm;
  result.trajectory_method.assign(n, "cpsm");
  if (method == CoordinationMethod::kSpaceTime) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<Path> routes = routes_of(result.paths);
    SpaceTimeResult st = plan_space_time(scenario, environments, options.space_time, required_share, improvement_share,
                                         nullptr, options.progress, &routes);
    std::string along;
    // Planned without routes (a maze: the lattice planner first, for speed) and done before the
    // improvement's share ran out: the visibility routes now, and the roadmap's plan along them,
    // kept where it is no worse in either and better in one. The lattice's paths are not the
    // shortest (corners turned cell by cell): on the maze with 20 robots at 30 s its plan stood
    // at 1.15 and 1.30 times the bounds, the roadmap's along the routes at 1.00 and 1.17.
    const bool routeless = n > 1 && std::all_of(routes.begin(), routes.end(), [](const Path& r) { return r.empty(); });
    if (st.status == SpaceTimeStatus::kSolved && routeless && !improvement_share.should_stop()) {
      PlannerOptions visibility = options.planner;
      visibility.method = PlannerMethod::kVisibility;
      const std::vector<Path> found = routes_of(plan_paths(scenario, visibility, environments, improvement_share, nullptr));
      if (!improvement_share.should_stop()) {
        SpaceTimeParams roadmap_only = options.space_time;
        roadmap_only.lattice = false;
        SpaceTimeResult second = plan_space_time(scenario, environments, roadmap_only, improvement_share, improvement_share,
                                                 nullptr, options.progress, &found);
        const double eps = 1e-9 * std::max(1.0, st.makespan);
        if (second.status == SpaceTimeStatus::kSolved && second.makespan <= st.makespan + eps &&
            second.sum_of_arrivals <= st.sum_of_arrivals + eps &&
            second.sum_of_arrivals + second.makespan < st.sum_of_arrivals + st.makespan - eps) {
          along = fmt::format("; the roadmap's plan along the visibility routes (makespan {:.1f}, sum of arrival times "
                              "{:.1f}) kept over the first (makespan {:.1f}, sum {:.1f})",
                              second.makespan, second.sum_of_arrivals, st.makespan, st.sum_of_arrivals);
          copy_lattice_figures(st, second);
          st = std::move(second);
        }
      }
    }
    result.phases.push_back(space_time_phase(st, since(t0), n));
    if (st.status == SpaceTimeStatus::kSolved) {
      result.method_note = kAsAsked + along;
      adopt_space_time(scenario, options, std::move(st), required_share, result);
      return;
    }
    result.status = st.status == SpaceTimeStatus::kTimeout ? SolveStatus::kTimeout : SolveStatus::kNoSchedule;
    if (st.status == SpaceTimeStatus::kTimeout) result.cut_phase = "space-time";
    result.culprits = {st.failed_robot};
    result.where = scenario.robots[st.failed_robot].start;
    result.message = st.message;
    result.method = "space-time";
    result.space_time = std::move(st);
    return;
  }
  const bool automatic = method == CoordinationMethod::kAuto;
  // Grid maps (see below): CPSM's reroutings there are visibility searches over thousands of
  // corners, and where robots must make room for each other they do not find a schedule; the
  // space-time planner then needs the time (room-100 at a limit of 1 s: CPSM's reroutings cut
  // at 0.45 s left it too little).
  std::size_t corners = 0;
  for (const auto& [radius, env] : environments.all()) corners = std::max(corners, env->corners().size());
  const bool grid_like = corners >= kManyCorners;
  // In auto, CPSM's optional improvement runs once it is known to be worth its time.
  schedule_cpsm(scenario, options, automatic ? until(grid_like ? 0.25 : 0.45) : required_share, improvement_share,
                environments, result, !automatic);
  if (!automatic) return;
  const bool cpsm_solved = result.status == SolveStatus::kSolved;
  const std::vector<MotionLimits> limits = motion_limits(scenario);
  auto improve_cpsm = [&](const Termination& share) {
    if (options.repair) result.phases.push_back(improve(scenario, options, limits, share, environments, result));
  };
  double soc = 0, makespan = 0;  // CPSM's schedule's
  auto measure_cpsm = [&] {
    soc = makespan = 0;
    for (double a : result.schedule.arrival) {
      soc += a;
      makespan = std::max(makespan, a);
    }
  };
  // The lower bounds, each robot alone on its shortest path: a robot rerouted around another
  // spends on its detour what it would have spent waiting, so its own path's time is no bound
  // (circle swaps: CPSM's makespan 1.21 times the bound, 1.08 times the detours').
  double alone_soc = 0, alone_makespan = 0;
  if (cpsm_solved) {
    measure_cpsm();
    for (std::size_t i = 0; i < n; ++i) {
      double alone = result.schedule.free_time[i];
      if (result.paths[i].status != PlanStatus::kOptimal) {
        const double shortest = shortest_length(scenario, result.paths, i, environments, required_share);
        if (shortest > 0) alone = std::min(alone, travel_time(shortest, limits[i]));
      }
      alone_soc += alone;
      alone_makespan = std::max(alone_makespan, alone);
    }
  }
  auto within = [&](double ratio, double span, double sum) {
    return span <= ratio * alone_makespan * (1 + 1e-12) && sum <= ratio * alone_soc * (1 + 1e-12);
  };
  auto pair = [](double span, double sum) { return fmt::format("makespan {:.4g}, sum of arrival times {:.4g}", span, sum); };
  auto within_note = [&](double ratio) {
    return fmt::format(
        "CPSM's makespan and sum of arrival times are within {:g} times their lower bounds (each robot alone on its "
        "shortest path)",
        ratio);
  };
  // Within the large-neighbourhood search's own target of the bounds nothing is worth trying.
  const double target = 1 + options.space_time.lns_target;
  // Where the time is up, CPSM's schedule stands as it is, and the note says so.
  auto out_of_time = [&] {
    return fmt::format("CPSM's schedule ({}) stands: the time limit left no time to try the space-time planner",
                       pair(makespan, soc));
  };
  if (cpsm_solved && (within(target, makespan, soc) || required_share.should_stop())) {
    const bool close = within(target, makespan, soc);
    improve_cpsm(until(0.4));
    result.method_note = close ? within_note(target) : out_of_time();
    return;
  }
  // Which runs first, CPSM's improvement or the space-time planner, is a matter of cost. The
  // improvement's detours are visibility searches over the map's corners: on open maps (the
  // random teams: some 200 corners per robot size) 3n attempts take a fraction of a second,
  // while the space-time search there costs some 90 ms a neighbourhood; on grid maps (small
  // warehouses 2,600, rooms 3,500, random grids 10,000, the 50-robot warehouse 28,800) its
  // attempts take some 0.2 s each on the warehouse (150 in 30 s) and a neighbourhood some 20 ms.
  std::string why;
  bool cpsm_improved = false;
  if (cpsm_solved && !grid_like) {
    improve_cpsm(until(0.4));
    cpsm_improved = true;
    measure_cpsm();
    if (within(options.auto_ratio, makespan, soc) || required_share.should_stop()) {
      result.method_note =
          within(options.auto_ratio, makespan, soc) ? within_note(options.auto_ratio) + " after its improvement" : out_of_time();
      return;
    }
    why = fmt::format("CPSM's improved schedule ({}) exceeds {:g} times its lower bounds", pair(makespan, soc),
                      options.auto_ratio);
  }
  if (required_share.should_stop()) return;
  // The space-time planner's first plan, prioritized planning from scratch: cheap (0.01-0.9 s
  // on the benchmark families), and a probe of what coordination in space and time gains here.
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<Path> routes = routes_of(result.paths);
  SpaceTimeParams first_pass = options.space_time;
  first_pass.lns_iterations = 0;
  SpaceTimeMaps maps;  // built by the first run, reused by the improvement
  SpaceTimeResult fresh = plan_space_time(scenario, environments, first_pass, required_share, improvement_share, nullptr,
                                          options.progress, &routes, &maps);
  double space_time_seconds = since(t0);
  const bool fresh_solved = fresh.status == SpaceTimeStatus::kSolved;
  const double eps = 1e-9 * std::max(1.0, makespan);
  // Kept over CPSM's only where neither its makespan nor its sum is higher, and one is lower.
  auto better = [&](const SpaceTimeResult& st) {
    return st.makespan <= makespan + eps && st.sum_of_arrivals <= soc + eps &&
           st.sum_of_arrivals + st.makespan < soc + makespan - eps;
  };
  // On grid maps the fresh plan is a probe: where its sum of arrival times is lower than CPSM's,
  // at a makespan within the search's target of CPSM's, the space-time planner goes on first
  // (warehouses: CPSM's robots wait in the aisles). Elsewhere CPSM's improvement first, and the
  // space-time planner only where CPSM's improved plan is still above `auto_ratio` times the
  // bounds.
  if (cpsm_solved && grid_like) {
    const bool promising = fresh_solved && fresh.sum_of_arrivals < soc - eps && fresh.makespan <= target * makespan;
    if (!promising) {
      const std::string first = pair(makespan, soc);
      improve_cpsm(until(0.4));
      cpsm_improved = true;
      measure_cpsm();
      const std::string probe = fresh_solved ? pair(fresh.makespan, fresh.sum_of_arrivals) : "none";
      const bool good = within(options.auto_ratio, makespan, soc);
      if (good || improvement_share.should_stop()) {
        result.phases.push_back(space_time_phase(fresh, space_time_seconds, n));
        result.method_note =
            (good ? within_note(options.auto_ratio) + " after its improvement"
                  : fmt::format("CPSM's improved schedule ({}) stands: the time limit left no time for the space-time "
                                "planner's search",
                                pair(makespan, soc))) +
            fmt::format("; the space-time planner's first plan ({}) did not beat CPSM's first schedule ({})", probe, first);
        return;
      }
      why = fmt::format("CPSM's improved schedule ({}) exceeds {:g} times its lower bounds", pair(makespan, soc),
                        options.auto_ratio);
    } else {
      why = fmt::format("the space-time planner's first plan ({}) is lower in sum than CPSM's schedule ({}), at a "
                        "makespan within {:g} times CPSM's",
                        pair(fresh.makespan, fresh.sum_of_arrivals), pair(makespan, soc), target);
    }
  }
  // The large-neighbourhood search from the better of the fresh plan and CPSM's: the fresh one
  // where it is better in both (or CPSM has none), else CPSM's trajectories, whose improvement
  // can only lower both.
  t0 = std::chrono::steady_clock::now();
  const bool from_fresh = fresh_solved && (!cpsm_solved || better(fresh));
  std::optional<SpaceTimeResult> improved;
  if ((from_fresh || cpsm_solved) && !improvement_share.should_stop() && options.space_time.lns_iterations > 0) {
    const std::vector<Trajectory>& start = from_fresh ? fresh.trajectories : result.schedule.trajectories;
    improved = plan_space_time(scenario, environments, options.space_time, required_share, improvement_share, &start,
                               options.progress, &routes, &maps);
    if (improved->status != SpaceTimeStatus::kSolved) {
      improved.reset();
    } else if (from_fresh) {
      improved->planned.assign(n, true);
      improved->restarts = fresh.restarts;
      improved->placed_colliding = fresh.placed_colliding;
      improved->made_room = fresh.made_room;
      improved->stepped_aside = fresh.stepped_aside;
      improved->departed_later = fresh.departed_later;
      improved->searches_skipped = fresh.searches_skipped;
      improved->colliding_pairs = fresh.colliding_pairs;
      improved->repair_iterations = fresh.repair_iterations;
      improved->repair_kept = fresh.repair_kept;
      improved->planning_seconds = fresh.planning_seconds;
      improved->repair_seconds = fresh.repair_seconds;
      improved->lattice_plan = fresh.lattice_plan;
      copy_lattice_figures(fresh, *improved);
    }
  }
  space_time_seconds += since(t0);
  std::optional<SpaceTimeResult> best;
  if (improved) {
    best = std::move(improved);
  } else if (fresh_solved) {
    best = std::move(fresh);
  }
  result.phases.push_back(space_time_phase(best ? *best : fresh, space_time_seconds, n));
  const std::size_t space_time_at = result.phases.size() - 1;
  // CPSM's own improvement now, where it has not run, unless the space-time plan is within the
  // search's target of the bounds already (CPSM's could then gain at most that).
  std::optional<std::vector<RobotPath>> unimproved_paths;
  if (cpsm_solved && !cpsm_improved && !(best && within(target, best->makespan, best->sum_of_arrivals))) {
    unimproved_paths = result.paths;  // what a space-time plan seeded by CPSM's trajectories follows
    improve_cpsm(improvement_share);
    measure_cpsm();
  }
  if (unimproved_paths && best && !better(*best) && !improvement_share.should_stop()) {
    // Neither is better in both (the search from the fresh plan lowered the sum more, CPSM's
    // improvement the makespan): the search once more, from CPSM's improved trajectories.
    t0 = std::chrono::steady_clock::now();
    SpaceTimeResult again = plan_space_time(scenario, environments, options.space_time, required_share, improvement_share,
                                            &result.schedule.trajectories, options.progress, &routes, &maps);
    result.phases[space_time_at].seconds += since(t0);
    if (again.status == SpaceTimeStatus::kSolved && better(again)) {
      best = std::move(again);
      unimproved_paths.reset();  // its trajectories follow CPSM's improved paths
    }
  }
  if (cpsm_solved && best && !better(*best)) {
    result.method_note = fmt::format("{}; the space-time planner's best ({}) is not better in both than CPSM's ({}), so "
                                     "CPSM's is kept",
                                     why, pair(best->makespan, best->sum_of_arrivals), pair(makespan, soc));
    return;
  }
  if (best) {
    result.method_note = cpsm_solved ? why + "; the space-time planner's is better in both"
                                     : fmt::format("CPSM found no schedule ({}); the space-time planner did", result.message);
    result.repairs.clear();
    if (unimproved_paths) result.paths = std::move(*unimproved_paths);
    adopt_space_time(scenario, options, std::move(*best), required_share, result);
    return;
  }
  // Neither: CPSM's result stands (a refusal names the robots and the place), with what the
  // space-time planner found.
  if (cpsm_solved) {
    result.method_note = fmt::format("{}; the space-time planner found none ({})", why, fresh.message);
    return;
  }
  result.message += fmt::format("; the space-time planner found no plan either: {}", fresh.message);
  if (fresh.status == SpaceTimeStatus::kTimeout && result.status == SolveStatus::kTimeout) result.cut_phase = "space-time";
  result.space_time = std::move(fresh);
}

/// The paper's Step 1 (a path for every robot) and Step 2 with what cpsm adds
/// (schedule_and_coordinate), the paths within `planning_share`.
void plan_paths_and_schedule(const Scenario& scenario, const SolveOptions& options, const Termination& all,
                             const Termination& planning_share, std::chrono::steady_clock::time_point started,
                             const Environments& environments, SolveResult& result) {
  const std::size_t n = scenario.robots.size();
  auto stop = [&](const std::string& phase, std::vector<std::size_t> culprits, std::string message) {
    result.status = SolveStatus::kTimeout;
    result.cut_phase = phase;
    result.culprits = std::move(culprits);
    result.message = std::move(message);
  };
  const auto t0 = std::chrono::steady_clock::now();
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
      const std::string why = fmt::format("the time limit ran out while planning: {} of {} robot(s) have no path yet",
                                          culprits.size(), n);
      // auto: CPSM cannot go on without every path, but the space-time planner can (a robot
      // without one plans on its roadmap alone, as with --method space-time): it takes over in
      // the time left (on a warehouse with 200 robots the visibility paths need more than
      // their 0.6 of a 1 s limit). Not in the paper's node model, not with given paths or
      // without repair (CPSM alone there), and not once the time is up or the solve cancelled.
      const bool given = std::any_of(scenario.robots.begin(), scenario.robots.end(), [](const Robot& r) { return r.path.has_value(); });
      if (options.method == CoordinationMethod::kAuto && options.schedule.model != ConflictModel::kNodes && options.repair &&
          !given && !all.should_stop()) {
        for (RobotPath& p : result.paths) {
          if (p.cut) p.status = PlanStatus::kNotFound;  // PSO's best so far is no route
        }
        SolveOptions handed = options;
        handed.method = CoordinationMethod::kSpaceTime;
        schedule_and_coordinate(scenario, handed, all, started, environments, result);
        if (result.status == SolveStatus::kSolved) {
          result.method_note = fmt::format("{}; CPSM needs every robot's path, so the space-time planner took over", why);
        } else {
          // Still the planning phase's cut (with more time CPSM might have gone on), saying what
          // the space-time planner found.
          const std::string after = result.message;
          stop("planning", std::move(culprits), fmt::format("{}; the space-time planner took over: {}", why, after));
        }
        return;
      }
      stop("planning", std::move(culprits), why);
      return;
    }
    result.status = SolveStatus::kNoPath;
    result.culprits = std::move(unplanned);
    result.message = "no path";
    return;
  }

  schedule_and_coordinate(scenario, options, all, started, environments, result);
}

/// Steps 1 and 2 and what goes beyond the paper: the paths, the schedule, the repairs and the
/// space-time coordination, up to `result.schedule`.
void run_pipeline(const Scenario& scenario, const SolveOptions& options, SolveResult& result) {
  const std::size_t n = scenario.robots.size();
  Termination all;
  if (options.cancel) all.with_cancel(options.cancel);
  all = all.within(options.time_limit);
  const Termination planning_share = all.within(0.6 * options.time_limit);
  const auto started = std::chrono::steady_clock::now();
  const auto t0 = std::chrono::steady_clock::now();
  // Building a free space is planning: it stops with the required phases' share of the limit
  // (InflationStopped, caught by solve()).
  InflationParams inflation = options.planner.inflation;
  inflation.stop = [required = all.within(0.9 * options.time_limit)] { return required.should_stop(); };
  const Environments environments = build_environments(scenario, inflation);
  const bool given = std::any_of(scenario.robots.begin(), scenario.robots.end(), [](const Robot& r) { return r.path.has_value(); });
  const bool nodes = options.schedule.model == ConflictModel::kNodes;
  // The space-time planner alone needs only each robot's shortest route (to follow where it
  // need not give way): the visibility planner's, not PSO's, within a quarter of the limit (a
  // robot without one plans on the roadmap alone).
  const bool routes_only = options.method == CoordinationMethod::kSpaceTime && !nodes && !given;
  // auto where it may choose (not in the paper's node model, with given paths or without repair).
  const bool choosing = options.method == CoordinationMethod::kAuto && !nodes && !given && options.repair;
  // A lattice with few loops (a maze of one-cell corridors; lattice::survey, 7 ms on a 128 x 128
  // maze), where the lattice planner plans first in the space-time planner and needs no routes;
  // auto goes there first where the walls closed the loops.
  bool maze = false;
  if ((routes_only || choosing) && options.space_time.lattice && !(options.space_time.safe_time > 0) && n > 1) {
    const lattice::Survey survey = lattice::survey(scenario, {}, all.within(0.25 * options.time_limit));
    maze = routes_only ? survey.few_loops : survey.walled_maze;
  }
  if (maze) {
    // The space-time planner first, without paths: the roadmap's robots plan without routes
    // (on a perfect maze with 100 robots the routes took 0.4 s of a 1 s limit, and the lattice
    // planner then ran out). In auto too: there fixed paths meet head on in corridors one robot
    // wide, and CPSM found no schedule on any maze measured (20, 50 and 100 robots), after
    // spending the paths' 1 s and its own share of the limit on it (14 s of the default 60 s;
    // docs/BENCHMARKS.md); at a 1 s limit it left the space-time planner no time at all.
    result.paths.assign(n, RobotPath{});
    for (RobotPath& p : result.paths) p.method = "space-time";
    SolveOptions first = options;
    first.method = CoordinationMethod::kSpaceTime;
    schedule_and_coordinate(scenario, first, all, started, environments, result);
    if (routes_only) return;
    if (result.status == SolveStatus::kSolved) {
      const std::string asked = kAsAsked;  // what follows it said what else was kept
      if (result.method_note.rfind(asked, 0) == 0) result.method_note.erase(0, asked.size());
      result.method_note = "on a lattice with few loops (a maze), where fixed paths meet head on in corridors one robot "
                           "wide, auto plans in space and time first" + result.method_note;
      return;
    }
    // Cut by the limit, the space-time planner leaves the paper's method nothing (the tenth of
    // the limit left is the verifier's and the plan file's).
    if (result.status == SolveStatus::kTimeout || all.should_stop()) {
      result.message += "; auto planned in space and time first on this lattice with few loops (a maze), and the time "
                        "limit left the paper's method no time";
      return;
    }
    // The paper's method in the time left, the space-time planner's failure kept for the note.
    const std::string space_time_first = result.message;
    result.status = SolveStatus::kSolved;
    result.message.clear();
    result.culprits.clear();
    result.cut_phase.clear();
    result.method.clear();
    SolveOptions paper = options;
    paper.method = CoordinationMethod::kCpsm;
    plan_paths_and_schedule(scenario, paper, all, planning_share, started, environments, result);
    if (result.status == SolveStatus::kSolved) {
      result.method_note = fmt::format("on this lattice with few loops (a maze) auto planned in space and time first, "
                                       "and found no plan ({}); CPSM did",
                                       space_time_first);
    } else {
      result.message += fmt::format("; the space-time planner, first on this lattice with few loops (a maze), found "
                                    "no plan either: {}",
                                    space_time_first);
    }
    return;
  }
  if (routes_only) {
    PlannerOptions visibility = options.planner;
    visibility.method = PlannerMethod::kVisibility;
    result.paths = plan_paths(scenario, visibility, environments, all.within(0.25 * options.time_limit), options.progress);
    result.phases.push_back({"planning", since(t0), n, n});
    for (RobotPath& p : result.paths) {
      if (p.cut) p.status = PlanStatus::kNotFound;  // PSO's best so far is no route
    }
    schedule_and_coordinate(scenario, options, all, started, environments, result);
    return;
  }
  plan_paths_and_schedule(scenario, options, all, planning_share, started, environments, result);
}

/// The project section of the plan file: the diagram with robots and nodes named.
PlanProject project_section(const Scenario& scenario, const ProjectDiagram& project, const ScheduleResult& schedule) {
  auto name = [&](std::size_t r) { return scenario.robots[r].name; };
  PlanProject out;
  out.kind = project.kind == ProjectKind::kEvents ? "events" : "nodes";
  for (const ProjectNode& v : project.nodes) {
    PlanProject::Node& node = out.nodes.emplace_back();
    node.name = v.name;
    node.at = v.where;
    for (std::size_t r : v.robots) node.robots.push_back(name(r));
    node.et = v.et;
    node.lt = v.lt;
    node.place = v.place;
  }
  const std::vector<double> mlt = project.modified_late_times();
  for (std::size_t k = 0; k < project.activities.size(); ++k) {
    const Activity& a = project.activities[k];
    out.activities.push_back({name(a.robot), project.nodes[a.from].name, project.nodes[a.to].name, a.duration,
                              a.total_float, mlt[k], a.wait});
  }
  for (const OrderArc& o : project.orders) out.orders.push_back({project.nodes[o.from].name, project.nodes[o.to].name, o.lag});
  for (std::size_t v : project.critical_path) out.critical_path.push_back(project.nodes[v].name);
  if (!scenario.robots.empty()) out.critical_robot = name(project.critical_robot);
  out.project_time = project.project_time;
  out.case5_corrected = project.case5_corrected;
  for (const PassingDecision& d : schedule.decisions) {
    out.passing.push_back({{name(d.first), name(d.second)}, schedule.zones[d.zone].point, {d.first_time, d.second_time}, d.forced});
  }
  return out;
}

/// The finished plan: timed, with the project diagram, verified.
void finish(const Scenario& scenario, const SolveOptions& options, SolveResult& result) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool faithful = options.schedule.model == ConflictModel::kNodes;
  const bool space_time = result.method == "space-time";
  PlanFile plan = timed_plan(
      scenario, result.paths, result.schedule.trajectories, faithful ? "cpsm-nodes" : (space_time ? "space-time" : "cpsm"),
      faithful     ? "the paper's model: robots separated by ST at crossing nodes only"
      : space_time ? "safe-interval path planning on a roadmap (prioritized, improved by large-neighbourhood search), "
                     "discs apart in continuous time; passing orders read off the trajectories"
                   : "CPSM passing orders at every conflict zone, discs apart in continuous time");
  plan.safe_time = options.schedule.safe_time;
  if (options.progress) options.progress({"verifying", 0, 0});
  result.verification = verify_plan(plan);
  plan.collision_free = result.verification.ok();
  result.project = project_of_schedule(
      build_project(path_geometries(scenario, result.paths), motion_limits(scenario), result.schedule.zones),
      result.schedule.trajectories, options.schedule.safe_time.value_or(0.0));
  plan.project = project_section(scenario, *result.project, result.schedule);
  result.plan = std::move(plan);
  if (!result.verification.ok() && !faithful) {
    result.status = SolveStatus::kUnverified;
    result.message = "the verifier refused the finished plan: " + result.verification.violations.front().message;
  } else if (!result.verification.ok() && !options.allow_collisions) {
    result.status = SolveStatus::kCollides;
    result.message = "the paper's node model separates robots at crossing nodes only, and this plan collides "
                     "between them: " + result.verification.violations.front().message;
  }
  result.phases.push_back({"verifying", since(t0), 1, 1, false});
}

}  // namespace

SolveResult solve(const Scenario& scenario, const SolveOptions& asked) {
  asked.validate();
  // The safe time holds for every method: the space-time planners keep it too.
  SolveOptions options = asked;
  options.space_time.safe_time = options.schedule.safe_time.value_or(0.0);
  SolveResult result;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    run_pipeline(scenario, options, result);
  } catch (const InflationStopped& e) {
    result = SolveResult{};
    result.status = SolveStatus::kTimeout;
    result.cut_phase = "planning";
    result.message = fmt::format("the time limit ran out while the free space was built ({})", e.what());
    for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
      RobotPath& p = result.paths.emplace_back();
      p.status = PlanStatus::kTimeout;
      p.cut = true;
      result.culprits.push_back(i);
    }
    result.phases.push_back({"planning", since(t0), 0, scenario.robots.size(), true});
  }
  if (result.status == SolveStatus::kSolved) {
    finish(scenario, options, result);
  } else {
    result.trajectory_method.clear();  // no plan: no trajectory came from any method
  }
  return result;
}

SolveResult solve(const Scenario& scenario) { return solve(scenario, SolveOptions::from(scenario)); }

}  // namespace cpsm
