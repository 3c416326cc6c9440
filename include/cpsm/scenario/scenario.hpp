#pragma once
// A scenario: the workspace, the robots and the settings, as read from the scenario format
// (docs/FORMATS.md). Plain data; the planners read it, never change it.
#include <cpsm/geometry/workspace.hpp>
#include <cpsm/scenario/paper_defaults.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpsm {

struct Robot {
  std::string name;
  Vec2 start;
  Vec2 goal;
  double radius = 0.0;                   ///< disc radius, >= 0
  double max_speed = 1.0;                ///< > 0
  std::optional<double> max_accel;       ///< >= 0 (0 or absent: speed may change at once)
  std::optional<std::vector<Vec2>> path; ///< given path: the robot is only scheduled
};

enum class PlannerMethod { kAuto, kPso, kVisibility };
const char* to_string(PlannerMethod method);
std::optional<PlannerMethod> planner_method_from_string(const std::string& text);

/// The `planner:` section. Defaults are the paper's (Section III.A).
struct PlannerSettings {
  PlannerMethod method = PlannerMethod::kAuto;
  int particles = paper::kParticles;    ///< n, >= 1
  int iterations = paper::kIterations;  ///< time_max, >= 1
  int m_min = paper::kMMin;             ///< smallest waypoint count swept, >= 1
  int m_max = paper::kMMax;             ///< largest, in [m_min, paper::kMLimit]
  std::uint64_t seed = 1;
  double inertia = paper::kInertia;     ///< PSO inertia weight w
  double cognitive = paper::kCognitive; ///< c1
  double social = paper::kSocial;       ///< c2
  int stall_iterations = paper::kStallIterations;  ///< converged after this many idle iterations
  /// Wall-clock budget of the whole solve, seconds, in (0, 1e6]; unset: the library's default
  /// (kDefaultTimeLimit, 60 s).
  std::optional<double> time_limit;
};

/// How the robots are coordinated once each has a path (the `schedule.method` field).
enum class CoordinationMethod {
  kAuto,       ///< the paper's CPSM first; the space-time planner where CPSM refuses or waits long
  kCpsm,       ///< the paper's CPSM alone (fixed paths, passing orders)
  kSpaceTime,  ///< the space-time planner alone (safe intervals, prioritized, large neighbourhoods)
};
const char* to_string(CoordinationMethod method);
/// "auto", "cpsm", "space-time"; nothing for anything else.
std::optional<CoordinationMethod> coordination_method_from_string(const std::string& text);

struct ScheduleSettings {
  std::optional<double> safe_time;  ///< the paper's ST
  CoordinationMethod method = CoordinationMethod::kAuto;
};

struct Scenario {
  Workspace workspace;
  std::vector<Robot> robots;
  PlannerSettings planner;
  ScheduleSettings schedule;
  std::string source = "<scenario>";  ///< file name, for messages
  /// Every file the scenario was read from (the scenario or .scen, a map's YAML and image, a
  /// .map), so that no output replaces one of them.
  std::vector<std::string> input_files;
};

/// Bad input: names the file, the field (`robots[2].start`) and the line (1-based, 0 unknown).
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, std::string field, int line, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  int line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, field_, message_;
  int line_;
};

/// Reads and validates a scenario file. Throws ScenarioError on any bad input.
Scenario load_scenario(const std::string& path);
/// The same from text; `source` names it in messages.
Scenario parse_scenario(const std::string& text, const std::string& source);
/// Checks the rules that need geometry (free starts, goals and given paths, overlaps) and the
/// ranges of every field. Run by load/parse; exposed for scenarios built in code.
void validate(const Scenario& scenario);

}  // namespace cpsm
