#pragma once
// Seeded scene generators shared by the tests and the benchmarks (not part of the library: they
// use the planners to accept scenes, which the scenario layer must not depend on): random cluttered fields like the paper's
// 300x200 environment, U-traps that PSO's monotone encoding cannot leave, many-robot scenes.
#include <cpsm/geometry/trajectory.hpp>
#include <cpsm/io/plan_file.hpp>
#include <cpsm/verify/verify.hpp>
#include <cpsm/scenario/scenario.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cpsm::scenes {

struct ClutterParams {
  double width = 300, height = 200;
  int min_polygons = 14, max_polygons = 24;
  double min_size = 8, max_size = 22;   ///< polygon circumradius range
  int min_sides = 3, max_sides = 7;     ///< convex polygons
  double robot_radius = 0.0;
  /// Accept only scenes whose shortest path is this much longer than the straight line
  /// (ratio range); {1, inf} accepts every connected scene.
  double min_detour = 1.03, max_detour = 1.10;
  int max_attempts = 1000;
};

/// One robot from the left edge to the right edge through random convex polygons. The start
/// and goal are free and connected; the detour ratio is within the asked range.
Scenario random_cluttered_scene(std::uint64_t seed, const ClutterParams& params = {});

/// A robot inside a U-shaped obstacle whose opening faces away from the goal, among random
/// clutter: the shortest path must first move away from the goal.
Scenario u_trap_scene(std::uint64_t seed, double robot_radius = 0.0);

/// Three walls across a 300x200 field, each with one gap 3-6 wide; a point robot from the left
/// to the right through all three.
Scenario narrow_passage_scene(std::uint64_t seed);

/// A 1000x1000 map with `polygons` random convex polygons of `sides` sides (sized so that they
/// cover a similar share of the map whatever their number); a point robot from (10, 10) to
/// (990, 990).
Scenario large_map_scene(std::uint64_t seed, int polygons, int sides = 6);

/// A disc robot with these limits (no acceleration limit).
Robot make_robot(std::string name, Vec2 start, Vec2 goal, double radius = 2.5, double speed = 1.0);

/// A team for the scheduling tests: `robots` robots (radii 1-4, speeds 0.5-2, every third with
/// an acceleration limit 0.2-1) with random starts and goals among 6 rectangles over 300x200.
Scenario random_team(std::uint64_t seed, int robots);

/// Two crossing streams on an open `size` x `size` map: half the robots from the left edge to
/// the right, half from the top to the bottom, starts spaced evenly along the middle of each edge
/// and goals a seeded permutation of them on the opposite edge; radius `radius`, speeds 0.5-1.5
/// (every fourth with an acceleration limit). Thousands of shallow and steep crossings, the
/// fleet scheduling case (bench/scale uses the same layout with obstacles).
Scenario crossing_fleet(std::uint64_t seed, int robots, double size, double radius = 0.5);

/// A store of `aisles` long aisles between shelves (200 long, 4 wide), robots of radius 1 each
/// from one end of an aisle to the other end of another, half of them each way: many long
/// head-on stretches for the repair and the improvement pass.
Scenario aisle_scene(std::uint64_t seed, int aisles, int robots);

/// Convex polygon obstacles scattered over a rectangle (for scale benchmarks), no robots.
Workspace random_obstacle_field(std::uint64_t seed, double width, double height, int polygons,
                                int sides, double size);

/// The shortest path of the scene's first robot (visibility planner), and whether it advances
/// monotonically along start->goal (the paths PSO's encoding can represent).
struct Reference {
  double length = 0;
  bool monotone = false;
  std::vector<Vec2> path;
};
Reference reference_path(const Scenario& scenario, std::size_t robot = 0);

/// A plan's robot that follows `trajectory` (start, goal and path read off it).
PlanRobot plan_robot(const std::string& name, double radius, Trajectory trajectory, double max_speed = 1.0);

/// A 100x100 plan with one robot of radius 2 per name, on parallel lines from x = 10 at t = 0 to
/// x = 90 at t = `duration`, the i-th at y = 10 + 12 i, reversed when `crossing` (so that they
/// cross the middle together).
PlanFile plan_with_names(const std::vector<std::string>& names, double duration, bool crossing = false);

}  // namespace cpsm::scenes

