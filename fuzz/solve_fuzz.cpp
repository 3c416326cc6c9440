// Property target: small random scenes (rectangles, circles, convex polygons, radii from 0,
// speeds, acceleration limits, bounds) at random scales and offsets are solved as `cpsm solve`
// does, composed with what breaks tolerances and planners: a speck far outside the bounds (1e4
// to 1e9 away), robots already at their goals, a wall whose door is within a part in a million
// of the first robot's diameter. Every refusal must have a reason; every plan that would be
// written (it passed the verifier) must also pass an independent sampled check; the far speck
// changes no plan.
#include <cpsm/plan/assemble.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "bytes.hpp"
#include "sampled_check.hpp"

namespace {

using namespace cpsm;

/// A random scene from the bytes, and where it has a far speck, the same scene without it.
struct Composed {
  Scenario scene;
  std::optional<Scenario> without_speck;
  double scale = 1;
};

Composed compose(fuzz::Bytes& in) {
  const double scale = std::pow(10.0, in.range(-3, 4));
  const double shifts[] = {0.0, 1e6, -1e6, 12345.678};
  const Vec2 shift{shifts[in.range(0, 3)], shifts[in.range(0, 3)]};
  auto at = [&](double x, double y) { return Vec2{x, y} * scale + shift; };
  Composed out;
  Scenario& s = out.scene;
  s.source = "fuzz.yaml";
  const double margin = in.range(0, 2) == 0 ? 1000.0 : 0.0;
  s.workspace.bounds = {at(-margin, -margin), at(100 + margin, 100 + margin)};
  const int obstacles = in.range(0, 4);
  for (int o = 0; o < obstacles; ++o) {
    const Vec2 c = at(in.real(5, 95), in.real(5, 95));
    const double size = in.real(1, 25) * scale;
    switch (in.range(0, 2)) {
      case 0: s.workspace.obstacles.push_back(RectangleShape{c, c + Vec2{size, in.real(1, 25) * scale}}); break;
      case 1: s.workspace.obstacles.push_back(CircleShape{c, size}); break;
      default: {
        Ring ring;
        const int sides = in.range(3, 7);
        for (int k = 0; k < sides; ++k) {
          const double a = 2 * M_PI * k / sides;
          ring.push_back(c + Vec2{std::cos(a), std::sin(a)} * size);
        }
        s.workspace.obstacles.push_back(PolygonShape{ring});
      }
    }
  }
  if (in.range(0, 3) == 0) {
    // A wall across x = 50 with a door as wide as the first robot, within a part in 1e6 or 1e3.
    const double widths[] = {1 - 1e-6, 1 + 1e-6, 1 - 1e-3, 1 + 1e-3};
    const double door = 2 * in.real(0.1, 5) * scale * widths[in.range(0, 3)];
    const Vec2 low = at(49, 0), high = at(51, 100);
    const double mid = 0.5 * (low.y + high.y);
    s.workspace.obstacles.push_back(RectangleShape{low, {high.x, mid - 0.5 * door}});
    s.workspace.obstacles.push_back(RectangleShape{{low.x, mid + 0.5 * door}, high});
  }
  const int robots = in.range(1, 3);
  for (int i = 0; i < robots; ++i) {
    Robot r;
    r.name = std::string(1, 'r').append(std::to_string(i + 1));
    r.start = at(in.real(0, 100), in.real(0, 100));
    r.goal = at(in.real(0, 100), in.real(0, 100));
    r.radius = in.range(0, 2) == 0 ? 0.0 : in.real(0.1, 5) * scale;
    r.max_speed = in.real(0.5, 2) * scale;
    if (in.range(0, 3) == 0) r.max_accel = in.real(0.2, 2) * scale;
    if (in.range(0, 4) == 0) r.goal = r.start;  // already there
    s.robots.push_back(r);
  }
  std::optional<Scenario>& without_speck = out.without_speck;
  if (in.range(0, 2) == 0) {
    without_speck = s;
    const double away = std::pow(10.0, in.range(4, 9));
    const Vec2 far = Vec2{in.range(0, 1) ? away : -away, in.range(0, 1) ? away : 0.5 * (s.workspace.bounds.min.y + s.workspace.bounds.max.y)};
    const Vec2 centre{std::clamp(far.x, -9.9e8, 9.9e8), std::clamp(far.y, -9.9e8, 9.9e8)};
    if (!s.workspace.bounds.contains(centre)) s.workspace.obstacles.push_back(CircleShape{centre, 0.5 * scale});
  }
  out.scale = scale;
  return out;
}

/// The solve's options for fuzzing: small and bounded (see the comments).
SolveOptions fuzz_options() {
  SolveOptions options;
  options.planner.method = PlannerMethod::kVisibility;
  options.improvement_attempts = 0;
  options.max_repairs = 2;
  // The space-time planner's properties hold at any size: a small roadmap and few rounds keep
  // each input fast under the sanitizers (its defaults take seconds there on open scenes).
  options.space_time.roadmap.max_lattice_nodes = 2000;
  options.space_time.lns_iterations = 10;
  options.space_time.restarts = 2;
  // Bounded: each input within a limit well inside libFuzzer's 30 s timeout under the
  // sanitizers, so an input that takes the whole limit (one the planner cannot solve) is not
  // taken for a hang, and one that overruns it is.
  options.time_limit = 5;
  return options;
}

/// Geometry no robot can reach changes nothing (where neither run was cut by the clock).
void speck_changes_nothing(const Scenario& without_speck, const SolveOptions& options, const SolveResult& solved) {
  const SolveResult plain = solve(without_speck, options);
  auto cut = [](const SolveResult& r) {
    return r.status == SolveStatus::kTimeout ||
           std::any_of(r.phases.begin(), r.phases.end(), [](const PhaseReport& p) { return p.cut; });
  };
  if (cut(solved) || cut(plain)) return;
  if (plain.status != solved.status) fuzz::defect("a speck far outside the bounds changed the outcome");
  if (!plain.plan || !solved.plan) return;
  auto same_knot = [](const Knot& x, const Knot& y) { return x.t == y.t && x.p == y.p; };
  for (std::size_t i = 0; i < plain.plan->robots.size(); ++i) {
    const Trajectory &a = plain.plan->robots[i].trajectory, &b = solved.plan->robots[i].trajectory;
    if (a.size() != b.size() || !std::equal(a.begin(), a.end(), b.begin(), same_knot)) {
      fuzz::defect("a speck far outside the bounds changed a trajectory");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const Composed composed = compose(in);
  const Scenario& s = composed.scene;
  const double scale = composed.scale;
  try {
    validate(s);
  } catch (const ScenarioError& e) {
    if (e.message().empty()) fuzz::defect("a refusal without a reason");
    return 0;
  }
  const SolveOptions options = fuzz_options();
  const SolveResult solved = solve(s, options);
  if (composed.without_speck) speck_changes_nothing(*composed.without_speck, options, solved);
  if (solved.status == SolveStatus::kNoPath) {
    bool named = false;
    for (const RobotPath& p : solved.paths) named = named || !has_path(p.status);
    if (!named) fuzz::defect("no path, but every robot has one");
    return 0;
  }
  if (solved.status == SolveStatus::kNoSchedule) {
    if (solved.message.empty() || solved.culprits.empty()) fuzz::defect("no schedule, and no reason or robots");
    return 0;
  }
  if (solved.status == SolveStatus::kTimeout) {
    if (solved.cut_phase.empty()) fuzz::defect("a timeout that names no phase");
    return 0;
  }
  const PlanFile plan = timed_plan(s, solved.paths, solved.schedule.trajectories, "cpsm", "fuzz");
  const VerifyReport report = verify_plan(plan);
  if (!report.ok()) return 0;  // `cpsm solve` refuses it, naming the violations: nothing is written
  const double extent = 100 * scale;
  if (fuzz::worst_sampled_overlap(plan) > 1e-7 * extent + 2 * report.tolerance) {
    fuzz::defect("a plan that passed the verifier collides");
  }
  return 0;
}
