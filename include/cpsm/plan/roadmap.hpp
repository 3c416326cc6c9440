#pragma once
// A roadmap of one robot size's free space, for planning in space and time (space_time.hpp):
// the graph whose vertices a robot may wait at and whose edges it drives along.
//
// Which vertices, and why:
// - A lattice over the free space (spacing `h`), 16-connected (the 8 neighbours and the knight
//   moves, so that straight runs at any angle cost at most 2.7% more than the straight line).
//   The lattice gives what fixed shortest paths cannot: places to step aside and wait in rooms,
//   pockets and beside corridors, everywhere, with no assumption about the map's shape. A medial
//   axis or a constrained triangulation would give fewer vertices but put none beside a
//   corridor's centre line, which is exactly where a robot waits for another to pass.
// - On grid maps (every obstacle vertex on a common grid, as in the MovingAI benchmarks) the
//   lattice is aligned with the cells' centres, so that a one-cell corridor has its vertices on
//   its centre line, where a robot of radius up to half a cell fits.
// - The corners of the inflated obstacles (the visibility graph's vertices), except on grid maps
//   whose every free cell holds a lattice vertex the robot fits on, joined to the
//   lattice around them and, on maps of few corners, to each other by the reduced visibility
//   graph: shortest paths stay exact and any-angle, and doors and gaps narrower than the
//   lattice are still crossed (through their corners).
// Every edge is a segment that is free for the roadmap's radius (Environment::segment_free).
#include <cpsm/geometry/environment.hpp>
#include <cpsm/plan/termination.hpp>

#include <cstdint>
#include <vector>

namespace cpsm {

struct RoadmapParams {
  /// Lattice spacing, >= 0; 0: chosen from the map: 2.05 radii, at least 1/128 of the larger
  /// side of the region the lattice covers; on grid maps aligned to the cells (the cell or an
  /// integer fraction of it where robots fit in a cell, an integer multiple where they span
  /// several).
  double spacing = 0.0;
  /// Most lattice vertices; the spacing grows to stay within it. >= 16.
  std::size_t max_lattice_nodes = 100'000;
  /// Up to this many corners, corners are also joined to each other by the reduced visibility
  /// graph (exact any-angle paths across open space); beyond, only to the vertices near them.
  std::size_t max_visibility_corners = 3000;
  void validate() const;
};

struct RoadmapEdge {
  std::uint32_t to = 0;
  double length = 0.0;
};

class Roadmap {
 public:
  /// Builds the roadmap of `env`'s free space within `region` (clipped to the bounds; the part
  /// of the map where the obstacles and the robots are, with room around them: bounds far
  /// larger than the scene get no lattice where no robot needs to go). `workspace` is the
  /// scene (for the grid's detection). Stops early, incomplete, when `termination` fires
  /// (check `complete()`).
  static Roadmap build(const Environment& env, const Workspace& workspace, const Box& region,
                       const RoadmapParams& params, const Termination& termination = {});

  std::size_t size() const { return nodes_.size(); }
  Vec2 node(std::size_t k) const { return nodes_[k]; }
  const std::vector<RoadmapEdge>& edges(std::size_t k) const { return adjacency_[k]; }
  double spacing() const { return spacing_; }
  std::size_t lattice_nodes() const { return lattice_count_; }
  std::size_t edge_count() const;
  bool complete() const { return complete_; }

  /// The vertices a robot at `p` (not a vertex) can drive to in a straight line that `env`
  /// (its own free space; its radius at most the roadmap's) calls free: those within 2.3
  /// spacings, or else the nearest visible ones among up to 96 nearby corners and lattice
  /// vertices. A vertex at `p` itself is returned alone, with length 0.
  std::vector<RoadmapEdge> attach(Vec2 p, const Environment& env) const;

 private:
  std::vector<Vec2> nodes_;
  std::vector<std::vector<RoadmapEdge>> adjacency_;
  std::size_t lattice_count_ = 0;
  double spacing_ = 1.0;
  Vec2 origin_;
  // Buckets of vertices on a grid of cell `bucket_`, for "vertices near p".
  double bucket_ = 1.0;
  int bx_ = 0, by_ = 0;
  std::vector<std::uint32_t> bucket_start_, bucket_nodes_;
  bool complete_ = true;
  void index_buckets();
  template <class F>
  void for_each_near(Vec2 p, double radius, F&& f) const;
};

struct Lattice {
  double spacing = 1.0;
  Vec2 origin;  ///< a vertex
  /// Grid map, lattice on the cells' centres, robot narrower than a cell: every free cell's
  /// centre is free and adjacent free cells' centres see each other, so the lattice alone
  /// connects the free space and the corners add nothing.
  bool covers_grid = false;
};
/// The lattice the roadmap uses for `radius` on `workspace` within `region` with `params` (see
/// RoadmapParams::spacing).
Lattice roadmap_lattice(const Workspace& workspace, const Box& region, double radius, const RoadmapParams& params);

}  // namespace cpsm
