#pragma once
// The paper's project diagram (Section III.B, Definitions 1-10): nodes where paths meet, one
// activity per robot stretch between consecutive nodes, and the CPM time parameters on it.
// Built from the conflict zones; zones closer than the robots' sizes merge into one node (the
// paper's circle E). Each robot has its own start and goal node; dummy activities join them to
// one start and one finish (implicitly: every start at 0, every goal late at the project end).
// Paper: "Path Planning for Multi-robot Systems Using PSO and Critical Path Schedule Method"
// (docs/PAPER.md).
#include <cpsm/plan/timing.hpp>
#include <cpsm/schedule/conflicts.hpp>

#include <optional>
#include <string>

namespace cpsm {

struct ProjectNode {
  std::string name;  ///< "S1", "G2", or "A", "B", ... in order of ET; events: "A/2" (robot 2 at A)
  Vec2 where;
  std::vector<std::size_t> robots;  ///< who passes it (an event: its one robot)
  double et = 0, lt = 0;            ///< Definitions 4 and 5
  std::string place{};              ///< an event's meeting node ("A"); empty for nodes and S, G
};

struct Activity {
  std::size_t robot = 0;
  std::size_t from = 0, to = 0;  ///< node indices
  double duration = 0;           ///< Definition 3: the robot's shortest time over the stretch
  double total_float = 0;        ///< Definition 6
  double from_s = 0, to_s = 0;   ///< arc positions along the robot's path
  /// Events only: the time the solved schedule makes the robot wait over the stretch (its arc
  /// in the event network is duration + wait long).
  double wait = 0;
};

/// What the diagram is: the paper's node diagram (one event per meeting node, Definitions 1-10),
/// or the solved schedule's event network (one event per robot and node it passes, its waits on
/// its activities, and passing-order arcs between the robots at each node).
enum class ProjectKind { kNodes, kEvents };

/// A passing order in the event network: `to` (an event) comes `lag` after `from` (the robot
/// before it at the same node), as the solved schedule keeps them apart (ST, the discs' sizes).
struct OrderArc {
  std::size_t from = 0, to = 0;
  double lag = 0;
};

struct ProjectDiagram {
  std::vector<ProjectNode> nodes;
  std::vector<Activity> activities;  ///< grouped by robot, in path order
  std::size_t critical_robot = 0;    ///< Definition 7: the robot with the longest path (time)
  std::vector<std::size_t> critical_path;  ///< its nodes
  double project_time = 0;           ///< ET of the finish
  bool acyclic = true;               ///< false: robots pass nodes in crossed orders; no CPM
  bool case5_corrected = false;      ///< CPM's critical path was not a single robot's (Case 5)
  ProjectKind kind = ProjectKind::kNodes;
  std::vector<OrderArc> orders;      ///< events only
  /// Definition 9: MLT of robot r at node n, for every (robot, node) it passes.
  double modified_late_time(std::size_t robot, std::size_t node) const;
  /// modified_late_time(a.robot, a.from) of every activity a, in one pass (linear, for plans of
  /// thousands of robots).
  std::vector<double> modified_late_times() const;
  /// Definition 10: MTF(i, j) = TF(i, j) + ET(i) - t, for the activity when its robot was
  /// arranged to pass its first node before t.
  double modified_float(const Activity& a, double t) const { return a.total_float + nodes[a.from].et - t; }
};

ProjectDiagram build_project(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                             const ConflictZones& zones);

/// The diagram of a plan file's paths (any plan, not only cpsm's) with its robots' limits:
/// project_of_schedule of its paths' diagram and its trajectories.
ProjectDiagram build_project(const PlanFile& plan, const ConflictParams& params = {});

/// CPM on a given diagram (nodes and activities with durations): fills ET, LT, TF, the critical
/// robot and path, with Case 5's correction. Exposed for diagrams built by hand.
void compute_times(ProjectDiagram& diagram, std::size_t robot_count);

/// The solved schedule's own event network (see ProjectKind), from the node diagram of its paths
/// and its trajectories (one per robot): every event at the time the schedule passes it, ET by
/// CPM's forward pass (equal to those times), LT by the backward pass from the makespan, TF of
/// every activity (>= 0), the critical path from a start to the last arrival through waits and
/// passing orders, and the project time equal to the makespan. A robot that waited on its way
/// to a node is held by the robot before it there for the whole gap; one that did not, by ST
/// (`safe_time`) at most. It generalises the paper's diagram where that cannot give one
/// consistent set of times (docs/PAPER.md).
ProjectDiagram schedule_events(const ProjectDiagram& nodes, const std::vector<Trajectory>& trajectories,
                               double safe_time = 0.0);
/// True where the paper's node diagram holds for the schedule: no crossed orders, no negative
/// float, and its project time equal to the makespan.
bool node_diagram_holds(const ProjectDiagram& nodes, double makespan);
/// The paper's diagram where it holds, else the event network.
ProjectDiagram project_of_schedule(ProjectDiagram nodes, const std::vector<Trajectory>& trajectories,
                                   double safe_time = 0.0);

/// A meeting place of a diagram (a shared node, or the events at one) and who passes it, by
/// activity (the activity that ends there).
struct MeetingPlace {
  std::string name;
  Vec2 where;
  std::vector<std::size_t> arriving;  ///< activity indices
};
std::vector<MeetingPlace> meeting_places(const ProjectDiagram& diagram);

/// One robot's pass of one node in the paper's Step 4: a time and the window it may move in.
struct NodePass {
  std::size_t robot = 0, node = 0;
  double time = 0;                 ///< when it passes (its earliest feasible time)
  double earliest = 0, latest = 0; ///< the window (latest may equal time where nothing is free)
};

struct NodeSchedule {
  std::vector<NodePass> passes;         ///< in order of robots, then along each robot's path
  std::vector<std::size_t> enlarged;    ///< activities lengthened (Case 4)
  std::vector<double> enlarged_by;
  double project_time = 0;
  const NodePass* find(std::size_t robot, std::size_t node) const;
};

/// The paper's Step 4 on the nodes of a diagram (after compute_times): the critical robot at full
/// speed; every other robot passes a shared node before the critical one (window [its arrival,
/// critical - ST]) when it can get there ST earlier, else after (window [previous + ST,
/// MLT - ST], Case 2); where that window is empty the robot's longest activity before the node is
/// enlarged (Case 4) and the project may grow.
NodeSchedule schedule_nodes(const ProjectDiagram& diagram, std::size_t robot_count, double safe_time);

/// The paper's Tables II and III as text.
std::string format_tables(const ProjectDiagram& diagram, const std::vector<std::string>& names);

}  // namespace cpsm
