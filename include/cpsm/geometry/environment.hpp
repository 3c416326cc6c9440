#pragma once
// The free space of one robot: the workspace with every obstacle inflated by the robot's radius
// and the boundary wall deflated by it. Built once per distinct radius, then queried millions of
// times by the planners, so queries go through R-trees of edges and regions.
#include <cpsm/geometry/workspace.hpp>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <memory>
#include <optional>
#include <utility>

namespace cpsm {

struct InflationParams {
  /// Sides of the polygon that stands for a circle (round joins, circular obstacles), 8..1024.
  /// The polygon is circumscribed, so the inflated shape always contains the exact Minkowski
  /// sum; it exceeds it by at most radius * (1 / cos(pi / n) - 1): 0.48% of the radius at 32.
  int segments_per_circle = 32;
  /// Asked between the steps of building a free space (every 64 obstacles, every tile of a
  /// large polygon): once it returns true, the constructor throws InflationStopped, so that a
  /// time limit holds while a polygon of 50,000 vertices is inflated. Unset: never stops.
  std::function<bool()> stop;
  void validate() const;
};

/// A free space whose building InflationParams::stop ended.
class InflationStopped : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A polygon with holes, counter-clockwise rings.
struct Region {
  Ring outer;
  std::vector<Ring> holes;
  Box box;
};

/// A vertex of the free space's boundary around which shortest paths may bend, with its two
/// neighbours on the ring (for tangency tests).
struct Corner {
  Vec2 point;
  Vec2 prev;
  Vec2 next;
  /// Whether the ring neighbour is a corner too (of the same free space).
  bool prev_is_corner = false;
  bool next_is_corner = false;
};

/// The polyline thickened by `radius` (round ends and joins, circumscribed so that the result
/// contains every point within `radius`), as simple polygons.
std::vector<Ring> thicken_polyline(const std::vector<Vec2>& polyline, double radius,
                                   int segments_per_circle = 32);

/// The obstacles and the boundary exactly as given, behind an R-tree of the obstacles' boxes:
/// the exact clearance of a disc of radius > 0 swept along a segment, for any radius, without
/// building (or uniting) the planners' inflated free space. Cheap to copy.
class ExactObstacles {
 public:
  explicit ExactObstacles(const Workspace& workspace);
  /// The disc of `radius` (> 0) swept along [a, b] overlaps no obstacle by more than `tol` and
  /// stays inside the bounds (its centre) and the boundary (all of it).
  bool disc_clear(Vec2 a, Vec2 b, double radius, double tol) const;

 private:
  struct Data;
  std::shared_ptr<const Data> data_;
};

class Environment {
 public:
  Environment(const Workspace& workspace, double radius, const InflationParams& params = {});
  ~Environment();
  Environment(Environment&&) noexcept;
  Environment& operator=(Environment&&) noexcept;

  double radius() const { return radius_; }
  const Box& bounds() const { return bounds_; }
  /// Obstacles inflated by the radius (the forbidden regions; their boundary is free).
  const std::vector<Region>& inflated_obstacles() const { return obstacles_; }
  /// The boundary wall deflated by the radius: the pieces where a centre may go. Empty when the
  /// workspace has no boundary.
  const std::vector<Region>& deflated_boundary() const { return containers_; }
  bool has_boundary() const { return has_boundary_; }
  /// Corners of the free space that a shortest path can wrap around.
  const std::vector<Corner>& corners() const { return corners_; }
  /// Whether the line from `from` through corner c does not cut into the material at c (both
  /// of c's ring neighbours on one side of it): a shortest path may bend there.
  bool tangent_at(Vec2 from, const Corner& c) const {
    // The neighbours' signed distances from the line against the tolerance, without a square
    // root (x > tol * len as x > 0 and x^2 > tol^2 len^2). Inline: called for every pair.
    const double tol = tolerance_ * 10;
    const Vec2 dir = c.point - from;
    const double len2 = dot(dir, dir), limit = tol * tol * len2;
    if (len2 <= tol * tol) return false;
    const double cp = cross(dir, c.prev - c.point), cn = cross(dir, c.next - c.point);
    const bool p_left = cp > 0 && cp * cp > limit, p_right = cp < 0 && cp * cp > limit;
    const bool n_left = cn > 0 && cn * cn > limit, n_right = cn < 0 && cn * cn > limit;
    if ((p_left && n_right) || (p_right && n_left)) return false;
    // A line that runs along an edge of c through c's neighbour (collinear, the neighbour
    // strictly between `from` and c) is the path from -> neighbour -> c, already in the graph
    // when the neighbour is a corner: skipped, so that a row of collinear corners (the flat
    // runs of a comb's inflated teeth) links each to the next, not all to all.
    auto passes_through = [&](Vec2 q, double cq) {
      return cq * cq <= limit && dot(q - from, dir) > tol * std::sqrt(len2) && dot(c.point - q, dir) > tol * std::sqrt(len2);
    };
    if (c.prev_is_corner && passes_through(c.prev, cp)) return false;
    if (c.next_is_corner && passes_through(c.next, cn)) return false;
    return true;
  }
  /// The reduced visibility graph's edges at corner k: the corners j (in increasing order) with
  /// the segment k-j free and tangent at both ends. Computed on first use and kept, so that
  /// every robot of this radius, and every query, shares them (thread-safe). Throws whatever
  /// `stop` throws (it is called now and then while a list is made; the list is then not kept).
  const std::vector<std::uint32_t>& corner_neighbours(std::size_t k, const std::function<void()>& stop = {}) const;
  /// Whether corner_neighbours(k) lists j, decided for this pair alone (the definition the lists
  /// follow, however they are searched: for tests).
  bool corner_pair_listed(std::size_t k, std::size_t j) const;
  /// Scale-aware tolerance for "on the boundary".
  double tolerance() const { return tolerance_; }