namespace cpsm::scenes {

/// The standard MAPF benchmark map families (Stern et al., SoCS 2019) as polygon maps: blocked
/// cells of size 1 merged into rectangles, robots at the centres of distinct free cells of one
/// connected part, random starts and goals.
enum class MapFamily {
  kRoom,       ///< 64 x 64: 8 x 8 rooms of 7 x 7 cells, walls one cell thick, a door of one cell between neighbours
  kMaze,       ///< 128 x 128: corridors one cell wide (a depth-first maze, `maze_loops` of its walls opened)
  kRandom,     ///< 64 x 64: `blocked` of the cells blocked at random
  kWarehouse,  ///< shelves of 10 x 1 cells in `shelf_columns` x `shelf_rows`, aisles 2 wide
};
struct MapfParams {
  int robots = 20;
  std::uint64_t seed = 1;
  /// Radii drawn from {min, mid, max} in turn (a mixed fleet) or, with `distinct_radii`,
  /// uniformly in [min, max].
  double min_radius = 0.40, max_radius = 0.49;
  bool distinct_radii = false;
  double maze_loops = 0.0;   ///< share of a maze's inner walls opened after carving, [0, 1]
  double blocked = 0.10;     ///< random maps
  int shelf_columns = 20, shelf_rows = 40;
};
Scenario mapf_scene(MapFamily family, const MapfParams& params);
const char* to_string(MapFamily family);

/// A closed tube 60 long and 4 wide (robots of radius 1.5, too narrow for two), both robots
/// inside it, each to the other's end: no plan exists.
Scenario closed_tube_scene();

/// The plan of these trajectories (one per robot, their traced paths as the robots' paths,
/// marked as made by `method`) through the continuous-time verifier.
VerifyReport verify_trajectories(const Scenario& scenario, const std::vector<Trajectory>& trajectories,
                                 const std::string& method);

/// Two rooms 20 x 20 joined by a door of `door_width` in a wall `wall` thick; robot a starts in
/// the left room on b's goal line, b in the right room on a's: they must pass in the door.
Scenario door_swap_scene(double door_width, double radius, double wall = 1.0);

/// Two open rooms 20 x 30 joined by a corridor `width` wide and `length` long; each robot
/// starts in one room on the corridor's axis, on the other's line, and goes to the other room.
Scenario corridor_swap_scene(double width, double radius, double length = 30.0);

/// Two rooms of 20 x 20 joined by one door 3 wide, `per_room` robots of radius 1 in each, every
/// robot to a cell of the other room.
Scenario rooms_swap_scene(int per_room);

/// A store of 6 aisles 4.6 wide (robots of radius 1 pass a parked one) between shelves 40
/// long; `robots` robots from the open ends to goals inside the aisles (so the later ones pass
/// the parked earlier ones), random from `seed`.
Scenario parked_aisles_scene(std::uint64_t seed, int robots);

/// `robots` robots of radii 1-4 and speeds 0.5-2 (every third with an acceleration limit) on an
/// open 400 x 300 map with 12 rectangles, random starts and goals from `seed`.
Scenario open_mixed_scene(std::uint64_t seed, int robots);

/// A corridor one robot wide (radius 0.3-2.5, width 2.1-3.6 radii, length 30-50 radii) with 1-3
/// dead-end pockets, each as wide as the corridor and a robot deep, on one side. Robot a goes
/// from the left end to a goal in the right part, robot b from the right end to one in the left
/// part: each one's way passes the other's goal, so whichever arrives first must leave its goal
/// for a pocket (one lies between the goals) while the other passes, and come back (from `seed`).
Scenario pocket_corridor_scene(std::uint64_t seed);

/// The lower bounds of coordination: each robot alone on its exact shortest path (visibility
/// planner) at full speed; the longest of those times (makespan) and their sum.
struct LowerBounds {
  double makespan = 0, sum = 0;
};
LowerBounds lower_bounds(const Scenario& s);

}  // namespace cpsm::scenes
