#pragma once
// Plans in the layouts other tools read (docs/FORMATS.md, "Exports"):
// - CSV sampled at a fixed time step: time, robot, x, y, heading, speed (for spreadsheets,
//   pandas, controllers that replay setpoints);
// - the schedule YAML of libMultiRobotPlanning (Hönig et al.): `statistics` (cost = sum of
//   arrival times, makespan) and per robot a list of {x, y, t}, its trajectory's knots, which
//   that project's visualize.py interpolates linearly as cpsm's trajectories are defined.
#include <cpsm/io/plan_file.hpp>

#include <cstddef>
#include <string>

namespace cpsm {

/// At most this many rows in one CSV export; a finer step is refused (std::invalid_argument).
inline constexpr std::size_t kMaxCsvRows = 20'000'000;

/// One row per robot at t = 0, step, 2 step, ... and at the makespan itself; the position
/// interpolated on the trajectory, the heading (radians, counter-clockwise from +x) of the
/// motion at that instant (while waiting, of the last motion, or of the first before any), the
/// speed of the segment then under way (0 while waiting). `step` > 0.
std::string trajectories_csv(const PlanFile& plan, double step);

/// The schedule as libMultiRobotPlanning's output YAML; `runtime` seconds go into statistics.
std::string schedule_mrp_yaml(const PlanFile& plan, double runtime = 0.0);

}  // namespace cpsm