  bool point_free(Vec2 p) const;
  /// Exact, against the obstacles and the boundary as given (not the conservative inflation):
  /// the disc swept along [a, b] overlaps no obstacle and stays inside the boundary, up to
  /// tolerance(). A point where a == b. For starts and goals that lie within the inflation's
  /// excess (at most 0.5% of the radius), which the conservative queries call blocked.
  bool segment_clear_exactly(Vec2 a, Vec2 b) const;
  /// The same test for a disc of any radius (the tolerance grows with the radius if need be):
  /// one environment answers for a whole fleet of sizes. Cost: the obstacles near the segment.
  bool disc_clear_exactly(Vec2 a, Vec2 b, double radius) const;
  /// For a point that is clear exactly but not free in the conservative model: the nearest
  /// free point, within 1% of the radius, reached from `p` by an exactly clear segment; or
  /// nothing. `p` itself when it is free already.
  std::optional<Vec2> free_point_near(Vec2 p) const;
  /// True when every point of the segment is free (touching obstacles is allowed).
  bool segment_free(Vec2 a, Vec2 b) const;
  /// Length of the part of the segment that is not free (0 for a free segment).
  double blocked_length(Vec2 a, Vec2 b) const;
  /// The free parts of the segment as parameter intervals [t0, t1] of a + t (b - a), in order.
  std::vector<std::pair<double, double>> free_intervals(Vec2 a, Vec2 b) const;
  /// The smallest and largest t in [t0, t1] with a + t (b - a) inside the bounds and boundary,
  /// or nothing when no such t exists. Used for the PSO's y'min / y'max.
  std::optional<std::pair<double, double>> extent_along(Vec2 a, Vec2 b, double t0,
                                                        double t1) const;
  std::size_t edge_count() const;
  /// Whether solid cells (cells wholly inside obstacles) hide much of the map from its corners,
  /// as in mazes, rooms and warehouses: corner_neighbours then floods the cells a corner can
  /// see instead of trying every corner, so a list costs little more than its own length.
  bool walled() const;

 private:
  struct Index;
  /// The corners a free tangent segment from corner k may reach, found by a flood that skips
  /// what solid cells hide (appended to `out`, unsorted); false (with `out` partial) where the
  /// flood would cost more than trying every corner.
  bool visible_candidates(std::size_t k, std::vector<std::uint32_t>& out, const std::function<void()>& stop) const;
  bool in_region_indexed(Vec2 p, std::pair<std::uint32_t, std::uint32_t> edge_range, const Box& box,
                         double tol, bool boundary_counts) const;
  /// direct_only (with stop_at_first): a segment that runs along an edge through the edge's end
  /// (a vertex strictly between a and b) counts as blocked. Such a free segment passes through
  /// that vertex, a corner (a free convex vertex; a straight one continues the run to one), so
  /// it is the two shorter graph edges joined: the visibility lists leave it out, and a row of
  /// collinear corners (a comb's inflated teeth) is a chain instead of a complete graph.
  double sweep(Vec2 a, Vec2 b, bool stop_at_first, std::vector<std::pair<double, double>>* free_out = nullptr,
               bool direct_only = false) const;

  double radius_ = 0.0;
  double tolerance_ = 1e-9;
  Workspace workspace_;  ///< as given, for the exact queries
  std::optional<ExactObstacles> exact_;
  Box bounds_;
  bool has_boundary_ = false;
  std::vector<Region> obstacles_;
  std::vector<Region> containers_;
  std::vector<Corner> corners_;
  std::vector<std::pair<double, double>> corner_points_;  // sorted, for is_corner_point
  bool is_corner_point(Vec2 p) const;
  std::unique_ptr<Index> index_;
  struct Visibility;
  std::unique_ptr<Visibility> visibility_;
};

}  // namespace cpsm
