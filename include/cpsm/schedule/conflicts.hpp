#pragma once
// Where two robots' paths come too close: conflict zones in the pair's coordination space
// (arc length along each path; O'Donnell & Lozano-Perez 1989). A zone is a connected set of
// position pairs (s_i, s_j) at which the two discs would overlap if both robots were there at
// once. It stands for the paper's node (a crossing, touching, a shared stretch, a near pass) and
// is cut into slices so that a passing order can be stated exactly enough that a robot may
// follow another along a shared stretch a disc-width behind it.
#include <cpsm/plan/path.hpp>
#include <cpsm/plan/progress.hpp>
#include <cpsm/plan/termination.hpp>

#include <cstddef>
#include <vector>

namespace cpsm {

/// One slice of a zone, seen from robot `self`: while self is in [from, to] the other must not
/// be in [other_from, other_to].
struct ZoneSlice {
  double from = 0, to = 0;
  double other_from = 0, other_to = 0;
};

struct ConflictZone {
  std::size_t i = 0, j = 0;          ///< robots, i < j
  double ai = 0, bi = 0, aj = 0, bj = 0;  ///< the zone's extent along each path
  double ci = 0, cj = 0;             ///< where the paths are closest (the crossing point)
  /// For "i passes first": the slices of i's extent, in order along i's path, each with the
  /// other's range, less those implied by a later one (one that ends no later and whose other
  /// range starts no earlier: its order constraint holds whenever the later one's does).
  std::vector<ZoneSlice> i_slices;
  std::vector<ZoneSlice> j_slices;   ///< for "j passes first", likewise along j's path
  /// "i first" is impossible when i ends inside the zone or j starts inside it (that robot
  /// would hold the zone forever, or from the start); likewise for j.
  bool i_first_possible = true;
  bool j_first_possible = true;
  Vec2 where() const;  ///< filled by find_conflicts: midpoint of the two closest points
  Vec2 point;
};

struct ConflictParams {
  /// Extra separation on top of touching discs, absolute; also keeps point robots apart by
  /// at least this much. > 0.
  double margin = 1e-7;
  int max_slices = 16;  ///< per zone and side, >= 1
};

/// Every conflict zone of every pair of robots, in a deterministic order. When `termination`
/// fires the list is incomplete: the caller must check it (schedule_paths reports kTimeout).
/// `progress` hears of the robots done ("scheduling").
std::vector<ConflictZone> find_conflicts(const std::vector<PathGeometry>& robots,
                                         const ConflictParams& params = {}, const Termination& termination = {},
                                         const ProgressFn& progress = {});

}  // namespace cpsm
